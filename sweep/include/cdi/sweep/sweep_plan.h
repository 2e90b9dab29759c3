#pragma once
/// @file
/// The runs of a sweep, in a fixed order, each reproducible alone.
///
/// Collision cases: the product arm × model error × motion × profile × link ×
/// draw; each case draws its force magnitude (log-uniform), point along the
/// link, direction in the link frame and onset time (uniform: a random phase
/// of the motion) from its own seeded generator, and runs once per sensor
/// profile with the same force. Obstacle cases need the sphere to move at the
/// onset (≥ 2 cm/s); onsets are redrawn until it does, and motions where it
/// never does (holding still) have no obstacle cases, and so no clamp cases.
/// False-alarm runs: per arm × sensor, ⌈hours·3600 / run_duration⌉
/// collision-free runs, cycling over model errors and motions.
/// Slow contacts (push, clamp): their collision cases, in the same order,
/// follow the false-alarm runs, so that every item before them is the same
/// whether the sweep has them or not. A push draws its magnitude from
/// collisions.push_magnitude; a clamp case replaces the motion by a creep
/// (ClampCreepSpeed) into an obstacle placed as an obstacle case's.
/// Each run lasts onset + the profile's window (ProfileWindow); a clamp run
/// 0.25 s more, for its contact, which starts when the arm reaches the
/// obstacle: at creep speed its tracking error delays that by up to 0.2 s
/// with noisy velocities.
/// Seeds: every run's noise seed is a hash of the sweep seed and the run's
/// index, never one of the calibration seeds.

#include <cstdint>
#include <optional>
#include <vector>

#include "cdi/plant/scenario.h"
#include "cdi/sweep/sweep_spec.h"

namespace cdi::sweep {

struct SweepItem {
  enum class Kind { kCollision, kFree };
  Kind kind = Kind::kCollision;
  std::size_t index = 0;  ///< position in the plan
  int arm = 0, model_error = 0, motion = 0;
  std::optional<int> sensor;  ///< free runs: the one sensor; empty for a collision case (it runs every sensor)
  // Collision cases:
  SweepProfile profile = SweepProfile::kStep;
  int link = 0;  ///< 0-based
  int draw = 0;
  double magnitude = 0.0;  ///< [N] (obstacle: not used, the contact decides; clamp: the creep's aim, ClampCreepSpeed)
  double point_fraction = 1.0;
  double direction_deg = 90.0;
  double azimuth_deg = 0.0;  ///< spatial arms: about the link's segment (SweepCollisions); planar: 0
  double onset = 0.0;        ///< [s]
  std::uint64_t seed = 0;    ///< sensor noise seed (collision: of sensor 0; sensor s uses seed + s)
  double duration = 0.0;     ///< [s]
};

/// The sweep's runs, in order: every collision case, then the free runs.
/// @param spec the sweep
/// @returns the items, item.index their position
std::vector<SweepItem> PlanSweep(const SweepSpec& spec);

/// The scenario of a collision case (its force or moving-in obstacle), or of a
/// collision-free run.
/// @param spec the sweep
/// @param item an item of PlanSweep(spec)
/// @returns the scenario
plant::Scenario ItemScenario(const SweepSpec& spec, const SweepItem& item);

/// A clamp case's creep speed: the speed [m/s] at which the sphere on the
/// link moves on the case's reference (a constant joint velocity along the
/// motion's at the onset, through the motion's configuration there, where
/// the obstacle appears touching the sphere). The reference goes into the
/// obstacle by (magnitude × the servo's static compliance along the
/// sphere's motion + the Hertz indentation at the magnitude) over
/// collisions.clamp_rise_time: quasi-statically, the contact force reaches
/// the magnitude clamp_rise_time after the onset, and goes on growing.
/// @param spec the sweep
/// @param item an item of PlanSweep(spec)
/// @returns the speed [m/s]; 0 for an item that is not a clamp case
double ClampCreepSpeed(const SweepSpec& spec, const SweepItem& item);

/// The detectors of a run on arm `arm` with sensor `sensor`: the sweep's
/// observers for its joint count with the model error applied, and with
/// the sensor's noise where the sensor entry says `detector_noise: profile`
/// (SweepSensor::detector_noise_from_profile).
/// @param spec the sweep
/// @param arm the arm, 0-based index into spec.arms
/// @param model_error the model error, 0-based index into spec.model_errors
/// @param sensor the sensor, 0-based index into spec.sensors
/// @returns one config per detector of the sweep
std::vector<observer::ObserverConfig> ItemDetectors(const SweepSpec& spec, int arm, int model_error, int sensor);

}  // namespace cdi::sweep
