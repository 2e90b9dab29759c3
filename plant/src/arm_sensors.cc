#include "cdi/plant/arm_sensors.h"

namespace cdi::plant {

using model::Arm;
using model::JointVector;
using model::MeasuredState;

ArmSensors::ArmSensors(const SensorProfile& profile, const Arm& arm, double control_period, std::uint64_t seed)
    : link_(profile, arm.num_joints(), control_period, seed),
      motor_(profile, arm.num_joints(), control_period, seed + 7919),
      flexible_(arm.flexible()),
      stiffness_(JointVector::Zero(arm.num_joints())) {
  for (int i = 0; i < arm.num_joints() && flexible_; ++i) stiffness_[i] = arm.flexibility(i).stiffness;
}

void ArmSensors::Measure(const ArmPlant& plant, MeasuredState* x) {
  const PlantState& s = plant.state();
  x->step = plant.step_index();
  x->time = s.time;
  link_.Measure(s.q, s.qd, &x->q, &x->qd);
  if (flexible_) {
    motor_.Measure(s.theta, s.thetad, &x->theta, &x->thetad);
    // K(θ − q) from the measured encoders.
    x->tau_elastic = JointVector::Zero(x->q.size());
    for (Eigen::Index i = 0; i < x->q.size(); ++i) x->tau_elastic[i] = stiffness_[i] * (x->theta[i] - x->q[i]);
  } else {
    x->theta = x->q;
    x->thetad = x->qd;
    x->tau_elastic = plant.applied_torque();
  }
  x->tau_motor = plant.applied_torque();
}

}  // namespace cdi::plant
