#pragma once
/// @file
/// The sample times of a recording as a real controller logs them: any
/// strictly increasing times, with jitter, gaps (lost cycles) and bursts.
/// The intervals between rows go into a log-spaced histogram (memory
/// independent of the number of rows); the nominal period Δ̄ is the mean of
/// the intervals within 25 % of their median, and each row's step follows
/// from its time and Δ̄ (docs/guides/recording.md, Sample times).

#include <cstdint>
#include <vector>

namespace cdi::recording {

/// The intervals between a recording's rows, in a log-spaced histogram:
/// kBinsPerDecade bins per decade from kMinInterval to kMaxInterval, each
/// with its count and the sum of its intervals, so that a quantile is the
/// mean of the intervals in its bin (within 0.12 % of the exact quantile;
/// when they are all equal, their value to the rounding of the bin's sum).
class IntervalHistogram {
 public:
  static constexpr int kBinsPerDecade = 2000;
  static constexpr double kMinInterval = 1e-7;  ///< the smallest interval told apart [s]
  static constexpr double kMaxInterval = 1e5;   ///< the largest interval told apart [s]

  IntervalHistogram();

  /// Counts one interval.
  /// @param dt an interval [s] > 0 (clamped into [kMinInterval, kMaxInterval])
  void Add(double dt);
  /// The p-quantile of the intervals counted: the mean interval of the bin
  /// holding it.
  /// @param p the probability, 0 < p ≤ 1
  /// @returns the quantile [s]; 0 before any interval
  double Quantile(double p) const;
  /// The mean of the intervals within [1 − rel, 1 + rel] × center (the bins
  /// whose mean lies there).
  /// @param center the middle of the range [s]
  /// @param rel its half-width relative to `center`
  /// @returns the mean [s]; `center` if no interval lies there
  double MeanNear(double center, double rel) const;
  /// The number of intervals counted.
  long total() const { return total_; }
  /// The largest interval counted [s] (0 before any).
  double largest() const { return largest_; }

 private:
  std::vector<long> count_;
  std::vector<double> sum_;
  long total_ = 0;
  double largest_ = 0.0;
};

/// The nominal period Δ̄ of a recording: the mean of its intervals within
/// 25 % of their median. Timestamps rounded to a microsecond, or jittered,
/// average out; gaps and bursts are left out; a regular recording gives its
/// period exactly.
/// @param intervals every interval between the recording's rows (at least one)
/// @returns Δ̄ [s]
double NominalInterval(const IntervalHistogram& intervals);

/// The nominal rate of a nominal period: 1/Δ̄, taken as the whole number of
/// Hz when it is within 1 ppm of one.
/// @param nominal_interval Δ̄ [s] > 0
/// @returns the rate [Hz]
double NominalRate(double nominal_interval);

/// What an interval between two rows is, against the nominal period Δ̄.
enum class IntervalKind {
  kRegular,  ///< within [0.5, 1.5] Δ̄
  kGap,      ///< longer than 1.5 Δ̄: lost cycles
  kBurst,    ///< shorter than 0.5 Δ̄: rows closer than a period
};

/// Classifies an interval.
/// @param interval the time between two rows [s]
/// @param period the nominal period Δ̄ [s] > 0
/// @returns kGap above 1.5 Δ̄, kBurst below 0.5 Δ̄, else kRegular
IntervalKind ClassifyInterval(double interval, double period);

/// The step of a row: one step per nominal period, k = max(k_prev + 1,
/// round(t / Δ̄)); a gap skips steps, a burst takes the next step.
/// @param previous the step of the row before (−1 before the first row)
/// @param time the row's time since the first row's [s] ≥ 0
/// @param period the nominal period Δ̄ [s] > 0
/// @returns the row's step, > `previous`
std::int64_t StepOf(std::int64_t previous, double time, double period);

}  // namespace cdi::recording
