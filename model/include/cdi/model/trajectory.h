#pragma once
/// @file
/// Joint-space reference trajectories q_d(t), q̇_d(t), q̈_d(t).

#include <string>

#include "cdi/common/config.h"
#include "cdi/model/types.h"

namespace cdi::model {

/// A reference trajectory of one of four kinds:
///  - constant_velocity: q_d = q0 + v t            (the paper's 2 rad/s run)
///  - sinusoid:          q_d = q0 + a sin(2π f t)
///  - hold:              q_d = q0
///  - min_jerk:          point-to-point moves back and forth, q0 → q1 → q0,
///    each a minimum-jerk (quintic) profile of length T = move_time
///      q_d = a + (b − a) s(u),  s(u) = 10u³ − 15u⁴ + 6u⁵,  u = τ/T,
///    with a dwell of `dwell` seconds at each end; period 2(T + dwell).
///    Peak speed 1.875 |q1 − q0| / T at mid-move; q̇ and q̈ are 0 at the ends.
struct Trajectory {
  enum class Kind { kConstantVelocity, kSinusoid, kHold, kMinimumJerk };
  Kind kind = Kind::kHold;
  JointVector q0;          ///< [rad]
  JointVector velocity;    ///< constant_velocity: v [rad/s]
  JointVector amplitude;   ///< sinusoid: a [rad]
  JointVector frequency;   ///< sinusoid: f [Hz]
  JointVector q1;          ///< min_jerk: the other end point [rad]
  double move_time = 1.0;  ///< min_jerk: T, one move [s]
  double dwell = 0.0;      ///< min_jerk: rest at each end [s]

  /// Evaluates the reference at time t [s].
  /// @param t time since the start of the reference [s], ≥ 0
  /// @param q written: positions q_d [rad], size n; not null
  /// @param qd written: velocities q̇_d [rad/s], size n; not null
  /// @param qdd written: accelerations q̈_d [rad/s²], size n; not null
  void Evaluate(double t, JointVector* q, JointVector* qd, JointVector* qdd) const;
  /// Largest |q̇_d| over all joints and times [rad/s].
  double PeakSpeed() const;
};

/// Reads a trajectory mapping (keys: type, q0, and velocity, amplitude+frequency,
/// or q1+move_time+dwell).
/// @param node the trajectory's mapping in a config file
/// @param num_joints n, the size of every vector read
/// @returns the trajectory
/// @throws ConfigError naming file, key, value and expectation on a bad, missing or unknown key
Trajectory ReadTrajectory(const common::ConfigNode& node, int num_joints);

}  // namespace cdi::model
