#include "cdi/model/trajectory.h"

#include <gtest/gtest.h>

namespace cdi {
namespace {

TEST(Trajectory, ConstantVelocityAndSinusoidAreConsistentDerivatives) {
  const ConfigNode n = ConfigNode::FromString(
      "type: sinusoid\nq0: [0.1, -0.2]\namplitude: [0.5, 0.3]\nfrequency: [0.5, 1.0]", "inline");
  const Trajectory t = ReadTrajectory(n, 2);
  JointVector q, qd, qdd, qp, qdp, qddp, qm, qdm, qddm;
  const double h = 1e-6, at = 0.37;
  t.Evaluate(at, &q, &qd, &qdd);
  t.Evaluate(at + h, &qp, &qdp, &qddp);
  t.Evaluate(at - h, &qm, &qdm, &qddm);
  EXPECT_LT(((qp - qm) / (2 * h) - qd).norm(), 1e-8);
  EXPECT_LT(((qdp - qdm) / (2 * h) - qdd).norm(), 1e-7);
  EXPECT_NEAR(t.PeakSpeed(), 2 * M_PI * 0.3, 1e-12);

  const Trajectory c = ReadTrajectory(
      ConfigNode::FromString("type: constant_velocity\nq0: [0, 1]\nvelocity: [2, 2]", "inline"), 2);
  c.Evaluate(6.0, &q, &qd, &qdd);
  EXPECT_DOUBLE_EQ(q[0], 12.0);
  EXPECT_DOUBLE_EQ(q[1], 13.0);
  EXPECT_DOUBLE_EQ(qdd.norm(), 0.0);
}

}  // namespace
}  // namespace cdi
