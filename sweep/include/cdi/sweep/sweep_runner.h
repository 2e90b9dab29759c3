#pragma once
/// @file
/// Runs a sweep in process (cdi::sim: the real Simbody plant, sensors,
/// tracking controller and every detector side by side on the same measured
/// stream), on all cores, and writes one row per run × sensor × detector ×
/// threshold scale. Metrics come from ground truth only (docs/theory/statistical-limit.md):
///  - onset t0: the first sample with an external force (or contact);
///  - a detection: the first latch at or after t0, within the profile's
///    window (ProfileWindow: `window`, after the rise of a slow contact); delay =
///    latch time − t0; isolated link: the latched link `settle_estimate`
///    after the latch (eqs. 13–14, refined during the contact episode);
///    force error |F̂ − F| at the latch and `settle_estimate` later (F̂: the
///    least-squares force at the link's distal end that explains r);
///  - a false alarm: a latch while no force acts, after the hold-off; the
///    detector is re-armed once that contact episode ends, so every episode
///    counts once; exposure: the force-free time after the hold-off (the
///    collision-free runs, and the time before t0 of the collision runs);
///  - the armed fraction: of the samples at or after the threshold's
///    active_after, the share on which every edge of the detector's band is
///    finite (the sweep holds no detector off otherwise), over the whole run;
///  - the statistical limit at each rate of limit_rates_per_hour
///    (statistical_limit.h), per collision run and sensor, and the strict
///    bound beside it (unquantized noise).
/// Thresholds: per arm × model error × sensor, every detector calibrated by
/// cdi::sim::CalibrateAll on the calibration seeds (constant-velocity motions,
/// constant r0, widened band); a scale s multiplies the band's half-width
/// (K4 and K5; for the GLR its band ±√h, i.e. h × s²). Rows are in plan
/// order, whatever the number of threads.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cdi/observer/threshold.h"
#include "cdi/sweep/sweep_plan.h"

