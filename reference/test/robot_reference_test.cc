// The CVODE reference on the 7-joint Panda (rigid and flexible joints), the
// robot the planar arms' reference integrates: with the exact model the
// second-order momentum observer's residual is zero in free motion and
// equals τ_e = Jᵀ F once a constant force has settled (its transfer
// function has unit DC gain) — to 1e-8 N·m, the integrator's tolerance
// (rtol 1e-10) times the torques' scale. Continuous controller
// (reaction's tracking controller, evaluated at every right-hand side).
#include <gtest/gtest.h>

#include <cstdio>

#include "cdi/model/robot.h"
#include "cdi/plant/scenario.h"
#include "cdi/reaction/tracking_controller.h"
#include "cdi/reference/cvode_closed_loop.h"
#include "cdi/sim/reference_comparison.h"
#include "test_arms.h"

namespace cdi::reference {

using model::Arm;
using model::JointVector;
using model::LoadRobot;
using model::SerialChain;
using model::Trajectory;
using observer::ObserverConfig;
using observer::ObserverKind;
using plant::ForceSpec;
namespace {

ReferenceSetup PandaSetup(const std::string& file) {
  ReferenceSetup s;
  s.arm = Arm(LoadRobot(test::SourcePath("config/robots/" + file)));
  const int n = s.arm.num_joints();
  JointVector q0(n);
  q0 << 0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8;  // a configuration well inside the limits
  s.scenario.name = "panda_hold";
  s.scenario.planar = false;
  s.scenario.trajectory.kind = Trajectory::Kind::kHold;
  s.scenario.trajectory.q0 = q0;
  s.tracking.kp = JointVector::Constant(n, 400.0);
  s.tracking.kd = JointVector::Constant(n, 40.0);
  s.tracking.motor_kp = JointVector::Constant(n, 2000.0);
  s.tracking.motor_kd = JointVector::Constant(n, 40.0);
  s.tracking.torque_limit = JointVector::Constant(n, 1e6);  // never reached: the reference is unsaturated
  ObserverConfig second_order;  // config/observers/second_order.yaml's gains, the exact model
  second_order.name = "second_order";
  second_order.gains.kind = ObserverKind::kSecondOrder;
  second_order.gains.k1 = JointVector::Constant(n, 1000.0);
  second_order.gains.k2 = JointVector::Constant(n, 250000.0);
  second_order.gains.k3 = JointVector::Constant(n, 100.0);
  s.observers = {second_order};
  s.hold_torque = false;
  return s;
}

// 5 N at the middle of link 4 (between joints 4 and 5), world direction.
ForceSpec MiddleOfLink4(const SerialChain& chain, double onset) {
  ForceSpec f;
  f.link = 3;
  f.point = 0.5 * chain.joints[4].origin.translation();
  f.body_fixed_direction = false;
  f.vector = Eigen::Vector3d(3.0, -4.0, 0.0);
  f.onset = onset;
  return f;
}

class PandaReference : public ::testing::TestWithParam<const char*> {};

TEST_P(PandaReference, ResidualIsZeroInFreeMotion) {
  ReferenceSetup s = PandaSetup(GetParam());
  const int n = s.arm.num_joints();
  s.scenario.trajectory.kind = Trajectory::Kind::kSinusoid;
  s.scenario.trajectory.amplitude = JointVector::Constant(n, 0.3);
  s.scenario.trajectory.frequency = JointVector::LinSpaced(n, 0.2, 0.5);
  s.duration = 1.0;
  // r = K1 (p − p̂) multiplies CVODE's error in p̂ (≈ rtol·|p|, |p| ≈ 1 N·m·s
  // here) by K1 = 1000: rtol 1e-12 keeps it below 1e-8 N·m.
  s.rtol = 1e-12;
  s.atol = 1e-14;
  const ReferenceResult r = RunReference(s);
  double worst = 0.0, motion = 0.0;
  for (const ReferenceSample& x : r.samples) {
    worst = std::max(worst, x.r[0].cwiseAbs().maxCoeff());
    motion = std::max(motion, x.qd.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(motion, 0.3);  // the arm did move
  EXPECT_LT(worst, 1e-8) << GetParam();
}

TEST_P(PandaReference, ResidualSettlesToTheExternalTorque) {
  ReferenceSetup s = PandaSetup(GetParam());
  s.scenario.forces = {MiddleOfLink4(s.arm.chain, 0.2)};
  s.duration = s.arm.flexible() ? 3.0 : 2.0;
  const ReferenceResult r = RunReference(s);
  const ReferenceSample& end = r.samples.back();
  // Jᵀ F reaches joints 1–4 only; joints past link 4 carry none.
  EXPECT_GT(end.tau_ext.head<4>().cwiseAbs().maxCoeff(), 0.5);
  EXPECT_LT(end.tau_ext.tail<3>().cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((end.r[0] - end.tau_ext).cwiseAbs().maxCoeff(), 1e-8) << GetParam();
  // Before the force nothing shows.
  for (const ReferenceSample& x : r.samples) {
    if (x.t < 0.2) {
      EXPECT_LT(x.r[0].cwiseAbs().maxCoeff(), 1e-8) << "t = " << x.t;
    }
  }
}

TEST_P(PandaReference, SimbodyPlantMatchesTheReferenceWithHeldTorque) {
  // The shipped Panda scenario (a minimum-jerk move and back, 5 N on link 4
  // from 2.6 s) with the shipped controller held over each 1 ms period in
  // both; only the integrators (Simbody's RK-Merson at 1e-9 on its own
  // multibody model, CVODE on Pinocchio's) differ. The plant's claim
  // (simbody_chain.h): within 1e-6 rad.
  ReferenceSetup r = PandaSetup(GetParam());
  r.scenario = plant::LoadScenario(test::SourcePath("config/scenarios/panda_link4.yaml"), r.arm);
  r.tracking = reaction::LoadTrackingGains(test::SourcePath("config/controllers/robot_tracking.yaml"), r.arm);
  r.observers.clear();
  r.hold_torque = true;
  r.duration = 3.0;
  sim::ClosedLoopSetup p;
  p.arm = r.arm;
  p.scenario = r.scenario;
  p.tracking = r.tracking;
  p.duration = r.duration;
  const double worst = sim::MaxAngleDifference(sim::RunClosedLoop(p), RunReference(r));
  std::printf("%s: max |q_simbody - q_cvode| over 3 s = %.2e rad\n", GetParam(), worst);
  EXPECT_LT(worst, 1e-6) << GetParam();
  EXPECT_GT(worst, 0.0);  // two integrators, not one result twice
}

INSTANTIATE_TEST_SUITE_P(Robots, PandaReference, ::testing::Values("panda.yaml", "panda_flexible.yaml"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           return std::string(p.param).find("flexible") != std::string::npos ? "Flexible" : "Rigid";
                         });

}  // namespace
}  // namespace cdi::reference
