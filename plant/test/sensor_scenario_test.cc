#include <gtest/gtest.h>

#include "cdi/plant/scenario.h"
#include "cdi/plant/sensor_model.h"
#include "test_arms.h"

namespace cdi::plant {

using common::ConfigError;
using model::ArmModel;
using model::JointVector;
namespace {

TEST(Scenario, PaperCasesLoad) {
  const ArmModel arm = test::RigidArm();
  const Scenario a = LoadScenario(test::SourcePath("config/scenarios/paper_case_a.yaml"), arm);
  ASSERT_EQ(a.forces.size(), 1u);
  EXPECT_EQ(a.forces[0].link, 0);
  EXPECT_DOUBLE_EQ(a.forces[0].onset, 6.0);
  EXPECT_DOUBLE_EQ(a.forces[0].vector.norm(), 2.0);
  const Scenario b = LoadScenario(test::SourcePath("config/scenarios/paper_case_b.yaml"), arm);
  EXPECT_EQ(b.forces[0].link, 1);
}

TEST(Scenario, Profiles) {
  ForceSpec f;
  f.onset = 1.0;
  f.profile = ForceProfile::kStep;
  EXPECT_EQ(f.Magnitude(0.999), 0.0);
  EXPECT_EQ(f.Magnitude(1.0), 1.0);
  f.profile = ForceProfile::kRamp;
  f.rise_time = 0.5;
  EXPECT_DOUBLE_EQ(f.Magnitude(1.25), 0.5);
  EXPECT_DOUBLE_EQ(f.Magnitude(3.0), 1.0);
  f.profile = ForceProfile::kPulse;
  f.duration = 0.2;
  EXPECT_EQ(f.Magnitude(1.1), 1.0);
  EXPECT_EQ(f.Magnitude(1.21), 0.0);
  f.profile = ForceProfile::kHalfSine;
  EXPECT_NEAR(f.Magnitude(1.1), 1.0, 1e-12);
  EXPECT_EQ(f.Magnitude(1.3), 0.0);
}

TEST(Scenario, LinkOutOfRangeIsAConfigError) {
  const std::string path = ::testing::TempDir() + "bad_link.yaml";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(
      "name: x\nduration: 1\ntrajectory: {type: hold, q0: [0, 0]}\n"
      "forces:\n  - {link: 3, point: [0, 0], frame: body, vector: [0, 1], profile: step, onset: 0}\n",
      f);
  std::fclose(f);
  try {
    LoadScenario(path, test::RigidArm());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("forces[0].link"), std::string::npos) << e.what();
  }
}

TEST(SensorModel, IdealIsExactAndNoiseIsSeeded) {
  JointVector q(2), qd(2), mq, mqd;
  q << 0.1234567, -2.5;
  qd << 2.0, 2.0;
  Encoder ideal(LoadSensorProfile(test::SourcePath("config/sensors/ideal.yaml")), 2, 1e-3, 1);
  ideal.Measure(q, qd, &mq, &mqd);
  EXPECT_EQ(mq, q);
  EXPECT_EQ(mqd, qd);

  const SensorProfile real = LoadSensorProfile(test::SourcePath("config/sensors/realistic.yaml"));
  Encoder a(real, 2, 1e-3, 99), b(real, 2, 1e-3, 99), c(real, 2, 1e-3, 100);
  JointVector aq, aqd, bq, bqd, cq, cqd;
  double max_err = 0.0;
  bool differs = false;
  for (int k = 0; k < 1000; ++k) {
    const JointVector qk = q + qd * (k * 1e-3);
    a.Measure(qk, qd, &aq, &aqd);
    b.Measure(qk, qd, &bq, &bqd);
    c.Measure(qk, qd, &cq, &cqd);
    EXPECT_EQ(aq, bq);
    EXPECT_EQ(aqd, bqd);
    differs = differs || aq != cq;
    max_err = std::max(max_err, (aq - qk).cwiseAbs().maxCoeff());
  }
  EXPECT_TRUE(differs);
  // Quantum 2π/2^18 ≈ 24 µrad (half of it as rounding error) plus 5 µrad σ noise: < 40 µrad.
  EXPECT_LT(max_err, 40e-6);
  EXPECT_GT(max_err, 1e-6);
}

}  // namespace
}  // namespace cdi::plant
