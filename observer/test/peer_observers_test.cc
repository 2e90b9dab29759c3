// The peers from the literature against their own analytic behaviour: the
// sliding-mode observer's linear part is a known second-order filter and
// its super-twisting part converges in finite time; the Kalman observer's
// innovations under noise alone have the variance it predicts, and it
// estimates a constant τ_e without bias.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cdi/observer/kalman_momentum_observer.h"
#include "cdi/observer/momentum_observer.h"
#include "cdi/observer/observer_config.h"
#include "cdi/observer/residual_detector.h"
#include "cdi/observer/sliding_mode_observer.h"
#include "test_arm_sim.h"

namespace cdi::observer {

using model::ArmModel;
using model::JointVector;
using model::MeasuredState;
using test::AtRest;
using test::Simulate;
using test::TestArm;
using test::WithHeldTorque;
namespace {

const JointVector kTauE = (JointVector(2) << 0.8, -0.5).finished();

TEST(SlidingModeObserver, LinearPartFollowsItsSecondOrderStepResponse) {
  // T1 = T2 = 0, S1 = 60, S2 = 800: poles −20 and −40 /s, so a unit step
  // gives r(t) = 1 − 2e^{−20t} + e^{−40t}. Explicit Euler at 1 ms errs by
  // about pole·Δt/2 = 2 % of the transient: 0.03 × |τ_e| allowed. Exact
  // model, noise-free; the step at sample 200.
  SlidingModeGains g{JointVector::Zero(2), JointVector::Zero(2), JointVector::Constant(2, 60.0),
                     JointVector::Constant(2, 800.0)};
  const ArmModel arm = TestArm(false);
  SlidingModeObserver o(arm, g, false);
  const std::vector<MeasuredState> xs = WithHeldTorque(Simulate(arm, kTauE, 200, 500, 0.0, 1));
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const JointVector& r = o.Update(xs[k]);
    if (k == 199) {
      EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-9);
    }
    for (long at : {10, 30, 100, 290}) {
      if (static_cast<long>(k) != 200 + at) continue;
      const double t = static_cast<double>(at) * 1e-3, expect = 1.0 - 2.0 * std::exp(-20.0 * t) + std::exp(-40.0 * t);
      for (int j = 0; j < 2; ++j) EXPECT_NEAR(r[j], expect * kTauE[j], 0.03 * std::abs(kTauE[j])) << at << " ms";
    }
  }
}

TEST(SlidingModeObserver, SuperTwistingReachesAConstantTorqueInFiniteTime) {
  // Super-twisting alone (S1 = S2 = 0, T1 = 5, T2 = 20): after the step the
  // estimate reaches τ_e and stays within the chattering T2·Δt = 0.02 N·m of
  // it, noise-free; 0.3 s after the step within 0.05 N·m.
  SlidingModeGains g{JointVector::Constant(2, 5.0), JointVector::Constant(2, 20.0), JointVector::Zero(2),
                     JointVector::Zero(2)};
  const ArmModel arm = TestArm(false);
  SlidingModeObserver o(arm, g, false);
  const std::vector<MeasuredState> xs = WithHeldTorque(Simulate(arm, kTauE, 200, 800, 0.0, 1));
  double worst_late = 0.0;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const JointVector& r = o.Update(xs[k]);
    if (k >= 500) worst_late = std::max(worst_late, (r - kTauE).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_late, 0.05);
  std::printf("super-twisting, 0.3-0.6 s after the step: |r - tau_e| <= %.4f N·m\n", worst_late);
}

