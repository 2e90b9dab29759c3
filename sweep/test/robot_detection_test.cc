// The six detectors on a 7-joint robot in closed loop (in process): the
// Franka Panda, rigid and with flexible joints, realistic encoders, the
// tracking controller on a minimum-jerk move between reachable
// configurations, and 5 N at the middle of link 4 that turns joint 4. Each
// detector is calibrated on three other collision-free moves (other seeds).
// No detector latches before the force or names a link beyond link 4; a
// band detector whose band the force's joint torque must leave (|τ_e,j| >
// the band's width) latches and names at least that joint's link; the GLR
// latches, names link 4, and within 2× the statistical limit of these
// encoders. The paper's high-gain second-order observer is asserted
// nothing more: on this arm its band (encoder noise through K1 = 1000/s and
// the larger inertias) is wider than any torque 5 N makes.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <string>

#include "cdi/model/arm.h"
#include "cdi/sim/calibration.h"
#include "cdi/sim/closed_loop.h"
#include "cdi/sweep/statistical_limit.h"
#include "test_arms.h"

namespace cdi::sweep {

using model::Arm;
using model::ChainDynamics;
using model::CollisionSphere;
using model::JointVector;
using model::LoadArm;
using model::SpatialPointJacobian;
using model::Trajectory;
using observer::Detection;
using observer::DistalPoint;
using observer::EstimateDistalForce;
using observer::LoadObserverConfig;
using observer::ObserverConfig;
using observer::ObserverKind;
using observer::Threshold;
using plant::ForceSpec;
using plant::LoadSensorProfile;
using plant::PlantIntegrator;
using plant::SensorProfile;
using reaction::LoadReactionConfig;
using reaction::LoadTrackingGains;
using reaction::ReactionMode;
using sim::CalibrateAll;
using sim::CalibrationSpec;
using sim::ClosedLoopSetup;
using sim::ClosedLoopTrace;
using sim::ObserverTrace;
using sim::ReachableCalibrationMoves;
using sim::RunClosedLoop;
namespace {

using test::SourcePath;

constexpr const char* kDetectors[] = {"first_order",  "second_order", "second_order_low_gain",
                                      "momentum_glr", "sliding_mode", "kalman"};

// A move between reachable configurations, at a third of the velocity limits.
Trajectory Move(const Arm& arm, std::uint64_t seed) { return ReachableCalibrationMoves(arm, 1, seed)[0]; }

// Calibration of a spatial arm: three other moves (seeds 101–103), 6 s each,
// the detectors' own model.
CalibrationSpec RobotCalibration(const Arm& arm) {
  CalibrationSpec spec;
  spec.speeds.clear();
  spec.identify_model = false;
  spec.duration = 6.0;
  spec.reversal_motions = ReachableCalibrationMoves(arm, 3, 101);
  return spec;
}

ClosedLoopSetup RobotSetup(const Arm& arm, const Trajectory& motion) {
  ClosedLoopSetup s;
  s.arm = arm;
  s.scenario.planar = false;
  s.scenario.name = "panda_link4";
  s.scenario.trajectory = motion;
  s.scenario.duration = 4.0;
  s.sensor = LoadSensorProfile(SourcePath("config/sensors/realistic.yaml"));
  s.tracking = LoadTrackingGains(SourcePath("config/controllers/robot_tracking.yaml"), arm);
  for (const char* d : kDetectors) {
    ObserverConfig c = LoadObserverConfig(SourcePath(std::string("config/observers/") + d + ".yaml"), arm.num_joints());
    // The detectors' model is the description (no mass error): the spatial
    // arms' identification is not part of this test.
    c.model_mass_scale = 1.0;
    s.observers.push_back(c);
  }
  // Seven joints: refine the isolated link on band exits that persist, and
  // let the episode outlast the residual's chatter at its band's edge.
  s.isolation.refine_persistence_samples = 3;
  s.isolation.episode_gap_samples = 100;
  s.plant.integrator = PlantIntegrator::kRungeKutta2;
  s.plant.accuracy = 1e-4;
  return s;
}

class RobotDetection : public ::testing::TestWithParam<const char*> {};

TEST_P(RobotDetection, ForceOnLink4IsDetectedIsolatedAndTheGlrIsNearTheLimit) {
  const Arm arm = LoadArm(SourcePath(std::string("config/robots/") + GetParam()));
  ASSERT_EQ(arm.num_joints(), 7);
  const Trajectory motion = Move(arm, 7);
  ClosedLoopSetup base = RobotSetup(arm, motion);

  const CalibrationSpec spec = RobotCalibration(arm);
  base.thresholds = CalibrateAll(base, spec);
  ASSERT_EQ(base.thresholds.size(), base.observers.size());

  for (std::size_t i = 0; i < base.thresholds.size(); ++i) {
    const Threshold& th = base.thresholds[i];
    std::printf("%-22s k5 [N·m]", base.observers[i].name.c_str());
    for (int j = 0; j < arm.num_joints(); ++j) std::printf(" %6.3f", th.k5[j]);
    std::printf("  k4");
    for (int j = 0; j < arm.num_joints(); ++j) std::printf(" %6.3f", th.k4[j]);
    std::printf("  joint limit %.2f\n", th.joint_limit);
  }
  // 5 N at the middle of link 4 (between joints 4 and 5), on the way back of
  // the move, across the link and perpendicular to joint 4's axis (z of the
  // link frame), so that it turns joint 4: τ_e,4 = 5 N × |p|.
  const double onset = motion.move_time + motion.dwell + 0.5 * motion.move_time;
  ASSERT_GT(onset, spec.settle + 0.2);
  ForceSpec f;
  f.link = 3;
  f.point = 0.5 * arm.chain.joints[4].origin.translation();
  f.body_fixed_direction = true;
  f.vector = 5.0 * Eigen::Vector3d::UnitZ().cross(f.point).normalized();
  f.onset = onset;
  ClosedLoopSetup run = base;
  run.seed = 11;
  run.scenario.forces = {f};
  run.scenario.duration = onset + 1.0;
  const ClosedLoopTrace tr = RunClosedLoop(run);

  // The statistical limit: the noise-free loop with and without the force.
  ClosedLoopSetup ideal = run;
  ideal.sensor = SensorProfile{};
  ideal.observers.clear();
  ideal.thresholds.clear();
  const ClosedLoopTrace forced = RunClosedLoop(ideal);
  ideal.scenario.forces.clear();
  const ClosedLoopTrace twin = RunClosedLoop(ideal);
  std::size_t k0 = 0;
  while (k0 < forced.t.size() && !forced.force_link[k0]) ++k0;
  ASSERT_LT(k0, forced.t.size());
  const int n = arm.num_joints();
  std::vector<Eigen::VectorXd> delta;
  for (std::size_t k = 0; k < forced.t.size(); ++k) {
    Eigen::VectorXd d(arm.flexible() ? 2 * n : n);
    d.head(n) = forced.q[k] - twin.q[k];
    if (arm.flexible()) d.tail(n) = forced.theta[k] - twin.theta[k];
    delta.push_back(d);
  }
  const double z = MatchedFilterThreshold(1.0, 1000.0);
  const std::optional<double> reached = LimitDelays(forced.t, delta, k0, EncoderNoiseStd(run.sensor), {z})[0];
  ASSERT_TRUE(reached.has_value());
  const double limit = *reached;
  ASSERT_GT(limit, 0.0);

  // What each band must see: r = τ_e + ε, with ε the free-motion residual
  // the band was calibrated to contain, so once r has settled it lies
  // outside the band whatever ε is when |τ_e| exceeds the band's width.
  for (std::size_t i = 0; i < tr.observers.size(); ++i) {
    const Detection& d = tr.observers[i].detection;
    const ObserverTrace& o = tr.observers[i];
    const std::string name = run.observers[i].name;
    const bool joint_test = run.observers[i].gains.kind == ObserverKind::kMomentumGlr;
    int visible = -1;  // the most distal joint that must leave its band
    for (std::size_t k = k0; k < tr.t.size(); ++k) {
      for (int j = visible + 1; j < n; ++j) {
        if (std::abs(tr.tau_ext[k][j]) > o.upper[k][j] - o.lower[k][j]) visible = j;
      }
    }
    std::printf("%-8s %-22s latched %d  delay %6.1f ms  limit %5.1f ms  link %d  visible up to joint %d\n", GetParam(),
                name.c_str(), d.collision, 1e3 * (d.collision_time.value_or(-1.0) - onset), 1e3 * limit,
                d.collision_link.value_or(-1) + 1, visible + 1);
    EXPECT_TRUE(!d.collision_time || *d.collision_time >= onset) << name << " latched before the force";
    if (joint_test) {
      ASSERT_TRUE(d.collision) << name << " did not latch";
      ASSERT_TRUE(d.collision_link && d.collision_time) << name << " latched without a link or time";
      EXPECT_EQ(*d.collision_link, 3) << name;
      EXPECT_LT(*d.collision_time - onset, 2.0 * limit) << name;
      continue;
    }
    if (visible >= 0) {
      ASSERT_TRUE(d.collision) << name << " did not latch";
      EXPECT_GE(d.collision_link.value_or(-1), visible) << name;
    }
    // Never a link beyond the one hit (τ_e,j = 0 there).
    if (d.collision) {
      EXPECT_LE(d.collision_link.value_or(-1), 3) << name;
    }
  }
}

// The force estimate on a spatial arm is the observable part of the force:
// for a force at the distal point of link k, the minimum-norm solution of
// Jᵀ F̂ = τ_e is the projection of F onto the span of the point's velocity
// directions of joints 1..k+1 (exact, to rounding), and reproduces τ_e.
TEST(RobotForceEstimate, IsTheObservablePartOfTheForce) {
  const Arm arm = LoadArm(SourcePath("config/robots/panda.yaml"));
  ChainDynamics dynamics(arm);
  JointVector q(7);
  q << 0.1, -0.4, 0.2, -2.0, 0.3, 1.7, 0.6;
  const Eigen::Vector3d f(3.0, -4.0, 1.5);
  for (int link = 0; link < 7; ++link) {
    const Eigen::Vector3d p = DistalPoint(arm.chain, link);
    const SpatialPointJacobian j = dynamics.PointJacobian(q, link, p);
    const JointVector tau = j.transpose() * f;
    const Eigen::Vector3d estimate = EstimateDistalForce(dynamics, q, link, tau);
    EXPECT_LT((j.transpose() * estimate - tau).norm(), 1e-12 * (1.0 + tau.norm())) << "link " << link + 1;
    // Projection onto the row space of Jᵀ (the span of J's rows' transposes).
    const Eigen::Matrix3d jjt = j * j.transpose();
    const Eigen::Vector3d projected = jjt.completeOrthogonalDecomposition().pseudoInverse() * jjt * f;
    EXPECT_LT((estimate - projected).norm(), 1e-9) << "link " << link + 1;
    if (link >= 3) {
      EXPECT_LT((estimate - f).norm(), 1e-9) << "link " << link + 1 << ": four joints see all of F";
    }
  }
  // Link 1: its distal point (joint 2's origin) lies on joint 1's axis, so
  // nothing of a force there turns joint 1. Link 3: joints 1, 2 and 3 all
  // turn about axes through the shoulder S (joint 2's origin), so a force at
  // P along P − S turns none of them: that component is lost, the rest kept.
  EXPECT_LT(EstimateDistalForce(dynamics, q, 0, dynamics.PointJacobian(q, 0, DistalPoint(arm.chain, 0)).transpose() * f)
                .norm(),
            1e-9);
  const Eigen::Vector3d shoulder = dynamics.PointPosition(q, 0, DistalPoint(arm.chain, 0));
  const Eigen::Vector3d p3 = dynamics.PointPosition(q, 2, DistalPoint(arm.chain, 2));
  const Eigen::Vector3d along = (p3 - shoulder).normalized();
  const Eigen::Vector3d e3 =
      EstimateDistalForce(dynamics, q, 2, dynamics.PointJacobian(q, 2, DistalPoint(arm.chain, 2)).transpose() * f);
  EXPECT_LT(std::abs(e3.dot(along)), 1e-9);
  EXPECT_LT((f - e3).cross(along).norm(), 1e-9);
  EXPECT_GT((f - e3).norm(), 0.1);
}

// The reflex on a 7-joint arm: the rigid Panda runs its move into a wall
// that appears in front of its leading collision sphere (the one farthest
// along its velocity) during the move. Without reaction the computed-torque
// controller keeps pushing into the wall; with the reflex (eq. 16, the
// sliding-mode observer's residual) the arm backs off, ends in the
// post-reflex hold, clear of the wall, with a smaller peak force; the
// observer names the first link to touch at the latch and the most distal
// one to touch during the contact.
TEST(RobotReflex, BacksTheArmOffTheWallAndHolds) {
  const Arm arm = LoadArm(SourcePath("config/robots/panda.yaml"));
  const int n = arm.num_joints();
  const Trajectory motion = Move(arm, 7);
  ChainDynamics dynamics(arm);
  // The leading sphere at mid-move and where it heads.
  const double t_hit = 2.0 * motion.move_time + 2.0 * motion.dwell + 0.5 * motion.move_time;
  JointVector q, qd, qdd, q2, qd2, qdd2;
  motion.Evaluate(t_hit, &q, &qd, &qdd);
  motion.Evaluate(t_hit + 1e-3, &q2, &qd2, &qdd2);
  Eigen::Vector3d tip = dynamics.PointPosition(q2, n - 1, arm.chain.tool.translation()) -
                        dynamics.PointPosition(q, n - 1, arm.chain.tool.translation());
  const Eigen::Vector3d ahead = tip.normalized();
  double front = -1e9;
  int hit_link = -1;
  for (int j = 0; j < n; ++j) {
    for (const CollisionSphere& c : arm.chain.joints[static_cast<std::size_t>(j)].collision) {
      const double support = dynamics.PointPosition(q, j, c.center).dot(ahead) + c.radius;
      if (support > front) {
        front = support;
        hit_link = j;
      }
    }
  }
  ASSERT_GE(hit_link, 0);
  ClosedLoopSetup base = RobotSetup(arm, motion);
  base.observers = {base.observers[4]};  // sliding mode
  const CalibrationSpec spec = RobotCalibration(arm);
  base.thresholds = CalibrateAll(base, spec);
  base.scenario.duration = t_hit + 1.5;
  base.scenario.has_obstacle = true;
  base.scenario.obstacle.wall_point = front * ahead;  // the plane through the sphere's front point
  base.scenario.obstacle.wall_normal = -ahead;
  base.scenario.obstacle.appear_time = t_hit;
  base.react = true;

  ClosedLoopSetup none = base;
  none.reaction = LoadReactionConfig(SourcePath("config/controllers/robot_reaction_none.yaml"), n);
  ClosedLoopSetup reflex = base;
  reflex.reaction = LoadReactionConfig(SourcePath("config/controllers/robot_reaction_reflex.yaml"), n);
  const ClosedLoopTrace tn = RunClosedLoop(none), tr = RunClosedLoop(reflex);
  double peak_none = 0.0, peak_reflex = 0.0;
  for (double c : tn.contact_force) peak_none = std::max(peak_none, c);
  for (double c : tr.contact_force) peak_reflex = std::max(peak_reflex, c);
  std::printf(
      "wall ahead of link %d at %.3f s: peak contact force %.1f N without reaction, %.1f N with the "
      "reflex; at the end %.1f N and %.1f N; isolated link %d\n",
      hit_link + 1, t_hit, peak_none, peak_reflex, tn.contact_force.back(), tr.contact_force.back(),
      tr.observers[0].detection.collision_link.value_or(-1) + 1);
  std::size_t first = 0;  // the first contact with the wall (ground truth)
  while (first < tr.t.size() && tr.contact_force[first] == 0.0) ++first;
  ASSERT_LT(first, tr.t.size());
  int deepest = -1;  // the most distal link touching the wall, in either run
  for (const std::optional<int>& l : tr.force_link) deepest = std::max(deepest, l.value_or(-1));
  std::printf("first contact on link %d, most distal contact link %d, latch link %d\n",
              tr.force_link[first].value_or(-1) + 1, deepest + 1,
              tr.observers[0].detection.latch_link.value_or(-1) + 1);
  EXPECT_EQ(tr.observers[0].detection.latch_link.value_or(-1), tr.force_link[first].value_or(-1))
      << "link named at the latch";
  EXPECT_EQ(tr.observers[0].detection.collision_link.value_or(-1), deepest) << "isolated link";
  ASSERT_GT(peak_none, 1.0) << "the wall is not hit";
  EXPECT_GT(tn.contact_force.back(), 1.0);  // still pushing
  EXPECT_LT(peak_reflex, peak_none);
  EXPECT_EQ(tr.contact_force.back(), 0.0);  // off the wall
  bool saw_reflex = false;
  for (ReactionMode m : tr.mode) saw_reflex = saw_reflex || m == ReactionMode::kReflex;
  EXPECT_TRUE(saw_reflex);
  EXPECT_EQ(tr.mode.back(), ReactionMode::kPostReflexHold);
}

INSTANTIATE_TEST_SUITE_P(Panda, RobotDetection, ::testing::Values("panda.yaml", "panda_flexible.yaml"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           return std::string(p.param) == "panda.yaml" ? "Rigid" : "Flexible";
                         });

}  // namespace
}  // namespace cdi::sweep
