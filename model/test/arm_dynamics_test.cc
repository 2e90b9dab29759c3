// Checks the Eigen arm model against its own definitions (finite differences
// of positions, mass matrix and energy) — independent of Simbody, which
// plant/test checks it against.
#include "cdi/model/arm_dynamics.h"

#include <gtest/gtest.h>

#include "test_arms.h"

namespace cdi::model {
namespace {

using test::RandomJoints;

// Central differences with h = 1e-6: truncation O(h²·f''') ≈ 1e-12 and
// round-off O(ε·f/h) ≈ 1e-10 for f = O(1); so 1e-8 is a safe bound.
constexpr double kH = 1e-6;
constexpr double kFdTol = 1e-8;

class ArmDynamicsTest : public ::testing::Test {
 protected:
  ArmModel arm_ = test::RigidArm();
  std::mt19937_64 rng_{42};
};

TEST_F(ArmDynamicsTest, PointJacobianIsDerivativeOfPosition) {
  for (int trial = 0; trial < 50; ++trial) {
    const JointVector q = RandomJoints(rng_, 2, 3.0);
    for (int link = 0; link < 2; ++link) {
      const Eigen::Vector2d b{0.3, 0.05};
      const PlanarJacobian jac = PointJacobian(arm_, q, link, b);
      for (int j = 0; j < 2; ++j) {
        JointVector qp = q, qm = q;
        qp[j] += kH;
        qm[j] -= kH;
        const Eigen::Vector2d fd = (PointPosition(arm_, qp, link, b) - PointPosition(arm_, qm, link, b)) / (2 * kH);
        EXPECT_LT((jac.col(j) - fd).norm(), kFdTol);
      }
      // Isolation rests on this (paper eq. 13): columns beyond the link are zero.
      for (int j = link + 1; j < 2; ++j) EXPECT_EQ(jac.col(j).norm(), 0.0);
    }
  }
}

TEST_F(ArmDynamicsTest, MassMatrixDotMinusTwoCIsSkewAndMatchesFiniteDifference) {
  for (int trial = 0; trial < 50; ++trial) {
    const JointVector q = RandomJoints(rng_, 2, 3.0);
    const JointVector qd = RandomJoints(rng_, 2, 4.0);
    const JointMatrix c = CoriolisMatrix(arm_, q, qd);
    const JointMatrix mdot = MassMatrixDot(arm_, q, qd);
    const JointMatrix n = mdot - 2.0 * c;
    EXPECT_LT((n + n.transpose()).norm(), 1e-12);
    const JointMatrix fd = (MassMatrix(arm_, q + kH * qd) - MassMatrix(arm_, q - kH * qd)) / (2 * kH);
    EXPECT_LT((mdot - fd).norm(), kFdTol);
  }
}

TEST_F(ArmDynamicsTest, CoriolisTransposeTermIsHalfGradientOfKineticMetric) {
  // ṗ = τ + Cᵀq̇ − g (eq. 4) uses Cᵀq̇ = ½ ∂(q̇ᵀ M(q) q̇)/∂q.
  for (int trial = 0; trial < 50; ++trial) {
    const JointVector q = RandomJoints(rng_, 2, 3.0);
    const JointVector qd = RandomJoints(rng_, 2, 4.0);
    const JointVector ctqd = CoriolisTransposeTimesVelocity(arm_, q, qd);
    EXPECT_LT((ctqd - CoriolisMatrix(arm_, q, qd).transpose() * qd).norm(), 1e-12);
    for (int k = 0; k < 2; ++k) {
      JointVector qp = q, qm = q;
      qp[k] += kH;
      qm[k] -= kH;
      const double fd = (LinkKineticEnergy(arm_, qp, qd) - LinkKineticEnergy(arm_, qm, qd)) / (2 * kH);
      EXPECT_NEAR(ctqd[k], fd, kFdTol * 10);
    }
  }
}

TEST_F(ArmDynamicsTest, GravityIsGradientOfPotential) {
  for (int trial = 0; trial < 50; ++trial) {
    const JointVector q = RandomJoints(rng_, 2, 3.0);
    const JointVector g = GravityTorque(arm_, q);
    for (int k = 0; k < 2; ++k) {
      JointVector qp = q, qm = q;
      qp[k] += kH;
      qm[k] -= kH;
      const double fd = (GravityPotentialEnergy(arm_, qp) - GravityPotentialEnergy(arm_, qm)) / (2 * kH);
      EXPECT_NEAR(g[k], fd, kFdTol * 10);
    }
  }
}

TEST_F(ArmDynamicsTest, TwoLinkMassMatrixMatchesClosedForm) {
  // Textbook two-link planar arm: M11 = I1 + I2 + m1 c1² + m2 (l1² + c2² + 2 l1 c2 cos q2), ...
  const auto& l1 = arm_.links[0];
  const auto& l2 = arm_.links[1];
  const double c1 = l1.com.x(), c2 = l2.com.x();
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = RandomJoints(rng_, 2, 3.0);
    const double cq2 = std::cos(q[1]);
    const double m22 = l2.inertia_com + l2.mass * c2 * c2;
    const double m12 = m22 + l2.mass * l1.length * c2 * cq2;
    const double m11 = l1.inertia_com + l1.mass * c1 * c1 + l2.inertia_com +
                       l2.mass * (l1.length * l1.length + c2 * c2 + 2 * l1.length * c2 * cq2);
    const JointMatrix m = MassMatrix(arm_, q);
    EXPECT_NEAR(m(0, 0), m11, 1e-14);
    EXPECT_NEAR(m(0, 1), m12, 1e-14);
    EXPECT_NEAR(m(1, 0), m12, 1e-14);
    EXPECT_NEAR(m(1, 1), m22, 1e-14);
  }
}

TEST_F(ArmDynamicsTest, ForwardDynamicsInvertsEquationOfMotion) {
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = RandomJoints(rng_, 2, 3.0);
    const JointVector qd = RandomJoints(rng_, 2, 4.0);
    const JointVector tau = RandomJoints(rng_, 2, 10.0);
    const JointVector tau_e = RandomJoints(rng_, 2, 2.0);
    const JointVector qdd = ForwardDynamics(arm_, q, qd, tau, tau_e);
    const JointVector lhs = MassMatrix(arm_, q) * qdd + CoriolisMatrix(arm_, q, qd) * qd + GravityTorque(arm_, q) +
                            JointFrictionTorque(arm_, qd);
    EXPECT_LT((lhs - tau - tau_e).norm(), 1e-11);
  }
}

