#pragma once
/// @file
/// One closed-loop run in one process: Simbody plant → sensors → tracking
/// controller, with any number of observers (and thresholds) watching the
/// same measured stream. The same libraries the LCM processes use, for any
/// arm (planar or spatial, MakeArmPlant).

#include <cstdint>
#include <optional>
#include <vector>

#include "cdi/observer/collision_detector.h"
#include "cdi/observer/monitor.h"
#include "cdi/observer/observer_config.h"
#include "cdi/observer/threshold.h"
#include "cdi/plant/arm_plant.h"
#include "cdi/plant/scenario.h"
#include "cdi/plant/sensor_model.h"
#include "cdi/reaction/reaction_controller.h"
#include "cdi/reaction/tracking_controller.h"

namespace cdi::sim {

struct ClosedLoopSetup {
  model::Arm arm;  ///< nominal arm (the plant)
  plant::Scenario scenario;
  plant::SensorProfile sensor;  ///< default: ideal
  reaction::TrackingGains tracking;
  std::uint64_t seed = 1;  ///< sensor noise seed
  plant::PlantOptions plant;
  std::optional<double> duration;  ///< [s]; empty or ≤ 0: the scenario's
  std::vector<observer::ObserverConfig> observers;
  std::vector<observer::Threshold> thresholds;  ///< empty, or one per observer
  bool react = false;                           ///< run the reaction state machine
  reaction::ReactionConfig reaction;            ///< its strategy and gains
  std::size_t reaction_observer = 0;            ///< the observer (and threshold) it follows
  bool record_measured = false;                 ///< keep every measured sample (ClosedLoopTrace::measured)
  observer::IsolationOptions isolation;         ///< the collision detectors' refinement (collision_detector.h)
};

/// One detector's samples (observers or GLR: residual_detector.h).
struct ObserverTrace {
  std::vector<model::JointVector> r, lower, upper;  ///< per sample [N·m] (bands only with thresholds)
  std::vector<model::JointVector> band_scale;       ///< per sample: the band's unit (1 for observers)
  std::vector<double> statistic;                    ///< per sample: the joint statistic (GLR), else 0
  std::vector<std::optional<int>> collision_link;   ///< per sample: latched link, 0-based; empty: none latched
  observer::Detection detection;                    ///< at the end of the run
};

struct ClosedLoopTrace {
  std::vector<double> t;                  ///< [s]
  std::vector<model::JointVector> q, qd;  ///< measured
  std::vector<model::JointVector> theta;  ///< measured motor angles [rad] (rigid: = q)
  /// The plant's own state at each sample, before the sensors: link angles
  /// and velocities, motor angles [rad, rad/s] (rigid: theta_true = q_true).
  std::vector<model::JointVector> q_true, qd_true, theta_true;
  std::vector<model::JointVector> tau_ext;     ///< true τ_e [N·m]
  std::vector<double> contact_force;           ///< |obstacle contact force| [N]
  std::vector<Eigen::Vector3d> force_world;    ///< sum of the active external forces, world [N]
  std::vector<std::optional<int>> force_link;  ///< link of the (most distal) active force, 0-based; empty: no force
  std::vector<reaction::ReactionMode> mode;    ///< controller mode (tracking without react)
  std::vector<ObserverTrace> observers;
  std::vector<model::MeasuredState> measured;  ///< every sample as the detectors saw it (record_measured only)
};

/// Runs the closed loop of `setup` for its duration, one sample per control period.
/// @param setup the arm, scenario, sensors, controller, detectors and reaction
/// @returns every sample's measured state, ground truth and detector outputs
/// @throws std::invalid_argument if the thresholds are neither empty nor one per observer, if the
///   reaction has no observer with a threshold to follow, or as MakeArmPlant and the detectors'
///   constructors do
ClosedLoopTrace RunClosedLoop(const ClosedLoopSetup& setup);

/// A scenario with no forces and a constant-velocity trajectory from 0.
/// @param num_joints n
/// @param speed every joint's velocity [rad/s | m/s]
/// @param duration the scenario's length [s]
/// @returns the scenario
plant::Scenario FreeMotion(int num_joints, double speed, double duration);

}  // namespace cdi::sim
