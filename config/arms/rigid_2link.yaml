# Rigid two-link planar arm in a vertical plane (cdi's stand-in for the
# paper's ADAMS model, whose parameters the paper does not give).
# Aluminium-tube-like links: COM at mid-length, slender-rod inertia m l²/12.
# Units: SI (m, kg, kg·m², N·m·s/rad, N·m, m/s², rad/s).
name: rigid_2link
kind: rigid                       # rigid | flexible
gravity: [0.0, -9.81]             # world x–y plane, y up [m/s²]
coulomb_smoothing_velocity: 0.01  # τ_c·tanh(q̇/v_s) [rad/s]
links:
  - length: 0.5                   # [m]
    mass: 2.0                     # [kg]
    com: [0.25, 0.0]              # in the link frame, x along the link [m]
    inertia_com: 0.041667         # about z through the COM [kg·m²] (= m l²/12)
    viscous_friction: 0.05        # [N·m·s/rad]
    coulomb_friction: 0.1         # [N·m]
  - length: 0.4
    mass: 1.2
    com: [0.2, 0.0]
    inertia_com: 0.016
    viscous_friction: 0.04
    coulomb_friction: 0.08