TEST(SlidingModeObserver, LongIntervalsAreIntegratedInStableSubsteps) {
  // The linear part at the shipped gains (S1 = 120, S2 = 3200: poles −40 and
  // −80 /s) on every 30th sample (30 ms apart, as across a recording's gap):
  // one explicit Euler step of 30 ms has |1 − 80 × 0.03| > 1 and diverges;
  // in substeps of ≤ 0.2/120 s it settles. 0.3–0.6 s after the step
  // (e^{−40 t} ≤ 6e-6 of the transient left) what remains is the data's own
  // error over 30 ms intervals (β by the trapezoid while the arm
  // accelerates, the 1 ms velocity difference): the first-order observer,
  // discretized exactly for any interval, shows it on the same samples
  // (about 3 % here); the substeps may add at most 0.5 % of τ_e to it.
  SlidingModeGains g{JointVector::Zero(2), JointVector::Zero(2), JointVector::Constant(2, 120.0),
                     JointVector::Constant(2, 3200.0)};
  const ArmModel arm = TestArm(false);
  SlidingModeObserver o(arm, g, false);
  // Each kept sample carries the mean of the torques over its 30 ms, the
  // torque that gives the interval's true impulse (the controller's torque
  // changes every millisecond as the arm moves).
  const std::vector<MeasuredState> all = Simulate(arm, kTauE, 210, 811, 0.0, 1);
  std::vector<MeasuredState> every30;
  for (std::size_t k = 0; k < all.size(); k += 30) {
    MeasuredState x = all[k];
    if (k > 0) {
      x.tau_motor.setZero();
      for (std::size_t i = k - 30; i < k; ++i) x.tau_motor += all[i].tau_motor / 30.0;
    }
    x.tau_elastic = x.tau_motor;
    every30.push_back(x);
  }
  double worst_late = 0.0, mo_late = 0.0;
  ObserverGains fo{ObserverKind::kFirstOrder, JointVector::Constant(2, 40.0), JointVector::Zero(2),
                   JointVector::Zero(2)};
  MomentumObserver mo(arm, fo, false, 1e-3);
  for (const MeasuredState& x : every30) {
    const JointVector& rm = mo.Update(x);
    if (x.time >= 0.51) mo_late = std::max(mo_late, ((rm - kTauE).cwiseQuotient(kTauE)).cwiseAbs().maxCoeff());
    const JointVector& r = o.Update(x);
    ASSERT_TRUE(r.allFinite());
    if (x.time >= 0.51) worst_late = std::max(worst_late, ((r - kTauE).cwiseQuotient(kTauE)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_late, mo_late + 0.005);
  EXPECT_LT(mo_late, 0.05);
  std::printf("30 ms intervals, 0.3-0.6 s after the step: |r - tau_e|/|tau_e| <= %.4f (first order: %.4f)\n",
              worst_late, mo_late);
}

TEST(KalmanMomentumObserver, InnovationsUnderNoiseAloneHaveThePredictedVariance) {
  // At rest, encoder noise σ, the velocity the backward difference: the
  // measurement z = M̂q̇ has noise variance (M̂M̂ᵀ)_jj · 2σ²/Δt², which is
  // what velocity_noise_std = √2σ/Δt tells the filter. The normalized
  // innovation squared then averages 1 (χ²₁); the differenced noise is
  // correlated from one sample to the next (lag-1 correlation −½), which
  // the filter ignores, but at its low gain the prediction barely follows
  // the last sample, so the mean stays within 10 % (20 000 samples: ±3 %
  // of sampling error).
  const ArmModel arm = TestArm(false);
  const double sigma = 8.5e-6;
  KalmanObserverConfig c;
  c.torque_rate_variance = 0.1;
  c.velocity_noise_std = std::sqrt(2.0) * sigma / 1e-3;
  KalmanMomentumObserver o(arm, c, false);
  double nis[2] = {0, 0};
  int n = 0;
  for (const MeasuredState& x : WithHeldTorque(AtRest(arm, 20000, sigma, 41))) {
    o.Update(x);
    if (x.step < 500) continue;
    for (int j = 0; j < 2; ++j) nis[j] += o.innovation_nis(j);
    ++n;
  }
  for (int j = 0; j < 2; ++j) EXPECT_NEAR(nis[j] / n, 1.0, 0.1) << j;
  std::printf("Kalman NIS at rest: %.3f %.3f\n", nis[0] / n, nis[1] / n);
}

TEST(KalmanMomentumObserver, EstimatesAConstantTorqueWithoutBiasOfItsOwn) {
  // The random-walk model holds a constant τ_e exactly: noise-free, 0.5 s
  // after the step (≈ 18 time constants of its ≈ 37 rad/s here) r = τ_e up
  // to what the samples themselves carry: the test arm accelerates freely
  // under τ_e and its backward-difference velocity lags q̇ by Δt/2, which a
  // first-order observer (K_O = 40 /s) on the same samples also shows
  // (2.8e-3 N·m). The filter may add no more than 20 % to that.
  const ArmModel arm = TestArm(false);
  KalmanMomentumObserver o(arm, KalmanObserverConfig{0.1, 0.012}, false);
  MomentumObserver ref(arm,
                       ObserverGains{ObserverKind::kFirstOrder, JointVector::Constant(2, 40.0), JointVector::Zero(2),
                                     JointVector::Zero(2)},
                       false, 1e-3);
  for (const MeasuredState& x : WithHeldTorque(Simulate(arm, kTauE, 200, 701, 0.0, 1))) {
    o.Update(x);
    ref.Update(x);
  }
  const double err = (o.residual() - kTauE).cwiseAbs().maxCoeff(),
               ref_err = (ref.residual() - kTauE).cwiseAbs().maxCoeff();
  EXPECT_LT(err, 1.2 * ref_err + 1e-5);
  EXPECT_LT(err, 5e-3);
}

TEST(PeerObservers, ShippedConfigsLoadRoundTripAndRunBehindTheCommonFace) {
  for (const char* name : {"sliding_mode", "kalman"}) {
    const std::string path = std::string(CDI_SOURCE_DIR) + "/config/observers/" + name + ".yaml";
    const ObserverConfig c = LoadObserverConfig(path, 2);
    const std::string copy = ::testing::TempDir() + name + ".yaml";
    SaveObserverConfig(c, copy, "round trip");
    const ObserverConfig back = LoadObserverConfig(copy, 2);
    EXPECT_EQ(back.gains.kind, c.gains.kind);
    EXPECT_EQ(back.sliding.t2, c.sliding.t2);
    EXPECT_EQ(back.kalman.torque_rate_variance, c.kalman.torque_rate_variance);
    const ArmModel arm = TestArm(false);
    ResidualDetector d(c, arm, 1e-3);
    const std::vector<MeasuredState> xs = WithHeldTorque(Simulate(arm, kTauE, 200, 1201, 0.0, 1));
    for (const MeasuredState& x : xs) d.Update(x);
    // The configs' model has +3 % mass: the estimate is τ_e to a few percent.
    EXPECT_LT((d.residual() - kTauE).cwiseAbs().maxCoeff(), 0.1) << name;
  }
}

}  // namespace
}  // namespace cdi::observer
