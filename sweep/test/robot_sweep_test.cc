// Sweeps on spatial robots (config/sweeps/robots_quick.yaml): motions drawn
// inside each robot's limits, the robots' own links and calibration moves,
// forces at the drawn angle from the link's segment, the obstacle ball
// touching the link's sphere at the onset, errors that name what is wrong,
// and one small robot sweep end to end in process.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "cdi/common/config.h"
#include "cdi/model/chain_dynamics.h"
#include "cdi/model/chain_motions.h"
#include "cdi/observer/collision_detector.h"
#include "cdi/sweep/sweep_runner.h"
#include "test_files.h"

namespace cdi::sweep {

using common::ConfigError;
using model::Arm;
using model::ChainData;
using model::ChainDynamics;
using model::ChainModel;
using model::CollisionSphere;
using model::IsReachable;
using model::JointVector;
using model::ReachOptions;
using model::Trajectory;
using observer::DistalPoint;
using observer::ObserverConfig;
using plant::ForceSpec;
using plant::ObstacleShape;
using plant::ObstacleSpec;
using plant::Scenario;
using sim::CalibrationSpec;
namespace {

const char* kRobots = "config/sweeps/robots_quick.yaml";

TEST(RobotSweepSpec, EachRobotGetsItsLinksMotionsCalibrationMovesAndDetectors) {
  const SweepSpec s = LoadSweepSpec(std::string(CDI_SOURCE_DIR) + "/" + kRobots, CDI_SOURCE_DIR);
  ASSERT_EQ(s.arms.size(), 4u);
  const ReachOptions reach;
  for (std::size_t a = 0; a < s.arms.size(); ++a) {
    const SweepArm& arm = s.arms[a];
    SCOPED_TRACE(arm.name);
    const int n = arm.arm.num_joints();
    EXPECT_EQ(n, arm.name.rfind("panda", 0) == 0 ? 7 : 6);
    EXPECT_FALSE(arm.arm.is_planar());
    EXPECT_EQ(arm.links.size(), 3u);
    const CalibrationSpec calibration = ArmCalibration(s, static_cast<int>(a));
    EXPECT_TRUE(calibration.speeds.empty());
    // The moves, then the sinusoids (a motion that reverses, about a reachable centre).
    ASSERT_EQ(calibration.reversal_motions.size(),
              static_cast<std::size_t>(s.calibration_moves.count + s.calibration_sinusoids.count));
    ASSERT_GT(s.calibration_sinusoids.count, 0);
    for (std::size_t i = 0; i < calibration.reversal_motions.size(); ++i) {
      const Trajectory& c = calibration.reversal_motions[i];
      EXPECT_EQ(c.kind, i < static_cast<std::size_t>(s.calibration_moves.count) ? Trajectory::Kind::kMinimumJerk
                                                                                : Trajectory::Kind::kSinusoid);
      if (c.kind != Trajectory::Kind::kSinusoid) continue;
      EXPECT_GE(c.frequency.minCoeff(), s.calibration_sinusoids.min_frequency);
      EXPECT_LE(c.frequency.maxCoeff(), s.calibration_sinusoids.max_frequency);
      const ChainModel model(arm.arm.chain);
      ChainData data(model);
      EXPECT_TRUE(IsReachable(model, data, c.q0, reach));
    }
    ASSERT_EQ(arm.detectors.size(), s.detector_files.size());
    for (const ObserverConfig& d : arm.detectors) EXPECT_EQ(d.Model(arm.arm).num_joints(), n) << d.name;
    const ChainModel model(arm.arm.chain);
    ChainData data(model);
    for (const SweepMotion& m : s.motions) {
      const Trajectory& t = m.per_arm[a];
      EXPECT_EQ(t.kind, m.kind);
      ASSERT_EQ(t.q0.size(), n) << m.name;
      EXPECT_TRUE(IsReachable(model, data, t.q0, reach)) << m.name;
      if (t.kind == Trajectory::Kind::kMinimumJerk) {
        EXPECT_TRUE(IsReachable(model, data, t.q1, reach)) << m.name;
      }
      for (const Trajectory& c : calibration.reversal_motions) {
        EXPECT_FALSE(t.kind == c.kind && t.q0 == c.q0) << m.name << " is a calibration move";
      }
    }
  }
  // The same seed draws other configurations for other robots.
  EXPECT_NE(s.motions[0].per_arm[0].q0.head(6), s.motions[0].per_arm[2].q0);
}

TEST(RobotSweepSpec, ErrorsNameFileKeyValueAndExpectation) {
  struct Case {
    const char* from;
    const char* to;
    const char* key;
    const char* value;
    const char* expected;
  };
  const Case cases[] = {
      {"file: config/robots/panda.yaml, links: [2, 4, 7]", "file: config/robots/panda.yaml, links: [1, 4]",
       "arms[0].links", "1", "distal point is at least"},
      {"file: config/robots/ur5.yaml, links: [2, 3, 6]", "file: config/robots/ur5.yaml, links: [2, 7]", "arms[2].links",
       "7", "links 1..6 of the arm 'ur5'"},
      {"type: reachable_move, seed: 501", "type: reachable_move, seed: 9002", "motions[0].trajectory.seed", "9002",
       "outside calibration.moves' 9001..9004"},
      {"  moves: {count: 4, seed: 9001, speed_fraction: 0.3}", "", "calibration.moves", "", "missing"},
      {"type: reachable_move, seed: 501", "type: reachable_move, seed: 9102", "motions[0].trajectory.seed", "9102",
       "outside calibration.sinusoids' 9101..9102"},
      {"frequency: [0.1, 0.8]", "frequency: [0.8, 0.1]", "calibration.sinusoids.frequency", "0.1", "high >= low"},
      {"type: reachable_hold, seed: 502", "type: hold, q0: [0, 0, 0, 0, 0, 0, 0]", "motions[1].trajectory.type", "hold",
       "the arms 'panda' and 'ur5' have 7 and 6 joints"},
  };
  const std::string robots = test::ReadSourceFile(kRobots);
  for (const Case& c : cases) {
    const std::string path = test::WriteTempFile(test::ReplaceOnce(robots, c.from, c.to), "bad_robot_sweep.yaml");
    try {
      LoadSweepSpec(path, CDI_SOURCE_DIR);
      ADD_FAILURE() << "accepted: " << c.to;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(c.key), std::string::npos) << what;
      EXPECT_NE(what.find(c.value), std::string::npos) << what;
      EXPECT_NE(what.find(c.expected), std::string::npos) << what;
    }
  }
  // A motion drawn inside joint limits, for a planar arm (which has none).
  const std::string planar =
      test::ReplaceOnce(test::ReadSourceFile("config/sweeps/quick.yaml"), "trajectory: {type: hold, q0: [0.4, 0.8]}",
                        "trajectory: {type: reachable_hold, seed: 3}");
  const std::string path = test::WriteTempFile(planar, "bad_planar_sweep.yaml");
  try {
    LoadSweepSpec(path, CDI_SOURCE_DIR);
    ADD_FAILURE() << "accepted a drawn motion for a planar arm";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("for the planar arm 'rigid'"), std::string::npos) << e.what();
  }
}