namespace cdi::sweep {

struct SweepRow {
  std::size_t item = 0;
  bool collision = true;
  int arm = 0, model_error = 0, motion = 0, sensor = 0, detector = 0, scale = 0;
  int target = 0;  ///< index into SweepSpec::target_rates_per_hour (0 without that axis)
  SweepProfile profile = SweepProfile::kStep;
  std::optional<int> link;  ///< 0-based; empty for a collision-free run
  int draw = 0;
  std::uint64_t seed = 0;
  std::optional<double> magnitude;  ///< [N]; empty for an obstacle or a clamp (the contact decides)
  double point_fraction = 0, direction_deg = 0, azimuth_deg = 0;
  std::optional<double> onset;  ///< t0 from ground truth [s]; empty: no force reached the arm
  bool detected = false;
  std::optional<double> delay;                   ///< latch time − t0 [s]; empty unless detected
  std::optional<int> latch_link, isolated_link;  ///< 0-based; empty unless detected
  int false_alarms = 0;
  double exposure = 0;                        ///< force-free time after the hold-off [s]
  std::optional<double> force_error_latch;    ///< |F̂ − F| at the latch [N]; empty unless detected
  std::optional<double> force_error_settled;  ///< |F̂ − F| settle_estimate later [N]; empty unless detected
  std::optional<double> force_at_latch;       ///< |F| true at the latch [N]; empty unless detected
  /// Of the run's samples at or after the threshold's active_after, the
  /// share on which the detector was armed (every band edge finite); empty
  /// without such a sample.
  std::optional<double> armed_fraction;
  std::vector<std::optional<double>> limit;  ///< per limit rate [s]; empty: not reached in the window
  std::vector<std::optional<double>> bound;  ///< the strict bound (σ_n only, no quantization), per rate [s], as limit
  double simulated = 0;                      ///< this run's length [s]
};

/// Thresholds[arm][model_error][sensor][detector].
using SweepThresholds = std::vector<std::vector<std::vector<std::vector<observer::Threshold>>>>;

struct SweepProgress {
  std::size_t done = 0, total = 0;
  double simulated_seconds = 0.0, wall_seconds = 0.0;
  double planned_seconds = 0.0;  ///< plant time the whole shard will take (ETA from it)
};

struct SweepOptions {
  int shard_index = 0, shard_count = 1;  ///< items with index % count == index
  int jobs = 1;                          ///< worker threads
  /// Called from the calling thread about once a second, and at the end.
  std::function<void(const SweepProgress&)> progress;
};

struct SweepResult {
  std::vector<SweepRow> rows;
  SweepThresholds thresholds;                      ///< at calibration.target_rate_per_hour (the axis's first rate)
  std::vector<SweepThresholds> target_thresholds;  ///< one per target rate (one element without the axis)
  double simulated_seconds = 0.0;                  ///< plant time of all runs incl. calibration and the limit's twins
  double wall_seconds = 0.0;
  double calibration_simulated_seconds = 0.0;  ///< [s] plant time of the calibration runs (part of the above)
  double calibration_wall_seconds = 0.0;       ///< [s] wall time of the calibration (part of wall_seconds)
};

/// Calibrates, runs the shard's items and returns their rows.
/// @param spec the sweep
/// @param options the shard, the worker threads and the progress callback
/// @returns the rows, the thresholds and the plant and wall time spent
/// @throws std::invalid_argument for a shard index not in [0, shard_count) or a shard_count < 1
SweepResult RunSweep(const SweepSpec& spec, const SweepOptions& options);

/// Calibrates every arm × model error × sensor (all detectors), `jobs` threads.
/// @param spec the sweep
/// @param jobs worker threads, ≥ 1
/// @param simulated_seconds if not null, the calibration's plant time is added to it [s]
/// @returns thresholds[arm][model_error][sensor][detector]
SweepThresholds CalibrateSweep(const SweepSpec& spec, int jobs, double* simulated_seconds);

/// Calibrates every arm × model error × sensor (all detectors) for each
/// rate of spec.target_rates_per_hour from one set of calibration runs
/// (CalibrateAllAtRates); without that axis one element, CalibrateSweep's.
/// @param spec the sweep
/// @param jobs worker threads
/// @param simulated_seconds if not null, the calibration's plant time is added to it [s]
/// @returns thresholds[t][arm][model_error][sensor][detector]
std::vector<SweepThresholds> CalibrateSweepAtTargets(const SweepSpec& spec, int jobs, double* simulated_seconds);

/// The in-process setup of one run (collision item: for sensor `sensor`).
/// @param spec the sweep
/// @param item an item of PlanSweep(spec)
/// @param sensor the sensor, 0-based index into spec.sensors
/// @returns the closed-loop setup
sim::ClosedLoopSetup ItemSetup(const SweepSpec& spec, const SweepItem& item, int sensor);

/// Runs one item: its rows (and the simulated time it cost).
/// @param spec the sweep
/// @param thresholds the calibrated thresholds, thresholds[arm][model_error][sensor][detector]
/// @param item an item of PlanSweep(spec)
/// @param simulated_seconds if not null, the run's plant time is added to it [s]
/// @returns its rows, per sensor, detector and threshold scale
std::vector<SweepRow> RunItem(const SweepSpec& spec, const SweepThresholds& thresholds, const SweepItem& item,
                              double* simulated_seconds);

/// Runs one item scored at every target rate: thresholds[t] as
/// CalibrateSweepAtTargets returns them (the runs use the model of
/// thresholds[0], which every target shares); rows per sensor × detector ×
/// target × scale.
/// @param spec the sweep
/// @param thresholds thresholds[t][arm][model_error][sensor][detector], one per target rate
/// @param item an item of PlanSweep(spec)
/// @param simulated_seconds if not null, the run's plant time is added to it [s]
/// @returns the rows
std::vector<SweepRow> RunItem(const SweepSpec& spec, const std::vector<SweepThresholds>& thresholds,
                              const SweepItem& item, double* simulated_seconds);

/// Simulated time of a sweep's calibration runs [s]: per arm × model error ×
/// sensor, its calibration's runs.
/// @param spec the sweep
/// @returns the plant time [s]
double CalibrationSimulatedSeconds(const SweepSpec& spec);

/// Threshold with the band half-width scaled by `scale`.
/// @param th the threshold
/// @param scale the factor on the half-width [−], > 0
/// @returns the scaled threshold
observer::Threshold ScaledThreshold(const observer::Threshold& th, double scale);

/// CSV: a header line, then one line per row; numbers to 17 significant digits.
/// Written atomically (cdi/common/atomic_file.h).
/// @param spec the sweep (names of its arms, model errors, motions, sensors, detectors)
/// @param rows the rows
/// @param path the file written (replaced if it exists)
/// @param tool the program's name for the `replacing PATH` notice ("" = none)
/// @throws FileError naming the path and the system's reason; the file is then untouched
void WriteRowsCsv(const SweepSpec& spec, const std::vector<SweepRow>& rows, const std::string& path,
                  const std::string& tool = "");

}  // namespace cdi::sweep
