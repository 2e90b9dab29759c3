#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <optional>

#include "cdi/common/config.h"
#include "cdi/model/arm_dynamics.h"
#include "cdi/observer/collision_detector.h"
#include "cdi/observer/threshold.h"
#include "cdi/observer/threshold_identity.h"

namespace cdi::observer {

using common::ConfigError;
using model::ArmModel;
using model::ChainDynamics;
using model::JointVector;
using model::LinkParameters;
using model::LoadArmModel;
using model::PointJacobian;
namespace {

Threshold Simple(BandMode mode) {
  Threshold th;
  th.mode = mode;
  th.r0 = JointVector::Constant(2, 0.1);
  th.k4 = JointVector::Constant(2, 0.2);
  th.k5 = JointVector::Constant(2, 0.3);
  th.identity = {"second_order",     "second_order", "0123456789abcdef", "rigid_2link", "rigid", 2,
                 "fedcba9876543210", "ideal",        "0000000000000000"};
  return th;
}

TEST(Threshold, BothReadingsOfEq15) {
  JointVector qd(2), lo, hi;
  qd << 2.0, -1.0;
  Simple(BandMode::kShifted).Band(0.0, qd, &lo, &hi);
  EXPECT_DOUBLE_EQ(lo[0], 0.1 + 0.4 - 0.3);
  EXPECT_DOUBLE_EQ(hi[0], 0.1 + 0.4 + 0.3);
  EXPECT_DOUBLE_EQ(lo[1], 0.1 + 0.2 - 0.3);
  Simple(BandMode::kWidened).Band(0.0, qd, &lo, &hi);
  EXPECT_DOUBLE_EQ(lo[0], 0.1 - 0.4 - 0.3);
  EXPECT_DOUBLE_EQ(hi[0], 0.1 + 0.4 + 0.3);
}

TEST(Threshold, TableInterpolatesAndWraps) {
  Threshold th = Simple(BandMode::kWidened);
  th.table_time = {0.0, 1.0, 2.0};
  th.table_r0 = {JointVector::Constant(2, 0.0), JointVector::Constant(2, 1.0), JointVector::Constant(2, 0.0)};
  th.table_period = 2.0;
  EXPECT_DOUBLE_EQ(th.R0(0.25)[0], 0.25);
  EXPECT_DOUBLE_EQ(th.R0(2.25)[1], 0.25);
  EXPECT_DOUBLE_EQ(th.R0(1.5)[0], 0.5);
}

TEST(Threshold, SaveLoadRoundTrip) {
  Threshold th = Simple(BandMode::kShifted);
  th.table_time = {0.0, 0.5};
  th.table_r0 = {JointVector::Constant(2, 0.25), JointVector::Constant(2, -0.5)};
  th.table_period = 1.0;
  th.model_parameters = Eigen::VectorXd::LinSpaced(12, 0.1, 1.0 / 3.0);  // masses > 0, digits to the last bit
  const std::string path = ::testing::TempDir() + "th.yaml";
  SaveThreshold(th, path, "test\nsecond line");
  const Threshold back = LoadThreshold(path, 2);
  EXPECT_EQ(back.mode, BandMode::kShifted);
  EXPECT_EQ(back.k5, th.k5);
  EXPECT_EQ(back.model_parameters, th.model_parameters);  // exact: a replay runs the very model
  EXPECT_EQ(back.table_time, th.table_time);
  EXPECT_DOUBLE_EQ(back.R0(0.5)[1], -0.5);
}

TEST(Threshold, IdentityIsRequiredAndChecked) {
  const std::string root = CDI_SOURCE_DIR;
  const ArmModel arm = LoadArmModel(root + "/config/arms/rigid_2link.yaml");
  const ObserverConfig second = LoadObserverConfig(root + "/config/observers/second_order.yaml", 2);
  const ObserverConfig glr = LoadObserverConfig(root + "/config/observers/momentum_glr.yaml", 2);
  Threshold th = Simple(BandMode::kWidened);
  th.identity = MakeThresholdIdentity(glr, arm, "ideal", "ideal sensor", 1e-3);
  const std::string path = ::testing::TempDir() + "th_glr.yaml";
  SaveThreshold(th, path, "");
  const Threshold back = LoadThreshold(path, 2);
  EXPECT_EQ(back.identity.detector_hash, th.identity.detector_hash);
  EXPECT_EQ(back.identity.arm_hash, th.identity.arm_hash);
  EXPECT_NO_THROW(CheckThresholdIdentity(back, path, glr, arm));
  // A GLR threshold given to the second-order observer.
  try {
    CheckThresholdIdentity(back, path, second, arm);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'identity.detector.kind': value 'momentum_glr': expected 'second_order'"),
              std::string::npos)
        << e.what();
  }
  // The same detector with another gain, and another arm.
  ObserverConfig other = glr;
  other.glr.noise_std *= 2.0;
  EXPECT_THROW(CheckThresholdIdentity(back, path, other, arm), ConfigError);
  EXPECT_THROW(CheckThresholdIdentity(back, path, glr, LoadArmModel(root + "/config/arms/flexible_2link.yaml")),
               ConfigError);
  ArmModel heavier = arm;
  heavier.links[1].mass += 0.1;
  EXPECT_THROW(CheckThresholdIdentity(back, path, glr, heavier), ConfigError);
  // A file without identity says how to regenerate it.
  const std::string old = ::testing::TempDir() + "th_old.yaml";
  { std::ofstream(old) << "mode: widened\nr0: [0, 0]\nk4: [0, 0]\nk5: [1, 1]\nactive_after: 1\n"; }
  try {
    LoadThreshold(old, 2);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'identity': value '<missing>'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("regenerate the file with cdi-calibrate"), std::string::npos) << e.what();
  }
}

