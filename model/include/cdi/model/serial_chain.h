#pragma once
/// @file
/// A spatial serial arm: the description every robot in cdi is built from
/// (a URDF plus a cdi robot YAML, robot.h, or one of the planar arm files,
/// ToSerialChain below). It is the immutable "Model" from which two
/// independent dynamics implementations are made: the plant (Simbody,
/// plant/simbody_chain.h) and the detectors' model (Pinocchio,
/// chain_dynamics.h).
///
/// Frames follow URDF. Link 0 is the base (fixed to the world at `base`);
/// moving joint i (0-based) carries link i+1:
///   X_world,link(i+1) = base · Π_{k≤i} origin_k · Motion_k(q_k)
/// where origin_k is the joint frame in its parent link's frame and
/// Motion_k a rotation about (revolute) or translation along (prismatic)
/// the unit `axis` given in the joint frame. The link frame of link i+1 is
/// the joint frame of joint i (URDF's convention).
///
/// Bodies welded to a moving link (URDF fixed joints, and movable joints off
/// the base-to-tip path locked at a position) are kept as separate parts
/// with their pose in the link's frame, so each implementation can treat
/// them its own way (Simbody: Weld mobilizers; Pinocchio: appended
/// inertias).
///
/// Friction per joint, link side (and motor side for flexible joints),
/// smooth Coulomb as in the planar arms:
///   τ_f(q̇) = viscous · q̇ + coulomb · tanh(q̇ / coulomb_smoothing_velocity)
/// Flexible joints follow the Spong model (M q̈ + C q̇ + g + τ_f = K(θ−q) +
/// D(θ̇−q̇) + τ_e, B θ̈ + K(θ−q) + D(θ̇−q̇) + τ_f,θ = τ), rotor inertia B
/// about the joint axis reflected to the link side.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "cdi/model/arm_model.h"

namespace cdi::model {

/// A rigid body's mass properties in a frame F.
struct MassProperties {
  double mass = 0.0;                                      ///< [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          ///< centre of mass in F [m]
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  ///< about the COM, axes of F [kg·m²]
};

/// A body rigidly attached to a moving link.
struct BodyPart {
  std::string name;                                        ///< URDF link name
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< part frame in the link frame
  MassProperties inertia;                                  ///< in the part frame
};

/// What moves at a joint.
enum class JointKind {
  kRevolute,  ///< rotation about `axis` [rad]
  kPrismatic  ///< translation along `axis` [m]
};

/// A sphere fixed to a link, for contact with obstacles.
struct CollisionSphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< in the link frame [m]
  double radius = 0.0;                               ///< [m]
};

/// One moving joint and the link it carries.
struct ChainJoint {
  std::string name;  ///< URDF joint name
  std::string link;  ///< URDF name of the child link
  JointKind kind = JointKind::kRevolute;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< joint frame in the parent link frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           ///< unit, joint frame
  double lower = -1e300;                                     ///< position limit [rad | m] (-1e300: none)
  double upper = 1e300;                                      ///< position limit [rad | m] (1e300: none)
  double velocity_limit = 0.0;                               ///< [rad/s | m/s] (0: none given)
  double effort_limit = 0.0;                                 ///< [N·m | N] (0: none given)
  double viscous_friction = 0.0;                             ///< [N·m·s/rad]
  double coulomb_friction = 0.0;                             ///< [N·m]
  /// The child link's own body first (pose identity), then welded parts.
  std::vector<BodyPart> bodies;
  std::vector<CollisionSphere> collision;  ///< link-fixed contact spheres
};

/// A spatial serial arm, rigid or with flexible joints.
struct SerialChain {
  std::string name;
  std::string source;  ///< file(s) it was read from, for messages
  /// Every file it was read from: the file loaded, the files it extends (most
  /// specific first), a robot's URDF; what an output must not overwrite.
  std::vector<std::string> source_files;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();  ///< base link frame in the world
  std::vector<ChainJoint> joints;                          ///< base to tip
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};                ///< world [m/s²]
  double coulomb_smoothing_velocity = 0.01;                ///< v_s [rad/s]
  bool flexible = false;
  std::vector<JointFlexibility> flexibility;  ///< one per joint when flexible
  /// Tool centre point in the last link's frame.
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();

  /// Number of joints n.
  int num_joints() const { return static_cast<int>(joints.size()); }
};

/// Total mass properties of joint `joint`'s link with its welded parts, in
/// the link frame.
/// @param joint the joint whose link (body and welded parts) is summed
/// @returns mass [kg], COM [m] and inertia about the COM [kg·m²] in the link frame
MassProperties LinkMassProperties(const ChainJoint& joint);

/// The planar arm as a spatial chain: every joint about z, link i+1's joint
/// at (length_i, 0, 0) of link i, gravity (g_x, g_y, 0), the COM inertia
/// diag(I/2, I/2, I) (a lamina: only I_zz acts in the plane). The dynamics
/// of the result equal the planar model's.
/// @throws std::invalid_argument if the arm has no links.
/// @param arm the planar arm, at least one link
/// @returns the equivalent chain
SerialChain ToSerialChain(const ArmModel& arm);

/// Checks the chain's invariants (at least one joint, at most kMaxJoints,
/// unit axes, positive masses, symmetric positive semi-definite inertias
/// that satisfy the triangle inequality, one flexibility entry per joint
/// when flexible, limits ordered).
/// @throws std::invalid_argument naming the chain, the joint and what is wrong.
/// @param chain the chain checked
void ValidateSerialChain(const SerialChain& chain);

}  // namespace cdi::model
