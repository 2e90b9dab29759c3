# UFACTORY xArm7, 7 revolute joints, rigid. Keys: docs/guides/own-robot.md.
# Units: SI (m, kg, kg·m², rad, N·m, N·m·s/rad, rad/s, m/s²).
#
# Sources:
#  - URDF: example-robot-data 6.0.0 (PyPI wheel), robots/xarm_description/
#    urdf/xarm7.urdf, from UFACTORY's xarm_ros2 (BSD-3-Clause). Inertials:
#    UFACTORY's CAD values, not identified; no identified set is published
#    that we use, so the URDF's are kept. The URDF's <dynamics damping
#    friction> are Gazebo tuning and are not read.
#  - Friction: no published identification is used; the same modest default
#    as ur5.yaml: coulomb = 1 % of the effort limit, viscous = the same
#    torque at 1 rad/s (the Panda's identified Coulomb friction is 0.3–2.4 %
#    of its effort limits, Gaz et al. 2019), capped where the joint's own
#    friction rate (f_v + f_c/v_s)/M_ii at mid-range would exceed 1000 /s
#    (joints 1, 5, 7). The URDF's inertials leave out the motors' reflected
#    rotor inertia, which dominates a real wrist; against the bare link
#    inertia (joint 7: 1.4e-4 kg·m²) a larger friction makes the joint
#    stiffer than any real one, and the explicit plant integrator crawls.
name: xarm7
kind: rigid
urdf: package://example-robot-data/robots/xarm_description/urdf/xarm7.urdf
root_link: link_base               # (the URDF's root 'world' is welded to it)
tip_link: link_eef                 # flange frame, welded to link7
gravity: [0.0, 0.0, -9.81]
coulomb_smoothing_velocity: 0.05   # [rad/s]
joints:
  joint1: {viscous_friction: 0.45, coulomb_friction: 0.45}
  joint2: {viscous_friction: 0.5, coulomb_friction: 0.5}
  joint3: {viscous_friction: 0.3, coulomb_friction: 0.3}
  joint4: {viscous_friction: 0.3, coulomb_friction: 0.3}
  joint5: {viscous_friction: 0.18, coulomb_friction: 0.18}
  joint6: {viscous_friction: 0.2, coulomb_friction: 0.2}
  joint7: {viscous_friction: 0.006, coulomb_friction: 0.006}
# Collision spheres [m], link frames: coarse, along each link's segment to the
# next joint (not fitted to the meshes).
links:
  link1: {collision_spheres: [{center: [0.0, 0.0, 0.0], radius: 0.07}]}
  link2: {collision_spheres: [{center: [0.0, -0.1, 0.0], radius: 0.06}, {center: [0.0, -0.2, 0.0], radius: 0.06}]}
  link3: {collision_spheres: [{center: [0.03, 0.0, 0.0], radius: 0.06}]}
  link4: {collision_spheres: [{center: [0.025, -0.11, 0.0], radius: 0.055}, {center: [0.05, -0.23, 0.0], radius: 0.055}]}
  link5: {collision_spheres: [{center: [0.0, 0.0, 0.0], radius: 0.05}]}
  link6: {collision_spheres: [{center: [0.04, 0.05, 0.0], radius: 0.05}]}
  link7: {collision_spheres: [{center: [0.0, 0.0, 0.0], radius: 0.04}]}
