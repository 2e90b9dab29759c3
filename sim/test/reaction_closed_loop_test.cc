// Reaction strategies on the real Simbody plant with a compliant obstacle
// (in process): the reflex of eq. 16 lowers the contact force and shortens
// the contact against no reaction, and the arm then holds still.
#include <gtest/gtest.h>

#include <cstdio>

#include "cdi/sim/calibration.h"
#include "cdi/sim/closed_loop.h"
#include "test_arms.h"

namespace cdi::sim {

using model::ArmModel;
using observer::LoadObserverConfig;
using observer::Threshold;
using plant::LoadScenario;
using reaction::LoadReactionConfig;
using reaction::LoadTrackingGains;
using reaction::ReactionMode;
namespace {

using test::SourcePath;

struct ContactFigures {
  double peak = 0.0, duration = 0.0, impulse = 0.0, first_contact = -1.0;
};

ContactFigures Figures(const ClosedLoopTrace& tr, double dt) {
  ContactFigures f;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double c = tr.contact_force[k];
    f.peak = std::max(f.peak, c);
    if (c > 0.0) {
      f.duration += dt;
      f.impulse += c * dt;
      if (f.first_contact < 0) f.first_contact = tr.t[k];
    }
  }
  return f;
}

class ReactionClosedLoop : public ::testing::Test {
 protected:
  void SetUp() override {
    arm_ = test::RigidArm();
    base_.arm = arm_;
    base_.scenario = LoadScenario(SourcePath("config/scenarios/obstacle.yaml"), arm_);
    base_.tracking = LoadTrackingGains(SourcePath("config/controllers/tracking.yaml"), arm_);
    base_.observers = {LoadObserverConfig(SourcePath("config/observers/second_order.yaml"), 2)};
    // Constant-r0 band calibrated over the speed family (seeds 101, 102).
    ClosedLoopSetup cal = base_;
    threshold_ = Calibrate(cal, 0, CalibrationSpec{});
    base_.thresholds = {threshold_};
  }

  ClosedLoopTrace Run(const char* strategy) {
    ClosedLoopSetup s = base_;
    s.react = true;
    s.reaction = LoadReactionConfig(SourcePath(std::string("config/controllers/reaction_") + strategy + ".yaml"), 2);
    return RunClosedLoop(s);
  }

  ArmModel arm_;
  ClosedLoopSetup base_;
  Threshold threshold_;
};

TEST_F(ReactionClosedLoop, ReflexLowersPeakForceAndContactTimeThenHoldsStill) {
  const ClosedLoopTrace none = Run("none");
  const ClosedLoopTrace reflex = Run("reflex");
  const ContactFigures fn = Figures(none, 1e-3), fr = Figures(reflex, 1e-3);
  std::printf("none:   peak %.1f N, contact %.3f s, impulse %.2f N·s (first contact %.3f s)\n", fn.peak, fn.duration,
              fn.impulse, fn.first_contact);
  std::printf("reflex: peak %.1f N, contact %.3f s, impulse %.2f N·s\n", fr.peak, fr.duration, fr.impulse);
  ASSERT_GT(fn.first_contact, 2.5);  // the obstacle is really hit, after the observer is armed
  EXPECT_LT(fr.peak, 0.5 * fn.peak);
  EXPECT_LT(fr.duration, 0.5 * fn.duration);
  EXPECT_LT(fr.impulse, 0.2 * fn.impulse);
  // Mode sequence: tracking → reflex → post-reflex hold, and it stays there.
  bool saw_reflex = false;
  for (ReactionMode m : reflex.mode) saw_reflex = saw_reflex || m == ReactionMode::kReflex;
  EXPECT_TRUE(saw_reflex);
  EXPECT_EQ(reflex.mode.back(), ReactionMode::kPostReflexHold);
  // Holding still: over the last second the arm moves by < 1 mrad.
  const std::size_t n = reflex.q.size();
  EXPECT_LT((reflex.q[n - 1] - reflex.q[n - 1001]).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_DOUBLE_EQ(reflex.contact_force.back(), 0.0);
}

TEST_F(ReactionClosedLoop, StopAndZeroGravityAreDefinedBaselines) {
  const ContactFigures fn = Figures(Run("none"), 1e-3);
  const ClosedLoopTrace stop = Run("stop");
  const ClosedLoopTrace zero = Run("zero_gravity");
  const ContactFigures fs = Figures(stop, 1e-3), fz = Figures(zero, 1e-3);
  std::printf("stop:   peak %.1f N, contact %.3f s\nzero-g: peak %.1f N, contact %.3f s\n", fs.peak, fs.duration,
              fz.peak, fz.duration);
  EXPECT_EQ(stop.mode.back(), ReactionMode::kStop);
  EXPECT_EQ(zero.mode.back(), ReactionMode::kZeroGravity);
  EXPECT_LT(fs.peak, fn.peak);  // both stop pushing harder
  EXPECT_LT(fz.peak, fn.peak);
}

}  // namespace
}  // namespace cdi::sim
