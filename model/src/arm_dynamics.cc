#include "cdi/model/arm_dynamics.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>

namespace cdi::model {
namespace {

// ẑ × v for a planar vector v.
Eigen::Vector2d CrossZ(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }

Eigen::Vector2d Direction(double angle) { return {std::cos(angle), std::sin(angle)}; }

// World position of joint j's axis (j = 0 is the base).
Eigen::Vector2d JointPosition(const ArmModel& model, const JointVector& q, int j) {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double phi = 0.0;
  for (int k = 0; k < j; ++k) {
    phi += q[k];
    p += model.links[static_cast<std::size_t>(k)].length * Direction(phi);
  }
  return p;
}

// World velocity of joint j's axis.
Eigen::Vector2d JointVelocity(const ArmModel& model, const JointVector& q, const JointVector& qd, int j) {
  if (j == 0) return Eigen::Vector2d::Zero();
  const Eigen::Vector2d end{model.links[static_cast<std::size_t>(j - 1)].length, 0.0};
  return PointJacobian(model, q, j - 1, end) * qd;
}

double SmoothCoulomb(double coulomb, double velocity, double smoothing) {
  return coulomb * std::tanh(velocity / smoothing);
}

}  // namespace

double LinkAngle(const JointVector& q, int link) {
  double phi = 0.0;
  for (int k = 0; k <= link; ++k) phi += q[k];
  return phi;
}

Eigen::Vector2d PointPosition(const ArmModel& model, const JointVector& q, int link,
                              const Eigen::Vector2d& point_in_link) {
  const double phi = LinkAngle(q, link);
  const Eigen::Rotation2Dd rot(phi);
  return JointPosition(model, q, link) + rot * point_in_link;
}

PlanarJacobian PointJacobian(const ArmModel& model, const JointVector& q, int link,
                             const Eigen::Vector2d& point_in_link) {
  const int n = model.num_joints();
  PlanarJacobian jac = PlanarJacobian::Zero(2, n);
  const Eigen::Vector2d x = PointPosition(model, q, link, point_in_link);
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double phi = 0.0;
  for (int j = 0; j <= link; ++j) {
    jac.col(j) = CrossZ(x - p);
    phi += q[j];
    p += model.links[static_cast<std::size_t>(j)].length * Direction(phi);
  }
  return jac;
}

PlanarJacobian PointJacobianDot(const ArmModel& model, const JointVector& q, const JointVector& qd, int link,
                                const Eigen::Vector2d& point_in_link) {
  const int n = model.num_joints();
  PlanarJacobian jac_dot = PlanarJacobian::Zero(2, n);
  const Eigen::Vector2d xd = PointJacobian(model, q, link, point_in_link) * qd;
  for (int j = 0; j <= link; ++j) {
    jac_dot.col(j) = CrossZ(xd - JointVelocity(model, q, qd, j));
  }
  return jac_dot;
}

JointMatrix MassMatrix(const ArmModel& model, const JointVector& q) {
  const int n = model.num_joints();
  JointMatrix m = JointMatrix::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    const LinkParameters& link = model.links[static_cast<std::size_t>(i)];
    const PlanarJacobian jc = PointJacobian(model, q, i, link.com);
    m.noalias() += link.mass * jc.transpose() * jc;
    // Angular Jacobian of link i is [1 … 1 0 … 0] (ones up to i).
    m.topLeftCorner(i + 1, i + 1).array() += link.inertia_com;
  }
  return m;
}

JointMatrix CoriolisMatrix(const ArmModel& model, const JointVector& q, const JointVector& qd) {
  const int n = model.num_joints();
  JointMatrix c = JointMatrix::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    const LinkParameters& link = model.links[static_cast<std::size_t>(i)];
    const PlanarJacobian jc = PointJacobian(model, q, i, link.com);
    const PlanarJacobian jcd = PointJacobianDot(model, q, qd, i, link.com);
    c.noalias() += link.mass * jc.transpose() * jcd;
  }
  return c;
}

JointMatrix MassMatrixDot(const ArmModel& model, const JointVector& q, const JointVector& qd) {
  const JointMatrix c = CoriolisMatrix(model, q, qd);
  return c + c.transpose();
}

JointVector CoriolisTransposeTimesVelocity(const ArmModel& model, const JointVector& q, const JointVector& qd) {
  const int n = model.num_joints();
  JointVector out = JointVector::Zero(n);
  for (int i = 0; i < n; ++i) {
    const LinkParameters& link = model.links[static_cast<std::size_t>(i)];
    const PlanarJacobian jc = PointJacobian(model, q, i, link.com);
    const PlanarJacobian jcd = PointJacobianDot(model, q, qd, i, link.com);
    const Eigen::Vector2d v = jc * qd;
    out.noalias() += link.mass * jcd.transpose() * v;
  }
  return out;
}

