#pragma once
/// @file
/// Rigid-body dynamics of a spatial serial arm (SerialChain), computed by
/// Pinocchio (Carpentier et al., "The Pinocchio C++ library", SII 2019):
///   M(q) q̈ + C(q,q̇) q̇ + g(q) + τ_f(q̇) = τ + τ_e,   τ_e = Jᵀ(q) F
/// and, for flexible joints, the Spong model of serial_chain.h.
///
/// The pair follows Pinocchio's split: ChainModel is immutable and can be
/// shared between threads; ChainData is the mutable workspace of one user
/// (one per thread, one per detector), sized once, so the functions below
/// do not allocate. Link indices are 0-based: link j is the body carried by
/// joint j.
///
/// This is the detectors' and controllers' model. The plant is an
/// independent implementation (Simbody, plant/simbody_chain.h); tests hold
/// the two against each other.

#include <Eigen/Core>
#include <memory>

#include "cdi/model/arm_model.h"
#include "cdi/model/serial_chain.h"
#include "cdi/model/types.h"

namespace cdi {

/// Linear point Jacobian, 3 × n: maps q̇ [rad/s] to the point's velocity in
/// the world [m/s].
using SpatialPointJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints>;

/// Pinocchio parameters per link in JointTorqueRegressor's columns.
inline constexpr int kInertialParametersPerLink = 10;

/// The immutable dynamics model of a chain.
class ChainModel {
 public:
  /// Builds Pinocchio's model: one joint per ChainJoint (revolute or
  /// prismatic about the joint's axis), its link's parts appended at their
  /// poses, gravity from the chain.
  /// @throws std::invalid_argument if the chain fails ValidateSerialChain.
  explicit ChainModel(const SerialChain& chain);
  ~ChainModel();
  ChainModel(const ChainModel&);
  ChainModel& operator=(const ChainModel&);

  const SerialChain& chain() const;
  int num_joints() const { return num_joints_; }

  struct Impl;  ///< Pinocchio types; opaque to users
  const Impl& impl() const { return *impl_; }

 private:
  std::shared_ptr<const Impl> impl_;
  int num_joints_ = 0;
};

/// The mutable workspace of ChainModel's algorithms (Pinocchio's Data).
class ChainData {
 public:
  explicit ChainData(const ChainModel& model);
  ~ChainData();
  ChainData(const ChainData&) = delete;
  ChainData& operator=(const ChainData&) = delete;

