// Motions for the shipped robots: drawn configurations respect the limits
// with their margin and the floor clearance, the minimum-jerk move's path
// stays clear and its peak speed within the fraction of every velocity
// limit, and the same seed gives the same motion.
#include "cdi/model/chain_motions.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "cdi/model/robot.h"
#include "test_arms.h"

namespace cdi::model {
namespace {

class Motions : public ::testing::TestWithParam<const char*> {};

TEST_P(Motions, StayInsideLimitsAboveTheFloorAndBelowTheSpeedLimit) {
  const ChainModel model(LoadRobot(test::SourcePath(std::string("config/robots/") + GetParam())));
  ChainData data(model);
  const SerialChain& chain = model.chain();
  ReachOptions options;
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 20; ++trial) {
    const Trajectory t = RandomMinimumJerkMove(model, data, rng, options, 0.5, 0.5, 0.2);
    double peak = 0.0;
    for (double time = 0.0; time <= 2.0 * (t.move_time + t.dwell); time += 0.002) {
      JointVector q, qd, qdd;
      t.Evaluate(time, &q, &qd, &qdd);
      EXPECT_TRUE(IsReachable(model, data, q, options)) << "t = " << time;
      for (int i = 0; i < chain.num_joints(); ++i) {
        const ChainJoint& j = chain.joints[static_cast<std::size_t>(i)];
        if (j.velocity_limit > 0.0) peak = std::max(peak, std::abs(qd[i]) / j.velocity_limit);
        if (j.lower > -1e299) {
          const double margin = 0.1 * (j.upper - j.lower);
          EXPECT_GE(q[i], j.lower + margin - 1e-12);
          EXPECT_LE(q[i], j.upper - margin + 1e-12);
        }
      }
      // The floor clearance, checked here from the poses themselves.
      for (int i = 1; i < chain.num_joints(); ++i) {
        for (const CollisionSphere& s : chain.joints[static_cast<std::size_t>(i)].collision) {
          EXPECT_GE((LinkPose(model, data, q, i) * s.center).z() - s.radius, options.floor_clearance - 1e-9);
        }
      }
    }
    EXPECT_LE(peak, 0.5 + 1e-6);
    EXPECT_GE(t.move_time, 0.5);
  }
}

TEST_P(Motions, TheSameSeedGivesTheSameMove) {
  const ChainModel model(LoadRobot(test::SourcePath(std::string("config/robots/") + GetParam())));
  ChainData data(model);
  std::mt19937_64 a(5), b(5);
  const Trajectory ta = RandomMinimumJerkMove(model, data, a, ReachOptions{}, 0.5, 0.5, 0.2);
  const Trajectory tb = RandomMinimumJerkMove(model, data, b, ReachOptions{}, 0.5, 0.5, 0.2);
  EXPECT_EQ(ta.q0, tb.q0);
  EXPECT_EQ(ta.q1, tb.q1);
  EXPECT_EQ(ta.move_time, tb.move_time);
}

INSTANTIATE_TEST_SUITE_P(Robots, Motions, ::testing::Values("panda.yaml", "ur5.yaml", "xarm7.yaml", "so100.yaml"),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           return std::filesystem::path(p.param).stem().string();
                         });

TEST(MotionsTest, AnImpossibleClearanceIsAClearError) {
  const ChainModel model(LoadRobot(test::SourcePath("config/robots/panda.yaml")));
  ChainData data(model);
  std::mt19937_64 rng(1);
  ReachOptions options;
  options.floor_clearance = 10.0;  // 10 m above the floor: out of reach
  options.max_tries = 100;
  try {
    RandomReachableConfiguration(model, data, rng, options);
    FAIL() << "found a configuration 10 m up";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("panda"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cdi::model
