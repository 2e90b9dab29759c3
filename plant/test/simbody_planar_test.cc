// The Simbody plant of the planar arms (the chains ToSerialChain makes of
// them) against the planar closed forms (two independent formulations of
// the same arm), and against physics: energy conservation, dissipation, and
// the flexible arm's static deflection.
#include <gtest/gtest.h>

#include "cdi/model/arm_dynamics.h"
#include "cdi/plant/simbody_chain.h"
#include "test_arms.h"

namespace cdi::plant {

using model::Arm;
using model::ArmModel;
using model::CoriolisMatrix;
using model::GravityPotentialEnergy;
using model::GravityTorque;
using model::JointVector;
using model::LinkKineticEnergy;
using model::LinkParameters;
using model::MassMatrix;
using model::PlanarJacobian;
using model::PointJacobian;
using model::PointPosition;
using model::ToSerialChain;
using model::TotalEnergy;
namespace {

using test::RandomJoints;

// Both sides are closed-form in double precision: agreement to 1e-10 leaves
// ~1e5 ulps of room for differently ordered sums.
constexpr double kModelTol = 1e-10;

void ExpectModelMatchesSimbody(const ArmModel& arm) {
  SimbodyChainPlant plant(ToSerialChain(arm), {}, std::nullopt, PlantOptions{});
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 100; ++trial) {
    const JointVector q = RandomJoints(rng, 2, 3.2);
    const JointVector qd = RandomJoints(rng, 2, 5.0);
    plant.Reset(q, qd, q, qd);
    EXPECT_LT((plant.SimbodyMassMatrix() - MassMatrix(arm, q)).norm(), kModelTol);
    EXPECT_LT((plant.SimbodyCoriolisTimesVelocity() - CoriolisMatrix(arm, q, qd) * qd).norm(), kModelTol);
    EXPECT_LT((plant.SimbodyGravityTorque() - GravityTorque(arm, q)).norm(), kModelTol);
    for (int link = 0; link < 2; ++link) {
      const Eigen::Vector2d b{0.37, -0.02};
      const Eigen::Vector3d b3{b.x(), b.y(), 0.0};
      const PlanarJacobian j = PointJacobian(arm, q, link, b);
      const auto simbody = plant.SimbodyPointJacobian(link, b3);
      EXPECT_LT((simbody.topRows<2>() - j).norm(), kModelTol);
      EXPECT_LT(simbody.row(2).norm(), kModelTol);  // the plane's z stays 0
      const Eigen::Vector2d f = RandomJoints(rng, 2, 5.0).head<2>();
      const Eigen::Vector3d f3{f.x(), f.y(), 0.0};
      EXPECT_LT((plant.SimbodyJacobianTransposeForce(link, b3, f3) - j.transpose() * f).norm(), kModelTol);
    }
  }
}

TEST(SimbodyPlanarPlant, RigidModelMatchesSimbodyAtRandomStates) { ExpectModelMatchesSimbody(test::RigidArm()); }

TEST(SimbodyPlanarPlant, FlexibleLinkDynamicsMatchSimbody) { ExpectModelMatchesSimbody(test::FlexibleArm()); }

TEST(SimbodyPlanarPlant, GroundTruthExternalTorqueIsJacobianTransposeForce) {
  const ArmModel arm = test::RigidArm();
  ForceSpec f;
  f.link = 1;
  f.point = {0.4, 0.0, 0.0};
  f.body_fixed_direction = true;
  f.vector = {0.0, 2.0, 0.0};
  f.profile = ForceProfile::kStep;
  f.onset = 0.0;
  SimbodyChainPlant plant(ToSerialChain(arm), {f}, std::nullopt, PlantOptions{});
  JointVector q(2), qd(2);
  q << 0.4, 1.1;
  qd << 2.0, 2.0;
  plant.ResetOnTrajectory(q, qd);
  for (int k = 0; k < 200; ++k) {
    plant.Step(GravityTorque(arm, plant.state().q));
    std::vector<AppliedForce> active;
    plant.ActiveForces(&active);
    ASSERT_EQ(active.size(), 1u);
    const PlanarJacobian j = PointJacobian(arm, plant.state().q, 1, f.point.head<2>());
    EXPECT_LT((plant.ExternalJointTorque() - j.transpose() * active[0].force_world.head<2>()).norm(), kModelTol);
    // Body-fixed direction: perpendicular to link 2, so τ_e,2 = |F| l2.
    EXPECT_NEAR(plant.ExternalJointTorque()[1], 2.0 * 0.4, 1e-12);
    EXPECT_LT((active[0].point_world.head<2>() - PointPosition(arm, plant.state().q, 1, f.point.head<2>())).norm(),
              1e-12);
  }
}

ArmModel WithoutFriction(ArmModel arm) {
  for (auto& l : arm.links) l.viscous_friction = l.coulomb_friction = 0.0;
  for (auto& f : arm.flexibility) f.damping = f.motor_viscous_friction = f.motor_coulomb_friction = 0.0;
  return arm;
}

// Energy drift bound: RK–Merson keeps each step's local error below
// accuracy (1e-9) relative to the state; 10^4 steps accumulate at most
// ~1e-5 relative, so we allow 1e-5 of the energy scale (|KE| + |PE|).
void ExpectEnergyConserved(const ArmModel& arm) {
  SimbodyChainPlant plant(ToSerialChain(WithoutFriction(arm)), {}, std::nullopt, PlantOptions{});
  JointVector q(2), qd(2);
  q << 0.3, -0.8;
  qd << 1.5, -2.0;
  plant.ResetOnTrajectory(q, qd);
  const double e0 = plant.Energy();
  const ArmModel a = WithoutFriction(arm);
  const double scale = LinkKineticEnergy(a, q, qd) + std::abs(GravityPotentialEnergy(a, q)) + 1.0;
  const JointVector zero = JointVector::Zero(2);
  double worst = 0.0;
  for (int k = 0; k < 10000; ++k) {
    plant.Step(zero);
    worst = std::max(worst, std::abs(plant.Energy() - e0));
  }
  EXPECT_LT(worst, 1e-5 * scale) << "worst energy drift " << worst << " J";
  // The plant's energy is the model's energy of the same state.
  const PlantState& s = plant.state();
  EXPECT_NEAR(plant.Energy(), TotalEnergy(a, s.q, s.qd, s.theta, s.thetad), 1e-9 * scale);
}

TEST(SimbodyPlanarPlant, RigidEnergyIsConservedWithoutFriction) { ExpectEnergyConserved(test::RigidArm()); }

TEST(SimbodyPlanarPlant, FlexibleEnergyIsConservedWithoutFriction) { ExpectEnergyConserved(test::FlexibleArm()); }

void ExpectEnergyNeverRises(const ArmModel& arm) {
  SimbodyChainPlant plant(ToSerialChain(arm), {}, std::nullopt, PlantOptions{});
  JointVector q(2), qd(2);
  q << 0.3, -0.8;
  qd << 3.0, -4.0;
  plant.ResetOnTrajectory(q, qd);
  const JointVector zero = JointVector::Zero(2);
  double previous = plant.Energy();
  const double start = previous;
  for (int k = 0; k < 5000; ++k) {
    plant.Step(zero);
    const double e = plant.Energy();
    // Integrator error per step is ≤ ~1e-9 relative; 1e-8 J of slack.
    EXPECT_LE(e, previous + 1e-8) << "step " << k;
    previous = e;
  }
  EXPECT_LT(previous, start - 0.1);  // friction really did dissipate
}

TEST(SimbodyPlanarPlant, RigidEnergyNeverRisesWithFriction) { ExpectEnergyNeverRises(test::RigidArm()); }

TEST(SimbodyPlanarPlant, FlexibleEnergyNeverRisesWithFriction) { ExpectEnergyNeverRises(test::FlexibleArm()); }

TEST(SimbodyPlanarPlant, FlexibleStaticDeflectionIsInverseStiffnessTimesGravity) {
  // Start undeflected (θ = q) and hold the motor torque at g(q0): the springs
  // wind up until K(θ − q) = g(q) = τ, so the links come to rest at q0.
  // Extra transmission and joint damping (static physics does not depend on
  // it) so that the shipped arm's lightly damped 30 Hz mode settles.
  ArmModel arm = test::FlexibleArm();
  for (auto& f : arm.flexibility) f.damping = 5.0;
  SimbodyChainPlant plant(ToSerialChain(arm), {}, std::nullopt, PlantOptions{});
  JointVector q0(2);
  q0 << -0.6, -0.5;  // both links below horizontal: constant τ = g(q0) is a stable equilibrium
  const JointVector zero = JointVector::Zero(2);
  plant.Reset(q0, zero, q0, zero);
  const JointVector tau = GravityTorque(arm, q0);
  for (int k = 0; k < 10000; ++k) plant.Step(tau);
  const PlantState& s = plant.state();
  ASSERT_LT(s.qd.norm(), 1e-5) << "not at rest";
  const JointVector g = GravityTorque(arm, s.q);
  for (int i = 0; i < 2; ++i) {
    const double expected = g[i] / arm.flexibility[static_cast<std::size_t>(i)].stiffness;
    // At rest to 1e-5 rad/s the remaining dynamic torque is ≲ (D + Coulomb/v_s)·1e-5
    // ≈ 1.5e-4 N·m, i.e. ≲ 1e-7 rad of deflection at K ≥ 1500 N·m/rad.
    EXPECT_NEAR(s.theta[i] - s.q[i], expected, 1e-7);
    EXPECT_GT(std::abs(expected), 1e-4);  // the deflection is really there
  }
  EXPECT_LT((s.q - q0).norm(), 1e-3);  // creeping into q0 (slow overdamped pendulum mode)
}

TEST(SimbodyPlanarPlant, IntegratorNamesRoundTripAndUnknownNamesAreRefused) {
  for (PlantIntegrator i : {PlantIntegrator::kRungeKuttaMerson, PlantIntegrator::kRungeKutta3,
                            PlantIntegrator::kRungeKutta2, PlantIntegrator::kSemiExplicitEuler2}) {
    EXPECT_EQ(ParsePlantIntegrator(PlantIntegratorName(i)), i);
  }
  try {
    ParsePlantIntegrator("rk45");
    FAIL() << "rk45 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'rk45'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rk-merson, rk3, rk2, semi-explicit-euler2"), std::string::npos) << e.what();
  }
}

