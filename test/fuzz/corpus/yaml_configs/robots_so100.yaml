# SO-100 (The Robot Studio's Standard Open Arm 100), a low-cost 5-joint arm
# with a jaw gripper, rigid. Keys: docs/guides/own-robot.md.
# Units: SI (m, kg, kg·m², rad, N·m, N·m·s/rad, rad/s, m/s²).
#
# Sensors: hobby-servo encoders. Run it with the low-cost sensor profile,
# config/sensors/low_cost.yaml (14-bit encoder, velocity by difference); the
# arm's Feetech STS3215 servos read 12 bits (4096 counts/rev), coarser still.
#
# Sources:
#  - URDF: example-robot-data 6.0.0 (PyPI wheel), robots/so_arm_description/
#    urdf/so100.urdf, from TheRobotStudio/SO-ARM100 (Apache-2.0). Inertials:
#    CAD values (the base's are the URDF's "approximate" ones; the base is
#    welded to the world and does not matter). Not identified; kept.
#  - Effort limit: the URDF says 35 N·m, far above the STS3215 servo's stall
#    torque (Feetech: about 30 kg·cm ≈ 2.9 N·m for the 12 V version); 2.9 N·m
#    is used. Velocity limits: the URDF's 1 rad/s, kept.
#  - Friction: no published identification. Hobby servos (≈ 1:345 spur gear
#    trains) are stiff to back-drive; a stated assumption: coulomb 0.05 N·m
#    (≈ 2 % of the stall torque), viscous 0.05 N·m·s/rad; capped on the wrist
#    where the joint's own friction rate (f_v + f_c/v_s)/M_ii at mid-range
#    would exceed 1000 /s: the URDF's inertials leave out the servos'
#    reflected rotor inertia, which dominates these light links, and against
#    the bare link inertia (wrist roll: 6.5e-5 kg·m²) a larger friction makes
#    the joint stiffer than the real one and the plant integrator crawls.
name: so100
kind: rigid
urdf: package://example-robot-data/robots/so_arm_description/urdf/so100.urdf
root_link: base
tip_link: gripper                  # the gripper link (the jaw welded to it)
locked_joints:
  - {joint: gripper, position: 0.0}   # the jaw joint (named 'gripper' in the URDF) [rad]
gravity: [0.0, 0.0, -9.81]
coulomb_smoothing_velocity: 0.05   # [rad/s]
joints:
  shoulder_pan:  {viscous_friction: 0.05, coulomb_friction: 0.05, effort_limit: 2.9}
  shoulder_lift: {viscous_friction: 0.05, coulomb_friction: 0.05, effort_limit: 2.9}
  elbow_flex:    {viscous_friction: 0.05, coulomb_friction: 0.05, effort_limit: 2.9}
  wrist_flex:    {viscous_friction: 0.01, coulomb_friction: 0.01, effort_limit: 2.9}
  wrist_roll:    {viscous_friction: 0.003, coulomb_friction: 0.003, effort_limit: 2.9}
# Collision spheres [m], link frames: coarse, along each link's segment to the
# next joint (not fitted to the meshes).
links:
  shoulder:  {collision_spheres: [{center: [0.0, 0.05, 0.015], radius: 0.03}]}
  upper_arm: {collision_spheres: [{center: [0.0, 0.056, 0.014], radius: 0.025}]}
  lower_arm: {collision_spheres: [{center: [0.0, 0.0026, 0.067], radius: 0.025}]}
  wrist:     {collision_spheres: [{center: [0.0, -0.03, 0.0], radius: 0.02}]}
  gripper:   {collision_spheres: [{center: [0.0, -0.05, 0.0], radius: 0.025}]}
