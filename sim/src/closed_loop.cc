#include "cdi/sim/closed_loop.h"

#include <algorithm>
#include <optional>
#include <stdexcept>

#include "cdi/plant/arm_sensors.h"

namespace cdi::sim {

using model::Arm;
using model::JointVector;
using model::MeasuredState;
using model::Trajectory;
using observer::Monitor;
using observer::ResidualEvaluator;
using observer::Threshold;
using plant::AppliedForce;
using plant::ArmPlant;
using plant::ArmSensors;
using plant::MakeArmPlant;
using plant::Scenario;
using reaction::ObserverView;
using reaction::ReactionController;
using reaction::TrackingController;

Scenario FreeMotion(int n, double speed, double duration) {
  Scenario s;
  s.name = "free_motion";
  s.duration = duration;
  s.trajectory.kind = Trajectory::Kind::kConstantVelocity;
  s.trajectory.q0 = JointVector::Zero(n);
  s.trajectory.velocity = JointVector::Constant(n, speed);
  return s;
}

ClosedLoopTrace RunClosedLoop(const ClosedLoopSetup& setup) {
  if (!setup.thresholds.empty() && setup.thresholds.size() != setup.observers.size()) {
    throw std::invalid_argument("RunClosedLoop: expected one threshold per observer");
  }
  const Arm& arm = setup.arm;
  const std::unique_ptr<ArmPlant> plant_owner = MakeArmPlant(arm, setup.scenario, setup.plant);
  ArmPlant& plant = *plant_owner;
  TrackingController controller(arm, setup.scenario.trajectory, setup.tracking);
  ReactionController reaction(controller, setup.reaction);
  if (setup.react && (setup.thresholds.empty() || setup.reaction_observer >= setup.observers.size())) {
    throw std::invalid_argument("RunClosedLoop: reaction needs an observer with a threshold");
  }
  std::vector<AppliedForce> forces;
  ArmSensors sensors(setup.sensor, arm, setup.plant.control_period, setup.seed);
  std::vector<Monitor> monitors;
  monitors.reserve(setup.observers.size());
  for (std::size_t i = 0; i < setup.observers.size(); ++i) {
    monitors.emplace_back(setup.observers[i],
                          i < setup.thresholds.size() ? std::optional<Threshold>(setup.thresholds[i]) : std::nullopt,
                          arm, setup.plant.control_period, setup.isolation);
  }
  JointVector q, qd, qdd;
  setup.scenario.trajectory.Evaluate(0.0, &q, &qd, &qdd);
  plant.ResetOnTrajectory(q, qd);
  const double duration = setup.duration.value_or(0.0) > 0 ? *setup.duration : setup.scenario.duration;
  const long steps = static_cast<long>(duration / setup.plant.control_period + 0.5);
  ClosedLoopTrace trace;
  trace.observers.resize(monitors.size());
  MeasuredState x;
  for (long k = 0; k <= steps; ++k) {
    sensors.Measure(plant, &x);
    if (setup.record_measured) trace.measured.push_back(x);
    trace.t.push_back(x.time);
    trace.q.push_back(x.q);
    trace.qd.push_back(x.qd);
    trace.theta.push_back(x.theta);
    trace.q_true.push_back(plant.state().q);
    trace.qd_true.push_back(plant.state().qd);
    trace.theta_true.push_back(plant.state().theta);
    trace.tau_ext.push_back(plant.ExternalJointTorque());
    plant.ActiveForces(&forces);
    double contact = 0.0;
    Eigen::Vector3d total = Eigen::Vector3d::Zero();
    std::optional<int> link;
    for (const AppliedForce& f : forces) {
      if (f.from_obstacle) contact += f.force_world.norm();
      total += f.force_world;
      link = std::max(link.value_or(f.link), f.link);
    }
    trace.contact_force.push_back(contact);
    trace.force_world.push_back(total);
    trace.force_link.push_back(link);
    ObserverView view;
    for (std::size_t i = 0; i < monitors.size(); ++i) {
      Monitor& m = monitors[i];
      m.Update(x);
      ObserverTrace& ot = trace.observers[i];
      ot.r.push_back(m.residual());
      ot.band_scale.push_back(m.detector().band_scale());
      ot.statistic.push_back(m.detector().statistic());
      if (!m.evaluates()) continue;
      const ResidualEvaluator& e = m.evaluator();
      ot.lower.push_back(e.lower());
      ot.upper.push_back(e.upper());
      ot.collision_link.push_back(e.detection().collision ? e.detection().collision_link : std::nullopt);
      if (setup.react && i == setup.reaction_observer) {
        view.collision = e.detection().collision;
        view.r = m.residual();
        view.r0 = e.threshold().R0(x.time);
        view.lower = e.lower();
        view.upper = e.upper();
      }
    }
    if (k == steps) {
      trace.mode.push_back(reaction.mode());
      break;
    }
    const JointVector tau = setup.react ? reaction.Compute(x, view) : controller.Compute(x);
    trace.mode.push_back(reaction.mode());  // the mode that produced this step's torque
    plant.Step(tau);
  }
  for (std::size_t i = 0; i < monitors.size(); ++i) {
    if (monitors[i].evaluates()) trace.observers[i].detection = monitors[i].detection();
  }
  return trace;
}

}  // namespace cdi::sim
