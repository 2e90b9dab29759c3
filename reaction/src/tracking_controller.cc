#include "cdi/reaction/tracking_controller.h"

#include "cdi/common/config.h"
#include "cdi/model/arm_dynamics.h"

namespace cdi {

TrackingGains LoadTrackingGains(const std::string& path, int num_joints) {
  const ConfigNode root = ConfigNode::LoadFile(path);
  TrackingGains g;
  const ConfigNode ct = root.GetChild("computed_torque");
  g.kp = ct.GetVector("kp", num_joints, 0.0, 1e6);
  g.kd = ct.GetVector("kd", num_joints, 0.0, 1e4);
  ct.Finish();
  const ConfigNode pd = root.GetChild("motor_pd");
  g.motor_kp = pd.GetVector("kp", num_joints, 0.0, 1e6);
  g.motor_kd = pd.GetVector("kd", num_joints, 0.0, 1e4);
  pd.Finish();
  g.torque_limit = root.GetVector("torque_limit", num_joints, 1e-3, 1e5);
  g.model_mass_scale = root.GetDouble("model_mass_scale", 0.5, 2.0);
  root.Finish();
  return g;
}

TrackingController::TrackingController(const ArmModel& plant_arm, const Trajectory& trajectory,
                                       const TrackingGains& gains)
    : model_(WithMassScale(plant_arm, gains.model_mass_scale)),
      trajectory_(trajectory),
      gains_(gains) {}

JointVector TrackingController::Saturate(const JointVector& tau) const {
  return tau.cwiseMax(-gains_.torque_limit).cwiseMin(gains_.torque_limit);
}

JointVector TrackingController::Compute(const MeasuredState& x) const {
  JointVector q_d, qd_d, qdd_d;
  trajectory_.Evaluate(x.time, &q_d, &qd_d, &qdd_d);
  if (!model_.flexible) {
    const JointVector a = qdd_d + gains_.kp.cwiseProduct(q_d - x.q) +
                          gains_.kd.cwiseProduct(qd_d - x.qd);
    return Saturate(MassMatrix(model_, x.q) * a + CoriolisMatrix(model_, x.q, x.qd) * x.qd +
                    GravityTorque(model_, x.q) + JointFrictionTorque(model_, x.qd));
  }
  const JointVector tau_d = MassMatrix(model_, q_d) * qdd_d +
                            CoriolisMatrix(model_, q_d, qd_d) * qd_d + GravityTorque(model_, q_d) +
                            JointFrictionTorque(model_, qd_d);
  JointVector theta_d = q_d;
  for (int i = 0; i < model_.num_joints(); ++i) {
    theta_d[i] += tau_d[i] / model_.flexibility[static_cast<std::size_t>(i)].stiffness;
  }
  return Saturate(tau_d + MotorFrictionTorque(model_, qd_d) +
                  gains_.motor_kp.cwiseProduct(theta_d - x.theta) +
                  gains_.motor_kd.cwiseProduct(qd_d - x.thetad));
}

}  // namespace cdi
