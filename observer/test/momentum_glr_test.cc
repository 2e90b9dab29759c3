// The windowed GLR on the twice-integrated momentum balance against its
// analytic behaviour: a step of τ_e aligned with a window is estimated
// exactly; under encoder noise alone the statistic is χ² with n dof.
#include "cdi/observer/momentum_glr.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <random>

#include "cdi/model/arm_dynamics.h"
#include "test_arm_sim.h"

namespace cdi::observer {

using model::ArmModel;
using model::JointFlexibility;
using model::JointMatrix;
using model::JointVector;
using model::LinkParameters;
using model::MassMatrix;
using model::MeasuredState;
using test::AtRest;
using test::Simulate;
using test::TestArm;
namespace {

// Samples carry "torque over the period that ended here": shift by one.
void Feed(MomentumGlr* glr, const std::vector<MeasuredState>& xs, std::vector<double>* g = nullptr) {
  for (std::size_t k = 0; k < xs.size(); ++k) {
    MeasuredState x = xs[k];
    x.tau_motor = k == 0 ? xs[0].tau_motor : xs[k - 1].tau_motor;
    x.tau_elastic = x.tau_motor;
    const double v = glr->Update(x);
    if (g) g->push_back(v);
  }
}

TEST(MomentumGlr, WeightsEstimateTheStepAndIgnoreTheQuadraticBaseline) {
  const MomentumGlrConfig c;
  MomentumGlr glr(TestArm(false), c, false, 1e-3);
  for (std::size_t i = 0; i < c.windows.size(); ++i) {
    const std::vector<double>& w = glr.weights(i);
    ASSERT_EQ(w.size(), static_cast<std::size_t>(c.baseline + c.windows[i]));
    double s0 = 0, s1 = 0, s2 = 0, ss = 0;
    for (std::size_t m = 0; m < w.size(); ++m) {
      const double tau = (static_cast<double>(m) - static_cast<double>(w.size() - 1)) * 1e-3;
      const double tc = (c.baseline - 1 - static_cast<int>(w.size() - 1)) * 1e-3;
      s0 += w[m];
      s1 += w[m] * tau;
      s2 += w[m] * tau * tau;
      ss += w[m] * (tau > tc ? 0.5 * (tau - tc) * (tau - tc) : 0.0);
    }
    EXPECT_NEAR(s0, 0.0, 1e-6) << i;  // blind to c0, c1, c2 (scaled to their size)
    EXPECT_NEAR(s1, 0.0, 1e-9) << i;
    EXPECT_NEAR(s2, 0.0, 1e-12) << i;
    EXPECT_NEAR(ss, 1.0, 1e-9) << i;  // unbiased for θ
  }
}

TEST(MomentumGlr, StepOfExternalTorqueIsEstimatedExactlyAtEveryWindow) {
  // Noise-free, exact model: before the step D stays at the integration
  // error; W samples after a step at a sample instant, window W's θ̂ = τ_e.
  // Errors: the trapezoid in q (∫M dq, M changes by ~1e-5 over a step) and
  // RK4, and the velocity terms of β (Cᵀq̇ on the differenced velocity,
  // g(q) by the trapezoid while q moves as t²): measured 3e-6·W relative,
  // 5e-6·W allowed. Frictionless: the velocity here is the
  // backward difference, which lags q̇ by Δt/2, and viscous friction on it
  // would add 0.1 N·m·s/rad · q̈Δt/2 ≈ 5e-4 N·m (1e-3 measured with it).
  const ArmModel arm = TestArm(false);
  const JointVector tau_e = (JointVector(2) << 0.8, -0.5).finished();
  const MomentumGlrConfig c;
  for (std::size_t i = 0; i < c.windows.size(); ++i) {
    const long step_at = 200;
    const std::vector<MeasuredState> xs = Simulate(arm, tau_e, step_at, step_at + c.windows[i] + 1, 0.0, 1);
    MomentumGlr before(arm, c, false, 1e-3);
    Feed(&before, std::vector<MeasuredState>(xs.begin(), xs.begin() + step_at + 1));
    EXPECT_LT(before.integrated_balance().cwiseAbs().maxCoeff(), 1e-12);
    // Window i alone, W samples after the step: θ̂ = τ_e, and the statistic
    // is the exact signal's ‖M⁻¹τ_e‖²/(σ²‖w‖²).
    const std::vector<MeasuredState> upto(xs.begin(), xs.begin() + step_at + c.windows[i] + 1);
    MomentumGlrConfig one = c;
    one.windows = {c.windows[i]};
    MomentumGlr only(arm, one, false, 1e-3);
    Feed(&only, upto);
    EXPECT_LT((only.estimate() - tau_e).cwiseAbs().maxCoeff(), 5e-6 * c.windows[i] * tau_e.norm()) << c.windows[i];
    const JointMatrix m = MassMatrix(arm, upto.back().q);
    const double expect = (m.inverse() * tau_e).squaredNorm() / (c.noise_std * c.noise_std * only.weight_norm2(0));
    EXPECT_NEAR(only.statistic() / expect, 1.0, 1e-5 * c.windows[i]);
  }
}

TEST(MomentumGlr, UnderEncoderNoiseAloneTheStatisticIsChiSquareTwo) {
  // White encoder noise σ (differenced velocity, as the realistic sensor):
  // g = ‖M⁻¹θ̂‖²/(σ²‖w‖²) ~ χ²₂: mean 2, P(g > 9.21) = 1 %. Consecutive g are
  // correlated (sliding window), so 40 000 samples weigh like ≈ 1 000
  // independent ones: mean within 0.25, the tail within 0.5 %.
  const ArmModel arm = TestArm(false);
  MomentumGlrConfig c;
  c.windows = {16};
  c.noise_std = 8.5e-6;
  const std::vector<MeasuredState> xs = Simulate(arm, JointVector::Zero(2), 1 << 30, 40000, c.noise_std, 11);
  MomentumGlr glr(arm, c, false, 1e-3);
  std::vector<double> g;
  Feed(&glr, xs, &g);
  double sum = 0;
  int n = 0, tail = 0;
  for (std::size_t k = 100; k < g.size(); ++k) {
    sum += g[k];
    ++n;
    tail += g[k] > 9.21;
  }
  EXPECT_NEAR(sum / n, 2.0, 0.25);
  EXPECT_NEAR(static_cast<double>(tail) / n, 0.01, 0.005);
}

ArmModel FlexibleTestArm() {
  ArmModel a = TestArm(true);
  a.flexible = true;
  for (double k : {3000.0, 1500.0}) {
    JointFlexibility f;
    f.rotor_inertia = 0.05;
    f.stiffness = k;
    f.damping = 0.5;
    a.flexibility.push_back(f);
  }
  return a;
}

struct NullStats {
  double mean_g = 0, tail = 0, mean_g_encoders_only = 0;
};

// g over a long run of readings at rest; also the statistic with the
// encoders' path alone (‖M⁻¹θ̂‖²/(σ²‖w‖²), the covariance before the β path).
NullStats AtRestStatistic(const ArmModel& arm, const MomentumGlrConfig& c, double sigma_scale, std::uint64_t seed) {
  const std::vector<MeasuredState> xs = AtRest(arm, 40000, c.noise_std * sigma_scale, seed);
  MomentumGlr glr(arm, c, true, 1e-3);
  NullStats st;
  int n = 0;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const double g = glr.Update(xs[k]);
    if (k < 200) continue;
    const JointMatrix m = MassMatrix(*glr.model().planar, xs[k].q);
    st.mean_g += g;
    st.tail += g > 9.21;
    st.mean_g_encoders_only +=
        (m.inverse() * glr.estimate()).squaredNorm() / (c.noise_std * c.noise_std * glr.weight_norm2(0));
    ++n;
  }
  st.mean_g /= n;
  st.tail /= n;
  st.mean_g_encoders_only /= n;
  return st;
}

TEST(MomentumGlr, AtRestWithFrictionAndElasticJointsTheStatisticIsStillChiSquareTwo) {
  // At rest the friction's slope is f_c/v_s = 10 N·m·s/rad: the velocity
  // noise becomes friction noise in β; a flexible joint adds K(θ − q) on two
  // noisy encoders. With the covariance of both paths (momentum_glr.h) g is
  // χ²₂ again: mean 2 within 0.25, P(g > 9.21) = 1 % within 0.5 % (as the
  // test above). Without the β path the same θ̂ reads as many times larger
  // (mean > 4): the test would fail if the covariance left it out. The
  // extra, conservative friction term and the noise tracking are off here:
  // they are tested below.
  for (bool flexible : {false, true}) {
    ArmModel arm = flexible ? FlexibleTestArm() : TestArm(true);
    for (LinkParameters& l : arm.links) l.coulomb_friction = 0.1;
    MomentumGlrConfig c;
    c.windows = {16};
    c.velocity_window = 8;
    c.velocity_order = 2;
    c.noise_tracking_time = 0.0;
    c.friction_velocity_error = 0.0;
    const NullStats st = AtRestStatistic(arm, c, 1.0, flexible ? 21 : 22);
    EXPECT_NEAR(st.mean_g, 2.0, 0.25) << (flexible ? "flexible" : "rigid");
    EXPECT_NEAR(st.tail, 0.01, 0.005) << (flexible ? "flexible" : "rigid");
    EXPECT_GT(st.mean_g_encoders_only, 4.0) << (flexible ? "flexible" : "rigid");
    std::printf("%s at rest: mean g %.3f, P(g > 9.21) %.4f; encoders' path alone: mean %.2f\n",
                flexible ? "flexible" : "rigid", st.mean_g, st.tail, st.mean_g_encoders_only);
    // The extra friction term only adds variance: g can only fall.
    c.friction_velocity_error = 1.0;
    EXPECT_LT(AtRestStatistic(arm, c, 1.0, flexible ? 21 : 22).mean_g, st.mean_g);
  }
}

TEST(MomentumGlr, NoiseTrackingScalesTheCovarianceWhenTheReadingsAreNoisier) {
  // Encoders twice as noisy as noise_std: the third-difference estimate of
  // the variance scale reads ≈ 4 (τ = 0.2 s: ≈ 200 samples, correlated over
  // 4, so ±20 %; 3–5 allowed) and g is χ²₂-like again (mean within 0.4);
  // without tracking, g is 4× too large. With the nominal noise the scale
  // stays ≈ 1 (it is never below 1).
  const ArmModel arm = TestArm(false);
  MomentumGlrConfig c;
  c.windows = {16};
  c.friction_velocity_error = 0.0;
  const NullStats tracked = AtRestStatistic(arm, c, 2.0, 31);
  EXPECT_NEAR(tracked.mean_g, 2.0, 0.4);
  c.noise_tracking_time = 0.0;
  EXPECT_NEAR(AtRestStatistic(arm, c, 2.0, 31).mean_g, 8.0, 1.0);
  c.noise_tracking_time = 0.2;
  MomentumGlr glr(arm, c, false, 1e-3);
  for (const MeasuredState& x : AtRest(arm, 3000, 2.0 * c.noise_std, 32)) glr.Update(x);
  EXPECT_GT(glr.noise_scale().minCoeff(), 3.0);
  EXPECT_LT(glr.noise_scale().maxCoeff(), 5.0);
  MomentumGlr nominal(arm, c, false, 1e-3);
  for (const MeasuredState& x : AtRest(arm, 3000, c.noise_std, 33)) nominal.Update(x);
  EXPECT_LT(nominal.noise_scale().maxCoeff(), 1.5);
}

TEST(MomentumGlr, IsArmedOnlyOnceTheShortestWindowIsFull) {
  // L + W_min samples from the first (the reset sample counts): g is 0 and
  // armed() false before.
  const ArmModel arm = TestArm(false);
  const MomentumGlrConfig c;
  const std::size_t first = static_cast<std::size_t>(c.baseline + c.windows.front());
  const std::vector<MeasuredState> xs = AtRest(arm, 200, c.noise_std, 81);
  MomentumGlr glr(arm, c, false, 1e-3);
  EXPECT_FALSE(glr.armed());
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const double g = glr.Update(xs[k]);
    ASSERT_EQ(glr.armed(), k + 1 >= first) << k;
    if (k + 1 < first) {
      ASSERT_EQ(g, 0.0);
    } else {
      ASSERT_GT(g, 0.0);
    }
  }
  glr.Reset(xs.front());
  EXPECT_FALSE(glr.armed());
}

}  // namespace
}  // namespace cdi::observer
