#include "cdi/model/trajectory.h"

#include <algorithm>
#include <cmath>

namespace cdi::model {

using common::ConfigNode;

void Trajectory::Evaluate(double t, JointVector* q, JointVector* qd, JointVector* qdd) const {
  const Eigen::Index n = q0.size();
  switch (kind) {
    case Kind::kConstantVelocity:
      *q = q0 + velocity * t;
      *qd = velocity;
      *qdd = JointVector::Zero(n);
      return;
    case Kind::kSinusoid: {
      q->resize(n);
      qd->resize(n);
      qdd->resize(n);
      for (Eigen::Index i = 0; i < n; ++i) {
        const double w = 2.0 * M_PI * frequency[i];
        (*q)[i] = q0[i] + amplitude[i] * std::sin(w * t);
        (*qd)[i] = amplitude[i] * w * std::cos(w * t);
        (*qdd)[i] = -amplitude[i] * w * w * std::sin(w * t);
      }
      return;
    }
    case Kind::kHold:
      *q = q0;
      *qd = JointVector::Zero(n);
      *qdd = JointVector::Zero(n);
      return;
    case Kind::kMinimumJerk: {
      const double period = 2.0 * (move_time + dwell);
      double tau = std::fmod(std::max(t, 0.0), period);
      const bool back = tau >= move_time + dwell;
      if (back) tau -= move_time + dwell;
      const JointVector& a = back ? q1 : q0;
      const JointVector& b = back ? q0 : q1;
      if (tau >= move_time) {  // dwelling at b
        *q = b;
        *qd = JointVector::Zero(n);
        *qdd = JointVector::Zero(n);
        return;
      }
      const double u = tau / move_time;
      const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
      const double ds = 30.0 * u * u * (1.0 + u * (-2.0 + u));
      const double dds = 60.0 * u * (1.0 + u * (-3.0 + 2.0 * u));
      *q = a + (b - a) * s;
      *qd = (b - a) * (ds / move_time);
      *qdd = (b - a) * (dds / (move_time * move_time));
      return;
    }
  }
}

double Trajectory::PeakSpeed() const {
  switch (kind) {
    case Kind::kConstantVelocity:
      return velocity.cwiseAbs().maxCoeff();
    case Kind::kSinusoid:
      return (2.0 * M_PI * amplitude.cwiseProduct(frequency)).cwiseAbs().maxCoeff();
    case Kind::kHold:
      return 0.0;
    case Kind::kMinimumJerk:
      return 1.875 * (q1 - q0).cwiseAbs().maxCoeff() / move_time;
  }
  return 0.0;
}

Trajectory ReadTrajectory(const ConfigNode& node, int num_joints) {
  Trajectory t;
  const std::string type = node.GetString("type", {"constant_velocity", "sinusoid", "hold", "min_jerk"});
  t.q0 = node.GetVector("q0", num_joints, -100.0, 100.0);
  if (type == "constant_velocity") {
    t.kind = Trajectory::Kind::kConstantVelocity;
    t.velocity = node.GetVector("velocity", num_joints, -50.0, 50.0);
  } else if (type == "sinusoid") {
    t.kind = Trajectory::Kind::kSinusoid;
    t.amplitude = node.GetVector("amplitude", num_joints, -10.0, 10.0);
    t.frequency = node.GetVector("frequency", num_joints, 0.0, 100.0);
  } else if (type == "min_jerk") {
    t.kind = Trajectory::Kind::kMinimumJerk;
    t.q1 = node.GetVector("q1", num_joints, -100.0, 100.0);
    t.move_time = node.GetDouble("move_time", 1e-2, 1e4);
    t.dwell = node.GetDouble("dwell", 0.0, 1e4);
  } else {
    t.kind = Trajectory::Kind::kHold;
  }
  node.Finish();
  return t;
}

}  // namespace cdi::model