// Every collision case: a force of the drawn magnitude at the drawn point of
// the link's segment, at the drawn angle from it; an obstacle case: a ball
// that touches the link's collision sphere at the onset, straight ahead of
// its motion, and clears every other sphere of the arm; a clamp case: the
// same ball, met by a creep along the motion.
TEST(RobotSweepPlan, ForcesAndObstaclesAreWhereTheDrawSaysTheyAre) {
  const SweepSpec s = LoadSweepSpec(std::string(CDI_SOURCE_DIR) + "/" + kRobots, CDI_SOURCE_DIR);
  std::size_t forces = 0, balls = 0, clamps = 0;
  for (const SweepItem& it : PlanSweep(s)) {
    if (it.kind != SweepItem::Kind::kCollision) continue;
    const Arm& arm = s.arms[static_cast<std::size_t>(it.arm)].arm;
    const Scenario sc = ItemScenario(s, it);
    EXPECT_FALSE(sc.planar);
    const Eigen::Vector3d segment = DistalPoint(arm.chain, it.link);
    const bool contact = it.profile == SweepProfile::kObstacle || it.profile == SweepProfile::kClamp;
    if (!contact) {
      ++forces;
      ASSERT_EQ(sc.forces.size(), 1u);
      const ForceSpec& f = sc.forces[0];
      EXPECT_EQ(f.link, it.link);
      EXPECT_NEAR(f.vector.norm(), it.magnitude, 1e-12 * it.magnitude);
      EXPECT_LT((f.point - it.point_fraction * segment).norm(), 1e-15);
      const double angle = std::acos(f.vector.normalized().dot(segment.normalized())) * 180.0 / M_PI;
      EXPECT_NEAR(angle, it.direction_deg, 1e-6);
      EXPECT_GE(it.azimuth_deg, 0.0);
      EXPECT_LT(it.azimuth_deg, 360.0);
      continue;
    }
    ++balls;
    ASSERT_TRUE(sc.has_obstacle);
    const ObstacleSpec& o = sc.obstacle;
    EXPECT_EQ(o.shape, ObstacleShape::kBall);
    EXPECT_EQ(o.appear_time, it.onset);
    ChainDynamics dynamics(arm);
    JointVector q, qd, qdd;
    sc.trajectory.Evaluate(it.onset, &q, &qd, &qdd);
    const Eigen::Vector3d centre = dynamics.PointPosition(q, it.link, o.sphere_center);
    EXPECT_NEAR((o.ball_center - centre).norm(), o.sphere_radius + o.ball_radius, 1e-12);
    const Eigen::Vector3d v = dynamics.PointJacobian(q, it.link, o.sphere_center) * qd;
    if (it.profile == SweepProfile::kClamp) {  // the creep, along the motion, as slow as ClampCreepSpeed says
      ++clamps;
      EXPECT_NEAR(v.norm(), ClampCreepSpeed(s, it), 1e-9);
      EXPECT_LT(v.norm(), 0.2);
    } else {
      EXPECT_GT(v.norm(), 0.02);
    }
    EXPECT_GT(v.normalized().dot((o.ball_center - centre).normalized()), 1.0 - 1e-12);
    for (int link = 0; link < arm.num_joints(); ++link) {
      for (const CollisionSphere& sphere : arm.chain.joints[static_cast<std::size_t>(link)].collision) {
        if (link == it.link && sphere.center == o.sphere_center) continue;
        EXPECT_GE((dynamics.PointPosition(q, link, sphere.center) - o.ball_center).norm(),
                  sphere.radius + o.ball_radius + 0.01 - 1e-12);
      }
    }
  }
  EXPECT_GT(forces, 0u);
  EXPECT_GT(balls, clamps);
  EXPECT_GT(clamps, 0u);
}

