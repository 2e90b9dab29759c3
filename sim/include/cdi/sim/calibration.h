#pragma once
/// @file
/// Threshold calibration (paper eq. 15): collision-free runs of the
/// constant-velocity family at several speeds (and motions that reverse)
/// first identify the detectors' model (CalibrationSpec::identify_model),
/// then, with that model, give
///  - r0: a constant per joint (mean residual), or a table r0(t) along one
///    calibrated trajectory (mean over the seeds, periodic when the motion is);
///  - K4: the speed coefficient, a least-squares line over the speeds —
///    widened band: of the envelope max|r − r0| against |q̇|; shifted band:
///    of r − r0 against |q̇| (the band's centre moves with speed);
///  - K5: the largest remaining excursion, × (1 + margin) + margin_abs.
/// Joint tests (the GLR): r0 = 0 and Threshold::joint_limit = the largest
/// statistic after the settle × (1 + margin), or the target-rate level; never
/// below the χ² level of the statistic's null law at that rate.
/// The seeds used here must differ from those of any evaluation.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "cdi/sim/closed_loop.h"

namespace cdi::sim {

/// How the joint tests' null-law floor counts alarms (CalibrationSpec::null_floor).
enum class NullFloor {
  kSamples,   ///< every sample and window over the level counts (conservative)
  kEpisodes,  ///< as the detector counts them: one per excursion (measured on the calibration runs)
};

struct CalibrationSpec {
  std::vector<double> speeds{0.5, 1.0, 2.0, 3.0};  ///< both joints [rad/s]
  std::vector<std::uint64_t> seeds{101, 102};      ///< sensor noise seeds
  double duration = 8.0;                           ///< per run [s]
  double settle = 1.5;                             ///< start-up skipped, and no detection before it [s]
                                                   ///< (first order K_O = 5/s: e^{−7.5} of the transient left)
  double margin = 0.2;                             ///< relative margin on K5
  double margin_abs = 0.02;                        ///< [N·m]
  observer::BandMode mode = observer::BandMode::kWidened;
  /// > 0: build an r0 table along the run at this speed (period 2π/speed);
  /// the band then fits that trajectory only.
  double table_speed = 0.0;
  double table_step = 0.005;  ///< table spacing [s]
  /// > 0: set the threshold for this false-alarm rate [1/h] instead of by
  /// the margins: per run, the maxima over blocks of `block` seconds of the
  /// detector's normalized statistic u (band detectors: max_j |r_j − centre_j|
  /// / half-width_j of the margin-rule band; the GLR: g) are fitted with a
  /// Gumbel law (method of moments), and the level u* it exceeds at that
  /// rate scales the band's K4 and K5 (the GLR: its limit is u*). Extreme-
  /// value statistics of the excursion, not its largest value seen.
  double target_rate_per_hour = 0.0;
  double block = 1.0;  ///< [s]
  /// The joint tests' floor: the level the statistic's null law (χ² with n
  /// dof) exceeds at the target rate. kSamples: at rate × Δt / 3600 per
  /// sample and window, as if each were an alarm. But an excursion of g
  /// spans several samples, and the windows share samples, while an alarm
  /// latches once per excursion: kEpisodes divides that probability by the
  /// fraction c ≤ 1 of exceedances that start an excursion (the extremal
  /// index of g), measured on the calibration runs at the highest of the
  /// levels where the law puts 10⁻², 10^−2.5, …, 10⁻⁴ per sample and window
  /// that they cross at least 10 times (c falls with the level: measured as
  /// near the target as the runs resolve); 1 if none is crossed that often.
  NullFloor null_floor = NullFloor::kSamples;
  /// Motions with velocity reversals (e.g. sinusoids), run with the same
  /// seeds besides the constant speeds: they excite what constant speed
  /// cannot, the inertia (q̈ ≠ 0) and friction apart from an offset (at
  /// constant speed friction is constant).
  std::vector<model::Trajectory> reversal_motions;
  /// Model identification before the threshold is fitted (model-error
  /// compensation fitted on the calibration motions, docs/theory/identification.md): the
  /// detectors' link-side dynamic parameters π (a planar arm's,
  /// cdi/model/arm_parameters.h; any other chain's 12 per link,
  /// cdi/model/chain_parameters.h) are fitted by least squares to the
  /// momentum balance of every calibration run. The residual of a
  /// first-order momentum observer with gain K (`identification_gain`) is
  /// linear in π: r(π) = F[τ − Y(q,q̇,q̈)π], F = K/(s + K), so with the
  /// model's π̂, r(π̂) = F[Y](π − π̂) in free motion. The filtered regressor
  /// F[Y] is taken column by column as the exact difference of two such
  /// observers, one with π̂ and one with π̂ + h e_i (no q̈, no derivative of
  /// the data), run on the commanded motion: a regressor from the measured
  /// samples carries their noise, and in closed loop the torque in r carries
  /// it too (the controller feeds it back), so the two correlate and bias the
  /// fit (measured: a weakly excited inertia moved by 80 %, where the
  /// reference gives 3 %). r itself comes from the measured samples with the
  /// velocity replaced by the central difference of the angles over
  /// ±`identification_smoothing` samples. Recordings without the commanded
  /// motion (CalibrateFromRecordings) take the regressor from their own
  /// smoothed samples instead (IdentifyFromRecordings), and the fit is kept
  /// only if it lowers the residual on a held-out part of each recording.
  /// With the regressor's columns normalized to unit norm, the normal
  /// equations get a ridge of `identification_ridge`: a combination the
  /// motions do not excite (whose columns cancel) stays at the model's
  /// values. A chain's fit is drawn to the prior besides
  /// (`identification_prior_weight`) and projected into the physically
  /// consistent set (ChainParameterProblem): a link whose inertial
  /// parameters leave it is pulled back along the segment to its prior to
  /// 95 % of the way to the boundary and held, a negative friction held at
  /// zero, and the rest refitted, until every link is consistent.
  /// Thresholds are then fitted with that model and carry it
  /// (Threshold::model_parameters).
  bool identify_model = true;
  double identification_gain = 20.0;   ///< K of the observers the fit uses [1/s]
  double identification_ridge = 1e-3;  ///< ridge on the column-normalized normal equations
  int identification_smoothing = 8;    ///< m [samples] of the residual's velocity
  /// Chains only (a planar arm's fit has none): the weight ρ of a pull of
  /// every entry of π toward the prior in its own scale (ChainParameterScales),
  /// ρ × the mean diagonal of the scaled normal equations: a chain's 12
  /// standard parameters per link are excited mostly in combinations.
  double identification_prior_weight = 1e-2;
  /// Recordings (IdentifyFromRecordings): the fraction at the end of each
  /// recording held out of the fit to judge it.
  double identification_held_out = 1.0 / 3.0;
};

/// The fewest encoder counts per revolution a calibration accepts (a step
/// of 2π/1024 rad): below it the quantization steps dominate the residual and
/// the band fitted on them (K5) is far wider than any collision it should find.
inline constexpr int kMinCalibrationEncoderCounts = 1024;

/// Refuses a sensor too coarse to calibrate a threshold for: an encoder
/// with fewer than kMinCalibrationEncoderCounts counts per revolution (0, no
/// quantization, is fine).
/// @param sensor the sensor profile
/// @param where what names the profile in the error: its file, and who uses it
/// @throws std::invalid_argument naming `where`, the key encoder_counts_per_rev, its value and step [rad],
///   and what was expected
void RequireCalibratableSensor(const plant::SensorProfile& sensor, const std::string& where);

/// Closed-loop runs a calibration simulates: the constant speeds and the
/// reversal motions, per seed (each run serves the identification and every
/// detector's threshold).
/// @param spec the calibration
/// @returns the number of runs
inline std::size_t CalibrationRunCount(const CalibrationSpec& spec) {
  return (spec.speeds.size() + spec.reversal_motions.size()) * spec.seeds.size();
}

/// The identified dynamic parameters π (see CalibrationSpec::identify_model)
/// of `detector`'s model of `arm`, from collision-free recordings sampled at
/// `period`, with the regressor's samples at the same instants
/// (`references`, one per recording: the commanded motion, or for
/// IdentifyFromRecordings the recording's own smoothed samples); the first
/// `spec.settle` s of each are left out. Empty when spec.identify_model is
/// false. Throws std::invalid_argument without one reference per recording,
/// std::runtime_error if the fit is not finite or, for a planar arm, gives a
/// link a mass ≤ 0 (a chain's fit is projected into the physically
/// consistent set, see CalibrationSpec::identify_model).
/// @param arm the nominal arm (the plant's)
/// @param detector the detector whose model is fitted (its configured model the prior)
/// @param recordings collision-free runs, each a sequence of measured samples in time order
/// @param references the regressor's samples, one sequence per recording, each as long as its
///   recording
/// @param period the sample period of the recordings [s], > 0
/// @param spec the calibration (settle time, identification gains, smoothing, ridge, prior weight)
/// @returns π, or empty without spec.identify_model
Eigen::VectorXd IdentifyDynamicParameters(const model::Arm& arm, const observer::ObserverConfig& detector,
                                          const std::vector<std::vector<model::MeasuredState>>& recordings,
                                          const std::vector<std::vector<model::MeasuredState>>& references,
                                          double period, const CalibrationSpec& spec);

/// Per joint, the root mean square [N·m] of the residual torque r of a
/// first-order momentum observer (gain spec.identification_gain, friction
/// compensated) with `detector`'s model (its identified parameters if set)
/// over `recordings`, each from its first sample (where r = 0), the first
/// 5 / identification_gain s left out (e^−5 of r's rise), with the velocities smoothed as the identification smooths
/// them: in free motion r = F[Y](π − π̂) + noise, the model's torque error.
/// @throws std::invalid_argument if no sample is left after that
/// @param arm the nominal arm (the plant's)
/// @param detector the detector whose model (identified parameters if set) is scored
/// @param recordings collision-free runs, each a sequence of measured samples in time order
/// @param period the sample period of the recordings [s], > 0
/// @param spec the calibration (identification gain and smoothing)
/// @returns the RMS per joint [N·m], size n
model::JointVector ResidualTorqueRms(const model::Arm& arm, const observer::ObserverConfig& detector,
                                     const std::vector<std::vector<model::MeasuredState>>& recordings, double period,
                                     const CalibrationSpec& spec);

/// An identification from recordings alone and its check on held-out data.
struct RecordingIdentification {
  Eigen::VectorXd parameters;        ///< the identified π (fitted on the first part of each recording)
  model::JointVector rms_before;     ///< held-out ResidualTorqueRms with the prior model [N·m]
  model::JointVector rms_after;      ///< the same with the identified model [N·m]
  std::size_t fit_samples = 0;       ///< samples the fit used (settle included)
  std::size_t held_out_samples = 0;  ///< samples held out (settle included)
  /// True if the identified model lowers the held-out residual summed over
  /// the joints (|rms_after|² < |rms_before|²).
  bool Improves() const;
};

/// Identifies `detector`'s model of `arm` from collision-free recordings
/// without the commanded motion (a filtered momentum form on the measured q
/// and τ only): each recording's first 1 − spec.identification_held_out
/// fits, by IdentifyDynamicParameters with the regressor taken from those
/// samples themselves, velocities from central differences over
/// ±spec.identification_smoothing samples; the rest is held out and scored
/// with ResidualTorqueRms, prior against identified. The regressor then
/// carries the sensor noise that, in closed loop, the torque carries too:
/// the fit is biased where that correlation is not small against the
/// excitation (docs/theory/identification.md measures it on the Panda).
/// @throws std::invalid_argument for a held-out fraction outside (0, 1), no
///   recording of two samples or too short a held-out part
/// @throws std::runtime_error as IdentifyDynamicParameters
/// @param arm the nominal arm (the plant's)
/// @param detector the detector whose model is fitted (its configured model the prior)
/// @param recordings collision-free runs, each a sequence of measured samples in time order
/// @param period the sample period of the recordings [s], > 0
/// @param spec the calibration (held-out fraction, settle time and the identification's settings)
/// @returns the identified π and its held-out score
RecordingIdentification IdentifyFromRecordings(const model::Arm& arm, const observer::ObserverConfig& detector,
                                               const std::vector<std::vector<model::MeasuredState>>& recordings,
                                               double period, const CalibrationSpec& spec);

/// A fit from recordings that does not lower the held-out residual.
class IdentificationRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Calibration motions for a spatial arm (its constant-speed runs would
/// leave the joint limits): `count` minimum-jerk moves back and forth
/// between configurations inside the limits and above the floor
/// (RandomMinimumJerkMove, model/chain_motions.h), at `speed_fraction` of
/// the velocity limits, 1 s per move at least, 0.25 s dwell, the i-th drawn
/// from seed `seed + i`. Use them as CalibrationSpec::reversal_motions with
/// `speeds` empty.
/// @throws std::invalid_argument for a planar arm (it has no limits to draw in)
/// @throws std::runtime_error if no reachable move is found
/// @param arm a spatial arm (a chain with joint limits)
/// @param count the number of moves, ≥ 0
/// @param seed the seed of move 0 (move i: seed + i)
/// @param speed_fraction the fraction of each joint's velocity limit, in (0, 1]
/// @returns `count` moves
std::vector<model::Trajectory> ReachableCalibrationMoves(const model::Arm& arm, int count, std::uint64_t seed,
                                                         double speed_fraction = 0.3);

/// Calibration sinusoids for a spatial arm: the reversing motion of its
/// calibration (the planar arms calibrate on a sinusoid too). Each is a
/// RandomSinusoid (model/chain_motions.h) about a reachable centre, the i-th
/// drawn from seed `seed + i`.
struct CalibrationSinusoids {
  int count = 0;                    ///< sinusoids; 0: none
  std::uint64_t seed = 0;           ///< sinusoid i is drawn from seed + i
  double amplitude_fraction = 0.1;  ///< of each joint's range, in (0, 0.5]
  double min_frequency = 0.1;       ///< [Hz], > 0
  double max_frequency = 0.8;       ///< [Hz], ≥ min_frequency
  double speed_fraction = 0.3;      ///< of the joints' velocity limits, in (0, 1]
};

/// The sinusoids `spec` describes, for a spatial arm; append them to the
/// moves of ReachableCalibrationMoves in CalibrationSpec::reversal_motions.
/// @throws std::invalid_argument for a planar arm or parameters out of range
/// @throws std::runtime_error if no reachable centre is found
/// @param arm a spatial arm (a chain with joint limits)
/// @param spec how many sinusoids, their seed, amplitude, frequencies and speed
/// @returns spec.count sinusoids
std::vector<model::Trajectory> ReachableCalibrationSinusoids(const model::Arm& arm, const CalibrationSinusoids& spec);

/// What a calibration checks in its data besides fitting (the warnings of
/// Calibrate and CalibrateFromRecordings; docs/reference/safety.md):
///  - outlier windows: each run's samples after the settle in windows of
///    spec.block seconds (the Gumbel blocks); per window the peak of the
///    detector's statistic normalized by the fitted threshold (a band
///    detector: max_j |r_j − centre_j| / half-width_j; the GLR: g /
///    joint_limit), per joint for a band detector (each joint's band is set
///    by its own largest excursion). With at least kOutlierMinWindows
///    windows, a window whose peak exceeds kOutlierFactor × the median
///    window's peak and kOutlierMinPeak of the threshold is an outlier.
///    Under noise and model error alone a window's peak is an extreme of
///    about a thousand samples of one process, and the peaks of all windows
///    lie within a factor of about 2 of their median (a Gaussian residual:
///    3 to 4.5 σ; the GLR's χ²: a factor 1.6); a window 4 times above is
///    another process (a contact, a glitch, a jump in the data), and as the
///    band is set by the largest excursion, that window alone sets it. A
///    peak below kOutlierMinPeak of the threshold sets nothing (a GLR on
///    ideal sensors: its χ² floor is far above the data's statistic).
///  - the detectors' windows against the runs: a GLR run with fewer samples
///    than its baseline and longest window (L + W) never tests a full
///    window (every run so: refused); a settle shorter than L + W samples
///    fits on partly filled windows; with a target rate, a run shorter after
///    the settle than one block gives the Gumbel fit no maximum (fewer than
///    two maxima in all: refused).
///  - armed time: per detector, the fraction of the samples after the
///    settle on which its band is finite (a GLR whose windows restart at
///    every gap never is): below kMinArmedFraction the calibration is
///    refused (DetectorNotArmed), as a threshold fitted on a detector that
///    could not detect says nothing of it.
inline constexpr double kMinArmedFraction = 0.95;
inline constexpr double kOutlierFactor = 4.0;
inline constexpr double kOutlierMinPeak = 0.25;
inline constexpr std::size_t kOutlierMinWindows = 8;

/// A calibration whose detector was armed on less than kMinArmedFraction of
/// the samples after the settle; the message names the detector, the
/// fraction and the samples (cdi-calibrate: exit 7, nothing written).
class DetectorNotArmed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Calibrates the threshold for `setup.observers[index]` (setup's scenario,
/// seed and duration are replaced by the calibration runs).
/// @param setup the arm, sensor, plant and detectors (scenario, seed and duration are replaced)
/// @param index the observer calibrated, 0-based index into setup.observers
/// @param spec the calibration (runs, seeds, settle time, target rate, margin, identification)
/// @param warnings if not null, receives what the data check found (see kOutlierFactor), one sentence each
/// @returns the threshold, with the identified model if spec.identify_model
/// @throws std::out_of_range if `index` is not an observer of `setup`
/// @throws std::invalid_argument if no run has a sample after the settle time, spec.table_speed
///   is not one of the run speeds, or the detector's windows fit none of the runs (see kOutlierFactor)
observer::Threshold Calibrate(const ClosedLoopSetup& setup, std::size_t index, const CalibrationSpec& spec,
                              std::vector<std::string>* warnings = nullptr);

/// Calibrates every observer of `setup` from the same runs (the observers do
/// not act on the loop, so element i equals Calibrate(setup, i, spec)).
/// @param setup the arm, sensor, plant and detectors (scenario, seed and duration are replaced)
/// @param spec the calibration (runs, seeds, settle time, target rate, margin, identification)
/// @returns one threshold per observer of `setup`
/// @throws std::invalid_argument if no run has a sample after the settle time, or spec.table_speed
///   is not one of the run speeds
std::vector<observer::Threshold> CalibrateAll(const ClosedLoopSetup& setup, const CalibrationSpec& spec);

/// Calibrates every observer of `setup` for each false-alarm rate of
/// `rates_per_hour` [1/h] from one set of calibration runs, one
/// identification and one pass of the detectors: element [t][i] equals
/// CalibrateAll(setup, spec′)[i] with spec′.target_rate_per_hour =
/// rates_per_hour[t] (the rates only set the extreme-value level; the runs,
/// the identified model and the margin-rule band they scale are the same).
/// @param setup the arm, sensor, plant and detectors (its scenario, seed and
///        duration are replaced by the calibration runs)
/// @param spec the calibration; its own target_rate_per_hour is not used
/// @param rates_per_hour target rates, each > 0 [1/h]
/// @returns thresholds[t][i] for rate t and observer i
/// @throws std::invalid_argument for an empty list or a rate ≤ 0
std::vector<std::vector<observer::Threshold>> CalibrateAllAtRates(const ClosedLoopSetup& setup,
                                                                  const CalibrationSpec& spec,
                                                                  const std::vector<double>& rates_per_hour);

/// Calibrates every observer from recorded collision-free samples (a lab's
/// own recordings, e.g. imported with cdi-import): with spec.identify_model
/// each detector's model is first identified from the recordings
/// (IdentifyFromRecordings, once per distinct prior model) and kept only if
/// it lowers the held-out residual; then each recording is run through the
/// observers as cdi-observer would, with that model (or, without
/// identify_model, their configured one); constant r0 (a recording has no
/// known period), the rest as above; `settle` counts from each recording's
/// first sample.
/// @param fits if not null, receives each observer's identification (empty
///   without identify_model)
/// @param warnings if not null, receives what the data check found (see
///   kOutlierFactor; runs are named "recording k", 1-based), one sentence each
/// @throws IdentificationRefused if an identified model does not lower the
///   held-out residual (the message gives it per joint, before and after)
/// @param arm the nominal arm
/// @param observers the detectors calibrated
/// @param recordings collision-free runs, each a sequence of measured samples in time order
/// @param period the nominal sample period of the recordings [s], > 0 (the samples are
///   integrated over their true intervals)
/// @param spec the calibration (settle time, target rate, margin, identification)
/// @param armed_fractions if not null, receives per observer the fraction of the samples after
///   the settle on which it was armed (see kMinArmedFraction)
/// @returns one threshold per observer
/// @throws std::invalid_argument without a recording, or when a detector's windows fit none of them
/// @throws DetectorNotArmed if a detector was armed on less than kMinArmedFraction of them
std::vector<observer::Threshold> CalibrateFromRecordings(
    const model::Arm& arm, const std::vector<observer::ObserverConfig>& observers,
    const std::vector<std::vector<model::MeasuredState>>& recordings, double period, const CalibrationSpec& spec,
    std::vector<RecordingIdentification>* fits = nullptr, std::vector<std::string>* warnings = nullptr,
    std::vector<double>* armed_fractions = nullptr);

/// The level x a χ² variable with `dof` degrees of freedom exceeds with
/// probability p (exact for even dof, Wilson–Hilferty for odd).
/// @param dof the degrees of freedom, ≥ 1
/// @param p the exceedance probability, in (0, 1)
/// @returns x with P(χ²_dof > x) = p
/// @throws std::invalid_argument for dof < 1 or p outside (0, 1)
double ChiSquareLevel(int dof, double p);

/// The level a Gumbel law fitted (method of moments) to `block_maxima`
/// exceeds with probability `p` per block: μ − β ln(−ln(1 − p)).
/// @param block_maxima the maxima of equal blocks, at least 2
/// @param p the exceedance probability per block, in (0, 1)
/// @returns the level
/// @throws std::invalid_argument for fewer than 2 maxima or p outside (0, 1)
double GumbelLevel(const std::vector<double>& block_maxima, double p);

}  // namespace cdi::sim
