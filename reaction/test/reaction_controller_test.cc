// The reaction state machine on synthetic inputs: transitions, causes, the
// reflex law's sign (eq. 16), hold, resume and safe stop.
#include "cdi/reaction/reaction_controller.h"

#include <gtest/gtest.h>

#include "cdi/model/arm_dynamics.h"
#include "test_arms.h"

namespace cdi::reaction {

using common::ConfigNode;
using model::ArmModel;
using model::GravityTorque;
using model::JointVector;
using model::MeasuredState;
using model::ReadTrajectory;
namespace {

class ReactionControllerTest : public ::testing::Test {
 protected:
  ReactionControllerTest()
      : arm_(test::RigidArm()),
        tracking_(
            arm_,
            ReadTrajectory(ConfigNode::FromString("type: constant_velocity\nq0: [0, 0]\nvelocity: [1, 0]", "t"), 2),
            LoadTrackingGains(test::SourcePath("config/controllers/tracking.yaml"), arm_)),
        config_(LoadReactionConfig(test::SourcePath("config/controllers/reaction_reflex.yaml"), 2)) {}

  MeasuredState State(double t, double q1) const {
    MeasuredState x;
    x.time = t;
    x.q = JointVector::Constant(2, 0.0);
    x.q[0] = q1;
    x.qd = JointVector::Zero(2);
    x.theta = x.q;
    x.thetad = x.qd;
    x.tau_motor = x.tau_elastic = JointVector::Zero(2);
    return x;
  }
  ObserverView View(bool collision, double r1) const {
    ObserverView v;
    v.collision = collision;
    v.r = JointVector::Zero(2);
    v.r[0] = r1;
    v.r0 = JointVector::Zero(2);
    v.lower = JointVector::Constant(2, -0.5);
    v.upper = JointVector::Constant(2, 0.5);
    return v;
  }

  ArmModel arm_;
  TrackingController tracking_;
  ReactionConfig config_;
};

TEST_F(ReactionControllerTest, ReflexPushesAlongTheExternalTorqueThenHoldsThenResumes) {
  ReactionController c(tracking_, config_);
  EXPECT_EQ(c.mode(), ReactionMode::kTracking);
  c.Compute(State(1.0, 1.0), View(false, 0.0));
  EXPECT_EQ(c.mode(), ReactionMode::kTracking);

  // Collision with τ_e,1 = −3 N·m (force pushing joint 1 negative).
  const MeasuredState hit = State(1.001, 1.001);
  const JointVector tau = c.Compute(hit, View(true, -3.0));
  EXPECT_EQ(c.mode(), ReactionMode::kReflex);
  EXPECT_EQ(c.last_cause(), SwitchCause::kCollision);
  ASSERT_TRUE(c.last_switch_time().has_value());
  EXPECT_DOUBLE_EQ(*c.last_switch_time(), 1.001);
  const JointVector g = GravityTorque(*tracking_.model().planar, hit.q);
  // eq. 16: Kp (r − r0) + ĝ — the torque beyond gravity has the sign of τ_e.
  EXPECT_NEAR(tau[0] - g[0], config_.reflex_kp[0] * -3.0, 1e-9);

  // Residual back in band → hold still at the exit point plus the retreat.
  c.Compute(State(1.05, 0.95), View(true, 0.1));
  EXPECT_EQ(c.mode(), ReactionMode::kPostReflexHold);
  EXPECT_EQ(c.last_cause(), SwitchCause::kResidualInBand);
  const JointVector hold = c.Compute(State(1.06, 0.95), View(true, 0.0));
  const JointVector g_hold = GravityTorque(*tracking_.model().planar, State(1.06, 0.95).q);
  // Spring toward q_exit − retreat (escape direction was −q1): pulls further negative.
  EXPECT_NEAR(hold[0] - g_hold[0], config_.hold_kp[0] * -config_.post_reflex_retreat, 1e-9);

  // Resume: tracking continues from where the arm is (no jump in the reference).
  c.Resume(State(2.0, 0.93));
  EXPECT_EQ(c.mode(), ReactionMode::kTracking);
  EXPECT_EQ(c.last_cause(), SwitchCause::kResume);
  JointVector q_d, qd_d;
  c.Reference(2.0, &q_d, &qd_d);
  EXPECT_NEAR(q_d[0], 0.93, 1e-12);
  EXPECT_DOUBLE_EQ(qd_d[0], 1.0);
  EXPECT_EQ(c.num_switches(), 3);
}

TEST_F(ReactionControllerTest, ResumeOnlyLeavesThePostReflexHold) {
  ReactionController c(tracking_, config_);
  c.Compute(State(1.0, 1.0), View(true, -3.0));
  ASSERT_EQ(c.mode(), ReactionMode::kReflex);
  c.Resume(State(1.1, 0.9));
  EXPECT_EQ(c.mode(), ReactionMode::kReflex);
}

TEST_F(ReactionControllerTest, SafeStopIsFinal) {
  ReactionController c(tracking_, config_);
  c.SafeStop(State(0.5, 0.5), SwitchCause::kObserverTimeout);
  EXPECT_EQ(c.mode(), ReactionMode::kSafeStop);
  c.Compute(State(0.6, 0.5), View(true, -3.0));
  EXPECT_EQ(c.mode(), ReactionMode::kSafeStop);
  EXPECT_EQ(c.last_cause(), SwitchCause::kObserverTimeout);
}

TEST_F(ReactionControllerTest, StrategyNoneKeepsTracking) {
  config_.strategy = ReactionStrategy::kNone;
  ReactionController c(tracking_, config_);
  const MeasuredState x = State(1.0, 1.0);
  EXPECT_EQ(c.Compute(x, View(true, -3.0)), tracking_.Compute(x));
  EXPECT_EQ(c.mode(), ReactionMode::kTracking);
}

}  // namespace
}  // namespace cdi::reaction
