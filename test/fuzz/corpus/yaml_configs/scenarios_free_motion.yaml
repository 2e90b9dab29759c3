# Collision-free run of the paper's motion (2 rad/s on both joints).
name: free_motion
duration: 10.0
trajectory:
  type: constant_velocity
  q0: [0.0, 0.0]
  velocity: [2.0, 2.0]
forces: []
