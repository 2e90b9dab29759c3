# Flexible-joint two-link planar arm (Spong model, docs/theory/dynamics.md): the links
# of rigid_2link.yaml driven through elastic transmissions. Harmonic-drive-like
# stiffness; the locked-rotor link resonance is near sqrt(K/M_ii) ≈ 30 Hz.
# Units: SI.
name: flexible_2link
kind: flexible
gravity: [0.0, -9.81]
coulomb_smoothing_velocity: 0.01
links:
  - length: 0.5
    mass: 2.0
    com: [0.25, 0.0]
    inertia_com: 0.041667
    viscous_friction: 0.05
    coulomb_friction: 0.1
    joint:
      rotor_inertia: 0.05           # B, reflected to the link side [kg·m²]
      stiffness: 3000.0             # K [N·m/rad]
      damping: 0.5                  # D [N·m·s/rad]
      motor_viscous_friction: 0.05  # [N·m·s/rad]
      motor_coulomb_friction: 0.05  # [N·m]
  - length: 0.4
    mass: 1.2
    com: [0.2, 0.0]
    inertia_com: 0.016
    viscous_friction: 0.04
    coulomb_friction: 0.08
    joint:
      rotor_inertia: 0.02
      stiffness: 1500.0
      damping: 0.3
      motor_viscous_friction: 0.04
      motor_coulomb_friction: 0.04
