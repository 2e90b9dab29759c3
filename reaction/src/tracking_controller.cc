#include "cdi/reaction/tracking_controller.h"

#include <stdexcept>
#include <string>

#include "cdi/common/config.h"

namespace cdi::reaction {

using common::ConfigNode;
using model::Arm;
using model::ChainDynamics;
using model::EffortLimits;
using model::JointVector;
using model::MeasuredState;
using model::Trajectory;
using model::WithMassScale;

TrackingGains LoadTrackingGains(const std::string& path, const Arm& arm) {
  const int n = arm.num_joints();
  const ConfigNode root = ConfigNode::LoadFile(path);
  TrackingGains g;
  const ConfigNode ct = root.GetChild("computed_torque");
  g.kp = ct.GetVectorOrScalar("kp", n, 0.0, 1e6);
  g.kd = ct.GetVectorOrScalar("kd", n, 0.0, 1e4);
  ct.Finish();
  const ConfigNode pd = root.GetChild("motor_pd");
  if (pd.Has("bandwidth")) {
    const double w = pd.GetDouble("bandwidth", 1e-3, 1e4);
    const double zeta = pd.GetDouble("damping_ratio", 0.0, 10.0);
    g.motor_kp = g.motor_kd = JointVector::Zero(n);
    for (int i = 0; i < n && arm.flexible(); ++i) {
      const double b = arm.flexibility(i).rotor_inertia;
      g.motor_kp[i] = b * w * w;
      g.motor_kd[i] = 2.0 * zeta * b * w;
    }
  } else {
    g.motor_kp = pd.GetVectorOrScalar("kp", n, 0.0, 1e6);
    g.motor_kd = pd.GetVectorOrScalar("kd", n, 0.0, 1e4);
  }
  pd.Finish();
  if (root.Has("torque_limit")) {
    g.torque_limit = root.GetVectorOrScalar("torque_limit", n, 1e-3, 1e5);
  } else {
    g.torque_limit = EffortLimits(arm);
    for (int i = 0; i < n; ++i) {
      if (!(g.torque_limit[i] > 0.0)) {
        root.Fail("torque_limit", "(absent)",
                  "a torque limit per joint, since joint " + arm.chain.joints[static_cast<std::size_t>(i)].name +
                      " of " + arm.name() + " has no effort limit in its description");
      }
    }
  }
  g.model_mass_scale = root.GetDouble("model_mass_scale", 0.5, 2.0);
  root.Finish();
  return g;
}

TrackingController::TrackingController(const Arm& plant_arm, const Trajectory& trajectory, const TrackingGains& gains)
    : model_(WithMassScale(plant_arm, gains.model_mass_scale)),
      trajectory_(trajectory),
      gains_(gains),
      dynamics_(model_) {
  const int n = model_.num_joints();
  if (gains.kp.size() != n || gains.kd.size() != n || gains.motor_kp.size() != n || gains.motor_kd.size() != n ||
      gains.torque_limit.size() != n) {
    throw std::invalid_argument("TrackingController: gains for " + std::to_string(gains.kp.size()) + " joints, arm " +
                                model_.name() + " has " + std::to_string(n));
  }
}

JointVector TrackingController::Saturate(const JointVector& tau) const {
  return tau.cwiseMax(-gains_.torque_limit).cwiseMin(gains_.torque_limit);
}

JointVector TrackingController::Compute(const MeasuredState& x) const {
  JointVector q_d, qd_d, qdd_d;
  trajectory_.Evaluate(x.time, &q_d, &qd_d, &qdd_d);
  ChainDynamics& d = dynamics_;
  if (!model_.flexible()) {
    const JointVector a = qdd_d + gains_.kp.cwiseProduct(q_d - x.q) + gains_.kd.cwiseProduct(qd_d - x.qd);
    return Saturate(d.MassMatrix(x.q) * a + d.CoriolisTimesVelocity(x.q, x.qd) + d.GravityTorque(x.q) +
                    d.JointFrictionTorque(x.qd));
  }
  const JointVector tau_d = d.MassMatrix(q_d) * qdd_d + d.CoriolisTimesVelocity(q_d, qd_d) + d.GravityTorque(q_d) +
                            d.JointFrictionTorque(qd_d);
  JointVector theta_d = q_d;
  for (int i = 0; i < model_.num_joints(); ++i) {
    theta_d[i] += tau_d[i] / model_.flexibility(i).stiffness;
  }
  return Saturate(tau_d + d.MotorFrictionTorque(qd_d) + gains_.motor_kp.cwiseProduct(theta_d - x.theta) +
                  gains_.motor_kd.cwiseProduct(qd_d - x.thetad));
}

}  // namespace cdi::reaction
