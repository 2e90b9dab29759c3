#include "cdi/model/trajectory.h"

#include <cmath>

namespace cdi {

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
  }
  return 0.0;
}

Trajectory ReadTrajectory(const ConfigNode& node, int num_joints) {
  Trajectory t;
  const std::string type = node.GetString("type", {"constant_velocity", "sinusoid", "hold"});
  t.q0 = node.GetVector("q0", num_joints, -100.0, 100.0);
  if (type == "constant_velocity") {
    t.kind = Trajectory::Kind::kConstantVelocity;
    t.velocity = node.GetVector("velocity", num_joints, -50.0, 50.0);
  } else if (type == "sinusoid") {
    t.kind = Trajectory::Kind::kSinusoid;
    t.amplitude = node.GetVector("amplitude", num_joints, -10.0, 10.0);
    t.frequency = node.GetVector("frequency", num_joints, 0.0, 100.0);
  } else {
    t.kind = Trajectory::Kind::kHold;
  }
  node.Finish();
  return t;
}

}  // namespace cdi
