#include "cdi/model/chain_parameters.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cdi::model {
namespace {

constexpr int kP = kChainParametersPerLink;

// (|c|² 1 − c cᵀ): m times it moves an inertia from the COM to the origin.
Eigen::Matrix3d Shift(const Eigen::Vector3d& c) {
  return c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose();
}

// The inertia about the origin in Pinocchio's order (xx, xy, yy, xz, yz, zz).
Eigen::Matrix3d InertiaAt(const Eigen::VectorXd& p, Eigen::Index b) {
  Eigen::Matrix3d i;
  i << p[b + 4], p[b + 5], p[b + 7],  //
      p[b + 5], p[b + 6], p[b + 8],   //
      p[b + 7], p[b + 8], p[b + 9];
  return i;
}

std::string LinkName(const SerialChain& chain, int i) {
  const ChainJoint& j = chain.joints[static_cast<std::size_t>(i)];
  return "link " + std::to_string(i + 1) + " '" + j.link + "' (joint '" + j.name + "')";
}

}  // namespace

Eigen::VectorXd ChainParameters(const SerialChain& chain) {
  Eigen::VectorXd p(kP * chain.num_joints());
  for (int i = 0; i < chain.num_joints(); ++i) {
    const ChainJoint& j = chain.joints[static_cast<std::size_t>(i)];
    const MassProperties mp = LinkMassProperties(j);
    const Eigen::Vector3d h = mp.mass * mp.com;
    const Eigen::Matrix3d io = mp.inertia_com + mp.mass * Shift(mp.com);
    p.segment<kP>(kP * i) << mp.mass, h.x(), h.y(), h.z(), io(0, 0), io(0, 1), io(1, 1), io(0, 2), io(1, 2), io(2, 2),
        j.viscous_friction, j.coulomb_friction;
  }
  return p;
}

std::string ChainParameterProblem(const SerialChain& chain, const Eigen::VectorXd& p) {
  const Eigen::Index expected = static_cast<Eigen::Index>(kP) * chain.num_joints();
  if (p.size() != expected) {
    return std::to_string(p.size()) + " parameters for the " + std::to_string(chain.num_joints()) + "-joint chain '" +
           chain.name + "': expected " + std::to_string(expected) + " (" + std::to_string(kP) + " per link)";
  }
  for (int i = 0; i < chain.num_joints(); ++i) {
    const Eigen::Index b = kP * i;
    std::ostringstream what;
    what.precision(6);
    if (!p.segment<kP>(b).allFinite()) {
      what << "a parameter is not finite";
    } else if (!(p[b] > 0.0)) {
      what << "mass " << p[b] << " kg: expected > 0";
    } else if (p[b + 10] < 0.0 || p[b + 11] < 0.0) {
      what << "friction f_v = " << p[b + 10] << " N·m·s/rad, f_c = " << p[b + 11] << " N·m: expected ≥ 0";
    } else {
      const double m = p[b];
      const Eigen::Vector3d c = p.segment<3>(b + 1) / m;
      const Eigen::Matrix3d ic = InertiaAt(p, b) - m * Shift(c);
      const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(ic).eigenvalues();
      const double tol = 1e-12 * (1.0 + ev.cwiseAbs().maxCoeff());  // as ValidateSerialChain
      if (!(ev[0] > 0.0)) {
        what << "inertia about the COM not positive definite (principal moments " << ev[0] << ", " << ev[1] << ", "
             << ev[2] << " kg·m²; COM " << c.transpose() << " m)";
      } else if (ev[0] + ev[1] < ev[2] - tol) {
        what << "principal moments " << ev[0] << ", " << ev[1] << ", " << ev[2]
             << " kg·m² violate the triangle inequality (" << ev[0] << " + " << ev[1] << " < " << ev[2]
             << "): no mass distribution has them";
      }
    }
    if (!what.str().empty()) return LinkName(chain, i) + ": " + what.str();
  }
  return "";
}

SerialChain WithChainParameters(const SerialChain& chain, const Eigen::VectorXd& p) {
  const std::string problem = ChainParameterProblem(chain, p);
  if (!problem.empty()) {
    throw std::invalid_argument("WithChainParameters: chain '" + chain.name + "': " + problem);
  }
  SerialChain out = chain;
  for (int i = 0; i < chain.num_joints(); ++i) {
    const Eigen::Index b = kP * i;
    ChainJoint& j = out.joints[static_cast<std::size_t>(i)];
    BodyPart body;
    body.name = j.link;
    body.inertia.mass = p[b];
    body.inertia.com = p.segment<3>(b + 1) / p[b];
    const Eigen::Matrix3d ic = InertiaAt(p, b) - p[b] * Shift(body.inertia.com);
    body.inertia.inertia_com = 0.5 * (ic + ic.transpose());
    j.bodies = {body};
    j.viscous_friction = p[b + 10];
    j.coulomb_friction = p[b + 11];
  }
  return out;
}

Eigen::VectorXd ChainParameterScales(const SerialChain& chain) {
  Eigen::VectorXd s = ChainParameters(chain).cwiseAbs();
  for (int i = 0; i < chain.num_joints(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const MassProperties mp = LinkMassProperties(chain.joints[k]);
    const double next = k + 1 < chain.joints.size() ? chain.joints[k + 1].origin.translation().norm() : 0.0;
    const double m = std::max(mp.mass, 1e-3), len = std::max({mp.com.norm(), next, 0.05});
    const Eigen::Index b = kP * i;
    for (int e = 0; e < kP; ++e) {
      const double floor = e == 0 ? m : e < 4 ? m * len : e < 10 ? m * len * len : 1e-2;
      s[b + e] = std::max(s[b + e], 0.1 * floor);
    }
  }
  return s;
}

Eigen::MatrixXd ChainRegressor(const ChainModel& model, ChainData& data, const JointVector& q, const JointVector& qd,
                               const JointVector& qdd) {
  const int n = model.num_joints();
  const Eigen::MatrixXd inertial = JointTorqueRegressor(model, data, q, qd, qdd);
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(n, kP * n);
  const double vs = model.chain().coulomb_smoothing_velocity;
  for (int i = 0; i < n; ++i) {
    y.middleCols(kP * i, kInertialParametersPerLink) =
        inertial.middleCols(kInertialParametersPerLink * i, kInertialParametersPerLink);
    y(i, kP * i + 10) = qd[i];
    y(i, kP * i + 11) = std::tanh(qd[i] / vs);
  }
  return y;
}

}  // namespace cdi::model
