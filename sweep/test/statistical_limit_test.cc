// The statistical limit (statistical_limit.h) against its analytic form and
// against a Monte Carlo run of the clairvoyant matched filter it stands for.
#include "cdi/sweep/statistical_limit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

namespace cdi::sweep {

using plant::SensorProfile;
namespace {

double Q(double z) { return 0.5 * std::erfc(z / std::sqrt(2.0)); }

TEST(StatisticalLimit, ThresholdGivesThePerSampleFalseAlarmProbability) {
  // 1 per hour at 1 kHz: α = 1/3.6e6; z ≈ 5.0 (docs/theory/statistical-limit.md).
  const double z = MatchedFilterThreshold(1.0, 1000.0);
  EXPECT_NEAR(Q(z) * 3.6e6, 1.0, 1e-9);
  EXPECT_NEAR(z, 5.0, 0.02);
  for (double rate : {1e4, 10.0, 0.1}) {
    EXPECT_NEAR(Q(MatchedFilterThreshold(rate, 1000.0)) * 3.6e6 / rate, 1.0, 1e-9) << rate;
  }
  EXPECT_GT(MatchedFilterThreshold(0.1, 1000.0), MatchedFilterThreshold(1.0, 1000.0));
  EXPECT_EQ(MatchedFilterThreshold(3.6e6 * 1000.0, 1000.0), 0.0);  // α ≥ 1/2
}

TEST(StatisticalLimit, EncoderNoiseIsWhiteNoisePlusUniformQuantization) {
  SensorProfile p;
  EXPECT_EQ(EncoderNoiseStd(p), 0.0);
  p.encoder_counts_per_rev = 1 << 18;
  p.position_noise_std = 5e-6;
  const double delta = 2 * M_PI / (1 << 18);
  EXPECT_NEAR(EncoderNoiseStd(p), std::sqrt(25e-12 + delta * delta / 12), 1e-18);
  EXPECT_NEAR(EncoderNoiseStd(p), 8.5e-6, 0.1e-6);  // docs/theory/statistical-limit.md
  EXPECT_EQ(EncoderBoundStd(p), 5e-6);              // the strict bound: no quantization
}

TEST(StatisticalLimit, ConstantSignalReachesTheThresholdAtTheAnalyticSample) {
  // Δ_k = c from the onset: SNR after K + 1 samples is c √(K+1) / σ, so the
  // first K with SNR ≥ z is ⌈(zσ/c)²⌉ − 1 samples after the onset.
  const double sigma = 1e-5, c = 3.1e-6;
  std::vector<double> t;
  std::vector<Eigen::VectorXd> d;
  for (int k = 0; k < 2000; ++k) {
    t.push_back(k * 1e-3);
    d.push_back(Eigen::VectorXd::Constant(1, k < 100 ? 0.0 : c));
  }
  const std::vector<double> z{3.0, 5.0, 40.0};
  const std::vector<std::optional<double>> T = LimitDelays(t, d, 100, sigma, z);
  for (std::size_t i = 0; i < 2; ++i) {
    const double samples = std::ceil(std::pow(z[i] * sigma / c, 2) - 1e-9) - 1;
    ASSERT_TRUE(T[i].has_value()) << z[i];
    EXPECT_NEAR(*T[i], samples * 1e-3, 1e-12) << z[i];
  }
  EXPECT_FALSE(T[2].has_value());  // not within the 1900 samples after the onset
  // Noise-free: the first sample that moved at all.
  d[100].setZero();
  d[101] = Eigen::VectorXd::Constant(1, 1e-9);
  EXPECT_NEAR(LimitDelays(t, d, 100, 0.0, {5.0})[0].value_or(-1.0), 1e-3, 1e-12);
}

// A push rising over T_r and holding moves the readings, once the servo has
// turned the torque into a deflection, as Δ(t) = a·min(t − t0, T_r) (slope a
// [rad/s]). A ramp sampled every dt: after the samples k = 0..m the
// matched filter's SNR² is Σ (a k dt)² / σ² = (a dt/σ)² m(m+1)(2m+1)/6, so
// the delay is m* dt for the least m* with m*(m*+1)(2m*+1)/6 ≥ (zσ / (a dt))²;
// for many samples Σ ≈ a² T³ / (3 dt), T* = (3 dt z² σ² / a²)^{1/3}
// (relative error ≈ 1/(2m*) for the sum's lower terms, one sample for the
// rounding), so a ramp 8 times slower is found 4 times later. Ramp and hold
// with T_r < T*: the ramp gives a² T_r³/(3 dt) and every sample after it
// (a T_r)², T* = T_r + dt (z²σ² − a² T_r³/(3 dt)) / (a T_r)².
TEST(StatisticalLimit, RampAndHoldReachesTheThresholdAtTheAnalyticDelay) {
  const double sigma = 1e-5, dt = 1e-3, z = 5.0;
  auto delay = [&](double a, double rise) {
    std::vector<double> t;
    std::vector<Eigen::VectorXd> d;
    for (int k = 0; k < 3000; ++k) {
      t.push_back(k * dt);
      const double since = (k - 10) * dt;  // onset at sample 10
      d.push_back(Eigen::VectorXd::Constant(1, k < 10 ? 0.0 : a * std::min(since, rise)));
    }
    return LimitDelays(t, d, 10, sigma, {z})[0];
  };
  for (double a : {2e-4, 2.5e-5}) {
    SCOPED_TRACE(a);
    const std::optional<double> T = delay(a, 100.0);  // a ramp through the whole run
    ASSERT_TRUE(T.has_value());
    const double target = std::pow(z * sigma / (a * dt), 2);
    int m = 0;
    while (m * (m + 1.0) * (2.0 * m + 1.0) / 6.0 < target) ++m;
    EXPECT_NEAR(*T, m * dt, 1e-12);
    const double continuous = std::cbrt(3.0 * dt * z * z * sigma * sigma / (a * a));
    EXPECT_NEAR(*T, continuous, continuous / (2.0 * m) + dt);
  }
  EXPECT_NEAR(*delay(2.5e-5, 100.0) / *delay(2e-4, 100.0), 4.0, 0.1);  // T* ∝ a^{-2/3}
  const double a = 2e-4, rise = 0.02;
  const double hold =
      rise + dt * (z * z * sigma * sigma - a * a * std::pow(rise, 3) / (3.0 * dt)) / std::pow(a * rise, 2);
  ASSERT_GT(hold, rise);
  const std::optional<double> T = delay(a, rise);
  ASSERT_TRUE(T.has_value());
  // The ramp's sum over its 20 samples is ≈ 3/(2·20) above its integral: under a sample of the hold.
  EXPECT_NEAR(*T, hold, 2 * dt);
  EXPECT_GT(*T, *delay(a, 100.0));  // holding is found later than rising on
}

TEST(StatisticalLimit, ClairvoyantMatchedFilterHasTheStatedErrorRates) {
  // The test the limit describes: s = Σ Δ_k y_k / (σ‖Δ‖) over the samples to
  // the limit, y = Δ + noise. Under noise alone s ~ N(0, 1): P(s > z) = α;
  // at the limit SNR ≥ z, so the detection probability is ≥ 1/2 (and below
  // one more sample's worth). 200 000 trials: 3σ of the estimates ≈ 0.0034.
  const double sigma = 8.5e-6;
  std::vector<double> t;
  std::vector<Eigen::VectorXd> d;
  for (int k = 0; k < 50; ++k) {
    t.push_back(k * 1e-3);
    const double s = k * 1e-3;
    d.push_back(Eigen::Vector2d(4e-3 * s * s, 1.1e-2 * s * s));  // M⁻¹τ_e t²/2, case-A-like
  }
  const double rate = 0.05 * 3600.0 * 1000.0;  // [1/h]: α = 0.05 per sample, so the noise-only rate is measurable
  const double z = MatchedFilterThreshold(rate, 1000.0);
  const std::optional<double> reached = LimitDelays(t, d, 0, sigma, {z})[0];
  ASSERT_TRUE(reached.has_value());
  const double T = *reached;
  ASSERT_GT(T, 0.0);
  const auto last = static_cast<std::size_t>(std::lround(T / 1e-3));
  double norm2 = 0;
  for (std::size_t k = 0; k <= last; ++k) norm2 += d[k].squaredNorm();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, sigma);
  int alarms = 0, hits = 0;
  const int trials = 200000;
  for (int i = 0; i < trials; ++i) {
    double s0 = 0, s1 = 0;
    for (std::size_t k = 0; k <= last; ++k) {
      for (int j = 0; j < 2; ++j) {
        const double noise = n(rng);
        s0 += d[k][j] * noise;
        s1 += d[k][j] * (d[k][j] + noise);
      }
    }
    alarms += s0 / (sigma * std::sqrt(norm2)) > z;
    hits += s1 / (sigma * std::sqrt(norm2)) > z;
  }
  EXPECT_NEAR(static_cast<double>(alarms) / trials, 0.05, 0.004);
  const double snr = std::sqrt(norm2) / sigma;
  EXPECT_GE(snr, z);
  EXPECT_NEAR(static_cast<double>(hits) / trials, 1.0 - Q(z - snr), 0.004);
  EXPECT_GE(static_cast<double>(hits) / trials, 0.5 - 0.004);
}

}  // namespace
}  // namespace cdi::sweep
