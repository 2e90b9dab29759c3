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

namespace cdi::model {

/// World position [m] of a point given in link `link`'s frame.
/// @param model the planar arm
/// @param q joint angles [rad], size n
/// @param link index of the link, 0-based, in [0, n)
/// @param point_in_link the point in the link's frame [m]
/// @returns the point in the world plane [m]
Eigen::Vector2d PointPosition(const ArmModel& model, const JointVector& q, int link,
                              const Eigen::Vector2d& point_in_link);

/// Rotation angle of link `link`'s frame in the world: Σ_{j≤link} q_j [rad].
/// @param q joint angles [rad], size n
/// @param link index of the link, 0-based, in [0, n)
/// @returns the angle [rad]
double LinkAngle(const JointVector& q, int link);

/// Planar linear Jacobian of a point on link `link` (2 × n); columns j > link
/// are zero (the basis of isolation, paper eq. 13).
/// @param model the planar arm
/// @param q joint angles [rad], size n
/// @param link index of the link, 0-based, in [0, n)
/// @param point_in_link the point in the link's frame [m]
/// @returns the 2 × n Jacobian [m/rad]
PlanarJacobian PointJacobian(const ArmModel& model, const JointVector& q, int link,
                             const Eigen::Vector2d& point_in_link);

/// Time derivative of PointJacobian along q̇.
/// @param model the planar arm
/// @param q joint angles [rad], size n
/// @param qd joint velocities [rad/s], size n
/// @param link index of the link, 0-based, in [0, n)
/// @param point_in_link the point in the link's frame [m]
/// @returns J̇, 2 × n [m/rad·s]
PlanarJacobian PointJacobianDot(const ArmModel& model, const JointVector& q, const JointVector& qd, int link,
                                const Eigen::Vector2d& point_in_link);

/// M(q) [kg·m²], symmetric positive definite.
/// @param model the planar arm
/// @param q joint angles [rad], size n
/// @returns M(q), n × n [kg·m²]
JointMatrix MassMatrix(const ArmModel& model, const JointVector& q);

/// A Coriolis/centrifugal matrix with Ṁ = C + Cᵀ (paper eq. 2), so Ṁ − 2C is
/// skew: C = Σᵢ mᵢ J_{cᵢ}ᵀ J̇_{cᵢ} (planar: the angular terms vanish).
/// @param model the planar arm
/// @param q joint angles [rad], size n
/// @param qd joint velocities [rad/s], size n
/// @returns C(q,q̇), n × n [N·m·s]
JointMatrix CoriolisMatrix(const ArmModel& model, const JointVector& q, const JointVector& qd);

/// Ṁ(q, q̇) = Σ_k ∂M/∂q_k q̇_k.
/// @param model the planar arm
/// @param q joint angles [rad], size n
/// @param qd joint velocities [rad/s], size n
/// @returns Ṁ, n × n [kg·m²/s]
JointMatrix MassMatrixDot(const ArmModel& model, const JointVector& q, const JointVector& qd);

/// Cᵀ(q,q̇) q̇ [N·m], the term of the momentum dynamics (paper eq. 4). It is
/// unique for every C with Ṁ = C + Cᵀ.
/// @param model the planar arm
/// @param q joint angles [rad], size n
/// @param qd joint velocities [rad/s], size n
/// @returns Cᵀ(q,q̇) q̇, size n [N·m]
JointVector CoriolisTransposeTimesVelocity(const ArmModel& model, const JointVector& q, const JointVector& qd);

/// g(q) [N·m]: gravity torque on the links (positive where it must be opposed).
/// @param model the planar arm
/// @param q joint angles [rad], size n
/// @returns g(q), size n [N·m]
JointVector GravityTorque(const ArmModel& model, const JointVector& q);

/// Link-side joint friction τ_f(q̇) [N·m].
/// @param model the arm whose friction coefficients apply
/// @param qd joint velocities [rad/s], size n
/// @returns τ_f(q̇), size n [N·m]
JointVector JointFrictionTorque(const ArmModel& model, const JointVector& qd);

/// Motor-side friction τ_f,θ(θ̇) [N·m] (flexible arms; zero for rigid ones).
/// @param model the arm whose motor friction coefficients apply
/// @param thetad motor velocities θ̇ (link side) [rad/s], size n
/// @returns τ_f,θ(θ̇), size n [N·m]; zero for a rigid arm
JointVector MotorFrictionTorque(const ArmModel& model, const JointVector& thetad);

/// Elastic joint torque τ_j = K(θ − q) [N·m] (no damping term).
/// @param model the arm whose joint stiffnesses K apply
/// @param q joint angles [rad], size n
/// @param theta motor angles θ (link side) [rad], size n
/// @returns K(θ − q), size n [N·m]
JointVector ElasticTorque(const ArmModel& model, const JointVector& q, const JointVector& theta);

/// Transmission torque acting on the link: K(θ − q) + D(θ̇ − q̇) [N·m].
/// @param model the arm whose stiffnesses K and dampings D apply
/// @param q joint angles [rad], size n
/// @param qd joint velocities [rad/s], size n
/// @param theta motor angles θ (link side) [rad], size n
/// @param thetad motor velocities θ̇ (link side) [rad/s], size n
/// @returns K(θ − q) + D(θ̇ − q̇), size n [N·m]
JointVector TransmissionTorque(const ArmModel& model, const JointVector& q, const JointVector& qd,
                               const JointVector& theta, const JointVector& thetad);

/// Rigid arm: q̈ [rad/s²] for applied torque τ and external torque τ_e.
/// @param model the planar arm
/// @param q joint angles [rad], size n
/// @param qd joint velocities [rad/s], size n
/// @param tau applied joint torque τ [N·m], size n
/// @param tau_ext external joint torque τ_e [N·m], size n
/// @returns q̈, size n [rad/s²]
JointVector ForwardDynamics(const ArmModel& model, const JointVector& q, const JointVector& qd, const JointVector& tau,
                            const JointVector& tau_ext);

/// Flexible arm: link and motor accelerations for motor torque τ.
/// @param model the flexible planar arm
/// @param q joint angles [rad], size n
/// @param qd joint velocities [rad/s], size n
/// @param theta motor angles θ (link side) [rad], size n
/// @param thetad motor velocities θ̇ (link side) [rad/s], size n
/// @param tau motor torque τ [N·m], size n
/// @param tau_ext external joint torque τ_e [N·m], size n
/// @param qdd written: link accelerations q̈ [rad/s²], size n; not null
/// @param thetadd written: motor accelerations θ̈ [rad/s²], size n; not null
void FlexibleForwardDynamics(const ArmModel& model, const JointVector& q, const JointVector& qd,
                             const JointVector& theta, const JointVector& thetad, const JointVector& tau,
                             const JointVector& tau_ext, JointVector* qdd, JointVector* thetadd);

/// Kinetic energy of the links ½ q̇ᵀ M q̇ [J].
/// @param model the planar arm
/// @param q joint angles [rad], size n
/// @param qd joint velocities [rad/s], size n
/// @returns ½ q̇ᵀ M q̇ [J]
double LinkKineticEnergy(const ArmModel& model, const JointVector& q, const JointVector& qd);

/// Gravitational potential energy of the links, −Σ mᵢ gᵀ cᵢ [J] (zero at the base height).
/// @param model the planar arm
/// @param q joint angles [rad], size n
/// @returns −Σ mᵢ gᵀ cᵢ [J]
double GravityPotentialEnergy(const ArmModel& model, const JointVector& q);

/// Total mechanical energy [J]: links, and for flexible arms also rotors
/// ½ θ̇ᵀBθ̇ and springs ½ (θ−q)ᵀK(θ−q).
/// @param model the planar arm
/// @param q joint angles [rad], size n
/// @param qd joint velocities [rad/s], size n
/// @param theta motor angles θ (link side) [rad], size n; ignored for a rigid arm
/// @param thetad motor velocities θ̇ (link side) [rad/s], size n; ignored for a rigid arm
/// @returns the energy [J]
double TotalEnergy(const ArmModel& model, const JointVector& q, const JointVector& qd, const JointVector& theta,
                   const JointVector& thetad);

}  // namespace cdi::model
