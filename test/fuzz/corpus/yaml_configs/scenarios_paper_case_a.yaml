# The paper's case A (§4): both joints track a constant 2 rad/s; at t = 6 s a
# 2 N force is applied at the distal end of link 1. The paper gives no force
# direction: cdi applies it perpendicular to the link (body frame +y), which
# makes τ_e,1 = 2 N · 0.5 m = 1 N·m and τ_e,2 = 0.
name: paper_case_a
duration: 10.0                      # [s]
trajectory:
  type: constant_velocity
  q0: [0.0, 0.0]                    # [rad]
  velocity: [2.0, 2.0]              # [rad/s]
forces:
  - link: 1                         # 1-based
    point: [0.5, 0.0]               # in the link frame [m] (distal end)
    frame: body                     # direction fixed in: body | world
    vector: [0.0, 2.0]              # [N]
    profile: step                   # step | ramp | pulse | half_sine
    onset: 6.0                      # [s]
