# Obstacle contact for comparing reaction strategies. The arm swings joint 1
# up at 0.5 rad/s (joint 2 held straight) and the sphere at the tip of link 2
# (radius 3 cm) runs into a ceiling at y = 0.25 m at t ≈ 3.0 s. The tracking
# controller keeps pushing (up to its torque limit) unless a reaction acts.
# Contact: Simbody compliant contact, Hertz modulus 1 MPa (a padded surface:
# ≈ 3.6 mm indentation at 50 N), Hunt–Crossley dissipation 0.5 s/m, no friction.
name: obstacle
duration: 6.0
trajectory:
  type: constant_velocity
  q0: [-1.25, 0.0]
  velocity: [0.5, 0.0]
forces: []
obstacle:
  link: 2
  sphere_center: [0.4, 0.0]   # link frame [m]
  sphere_radius: 0.03         # [m]
  wall_point: [0.0, 0.25]     # world [m]
  wall_normal: [0.0, -1.0]    # outward, into free space
  stiffness: 1.0e6            # [Pa]
  dissipation: 0.5            # [s/m]
