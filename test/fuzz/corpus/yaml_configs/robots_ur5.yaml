# Universal Robots UR5, 6 revolute joints, rigid. Keys: docs/guides/own-robot.md.
# Units: SI (m, kg, kg·m², rad, N·m, N·m·s/rad, rad/s, m/s²).
#
# Sources:
#  - URDF: example-robot-data 6.0.0 (PyPI wheel), robots/ur_description/urdf/
#    ur5_robot.urdf, from ROS-Industrial's universal_robot/ur_description
#    (BSD). Its inertials are the ROS-Industrial model's (link masses from
#    Universal Robots, inertias of uniform cylinders): not identified. No
#    identified inertial set is used here: the URDF's are kept.
#  - Friction: no published identification is used. A modest default,
#    scaled like the Panda's identified friction (Gaz et al. 2019: Coulomb
#    amplitudes 0.3–2.4 % of each joint's effort limit): coulomb = 1 % of the
#    effort limit, viscous = the same torque at 1 rad/s.
name: ur5
kind: rigid
urdf: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
root_link: base_link               # (the URDF's root 'world' is welded to it)
tip_link: tool0                    # UR's flange frame, welded to wrist_3_link: the tool
gravity: [0.0, 0.0, -9.81]
coulomb_smoothing_velocity: 0.05   # [rad/s]
joints:
  shoulder_pan_joint:  {viscous_friction: 1.5, coulomb_friction: 1.5}
  shoulder_lift_joint: {viscous_friction: 1.5, coulomb_friction: 1.5}
  elbow_joint:         {viscous_friction: 1.5, coulomb_friction: 1.5}
  wrist_1_joint:       {viscous_friction: 0.28, coulomb_friction: 0.28}
  wrist_2_joint:       {viscous_friction: 0.28, coulomb_friction: 0.28}
  wrist_3_joint:       {viscous_friction: 0.28, coulomb_friction: 0.28}
# Collision spheres [m], link frames: coarse, along each link's segment to the
# next joint (not fitted to the meshes).
links:
  shoulder_link: {collision_spheres: [{center: [0.0, 0.0, 0.0], radius: 0.075}]}
  upper_arm_link:
    collision_spheres: [{center: [0.0, 0.0, 0.1], radius: 0.06}, {center: [0.0, 0.0, 0.212], radius: 0.06},
                        {center: [0.0, 0.0, 0.325], radius: 0.06}]
  forearm_link:
    collision_spheres: [{center: [0.0, 0.0, 0.1], radius: 0.05}, {center: [0.0, 0.0, 0.2], radius: 0.05},
                        {center: [0.0, 0.0, 0.3], radius: 0.05}]
  wrist_1_link: {collision_spheres: [{center: [0.0, 0.05, 0.0], radius: 0.045}]}
  wrist_2_link: {collision_spheres: [{center: [0.0, 0.0, 0.05], radius: 0.045}]}
  wrist_3_link: {collision_spheres: [{center: [0.0, 0.06, 0.0], radius: 0.04}]}
