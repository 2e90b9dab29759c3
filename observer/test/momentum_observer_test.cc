// The discrete observers against their continuous transfer functions
// (eq. 12 and K_O/(s+K_O)), on a plant whose momentum is known in closed
// form: one link turning about a vertical axis (no gravity, no friction,
// M constant, Cᵀq̇ = 0), so ṗ = τ + τ_e exactly.
#include "cdi/observer/momentum_observer.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cdi::observer {

using model::ArmModel;
using model::JointVector;
using model::LinkParameters;
using model::MeasuredState;
namespace {

ArmModel OneLinkTurntable() {
  ArmModel m;
  m.name = "turntable";
  LinkParameters l;
  l.length = 0.5;
  l.mass = 2.0;
  l.com = {0.25, 0.0};
  l.inertia_com = 0.04;
  m.links = {l};
  m.gravity = {0.0, 0.0};
  return m;
}

ObserverGains Gains(ObserverKind kind, double k1, double k2, double k3) {
  ObserverGains g;
  g.kind = kind;
  g.k1 = JointVector::Constant(1, k1);
  g.k2 = JointVector::Constant(1, k2);
  g.k3 = JointVector::Constant(1, k3);
  return g;
}

// Samples of the turntable with held torque tau and an external torque
// step of size `step` at time ts; returns the max |r_k − r_cont(t_k − ts)|.
double MaxErrorAgainstStepResponse(const ObserverGains& g, double ts, double step, double dt, double* max_r = nullptr) {
  const ArmModel arm = OneLinkTurntable();
  const double inertia = arm.links[0].inertia_com + arm.links[0].mass * 0.25 * 0.25;
  MomentumObserver obs(arm, g, false, dt);
  const double tau = 0.3, p0 = 0.2;
  double worst = 0.0, peak = 0.0;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * dt;
    const double p = p0 + tau * t + step * std::max(0.0, t - ts);
    MeasuredState x;
    x.step = k;
    x.time = t;
    x.qd = JointVector::Constant(1, p / inertia);
    x.q = JointVector::Constant(1, 0.1 * t);  // M does not depend on q here
    x.theta = x.q;
    x.thetad = x.qd;
    x.tau_motor = JointVector::Constant(1, tau);
    x.tau_elastic = x.tau_motor;
    const double r = obs.Update(x)[0];
    const double expected = t > ts ? step * ContinuousStepResponse(g.k1[0], g.k2[0], g.k3[0], t - ts) : 0.0;
    worst = std::max(worst, std::abs(r - expected));
    peak = std::max(peak, std::abs(r));
  }
  if (max_r) *max_r = peak;
  return worst;
}

TEST(MomentumObserver, FirstOrderFollowsKoOverSPlusKoExactlyForStepAtSample) {
  // Exact ZOH discretization: for a step at a sample instant the samples are
  // the continuous response to rounding (≈1e-15 relative per step, 2000 steps).
  const double err = MaxErrorAgainstStepResponse(Gains(ObserverKind::kFirstOrder, 50, 0, 0), 0.5, 1.0, 1e-3);
  EXPECT_LT(err, 1e-11);
}

TEST(MomentumObserver, SecondOrderFollowsEq12ExactlyForStepAtSample) {
  for (const auto& g : {Gains(ObserverKind::kSecondOrder, 1000, 250000, 100),  // real poles
                        Gains(ObserverKind::kSecondOrder, 400, 40000, 0),      // double pole
                        Gains(ObserverKind::kSecondOrder, 300, 90000, 20)}) {  // complex poles
    double peak = 0.0;
    EXPECT_LT(MaxErrorAgainstStepResponse(g, 0.5, 2.0, 1e-3, &peak), 1e-10) << g.k1[0];
    EXPECT_GT(peak, 1.9);  // the residual really rose to τ_e = 2
  }
}

TEST(MomentumObserver, StepBetweenSamplesErrsAtMostTheIntervalAverage) {
  // A step at ts inside (t_{k−1}, t_k) is seen as its interval mean: the
  // difference is a pulse of area ≤ Δt·|τ_e| that the observer's impulse
  // response h(t) turns into at most Δt·|τ_e|·max|h|.
  const ObserverGains g = Gains(ObserverKind::kSecondOrder, 1000, 250000, 100);
  double max_h = 0.0;
  for (double t = 0.0; t < 0.05; t += 1e-6) {
    max_h = std::max(max_h, std::abs(ContinuousStepResponse(1000, 250000, 100, t + 1e-7) -
                                     ContinuousStepResponse(1000, 250000, 100, t)) /
                                1e-7);
  }
  const double dt = 1e-3;
  const double err = MaxErrorAgainstStepResponse(g, 0.5004, 1.0, dt);
  EXPECT_LT(err, dt * 1.0 * max_h);
  EXPECT_GT(err, 1e-3);  // and it is a real, not a rounding, difference
}

TEST(MomentumObserver, LongerIntervalAfterALostSampleUsesTheTrueElapsedTime) {
  // Dropping every 7th sample must not change the samples that do arrive.
  const ArmModel arm = OneLinkTurntable();
  const double inertia = arm.links[0].inertia_com + arm.links[0].mass * 0.25 * 0.25;
  const ObserverGains g = Gains(ObserverKind::kSecondOrder, 1000, 250000, 100);
  MomentumObserver all(arm, g, false, 1e-3), gappy(arm, g, false, 1e-3);
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * 1e-3;
    MeasuredState x;
    x.time = t;
    x.q = JointVector::Zero(1);
    x.qd = JointVector::Constant(1, (0.2 + 0.5 * std::max(0.0, t - 0.3)) / inertia);
    x.theta = x.q;
    x.thetad = x.qd;
    x.tau_motor = x.tau_elastic = JointVector::Zero(1);
    const double a = all.Update(x)[0];
    if (k % 7 == 3) continue;
    const double b = gappy.Update(x)[0];
    EXPECT_NEAR(a, b, 1e-10) << "k=" << k;
  }
}

TEST(ContinuousStepResponse, DcGainOneAndInitialSlopeK1) {
  for (double k3 : {0.0, 100.0}) {
    EXPECT_NEAR(ContinuousStepResponse(1000, 250000, k3, 10.0), 1.0, 1e-12);
    EXPECT_NEAR(ContinuousStepResponse(1000, 250000, k3, 1e-8) / 1e-8, 1000.0, 1e-2);
  }
  EXPECT_NEAR(ContinuousStepResponse(5, 0, 0, 0.2), 1 - std::exp(-1.0), 1e-15);
}

}  // namespace
}  // namespace cdi::observer
