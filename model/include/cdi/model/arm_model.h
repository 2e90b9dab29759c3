#pragma once
/// @file
/// Parameters of a planar serial arm (immutable "Model" in the Pinocchio
/// sense; algorithms are free functions in arm_dynamics.h).
///
/// Geometry: the arm moves in the world x–y plane; joint i rotates link i
/// about z relative to link i−1. Link i's frame has its origin at joint i and
/// its x axis along the link, so the distal end of link i is (length_i, 0).
/// Gravity is a vector in the plane (default (0, −9.81) m/s²: vertical plane).
///
/// Friction per joint (paper's τ_f), smooth Coulomb so the dynamics stay smooth:
///   τ_f(q̇) = viscous · q̇ + coulomb · tanh(q̇ / coulomb_smoothing_velocity)
///
/// Flexible joints (Spong model, docs/theory/dynamics.md, paper eqs. 5–6): rotor inertia
/// B (reflected to the link side), stiffness K, damping D, motor-side friction
/// of the same form.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "cdi/model/types.h"

namespace cdi::model {

/// One link and the joint that drives it.
struct LinkParameters {
  double length = 0.0;            ///< joint axis to distal end [m]
  double mass = 0.0;              ///< [kg]
  Eigen::Vector2d com{0.0, 0.0};  ///< centre of mass in the link frame [m]
  double inertia_com = 0.0;       ///< moment of inertia about z through the COM [kg·m²]
  double viscous_friction = 0.0;  ///< joint viscous friction [N·m·s/rad]
  double coulomb_friction = 0.0;  ///< joint Coulomb friction [N·m]
};

/// The elastic transmission of one flexible joint.
struct JointFlexibility {
  double rotor_inertia = 0.0;           ///< B, link side [kg·m²]
  double stiffness = 0.0;               ///< K [N·m/rad]
  double damping = 0.0;                 ///< D [N·m·s/rad]
  double motor_viscous_friction = 0.0;  ///< [N·m·s/rad]
  double motor_coulomb_friction = 0.0;  ///< [N·m]
};

/// A planar serial arm, rigid or with flexible joints.
struct ArmModel {
  std::string name;
  std::vector<LinkParameters> links;         ///< base to tip
  Eigen::Vector2d gravity{0.0, -9.81};       ///< [m/s²]
  double coulomb_smoothing_velocity = 0.01;  ///< v_s of tanh(q̇/v_s) [rad/s]
  bool flexible = false;
  std::vector<JointFlexibility> flexibility;  ///< one per joint when flexible

  /// Number of joints n (one per link).
  int num_joints() const { return static_cast<int>(links.size()); }
};

/// Loads an arm from YAML (see config/arms/*.yaml for the keys). Throws
/// ConfigError naming file, key, value and expectation on any bad entry.
/// @param path the arm's YAML file
/// @returns the arm
/// @throws ConfigError naming file, key, value and expectation on a bad or missing entry
ArmModel LoadArmModel(const std::string& path);

/// The same arm with every link mass (and COM inertia) scaled by
/// `mass_scale`: an observer's or controller's imperfect model of the plant.
/// @param model the arm scaled
/// @param mass_scale the factor on link masses and COM inertias [−], > 0
/// @returns the scaled copy
ArmModel WithMassScale(const ArmModel& model, double mass_scale);

/// The same arm with every friction coefficient (joint and motor, viscous and
/// Coulomb) scaled by `friction_scale`: a model's friction error.
/// @param model the arm scaled
/// @param friction_scale the factor on friction coefficients [−], ≥ 0
/// @returns the scaled copy
ArmModel WithFrictionScale(const ArmModel& model, double friction_scale);

}  // namespace cdi::model
