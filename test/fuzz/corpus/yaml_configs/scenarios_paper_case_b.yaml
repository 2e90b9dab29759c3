# The paper's case B (§4): as case A, but the 2 N force acts at the distal end
# of link 2, perpendicular to link 2: τ_e,2 = 0.8 N·m and
# τ_e,1 = 2 N·(0.4 m + 0.5 m·cos q2), changing as the arm turns.
name: paper_case_b
duration: 10.0
trajectory:
  type: constant_velocity
  q0: [0.0, 0.0]
  velocity: [2.0, 2.0]
forces:
  - link: 2
    point: [0.4, 0.0]
    frame: body
    vector: [0.0, 2.0]
    profile: step
    onset: 6.0
