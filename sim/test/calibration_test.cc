// The extreme-value level of the calibration (cdi::GumbelLevel) against a
// Gumbel law it should recover and against χ² block maxima.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "cdi/sim/calibration.h"
#include "test_arms.h"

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


TEST(FrictionCorrection, RecoversTheModelsFrictionErrorFromAReversingMotion) {
  // A detector model whose friction is 0.8 × the plant's, and one with 1.2 ×,
  // both with the +3 % mass of every detector here; ideal sensors. The
  // correction that makes the model's friction the plant's is 1/0.8 = 1.25
  // and 1/1.2 = 0.833. The fit is a regression of a first-order residual on
  // the filtered model friction along the reference: the mass error leaks in
  // through the acceleration (±3 % of M q̈, ≈ 0.4 N·m peak against a friction
  // of ±0.5 N·m here), and the tracking error (q̇ ≠ q̇_ref near reversals),
  // so 4 % of the correction, not the integrator accuracy.
  for (const char* arm_name : {"rigid", "flexible"}) {
    const ArmModel arm = std::string(arm_name) == "rigid" ? test::RigidArm() : test::FlexibleArm();
    for (double scale : {0.8, 1.2}) {
      ClosedLoopSetup s;
      s.arm = arm;
      s.tracking = LoadTrackingGains(test::SourcePath("config/controllers/tracking.yaml"), 2);
      ObserverConfig o = LoadObserverConfig(test::SourcePath("config/observers/second_order.yaml"), 2);
      o.model_friction_scale = scale;
      s.observers = {o};
      CalibrationSpec spec;
      spec.seeds = {101};
      spec.duration = 6.0;
      Trajectory sine;
      sine.kind = Trajectory::Kind::kSinusoid;
      sine.q0 = (JointVector(2) << 0.3, -0.2).finished();
      sine.amplitude = (JointVector(2) << 0.5, 0.9).finished();
      sine.frequency = (JointVector(2) << 0.7, 0.3).finished();
      EXPECT_EQ(FitFrictionCorrection(s, spec).size(), 0);  // no reversal motion: none
      spec.reversal_motions = {sine};
      const JointVector c = FitFrictionCorrection(s, spec);
      ASSERT_EQ(c.size(), 2);
      for (int j = 0; j < 2; ++j) {
        EXPECT_NEAR(c[j], 1.0 / scale, 0.01 / scale) << arm_name << " scale " << scale << " joint " << j;
      }
      std::printf("%s, model friction x %.1f: correction %.4f %.4f (exact %.4f)\n", arm_name, scale, c[0], c[1],
                  1.0 / scale);
    }
  }
}

}  // namespace
}  // namespace cdi
