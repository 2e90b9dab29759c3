#pragma once
/// @file
/// Joint-space reference trajectories q_d(t), q̇_d(t), q̈_d(t).

#include <string>

#include "cdi/common/config.h"
#include "cdi/model/types.h"

namespace cdi {

/// A reference trajectory of one of three kinds:
///  - constant_velocity: q_d = q0 + v t            (the paper's 2 rad/s run)
///  - sinusoid:          q_d = q0 + a sin(2π f t)
///  - hold:              q_d = q0
struct Trajectory {
  enum class Kind { kConstantVelocity, kSinusoid, kHold };
  Kind kind = Kind::kHold;
  JointVector q0;         ///< [rad]
  JointVector velocity;   ///< constant_velocity: v [rad/s]
  JointVector amplitude;  ///< sinusoid: a [rad]
  JointVector frequency;  ///< sinusoid: f [Hz]

  /// Evaluates the reference at time t [s].
  void Evaluate(double t, JointVector* q, JointVector* qd, JointVector* qdd) const;
  /// Largest |q̇_d| over all joints and times [rad/s].
  double PeakSpeed() const;
};

/// Reads a trajectory mapping (keys: type, q0, and velocity or amplitude+frequency).
Trajectory ReadTrajectory(const ConfigNode& node, int num_joints);

}  // namespace cdi
