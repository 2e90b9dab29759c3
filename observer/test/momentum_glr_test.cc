// The windowed GLR on the twice-integrated momentum balance against its
// analytic behaviour: a step of τ_e aligned with a window is estimated
// exactly; under encoder noise alone the statistic is χ² with n dof.
#include "cdi/observer/momentum_glr.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "cdi/model/arm_dynamics.h"
#include "cdi/observer/observer_config.h"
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

TEST(MomentumGlr, RampWindowsEstimateTheRampAndIgnoreTheQuadraticBaseline) {
  // The ramp windows follow the step windows in weights(i); their column is
  // (τ − τ_c)³₊ / (6 (−τ_c)): Σ w s = 1 means θ̂ is the ramp's value now.
  MomentumGlrConfig c;
  c.ramp_windows = {16, 32, 64, 128};
  MomentumGlr glr(TestArm(false), c, false, 1e-3);
  for (std::size_t r = 0; r < c.ramp_windows.size(); ++r) {
    const std::vector<double>& w = glr.weights(c.windows.size() + r);
    ASSERT_EQ(w.size(), static_cast<std::size_t>(c.ramp_baseline + c.ramp_windows[r]));
    double s0 = 0, s1 = 0, s2 = 0, s3 = 0, ss = 0;
    const double tc = (c.ramp_baseline - 1 - static_cast<int>(w.size() - 1)) * 1e-3;
    for (std::size_t m = 0; m < w.size(); ++m) {
      const double tau = (static_cast<double>(m) - static_cast<double>(w.size() - 1)) * 1e-3;
      s0 += w[m];
      s1 += w[m] * tau;
      s2 += w[m] * tau * tau;
      s3 += w[m] * tau * tau * tau;  // the trend (ramp_trend, on by default)
      ss += w[m] * (tau > tc ? std::pow(tau - tc, 3) / (6.0 * -tc) : 0.0);
    }
    // Rounding of an LDLT of a 5×5 XᵀX whose columns span 1 … 256³/n:
    // measured ≤ 6e-10, 6e-10, 7e-12, 6e-11 (τ up to 0.26 s).
    EXPECT_NEAR(s0, 0.0, 1e-8) << r;
    EXPECT_NEAR(s1, 0.0, 1e-8) << r;
    EXPECT_NEAR(s2, 0.0, 1e-10) << r;
    EXPECT_NEAR(s3, 0.0, 2e-10) << r;
    EXPECT_NEAR(ss, 1.0, 1e-9) << r;
  }
}

TEST(MomentumGlr, RampOfExternalTorqueIsEstimatedAtItsCurrentValue) {
  // Noise-free, exact model, τ_e rising linearly from sample 300 (reaching
  // τ_e in 1 s): W samples after the onset, ramp window W alone estimates
  // the ramp's value at the newest sample, τ_e · W/1000, and its statistic
  // is the exact signal's. Error sources as for the step (the trapezoid in
  // q, RK4, β's velocity terms), over windows up to 4× longer: measured
  // ≤ 3.2e-6·W relative (estimate) and 8.7e-6·W (statistic), 2e-5·W and
  // 4e-5·W allowed.
  const ArmModel arm = TestArm(false);
  const JointVector tau_e = (JointVector(2) << 8.0, -5.0).finished();
  MomentumGlrConfig c;
  c.windows = {};
  for (int w : {16, 32, 64, 128}) {
    const long onset = 300;
    const std::vector<MeasuredState> xs = Simulate(arm, tau_e, onset, onset + w + 1, 0.0, 1, 1000);
    c.ramp_windows = {w};
    MomentumGlr only(arm, c, false, 1e-3);
    Feed(&only, xs);
    ASSERT_EQ(only.window(), w);
    EXPECT_EQ(only.window_shape(), GlrShape::kRamp);
    const JointVector now = tau_e * (w / 1000.0);
    EXPECT_LT((only.estimate() - now).cwiseAbs().maxCoeff(), 2e-5 * w * now.norm()) << w;
    const JointMatrix m = MassMatrix(arm, xs.back().q);
    const double expect = (m.inverse() * now).squaredNorm() / (c.noise_std * c.noise_std * only.weight_norm2(0));
    EXPECT_NEAR(only.statistic() / expect, 1.0, 4e-5 * w) << w;
  }
}

// The test arm at rest with τ_e rising at 1 N·m/s on both joints from
// sample `onset`, up to `after` samples past it (noise-free, exact model).
std::vector<MeasuredState> SlowPush(const ArmModel& arm, long onset, long after) {
  const JointVector tau_e = (JointVector(2) << 1.0, 1.0).finished();
  return Simulate(arm, tau_e, onset, onset + after + 1, 0.0, 1, 1000);
}

TEST(MomentumGlr, StepWindowsHardlySeeASlowRampThatTheRampWindowsDetect) {
  // The design's reason (docs/theory/glr.md#slow-contacts): 1 N·m per
  // second on both joints, 100 ms after its onset. A step window's g grows
  // only with the ramp's slope (its baseline absorbs the torque reached
  // before it); a ramp window aligned with the onset sees the ramp's whole
  // rise. Noise-free, so the ratio is deterministic: 36 measured; an order
  // of magnitude asserted.
  const ArmModel arm = TestArm(false);
  const std::vector<MeasuredState> xs = SlowPush(arm, 300, 100);
  MomentumGlrConfig steps;
  MomentumGlr step_bank(arm, steps, false, 1e-3);
  Feed(&step_bank, xs);
  MomentumGlrConfig ramps;
  ramps.windows = {};
  ramps.ramp_windows = {100};
  MomentumGlr ramp_bank(arm, ramps, false, 1e-3);
  Feed(&ramp_bank, xs);
  EXPECT_GT(ramp_bank.statistic(), 10.0 * step_bank.statistic());
}

