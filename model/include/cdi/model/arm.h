#pragma once
/// @file
/// The arm every part of cdi simulates, observes and controls: a spatial
/// serial chain (serial_chain.h), and for the two planar arms also their
/// planar parameters (arm_model.h).
///
/// A planar arm is a special case of a chain, not a second pipeline: its
/// chain is ToSerialChain(planar), and it only keeps the planar parameters
/// so that its dynamics are evaluated by the planar closed forms
/// (arm_dynamics.h), which equal Pinocchio's on the same chain to rounding
/// (chain_dynamics_test) and keep the planar arms' figures to the bit.

#include <optional>
#include <string>

#include "cdi/model/arm_model.h"
#include "cdi/model/serial_chain.h"

namespace cdi::model {

/// A robot arm, rigid or with flexible joints.
struct Arm {
  /// The spatial description (every arm has one).
  SerialChain chain;
  /// The planar parameters, for the planar arms only (chain = ToSerialChain(*planar)).
  std::optional<ArmModel> planar;

  Arm() = default;
  /// The planar arm (implicit: a planar arm is an arm).
  /// @throws std::invalid_argument if it has no links
  /// @param planar_arm the planar parameters; the chain is ToSerialChain(planar_arm)
  Arm(const ArmModel& planar_arm);  // NOLINT(google-explicit-constructor)
  /// A spatial arm.
  /// @throws std::invalid_argument if the chain fails ValidateSerialChain
  /// @param spatial_chain the chain
  explicit Arm(SerialChain spatial_chain);

  /// The arm's name (its chain's).
  const std::string& name() const { return chain.name; }
  /// Number of joints n.
  int num_joints() const { return chain.num_joints(); }
  /// True if the joints are elastic (the Spong model).
  bool flexible() const { return chain.flexible; }
  /// True for a planar arm (its planar parameters are held).
  bool is_planar() const { return planar.has_value(); }
  /// Transmission of joint i (flexible arms only).
  /// @param i joint index, 0-based, in [0, n)
  /// @returns its rotor inertia, stiffness, damping and motor friction
  const JointFlexibility& flexibility(int i) const { return chain.flexibility[static_cast<std::size_t>(i)]; }
};

/// Loads an arm: a planar arm file (config/arms/*.yaml: a `links` list)
/// or a robot YAML with a URDF (config/robots/*.yaml, robot.h).
/// @param path the YAML file
/// @throws ConfigError, UrdfError or std::invalid_argument as LoadArmModel
///   and LoadRobot do (file, key, value and expectation named).
/// @returns the arm, its chain and for a planar arm its planar parameters
Arm LoadArm(const std::string& path);

/// The same arm with every link mass and inertia scaled by `mass_scale` [−]
/// (a model's mass error; the COMs stay).
/// @param arm the arm scaled
/// @param mass_scale the factor on masses and inertias [−], > 0
/// @returns the scaled copy
Arm WithMassScale(const Arm& arm, double mass_scale);

/// The same arm with every friction coefficient (joint and motor, viscous
/// and Coulomb) scaled by `friction_scale` [−].
/// @param arm the arm scaled
/// @param friction_scale the factor on friction coefficients [−], ≥ 0
/// @returns the scaled copy
Arm WithFrictionScale(const Arm& arm, double friction_scale);

/// Per joint, the largest torque the description allows [N·m | N]: the
/// URDF's effort limits (0 where the URDF gives none).
/// @param arm the arm
/// @returns the limits, size n [N·m | N]
JointVector EffortLimits(const Arm& arm);

}  // namespace cdi::model
