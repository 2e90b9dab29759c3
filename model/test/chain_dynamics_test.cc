// The Pinocchio chain model against analytic facts and against the planar
// model: the planar arms as chains must give the planar dynamics to
// rounding; on random spatial chains M, C, g, J and the regressor must
// satisfy their definitions (finite differences, Ṁ = C + Cᵀ, Y π = RNEA,
// energy). Simbody is held against it in plant/test.
#include "cdi/model/chain_dynamics.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdint>
#include <vector>

#include "cdi/model/arm_dynamics.h"
#include "test_arms.h"
#include "test_chains.h"

namespace cdi::model {
namespace {

using test::RandomJoints;

// Central differences with h = 1e-6 on O(1) functions: truncation ≈ 1e-12,
// round-off ≈ ε/h ≈ 1e-10; 1e-7 relative leaves margin for the larger
// inertias of random chains.
constexpr double kH = 1e-6;
constexpr double kFdTol = 1e-7;
// Two implementations of the same exact formulas differ by rounding: a few
// hundred ulps of the O(1–10) magnitudes involved.
constexpr double kRoundTol = 1e-12;

class PlanarAsChain : public ::testing::TestWithParam<bool> {};

TEST_P(PlanarAsChain, EqualsThePlanarModel) {
  const ArmModel arm = GetParam() ? test::FlexibleArm() : test::RigidArm();
  const SerialChain chain = ToSerialChain(arm);
  const ChainModel model(chain);
  ChainData data(model);
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const JointVector q = RandomJoints(rng, 2, 3.0), qd = RandomJoints(rng, 2, 2.0);
    const JointVector tau = RandomJoints(rng, 2, 5.0), tau_e = RandomJoints(rng, 2, 1.0);
    EXPECT_LT(test::RelativeError(MassMatrix(model, data, q), MassMatrix(arm, q)), kRoundTol);
    EXPECT_LT(test::RelativeError(CoriolisTimesVelocity(model, data, q, qd), CoriolisMatrix(arm, q, qd) * qd),
              kRoundTol);
    EXPECT_LT(test::RelativeError(CoriolisTransposeTimesVelocity(model, data, q, qd),
                                  CoriolisTransposeTimesVelocity(arm, q, qd)),
              kRoundTol);
    EXPECT_LT(test::RelativeError(GravityTorque(model, data, q), GravityTorque(arm, q)), kRoundTol);
    EXPECT_LT(test::RelativeError(JointFrictionTorque(chain, qd), JointFrictionTorque(arm, qd)), kRoundTol);
    for (int link = 0; link < 2; ++link) {
      const Eigen::Vector2d b{0.3, 0.05};
      const SpatialPointJacobian j = PointJacobian(model, data, q, link, {b.x(), b.y(), 0.0});
      const PlanarJacobian jp = cdi::model::PointJacobian(arm, q, link, b);
      EXPECT_LT(test::RelativeError(j.topRows<2>(), jp), kRoundTol);
      EXPECT_LT(j.row(2).norm(), kRoundTol);
      const Eigen::Vector3d p = PointPosition(model, data, q, link, {b.x(), b.y(), 0.0});
      EXPECT_LT((p.head<2>() - cdi::model::PointPosition(arm, q, link, b)).norm(), kRoundTol);
    }
    EXPECT_NEAR(KineticEnergy(model, data, q, qd), LinkKineticEnergy(arm, q, qd), kRoundTol);
    EXPECT_NEAR(PotentialEnergy(model, data, q), GravityPotentialEnergy(arm, q), kRoundTol);
    if (arm.flexible) {
      const JointVector theta = q + RandomJoints(rng, 2, 0.01), thetad = RandomJoints(rng, 2, 2.0);
      JointVector qdd, thdd, qdd_p, thdd_p;
      FlexibleForwardDynamics(model, data, q, qd, theta, thetad, tau, tau_e, &qdd, &thdd);
      cdi::model::FlexibleForwardDynamics(arm, q, qd, theta, thetad, tau, tau_e, &qdd_p, &thdd_p);
      EXPECT_LT(test::RelativeError(qdd, qdd_p), 1e-10);
      EXPECT_LT(test::RelativeError(thdd, thdd_p), 1e-10);
    } else {
      EXPECT_LT(test::RelativeError(ForwardDynamics(model, data, q, qd, tau, tau_e),
                                    cdi::model::ForwardDynamics(arm, q, qd, tau, tau_e)),
                1e-10);
    }
  }
}

std::string ArmName(const ::testing::TestParamInfo<bool>& p) { return p.param ? "Flexible" : "Rigid"; }
INSTANTIATE_TEST_SUITE_P(Arms, PlanarAsChain, ::testing::Values(false, true), ArmName);

class RandomChainTest : public ::testing::TestWithParam<int> {
 protected:
  std::mt19937_64 rng_{static_cast<unsigned>(1000 + GetParam())};
};

TEST_P(RandomChainTest, DefinitionsHold) {
  const int n = GetParam();
  const SerialChain chain = test::RandomChain(rng_, n, false, n >= 3);
  const ChainModel model(chain);
  ChainData data(model);
  for (int trial = 0; trial < 10; ++trial) {
    const JointVector q = RandomJoints(rng_, n, 3.0), qd = RandomJoints(rng_, n, 2.0), qdd = RandomJoints(rng_, n, 5.0);
    const JointMatrix m = MassMatrix(model, data, q);
    // Symmetric positive definite, and ½q̇ᵀMq̇ is the kinetic energy.
    EXPECT_LT((m - m.transpose()).norm(), kRoundTol * m.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues().minCoeff(), 0.0);
    EXPECT_NEAR(KineticEnergy(model, data, q, qd), 0.5 * qd.dot(m * qd), kRoundTol * (1 + qd.squaredNorm() * m.norm()));
    // Ṁ = C + Cᵀ, with Ṁ by central differences along q̇.
    const JointMatrix c = CoriolisMatrix(model, data, q, qd);
    const JointMatrix mdot = (MassMatrix(model, data, q + kH * qd) - MassMatrix(model, data, q - kH * qd)) / (2 * kH);
    EXPECT_LT(test::RelativeError(c + c.transpose(), mdot), kFdTol);
    EXPECT_LT(test::RelativeError(CoriolisTimesVelocity(model, data, q, qd), c * qd), kRoundTol * 10);
    EXPECT_LT(test::RelativeError(CoriolisTransposeTimesVelocity(model, data, q, qd), c.transpose() * qd),
              kRoundTol * 10);
    // g = ∂U/∂q.
    JointVector grad(n);
    for (int k = 0; k < n; ++k) {
      JointVector qp = q, qm = q;
      qp[k] += kH;
      qm[k] -= kH;
      grad[k] = (PotentialEnergy(model, data, qp) - PotentialEnergy(model, data, qm)) / (2 * kH);
    }
    EXPECT_LT(test::RelativeError(GravityTorque(model, data, q), grad), kFdTol);
    // RNEA = M q̈ + C q̇ + g = Y π.
    const JointVector id = InverseDynamics(model, data, q, qd, qdd);
    EXPECT_LT(test::RelativeError(id, m * qdd + c * qd + GravityTorque(model, data, q)), 1e-10);
    const Eigen::MatrixXd y = JointTorqueRegressor(model, data, q, qd, qdd);
    ASSERT_EQ(y.rows(), n);
    ASSERT_EQ(y.cols(), kInertialParametersPerLink * n);
    EXPECT_LT(test::RelativeError(y * InertialParameters(model), id), 1e-10);
    // Forward dynamics inverts inverse dynamics (with friction and τ_e).
    const JointVector tau_e = RandomJoints(rng_, n, 1.0);
    const JointVector tau = id + JointFrictionTorque(chain, qd) - tau_e;
    EXPECT_LT(test::RelativeError(ForwardDynamics(model, data, q, qd, tau, tau_e), qdd), 1e-9);
    // The point Jacobian is the derivative of the point's position, its
    // columns past the link are zero, and Jᵀ F is the joint torque of F.
    const int link = n / 2;
    const Eigen::Vector3d point = test::RandomVector(rng_, 0.3);
    const SpatialPointJacobian j = PointJacobian(model, data, q, link, point);
    for (int k = 0; k < n; ++k) {
      JointVector qp = q, qm = q;
      qp[k] += kH;
      qm[k] -= kH;
      const Eigen::Vector3d fd =
          (PointPosition(model, data, qp, link, point) - PointPosition(model, data, qm, link, point)) / (2 * kH);
      EXPECT_LT((j.col(k) - fd).norm(), kFdTol) << "column " << k;
      if (k > link) {
        EXPECT_EQ(j.col(k).norm(), 0.0);
      }
    }
    const Eigen::Vector3d f = test::RandomVector(rng_, 10.0);
    EXPECT_LT(test::RelativeError(PointForceJointTorque(model, data, q, link, point, f), j.transpose() * f), kRoundTol);
  }
}

INSTANTIATE_TEST_SUITE_P(Joints, RandomChainTest, ::testing::Values(1, 3, 6, 7));

// A planar arm's ChainDynamics evaluates the closed forms, any other chain
// Pinocchio; on the planar arm as a chain the two agree to rounding.
TEST(ChainDynamicsTest, PlanarKernelAgreesWithPinocchio) {
  for (const ArmModel& arm : {test::RigidArm(), test::FlexibleArm()}) {
    ChainDynamics planar(arm), general(ToSerialChain(arm));
    EXPECT_TRUE(planar.planar());
    EXPECT_FALSE(general.planar());
    ChainDynamics copy = planar;  // a copy keeps the kernel, with its own workspace
    EXPECT_TRUE(copy.planar());
    std::mt19937_64 rng(8);
    for (int trial = 0; trial < 20; ++trial) {
      const JointVector q = RandomJoints(rng, 2, 3.0), qd = RandomJoints(rng, 2, 2.0);
      const JointVector th = q + RandomJoints(rng, 2, 0.01), thd = RandomJoints(rng, 2, 2.0);
      EXPECT_LT(test::RelativeError(planar.MassMatrix(q), general.MassMatrix(q)), kRoundTol);
      EXPECT_LT(test::RelativeError(planar.CoriolisTransposeTimesVelocity(q, qd),
                                    general.CoriolisTransposeTimesVelocity(q, qd)),
                kRoundTol);
      EXPECT_LT(test::RelativeError(planar.GravityTorque(q), general.GravityTorque(q)), kRoundTol);
      EXPECT_LT(test::RelativeError(planar.JointFrictionTorque(qd), general.JointFrictionTorque(qd)), kRoundTol);
      EXPECT_LT(
          test::RelativeError(planar.TransmissionTorque(q, qd, th, thd), general.TransmissionTorque(q, qd, th, thd)),
          kRoundTol);
      EXPECT_EQ(copy.MassMatrix(q), planar.MassMatrix(q));
    }
  }
}

// Eigen here allocates with std::malloc, as Pinocchio's library does
// (chain_dynamics.cc asserts it), which holds only if malloc aligns to 16
// bytes: glibc's does, and so must a sanitizer's.
TEST(ChainModelTest, HeapBlocksAreAlignedAsEigenAndPinocchioAssume) {
  std::vector<Eigen::VectorXd> blocks;
  for (int n = 1; n <= 300; ++n) {
    blocks.emplace_back(n);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(blocks.back().data()) % 16, 0u) << n << " doubles";
  }
}

TEST(ChainModelTest, CopiesShareTheModelAndEachDataIsIndependent) {
  std::mt19937_64 rng(3);
  const ChainModel a(test::RandomChain(rng, 7, false));
  const ChainModel b = a;  // NOLINT(performance-unnecessary-copy-initialization): the copy is the point
  ChainData da(a), db(b);
  const JointVector q = RandomJoints(rng, 7, 1.0);
  EXPECT_EQ(MassMatrix(a, da, q), MassMatrix(b, db, q));
  EXPECT_EQ(&a.chain(), &b.chain());
}

TEST(ChainModelTest, RefusesAnInvalidChain) {
  std::mt19937_64 rng(4);
  SerialChain chain = test::RandomChain(rng, 3, false);
  chain.joints[1].axis = Eigen::Vector3d::Zero();
  try {
    const ChainModel model(chain);
    FAIL() << "accepted a zero axis";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'j1'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("axis"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cdi::model
