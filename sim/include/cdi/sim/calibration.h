#pragma once
/// @file
/// Threshold calibration (paper eq. 15): collision-free runs of the
/// constant-velocity family at several speeds give
///  - r0: a constant per joint (mean residual), or a table r0(t) along one
///    calibrated trajectory (mean over the seeds, periodic when the motion is);
///  - K4: the speed coefficient, a least-squares line over the speeds —
///    widened band: of the envelope max|r − r0| against |q̇|; shifted band:
///    of r − r0 against |q̇| (the band's centre moves with speed);
///  - K5: the largest remaining excursion, × (1 + margin) + margin_abs.
/// Joint tests (the GLR): r0 = 0 and Threshold::joint_limit = the largest
/// statistic after the settle × (1 + margin), or the target-rate level.
/// The seeds used here must differ from those of any evaluation.

#include <cstdint>
#include <vector>

#include "cdi/sim/closed_loop.h"

namespace cdi {

struct CalibrationSpec {
  std::vector<double> speeds{0.5, 1.0, 2.0, 3.0};  ///< both joints [rad/s]
  std::vector<std::uint64_t> seeds{101, 102};      ///< sensor noise seeds
  double duration = 8.0;        ///< per run [s]
  double settle = 1.5;          ///< start-up skipped, and no detection before it [s]
                                ///< (first order K_O = 5/s: e^{−7.5} of the transient left)
  double margin = 0.2;          ///< relative margin on K5
  double margin_abs = 0.02;     ///< [N·m]
  BandMode mode = BandMode::kWidened;
  /// > 0: build an r0 table along the run at this speed (period 2π/speed);
  /// the band then fits that trajectory only.
  double table_speed = 0.0;
  double table_step = 0.005;    ///< table spacing [s]
  /// > 0: set the threshold for this false-alarm rate [1/h] instead of by
  /// the margins: per run, the maxima over blocks of `block` seconds of the
  /// detector's normalized statistic u (band detectors: max_j |r_j − centre_j|
  /// / half-width_j of the margin-rule band; the GLR: g) are fitted with a
  /// Gumbel law (method of moments), and the level u* it exceeds at that
  /// rate scales the band's K4 and K5 (the GLR: its limit is u*). Extreme-
  /// value statistics of the excursion, not its largest value seen.
  double target_rate_per_hour = 0.0;
  double block = 1.0;           ///< [s]
  /// Motions with velocity reversals (e.g. sinusoids), run with the same
  /// seeds. Non-empty: before the threshold is fitted, the detectors' model
  /// friction is corrected per joint from them (model-error compensation
  /// fitted on some motions, DESIGN.md §9): a first-order momentum observer
  /// (K_O = friction_fit_gain) with the detectors' model runs over them, and
  /// per joint its residual is regressed on the same first-order filter F
  /// of the model friction τ̂_f(q̇_ref) and of the rigid-body torque τ̂_dyn =
  /// M̂q̈_ref + Ĉq̇_ref + ĝ along the reference, r_j ≈ a_j + b_j F[τ̂_f]_j +
  /// c_j F[τ̂_dyn]_j: the friction error shows as b_j τ̂_f (model friction
  /// τ̂_f, true (1 − b_j) τ̂_f), so correction_j = 1 − b_j; a mass error of
  /// the model scales M, C and g alike and goes into c_j. At constant speed
  /// friction is constant and cannot be told from an offset, hence motions
  /// that reverse. The threshold is then fitted on every calibration motion
  /// (constant speeds and these) with the corrected model, and carries the
  /// correction (Threshold::friction_correction).
  std::vector<Trajectory> reversal_motions;
  double friction_fit_gain = 20.0;  ///< K_O of the fitting observer [1/s]
};

/// Closed-loop runs a calibration simulates: the constant speeds and the
/// reversal motions per seed, and the reversal motions once more for the
/// friction fit.
inline std::size_t CalibrationRunCount(const CalibrationSpec& spec) {
  return (spec.speeds.size() + 2 * spec.reversal_motions.size()) * spec.seeds.size();
}

/// The per-joint friction correction (see CalibrationSpec::reversal_motions)
/// for the model of `setup.observers[0]`; empty without reversal motions.
JointVector FitFrictionCorrection(const ClosedLoopSetup& setup, const CalibrationSpec& spec);

/// Calibrates the threshold for `setup.observers[index]` (setup's scenario,
/// seed and duration are replaced by the calibration runs).
Threshold Calibrate(const ClosedLoopSetup& setup, std::size_t index, const CalibrationSpec& spec);

/// Calibrates every observer of `setup` from the same runs (the observers do
/// not act on the loop, so element i equals Calibrate(setup, i, spec)).
std::vector<Threshold> CalibrateAll(const ClosedLoopSetup& setup, const CalibrationSpec& spec);

/// Calibrates every observer from recorded collision-free samples (a lab's
/// own recordings, e.g. imported with cdi-import): each recording is run
/// through the observers as cdi-observer would; constant r0 (a recording has
/// no known period), the rest as above; `settle` counts from each
/// recording's first sample.
std::vector<Threshold> CalibrateFromRecordings(const ArmModel& arm, const std::vector<ObserverConfig>& observers,
                                               const std::vector<std::vector<MeasuredState>>& recordings,
                                               double period, const CalibrationSpec& spec);

/// The level a Gumbel law fitted (method of moments) to `block_maxima`
/// exceeds with probability `p` per block: μ − β ln(−ln(1 − p)).
double GumbelLevel(const std::vector<double>& block_maxima, double p);

}  // namespace cdi