// A wall that steps in at appear_time (sweep obstacles): the free-coasting,
// frictionless, weightless arm passes through where the wall will be
// without any force, and once it stands there the contact is the very one of
// a wall that was always there (same Hertz/Hunt–Crossley contact).
TEST(SimbodyPlanarPlant, ObstacleThatAppearsLaterActsOnlyFromThenAndLikeAFixedOne) {
  ArmModel arm = test::RigidArm();
  arm.gravity.setZero();
  for (LinkParameters& l : arm.links) l.viscous_friction = l.coulomb_friction = 0.0;
  Scenario sc;
  sc.duration = 2.0;
  sc.has_obstacle = true;
  sc.obstacle.link = 1;
  sc.obstacle.sphere_center = {0.4, 0.0, 0.0};
  sc.obstacle.sphere_radius = 0.03;
  sc.obstacle.scenario_sphere = true;
  sc.obstacle.wall_point = {0.0, 0.5, 0.0};  // a ceiling: the tip (0.9 m out) reaches it at ≈ 0.55 s
  sc.obstacle.wall_normal = {0.0, -1.0, 0.0};
  const JointVector q0 = JointVector::Zero(2), qd0 = (JointVector(2) << 1.0, 0.0).finished();
  const JointVector zero = JointVector::Zero(2);
  std::vector<AppliedForce> forces;

  // Absent until 1.9 s: the arm coasts on through y > 0.47 (from ≈ 0.55 s) untouched.
  Scenario late = sc;
  late.obstacle.appear_time = 1.9;
  SimbodyChainPlant ghost(Arm(arm), late, PlantOptions{});
  ghost.Reset(q0, qd0, q0, qd0);
  for (int k = 0; k < 1800; ++k) {
    ghost.Step(zero);
    ghost.ActiveForces(&forces);
    ASSERT_TRUE(forces.empty()) << "contact at t = " << ghost.state().time;
  }
  EXPECT_GT(PointPosition(arm, ghost.state().q, 1, {0.4, 0.0}).y(), 0.5);  // well inside the wall's place
  EXPECT_LT((ghost.state().qd - qd0).cwiseAbs().maxCoeff(), 1e-9);         // free coasting: speed kept

  // In place from 0.3 s (before the arm arrives) against always in place.
  Scenario early = sc;
  early.obstacle.appear_time = 0.3;
  SimbodyChainPlant stepped_in(Arm(arm), early, PlantOptions{}), fixed(Arm(arm), sc, PlantOptions{});
  stepped_in.Reset(q0, qd0, q0, qd0);
  fixed.Reset(q0, qd0, q0, qd0);
  double peak = 0.0;
  for (int k = 0; k < 1000; ++k) {
    stepped_in.Step(zero);
    fixed.Step(zero);
    stepped_in.ActiveForces(&forces);
    for (const AppliedForce& f : forces) peak = std::max(peak, f.force_world.norm());
    // Two error-controlled integrations (accuracy 1e-9; the stepped-in one
    // restarts at 0.3 s and carries the locked wall's state) of one stiff
    // contact: they agree to the plant's own accuracy class (4.9e-8 rad
    // against CVODE over 10 s, cdi-bench-plant), not to rounding.
    ASSERT_LT((stepped_in.state().q - fixed.state().q).cwiseAbs().maxCoeff(), 1e-7) << k;
  }
  EXPECT_GT(peak, 1.0);  // it was hit, and Hunt–Crossley dissipation took kinetic energy
  EXPECT_LT(LinkKineticEnergy(arm, stepped_in.state().q, stepped_in.state().qd),
            0.99 * LinkKineticEnergy(arm, q0, qd0));
}

}  // namespace
}  // namespace cdi::plant
