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

#include "cdi/model/arm.h"
#include "cdi/model/arm_model.h"
#include "cdi/model/serial_chain.h"
#include "cdi/model/types.h"

namespace cdi::model {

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
  /// @param chain the chain; copied into the model
  explicit ChainModel(const SerialChain& chain);
  ~ChainModel();
  ChainModel(const ChainModel&);
  ChainModel& operator=(const ChainModel&);

  /// The chain the model was built from.
  const SerialChain& chain() const;
  /// Number of joints n.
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
  /// @param model the model whose algorithms use this workspace; sizes it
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
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @returns M(q), n × n
JointMatrix MassMatrix(const ChainModel& model, ChainData& data, const JointVector& q);

/// A Coriolis/centrifugal matrix with Ṁ = C + Cᵀ (Pinocchio's computeCoriolisMatrix).
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @param qd joint velocities [rad/s | m/s], size n
/// @returns C(q,q̇), n × n [N·m·s]
JointMatrix CoriolisMatrix(const ChainModel& model, ChainData& data, const JointVector& q, const JointVector& qd);

/// C(q,q̇) q̇ [N·m] (inverse dynamics at q̈ = 0 without gravity).
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @param qd joint velocities [rad/s | m/s], size n
/// @returns C(q,q̇) q̇, size n [N·m]
JointVector CoriolisTimesVelocity(const ChainModel& model, ChainData& data, const JointVector& q,
                                  const JointVector& qd);

/// Cᵀ(q,q̇) q̇ [N·m], the term of the momentum dynamics ṗ = τ + τ_e − g − τ_f + Cᵀq̇.
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @param qd joint velocities [rad/s | m/s], size n
/// @returns Cᵀ(q,q̇) q̇, size n [N·m]
JointVector CoriolisTransposeTimesVelocity(const ChainModel& model, ChainData& data, const JointVector& q,
                                           const JointVector& qd);

/// g(q) [N·m]: the torque gravity exerts, with the sign that must be opposed.
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @returns g(q), size n [N·m]
JointVector GravityTorque(const ChainModel& model, ChainData& data, const JointVector& q);

/// M(q) q̈ + C q̇ + g [N·m] (recursive Newton–Euler; no friction).
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @param qd joint velocities [rad/s | m/s], size n
/// @param qdd joint accelerations [rad/s² | m/s²], size n
/// @returns M q̈ + C q̇ + g, size n [N·m]
JointVector InverseDynamics(const ChainModel& model, ChainData& data, const JointVector& q, const JointVector& qd,
                            const JointVector& qdd);

/// Link-side friction τ_f(q̇) [N·m] (serial_chain.h).
/// @param chain the chain whose friction coefficients apply
/// @param qd joint velocities [rad/s | m/s], size n
/// @returns τ_f(q̇), size n [N·m]
JointVector JointFrictionTorque(const SerialChain& chain, const JointVector& qd);

/// Motor-side friction τ_f,θ(θ̇) [N·m]; zero for a rigid chain.
/// @param chain the chain whose motor friction coefficients apply
/// @param thetad motor velocities θ̇ (link side) [rad/s], size n
/// @returns τ_f,θ(θ̇), size n [N·m]; zero for a rigid chain
JointVector MotorFrictionTorque(const SerialChain& chain, const JointVector& thetad);

/// Rigid chain: q̈ from M q̈ = τ + τ_e − C q̇ − g − τ_f (articulated-body algorithm).
/// @param tau joint torque [N·m], @param tau_ext external joint torque [N·m]
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @param qd joint velocities [rad/s | m/s], size n
/// @returns q̈, size n [rad/s² | m/s²]
JointVector ForwardDynamics(const ChainModel& model, ChainData& data, const JointVector& q, const JointVector& qd,
                            const JointVector& tau, const JointVector& tau_ext);

/// Flexible chain: link and motor accelerations for motor torque τ [N·m].
/// @throws std::invalid_argument if the chain is rigid.
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @param qd joint velocities [rad/s | m/s], size n
/// @param theta motor positions θ (link side) [rad], size n
/// @param thetad motor velocities θ̇ (link side) [rad/s], size n
/// @param tau motor torque τ [N·m], size n
/// @param tau_ext external joint torque τ_e [N·m], size n
/// @param qdd written: link accelerations q̈ [rad/s²], size n; not null
/// @param thetadd written: motor accelerations θ̈ [rad/s²], size n; not null
void FlexibleForwardDynamics(const ChainModel& model, ChainData& data, const JointVector& q, const JointVector& qd,
                             const JointVector& theta, const JointVector& thetad, const JointVector& tau,
                             const JointVector& tau_ext, JointVector* qdd, JointVector* thetadd);

/// Pose of link `link`'s frame in the world.
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @param link index of the link (the body carried by joint `link`), 0-based, in [0, n)
/// @returns the link frame's pose in the world [m]
/// @throws std::out_of_range if `link` is not in [0, n)
Eigen::Isometry3d LinkPose(const ChainModel& model, ChainData& data, const JointVector& q, int link);

/// World position [m] of a point given in link `link`'s frame [m].
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @param link index of the link (the body carried by joint `link`), 0-based, in [0, n)
/// @param point_in_link the point in the link's frame [m]
/// @returns the point in the world [m]
/// @throws std::out_of_range if `link` is not in [0, n)
Eigen::Vector3d PointPosition(const ChainModel& model, ChainData& data, const JointVector& q, int link,
                              const Eigen::Vector3d& point_in_link);

/// Linear Jacobian of a point fixed to link `link` (3 × n; columns of
/// joints after `link` are zero: the basis of isolation).
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @param link index of the link (the body carried by joint `link`), 0-based, in [0, n)
/// @param point_in_link the point in the link's frame [m]
/// @returns the 3 × n Jacobian [m/rad | 1]
/// @throws std::out_of_range if `link` is not in [0, n)
SpatialPointJacobian PointJacobian(const ChainModel& model, ChainData& data, const JointVector& q, int link,
                                   const Eigen::Vector3d& point_in_link);

/// τ_e = Jᵀ F [N·m] for a force F [N] (world axes) at a point of link `link`.
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @param link index of the link (the body carried by joint `link`), 0-based, in [0, n)
/// @param point_in_link the point in the link's frame [m]
/// @param force_world the force, in world axes [N]
/// @returns Jᵀ F, size n [N·m]
/// @throws std::out_of_range if `link` is not in [0, n)
JointVector PointForceJointTorque(const ChainModel& model, ChainData& data, const JointVector& q, int link,
                                  const Eigen::Vector3d& point_in_link, const Eigen::Vector3d& force_world);

/// Kinetic energy of the links ½ q̇ᵀ M q̇ [J].
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @param qd joint velocities [rad/s | m/s], size n
/// @returns ½ q̇ᵀ M q̇ [J]
double KineticEnergy(const ChainModel& model, ChainData& data, const JointVector& q, const JointVector& qd);

/// Gravitational potential energy of the links −Σ mᵢ gᵀ cᵢ [J] (zero at the world origin).
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @returns −Σ mᵢ gᵀ cᵢ [J]
double PotentialEnergy(const ChainModel& model, ChainData& data, const JointVector& q);

/// The inertial parameters π of the chain, 10 per link in Pinocchio's order
/// (m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz), c and I
/// about the origin of the link frame, so InverseDynamics = Y(q,q̇,q̈) π.
/// @param model the chain's model
/// @returns π, size 10 n [kg, kg·m, kg·m²]
Eigen::VectorXd InertialParameters(const ChainModel& model);

/// The joint-torque regressor Y (n × 10n) with M q̈ + C q̇ + g = Y π.
/// Allocates its result: not for the 1 kHz loop.
/// @param model the chain's model
/// @param data a workspace made for `model`; overwritten
/// @param q joint positions [rad | m], size n
/// @param qd joint velocities [rad/s | m/s], size n
/// @param qdd joint accelerations [rad/s² | m/s²], size n
/// @returns Y, n × 10 n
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
  /// @param chain the chain; shared by copies
  explicit ChainDynamics(const SerialChain& chain);
  /// The planar arm: its closed forms, its chain ToSerialChain(arm).
  /// @param arm the planar arm's model
  explicit ChainDynamics(const ArmModel& arm);
  /// Any arm: the planar closed forms for a planar arm, else Pinocchio.
  /// @throws std::invalid_argument if the chain fails ValidateSerialChain
  /// @param arm the arm (planar or spatial)
  explicit ChainDynamics(const Arm& arm);
  /// @param other the dynamics copied; the copy shares its model and gets its own workspace
  ChainDynamics(const ChainDynamics& other);
  /// @param other the dynamics copied; shares its model, gets its own workspace
  /// @returns this object
  ChainDynamics& operator=(const ChainDynamics& other);
  ChainDynamics(ChainDynamics&&) noexcept = default;
  ChainDynamics& operator=(ChainDynamics&&) noexcept = default;
  ~ChainDynamics();

