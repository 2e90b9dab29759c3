// The dynamic parameter vector: a round trip, and the property identification
// rests on — the link-side dynamics are linear in π.
#include "cdi/model/arm_parameters.h"

#include <gtest/gtest.h>

#include "cdi/model/arm_dynamics.h"
#include "test_arms.h"

namespace cdi::model {
namespace {

TEST(ArmParameters, RoundTripReproducesTheModel) {
  for (const ArmModel& arm : {test::RigidArm(), test::FlexibleArm()}) {
    const ArmModel back = WithDynamicParameters(arm, DynamicParameters(arm));
    for (std::size_t i = 0; i < arm.links.size(); ++i) {
      EXPECT_NEAR(back.links[i].mass, arm.links[i].mass, 1e-15);
      EXPECT_NEAR((back.links[i].com - arm.links[i].com).norm(), 0.0, 1e-15);
      EXPECT_NEAR(back.links[i].inertia_com, arm.links[i].inertia_com, 1e-15);
    }
  }
}

TEST(ArmParameters, LinkDynamicsAreLinearInTheParameters) {
  // τ(π) = Y π: τ(a π1 + b π2) = a τ(π1) + b τ(π2) for any a + b = 1 and
  // also for a, b with a + b ≠ 1 (homogeneity), up to rounding of terms of
  // O(10) N·m: 1e-11.
  const ArmModel arm = test::RigidArm();
  std::mt19937_64 rng(7);
  const Eigen::VectorXd p1 = DynamicParameters(arm);
  Eigen::VectorXd p2 = p1;
  std::uniform_real_distribution<double> u(0.7, 1.3);
  for (Eigen::Index i = 0; i < p2.size(); ++i) p2[i] *= u(rng);  // a different, still physical arm
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = test::RandomJoints(rng, 2, 3.0), qd = test::RandomJoints(rng, 2, 3.0),
                      qdd = test::RandomJoints(rng, 2, 5.0);
    const double a = 1.7, b = 0.6;
    const JointVector mix = test::LinkTorque(WithDynamicParameters(arm, a * p1 + b * p2), q, qd, qdd);
    const JointVector sum = a * test::LinkTorque(WithDynamicParameters(arm, p1), q, qd, qdd) +
                            b * test::LinkTorque(WithDynamicParameters(arm, p2), q, qd, qdd);
    EXPECT_LT((mix - sum).norm(), 1e-11);
    // And the momentum observer's terms: p = M q̇ and Cᵀq̇ − g.
    const auto beta = [&](const Eigen::VectorXd& p) {
      const ArmModel m = WithDynamicParameters(arm, p);
      return JointVector(CoriolisTransposeTimesVelocity(m, q, qd) - GravityTorque(m, q));
    };
    EXPECT_LT((beta(a * p1 + b * p2) - a * beta(p1) - b * beta(p2)).norm(), 1e-11);
  }
}

TEST(ArmParameters, RejectsAWrongSizeOrANonPositiveMass) {
  const ArmModel arm = test::RigidArm();
  EXPECT_THROW(WithDynamicParameters(arm, Eigen::VectorXd::Ones(5)), std::invalid_argument);
  Eigen::VectorXd p = DynamicParameters(arm);
  p[kParametersPerLink] = 0.0;
  EXPECT_THROW(WithDynamicParameters(arm, p), std::invalid_argument);
}

}  // namespace
}  // namespace cdi::model
