# Franka Emika Panda, 7 revolute joints, rigid. cdi robot file: the URDF
# gives kinematics, limits and inertials; this file adds what a URDF lacks.
# Every key is documented in docs/guides/own-robot.md. Units: SI (m, kg,
# kg·m², rad, N·m, N·m·s/rad, rad/s, m/s²).
#
# Sources:
#  - URDF: example-robot-data 6.0.0 (PyPI wheel), robots/panda_description/
#    urdf/panda.urdf, from franka_ros' franka_description (Apache-2.0).
#  - Identified parameters: C. Gaz, M. Cognetti, A. Oliva, P. Robuffo
#    Giordano, A. De Luca, "Dynamic Identification of the Franka Emika Panda
#    Robot With Retrieval of Feasible Parameters Using Penalty-Based
#    Optimization", IEEE RA-L 4(4):4147–4154, 2019 (supplementary material,
#    tables VIII–IX; the authors' code: FrankaEmikaPandaDynModel).
name: panda
kind: rigid                        # rigid | flexible (see panda_flexible.yaml)
urdf: package://example-robot-data/robots/panda_description/urdf/panda.urdf
root_link: panda_link0             # welded to the world at `base`
tip_link: panda_hand               # the hand (and fingers) welded to link 7
locked_joints:                     # joints off the arm's path, welded at [m]
  - {joint: panda_finger_joint1, position: 0.0}   # fingers closed
  - {joint: panda_finger_joint2, position: 0.0}   # (mimics finger 1)
gravity: [0.0, 0.0, -9.81]         # world frame [m/s²]
# v_s of the smooth Coulomb term τ_c·tanh(q̇/v_s) [rad/s]. Gaz et al.'s
# friction is the sigmoid φ1/(1+exp(−φ2(q̇+φ3))) − const = (φ1/2)·tanh(φ2(q̇+φ3)/2)
# + const: per joint v_s = 2/φ2 = 0.12–0.39 rad/s; one v_s for the arm, the
# median's order (cdi has one v_s per robot).
coulomb_smoothing_velocity: 0.2
base: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}   # panda_link0 in the world
tool: {xyz: [0.0, 0.0, 0.1034], rpy: [0.0, 0.0, 0.0]} # TCP between the fingertips, in panda_hand
# Link-side joint friction τ_f = viscous·q̇ + coulomb·tanh(q̇/v_s): Gaz et
# al. 2019's identified sigmoid amplitudes, coulomb = φ1/2 with
# φ1 = [0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.56489] N·m;
# their model has no viscous term (viscous 0); their offsets φ3 (a few
# 0.01 rad/s) are dropped. Effort [N·m] and velocity [rad/s] limits: the
# URDF's (Franka's datasheet values), not overridden.
joints:
  panda_joint1: {viscous_friction: 0.0, coulomb_friction: 0.273075}
  panda_joint2: {viscous_friction: 0.0, coulomb_friction: 0.43612}
  panda_joint3: {viscous_friction: 0.0, coulomb_friction: 0.32034}
  panda_joint4: {viscous_friction: 0.0, coulomb_friction: 0.6397}
  panda_joint5: {viscous_friction: 0.0, coulomb_friction: 0.41952}
  panda_joint6: {viscous_friction: 0.0, coulomb_friction: 0.151505}
  panda_joint7: {viscous_friction: 0.0, coulomb_friction: 0.282445}
# Per link (URDF link name): `inertial` replaces the URDF's (mass [kg], com
# in the link frame [m], inertia about the COM in link-frame axes
# [ixx, ixy, ixz, iyy, iyz, izz] kg·m²); `collision_spheres` in the link
# frame [m] for contact with obstacles.
# Inertials of links 1–7: Gaz et al. 2019's identified, physically feasible
# values (the URDF carries the same numbers; they are stated here so the
# identified set is pinned). Link 1's COM z is unobservable (link 1 only
# turns about z through its origin); the URDF's −0.04762 is kept (the
# authors' V-REP export sets it to 0). The hand (0.73 kg) and fingers
# (2 × 0.015 kg) keep the URDF's (CAD) values: not identified.
# Collision spheres: coarse, placed by hand along each link's segment to the
# next joint (not fitted to the meshes).
links:
  panda_link1:
    inertial: {mass: 4.970684, com: [3.875e-3, 2.081e-3, -4.762e-2],
               inertia: [7.0337e-1, -1.3900e-4, 6.7720e-3, 7.0661e-1, 1.9169e-2, 9.1170e-3]}
    collision_spheres: [{center: [0.0, 0.0, -0.15], radius: 0.08}, {center: [0.0, 0.0, 0.0], radius: 0.08}]
  panda_link2:
    inertial: {mass: 0.646926, com: [-3.141e-3, -2.872e-2, 3.495e-3],
               inertia: [7.9620e-3, -3.9250e-3, 1.0254e-2, 2.8110e-2, 7.0400e-4, 2.5995e-2]}
    collision_spheres: [{center: [0.0, -0.1, 0.0], radius: 0.07}]
  panda_link3:
    inertial: {mass: 3.228604, com: [2.7518e-2, 3.9252e-2, -6.6502e-2],
               inertia: [3.7242e-2, -4.7610e-3, -1.1396e-2, 3.6155e-2, -1.2805e-2, 1.0830e-2]}
    collision_spheres: [{center: [0.0, 0.0, -0.1], radius: 0.07}, {center: [0.08, 0.0, 0.0], radius: 0.07}]
  panda_link4:
    inertial: {mass: 3.587895, com: [-5.317e-2, 1.04419e-1, 2.7454e-2],
               inertia: [2.5853e-2, 7.7960e-3, -1.3320e-3, 1.9552e-2, 8.6410e-3, 2.8323e-2]}
    collision_spheres: [{center: [0.0, 0.0, 0.0], radius: 0.07}, {center: [-0.08, 0.1, 0.0], radius: 0.06}]
  panda_link5:
    inertial: {mass: 1.225946, com: [-1.1953e-2, 4.1065e-2, -3.8437e-2],
               inertia: [3.5549e-2, -2.1170e-3, -4.0370e-3, 2.9474e-2, 2.2900e-4, 8.6270e-3]}
    collision_spheres: [{center: [0.0, 0.0, -0.22], radius: 0.06}, {center: [0.0, 0.06, -0.1], radius: 0.05}]
  panda_link6:
    inertial: {mass: 1.666555, com: [6.0149e-2, -1.4117e-2, -1.0517e-2],
               inertia: [1.9640e-3, 1.0900e-4, -1.1580e-3, 4.3540e-3, 3.4100e-4, 5.4330e-3]}
    collision_spheres: [{center: [0.0, 0.0, 0.0], radius: 0.06}, {center: [0.088, 0.0, 0.0], radius: 0.05}]
  panda_link7:
    inertial: {mass: 7.35522e-1, com: [1.0517e-2, -4.252e-3, 6.1597e-2],
               inertia: [1.2516e-2, -4.2800e-4, -1.1960e-3, 1.0027e-2, -7.4100e-4, 4.8150e-3]}
    collision_spheres: [{center: [0.0, 0.0, 0.07], radius: 0.05}]
  panda_hand:
    collision_spheres: [{center: [0.0, 0.0, 0.04], radius: 0.06}, {center: [0.0, 0.0, 0.09], radius: 0.04}]
