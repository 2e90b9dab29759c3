// The windowed GLR on the twice-integrated momentum balance against its
// analytic behaviour: a step of τ_e aligned with a window is estimated
// exactly; under encoder noise alone the statistic is χ² with n dof.
#include "cdi/observer/momentum_glr.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <random>

#include "cdi/model/arm_dynamics.h"

namespace cdi {
namespace {

ArmModel Arm(bool friction) {
  ArmModel a;
  a.name = "test";
  for (double l : {0.5, 0.4}) {
    LinkParameters p;
    p.length = l;
    p.mass = l == 0.5 ? 2.0 : 1.2;
    p.com = {l / 2, 0.0};
    p.inertia_com = p.mass * l * l / 12.0;
    if (friction) p.viscous_friction = 0.1;
    a.links.push_back(p);
  }
  return a;
}

// Exact closed loop (RK4 at 10 kHz), 1 kHz samples: gravity-compensated arm
// at rest, a step of τ_e at sample `step_at`, optional encoder noise σ. Each
// sample's tau_motor is the torque commanded at it (held over the next period).
std::vector<MeasuredState> Simulate(const ArmModel& arm, const JointVector& tau_e, long step_at, long samples,
                                    double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  JointVector q = (JointVector(2) << 0.3, 0.7).finished(), qd = JointVector::Zero(2);
  std::vector<MeasuredState> out;
  for (long k = 0; k < samples; ++k) {
    MeasuredState x;
    x.step = k;
    x.time = static_cast<double>(k) * 1e-3;
    x.q = q;
    for (int j = 0; j < 2 && sigma > 0; ++j) x.q[j] += sigma * noise(rng);
    x.qd = out.empty() ? qd : JointVector((x.q - out.back().q) / 1e-3);  // backward difference
    x.theta = x.q;
    x.thetad = x.qd;
    x.tau_motor = GravityTorque(arm, q);
    out.push_back(x);
    const JointVector ext = k >= step_at ? tau_e : JointVector::Zero(2);
    for (int i = 0; i < 10; ++i) {
      const double h = 1e-4;
      auto f = [&](const JointVector& qq, const JointVector& vv) {
        return ForwardDynamics(arm, qq, vv, x.tau_motor, ext);
      };
      const JointVector a1 = f(q, qd);
      const JointVector a2 = f(q + h / 2 * qd, qd + h / 2 * a1);
      const JointVector a3 = f(q + h / 2 * (qd + h / 2 * a1), qd + h / 2 * a2);
      const JointVector a4 = f(q + h * (qd + h / 2 * a2), qd + h * a3);
      q += h * (qd + h / 6 * (a1 + a2 + a3));
      qd += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    }
  }
  return out;
}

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
  MomentumGlr glr(Arm(false), c, false, 1e-3);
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
  const ArmModel arm = Arm(false);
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
  const ArmModel arm = Arm(false);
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

}  // namespace
}  // namespace cdi
