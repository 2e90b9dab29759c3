#pragma once
/// @file
/// A spatial serial chain from a URDF file (https://wiki.ros.org/urdf/XML).
///
/// The path of joints from `root_link` down to `tip_link` makes the chain:
///  - revolute, continuous (no position limits) and prismatic joints on the
///    path become the moving ChainJoints, with the URDF's \<origin\> (xyz, and
///    rpy as fixed-axis roll–pitch–yaw, R = Rz(yaw)·Ry(pitch)·Rx(roll)), its
///    \<axis\> normalised, its \<limit\> (lower, upper, effort, velocity);
///  - fixed joints on the path weld their child link into the moving link
///    before them (a BodyPart with the composed pose), or, before the first
///    moving joint, move the chain's `base`;
///  - every subtree off the path is welded at its locked position (movable
///    joints off the path, mimic joints included, sit at the position given
///    in `locked_joints`, default 0); a movable joint on the path named in
///    `locked_joints` is welded at that position as well;
///  - inertials (\<inertial\>: \<origin\>, \<mass\>, \<inertia\>) become each part's
///    MassProperties in its link frame (com = origin.xyz, inertia about the
///    COM rotated into the link axes, R I Rᵀ). A link without \<inertial\> has
///    no mass.
/// The chain's `tool` is the tip link's frame in the last moving link's
/// frame. Friction, flexibility and collision geometry are not read from the
/// URDF (its \<dynamics\> tags are usually simulator tuning): the robot YAML
/// gives them (robot.h). Floating and planar joints are refused.

#include <map>
#include <stdexcept>
#include <string>

#include "cdi/model/serial_chain.h"

namespace cdi::model {

/// A URDF error. what() names the file, the line, the element path (e.g.
/// `<joint name="panda_joint3">/<origin>`), the attribute, the value found
/// and what was expected.
class UrdfError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The ranges the reader accepts. A physical arm's numbers lie far inside
/// them; beyond them a value is a typo or an attack (a mass of 1e300 or an
/// origin of 1e308 overflows the dynamics to inf), refused naming the file,
/// line, element, attribute and value.
inline constexpr double kMaxUrdfMass = 1e4;      ///< a link's \<mass\> value is in [0, kMaxUrdfMass] [kg]
inline constexpr double kMaxUrdfInertia = 1e3;   ///< each of \<inertia\>'s ixx..izz is in ±kMaxUrdfInertia [kg·m²]
inline constexpr double kMaxUrdfOffset = 100.0;  ///< each of an \<origin\>'s xyz is in ±kMaxUrdfOffset [m]
inline constexpr double kMaxUrdfAngle = 10.0;    ///< each of an \<origin\>'s rpy is in ±kMaxUrdfAngle [rad]

/// Which part of a URDF becomes the chain.
struct UrdfChainOptions {
  std::string root_link;  ///< chain base link ("" = the URDF's root link)
  std::string tip_link;   ///< last link of the chain (required)
  /// Positions of joints welded in place, by URDF joint name [rad | m];
  /// movable joints off the root-to-tip path not named here sit at 0.
  std::map<std::string, double> locked_joints;
};

/// Reads the chain from `root_link` to `tip_link` of a URDF file.
/// @param urdf_path URDF file.
/// @param options root and tip links, locked joint positions.
/// @returns the chain, checked by ValidateSerialChain; `name` is the URDF's
///   robot name, `source` the file.
/// @throws UrdfError on a bad option (message `\<file\>: option 'tip_link':
///   value '...': expected ...`: an unknown root, tip or locked joint, a tip
///   not below the root, a locked position outside the joint's limits), or
///   on a missing or malformed file, an unknown link in a joint, a link with
///   two parents, a loop, a malformed or non-finite number, a mass, inertia
///   or origin outside the ranges above, a negative mass, an inertia that is
///   not positive semi-definite, a zero axis, a revolute or prismatic joint
///   without \<limit\>, a floating,
///   planar or unknown joint type, or a mimic joint on the path (message
///   `\<file\>:\<line\>: \<element path\>: attribute '...': value '...': expected
///   ...`).
/// @throws std::invalid_argument from ValidateSerialChain (e.g. a moving
///   link without mass, more than kMaxJoints joints).
SerialChain ChainFromUrdf(const std::string& urdf_path, const UrdfChainOptions& options);

/// The rotation of URDF's rpy attribute: R = Rz(yaw)·Ry(pitch)·Rx(roll)
/// (fixed axes x, then y, then z).
/// @param rpy roll, pitch, yaw [rad].
/// @returns R, 3 × 3
Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy);

}  // namespace cdi::model
