// The CVODE reference on the 7-joint Panda (rigid and flexible joints): with
// the exact model the second-order momentum observer's residual is zero in
// free motion and equals τ_e = Jᵀ F once a constant force has settled (its
// transfer function has unit DC gain) — to 1e-8 N·m, the integrator's
// tolerance (rtol 1e-10) times the torques' scale.
#include "cdi/reference/chain_reference.h"

#include <gtest/gtest.h>

#include "cdi/model/robot.h"
#include "test_arms.h"

namespace cdi::reference {

using model::JointVector;
using model::LoadRobot;
using model::SerialChain;
using model::Trajectory;
using plant::ChainForce;
namespace {

ChainReferenceSetup PandaSetup(const std::string& file) {
  ChainReferenceSetup s;
  s.chain = LoadRobot(test::SourcePath("config/robots/" + file));
  const int n = s.chain.num_joints();
  JointVector q0(n);
  q0 << 0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8;  // a configuration well inside the limits
  s.trajectory.kind = Trajectory::Kind::kHold;
  s.trajectory.q0 = q0;
  s.kp = JointVector::Constant(n, 400.0);
  s.kd = JointVector::Constant(n, 40.0);
  s.motor_kp = JointVector::Constant(n, 2000.0);
  s.motor_kd = JointVector::Constant(n, 40.0);
  s.k1 = JointVector::Constant(n, 1000.0);  // config/observers/second_order.yaml
  s.k2 = JointVector::Constant(n, 250000.0);
  s.k3 = JointVector::Constant(n, 100.0);
  return s;
}

// 5 N at the middle of link 4 (between joints 4 and 5), world direction.
ChainForce MiddleOfLink4(const SerialChain& chain, double onset) {
  ChainForce f;
  f.link = 3;
  f.point = 0.5 * chain.joints[4].origin.translation();
  f.body_fixed_direction = false;
  f.vector = Eigen::Vector3d(3.0, -4.0, 0.0);
  f.onset = onset;
  return f;
}

class PandaReference : public ::testing::TestWithParam<const char*> {};

TEST_P(PandaReference, ResidualIsZeroInFreeMotion) {
  ChainReferenceSetup s = PandaSetup(GetParam());
  const int n = s.chain.num_joints();
  s.trajectory.kind = Trajectory::Kind::kSinusoid;
  s.trajectory.amplitude = JointVector::Constant(n, 0.3);
  s.trajectory.frequency = JointVector::LinSpaced(n, 0.2, 0.5);
  s.duration = 1.0;
  // r = K1 (p − p̂) multiplies CVODE's error in p̂ (≈ rtol·|p|, |p| ≈ 1 N·m·s
  // here) by K1 = 1000: rtol 1e-12 keeps it below 1e-8 N·m.
  s.rtol = 1e-12;
  s.atol = 1e-14;
  const ChainReferenceResult r = RunChainReference(s);
  double worst = 0.0, motion = 0.0;
  for (const ChainReferenceSample& x : r.samples) {
    worst = std::max(worst, x.r.cwiseAbs().maxCoeff());
    motion = std::max(motion, x.qd.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(motion, 0.3);  // the arm did move
  EXPECT_LT(worst, 1e-8) << GetParam();
}

TEST_P(PandaReference, ResidualSettlesToTheExternalTorque) {
  ChainReferenceSetup s = PandaSetup(GetParam());
  s.forces = {MiddleOfLink4(s.chain, 0.2)};
  s.duration = s.chain.flexible ? 3.0 : 2.0;
  const ChainReferenceResult r = RunChainReference(s);
  const ChainReferenceSample& end = r.samples.back();
  // Jᵀ F reaches joints 1–4 only; joints past link 4 carry none.
  EXPECT_GT(end.tau_ext.head<4>().cwiseAbs().maxCoeff(), 0.5);
  EXPECT_LT(end.tau_ext.tail<3>().cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((end.r - end.tau_ext).cwiseAbs().maxCoeff(), 1e-8) << GetParam();
  // Before the force nothing shows.
  for (const ChainReferenceSample& x : r.samples) {
    if (x.t < 0.2) {
      EXPECT_LT(x.r.cwiseAbs().maxCoeff(), 1e-8) << "t = " << x.t;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, PandaReference, ::testing::Values("panda.yaml", "panda_flexible.yaml"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           return std::string(p.param).find("flexible") != std::string::npos ? "Flexible" : "Rigid";
                         });

}  // namespace
}  // namespace cdi::reference
