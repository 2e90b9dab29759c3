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
/// Both saturate at ±torque_limit.

#include <string>

#include "cdi/model/arm_model.h"
#include "cdi/model/measured_state.h"
#include "cdi/model/trajectory.h"

namespace cdi {

struct TrackingGains {
  JointVector kp;            ///< computed torque [1/s²]
  JointVector kd;            ///< computed torque [1/s]
  JointVector motor_kp;      ///< flexible arm, motor side [N·m/rad]
  JointVector motor_kd;      ///< [N·m·s/rad]
  JointVector torque_limit;  ///< [N·m]
  double model_mass_scale = 1.0;  ///< controller model mass = plant mass × this
};

TrackingGains LoadTrackingGains(const std::string& path, int num_joints);

class TrackingController {
 public:
  /// `plant_arm` is the nominal arm; the controller's own model is it with
  /// the masses scaled by gains.model_mass_scale.
  TrackingController(const ArmModel& plant_arm, const Trajectory& trajectory,
                     const TrackingGains& gains);

  /// Motor torque for the state sampled at `x.time` [N·m].
  JointVector Compute(const MeasuredState& x) const;

  /// Clamps each joint torque to ±torque_limit.
  JointVector Saturate(const JointVector& tau) const;

  const ArmModel& model() const { return model_; }
  const Trajectory& trajectory() const { return trajectory_; }
  const TrackingGains& gains() const { return gains_; }

 private:
  ArmModel model_;
  Trajectory trajectory_;
  TrackingGains gains_;
};

}  // namespace cdi
