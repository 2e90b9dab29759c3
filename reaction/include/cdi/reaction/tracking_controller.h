#pragma once
/// @file
/// Joint-space tracking of a reference trajectory (config/controllers/tracking.yaml).
///
/// Rigid arm, computed torque on the controller's model (hats):
///   τ = M̂(q)(q̈_d + Kp e + Kd ė) + Ĉ(q,q̇) q̇ + ĝ(q) + τ̂_f(q̇),   e = q_d − q
/// Flexible arm, motor-side PD around the rigid feedforward (stable for any
/// positive gains with gravity/feedforward terms evaluated on the reference):
///   τ_d = M̂(q_d) q̈_d + Ĉ(q_d,q̇_d) q̇_d + ĝ(q_d) + τ̂_f(q̇_d),   θ_d = q_d + K⁻¹ τ_d
///   τ = τ_d + τ̂_f,θ(q̇_d) + Kp_m (θ_d − θ) + Kd_m (q̇_d − θ̇)
/// Both saturate at ±torque_limit (by default the description's effort limits).
/// The model terms come from ChainDynamics (model/chain_dynamics.h): the
/// planar closed forms for a planar arm, Pinocchio for any other chain.

#include <string>

#include "cdi/model/arm.h"
#include "cdi/model/chain_dynamics.h"
#include "cdi/model/measured_state.h"
#include "cdi/model/trajectory.h"

namespace cdi::reaction {

struct TrackingGains {
  model::JointVector kp;            ///< computed torque [1/s²]
  model::JointVector kd;            ///< computed torque [1/s]
  model::JointVector motor_kp;      ///< flexible arm, motor side [N·m/rad]
  model::JointVector motor_kd;      ///< [N·m·s/rad]
  model::JointVector torque_limit;  ///< [N·m]
  double model_mass_scale = 1.0;    ///< controller model mass = plant mass × this
};

/// Reads config/controllers/*.yaml for `arm`. Each gain is a list of one
/// value per joint or one value for every joint. motor_pd gives kp and kd,
/// or `bandwidth` ω [rad/s] and `damping_ratio` ζ, from which each joint's
/// gains follow from its rotor inertia B: kp = B ω², kd = 2 ζ B ω.
/// torque_limit [N·m] is optional: without it, the description's effort
/// limits (EffortLimits), which must then be given for every joint.
/// @throws ConfigError naming file, key, value and expectation
/// @param path the YAML file
/// @param arm the arm controlled (its joints, rotor inertias and effort limits)
/// @returns the gains
TrackingGains LoadTrackingGains(const std::string& path, const model::Arm& arm);

class TrackingController {
 public:
  /// `plant_arm` is the nominal arm; the controller's own model is it with
  /// the masses scaled by gains.model_mass_scale.
  /// @throws std::invalid_argument if the gains' sizes differ from the arm's joints
  /// @param plant_arm the nominal arm
  /// @param trajectory the reference followed
  /// @param gains per-joint gains, each of size n
  TrackingController(const model::Arm& plant_arm, const model::Trajectory& trajectory, const TrackingGains& gains);

  /// Motor torque for the state sampled at `x.time` [N·m].
  /// @param x the measured sample (time [s], q, q̇; θ, θ̇ for a flexible arm)
  /// @returns the motor torque, size n [N·m], saturated
  model::JointVector Compute(const model::MeasuredState& x) const;

  /// Clamps each joint torque to ±torque_limit.
  /// @param tau joint torques [N·m], size n
  /// @returns the clamped torques [N·m], size n
  model::JointVector Saturate(const model::JointVector& tau) const;

  /// The controller's own model of the arm.
  const model::Arm& model() const { return model_; }
  /// The controller's model terms (a workspace of its own).
  model::ChainDynamics& dynamics() const { return dynamics_; }
  /// The reference followed.
  const model::Trajectory& trajectory() const { return trajectory_; }
  /// The gains.
  const TrackingGains& gains() const { return gains_; }

 private:
  model::Arm model_;
  model::Trajectory trajectory_;
  TrackingGains gains_;
  mutable model::ChainDynamics dynamics_;  // evaluating the model uses its workspace
};

}  // namespace cdi::reaction
