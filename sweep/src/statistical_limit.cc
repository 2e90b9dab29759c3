#include "cdi/sweep/statistical_limit.h"

#include <cmath>

namespace cdi::sweep {

using plant::SensorProfile;

double EncoderNoiseStd(const SensorProfile& p) {
  const double delta = p.encoder_counts_per_rev > 0 ? 2.0 * M_PI / p.encoder_counts_per_rev : 0.0;
  return std::sqrt(p.position_noise_std * p.position_noise_std + delta * delta / 12.0);
}

double EncoderBoundStd(const SensorProfile& p) { return p.position_noise_std; }

double MatchedFilterThreshold(double rate_per_hour, double sample_rate) {
  const double alpha = rate_per_hour / (3600.0 * sample_rate);
  if (alpha >= 0.5) return 0.0;
  // Solve Q(z) = ½ erfc(z/√2) = α by bisection: Q is monotone, z in [0, 40).
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(mid / std::sqrt(2.0)) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::vector<std::optional<double>> LimitDelays(const std::vector<double>& t, const std::vector<Eigen::VectorXd>& delta,
                                               std::size_t onset, double sigma, const std::vector<double>& z) {
  std::vector<std::optional<double>> out(z.size());
  constexpr double kVisible = 1e-12;  // [rad], noise-free sensors
  double energy = 0.0;                // Σ ‖Δy‖² / σ²
  for (std::size_t k = onset; k < t.size() && k < delta.size(); ++k) {
    const double d2 = delta[k].squaredNorm();
    bool all = true;
    for (std::size_t i = 0; i < z.size(); ++i) {
      if (out[i]) continue;
      bool reached;
      if (sigma > 0.0) {
        reached = std::sqrt(energy + d2 / (sigma * sigma)) >= z[i];
      } else {
        reached = delta[k].cwiseAbs().maxCoeff() > kVisible;
      }
      if (reached) out[i] = t[k] - t[onset];
      all = all && out[i].has_value();
    }
    if (sigma > 0.0) energy += d2 / (sigma * sigma);
    if (all) break;
  }
  return out;
}

}  // namespace cdi::sweep