JointVector GravityTorque(const ArmModel& model, const JointVector& q) {
  const int n = model.num_joints();
  JointVector g = JointVector::Zero(n);
  for (int i = 0; i < n; ++i) {
    const LinkParameters& link = model.links[static_cast<std::size_t>(i)];
    g.noalias() -= link.mass * PointJacobian(model, q, i, link.com).transpose() * model.gravity;
  }
  return g;
}

JointVector JointFrictionTorque(const ArmModel& model, const JointVector& qd) {
  const int n = model.num_joints();
  JointVector f(n);
  for (int i = 0; i < n; ++i) {
    const LinkParameters& link = model.links[static_cast<std::size_t>(i)];
    f[i] =
        link.viscous_friction * qd[i] + SmoothCoulomb(link.coulomb_friction, qd[i], model.coulomb_smoothing_velocity);
  }
  return f;
}

JointVector MotorFrictionTorque(const ArmModel& model, const JointVector& thetad) {
  const int n = model.num_joints();
  JointVector f = JointVector::Zero(n);
  if (!model.flexible) return f;
  for (int i = 0; i < n; ++i) {
    const JointFlexibility& fl = model.flexibility[static_cast<std::size_t>(i)];
    f[i] = fl.motor_viscous_friction * thetad[i] +
           SmoothCoulomb(fl.motor_coulomb_friction, thetad[i], model.coulomb_smoothing_velocity);
  }
  return f;
}

JointVector ElasticTorque(const ArmModel& model, const JointVector& q, const JointVector& theta) {
  const int n = model.num_joints();
  JointVector t = JointVector::Zero(n);
  if (!model.flexible) return t;
  for (int i = 0; i < n; ++i) {
    t[i] = model.flexibility[static_cast<std::size_t>(i)].stiffness * (theta[i] - q[i]);
  }
  return t;
}

JointVector TransmissionTorque(const ArmModel& model, const JointVector& q, const JointVector& qd,
                               const JointVector& theta, const JointVector& thetad) {
  JointVector t = ElasticTorque(model, q, theta);
  if (!model.flexible) return t;
  for (int i = 0; i < model.num_joints(); ++i) {
    t[i] += model.flexibility[static_cast<std::size_t>(i)].damping * (thetad[i] - qd[i]);
  }
  return t;
}

JointVector ForwardDynamics(const ArmModel& model, const JointVector& q, const JointVector& qd, const JointVector& tau,
                            const JointVector& tau_ext) {
  const JointMatrix m = MassMatrix(model, q);
  const JointVector rhs =
      tau + tau_ext - CoriolisMatrix(model, q, qd) * qd - GravityTorque(model, q) - JointFrictionTorque(model, qd);
  return m.llt().solve(rhs);
}

void FlexibleForwardDynamics(const ArmModel& model, const JointVector& q, const JointVector& qd,
                             const JointVector& theta, const JointVector& thetad, const JointVector& tau,
                             const JointVector& tau_ext, JointVector* qdd, JointVector* thetadd) {
  const JointVector transmission = TransmissionTorque(model, q, qd, theta, thetad);
  *qdd = ForwardDynamics(model, q, qd, transmission, tau_ext);
  const JointVector motor_rhs = tau - transmission - MotorFrictionTorque(model, thetad);
  thetadd->resize(model.num_joints());
  for (int i = 0; i < model.num_joints(); ++i) {
    (*thetadd)[i] = motor_rhs[i] / model.flexibility[static_cast<std::size_t>(i)].rotor_inertia;
  }
}

double LinkKineticEnergy(const ArmModel& model, const JointVector& q, const JointVector& qd) {
  return 0.5 * qd.dot(MassMatrix(model, q) * qd);
}

double GravityPotentialEnergy(const ArmModel& model, const JointVector& q) {
  double v = 0.0;
  for (int i = 0; i < model.num_joints(); ++i) {
    const LinkParameters& link = model.links[static_cast<std::size_t>(i)];
    v -= link.mass * model.gravity.dot(PointPosition(model, q, i, link.com));
  }
  return v;
}

double TotalEnergy(const ArmModel& model, const JointVector& q, const JointVector& qd, const JointVector& theta,
                   const JointVector& thetad) {
  double e = LinkKineticEnergy(model, q, qd) + GravityPotentialEnergy(model, q);
  if (model.flexible) {
    for (int i = 0; i < model.num_joints(); ++i) {
      const JointFlexibility& fl = model.flexibility[static_cast<std::size_t>(i)];
      const double dq = theta[i] - q[i];
      e += 0.5 * fl.rotor_inertia * thetad[i] * thetad[i] + 0.5 * fl.stiffness * dq * dq;
    }
  }
  return e;
}

}  // namespace cdi::model