TEST(Threshold, CarriesAChainsParametersAndRejectsAnotherSize) {
  // A chain's π (12 per link) round-trips exactly; a size that is neither a
  // planar arm's (6 per link) nor a chain's is refused naming both.
  Threshold th = Simple(BandMode::kWidened);
  th.model_parameters = Eigen::VectorXd::LinSpaced(24, 0.1, 1.0 / 3.0);
  const std::string path = ::testing::TempDir() + "th_chain.yaml";
  SaveThreshold(th, path, "");
  EXPECT_EQ(LoadThreshold(path, 2).model_parameters, th.model_parameters);
  {
    std::ifstream f(path);
    const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("chain_parameters.h"), std::string::npos);
  }
  th.model_parameters = Eigen::VectorXd::Ones(18);
  SaveThreshold(th, path, "");
  try {
    LoadThreshold(path, 2);
    FAIL() << "expected a config error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'model_parameters': value '18 values': expected 12 (a planar arm's 6 "
                                         "per link) or 24 (a chain's 12 per link) for 2 joints"),
              std::string::npos)
        << e.what();
  }
}

TEST(Threshold, ForAnotherJointCountIsRefusedByItsIdentity) {
  // A 2-joint arm's threshold read for 3 joints: the identity's joint count
  // is named, not the first band whose length differs.
  const std::string path = ::testing::TempDir() + "th_joints.yaml";
  SaveThreshold(Simple(BandMode::kWidened), path, "");
  try {
    LoadThreshold(path, 3);
    FAIL() << "expected a config error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'identity.arm.joints': value '2': expected 3 (the --arm's joints): "
                                         "this threshold was calibrated for the rigid arm 'rigid_2link' with 2 joints"),
              std::string::npos)
        << e.what();
  }
}

TEST(Threshold, RejectsAModelWithoutMass) {
  Threshold th = Simple(BandMode::kWidened);
  th.model_parameters = Eigen::VectorXd::Ones(12);
  th.model_parameters[6] = 0.0;  // link 2's mass
  const std::string path = ::testing::TempDir() + "th_bad.yaml";
  SaveThreshold(th, path, "");
  try {
    LoadThreshold(path, 2);
    FAIL() << "expected a config error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("model_parameters"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("link 2"), std::string::npos) << e.what();
  }
}

TEST(CollisionDetector, AJointTestNamesTheMostDistalSignificantJoint) {
  // Bands ±1 standing for ±5.74 σ (a GLR limit of 33): no joint outside.
  // z = (4.6, 1.9): the alarm is joint 1's, link 1 even though joint 2 is
  // further out than nothing; z = (0.6, 3.4): joint 2's torque is
  // significant, link 2; z = (1, 1): nothing significant, link 1.
  const JointVector lo = JointVector::Constant(2, -1.0), hi = JointVector::Constant(2, 1.0);
  const double sigmas = std::sqrt(33.0);
  auto link_for = [&](double z1, double z2) {
    CollisionDetector d(2);
    JointVector r(2);
    r << z1 / sigmas, z2 / sigmas;
    EXPECT_TRUE(d.Update(0.0, r, lo, hi, true, sigmas));
    return d.detection().latch_link.value_or(-1);
  };
  EXPECT_EQ(link_for(4.6, 1.9), 0);
  EXPECT_EQ(link_for(-0.2, -1.9), 0);  // the paper job's flexible case A latch: link 1
  EXPECT_EQ(link_for(0.6, 3.4), 1);
  EXPECT_EQ(link_for(1.0, 1.0), 0);
  CollisionDetector quiet(2);
  EXPECT_FALSE(quiet.Update(0.0, JointVector::Zero(2), lo, hi, false, sigmas));  // no alarm, nothing outside
}

