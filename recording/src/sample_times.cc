#include "cdi/recording/sample_times.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace cdi::recording {

IntervalHistogram::IntervalHistogram()
    : count_(static_cast<std::size_t>(kBinsPerDecade * std::log10(kMaxInterval / kMinInterval)) + 1, 0),
      sum_(count_.size(), 0.0) {}

void IntervalHistogram::Add(double dt) {
  const double x = std::log10(std::max(dt, kMinInterval) / kMinInterval) * kBinsPerDecade;
  const std::size_t b = std::min(count_.size() - 1, static_cast<std::size_t>(x));
  ++count_[b];
  sum_[b] += dt;
  ++total_;
  largest_ = std::max(largest_, dt);
}

double IntervalHistogram::Quantile(double p) const {
  const long rank = std::max<long>(1, static_cast<long>(std::ceil(p * static_cast<double>(total_))));
  long seen = 0;
  for (std::size_t b = 0; b < count_.size(); ++b) {
    seen += count_[b];
    if (seen >= rank) return sum_[b] / static_cast<double>(count_[b]);
  }
  return largest_;
}

double IntervalHistogram::MeanNear(double center, double rel) const {
  long n = 0;
  double sum = 0.0;
  for (std::size_t b = 0; b < count_.size(); ++b) {
    if (count_[b] == 0) continue;
    const double mean = sum_[b] / static_cast<double>(count_[b]);
    if (mean >= (1.0 - rel) * center && mean <= (1.0 + rel) * center) {
      n += count_[b];
      sum += sum_[b];
    }
  }
  return n > 0 ? sum / static_cast<double>(n) : center;
}

double NominalInterval(const IntervalHistogram& intervals) { return intervals.MeanNear(intervals.Quantile(0.5), 0.25); }

double NominalRate(double nominal_interval) {
  const double rate = 1.0 / nominal_interval;
  const double whole = std::round(rate);
  return whole >= 1.0 && std::abs(rate - whole) <= 1e-6 * rate ? whole : rate;  // a regular recording's rate
}

IntervalKind ClassifyInterval(double interval, double period) {
  if (interval > 1.5 * period) return IntervalKind::kGap;
  if (interval < 0.5 * period) return IntervalKind::kBurst;
  return IntervalKind::kRegular;
}

std::int64_t StepOf(std::int64_t previous, double time, double period) {
  return std::max<std::int64_t>(previous + 1, std::llround(time / period));
}

}  // namespace cdi::recording