  /// The Pinocchio model.
  /// @throws std::logic_error for a planar arm, which has none (see planar())
  const ChainModel& model() const;
  /// The chain the dynamics evaluate.
  const SerialChain& chain() const { return *chain_; }
  /// Number of joints n.
  int num_joints() const { return chain_->num_joints(); }
  /// True if built from a planar arm (the closed forms evaluate the terms).
  bool planar() const { return planar_ != nullptr; }

  /// M(q) [kg·m²].
  /// @param q joint positions [rad | m], size n
  /// @returns M(q), n × n
  JointMatrix MassMatrix(const JointVector& q);
  /// p = M(q) q̇ [N·m·s].
  /// @param q joint positions [rad | m], size n
  /// @param qd joint velocities [rad/s | m/s], size n
  /// @returns p, size n
  JointVector Momentum(const JointVector& q, const JointVector& qd) { return MassMatrix(q) * qd; }
  /// Cᵀ(q,q̇) q̇ [N·m].
  /// @param q joint positions [rad | m], size n
  /// @param qd joint velocities [rad/s | m/s], size n
  /// @returns Cᵀ(q,q̇) q̇, size n [N·m]
  JointVector CoriolisTransposeTimesVelocity(const JointVector& q, const JointVector& qd);
  /// C(q,q̇) q̇ [N·m].
  /// @param q joint positions [rad | m], size n
  /// @param qd joint velocities [rad/s | m/s], size n
  /// @returns C(q,q̇) q̇, size n [N·m]
  JointVector CoriolisTimesVelocity(const JointVector& q, const JointVector& qd);
  /// g(q) [N·m].
  /// @param q joint positions [rad | m], size n
  /// @returns g(q), size n [N·m]
  JointVector GravityTorque(const JointVector& q);
  /// τ_f(q̇) [N·m].
  /// @param qd joint velocities [rad/s | m/s], size n
  /// @returns τ_f(q̇), size n [N·m]
  JointVector JointFrictionTorque(const JointVector& qd) const;
  /// τ_f,θ(θ̇) [N·m] (zero for a rigid chain).
  /// @param thetad motor velocities θ̇ (link side) [rad/s], size n
  /// @returns τ_f,θ(θ̇), size n [N·m]
  JointVector MotorFrictionTorque(const JointVector& thetad) const;
  /// Linear Jacobian (3 × n) of a point of link `link` given in its frame [m];
  /// a planar arm's has a zero z row.
  /// @param q joint positions [rad | m], size n
  /// @param link index of the link (the body carried by joint `link`), 0-based, in [0, n)
  /// @param point_in_link the point in the link's frame [m]
  /// @returns the 3 × n Jacobian [m/rad | 1]
  /// @throws std::out_of_range if `link` is not in [0, n)
  SpatialPointJacobian PointJacobian(const JointVector& q, int link, const Eigen::Vector3d& point_in_link);
  /// World position [m] of a point of link `link` given in its frame [m].
  /// @param q joint positions [rad | m], size n
  /// @param link index of the link (the body carried by joint `link`), 0-based, in [0, n)
  /// @param point_in_link the point in the link's frame [m]
  /// @returns the point in the world [m]
  /// @throws std::out_of_range if `link` is not in [0, n)
  Eigen::Vector3d PointPosition(const JointVector& q, int link, const Eigen::Vector3d& point_in_link);
  /// K(θ − q) + D(θ̇ − q̇) [N·m] (zero for a rigid chain).
  /// @param q joint positions [rad | m], size n
  /// @param qd joint velocities [rad/s | m/s], size n
  /// @param theta motor positions θ (link side) [rad], size n
  /// @param thetad motor velocities θ̇ (link side) [rad/s], size n
  /// @returns the transmission torque, size n [N·m]
  JointVector TransmissionTorque(const JointVector& q, const JointVector& qd, const JointVector& theta,
                                 const JointVector& thetad) const;

 private:
  std::shared_ptr<const SerialChain> chain_;
  std::shared_ptr<const ChainModel> model_;  // none for a planar arm
  std::unique_ptr<ChainData> data_;          // none for a planar arm
  std::shared_ptr<const ArmModel> planar_;   // set for a planar arm
};

}  // namespace cdi::model