  struct Impl;  ///< Pinocchio types; opaque to users
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// M(q) [kg·m² | kg], symmetric positive definite (composite rigid body algorithm).
/// @param q joint positions [rad | m], size n
JointMatrix MassMatrix(const ChainModel& model, ChainData& data, const JointVector& q);

/// A Coriolis/centrifugal matrix with Ṁ = C + Cᵀ (Pinocchio's computeCoriolisMatrix).
JointMatrix CoriolisMatrix(const ChainModel& model, ChainData& data, const JointVector& q,
                           const JointVector& qd);

/// C(q,q̇) q̇ [N·m] (inverse dynamics at q̈ = 0 without gravity).
JointVector CoriolisTimesVelocity(const ChainModel& model, ChainData& data, const JointVector& q,
                                  const JointVector& qd);

/// Cᵀ(q,q̇) q̇ [N·m], the term of the momentum dynamics ṗ = τ + τ_e − g − τ_f + Cᵀq̇.
JointVector CoriolisTransposeTimesVelocity(const ChainModel& model, ChainData& data,
                                           const JointVector& q, const JointVector& qd);

/// g(q) [N·m]: the torque gravity exerts, with the sign that must be opposed.
JointVector GravityTorque(const ChainModel& model, ChainData& data, const JointVector& q);

/// M(q) q̈ + C q̇ + g [N·m] (recursive Newton–Euler; no friction).
JointVector InverseDynamics(const ChainModel& model, ChainData& data, const JointVector& q,
                            const JointVector& qd, const JointVector& qdd);

/// Link-side friction τ_f(q̇) [N·m] (serial_chain.h).
JointVector JointFrictionTorque(const SerialChain& chain, const JointVector& qd);

/// Motor-side friction τ_f,θ(θ̇) [N·m]; zero for a rigid chain.
JointVector MotorFrictionTorque(const SerialChain& chain, const JointVector& thetad);

/// Rigid chain: q̈ from M q̈ = τ + τ_e − C q̇ − g − τ_f (articulated-body algorithm).
/// @param tau joint torque [N·m], @param tau_ext external joint torque [N·m]
JointVector ForwardDynamics(const ChainModel& model, ChainData& data, const JointVector& q,
                            const JointVector& qd, const JointVector& tau,
                            const JointVector& tau_ext);

/// Flexible chain: link and motor accelerations for motor torque τ [N·m].
/// @throws std::invalid_argument if the chain is rigid.
void FlexibleForwardDynamics(const ChainModel& model, ChainData& data, const JointVector& q,
                             const JointVector& qd, const JointVector& theta,
                             const JointVector& thetad, const JointVector& tau,
                             const JointVector& tau_ext, JointVector* qdd, JointVector* thetadd);

/// Pose of link `link`'s frame in the world.
Eigen::Isometry3d LinkPose(const ChainModel& model, ChainData& data, const JointVector& q,
                           int link);

/// World position [m] of a point given in link `link`'s frame [m].
Eigen::Vector3d PointPosition(const ChainModel& model, ChainData& data, const JointVector& q,
                              int link, const Eigen::Vector3d& point_in_link);

/// Linear Jacobian of a point fixed to link `link` (3 × n; columns of
/// joints after `link` are zero: the basis of isolation).
SpatialPointJacobian PointJacobian(const ChainModel& model, ChainData& data, const JointVector& q,
                                   int link, const Eigen::Vector3d& point_in_link);

/// τ_e = Jᵀ F [N·m] for a force F [N] (world axes) at a point of link `link`.
JointVector PointForceJointTorque(const ChainModel& model, ChainData& data, const JointVector& q,
                                  int link, const Eigen::Vector3d& point_in_link,
                                  const Eigen::Vector3d& force_world);

/// Kinetic energy of the links ½ q̇ᵀ M q̇ [J].
double KineticEnergy(const ChainModel& model, ChainData& data, const JointVector& q,
                     const JointVector& qd);

/// Gravitational potential energy of the links −Σ mᵢ gᵀ cᵢ [J] (zero at the world origin).
double PotentialEnergy(const ChainModel& model, ChainData& data, const JointVector& q);

/// The inertial parameters π of the chain, 10 per link in Pinocchio's order
/// (m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz), c and I
/// about the origin of the link frame, so InverseDynamics = Y(q,q̇,q̈) π.
Eigen::VectorXd InertialParameters(const ChainModel& model);

/// The joint-torque regressor Y (n × 10n) with M q̈ + C q̇ + g = Y π.
/// Allocates its result: not for the 1 kHz loop.
Eigen::MatrixXd JointTorqueRegressor(const ChainModel& model, ChainData& data, const JointVector& q,
                                     const JointVector& qd, const JointVector& qdd);

/// A chain's model with a workspace of its own: what one user (a detector,
/// a controller) holds to evaluate the dynamics without allocating. Copies
/// share the immutable model and get a fresh workspace, so each copy may
/// run on its own thread; one object is not for two threads at once.
///
/// Built from a planar arm, the terms come from the planar closed forms
/// (arm_dynamics.h), which equal Pinocchio's on the same chain to rounding
/// (chain_dynamics_test) and keep every planar figure to the bit, and no
/// Pinocchio object is made; built from any other chain, from Pinocchio.
class ChainDynamics {
 public:
  /// @throws std::invalid_argument if the chain fails ValidateSerialChain
  explicit ChainDynamics(const SerialChain& chain);
  /// The planar arm: its closed forms, its chain ToSerialChain(arm).
  explicit ChainDynamics(const ArmModel& arm);
  ChainDynamics(const ChainDynamics& other);
  ChainDynamics& operator=(const ChainDynamics& other);
  ChainDynamics(ChainDynamics&&) noexcept = default;
  ChainDynamics& operator=(ChainDynamics&&) noexcept = default;
  ~ChainDynamics();

  /// The Pinocchio model.
  /// @throws std::logic_error for a planar arm, which has none (see planar())
  const ChainModel& model() const;
  const SerialChain& chain() const { return *chain_; }
  int num_joints() const { return chain_->num_joints(); }
  /// True if built from a planar arm (the closed forms evaluate the terms).
  bool planar() const { return planar_ != nullptr; }

  /// M(q) [kg·m²].
  JointMatrix MassMatrix(const JointVector& q);
  /// p = M(q) q̇ [N·m·s].
  JointVector Momentum(const JointVector& q, const JointVector& qd) { return MassMatrix(q) * qd; }
  /// Cᵀ(q,q̇) q̇ [N·m].
  JointVector CoriolisTransposeTimesVelocity(const JointVector& q, const JointVector& qd);
  /// g(q) [N·m].
  JointVector GravityTorque(const JointVector& q);
  /// τ_f(q̇) [N·m].
  JointVector JointFrictionTorque(const JointVector& qd) const;
  /// K(θ − q) + D(θ̇ − q̇) [N·m] (zero for a rigid chain).
  JointVector TransmissionTorque(const JointVector& q, const JointVector& qd, const JointVector& theta,
                                 const JointVector& thetad) const;

 private:
  std::shared_ptr<const SerialChain> chain_;
  std::shared_ptr<const ChainModel> model_;  // none for a planar arm
  std::unique_ptr<ChainData> data_;          // none for a planar arm
  std::shared_ptr<const ArmModel> planar_;   // set for a planar arm
};

}  // namespace cdi