// A small robot sweep in process: the rigid Panda, one drawn move, a step on
// link 4 and the ball; the GLR (the benchmark's best detector) latches on
// both within the window and names the link it was hit on, and no detector
// is faster than the matched filter at 10⁴ false alarms per hour.
TEST(RobotSweepRun, PandaStepAndBallAreFoundOnTheirLink) {
  std::string text = test::ReadSourceFile(kRobots);
  text = test::ReplaceOnce(
      text, "  - {name: panda_flexible, file: config/robots/panda_flexible.yaml, links: [2, 4, 7]}\n", "");
  text = test::ReplaceOnce(text, "  - {name: ur5, file: config/robots/ur5.yaml, links: [2, 3, 6]}\n", "");
  text = test::ReplaceOnce(text, "  - {name: ur5_flexible, file: config/robots/ur5_flexible.yaml, links: [2, 3, 6]}\n",
                           "");
  text = test::ReplaceOnce(text, "links: [2, 4, 7]", "links: [4]");
  text = test::ReplaceOnce(text, "  - name: hold\n    trajectory: {type: reachable_hold, seed: 502}\n", "");
  text = test::ReplaceOnce(text, "profiles: [step, half_sine, obstacle, push, clamp]", "profiles: [step, obstacle]");
  text = test::ReplaceOnce(text, "magnitude: [2.0, 20.0]", "magnitude: [8.0, 10.0]");
  text = test::ReplaceOnce(text, "hours_per_arm_sensor: 0.05", "hours_per_arm_sensor: 0.0");
  const SweepSpec s = LoadSweepSpec(test::WriteTempFile(text, "panda_sweep.yaml"), CDI_SOURCE_DIR);
  SweepOptions opt;
  opt.jobs = 2;
  const SweepResult r = RunSweep(s, opt);
  std::size_t glr_rows = 0;
  for (const SweepRow& row : r.rows) {
    ASSERT_TRUE(row.collision);
    ASSERT_TRUE(row.onset.has_value());
    if (row.detected && row.limit[0]) {
      ASSERT_TRUE(row.delay.has_value());
      EXPECT_GE(*row.delay + 1e-12, *row.limit[0]) << s.detectors[static_cast<std::size_t>(row.detector)].name;
    }
    if (s.detectors[static_cast<std::size_t>(row.detector)].name != "momentum_glr" ||
        s.threshold_scales[static_cast<std::size_t>(row.scale)] != 1.0) {
      continue;
    }
    ++glr_rows;
    SCOPED_TRACE(SweepProfileName(row.profile));
    EXPECT_TRUE(row.detected);
    EXPECT_EQ(row.isolated_link.value_or(-1), 3);
  }
  EXPECT_EQ(glr_rows, 2u);
}

}  // namespace
}  // namespace cdi::sweep
