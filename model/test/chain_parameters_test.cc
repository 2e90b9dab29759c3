// The parameter regressor of any serial chain (chain_parameters.h) against
// the dynamics it must reproduce: on every shipped robot (config/robots/),
// rigid and flexible, Y π equals the RNEA torque plus friction at random
// states; on the planar arms, Y times the planar parameters equals the
// planar closed forms' regressor column by column; π read from a chain and
// written back gives the same dynamics; and an inconsistent π is refused
// naming the link and what is wrong.
#include "cdi/model/chain_parameters.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "cdi/model/arm_dynamics.h"
#include "cdi/model/arm_parameters.h"
#include "cdi/model/robot.h"
#include "test_arms.h"
#include "test_chains.h"

namespace cdi::model {
namespace {

// Y π and the RNEA are two evaluations of the same exact sums of products
// (Pinocchio's regressor and its recursive Newton–Euler), which differ by
// rounding only: a few hundred ulps of torques of O(1–100) N·m on 7 links.
// 1e-11 relative to (1 + |τ|) is ~10⁵ ulps, far above that rounding and
// far below any modelling error (a wrong column or sign gives O(1)).
constexpr double kRoundTol = 1e-11;

// A random state inside the joint limits (±π where there are none).
JointVector RandomPosition(std::mt19937_64& rng, const SerialChain& chain) {
  JointVector q(chain.num_joints());
  for (int i = 0; i < chain.num_joints(); ++i) {
    const ChainJoint& j = chain.joints[static_cast<std::size_t>(i)];
    std::uniform_real_distribution<double> u(std::max(j.lower, -M_PI), std::min(j.upper, M_PI));
    q[i] = u(rng);
  }
  return q;
}

TEST(ChainRegressor, EqualsInverseDynamicsWithFrictionOnEveryShippedRobot) {
  const std::vector<std::string> files = test::ShippedRobotFiles();
  ASSERT_GE(files.size(), 8u);  // four robots, rigid and flexible
  std::mt19937_64 rng(17);
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const SerialChain chain = LoadRobot(file);
    const ChainModel model(chain);
    ChainData data(model);
    const int n = chain.num_joints();
    const Eigen::VectorXd pi = ChainParameters(chain);
    ASSERT_EQ(pi.size(), kChainParametersPerLink * n);
    // The inertial part is Pinocchio's own model of the chain (welded parts merged).
    const Eigen::VectorXd pin = InertialParameters(model);
    for (int i = 0; i < n; ++i) {
      EXPECT_LT(test::RelativeError(pi.segment<kInertialParametersPerLink>(kChainParametersPerLink * i),
                                    pin.segment<kInertialParametersPerLink>(kInertialParametersPerLink * i)),
                1e-12)
          << "link " << i + 1;
    }
    EXPECT_EQ(ChainParameterProblem(chain, pi), "");
    // Written back: one body per link, the same dynamics.
    const SerialChain back = WithChainParameters(chain, pi);
    EXPECT_LT(test::RelativeError(ChainParameters(back), pi), 1e-13);
    const ChainModel back_model(back);
    ChainData back_data(back_model);
    for (int trial = 0; trial < 20; ++trial) {
      const JointVector q = RandomPosition(rng, chain);
      const JointVector qd = test::RandomJoints(rng, n, 2.0), qdd = test::RandomJoints(rng, n, 5.0);
      const JointVector tau = InverseDynamics(model, data, q, qd, qdd) + JointFrictionTorque(chain, qd);
      const Eigen::MatrixXd y = ChainRegressor(model, data, q, qd, qdd);
      ASSERT_EQ(y.rows(), n);
      ASSERT_EQ(y.cols(), kChainParametersPerLink * n);
      EXPECT_LT(test::RelativeError(y * pi, tau), kRoundTol) << "trial " << trial;
      EXPECT_LT(
          test::RelativeError(InverseDynamics(back_model, back_data, q, qd, qdd) + JointFrictionTorque(back, qd), tau),
          kRoundTol);
      // Linear in π: a change δπ changes the torque by exactly Y δπ.
      const Eigen::VectorXd scale = ChainParameterScales(chain);
      Eigen::VectorXd moved = pi;
      for (int i = 0; i < n; ++i) {
        const Eigen::Index b = kChainParametersPerLink * i;
        moved[b] *= 1.1;  // mass (COM kept: m c scales too)
        moved.segment<3>(b + 1) *= 1.1;
        moved.segment<6>(b + 4) *= 1.1;        // inertia about the origin
        moved[b + 10] += 0.5 * scale[b + 10];  // friction
      }
      const SerialChain other = WithChainParameters(chain, moved);
      const ChainModel other_model(other);
      ChainData other_data(other_model);
      const JointVector tau2 = InverseDynamics(other_model, other_data, q, qd, qdd) + JointFrictionTorque(other, qd);
      EXPECT_LT(test::RelativeError(y * moved, tau2), kRoundTol);
    }
  }
}

// The planar arms' regressor, column by column from their closed forms
// (arm_dynamics.h): the closed-form torque is linear in the planar π
// (arm_parameters.h), so the difference of two evaluations is the column to
// rounding (a step of one scale, torques O(10) N·m: 1e-14 absolute).
JointVector PlanarTorque(const ArmModel& arm, const JointVector& q, const JointVector& qd, const JointVector& qdd) {
  return MassMatrix(arm, q) * qdd + CoriolisMatrix(arm, q, qd) * qd + GravityTorque(arm, q) +
         JointFrictionTorque(arm, qd);
}

TEST(ChainRegressor, EqualsThePlanarClosedFormsRegressor) {
  std::mt19937_64 rng(5);
  for (const ArmModel& arm : {test::RigidArm(), test::FlexibleArm()}) {
    SCOPED_TRACE(arm.name);
    const SerialChain chain = ToSerialChain(arm);
    const ChainModel model(chain);
    ChainData data(model);
    const int n = arm.num_joints();
    const Eigen::VectorXd p0 = DynamicParameters(arm), scale = DynamicParameterScales(arm);
    // The planar π in the chain's π: m, m c_x, m c_y as they are, I_O about
    // z is I_zz about the origin, then the friction.
    constexpr int kPlanar[kParametersPerLink] = {0, 1, 2, 9, 10, 11};
    for (int trial = 0; trial < 20; ++trial) {
      const JointVector q = test::RandomJoints(rng, n, 3.0), qd = test::RandomJoints(rng, n, 2.0),
                        qdd = test::RandomJoints(rng, n, 5.0);
      const Eigen::MatrixXd y = ChainRegressor(model, data, q, qd, qdd);
      const JointVector tau0 = PlanarTorque(arm, q, qd, qdd);
      for (int i = 0; i < n; ++i) {
        for (int k = 0; k < kParametersPerLink; ++k) {
          const Eigen::Index col = kParametersPerLink * i + k;
          Eigen::VectorXd p = p0;
          p[col] += scale[col];
          const JointVector planar_column =
              (PlanarTorque(WithDynamicParameters(arm, p), q, qd, qdd) - tau0) / scale[col];
          EXPECT_LT((y.col(kChainParametersPerLink * i + kPlanar[k]) - planar_column).norm(),
                    1e-11 * (1.0 + tau0.norm()))
              << "link " << i + 1 << " parameter " << k;
        }
        // The out-of-plane parameters (m c_z, I_xx, I_xy, I_yy, I_xz, I_yz)
        // give no joint torque about z.
        for (int k : {3, 4, 5, 6, 7, 8}) {
          EXPECT_LT(y.col(kChainParametersPerLink * i + k).norm(), 1e-12 * (1.0 + y.norm()))
              << "link " << i + 1 << " parameter " << k;
        }
      }
    }
  }
}

std::string Problem(const SerialChain& chain, const Eigen::VectorXd& p) {
  const std::string what = ChainParameterProblem(chain, p);
  try {
    WithChainParameters(chain, p);
    ADD_FAILURE() << "WithChainParameters accepted " << what;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
  return what;
}

TEST(ChainParameters, InconsistentParametersAreRefusedNamingTheLink) {
  const SerialChain chain = LoadRobot(test::SourcePath("config/robots/panda.yaml"));
  const Eigen::VectorXd pi = ChainParameters(chain);
  constexpr int kP = kChainParametersPerLink;
  const int link = 3;  // 0-based: the fourth link
  const Eigen::Index b = kP * link;
  const std::string name = "link 4 '" + chain.joints[link].link + "' (joint '" + chain.joints[link].name + "')";

  Eigen::VectorXd p = pi;
  p[b] = -0.5;
  std::string what = Problem(chain, p);
  EXPECT_NE(what.find(name), std::string::npos) << what;
  EXPECT_NE(what.find("mass -0.5 kg"), std::string::npos) << what;

  // The COM's inertia with one principal moment negative: I_zz about the
  // origin lowered below m(c_x² + c_y²).
  p = pi;
  const double m = pi[b];
  const Eigen::Vector3d c = pi.segment<3>(b + 1) / m;
  p[b + 9] = m * (c.x() * c.x() + c.y() * c.y()) - 1e-3;
  what = Problem(chain, p);
  EXPECT_NE(what.find(name), std::string::npos) << what;
  EXPECT_NE(what.find("not positive definite"), std::string::npos) << what;

  // Positive moments that no body has: I_c = diag(0.01, 0.01, 0.05).
  p = pi;
  const Eigen::Matrix3d shift = c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose();
  const Eigen::Matrix3d io = Eigen::Vector3d(0.01, 0.01, 0.05).asDiagonal().toDenseMatrix() + m * shift;
  p.segment<6>(b + 4) << io(0, 0), io(0, 1), io(1, 1), io(0, 2), io(1, 2), io(2, 2);
  what = Problem(chain, p);
  EXPECT_NE(what.find(name), std::string::npos) << what;
  EXPECT_NE(what.find("triangle inequality"), std::string::npos) << what;

  p = pi;
  p[b + 10] = -0.1;
  what = Problem(chain, p);
  EXPECT_NE(what.find("friction"), std::string::npos) << what;

  p = pi;
  p[b + 5] = std::nan("");
  EXPECT_NE(Problem(chain, p).find("not finite"), std::string::npos);

  what = Problem(chain, pi.head(kP * 6));
  EXPECT_NE(what.find("expected 84 (12 per link)"), std::string::npos) << what;
}

}  // namespace
}  // namespace cdi::model
