#pragma once
// Random spatial chains for tests: arbitrary joint frames and axes, bodies
// with welded parts and full inertia tensors, so that no special structure
// (planar, aligned axes, diagonal inertias) hides an error.
#include <Eigen/Geometry>
#include <random>
#include <string>

#include "cdi/model/serial_chain.h"

namespace cdi::test {

/// ‖a − b‖ / (1 + ‖b‖): an error relative to b's size, absolute near zero.
inline double RelativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / (1.0 + b.norm());
}

inline Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

inline Eigen::Vector3d RandomVector(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

// A box-like body: mass in [0.5, 3] kg, half-extents in [0.02, 0.2] m, the
// inertia of a solid box rotated arbitrarily (so it is physical).
inline model::MassProperties RandomBody(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> mass(0.5, 3.0), side(0.04, 0.4);
  model::MassProperties p;
  p.mass = mass(rng);
  p.com = RandomVector(rng, 0.15);
  const double a = side(rng), b = side(rng), c = side(rng);
  const Eigen::Vector3d moments = p.mass / 12.0 * Eigen::Vector3d(b * b + c * c, a * a + c * c, a * a + b * b);
  const Eigen::Matrix3d r = RandomRotation(rng);
  p.inertia_com = r * moments.asDiagonal() * r.transpose();
  p.inertia_com = 0.5 * (p.inertia_com + p.inertia_com.transpose()).eval();
  return p;
}

// n joints; every third axis exactly +z (Pinocchio's specialised joint),
// the others arbitrary; with `prismatic`, joint 1 (0-based) slides.
inline model::SerialChain RandomChain(std::mt19937_64& rng, int n, bool flexible, bool prismatic = false) {
  model::SerialChain chain;
  chain.name = "random" + std::to_string(n);
  chain.source = "test";
  chain.base.linear() = RandomRotation(rng);
  chain.base.translation() = RandomVector(rng, 0.2);
  chain.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  chain.flexible = flexible;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    model::ChainJoint j;
    j.name = "j" + std::to_string(i);
    j.link = "l" + std::to_string(i);
    j.kind = prismatic && i == 1 ? model::JointKind::kPrismatic : model::JointKind::kRevolute;
    j.origin.linear() = RandomRotation(rng);
    j.origin.translation() = RandomVector(rng, 0.3);
    j.axis = i % 3 == 0 ? Eigen::Vector3d::UnitZ() : RandomVector(rng, 1.0).normalized();
    j.viscous_friction = 0.1 * u(rng);
    j.coulomb_friction = 0.2 * u(rng);
    model::BodyPart own;
    own.name = j.link;
    own.inertia = RandomBody(rng);
    j.bodies.push_back(own);
    if (i % 2 == 1) {  // a welded part, as a URDF fixed joint gives
      model::BodyPart welded;
      welded.name = j.link + "_welded";
      welded.pose.linear() = RandomRotation(rng);
      welded.pose.translation() = RandomVector(rng, 0.2);
      welded.inertia = RandomBody(rng);
      j.bodies.push_back(welded);
    }
    chain.joints.push_back(j);
    if (flexible) {
      model::JointFlexibility f;
      f.rotor_inertia = 0.05 + 0.2 * u(rng);
      f.stiffness = 2000.0 + 8000.0 * u(rng);
      f.damping = 0.5 + 2.0 * u(rng);
      f.motor_viscous_friction = 0.1 * u(rng);
      f.motor_coulomb_friction = 0.1 * u(rng);
      chain.flexibility.push_back(f);
    }
  }
  chain.tool.translation() = RandomVector(rng, 0.1);
  return chain;
}

}  // namespace cdi::test
