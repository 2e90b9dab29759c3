#include "cdi/model/serial_chain.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

#include "cdi/model/types.h"

namespace cdi::model {

MassProperties LinkMassProperties(const ChainJoint& joint) {
  MassProperties total;
  for (const BodyPart& part : joint.bodies) total.mass += part.inertia.mass;
  if (total.mass <= 0.0) return total;
  for (const BodyPart& part : joint.bodies) {
    total.com += part.inertia.mass * (part.pose * part.inertia.com);
  }
  total.com /= total.mass;
  for (const BodyPart& part : joint.bodies) {
    const Eigen::Matrix3d r = part.pose.linear();
    const Eigen::Vector3d d = part.pose * part.inertia.com - total.com;
    // Parallel axis: I + m (|d|² 1 − d dᵀ), after rotating into the link frame.
    total.inertia_com += r * part.inertia.inertia_com * r.transpose() +
                         part.inertia.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return total;
}

SerialChain ToSerialChain(const ArmModel& arm) {
  if (arm.links.empty()) throw std::invalid_argument("ToSerialChain: arm '" + arm.name + "' has no links");
  SerialChain chain;
  chain.name = arm.name;
  chain.source = "planar arm '" + arm.name + "'";
  chain.gravity = Eigen::Vector3d(arm.gravity.x(), arm.gravity.y(), 0.0);
  chain.coulomb_smoothing_velocity = arm.coulomb_smoothing_velocity;
  chain.flexible = arm.flexible;
  chain.flexibility = arm.flexibility;
  double parent_length = 0.0;
  for (std::size_t i = 0; i < arm.links.size(); ++i) {
    const LinkParameters& p = arm.links[i];
    ChainJoint joint;
    joint.name = "joint" + std::to_string(i + 1);
    joint.link = "link" + std::to_string(i + 1);
    joint.kind = JointKind::kRevolute;
    joint.origin = Eigen::Isometry3d::Identity();
    joint.origin.translation() = Eigen::Vector3d(parent_length, 0.0, 0.0);
    joint.axis = Eigen::Vector3d::UnitZ();
    joint.viscous_friction = p.viscous_friction;
    joint.coulomb_friction = p.coulomb_friction;
    BodyPart body;
    body.name = joint.link;
    body.inertia.mass = p.mass;
    body.inertia.com = Eigen::Vector3d(p.com.x(), p.com.y(), 0.0);
    body.inertia.inertia_com = Eigen::Vector3d(0.5 * p.inertia_com, 0.5 * p.inertia_com, p.inertia_com).asDiagonal();
    joint.bodies.push_back(body);
    chain.joints.push_back(joint);
    parent_length = p.length;
  }
  chain.tool = Eigen::Isometry3d::Identity();
  chain.tool.translation() = Eigen::Vector3d(arm.links.back().length, 0.0, 0.0);
  return chain;
}

namespace {
[[noreturn]] void Invalid(const SerialChain& chain, const std::string& where, const std::string& what) {
  throw std::invalid_argument("robot '" + chain.name + "' (" + chain.source + "): " + where + ": " + what);
}

bool IsRotation(const Eigen::Matrix3d& r) {
  return (r * r.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-9 && r.determinant() > 0.0;
}
}  // namespace

void ValidateSerialChain(const SerialChain& chain) {
  const int n = chain.num_joints();
  if (n < 1 || n > kMaxJoints) {
    Invalid(chain, "joints", std::to_string(n) + " moving joints; expected 1 to " + std::to_string(kMaxJoints));
  }
  if (!chain.gravity.allFinite()) Invalid(chain, "gravity", "not finite");
  if (!(chain.coulomb_smoothing_velocity > 0.0)) Invalid(chain, "coulomb_smoothing_velocity", "expected > 0");
  if (!IsRotation(chain.base.linear())) Invalid(chain, "base", "not a rotation");
  if (chain.flexible && static_cast<int>(chain.flexibility.size()) != n) {
    Invalid(chain, "flexibility",
            std::to_string(chain.flexibility.size()) + " entries; expected one per joint (" + std::to_string(n) + ")");
  }
  for (const ChainJoint& j : chain.joints) {
    const std::string where = "joint '" + j.name + "'";
    if (!IsRotation(j.origin.linear()) || !j.origin.translation().allFinite()) {
      Invalid(chain, where, "origin is not a rigid transform");
    }
    if (!(std::abs(j.axis.norm() - 1.0) < 1e-9)) Invalid(chain, where, "axis is not a unit vector");
    if (!(j.lower <= j.upper)) Invalid(chain, where, "lower limit above upper limit");
    if (!(j.velocity_limit >= 0.0) || !(j.effort_limit >= 0.0))
      Invalid(chain, where, "negative velocity or effort limit");
    if (!(j.viscous_friction >= 0.0) || !(j.coulomb_friction >= 0.0)) Invalid(chain, where, "negative friction");
    if (j.bodies.empty()) Invalid(chain, where, "carries no body");
    for (const BodyPart& b : j.bodies) {
      const std::string body = where + ", body '" + b.name + "'";
      if (!(b.inertia.mass >= 0.0) || !std::isfinite(b.inertia.mass)) Invalid(chain, body, "mass must be ≥ 0");
      const Eigen::Matrix3d& inertia = b.inertia.inertia_com;
      if ((inertia - inertia.transpose()).norm() > 1e-12 * (1.0 + inertia.norm())) {
        Invalid(chain, body, "inertia is not symmetric");
      }
      const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia).eigenvalues();
      const double tol = 1e-12 * (1.0 + ev.cwiseAbs().maxCoeff());
      if (ev.minCoeff() < -tol) Invalid(chain, body, "inertia is not positive semi-definite");
      if (ev[0] + ev[1] < ev[2] - tol) Invalid(chain, body, "principal moments violate the triangle inequality");
    }
    if (!(LinkMassProperties(j).mass > 0.0)) Invalid(chain, where, "its link has no mass");
    for (const CollisionSphere& s : j.collision) {
      if (!(s.radius > 0.0) || !s.center.allFinite()) Invalid(chain, where, "collision sphere needs a radius > 0");
    }
  }
  if (chain.flexible) {
    for (std::size_t i = 0; i < chain.flexibility.size(); ++i) {
      const JointFlexibility& f = chain.flexibility[i];
      if (!(f.rotor_inertia > 0.0) || !(f.stiffness > 0.0) || !(f.damping >= 0.0)) {
        Invalid(chain, "joint '" + chain.joints[i].name + "' flexibility",
                "expected rotor_inertia > 0, stiffness > 0, damping ≥ 0");
      }
    }
  }
}

}  // namespace cdi::model
