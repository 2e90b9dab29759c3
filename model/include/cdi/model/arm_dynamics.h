#pragma once
/// @file
/// Rigid-body dynamics of the planar arm, paper eq. (1):
///   M(q) q̈ + C(q,q̇) q̇ + g(q) + τ_f = τ + τ_e,   τ_e = Jᵀ(q) F
/// and the flexible-joint (Spong) model, eqs. (5)–(6):
///   M(q) q̈ + C q̇ + g + τ_f,q = K(θ − q) + D(θ̇ − q̇) + τ_e
///   B θ̈ + K(θ − q) + D(θ̇ − q̇) + τ_f,θ = τ
///
/// All functions are free, allocation-free and take the immutable ArmModel.
/// Link indices are 0-based here (messages and configs are 1-based).

#include <Eigen/Core>

#include "cdi/model/arm_model.h"
#include "cdi/model/types.h"

namespace cdi {

/// World position [m] of a point given in link `link`'s frame.
Eigen::Vector2d PointPosition(const ArmModel& model, const JointVector& q, int link,
                              const Eigen::Vector2d& point_in_link);

/// Rotation angle of link `link`'s frame in the world: Σ_{j≤link} q_j [rad].
double LinkAngle(const JointVector& q, int link);

/// Planar linear Jacobian of a point on link `link` (2 × n); columns j > link
/// are zero (the basis of isolation, paper eq. 13).
PlanarJacobian PointJacobian(const ArmModel& model, const JointVector& q, int link,
                             const Eigen::Vector2d& point_in_link);

/// Time derivative of PointJacobian along q̇.
PlanarJacobian PointJacobianDot(const ArmModel& model, const JointVector& q,
                                const JointVector& qd, int link,
                                const Eigen::Vector2d& point_in_link);

/// M(q) [kg·m²], symmetric positive definite.
JointMatrix MassMatrix(const ArmModel& model, const JointVector& q);

/// A Coriolis/centrifugal matrix with Ṁ = C + Cᵀ (paper eq. 2), so Ṁ − 2C is
/// skew: C = Σᵢ mᵢ J_{cᵢ}ᵀ J̇_{cᵢ} (planar: the angular terms vanish).
JointMatrix CoriolisMatrix(const ArmModel& model, const JointVector& q, const JointVector& qd);

/// Ṁ(q, q̇) = Σ_k ∂M/∂q_k q̇_k.
JointMatrix MassMatrixDot(const ArmModel& model, const JointVector& q, const JointVector& qd);

/// Cᵀ(q,q̇) q̇ [N·m], the term of the momentum dynamics (paper eq. 4). It is
/// unique for every C with Ṁ = C + Cᵀ.
JointVector CoriolisTransposeTimesVelocity(const ArmModel& model, const JointVector& q,
                                           const JointVector& qd);

/// g(q) [N·m]: gravity torque on the links (positive where it must be opposed).
JointVector GravityTorque(const ArmModel& model, const JointVector& q);

/// Link-side joint friction τ_f(q̇) [N·m].
JointVector JointFrictionTorque(const ArmModel& model, const JointVector& qd);

/// Motor-side friction τ_f,θ(θ̇) [N·m] (flexible arms; zero for rigid ones).
JointVector MotorFrictionTorque(const ArmModel& model, const JointVector& thetad);

/// Elastic joint torque τ_j = K(θ − q) [N·m] (no damping term).
JointVector ElasticTorque(const ArmModel& model, const JointVector& q, const JointVector& theta);

/// Transmission torque acting on the link: K(θ − q) + D(θ̇ − q̇) [N·m].
JointVector TransmissionTorque(const ArmModel& model, const JointVector& q,
                               const JointVector& qd, const JointVector& theta,
                               const JointVector& thetad);

/// Rigid arm: q̈ [rad/s²] for applied torque τ and external torque τ_e.
JointVector ForwardDynamics(const ArmModel& model, const JointVector& q, const JointVector& qd,
                            const JointVector& tau, const JointVector& tau_ext);

/// Flexible arm: link and motor accelerations for motor torque τ.
void FlexibleForwardDynamics(const ArmModel& model, const JointVector& q, const JointVector& qd,
                             const JointVector& theta, const JointVector& thetad,
                             const JointVector& tau, const JointVector& tau_ext,
                             JointVector* qdd, JointVector* thetadd);

/// Kinetic energy of the links ½ q̇ᵀ M q̇ [J].
double LinkKineticEnergy(const ArmModel& model, const JointVector& q, const JointVector& qd);

/// Gravitational potential energy of the links, −Σ mᵢ gᵀ cᵢ [J] (zero at the base height).
double GravityPotentialEnergy(const ArmModel& model, const JointVector& q);

/// Total mechanical energy [J]: links, and for flexible arms also rotors
/// ½ θ̇ᵀBθ̇ and springs ½ (θ−q)ᵀK(θ−q).
double TotalEnergy(const ArmModel& model, const JointVector& q, const JointVector& qd,
                   const JointVector& theta, const JointVector& thetad);

}  // namespace cdi
