#pragma once
/// @file
/// A robot from a cdi robot YAML: a URDF (urdf.h) for kinematics, inertials
/// and limits, plus what a URDF lacks: friction per joint, flexible joints,
/// collision spheres, the tool, the base pose, and identified parameters
/// that replace the URDF's. The keys, with units, are documented in
/// docs/guides/own-robot.md and in the comments of config/robots/*.yaml:
///
///   name: panda                        # required
///   extends: panda.yaml                # optional: every key of that file,
///                                      # top-level keys here replace its
///   kind: rigid                        # rigid | flexible
///   urdf: package://example-robot-data/robots/panda_description/urdf/panda.urdf
///   root_link: panda_link0             # optional (default: the URDF's root)
///   tip_link: panda_hand               # required
///   locked_joints:                     # optional [rad | m], default 0
///     - {joint: panda_finger_joint1, position: 0.0}
///   gravity: [0, 0, -9.81]             # optional [m/s²], world frame
///   coulomb_smoothing_velocity: 0.01   # optional v_s [rad/s]
///   base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}   # optional, root link in the world
///   tool: {xyz: [0, 0, 0.1], rpy: [0, 0, 0]} # optional, TCP in the tip link
///   joints:                            # required, one entry per moving joint
///     panda_joint1: {viscous_friction: 0.0, coulomb_friction: 0.27,
///                    effort_limit: 87, velocity_limit: 2.175}  # limits optional
///   links:                             # optional, by URDF link name
///     panda_link1:
///       inertial: {mass: 4.97, com: [0, 0, -0.05], inertia: [ixx, ixy, ixz, iyy, iyz, izz]}
///       collision_spheres: [{center: [0, 0, -0.1], radius: 0.08}]
///   flexibility:                       # kind flexible: one per moving joint
///     panda_joint1: {rotor_inertia: 0.3, stiffness: 1.0e4, damping: 5.0,
///                    motor_viscous_friction: 0.1, motor_coulomb_friction: 0.2}
///
/// `urdf` is a path relative to the folder of the YAML file that gives it,
/// an absolute path, or `package://<package>/<path>`, found as
/// `<dir>/<package>/<path>` in the directories of the environment variable
/// CDI_PACKAGE_PATH (':'-separated), then in the project venv's
/// lib/python3*/site-packages/cmeel.prefix/share (where the example-robot-data
/// wheel puts its robots).

#include <string>
#include <vector>

#include "cdi/model/serial_chain.h"

namespace cdi::model {

/// Loads a robot from a cdi robot YAML (see the file comment), or a planar
/// arm file (config/arms/*.yaml: a `links` list and no `urdf`) as
/// ToSerialChain(LoadArmModel(path)).
/// @param yaml_path robot YAML file.
/// @returns the chain, checked by ValidateSerialChain; `source` names the
///   YAML file(s) and the URDF.
/// @throws ConfigError naming file, key, value and expectation for a bad
///   YAML entry (unknown keys included), a URDF that cannot be found (with
///   every place searched), an `extends` loop, or a root_link, tip_link or
///   locked joint that the URDF does not have or cannot take.
/// @throws UrdfError for a bad URDF (file, line, element, attribute).
/// @throws std::invalid_argument from ValidateSerialChain.
SerialChain LoadRobot(const std::string& yaml_path);

/// Where `package://<package>/<path>` URDF references are looked for, in
/// order: CDI_PACKAGE_PATH's directories, then the venv's cmeel.prefix/share.
std::vector<std::string> PackageSearchPath();

}  // namespace cdi::model
