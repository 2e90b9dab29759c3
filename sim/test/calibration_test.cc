// The extreme-value level of the calibration (cdi::GumbelLevel) against a
// Gumbel law it should recover and against χ² block maxima.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cdi/sim/calibration.h"

namespace cdi {
namespace {

TEST(GumbelLevel, RecoversTheQuantileOfAGumbelLaw) {
  // Gumbel(μ = 3, β = 2) by inversion; the level exceeded with p = 1e-3 is
  // μ − β ln(−ln(1 − p)) = 16.8. 20 000 maxima: moments to ≈ 1 %, the
  // extrapolated level to ≈ 2 %.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> x;
  for (int i = 0; i < 20000; ++i) x.push_back(3.0 - 2.0 * std::log(-std::log(u(rng))));
  EXPECT_NEAR(GumbelLevel(x, 1e-3), 3.0 - 2.0 * std::log(-std::log1p(-1e-3)), 0.35);
  EXPECT_THROW(GumbelLevel({1.0}, 0.5), std::invalid_argument);
}

TEST(GumbelLevel, ChiSquareBlockMaximaGiveTheRightExceedanceRate) {
  // Maxima of 1000 χ²₂ samples per block (exponential tail: the Gumbel
  // domain). Fit on 200 blocks, then count exceedances of the level for
  // p = 0.01 per block on 20 000 fresh blocks: 200 ± 3·14 expected; the
  // moment fit on 200 maxima adds ≈ 25 % to the rate, so 100–300.
  std::mt19937_64 rng(5);
  std::exponential_distribution<double> half(0.5);  // χ²₂ = Exp(1/2)
  auto block = [&] {
    double m = 0;
    for (int k = 0; k < 1000; ++k) m = std::max(m, half(rng));
    return m;
  };
  std::vector<double> fit;
  for (int i = 0; i < 200; ++i) fit.push_back(block());
  const double level = GumbelLevel(fit, 0.01);
  int over = 0;
  for (int i = 0; i < 20000; ++i) over += block() > level;
  EXPECT_GT(over, 100);
  EXPECT_LT(over, 300);
}

}  // namespace
}  // namespace cdi
