#pragma once
/// @file
/// A detection sweep (config/sweeps/*.yaml, docs/guides/sweep.md): which arms, model
/// errors, motions, forces, sensors and detectors to combine, how many
/// collision-free hours to spend on false alarms, and at which false-alarm
/// rates to state the statistical limit. Validated like every cdi config: an
/// unknown, missing, mistyped or out-of-range key is a ConfigError naming the
/// file, the key, the value and what was expected.

#include <cstdint>
#include <string>
#include <vector>

#include "cdi/model/arm_model.h"
#include "cdi/model/trajectory.h"
#include "cdi/observer/observer_config.h"
#include "cdi/plant/sensor_model.h"
#include "cdi/plant/simbody_arm.h"
#include "cdi/reaction/tracking_controller.h"
#include "cdi/sim/calibration.h"

namespace cdi {

struct SweepArm {
  std::string name;
  std::string file;  ///< as written in the sweep file (relative to the root)
  ArmModel arm;
  TrackingGains tracking;
};

/// The detectors' model of the plant: link masses (and COM inertias) and
/// every friction coefficient scaled. Replaces the detector files' own
/// model_mass_scale / model_friction_scale.
struct SweepModelError {
  std::string name;
  double mass_scale = 1.0;
  double friction_scale = 1.0;
};

struct SweepMotion {
  std::string name;
  Trajectory trajectory;  ///< per arm the same joint count (2)
};

struct SweepSensor {
  std::string name;
  std::string file;
  SensorProfile profile;
};

/// Force profiles of the collision runs. kObstacle: a compliant obstacle
/// (Simbody Hertz/Hunt–Crossley contact, see ObstacleSpec) that stands in
/// the path of a sphere on the link at the onset.
enum class SweepProfile { kStep, kRamp, kHalfSine, kObstacle };
const char* SweepProfileName(SweepProfile p);

struct SweepCollisions {
  std::vector<SweepProfile> profiles;
  std::vector<int> links;          ///< 0-based
  int draws = 1;                   ///< random draws per (arm, model error, motion, profile, link); 0: collision-free sweep
  double magnitude_min = 0.5, magnitude_max = 10.0;  ///< [N], drawn log-uniform
  double point_min = 0.2, point_max = 1.0;           ///< along the link, × its length
  double direction_min_deg = 60.0, direction_max_deg = 120.0;  ///< in the link frame from its x axis
  double onset_min = 2.0, onset_max = 4.0;           ///< [s], uniform: a random phase
  double ramp_time = 0.02;         ///< ramp profile rise [s]
  double impact_duration = 0.01;   ///< half-sine impact length [s]
  double window = 0.5;             ///< a latch later than this after onset is a miss [s]
  double settle_estimate = 0.1;    ///< force estimate again this long after the latch [s]
  double obstacle_stiffness = 1e6;     ///< Hertz modulus [Pa]
  double obstacle_dissipation = 0.5;   ///< Hunt–Crossley [s/m]
  double obstacle_radius = 0.03;       ///< sphere on the link [m]
};

struct SweepFalseAlarms {
  double hours_per_arm_sensor = 1.0;  ///< collision-free time per arm × sensor [h]
  double run_duration = 60.0;         ///< one collision-free run [s]
};

struct SweepSpec {
  std::string file;  ///< where it was read from (for messages)
  std::string name;
  std::uint64_t seed = 1;
  PlantOptions plant;
  std::vector<SweepArm> arms;
  std::vector<SweepModelError> model_errors;
  std::vector<SweepMotion> motions;
  std::vector<SweepSensor> sensors;
  std::vector<std::string> detector_files;
  std::vector<ObserverConfig> detectors;
  std::vector<double> threshold_scales;  ///< band half-width multipliers; 1 = as calibrated
  CalibrationSpec calibration;
  /// calibration.target_rates_per_hour: a target-rate axis [1/h], strictly
  /// increasing. Each run is scored with thresholds calibrated for each rate
  /// (from the same calibration runs, CalibrateAllAtRates), and the rows get
  /// a target_per_h column; calibration.target_rate_per_hour is the first
  /// rate. Empty: one target, calibration.target_rate_per_hour, no column.
  std::vector<double> target_rates_per_hour;
  SweepCollisions collisions;
  SweepFalseAlarms false_alarms;
  std::vector<double> limit_rates_per_hour;  ///< rates the limit is stated at [1/h]
};

/// Loads and validates a sweep file. Relative file names inside it are taken
/// relative to `root` (the repository root by default, as for every config).
SweepSpec LoadSweepSpec(const std::string& path, const std::string& root);

}  // namespace cdi