TEST(CollisionDetector, IsolatesMostDistalJointAndLatches) {
  CollisionDetector d(2);
  const JointVector lo = JointVector::Constant(2, -1.0), hi = JointVector::Constant(2, 1.0);
  JointVector r(2);
  r << 0.5, 0.2;
  EXPECT_FALSE(d.Update(0.0, r, lo, hi));
  EXPECT_FALSE(d.detection().contact);
  r << 1.5, 0.2;  // joint 1 only: link 1 (eq. 14)
  EXPECT_TRUE(d.Update(0.001, r, lo, hi));
  EXPECT_EQ(d.detection().collision_link, std::optional<int>(0));
  r << 1.5, 1.2;                             // both out: link 2 is the most distal
  EXPECT_FALSE(d.Update(0.002, r, lo, hi));  // already latched
  EXPECT_EQ(d.detection().contact_link, std::optional<int>(1));
  EXPECT_EQ(d.detection().collision_link, std::optional<int>(1));  // refined within the episode
  EXPECT_EQ(d.detection().latch_link, std::optional<int>(0));      // what eq. 14 said at the latch
  r << 0.0, 0.0;
  d.Update(0.003, r, lo, hi);
  r << 0.0, 1.5;  // a new contact after the episode closed does not refine
  d.Update(0.0035, r, lo, hi);
  EXPECT_EQ(d.detection().collision_link, std::optional<int>(1));
  r << 0.0, 0.0;
  d.Update(0.0036, r, lo, hi);
  EXPECT_FALSE(d.detection().contact);  // contact clears itself
  EXPECT_FALSE(d.detection().contact_link.has_value());
  EXPECT_TRUE(d.detection().collision);  // collision does not
  ASSERT_TRUE(d.detection().collision_time.has_value());
  EXPECT_DOUBLE_EQ(*d.detection().collision_time, 0.001);
  EXPECT_DOUBLE_EQ(d.detection().first_exit_time[1], 0.002);
  d.Reset();
  EXPECT_FALSE(d.detection().collision);
  EXPECT_FALSE(d.detection().collision_link || d.detection().latch_link || d.detection().collision_time);
}

TEST(CollisionDetector, HoldOffIgnoresTheBand) {
  CollisionDetector d(2);
  const JointVector lo = JointVector::Constant(2, -1.0), hi = JointVector::Constant(2, 1.0);
  const JointVector out = JointVector::Constant(2, 5.0);
  d.HoldOff(1.0);
  EXPECT_FALSE(d.Update(0.5, out, lo, hi));
  EXPECT_FALSE(d.detection().contact);
  EXPECT_TRUE(d.Update(1.0, out, lo, hi));
}

TEST(ForceEstimate, RecoversDistalForceFromJacobianTranspose) {
  ArmModel arm;
  LinkParameters l;
  l.length = 0.5;
  l.mass = 1;
  arm.links = {l, l};
  arm.links[1].length = 0.4;
  JointVector q(2);
  q << 0.3, 0.9;
  const Eigen::Vector2d f{0.7, -1.9};
  const JointVector r = PointJacobian(arm, q, 1, {0.4, 0.0}).transpose() * f;
  ChainDynamics dynamics(arm);
  EXPECT_LT((EstimateDistalForce(dynamics, q, 1, r).head<2>() - f).norm(), 1e-12);
  EXPECT_EQ(EstimateDistalForce(dynamics, q, 1, r).z(), 0.0);
  // Link 1: one equation (τ_1) for two unknowns: minimum-norm solution,
  // perpendicular to link 1, that reproduces τ_1.
  const JointVector r1 = PointJacobian(arm, q, 0, {0.5, 0.0}).transpose() * f;
  const Eigen::Vector2d f1 = EstimateDistalForce(dynamics, q, 0, r1).head<2>();
  EXPECT_NEAR((PointJacobian(arm, q, 0, {0.5, 0.0}).transpose() * f1 - r1).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace cdi::observer
