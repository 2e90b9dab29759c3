// The detection loop (monitor.h) against its steps wired by hand, bit for
// bit, for an observer (a band) and the GLR (a joint test); its restart and
// hold-off; its evaluator's episodes on a recorded residual.
#include "cdi/observer/monitor.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "cdi/model/chain_dynamics.h"
#include "test_arm_sim.h"

namespace cdi::observer {

using model::ArmModel;
using model::JointVector;
using model::MeasuredState;
using test::Simulate;
using test::TestArm;
using test::WithHeldTorque;
namespace {

const JointVector kTauE = (JointVector(2) << 0.8, -0.5).finished();

ObserverConfig SecondOrder() {
  ObserverConfig c;
  c.name = "second_order";
  c.gains.kind = ObserverKind::kSecondOrder;
  c.gains.k1 = JointVector::Constant(2, 1000.0);
  c.gains.k2 = JointVector::Constant(2, 250000.0);
  c.gains.k3 = JointVector::Constant(2, 100.0);
  return c;
}

Threshold ConstantBand(double k5) {
  Threshold th;
  th.r0 = JointVector::Zero(2);
  th.k4 = JointVector::Zero(2);
  th.k5 = JointVector::Constant(2, k5);
  th.active_after = 0.2;
  return th;
}

struct Case {
  ObserverConfig config;
  Threshold threshold;
};

std::vector<Case> Cases() {
  Case glr{LoadObserverConfig(std::string(CDI_SOURCE_DIR) + "/config/observers/momentum_glr.yaml", 2),
           ConstantBand(0.0)};
  glr.threshold.joint_limit = 40.0;  // g > 40: far above χ²₂ noise, well below a 0.8 N·m step's g
  return {{SecondOrder(), ConstantBand(0.05)}, glr};
}

TEST(Monitor, EqualsItsStepsWiredByHandBitForBit) {
  // A step of τ_e at 0.5 s on the test arm at rest, noise-free. The
  // monitors live in a vector that reallocates (their force model must not
  // move with them).
  const ArmModel arm = TestArm(true);
  const std::vector<MeasuredState> xs = WithHeldTorque(Simulate(arm, kTauE, 500, 800, 0.0, 3));
  for (const Case& c : Cases()) {
    std::vector<Monitor> monitors;
    for (int i = 0; i < 3; ++i) monitors.emplace_back(c.config, c.threshold, arm, 1e-3);
    Monitor& monitor = monitors[1];
    ResidualDetector detector(c.config, arm, 1e-3);
    CollisionDetector logic(2);
    model::ChainDynamics force_model(detector.model());
    JointVector lo(2), hi(2);
    int latches = 0;
    for (std::size_t k = 0; k < xs.size(); ++k) {
      const MeasuredState& x = xs[k];
      const bool latched = k == 0 ? monitor.Restart(x, 0.0) : monitor.Update(x);
      if (k == 0) {
        detector.Reset(x);
      } else {
        detector.Update(x);
      }
      c.threshold.Band(x.time, x.qd, detector.band_scale(), &lo, &hi);
      const bool by_hand =
          logic.Update(x.time, detector.residual(), lo, hi, c.threshold.JointAlarm(x.time, detector.statistic()),
                       c.threshold.JointBandSigmas());
      ASSERT_EQ(latched, by_hand) << c.config.name << " at sample " << k;
      ASSERT_EQ(monitor.residual(), detector.residual()) << c.config.name << " at sample " << k;
      ASSERT_EQ(monitor.evaluator().lower(), lo);
      ASSERT_EQ(monitor.evaluator().upper(), hi);
      if (!latched) continue;
      ++latches;
      const Eigen::Vector3d f =
          EstimateDistalForce(force_model, x.q, *logic.detection().collision_link, detector.residual());
      EXPECT_EQ(monitor.detection().force_estimate, f) << c.config.name;
      EXPECT_GT(f.norm(), 0.0);
    }
    const Detection& d = monitor.detection();
    EXPECT_EQ(latches, 1) << c.config.name;
    ASSERT_TRUE(d.collision_time) << c.config.name << ": the step was missed";
    EXPECT_GE(*d.collision_time, 0.5) << c.config.name << ": latched before the step";
    EXPECT_LT(*d.collision_time, 0.55) << c.config.name;
    EXPECT_EQ(d.collision_link, logic.detection().collision_link);
    EXPECT_EQ(d.collision_link, std::optional<int>(1)) << c.config.name << ": τ_e,2 ≠ 0 names link 2 (eq. 14)";
  }
}

TEST(Monitor, RestartHoldsTheBandOffWhileTheDetectorSettles) {
  // τ_e acts from the start; a restart at 0.4 s sets r = 0 and holds the
  // band off for 50 ms. The observer (poles at 500 /s) rebuilds r within
  // about 10 ms, so it latches at the hold-off's end, not before.
  const ArmModel arm = TestArm(true);
  const std::vector<MeasuredState> xs = WithHeldTorque(Simulate(arm, kTauE, 0, 600, 0.0, 1));
  Monitor monitor(SecondOrder(), ConstantBand(0.05), arm, 1e-3);
  monitor.HoldOff(0.3);  // the detector's own start-up (active_after 0.2) and some
  std::optional<double> latched_at;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const bool restart = k == 400;
    if (k == 0 ? monitor.Restart(xs[k], 0.0) : restart ? monitor.Restart(xs[k], 0.05) : monitor.Update(xs[k])) {
      latched_at = xs[k].time;
    }
    if (k == 399) {
      ASSERT_TRUE(monitor.detection().collision) << "a constant τ_e of 0.8 N·m is outside a 0.05 N·m band";
      monitor.ClearCollision();
    }
    if (restart) {
      EXPECT_EQ(monitor.residual(), JointVector::Zero(2));
    }
  }
  ASSERT_TRUE(latched_at);
  EXPECT_GE(*latched_at, 0.45 - 1e-9);
  EXPECT_LE(*latched_at, 0.4515);  // the hold-off's end, within a sample's rounding of 0.4 + 0.05