TEST_F(ArmDynamicsTest, FrictionIsViscousPlusSmoothCoulomb) {
  JointVector qd(2);
  qd << 2.0, -2.0;
  const JointVector f = JointFrictionTorque(arm_, qd);
  EXPECT_NEAR(f[0], 0.05 * 2.0 + 0.1 * std::tanh(2.0 / 0.01), 1e-15);
  EXPECT_NEAR(f[1], -0.04 * 2.0 - 0.08 * std::tanh(2.0 / 0.01), 1e-15);
  // Friction never injects energy: q̇ᵀ τ_f ≥ 0.
  for (int trial = 0; trial < 100; ++trial) {
    const JointVector v = RandomJoints(rng_, 2, 0.1);
    EXPECT_GE(v.dot(JointFrictionTorque(arm_, v)), 0.0);
  }
}

TEST(FlexibleArmModel, LoadsTransmissionParameters) {
  const ArmModel arm = test::FlexibleArm();
  ASSERT_TRUE(arm.flexible);
  ASSERT_EQ(arm.flexibility.size(), 2u);
  EXPECT_DOUBLE_EQ(arm.flexibility[0].stiffness, 3000.0);
  JointVector q(2), th(2);
  q << 0.1, 0.2;
  th << 0.11, 0.19;
  const JointVector tj = ElasticTorque(arm, q, th);
  EXPECT_NEAR(tj[0], 3000.0 * 0.01, 1e-12);
  EXPECT_NEAR(tj[1], -1500.0 * 0.01, 1e-12);
}

TEST(ArmModel, MassScaleScalesMassAndInertiaOnly) {
  const ArmModel arm = test::RigidArm();
  const ArmModel scaled = WithMassScale(arm, 1.05);
  JointVector q(2);
  q << 0.3, -0.7;
  EXPECT_LT((MassMatrix(scaled, q) - 1.05 * MassMatrix(arm, q)).norm(), 1e-13);
  EXPECT_LT((GravityTorque(scaled, q) - 1.05 * GravityTorque(arm, q)).norm(), 1e-12);
}

}  // namespace
}  // namespace cdi::model
