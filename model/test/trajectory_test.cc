#include "cdi/model/trajectory.h"

#include <gtest/gtest.h>

namespace cdi::model {

using common::ConfigNode;
namespace {

TEST(Trajectory, ConstantVelocityAndSinusoidAreConsistentDerivatives) {
  const ConfigNode n =
      ConfigNode::FromString("type: sinusoid\nq0: [0.1, -0.2]\namplitude: [0.5, 0.3]\nfrequency: [0.5, 1.0]", "inline");
  const Trajectory t = ReadTrajectory(n, 2);
  JointVector q, qd, qdd, qp, qdp, qddp, qm, qdm, qddm;
  const double h = 1e-6, at = 0.37;
  t.Evaluate(at, &q, &qd, &qdd);
  t.Evaluate(at + h, &qp, &qdp, &qddp);
  t.Evaluate(at - h, &qm, &qdm, &qddm);
  EXPECT_LT(((qp - qm) / (2 * h) - qd).norm(), 1e-8);
  EXPECT_LT(((qdp - qdm) / (2 * h) - qdd).norm(), 1e-7);
  EXPECT_NEAR(t.PeakSpeed(), 2 * M_PI * 0.3, 1e-12);

  const Trajectory c =
      ReadTrajectory(ConfigNode::FromString("type: constant_velocity\nq0: [0, 1]\nvelocity: [2, 2]", "inline"), 2);
  c.Evaluate(6.0, &q, &qd, &qdd);
  EXPECT_DOUBLE_EQ(q[0], 12.0);
  EXPECT_DOUBLE_EQ(q[1], 13.0);
  EXPECT_DOUBLE_EQ(qdd.norm(), 0.0);
}

TEST(Trajectory, MinimumJerkHitsEndPointsAtRestWithConsistentDerivatives) {
  const Trajectory t = ReadTrajectory(
      ConfigNode::FromString("type: min_jerk\nq0: [0, 1]\nq1: [1, -1]\nmove_time: 0.8\ndwell: 0.2", "inline"), 2);
  JointVector q, qd, qdd, qp, qdp, qddp, qm, qdm, qddm;
  // End points at rest, at the ends of the move, after the dwell, and after one period (2 s).
  for (double at : {0.0, 0.8, 1.0, 2.0}) {
    t.Evaluate(at, &q, &qd, &qdd);
    const JointVector& expect = (at == 0.8 || at == 1.0) ? t.q1 : t.q0;
    EXPECT_LT((q - expect).norm(), 1e-12) << at;
    EXPECT_LT(qd.norm(), 1e-12) << at;
    EXPECT_LT(qdd.norm(), 1e-9) << at;
  }
  // Mid-move: half-way, at the peak speed 1.875 |Δq| / T; on the way back too.
  t.Evaluate(0.4, &q, &qd, &qdd);
  EXPECT_LT((q - (t.q0 + t.q1) / 2).norm(), 1e-12);
  EXPECT_NEAR(qd[1], -2.0 * 1.875 / 0.8, 1e-12);
  EXPECT_NEAR(t.PeakSpeed(), 2.0 * 1.875 / 0.8, 1e-12);
  t.Evaluate(1.4, &q, &qd, &qdd);
  EXPECT_NEAR(qd[1], 2.0 * 1.875 / 0.8, 1e-12);
  // Derivatives by central differences, inside a move and on the way back.
  const double h = 1e-6;
  for (double at : {0.13, 0.57, 1.31}) {
    t.Evaluate(at, &q, &qd, &qdd);
    t.Evaluate(at + h, &qp, &qdp, &qddp);
    t.Evaluate(at - h, &qm, &qdm, &qddm);
    EXPECT_LT(((qp - qm) / (2 * h) - qd).norm(), 1e-7) << at;
    EXPECT_LT(((qdp - qdm) / (2 * h) - qdd).norm(), 1e-6) << at;
  }
}

}  // namespace
}  // namespace cdi::model