  // A later hold-off in force is kept: braking (held off for good), then a restart.
  Monitor braking(SecondOrder(), ConstantBand(0.05), arm, 1e-3);
  braking.Restart(xs[0], 0.0);
  braking.HoldOff(std::numeric_limits<double>::infinity());
  for (std::size_t k = 1; k < xs.size(); ++k) {
    EXPECT_FALSE(k == 400 ? braking.Restart(xs[k], 0.05) : braking.Update(xs[k])) << k;
  }
  EXPECT_FALSE(braking.detection().armed);
}

TEST(Monitor, WithoutAThresholdComputesResidualsOnly) {
  const ArmModel arm = TestArm(true);
  const std::vector<MeasuredState> xs = WithHeldTorque(Simulate(arm, kTauE, 100, 300, 1e-5, 2));
  for (const Case& c : Cases()) {
    Monitor monitor(c.config, std::nullopt, arm, 1e-3);
    ResidualDetector detector(c.config, arm, 1e-3);
    EXPECT_FALSE(monitor.evaluates());
    for (const MeasuredState& x : xs) {
      EXPECT_FALSE(monitor.Update(x));
      ASSERT_EQ(monitor.residual(), detector.Update(x)) << c.config.name;
      ASSERT_EQ(monitor.detector().statistic(), detector.statistic());
    }
  }
}

TEST(ResidualEvaluator, ReleasingEndedEpisodesLatchesEachOnce) {
  // A recorded residual: three episodes outside a ±1 N·m band, 5 samples
  // each, 5 samples apart. Released after each episode: three latches; kept
  // latched: one. No force model: the estimate stays zero, and asking for
  // one is an error.
  const JointVector q = JointVector::Zero(2), qd = JointVector::Zero(2), scale = JointVector::Ones(2);
  Threshold th = ConstantBand(1.0);
  th.active_after = 0.0;
  for (const bool release : {true, false}) {
    ResidualEvaluator e(th, 2);
    int latches = 0;
    for (int k = 0; k < 30; ++k) {
      const JointVector r = JointVector::Constant(2, (k / 5) % 2 == 0 ? 2.0 : 0.0);
      latches += e.Update(k * 1e-3, q, qd, r, scale, 0.0) ? 1 : 0;
      if (release) e.ReleaseEndedEpisode();
    }
    EXPECT_EQ(latches, release ? 3 : 1);
    EXPECT_EQ(e.detection().force_estimate, Eigen::Vector3d::Zero());
    EXPECT_THROW(e.EstimateForce(q, 1, JointVector::Ones(2)), std::logic_error);
  }
}

}  // namespace
}  // namespace cdi::observer
