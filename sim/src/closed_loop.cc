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
using observer::CollisionDetector;
using observer::Detection;
using observer::ObserverConfig;
using observer::ResidualDetector;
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
  const int n = arm.num_joints();
  const std::unique_ptr<ArmPlant> plant_owner = MakeArmPlant(arm, setup.scenario, setup.plant);
  ArmPlant& plant = *plant_owner;
  TrackingController controller(arm, setup.scenario.trajectory, setup.tracking);
  ReactionController reaction(controller, setup.reaction);
  if (setup.react && (setup.thresholds.empty() || setup.reaction_observer >= setup.observers.size())) {
    throw std::invalid_argument("RunClosedLoop: reaction needs an observer with a threshold");
  }
  std::vector<AppliedForce> forces;
  ArmSensors sensors(setup.sensor, arm, setup.plant.control_period, setup.seed);
  std::vector<ResidualDetector> observers;
  std::vector<CollisionDetector> detectors;
  for (std::size_t i = 0; i < setup.observers.size(); ++i) {
    // A calibrated threshold carries the model it was fitted with.
    const ObserverConfig& c = setup.observers[i];
    observers.emplace_back(i < setup.thresholds.size() ? c.Identified(setup.thresholds[i].model_parameters) : c, arm,
                           setup.plant.control_period);
    detectors.emplace_back(n, setup.isolation);
  }
  JointVector q, qd, qdd;
  setup.scenario.trajectory.Evaluate(0.0, &q, &qd, &qdd);
  plant.ResetOnTrajectory(q, qd);
  const double duration = setup.duration.value_or(0.0) > 0 ? *setup.duration : setup.scenario.duration;
  const long steps = static_cast<long>(duration / setup.plant.control_period + 0.5);
  ClosedLoopTrace trace;
  trace.observers.resize(observers.size());
  MeasuredState x;
  JointVector lo, hi;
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
    for (std::size_t i = 0; i < observers.size(); ++i) {
      const JointVector& r = observers[i].Update(x);
      ObserverTrace& ot = trace.observers[i];
      ot.r.push_back(r);
      ot.band_scale.push_back(observers[i].band_scale());
      ot.statistic.push_back(observers[i].statistic());
      if (!setup.thresholds.empty()) {
        const Threshold& th = setup.thresholds[i];
        th.Band(x.time, x.qd, observers[i].band_scale(), &lo, &hi);
        if (detectors[i].Update(x.time, r, lo, hi, th.JointAlarm(x.time, observers[i].statistic()),
                                th.JointBandSigmas())) {
          Detection& d = detectors[i].mutable_detection();
          d.force_estimate = observers[i].EstimateForce(x.q, *d.collision_link, r);
        }
        ot.lower.push_back(lo);
        ot.upper.push_back(hi);
        ot.collision_link.push_back(detectors[i].detection().collision ? detectors[i].detection().collision_link
                                                                       : std::nullopt);
        if (setup.react && i == setup.reaction_observer) {
          view.collision = detectors[i].detection().collision;
          view.r = r;
          view.r0 = setup.thresholds[i].R0(x.time);
          view.lower = lo;
          view.upper = hi;
        }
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
  for (std::size_t i = 0; i < detectors.size(); ++i) trace.observers[i].detection = detectors[i].detection();
  return trace;
}

}  // namespace cdi::sim
