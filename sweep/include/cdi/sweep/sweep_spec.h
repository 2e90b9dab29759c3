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

#include "cdi/model/arm.h"
#include "cdi/model/trajectory.h"
#include "cdi/observer/collision_detector.h"
#include "cdi/observer/observer_config.h"
#include "cdi/plant/arm_plant.h"
#include "cdi/plant/sensor_model.h"
#include "cdi/reaction/tracking_controller.h"
#include "cdi/sim/calibration.h"

namespace cdi::sweep {

/// One arm of the sweep: a planar arm (config/arms/) or a robot
/// (config/robots/), and what the sweep derives for it.
struct SweepArm {
  std::string name;
  std::string file;  ///< as written in the sweep file (relative to the root)
  model::Arm arm;
  reaction::TrackingGains tracking;  ///< from the arm's `controller`, else the sweep's
  /// The links its collisions hit, 0-based: the arm's own `links`, else
  /// collisions.links.
  std::vector<int> links;
  /// A spatial arm's calibration motions: the moves drawn from
  /// calibration.moves (ReachableCalibrationMoves), then the sinusoids of
  /// calibration.sinusoids (ReachableCalibrationSinusoids); empty for a
  /// planar arm. See ArmCalibration.
  std::vector<model::Trajectory> calibration_moves;
  /// The sweep's detectors, loaded for this arm's joint count.
  std::vector<observer::ObserverConfig> detectors;
};

/// The detectors' model of the plant: link masses (and COM inertias) and
/// every friction coefficient scaled. Replaces the detector files' own
/// model_mass_scale / model_friction_scale.
struct SweepModelError {
  std::string name;
  double mass_scale = 1.0;
  double friction_scale = 1.0;
};

/// A motion: one trajectory for every arm (fixed joint values, for the arms
/// of that joint count), or drawn for each arm from a seed inside its limits
/// (`reachable_move`, `reachable_hold`: spatial arms only, model/chain_motions.h).
struct SweepMotion {
  std::string name;
  model::Trajectory::Kind kind = model::Trajectory::Kind::kHold;
  std::vector<model::Trajectory> per_arm;  ///< [arm]
};

/// calibration.moves: the calibration motions of the spatial arms.
struct SweepCalibrationMoves {
  int count = 0;                ///< moves; 0: no spatial arm in the sweep
  std::uint64_t seed = 0;       ///< move i is drawn from seed + i
  double speed_fraction = 0.3;  ///< of the joints' velocity limits
};

struct SweepSensor {
  std::string name;
  std::string file;
  plant::SensorProfile profile;
  /// `detector_noise: profile`: the detectors assume this sensor's noise
  /// (the GLR's noise_std σ = √(σ_n² + δ²/12), the Kalman peer's velocity
  /// noise √2·σ/Δt, or the profile's own velocity noise where velocity is
  /// measured); `detectors` (the default): each detector's file says it.
  bool detector_noise_from_profile = false;
};

/// Force profiles of the collision runs. kObstacle: a compliant obstacle
/// (Simbody Hertz/Hunt–Crossley contact, see ObstacleSpec) that stands in
/// the path of a sphere on the link at the onset. The slow contacts of
/// collaborative work (docs/reference/sweep-report.md):
///  - kPush: a person pushing, a force that rises linearly from 0 over
///    collisions.push_rise_time and then holds (on a `hold` motion: a push
///    while the arm holds still, which the reports show as `push_still`);
///  - kClamp: quasi-static clamping (ISO/TS 15066): the arm creeps along
///    the motion's direction at the onset into an obstacle that blocks it,
///    and the contact force grows with the tracking error over seconds.
/// Their cases follow every other item of the plan (PlanSweep).
enum class SweepProfile { kStep, kRamp, kHalfSine, kObstacle, kPush, kClamp };
/// @param p the profile
/// @returns its name in a sweep file and rows.csv ("step", "ramp", "half_sine", "obstacle", "push", "clamp")
const char* SweepProfileName(SweepProfile p);
/// @param p the profile
/// @returns true for the slow contacts (kPush, kClamp), whose cases the plan appends after the free runs
bool IsSlowProfile(SweepProfile p);

struct SweepCollisions {
  std::vector<SweepProfile> profiles;
  std::vector<int> links;  ///< 0-based; an arm's own `links` replace them
  int draws = 1;           ///< random draws per (arm, model error, motion, profile, link); 0: collision-free sweep
  double magnitude_min = 0.5, magnitude_max = 10.0;  ///< [N], drawn log-uniform
  /// Along the link's segment from its joint to its distal point
  /// (DistalPoint: the next joint's origin, or the tool), × its length.
  double point_min = 0.2, point_max = 1.0;
  /// Angle of the force from the segment, in the link frame [deg]. A planar
  /// arm: in its plane, towards +y of the link frame. A spatial arm: about
  /// the segment at an azimuth drawn uniformly in [0°, 360°).
  double direction_min_deg = 60.0, direction_max_deg = 120.0;
  double onset_min = 2.0, onset_max = 4.0;  ///< [s], uniform: a random phase
  double ramp_time = 0.02;                  ///< ramp profile rise [s]
  double impact_duration = 0.01;            ///< half-sine impact length [s]
  double window = 0.5;                      ///< a latch later than this after onset is a miss [s]
  double settle_estimate = 0.1;             ///< force estimate again this long after the latch [s]
  double obstacle_stiffness = 1e6;          ///< Hertz modulus [Pa]
  double obstacle_dissipation = 0.5;        ///< Hunt–Crossley [s/m]
  double obstacle_radius = 0.03;            ///< planar arms: the sphere on the link [m]
  /// Spatial arms: the ball that appears touching the link's collision
  /// sphere nearest the force point, ahead of it [m].
  double obstacle_ball_radius = 0.05;
  double push_rise_time = 1.0;  ///< push: the force's linear rise from 0 to its magnitude [s]
  /// Clamp: the creep is as fast as makes the static contact force (the
  /// servo's deflection and the obstacle's Hertz indentation) reach the drawn
  /// magnitude this long after the onset [s] (ClampCreepSpeed).
  double clamp_rise_time = 1.0;
  /// Push and clamp draw their magnitudes from here [N], log-uniform (as
  /// `magnitude` when the sweep file has no push_magnitude).
  double push_magnitude_min = 0.5, push_magnitude_max = 10.0;
};

/// The detection window of a profile: collisions.window after the force has
/// risen (push: + push_rise_time; clamp: + clamp_rise_time) [s].
/// @param c the sweep's collisions
/// @param p the profile
/// @returns the window [s]
double ProfileWindow(const SweepCollisions& c, SweepProfile p);

struct SweepFalseAlarms {
  double hours_per_arm_sensor = 1.0;  ///< collision-free time per arm × sensor [h]
  double run_duration = 60.0;         ///< one collision-free run [s]
};

struct SweepSpec {
  std::string file;  ///< where it was read from (for messages)
  std::string name;
  std::uint64_t seed = 1;
  plant::PlantOptions plant;
  std::vector<SweepArm> arms;
  std::vector<SweepModelError> model_errors;
  std::vector<SweepMotion> motions;
  std::vector<SweepSensor> sensors;
  std::vector<std::string> detector_files;
  std::vector<observer::ObserverConfig>
      detectors;                         ///< as loaded for the first arm (names, kinds); per arm: SweepArm::detectors
  std::vector<double> threshold_scales;  ///< band half-width multipliers; 1 = as calibrated
  sim::CalibrationSpec calibration;      ///< as written; per arm: ArmCalibration
  SweepCalibrationMoves calibration_moves;
  sim::CalibrationSinusoids calibration_sinusoids;  ///< calibration.sinusoids; count 0 if absent
  /// calibration.target_rates_per_hour: a target-rate axis [1/h], strictly
  /// increasing. Each run is scored with thresholds calibrated for each rate
  /// (from the same calibration runs, CalibrateAllAtRates), and the rows get
  /// a target_per_h column; calibration.target_rate_per_hour is the first
  /// rate. Empty: one target, calibration.target_rate_per_hour, no column.
  std::vector<double> target_rates_per_hour;
  SweepCollisions collisions;
  /// How a latched detection names its link (`isolation:`,
  /// observer/collision_detector.h). The defaults refine it on every sample
  /// of the episode (eq. 14), as the planar arms' figures are computed;
  /// arms with many joints want a band exit to last a few samples before
  /// it refines the link, and an episode to outlast the residual's chatter
  /// at its band's edge.
  observer::IsolationOptions isolation;
  SweepFalseAlarms false_alarms;
  std::vector<double> limit_rates_per_hour;  ///< rates the limit is stated at [1/h]
  /// Every config file the sweep read, as opened (relative names taken from
  /// the root): the sweep file, each arm's file and controller, the sensors,
  /// the detectors, in that order, each once. What an arm file names in turn
  /// (a robot's URDF, the files it extends) is in its chain's `source`.
  std::vector<std::string> input_files;
};

/// The sweep's calibration for arm `arm` (0-based): a planar arm runs the
/// constant speeds and the reversal motions of spec.calibration; a spatial
/// arm, whose constant-speed runs would leave its joint limits, runs its
/// calibration_moves instead (no speeds), with the rest of spec.calibration.
/// @param spec the sweep
/// @param arm the arm, 0-based index into spec.arms
/// @returns the arm's calibration
/// @throws std::out_of_range if `arm` is not an index of spec.arms
sim::CalibrationSpec ArmCalibration(const SweepSpec& spec, int arm);

/// Loads and validates a sweep file. Relative file names inside it are taken
/// relative to `root` (the repository root by default, as for every config).
/// @param path the sweep file
/// @param root the folder relative file names are taken from
/// @returns the validated sweep, every file it names loaded
/// @throws ConfigError naming file, key, value and expectation on a bad, missing or unknown key;
///   errors of the files it names (arms, detectors, sensors) pass through as their loaders throw
///   them
SweepSpec LoadSweepSpec(const std::string& path, const std::string& root);

}  // namespace cdi::sweep
