�# The 7-joint Franka Panda (config/robots/panda*.yaml) on a minimum-jerk move
# between two configurations inside its limits and above the table, back and
# forth; at t = 2.6 s, on the way back, 5 N at the middle of link 4 (between
# joints 4 and 5: half of joint 5's origin in link 4's frame), across the
# link and perpendicular to joint 4's axis (z of the link frame), so that
# τ_e,4 = 5 N · 0.196 m ≈ 0.98 N·m. Spatial arm: points and vectors (x, y, z).
name: panda_link4
duration: 4.0                       # [s]
trajectory:
  type: min_jerk
  q0: [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8]     # [rad]
  q1: [0.5, 0.0, 0.3, -1.8, 0.2, 1.8, 0.5]      # [rad]
  move_time: 1.5                    # [s]
  dwell: 0.25                       # [s]
forces:
  - link: 4                         # 1-based
    point: [-0.04125, 0.192, 0.0]   # in the link frame [m]
    frame: body
    vector: [-4.8885, -1.0503, 0.0] # [N]
    profile: step
    onset: 2.6                      # [s]