TEST(MomentumGlr, UnderEncoderNoiseAloneTheStatisticIsChiSquareTwo) {
  // White encoder noise σ (differenced velocity, as the realistic sensor):
  // g = ‖M⁻¹θ̂‖²/(σ²‖w‖²) ~ χ²₂: mean 2, P(g > 9.21) = 1 %. Consecutive g are
  // correlated (sliding window), so 40 000 samples weigh like ≈ 1 000
  // independent ones: mean within 0.25, the tail within 0.5 %.
  // The same for a ramp window of as many samples (W 32 after L 48).
  const ArmModel arm = TestArm(false);
  for (const bool ramp : {false, true}) {
    MomentumGlrConfig c;
    c.windows = {16};
    if (ramp) c.windows = {}, c.ramp_windows = {32}, c.ramp_baseline = 48;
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
    EXPECT_NEAR(sum / n, 2.0, 0.25) << ramp;
    EXPECT_NEAR(static_cast<double>(tail) / n, 0.01, 0.005) << ramp;
  }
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

// The at-rest tests' configuration: one window of 16, the second-order
// velocity over 8 samples, the noise tracking and the extra friction term off.
MomentumGlrConfig AtRestConfig() {
  MomentumGlrConfig c;
  c.windows = {16};
  c.velocity_window = 8;
  c.velocity_order = 2;
  c.noise_tracking_time = 0.0;
  c.friction_velocity_error = 0.0;
  return c;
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
    MomentumGlrConfig c = AtRestConfig();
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

TEST(MomentumGlr, TotalBalanceAtRestIsChiSquareTwoWithoutTheElasticTorque) {
  // The total balance (links and rotors) of the flexible test arm at rest,
  // with Coulomb friction on links and motors: its covariance (the link
  // encoders through M̂ and the link friction, the motor encoders through B
  // and the motor friction) makes g χ²₂ as above. Over a long window the
  // elastic torque's twice-integrated noise enters the link balance's θ̂;
  // the total balance has none of it, so its std is smaller on the same
  // readings (0.64 of the link balance's measured on this arm, whose
  // K = 3000 and 1500 N·m/rad are soft; a balance that kept the elastic
  // path would give ≈ 1).
  ArmModel arm = FlexibleTestArm();
  for (LinkParameters& l : arm.links) l.coulomb_friction = 0.1;
  for (JointFlexibility& f : arm.flexibility) f.motor_coulomb_friction = 0.1;
  MomentumGlrConfig c = AtRestConfig();
  c.balance = GlrBalance::kTotal;
  const NullStats st = AtRestStatistic(arm, c, 1.0, 23);
  EXPECT_NEAR(st.mean_g, 2.0, 0.25);
  EXPECT_NEAR(st.tail, 0.01, 0.005);
  std::printf("total balance at rest: mean g %.3f, P(g > 9.21) %.4f\n", st.mean_g, st.tail);
  MomentumGlrConfig ramp = c;
  ramp.windows = {};
  ramp.ramp_windows = {64};
  const std::vector<MeasuredState> xs = AtRest(arm, 2000, c.noise_std, 24);
  MomentumGlrConfig link = ramp;
  link.balance = GlrBalance::kLink;
  // Without friction compensation: the elastic path against the encoders' own.
  MomentumGlr total_glr(arm, ramp, false, 1e-3), link_glr(arm, link, false, 1e-3);
  for (const MeasuredState& x : xs) total_glr.Update(x), link_glr.Update(x);
  const double ratio = (total_glr.estimate_std().array() / link_glr.estimate_std().array()).maxCoeff();
  std::printf("ramp window 64: std(θ̂) total / link %.3f\n", ratio);
  EXPECT_LT(ratio, 0.8);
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

// ---------------------------------------------------------------------------
// Non-uniform sample times (the general path: GlrWindowSolver).

// Times from 0 with intervals uniform in [lo, hi] [s].
std::vector<double> JitteredTimes(std::size_t n, double lo, double hi, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(lo, hi);
  std::vector<double> t(n, 0.0);
  for (std::size_t k = 1; k < n; ++k) t[k] = t[k - 1] + d(rng);
  return t;
}

// A 1 ms grid with each sample after the first lost with probability p.
std::vector<double> GridWithDrops(std::size_t n, double p, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> t{0.0};
  for (long k = 1; t.size() < n; ++k) {
    if (u(rng) >= p) t.push_back(static_cast<double>(k) * 1e-3);
  }
  return t;
}

// Readings at rest (they do not depend on time) stamped with `times`, the
// velocities the backward difference over the actual interval.
std::vector<MeasuredState> Retimed(std::vector<MeasuredState> xs, const std::vector<double>& times) {
  for (std::size_t k = 0; k < xs.size(); ++k) {
    xs[k].time = times[k];
    if (k == 0) continue;
    const double dt = times[k] - times[k - 1];
    xs[k].qd = (xs[k].q - xs[k - 1].q) / dt;
    xs[k].thetad = (xs[k].theta - xs[k - 1].theta) / dt;
  }
  return xs;
}

// Simulate() at the given sample times: the exact closed loop (RK4, steps ≤
// 0.1 ms) of the gravity-compensated arm, each sample's torque held until
// the next sample, a step of τ_e from the sample time t_step on. Velocities:
// the backward difference over the actual interval, or the plant's.
std::vector<MeasuredState> SimulateAt(const ArmModel& arm, const JointVector& tau_e, double t_step,
                                      const std::vector<double>& times, double sigma, std::uint64_t seed,
                                      bool exact_velocity = false) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  JointVector q = (JointVector(2) << 0.3, 0.7).finished(), qd = JointVector::Zero(2);
  std::vector<MeasuredState> out;
  for (std::size_t k = 0; k < times.size(); ++k) {
    MeasuredState x;
    x.step = static_cast<long>(k);
    x.time = times[k];
    x.q = q;
    for (int j = 0; j < 2 && sigma > 0; ++j) x.q[j] += sigma * noise(rng);
    x.qd = out.empty() || exact_velocity ? qd : JointVector((x.q - out.back().q) / (times[k] - times[k - 1]));
    x.theta = x.q;
    x.thetad = x.qd;
    x.tau_motor = model::GravityTorque(arm, q);
    out.push_back(x);
    if (k + 1 == times.size()) break;
    const JointVector ext = times[k] >= t_step ? tau_e : JointVector::Zero(2);
    const int steps = static_cast<int>(std::ceil((times[k + 1] - times[k]) / 1e-4 - 1e-9));
    const double h = (times[k + 1] - times[k]) / steps;
    auto f = [&](const JointVector& qq, const JointVector& vv) {
      return model::ForwardDynamics(arm, qq, vv, x.tau_motor, ext);
    };
    for (int i = 0; i < steps; ++i) {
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

// τ of `n` samples and the stencil's span before them at the given times,
// relative to the newest.
Eigen::VectorXd Tau(const std::vector<double>& times, std::size_t newest, int count) {
  Eigen::VectorXd tau(count);
  for (int i = 0; i < count; ++i) tau[i] = times[newest + 1 - static_cast<std::size_t>(count - i)] - times[newest];
  return tau;
}

TEST(MomentumGlr, GeneralPathOnUniformTimesReducesToThePrecomputedWeights) {
  // The solver on a uniform grid against the weights computed once (an
  // LDLT of XᵀX): both are exact up to rounding in XᵀX's condition (the
  // columns span 1 … 80² and s ≈ 5e-4 s²; Gram–Schmidt twice and the
  // pivoting LDLT are insensitive to that column scaling), measured ≤ 1e-11
  // relative, 1e-9 allowed. c_l must reduce to Δt²(Σ_{m>l} w_m (m − l) +
  // w_l/4) and e to c ⋆ a with the uniform stencil a.
  for (int variant = 0; variant < 3; ++variant) {
    MomentumGlrConfig c;
    c.ramp_windows = {16, 64};  // after the step windows in weights(i)
    if (variant == 1) c.velocity_window = 8, c.velocity_order = 2;
    if (variant == 2) c.velocity_window = 4, c.velocity_order = 1;
    const double dt = 1e-3;
    const MomentumGlr glr(TestArm(false), c, false, dt);
    GlrWindowSolver solver(c, dt);
    const int span = GlrStencilSpan(c.velocity_window, c.velocity_order);
    std::vector<double> a;  // the uniform stencil, newest reading first
    if (c.velocity_window == 1) {
      a = {1.0 / dt, -1.0 / dt};
    } else if (c.velocity_order == 1) {
      a.assign(static_cast<std::size_t>(span + 1), 0.0);
      a.front() = 1.0 / (c.velocity_window * dt), a.back() = -a.front();
    } else {
      a.assign(static_cast<std::size_t>(span + 1), 0.0);
      const double u = 1.0 / (2.0 * c.velocity_window * dt);
      a[0] = 3.0 * u, a[static_cast<std::size_t>(c.velocity_window)] = -4.0 * u, a.back() = u;
    }
    for (std::size_t i = 0; i < c.windows.size() + c.ramp_windows.size(); ++i) {
      const std::vector<double>& w = glr.weights(i);
      const int n = static_cast<int>(w.size());
      const bool ramp = i >= c.windows.size();
      Eigen::VectorXd tau(n + span);
      for (int k = 0; k < n + span; ++k) tau[k] = (k - (n + span - 1)) * dt;
      ASSERT_TRUE(solver.Solve(tau, n, ramp ? c.ramp_baseline : c.baseline, ramp ? GlrShape::kRamp : GlrShape::kStep));
      EXPECT_EQ(solver.nuisance_columns(), 0);
      const Eigen::Map<const Eigen::VectorXd> wp(w.data(), n);
      const double wmax = wp.cwiseAbs().maxCoeff();
      EXPECT_LT((solver.weights().head(n) - wp).cwiseAbs().maxCoeff(), 1e-9 * wmax) << variant << " " << i;
      EXPECT_NEAR(solver.sums().norm2 / glr.weight_norm2(i), 1.0, 1e-9);
      Eigen::VectorXd cu(n);
      for (int l = 0; l < n; ++l) {
        double sum = 0.25 * w[static_cast<std::size_t>(l)];
        for (int m = l + 1; m < n; ++m) sum += w[static_cast<std::size_t>(m)] * (m - l);
        cu[l] = dt * dt * sum;
      }
      const double cmax = cu.cwiseAbs().maxCoeff();
      EXPECT_LT((solver.impulse_weights().head(n) - cu).cwiseAbs().maxCoeff(), 1e-9 * cmax) << variant << " " << i;
      Eigen::VectorXd eu = Eigen::VectorXd::Zero(n + span);
      for (int l = 0; l < n; ++l) {
        for (int s = 0; s <= span; ++s) eu[l - s + span] += cu[l] * a[static_cast<std::size_t>(s)];
      }
      EXPECT_LT((solver.stencil_weights().head(n + span) - eu).cwiseAbs().maxCoeff(), 1e-9 * eu.cwiseAbs().maxCoeff())
          << variant << " " << i;
      double a2 = 0.0;
      for (double v : a) a2 += v * v;
      EXPECT_NEAR(solver.sums().stencil_norm2 / a2, 1.0, 1e-9);
    }
  }
}

TEST(MomentumGlr, ForcedGeneralPathGivesTheStatisticOfThePrecomputedWeights) {
  // Uniform readings through both paths, with every term of the covariance
  // (a flexible arm at rest with friction, the averaged velocity, the extra
  // friction term, noise tracking; and a rigid arm after a step). The
  // weights agree to ~1e-12 (above); θ̂ = Σ w D cancels D, whose size here
  // is ≲ 1e3 × θ̂'s, so θ̂ and g agree to ~1e-9: 1e-7 relative allowed (a
  // wrong c, e or sum moves g by > 1e-3).
  for (int run = 0; run < 2; ++run) {
    ArmModel arm = run == 0 ? FlexibleTestArm() : TestArm(true);
    for (LinkParameters& l : arm.links) l.coulomb_friction = 0.1;
    MomentumGlrConfig c;
    c.velocity_window = 8;
    c.velocity_order = 2;
    MomentumGlr fast(arm, c, true, 1e-3);
    c.force_general_path = true;
    MomentumGlr general(arm, c, true, 1e-3);
    const std::vector<MeasuredState> xs =
        run == 0
            ? AtRest(arm, 3000, c.noise_std, 41)
            : test::WithHeldTorque(Simulate(arm, (JointVector(2) << 0.8, -0.5).finished(), 500, 1000, c.noise_std, 42));
    double worst = 0.0;
    int compared = 0;
    for (const MeasuredState& x : xs) {
      const double a = fast.Update(x), b = general.Update(x);
      ASSERT_EQ(fast.armed(), general.armed());
      if (!fast.armed()) continue;
      ++compared;
      worst = std::max(worst, std::abs(a - b) / std::max(a, 1e-3));
      worst = std::max(worst,
                       ((fast.estimate() - general.estimate()).array() / fast.estimate_std().array()).abs().maxCoeff());
      worst = std::max(
          worst,
          ((fast.estimate_std() - general.estimate_std()).array() / fast.estimate_std().array()).abs().maxCoeff());
    }
    EXPECT_GT(compared, 900);
    EXPECT_LT(worst, 1e-7) << run;
    std::printf("forced general path (%s): largest relative difference %.2g\n", run == 0 ? "flexible at rest" : "step",
                worst);
  }
}

TEST(MomentumGlr, WeightsForIrregularTimesAnnihilateTheBaselineAndEstimateTheStep) {
  // Intervals uniform in [0.5, 9] ms; then two lost-sample gaps (30 ms)
  // inside the window, each with its nuisance offset and slope. Each sum is
  // held to 1e-9 of Σ|w x| (its size before cancellation; Gram–Schmidt
  // twice leaves r orthogonal to the columns to ~1e-15 of that).
  const MomentumGlrConfig c;
  GlrWindowSolver solver(c, 1e-3);
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    std::vector<double> times = JitteredTimes(200, 0.5e-3, 9e-3, seed);
    for (int gaps = 0; gaps <= 3; ++gaps) {
      if (gaps > 0) {  // a 30 ms interval ending at sample 150 + 7·gaps
        const std::size_t j = 150 + 7 * static_cast<std::size_t>(gaps);
        for (std::size_t k = j; k < times.size(); ++k) times[k] += 0.03 - (times[j] - times[j - 1]);
      }
      for (std::size_t i = 0; i < c.windows.size(); ++i) {
        const int n = c.baseline + c.windows[i];
        const Eigen::VectorXd tau = Tau(times, 199, n + 1);
        const int inside = gaps == 0 ? 0 : [&] {  // the gaps that end inside the window (after its first sample)
          int k = 0;
          for (int g = 1; g <= gaps; ++g) k += 150 + 7 * g > 199 - n + 1;
          return k;
        }();
        if (inside > GlrWindowSolver::kMaxLongIntervals) {
          EXPECT_FALSE(solver.Solve(tau, n)) << "more long intervals than the window may hold";
          continue;
        }
        ASSERT_TRUE(solver.Solve(tau, n)) << seed << " " << gaps << " " << i;
        EXPECT_EQ(solver.nuisance_columns(), 2 * inside);
        const Eigen::VectorXd& w = solver.weights();
        const double tc = tau[c.baseline];  // the last baseline sample (index baseline − 1 after the span's 1)
        double s[4] = {0, 0, 0, 0}, size[4] = {0, 0, 0, 0};
        for (int m = 0; m < n; ++m) {
          const double t = tau[m + 1], x[4] = {1.0, t, t * t, t > tc ? 0.5 * (t - tc) * (t - tc) : 0.0};
          for (int p = 0; p < 4; ++p) s[p] += w[m] * x[p], size[p] += std::abs(w[m] * x[p]);
        }
        EXPECT_LT(std::abs(s[0]), 1e-9 * size[0]) << seed << " " << gaps << " " << i;
        EXPECT_LT(std::abs(s[1]), 1e-9 * size[1]);
        EXPECT_LT(std::abs(s[2]), 1e-9 * size[2]);
        EXPECT_NEAR(s[3], 1.0, 1e-9 * size[3]);
        for (int g = 1; g <= gaps; ++g) {  // blind to a step and a ramp of D from each gap on
          const int j = 150 + 7 * g - (199 - n + 1);
          if (j < 1) continue;
          double off = 0, ramp = 0, off_size = 0, ramp_size = 0;
          for (int m = j; m < n; ++m) {
            off += w[m], off_size += std::abs(w[m]);
            ramp += w[m] * (tau[m + 1] - tau[j + 1]), ramp_size += std::abs(w[m] * (tau[m + 1] - tau[j + 1]));
          }
          EXPECT_LT(std::abs(off), 1e-9 * off_size);
          EXPECT_LT(std::abs(ramp), 1e-9 * ramp_size + 1e-300);
        }
      }
    }
  }
  // Windows a long interval leaves without a step to estimate: W = 1 with
  // the interval before the newest sample (its offset is s itself).
  MomentumGlrConfig one;
  one.windows = {1};
  one.baseline = 5;
  one.long_interval = 0.015;
  GlrWindowSolver small(one, 1e-2);
  const std::vector<double> t{0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.08};
  EXPECT_FALSE(small.Solve(Tau(t, 6, 7), 6));
  const std::vector<double> u{0.0, 0.01, 0.02, 0.03, 0.06, 0.07, 0.08};  // in the baseline: testable
  EXPECT_TRUE(small.Solve(Tau(u, 6, 7), 6));
  EXPECT_EQ(small.nuisance_columns(), 2);
  // long_interval 0: every lost sample is long, jitter within 1.5 periods is
  // not (a 1 kHz grid ± 0.4 ms, then one sample lost).
  MomentumGlrConfig every = c;
  every.long_interval = 0.0;
  GlrWindowSolver lost(every, 1e-3);
  std::vector<double> grid = JitteredTimes(100, 0.6e-3, 1.4e-3, 9);
  ASSERT_TRUE(lost.Solve(Tau(grid, 99, 81), 80));
  EXPECT_EQ(lost.nuisance_columns(), 0);
  for (std::size_t k = 90; k < grid.size(); ++k) grid[k] += 1e-3;
  ASSERT_TRUE(lost.Solve(Tau(grid, 99, 81), 80));
  EXPECT_EQ(lost.nuisance_columns(), 2);
}

TEST(MomentumGlr, ImpulseWeightsFollowTheDiscreteRecursion) {
  // c_l = −Σ_m w_m ∂D_m/∂h_l with D from the recursion Update runs
  // (I1_k = I1_{k−1} + ½Δt_k (h_{k−1} + h_k), D_k = D_{k−1} − ½Δt_k (I1_{k−1}
  // + I1_k)) for a unit h at sample l, on irregular times and one lost-sample
  // gap; an impulse before the window is annihilated (D affine in t there).
  // Rounding: Σ w D cancels to 1e-12 of Σ|w D|; 1e-9 of max |c| allowed.
  MomentumGlrConfig c;
  c.velocity_window = 4;
  c.velocity_order = 2;
  GlrWindowSolver solver(c, 1e-3);
  const int span = GlrStencilSpan(c.velocity_window, c.velocity_order);
  std::vector<double> times = JitteredTimes(300, 0.5e-3, 9e-3, 7);
  for (std::size_t k = 270; k < times.size(); ++k) times[k] += 0.02;  // a 20 ms + gap ending at 270
  for (std::size_t i = 0; i < c.windows.size(); ++i) {
    const int n = c.baseline + c.windows[i];
    const Eigen::VectorXd tau = Tau(times, 299, n + span);
    ASSERT_TRUE(solver.Solve(tau, n));
    const Eigen::VectorXd& w = solver.weights();
    const double cmax = solver.impulse_weights().head(n).cwiseAbs().maxCoeff();
    for (int l = -span; l < n; ++l) {
      double i1 = 0.0, d = 0.0, h_prev = 0.0, theta = 0.0;
      for (int k = -span; k < n; ++k) {
        const double h = k == l ? 1.0 : 0.0;
        if (k > -span) {
          const double dt = tau[k + span] - tau[k + span - 1];
          const double i1_next = i1 + 0.5 * dt * (h_prev + h);
          d -= 0.5 * dt * (i1 + i1_next);
          i1 = i1_next;
        }
        h_prev = h;
        if (k >= 0) theta += w[k] * d;
      }
      const double expect = l >= 0 ? solver.impulse_weights()[l] : 0.0;
      EXPECT_NEAR(-theta, expect, 1e-9 * cmax) << "window " << i << " sample " << l;
    }
  }
}

// g over readings at rest at the given times (after the first 200).
NullStats IrregularNullStatistic(const ArmModel& arm, const MomentumGlrConfig& c, const std::vector<double>& times,
                                 std::uint64_t seed, bool friction_compensation) {
  const std::vector<MeasuredState> xs = Retimed(AtRest(arm, static_cast<long>(times.size()), c.noise_std, seed), times);
  MomentumGlr glr(arm, c, friction_compensation, 1e-3);
  NullStats st;
  int n = 0;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const double g = glr.Update(xs[k]);
    if (k < 200 || !glr.armed()) continue;
    st.mean_g += g;
    st.tail += g > 9.21;
    ++n;
  }
  st.mean_g /= n;
  st.tail /= n;
  return st;
}

TEST(MomentumGlr, UnderEncoderNoiseAloneOnIrregularTimesTheStatisticIsChiSquareTwo) {
  // As on the uniform grid: g ~ χ²₂, mean 2, P(g > 9.21) = 1 %; 40 000
  // samples of a sliding window weigh like ≈ 1 000 independent ones (mean
  // ± 0.063 per σ): mean within 0.25 (4σ), the tail within 0.5 %. Times:
  // intervals uniform in [0.5, 9] ms; then a 1 ms grid losing 2 % of its
  // samples with every lost sample a long interval (nuisance columns). Both
  // for a frictionless rigid arm (the encoders' path alone) and, at rest,
  // with friction (slope f_c/v_s) and elastic joints on the averaged
  // velocity: the velocity path through the actual-time stencil and c. With
  // the uniform weights' covariance instead (Σa² of the nominal stencil,
  // ‖w‖² of the grid), the mean would be off by far more than 0.25.
  const std::vector<double> jittered = JitteredTimes(40000, 0.5e-3, 9e-3, 51);
  const std::vector<double> dropped = GridWithDrops(40000, 0.02, 52);
  for (int times = 0; times < 2; ++times) {
    for (int arm_kind = 0; arm_kind < 3; ++arm_kind) {
      ArmModel arm = arm_kind == 0 ? TestArm(false) : arm_kind == 1 ? TestArm(true) : FlexibleTestArm();
      MomentumGlrConfig c;
      c.windows = {16};
      c.noise_tracking_time = 0.0;
      c.friction_velocity_error = 0.0;
      if (arm_kind > 0) {
        for (LinkParameters& l : arm.links) l.coulomb_friction = 0.1;
        c.velocity_window = 8;
        c.velocity_order = 2;
      }
      if (times == 1) c.long_interval = 1.5e-3;
      const NullStats st =
          IrregularNullStatistic(arm, c, times == 0 ? jittered : dropped, 60 + 3 * times + arm_kind, arm_kind > 0);
      const char* what = arm_kind == 0 ? "rigid" : arm_kind == 1 ? "rigid, friction" : "flexible, friction";
      EXPECT_NEAR(st.mean_g, 2.0, 0.25) << what << (times == 0 ? ", jittered" : ", lost samples");
      EXPECT_NEAR(st.tail, 0.01, 0.005) << what << (times == 0 ? ", jittered" : ", lost samples");
      std::printf("%s, %s: mean g %.3f, P(g > 9.21) %.4f\n", what, times == 0 ? "jittered" : "lost samples", st.mean_g,
                  st.tail);
    }
  }
}

TEST(MomentumGlr, StepOfExternalTorqueOnIrregularTimesIsEstimatedWithoutBias) {
  // Noise-free, exact model, intervals uniform in [0.5, 9] ms: W samples
  // after a step at sample 200, window W's θ̂ = τ_e up to the discretization
  // of β and D. With the plant's velocity that is the trapezoid on g(q) in
  // the intervals after the step, where q starts as ½q̈t²: Δt³/6 · |ĝ'q̈|/2
  // ≈ 5e-6 N·m·s over a 9 ms interval, ≈ 1e-4 of θ: measured ≤ 1.7e-4 on
  // every window, 4e-4 allowed. The sensor's backward difference lags q̇ by
  // Δt_k/2, which varies with the interval, and Ĉᵀq̇ on it grows with the
  // window's time (up to 150 ms here): measured ≤ 1.1e-4·W, 2e-4·W allowed
  // (the 1 ms grid's 3e-6·W, test above, × E[Δt]²/Δt₀² ≈ 23 × the lag's
  // share). A weight wrong by one sample's interval gives > 1e-2.
  const ArmModel arm = TestArm(false);
  const JointVector tau_e = (JointVector(2) << 0.8, -0.5).finished();
  const MomentumGlrConfig c;
  double worst[2] = {0.0, 0.0};
  for (int exact = 0; exact < 2; ++exact) {
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
      const std::vector<double> times =
          JitteredTimes(200 + static_cast<std::size_t>(c.windows.back()) + 1, 0.5e-3, 9e-3, 70 + seed);
      const std::vector<MeasuredState> xs = SimulateAt(arm, tau_e, times[200], times, 0.0, 1, exact == 1);
      for (std::size_t i = 0; i < c.windows.size(); ++i) {
        MomentumGlrConfig one = c;
        one.windows = {c.windows[i]};
        MomentumGlr only(arm, one, false, 1e-3);
        Feed(&only, std::vector<MeasuredState>(xs.begin(), xs.begin() + 200 + c.windows[i] + 1));
        ASSERT_TRUE(only.armed());
        const double err = (only.estimate() - tau_e).cwiseAbs().maxCoeff() / tau_e.norm();
        EXPECT_LT(err, exact ? 4e-4 : 2e-4 * c.windows[i]) << seed << " W " << c.windows[i];
        worst[exact] = std::max(worst[exact], exact ? err : err / c.windows[i]);
      }
    }
  }
  std::printf("irregular times, noise-free step: largest error %.2g·W relative (%.2g with the plant's velocity)\n",
              worst[0], worst[1]);
  // With encoder noise: z = (θ̂ − τ_e)/std of the aligned window (W = 16)
  // over 200 runs, each on its own times, has mean 0 within 4/√200 = 0.28
  // and standard deviation 1 within 0.2 (4σ of the sample std of 200
  // normal draws, ±0.05): unbiased, and the covariance right for the
  // actual times. The windows span ≈ 5× the grid's time, so std(θ̂) is
  // ≈ 30× smaller (5e-4 N·m for joint 2) and the discretization above
  // would be 4σ at this τ_e: a tenth of it makes that ≤ 0.1σ (the lag's
  // share is quadratic in τ_e, the rest linear).
  const JointVector small = tau_e / 10.0;
  MomentumGlrConfig aligned = c;
  aligned.windows = {16};
  double sum[2] = {0, 0}, sum2[2] = {0, 0};
  const int runs = 200;
  for (int r = 0; r < runs; ++r) {
    const std::vector<double> times = JitteredTimes(200 + 16 + 1, 0.5e-3, 9e-3, 1000 + static_cast<std::uint32_t>(r));
    const std::vector<MeasuredState> xs =
        SimulateAt(arm, small, times[200], times, c.noise_std, 2000 + static_cast<std::uint64_t>(r));
    MomentumGlr glr(arm, aligned, false, 1e-3);
    Feed(&glr, xs);
    for (int j = 0; j < 2; ++j) {
      const double z = (glr.estimate()[j] - small[j]) / glr.estimate_std()[j];
      sum[j] += z;
      sum2[j] += z * z;
    }
  }
  for (int j = 0; j < 2; ++j) {
    const double mean = sum[j] / runs, sd = std::sqrt(sum2[j] / runs - mean * mean);
    EXPECT_NEAR(mean, 0.0, 0.28) << j;
    EXPECT_NEAR(sd, 1.0, 0.2) << j;
    std::printf("joint %d: z mean %.3f, std %.3f\n", j, mean, sd);
  }
}

TEST(MomentumGlr, IsArmedOnlyOnceTheShortestWindowIsFull) {
  // L + W_min samples from the first (the reset sample counts): g is 0 and
  // armed() false before, on the grid and on irregular times alike.
  const ArmModel arm = TestArm(false);
  const MomentumGlrConfig c;
  const std::size_t first = static_cast<std::size_t>(c.baseline + c.windows.front());
  for (int irregular = 0; irregular < 2; ++irregular) {
    std::vector<MeasuredState> xs = AtRest(arm, 200, c.noise_std, 81);
    if (irregular) xs = Retimed(xs, JitteredTimes(xs.size(), 0.5e-3, 9e-3, 82));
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
  }
}

TEST(MomentumGlr, GapsUpToMaxGapAreBridgedLongerOnesRestart) {
  // A 30 ms interval (inside max_gap = 50 ms) on a 1 ms grid: D continues
  // and the test stays armed through it; a 60 ms one restarts it (D = 0)
  // and armed() is false for the L + W_min − 1 samples until the shortest
  // window is full again (the sample after the gap is the first).
  const ArmModel arm = TestArm(false);
  const MomentumGlrConfig c;
  const std::size_t first = static_cast<std::size_t>(c.baseline + c.windows.front());
  for (double gap : {0.03, 0.06}) {
    std::vector<double> times(400);
    for (std::size_t k = 0; k < times.size(); ++k) times[k] = static_cast<double>(k) * 1e-3 + (k >= 200 ? gap : 0.0);
    const std::vector<MeasuredState> xs = Retimed(AtRest(arm, 400, c.noise_std, 91), times);
    MomentumGlr glr(arm, c, false, 1e-3);
    std::size_t unarmed_after = 0;
    for (std::size_t k = 0; k < xs.size(); ++k) {
      glr.Update(xs[k]);
      if (k == 200) {
        EXPECT_EQ(glr.integrated_balance().isZero(0.0), gap > c.max_gap) << gap;
      }
      if (k >= 200) unarmed_after += !glr.armed();
    }
    EXPECT_EQ(unarmed_after, gap > c.max_gap ? first - 1 : 0) << gap;
  }
  // max_gap 0: every interval longer than the nominal period restarts; a
  // shorter one never does.
  MomentumGlrConfig strict = c;
  strict.max_gap = 0.0;
  MomentumGlr glr(arm, strict, false, 1e-3);
  std::vector<double> times(300);
  for (std::size_t k = 0; k < times.size(); ++k) times[k] = static_cast<double>(k) * 1e-3 - (k >= 150 ? 5e-4 : 0.0);
  for (const MeasuredState& x : Retimed(AtRest(arm, 300, c.noise_std, 92), times)) glr.Update(x);
  EXPECT_TRUE(glr.armed());
  MeasuredState late = AtRest(arm, 1, c.noise_std, 93)[0];
  late.time = times.back() + 1.5e-3;
  glr.Update(late);
  EXPECT_FALSE(glr.armed());
  EXPECT_THROW(MomentumGlr(
                   arm,
                   [] {
                     MomentumGlrConfig b;
                     b.max_gap = -1.0;
                     return b;
                   }(),
                   false, 1e-3),
               std::invalid_argument);
}

// A moving arm: the test arm tracking q_d = q₀ + 0.5 sin(πt) rad (≤ 1.6
// rad/s) by computed gravity and PD on the readings (K_p 400 N·m/rad, K_d 40
// N·m·s/rad on the backward-difference velocity: its noise, √2σ/Δt ≈ 0.012
// rad/s, makes the torque vary by ≈ 0.5 N·m from sample to sample), 1 kHz,
// the exact closed loop (RK4 at 10 kHz). Each sample's torque is the one
// over the period that ended there (WithHeldTorque).
std::vector<MeasuredState> TrackSinusoid(const ArmModel& arm, long samples, double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  const JointVector q0 = (JointVector(2) << 0.3, 0.7).finished();
  JointVector q = q0, qd = JointVector::Zero(2);
  qd.setConstant(0.5 * M_PI);
  std::vector<MeasuredState> out;
  for (long k = 0; k < samples; ++k) {
    const double t = static_cast<double>(k) * 1e-3;
    MeasuredState x;
    x.step = k;
    x.time = t;
    x.q = q;
    for (int j = 0; j < 2; ++j) x.q[j] += noise(rng);
    x.qd = out.empty() ? qd : JointVector((x.q - out.back().q) / 1e-3);
    x.theta = x.q;
    x.thetad = x.qd;
    const JointVector q_d = q0 + JointVector::Constant(2, 0.5 * std::sin(M_PI * t));
    const JointVector v_d = JointVector::Constant(2, 0.5 * M_PI * std::cos(M_PI * t));
    x.tau_motor = model::GravityTorque(arm, x.q) + 400.0 * (q_d - x.q) + 40.0 * (v_d - x.qd);
    out.push_back(x);
    for (int i = 0; i < 10; ++i) {
      const double h = 1e-4;
      auto f = [&](const JointVector& qq, const JointVector& vv) {
        return model::ForwardDynamics(arm, qq, vv, x.tau_motor, JointVector::Zero(2));
      };
      const JointVector a1 = f(q, qd);
      const JointVector a2 = f(q + h / 2 * qd, qd + h / 2 * a1);
      const JointVector a3 = f(q + h / 2 * (qd + h / 2 * a1), qd + h / 2 * a2);
      const JointVector a4 = f(q + h * (qd + h / 2 * a2), qd + h * a3);
      q += h * (qd + h / 6 * (a1 + a2 + a3));
      qd += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    }
  }
  return test::WithHeldTorque(out);
}

TEST(MomentumGlr, LostSamplesOnAMovingArmAreAbsorbedByTheNuisanceColumns) {
  // The arm above, exact model, readings lost for 30 ms every 0.4 s. The
  // kept sample after a gap carries the torque of its own period only: the
  // 29 ms before are unrecorded, an impulse error of ≈ 8e-3 and 2.3e-2
  // N·m·s (joints 1 and 2: the PD torque follows the motion and the
  // velocity noise), a ramp of D that is ≈ 40 and 420 σ_D 10 ms later (σ_D
  // = σ√(M̂M̂ᵀ)_jj = 6e-6 and 1.4e-6 N·m·s²), beside the trapezoid's step
  // of 5–9 σ_D (docs/theory/glr.md, the table). With the nuisance offset
  // and slope from each gap on, the windows that hold it are blind to
  // exactly that and g stays at its χ²₂ level: measured 9.6 after the gaps,
  // 11 over the whole uniform run; 40 allowed (P(χ²₂ > 40) = 2e-9). Without
  // them (long_interval above the gap) the same samples read g ≈ 3e7 (>
  // 400 required).
  const ArmModel arm = TestArm(false);
  const std::vector<MeasuredState> full = TrackSinusoid(arm, 6000, 8.5e-6, 101);
  std::vector<MeasuredState> kept;
  std::vector<bool> after_gap;  // within 80 samples after a gap
  long since = 1000;
  for (std::size_t k = 0; k < full.size(); ++k) {
    if (k >= 800 && k % 400 == 0) {
      k += 29;  // samples k … k + 29 lost: a 31 ms interval
      since = 0;
      continue;
    }
    kept.push_back(full[k]);
    after_gap.push_back(since++ < 80);
  }
  double largest[2] = {0, 0};
  for (int nuisance = 0; nuisance < 2; ++nuisance) {
    MomentumGlrConfig c;
    c.long_interval = nuisance ? 0.01 : 0.04;
    MomentumGlr glr(arm, c, false, 1e-3);
    for (std::size_t k = 0; k < kept.size(); ++k) {
      const double g = glr.Update(kept[k]);
      ASSERT_TRUE(k + 1 < static_cast<std::size_t>(c.baseline + c.windows.front()) || glr.armed()) << k;
      if (k > 200 && after_gap[k]) largest[nuisance] = std::max(largest[nuisance], g);
    }
  }
  MomentumGlr uniform(arm, MomentumGlrConfig(), false, 1e-3);
  double uniform_largest = 0.0;
  for (std::size_t k = 0; k < full.size(); ++k) {
    const double g = uniform.Update(full[k]);
    if (k > 200) uniform_largest = std::max(uniform_largest, g);
  }
  std::printf(
      "moving arm, 30 ms gaps: largest g after a gap %.1f with the nuisance columns, %.1f without; "
      "%.1f on the whole grid\n",
      largest[1], largest[0], uniform_largest);
  EXPECT_LT(largest[1], 40.0);
  EXPECT_GT(largest[0], 400.0);
}

TEST(MomentumGlr, NoiseTrackingOnIrregularTimesUsesTheDividedDifference) {
  // The third divided difference over the actual times, scaled to the grid's
  // (1, −3, 3, −1) and normalized by σ² Σa_i², on intervals in [0.5, 9] ms:
  // readings twice as noisy as noise_std read a scale of 4, the nominal
  // noise ≈ 1 (never below: max(·, 1) of a running mean lifts its average
  // to ≈ 1.1). The EMA over τ = 0.2 s holds ≈ 40 samples at these
  // intervals (correlated over 4: ±45 % per sample), so the scale is
  // averaged over the last 2 500 samples: ±0.1 at most, 4 ± 0.6 allowed
  // (measured 4.1–4.4: the squared noise of the quantity is χ²₁, skewed).
  // Normalized by the grid's 20σ² instead, Σa_i² (20 (Δt₀/Δt)⁶ for equal
  // intervals Δt: 64× at 0.5 ms, 2e-6× at 9 ms) would throw it anywhere.
  const ArmModel arm = TestArm(false);
  MomentumGlrConfig c;
  c.windows = {16};
  const std::vector<double> times = JitteredTimes(3000, 0.5e-3, 9e-3, 111);
  for (double scale : {2.0, 1.0}) {
    MomentumGlr glr(arm, c, false, 1e-3);
    JointVector mean = JointVector::Zero(2);
    const std::vector<MeasuredState> xs = Retimed(AtRest(arm, 3000, scale * c.noise_std, 112), times);
    for (std::size_t k = 0; k < xs.size(); ++k) {
      glr.Update(xs[k]);
      if (k >= 500) mean += glr.noise_scale() / 2500.0;
    }
    std::printf("noise ×%.0f on irregular times: mean scale %.3f %.3f\n", scale, mean[0], mean[1]);
    if (scale == 2.0) {
      EXPECT_GT(mean.minCoeff(), 3.4);
      EXPECT_LT(mean.maxCoeff(), 4.6);
    } else {
      EXPECT_LT(mean.maxCoeff(), 1.3);
    }
  }
}

TEST(MomentumGlr, ConfigReadsTheSamplingKeysAndWritesThemWhereTheyDiffer) {
  // max_gap and long_interval are optional keys; the text of a config at
  // their defaults leaves them out, so its threshold identity hash is that
  // of the shipped configs without them.
  const std::string shipped = std::string(CDI_SOURCE_DIR) + "/config/observers/momentum_glr.yaml";
  const ObserverConfig c = LoadObserverConfig(shipped, 2);
  EXPECT_EQ(c.glr.max_gap, MomentumGlrConfig().max_gap);
  EXPECT_EQ(c.glr.long_interval, MomentumGlrConfig().long_interval);
  EXPECT_EQ(ObserverConfigText(c).find("max_gap"), std::string::npos);
  ObserverConfig changed = c;
  changed.glr.max_gap = 0.02;
  changed.glr.long_interval = 0.003;
  const std::string path = ::testing::TempDir() + "momentum_glr_sampling.yaml";
  SaveObserverConfig(changed, path, "sampling keys");
  const ObserverConfig back = LoadObserverConfig(path, 2);
  EXPECT_EQ(back.glr.max_gap, 0.02);
  EXPECT_EQ(back.glr.long_interval, 0.003);
  EXPECT_NE(ObserverConfigText(back), ObserverConfigText(c));
}

TEST(MomentumGlr, StillWindowsAtRestAreChiSquareTwoAndNeverTestedOnAMovingArm) {
  // A still window (a ramp fit over L + W with the quadratic baseline) is
  // tested while every link angle stays within ±still_range/2: at rest,
  // with Coulomb friction on the links, g is χ²₂ as for the other windows
  // (mean 2 within 0.25, P(g > 9.21) = 1 % within 0.5 %, as the at-rest
  // test above). On the tracked sinusoid (0.5 rad amplitude) the angles
  // leave the range within a few samples, so the window is never tested:
  // a configuration of still windows alone is never armed.
  ArmModel arm = TestArm(true);
  for (LinkParameters& l : arm.links) l.coulomb_friction = 0.1;
  MomentumGlrConfig c = AtRestConfig();
  c.windows = {};
  c.still_windows = {64};
  c.still_baseline = 128;
  const NullStats st = AtRestStatistic(arm, c, 1.0, 25);
  EXPECT_NEAR(st.mean_g, 2.0, 0.25);
  EXPECT_NEAR(st.tail, 0.01, 0.005);
  std::printf("still window at rest: mean g %.3f, P(g > 9.21) %.4f\n", st.mean_g, st.tail);
  MomentumGlr at_rest(arm, c, true, 1e-3);
  for (const MeasuredState& x : AtRest(arm, 400, c.noise_std, 26)) at_rest.Update(x);
  EXPECT_TRUE(at_rest.armed());
  EXPECT_TRUE(at_rest.still_window());
  EXPECT_EQ(at_rest.still_samples(), static_cast<std::size_t>(c.still_baseline + c.still_windows[0]));
  MomentumGlr moving(arm, c, true, 1e-3);
  std::size_t longest = 0;
  for (const MeasuredState& x : TrackSinusoid(arm, 3000, c.noise_std, 27)) {
    moving.Update(x);
    EXPECT_FALSE(moving.armed());
    longest = std::max(longest, moving.still_samples());
  }
  EXPECT_LT(longest, static_cast<std::size_t>(c.still_baseline + c.still_windows[0]));
  std::printf("moving: the longest still period %zu samples\n", longest);
}

TEST(MomentumGlr, StillWindowsGatherASlowPushThatTheRampBankHardlySees) {
  // The still bank's reason (docs/theory/glr.md#an-arm-that-holds-still):
  // 1 N·m per second on both joints of the arm at rest. The ramp bank's
  // windows (up to 64 after 128, with the trend) see the change of slope at
  // the onset only, while it lies inside them; a still window of 256 after
  // 384 has no trend column and gathers the whole rise against a baseline
  // four times longer. Compared: the ramp bank's largest g over the 200 ms
  // after the onset against the still window's g at 200 ms. Noise-free,
  // exact model, so the ratio is deterministic (in the output); a factor 10
  // asserted. The arm is not held (gravity compensation alone, so the push
  // moves it by a few mrad): still_range is widened to keep the window tested.
  const ArmModel arm = TestArm(false);
  const long onset = 700, after = 200;
  const std::vector<MeasuredState> xs = SlowPush(arm, onset, after);
  MomentumGlrConfig ramps;
  ramps.windows = {};
  ramps.ramp_windows = {16, 32, 64};
  MomentumGlr ramp_bank(arm, ramps, false, 1e-3);
  std::vector<double> ramp_g;
  Feed(&ramp_bank, xs, &ramp_g);
  const double ramp_best = *std::max_element(ramp_g.begin() + onset, ramp_g.end());
  MomentumGlrConfig still = ramps;
  still.ramp_windows = {};
  still.still_windows = {256};
  still.still_range = 1.0;
  MomentumGlr still_bank(arm, still, false, 1e-3);
  Feed(&still_bank, xs);
  ASSERT_TRUE(still_bank.still_window());
  std::printf("ramp bank's largest g over %ld ms %.4g; still window's g at %ld ms %.4g (×%.1f)\n", after, ramp_best,
              after, still_bank.statistic(), still_bank.statistic() / ramp_best);
  EXPECT_GT(still_bank.statistic(), 10.0 * ramp_best);
}

TEST(MomentumGlr, ConfigReadsTheRampBankAndWritesItBack) {
  // momentum_glr_ramp.yaml's ramp and balance keys round-trip through the
  // text a threshold's identity hashes; the step-only config's text has none.
  const std::string dir = std::string(CDI_SOURCE_DIR) + "/config/observers/";
  const ObserverConfig ramp = LoadObserverConfig(dir + "momentum_glr_ramp.yaml", 2);
  EXPECT_EQ(ramp.glr.ramp_windows, (std::vector<int>{16, 32, 64}));
  EXPECT_EQ(ramp.glr.ramp_baseline, 128);
  EXPECT_TRUE(ramp.glr.ramp_trend);
  EXPECT_EQ(ramp.glr.balance, GlrBalance::kTotal);
  EXPECT_EQ(ObserverConfigText(LoadObserverConfig(dir + "momentum_glr.yaml", 2)).find("ramp"), std::string::npos);
  ObserverConfig changed = ramp;
  changed.glr.ramp_trend = false;
  changed.glr.ramp_baseline = 64;
  changed.glr.balance = GlrBalance::kLink;
  const std::string path = ::testing::TempDir() + "momentum_glr_ramp_keys.yaml";
  SaveObserverConfig(changed, path, "ramp keys");
  const ObserverConfig back = LoadObserverConfig(path, 2);
  EXPECT_EQ(back.glr.ramp_windows, ramp.glr.ramp_windows);
  EXPECT_EQ(back.glr.ramp_baseline, 64);
  EXPECT_FALSE(back.glr.ramp_trend);
  EXPECT_EQ(back.glr.balance, GlrBalance::kLink);
  EXPECT_NE(ObserverConfigText(back), ObserverConfigText(ramp));
  // The still bank: its keys only where it has windows.
  EXPECT_EQ(ObserverConfigText(LoadObserverConfig(dir + "momentum_glr.yaml", 2)).find("still"), std::string::npos);
  changed.glr.still_windows = {128, 256};
  changed.glr.still_baseline = 256;
  changed.glr.still_range = 2e-3;
  SaveObserverConfig(changed, path, "still keys");
  const ObserverConfig still = LoadObserverConfig(path, 2);
  EXPECT_EQ(still.glr.still_windows, (std::vector<int>{128, 256}));
  EXPECT_EQ(still.glr.still_baseline, 256);
  EXPECT_EQ(still.glr.still_range, 2e-3);
}

}  // namespace
}  // namespace cdi::observer
