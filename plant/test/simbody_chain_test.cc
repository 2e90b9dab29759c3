// The Simbody chain plant against the Pinocchio model (two independent
// implementations of the same chain): M, C q̇, g, point Jacobians and Jᵀ F
// at random states, one control period of free motion against an RK4
// integration of Pinocchio's forward dynamics, energy conservation without
// friction; walls and balls hit by collision spheres.
#include "cdi/plant/simbody_chain.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "cdi/model/chain_dynamics.h"
#include "cdi/model/robot.h"
#include "test_arms.h"
#include "test_chains.h"

namespace cdi::plant {

using model::ChainData;
using model::ChainJoint;
using model::ChainModel;
using model::CoriolisTimesVelocity;
using model::ForwardDynamics;
using model::GravityTorque;
using model::JointFlexibility;
using model::JointVector;
using model::KineticEnergy;
using model::LoadRobot;
using model::MassMatrix;
using model::PointForceJointTorque;
using model::PointJacobian;
using model::PointPosition;
using model::PotentialEnergy;
using model::SerialChain;
namespace {

using test::RandomJoints;

// Two exact algorithms in double precision on O(1–10) quantities: they
// agree to rounding; 1e-9 relative is the bound, far above it.
constexpr double kModelTol = 1e-9;

SerialChain Frictionless(SerialChain chain) {
  for (ChainJoint& j : chain.joints) j.viscous_friction = j.coulomb_friction = 0.0;
  for (JointFlexibility& f : chain.flexibility) {
    f.damping = f.motor_viscous_friction = f.motor_coulomb_friction = 0.0;
  }
  return chain;
}

// One period of free motion by classic RK4 on Pinocchio's forward dynamics,
// 200 sub-steps of 5 µs: its error, O(h⁴) per unit time, is ≪ 1e-12 rad.
void Rk4Period(const ChainModel& model, ChainData& data, double period, const JointVector& tau, JointVector* q,
               JointVector* qd) {
  const int n = model.num_joints();
  const JointVector zero = JointVector::Zero(n);
  const int substeps = 200;
  const double h = period / substeps;
  for (int k = 0; k < substeps; ++k) {
    auto acc = [&](const JointVector& qq, const JointVector& vv) {
      return ForwardDynamics(model, data, qq, vv, tau, zero);
    };
    const JointVector a1 = acc(*q, *qd);
    const JointVector v1 = *qd;
    const JointVector a2 = acc(*q + 0.5 * h * v1, *qd + 0.5 * h * a1);
    const JointVector v2 = *qd + 0.5 * h * a1;
    const JointVector a3 = acc(*q + 0.5 * h * v2, *qd + 0.5 * h * a2);
    const JointVector v3 = *qd + 0.5 * h * a2;
    const JointVector a4 = acc(*q + h * v3, *qd + h * a3);
    const JointVector v4 = *qd + h * a3;
    *q += h / 6.0 * (v1 + 2 * v2 + 2 * v3 + v4);
    *qd += h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4);
  }
}

struct ChainCase {
  int joints;
  bool prismatic;
};

class SimbodyAgainstPinocchio : public ::testing::TestWithParam<ChainCase> {};

TEST_P(SimbodyAgainstPinocchio, TermsAgree) {
  const ChainCase c = GetParam();
  std::mt19937_64 rng(static_cast<unsigned>(50 + c.joints));
  const SerialChain chain = test::RandomChain(rng, c.joints, false, c.prismatic);
  const ChainModel model(chain);
  ChainData data(model);
  SimbodyChainPlant plant(chain, {}, std::nullopt, PlantOptions{});
  const int n = c.joints;
  for (int trial = 0; trial < 10; ++trial) {
    const JointVector q = RandomJoints(rng, n, 3.0), qd = RandomJoints(rng, n, 2.0);
    plant.Reset(q, qd, q, qd);
    EXPECT_LT(test::RelativeError(plant.SimbodyMassMatrix(), MassMatrix(model, data, q)), kModelTol);
    EXPECT_LT(test::RelativeError(plant.SimbodyCoriolisTimesVelocity(), CoriolisTimesVelocity(model, data, q, qd)),
              kModelTol);
    EXPECT_LT(test::RelativeError(plant.SimbodyGravityTorque(), GravityTorque(model, data, q)), kModelTol);
    for (int link = 0; link < n; ++link) {
      const Eigen::Vector3d point = test::RandomVector(rng, 0.3), force = test::RandomVector(rng, 10.0);
      EXPECT_LT(
          test::RelativeError(plant.SimbodyPointJacobian(link, point), PointJacobian(model, data, q, link, point)),
          kModelTol);
      EXPECT_LT((plant.SimbodyPointPosition(link, point) - PointPosition(model, data, q, link, point)).norm(), 1e-12);
      EXPECT_LT(test::RelativeError(plant.SimbodyJacobianTransposeForce(link, point, force),
                                    PointForceJointTorque(model, data, q, link, point, force)),
                kModelTol);
    }
  }
}

TEST_P(SimbodyAgainstPinocchio, OnePeriodOfFreeMotionAgrees) {
  const ChainCase c = GetParam();
  std::mt19937_64 rng(static_cast<unsigned>(80 + c.joints));
  const SerialChain chain = test::RandomChain(rng, c.joints, false, c.prismatic);
  const ChainModel model(chain);
  ChainData data(model);
  SimbodyChainPlant plant(chain, {}, std::nullopt, PlantOptions{});
  for (int trial = 0; trial < 5; ++trial) {
    JointVector q = RandomJoints(rng, c.joints, 3.0), qd = RandomJoints(rng, c.joints, 2.0);
    const JointVector tau = RandomJoints(rng, c.joints, 5.0);
    plant.Reset(q, qd, q, qd);
    plant.Step(tau);
    Rk4Period(model, data, plant.control_period(), tau, &q, &qd);
    // Simbody's RK–Merson at accuracy 1e-9 over 1 ms: the 1e-8 rad.
    EXPECT_LT((plant.state().q - q).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_LT((plant.state().qd - qd).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST_P(SimbodyAgainstPinocchio, EnergyIsConservedWithoutFriction) {
  const ChainCase c = GetParam();
  std::mt19937_64 rng(static_cast<unsigned>(90 + c.joints));
  for (const bool flexible : {false, true}) {
    const SerialChain chain = Frictionless(test::RandomChain(rng, c.joints, flexible, c.prismatic));
    const ChainModel model(chain);
    ChainData data(model);
    SimbodyChainPlant plant(chain, {}, std::nullopt, PlantOptions{});
    const JointVector q = RandomJoints(rng, c.joints, 1.0), qd = RandomJoints(rng, c.joints, 1.0);
    plant.Reset(q, qd, q + RandomJoints(rng, c.joints, 0.01), qd);
    const double e0 = plant.Energy();
    // Simbody's energy is Pinocchio's kinetic + potential (rigid, at rest of the springs' terms).
    if (!flexible) {
      EXPECT_NEAR(e0, KineticEnergy(model, data, q, qd) + PotentialEnergy(model, data, q), 1e-9 * (1.0 + std::abs(e0)));
    }
    double scale = 0.0;
    const JointVector zero = JointVector::Zero(c.joints);
    for (int k = 0; k < 500; ++k) {
      plant.Step(zero);
      scale = std::max(scale, KineticEnergy(model, data, plant.state().q, plant.state().qd));
    }
    // Local error 1e-9 per step over 500 steps, on the motion's energy scale.
    EXPECT_LT(std::abs(plant.Energy() - e0), 1e-6 * (1.0 + scale)) << (flexible ? "flexible" : "rigid");
  }
}

INSTANTIATE_TEST_SUITE_P(Chains, SimbodyAgainstPinocchio,
                         ::testing::Values(ChainCase{3, false}, ChainCase{6, false}, ChainCase{7, false},
                                           ChainCase{7, true}));

// A sphere on a link pressed into a wall: the contact force Simbody reports,
// mapped by Pinocchio's Jacobian, is the external torque the plant applies.
TEST(SimbodyChainPlantTest, WallContactTorqueIsJacobianTransposeForce) {
  std::mt19937_64 rng(11);
  SerialChain chain = test::RandomChain(rng, 6, false);
  const int link = 4;
  chain.joints[link].collision.push_back({Eigen::Vector3d(0.1, 0.0, 0.0), 0.05});
  const ChainModel model(chain);
  ChainData data(model);
  const JointVector q = RandomJoints(rng, 6, 1.0), qd = JointVector::Zero(6);
  const Eigen::Vector3d centre = PointPosition(model, data, q, link, {0.1, 0.0, 0.0});
  ChainObstacle wall;
  wall.wall_normal = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  wall.wall_point = centre - (0.05 - 0.002) * wall.wall_normal;  // 2 mm of penetration
  SimbodyChainPlant plant(chain, {}, wall, PlantOptions{});
  plant.Reset(q, qd, q, qd);
  std::vector<ChainAppliedForce> forces;
  plant.ActiveForces(&forces);
  ASSERT_EQ(forces.size(), 1u);
  EXPECT_EQ(forces[0].link, link);
  EXPECT_TRUE(forces[0].from_obstacle);
  // The wall pushes the sphere out along its normal.
  EXPECT_GT(forces[0].force_world.dot(wall.wall_normal), 1.0);
  EXPECT_LT(forces[0].force_world.cross(wall.wall_normal).norm(), 1e-9 * forces[0].force_world.norm());
  const JointVector expected =
      PointForceJointTorque(model, data, q, link, forces[0].point_in_link, forces[0].force_world);
  EXPECT_LT(test::RelativeError(plant.ExternalJointTorque(), expected), 1e-9);
}

// A ball in the workspace (the sweep's obstacle for spatial arms): the
// sphere pressed into it is pushed out along the line of centres, the
// contact point lies on that line, and the plant's external torque is Jᵀ F.
// Until appear_time the ball is out of reach.
TEST(SimbodyChainPlantTest, BallContactPushesAlongTheCentresAndTorqueIsJacobianTransposeForce) {
  std::mt19937_64 rng(12);
  SerialChain chain = test::RandomChain(rng, 6, false);
  const int link = 3;
  chain.joints[link].collision.push_back({Eigen::Vector3d(0.0, 0.1, 0.0), 0.04});
  const ChainModel model(chain);
  ChainData data(model);
  const JointVector q = RandomJoints(rng, 6, 1.0), qd = JointVector::Zero(6);
  const Eigen::Vector3d centre = PointPosition(model, data, q, link, {0.0, 0.1, 0.0});
  const Eigen::Vector3d towards = Eigen::Vector3d(-0.3, 1.0, 0.4).normalized();
  ChainObstacle ball;
  ball.shape = ObstacleShape::kBall;
  ball.ball_radius = 0.05;
  ball.ball_center = centre + (0.04 + 0.05 - 0.002) * towards;  // 2 mm of penetration
  ball.appear_time = 0.01;
  SimbodyChainPlant plant(chain, {}, ball, PlantOptions{});
  plant.Reset(q, qd, q, qd);
  std::vector<ChainAppliedForce> forces;
  plant.ActiveForces(&forces);
  EXPECT_TRUE(forces.empty()) << "the ball is there before appear_time";
  ball.appear_time = 0.0;
  SimbodyChainPlant touching(chain, {}, ball, PlantOptions{});
  touching.Reset(q, qd, q, qd);
  touching.ActiveForces(&forces);
  ASSERT_EQ(forces.size(), 1u);
  EXPECT_EQ(forces[0].link, link);
  EXPECT_TRUE(forces[0].from_obstacle);
  EXPECT_GT(-forces[0].force_world.dot(towards), 1.0);  // pushed back, away from the ball
  EXPECT_LT(forces[0].force_world.cross(towards).norm(), 1e-9 * forces[0].force_world.norm());
  const Eigen::Vector3d point = PointPosition(model, data, q, link, forces[0].point_in_link);
  EXPECT_LT((point - centre).cross(towards).norm(), 1e-9);  // on the line of centres
  const JointVector expected =
      PointForceJointTorque(model, data, q, link, forces[0].point_in_link, forces[0].force_world);
  EXPECT_LT(test::RelativeError(touching.ExternalJointTorque(), expected), 1e-9);
}

// The arm's collision spheres touch the wall only, never each other: the
// Panda's spheres of neighbouring links overlap at the joints, and with a
// wall out of reach the plant moves exactly as without one.
TEST(SimbodyChainPlantTest, CollisionSpheresDoNotTouchEachOther) {
  const SerialChain chain = LoadRobot(test::SourcePath("config/robots/panda.yaml"));
  ChainObstacle far;
  far.wall_point = Eigen::Vector3d(10.0, 0.0, 0.0);
  far.wall_normal = -Eigen::Vector3d::UnitX();
  SimbodyChainPlant with_wall(chain, {}, far, PlantOptions{});
  SimbodyChainPlant without(chain, {}, std::nullopt, PlantOptions{});
  JointVector q(7), qd = JointVector::Zero(7);
  q << 0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8;
  with_wall.ResetOnTrajectory(q, qd);
  without.ResetOnTrajectory(q, qd);
  std::vector<ChainAppliedForce> forces;
  const JointVector tau = JointVector::Constant(7, 0.5);
  for (int k = 0; k < 100; ++k) {
    with_wall.Step(tau);
    without.Step(tau);
    with_wall.ActiveForces(&forces);
    ASSERT_TRUE(forces.empty()) << "step " << k << ": " << forces.size() << " contact forces";
  }
  EXPECT_LT((with_wall.state().q - without.state().q).cwiseAbs().maxCoeff(), 1e-12);
}

// Every shipped robot (config/robots/*.yaml, rigid and flexible): Simbody
// and Pinocchio agree on M, C q̇, g, Jacobians and Jᵀ F (1e-9 relative), on
// one period of free motion (1e-8 rad) and energy is conserved without
// friction.

TEST(ShippedRobots, AtLeastFourArmsEachRigidAndFlexible) {
  int rigid = 0, flexible = 0, seven = 0, six = 0;
  for (const std::string& path : test::ShippedRobotFiles()) {
    const SerialChain chain = LoadRobot(path);
    (chain.flexible ? flexible : rigid) += 1;
    seven += chain.num_joints() == 7 && !chain.flexible;
    six += chain.num_joints() == 6 && !chain.flexible;
  }
  EXPECT_GE(rigid, 4);
  EXPECT_GE(flexible, 4);
  EXPECT_GE(seven, 2);  // Panda and a second 7-joint arm
  EXPECT_GE(six, 1);    // a UR
}

class ShippedRobot : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedRobot, SimbodyAndPinocchioAgree) {
  const SerialChain chain = LoadRobot(GetParam());
  const ChainModel model(chain);
  ChainData data(model);
  SimbodyChainPlant plant(chain, {}, std::nullopt, PlantOptions{});
  const int n = chain.num_joints();
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 5; ++trial) {
    JointVector q = RandomJoints(rng, n, 1.5), qd = RandomJoints(rng, n, 1.0);
    const JointVector theta = q + RandomJoints(rng, n, 1e-3), thetad = qd;
    plant.Reset(q, qd, theta, thetad);
    EXPECT_LT(test::RelativeError(plant.SimbodyMassMatrix(), MassMatrix(model, data, q)), kModelTol);
    EXPECT_LT(test::RelativeError(plant.SimbodyCoriolisTimesVelocity(), CoriolisTimesVelocity(model, data, q, qd)),
              kModelTol);
    EXPECT_LT(test::RelativeError(plant.SimbodyGravityTorque(), GravityTorque(model, data, q)), kModelTol);
    for (int link = 0; link < n; ++link) {
      const Eigen::Vector3d point = test::RandomVector(rng, 0.1), force = test::RandomVector(rng, 10.0);
      EXPECT_LT(
          test::RelativeError(plant.SimbodyPointJacobian(link, point), PointJacobian(model, data, q, link, point)),
          kModelTol);
      EXPECT_LT(test::RelativeError(plant.SimbodyJacobianTransposeForce(link, point, force),
                                    PointForceJointTorque(model, data, q, link, point, force)),
                kModelTol);
    }
    if (chain.flexible) continue;  // free motion below: the rigid chain
    const JointVector tau = GravityTorque(model, data, q) + RandomJoints(rng, n, 1.0);
    plant.Step(tau);
    // Pinocchio's forward dynamics with the friction the plant applies.
    Rk4Period(model, data, plant.control_period(), tau, &q, &qd);
    EXPECT_LT((plant.state().q - q).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST_P(ShippedRobot, EnergyIsConservedWithoutFriction) {
  const SerialChain chain = Frictionless(LoadRobot(GetParam()));
  const ChainModel model(chain);
  ChainData data(model);
  SimbodyChainPlant plant(chain, {}, std::nullopt, PlantOptions{});
  const int n = chain.num_joints();
  std::mt19937_64 rng(22);
  const JointVector q = RandomJoints(rng, n, 1.0), qd = RandomJoints(rng, n, 0.5);
  plant.Reset(q, qd, q + RandomJoints(rng, n, 1e-3), qd);
  const double e0 = plant.Energy();
  double scale = 0.0;
  for (int k = 0; k < 300; ++k) {
    plant.Step(JointVector::Zero(n));
    scale = std::max(scale, KineticEnergy(model, data, plant.state().q, plant.state().qd));
  }
  EXPECT_LT(std::abs(plant.Energy() - e0), 1e-6 * (1.0 + scale));
}

std::string RobotName(const ::testing::TestParamInfo<std::string>& p) {
  return std::filesystem::path(p.param).stem().string();
}
INSTANTIATE_TEST_SUITE_P(Robots, ShippedRobot, ::testing::ValuesIn(test::ShippedRobotFiles()), RobotName);

TEST(SimbodyChainPlantTest, RefusesAForceOnAMissingLink) {
  std::mt19937_64 rng(12);
  ChainForce force;
  force.link = 3;
  EXPECT_THROW(SimbodyChainPlant(test::RandomChain(rng, 3, false), {force}, std::nullopt, PlantOptions{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace cdi::plant
