#include "cdi/plant/arm_sensors.h"

#include "cdi/model/arm_dynamics.h"

namespace cdi {

ArmSensors::ArmSensors(const SensorProfile& profile, const ArmModel& arm, double control_period,
                       std::uint64_t seed)
    : link_(profile, arm.num_joints(), control_period, seed),
      motor_(profile, arm.num_joints(), control_period, seed + 7919) {}

void ArmSensors::Measure(const SimbodyArmPlant& plant, MeasuredState* x) {
  const PlantState& s = plant.state();
  const ArmModel& arm = plant.arm();
  x->step = plant.step_index();
  x->time = s.time;
  link_.Measure(s.q, s.qd, &x->q, &x->qd);
  if (arm.flexible) {
    motor_.Measure(s.theta, s.thetad, &x->theta, &x->thetad);
    x->tau_elastic = ElasticTorque(arm, x->q, x->theta);
  } else {
    x->theta = x->q;
    x->thetad = x->qd;
    x->tau_elastic = plant.applied_torque();
  }
  x->tau_motor = plant.applied_torque();
}

}  // namespace cdi
