// The sample-time analysis: the interval histogram's quantiles, the nominal
// period of regular, rounded and jittered time columns with gaps and bursts,
// the whole-Hz rule, and the steps of a gap and a burst.
#include "cdi/recording/sample_times.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace cdi::recording {
namespace {

IntervalHistogram Intervals(const std::vector<double>& times) {
  IntervalHistogram h;
  for (std::size_t k = 1; k < times.size(); ++k) h.Add(times[k] - times[k - 1]);
  return h;
}

TEST(IntervalHistogram, EqualIntervalsGiveThemExactly) {
  IntervalHistogram h;
  for (int k = 0; k < 100; ++k) h.Add(0.004);
  EXPECT_EQ(h.total(), 100);
  EXPECT_DOUBLE_EQ(h.Quantile(0.01), 0.004);  // the mean of a bin: to the rounding of its sum
  EXPECT_DOUBLE_EQ(h.Quantile(0.5), 0.004);
  EXPECT_EQ(h.largest(), 0.004);
  EXPECT_DOUBLE_EQ(NominalInterval(h), 0.004);
  EXPECT_EQ(NominalRate(NominalInterval(h)), 250.0);  // exactly: the whole number of Hz
}

TEST(IntervalHistogram, QuantilesAreWithinTheBinWidth) {
  // 1 to 2 ms, evenly: the p-quantile is 1 + p ms; a bin spans 0.115 %.
  IntervalHistogram h;
  for (int k = 0; k < 10000; ++k) h.Add(1e-3 * (1.0 + (k + 0.5) / 10000.0));
  for (const double p : {0.01, 0.25, 0.5, 0.99}) {
    EXPECT_NEAR(h.Quantile(p), 1e-3 * (1.0 + p), 1.2e-3 * 1e-3 * (1.0 + p)) << p;
  }
  EXPECT_EQ(h.largest(), 1e-3 * (1.0 + 9999.5 / 10000.0));
  EXPECT_EQ(IntervalHistogram().Quantile(0.5), 0.0);  // nothing counted
}

TEST(NominalInterval, JitteredTimesWithAGapGiveTheirPeriod) {
  // A 1 kHz logger: each time off its grid by up to ±0.1 ms, and 300 cycles lost.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jitter(-1e-4, 1e-4);
  std::vector<double> times;
  for (int k = 0; k < 20000; ++k) {
    if (k < 5000 || k >= 5300) times.push_back(k * 1e-3 + jitter(rng));
  }
  const IntervalHistogram h = Intervals(times);
  // The mean of every interval holds the gap too (1.5 % long): not the period.
  const double mean = (times.back() - times.front()) / static_cast<double>(times.size() - 1);
  EXPECT_GT(std::abs(1.0 / mean - 1000.0), 10.0);
  // The intervals within 25 % of the median are every one but the gap: their
  // jitter cancels from one to the next.
  EXPECT_NEAR(NominalRate(NominalInterval(h)), 1000.0, 0.05);
  EXPECT_GT(h.Quantile(0.99) - h.Quantile(0.01), 2e-4);  // the intervals themselves vary by ±0.2 ms
}

TEST(NominalRate, TimesRoundedToAMicrosecondGiveTheWholeRate) {
  // 3 kHz: intervals of 333 and 334 µs as the logger rounds them.
  std::vector<double> times;
  for (int k = 0; k < 60000; ++k) times.push_back(std::round(k * 1e6 / 3000.0) * 1e-6);
  const IntervalHistogram h = Intervals(times);
  EXPECT_NE(h.Quantile(0.01), h.Quantile(0.99));
  EXPECT_EQ(NominalRate(NominalInterval(h)), 3000.0);
}

TEST(NominalRate, ARateAwayFromAWholeNumberStays) {
  EXPECT_NEAR(NominalRate(1.0 / 999.7), 999.7, 1e-9);           // 300 ppm from 1000
  EXPECT_EQ(NominalRate(1.0 / (1000.0 * (1 + 5e-7))), 1000.0);  // 0.5 ppm: 1000
  EXPECT_NEAR(NominalRate(2.5), 0.4, 1e-15);                    // below 1 Hz: never rounded to 0
}

TEST(SampleTimes, AGapSkipsStepsAndABurstTakesTheNext) {
  const double dt = 1e-3;
  EXPECT_EQ(ClassifyInterval(1e-3, dt), IntervalKind::kRegular);
  EXPECT_EQ(ClassifyInterval(1.49e-3, dt), IntervalKind::kRegular);
  EXPECT_EQ(ClassifyInterval(1.51e-3, dt), IntervalKind::kGap);
  EXPECT_EQ(ClassifyInterval(0.49e-3, dt), IntervalKind::kBurst);
  EXPECT_EQ(StepOf(-1, 0.0, dt), 0);
  EXPECT_EQ(StepOf(0, 1.1e-3, dt), 1);
  EXPECT_EQ(StepOf(1, 9.2e-3, dt), 9);     // a gap of 8 periods: steps 2..8 skipped
  EXPECT_EQ(StepOf(9, 9.3e-3, dt), 10);    // a burst: the next step, ahead of its time
  EXPECT_EQ(StepOf(10, 10.4e-3, dt), 11);  // one step ahead of its time from then on
  EXPECT_EQ(StepOf(11, 12.4e-3, dt), 12);  // until a longer interval
}

}  // namespace
}  // namespace cdi::recording
