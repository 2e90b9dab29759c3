# SO-100 with elastic joints (Spong 1987 model): everything of so100.yaml plus
# a rotor and an elastic transmission per joint. Units: SI.
#
# Not a harmonic drive: the STS3215 servo is a small coreless motor behind a
# ≈ 1:345 spur gear train. Nothing here is published or identified; the values
# are a stated assumption of that drive's order:
#  - rotor inertia B = J_m·N² with J_m ≈ 1e-7 kg·m² and N ≈ 345 → 0.012 kg·m²
#    (link side; it dominates the links' own inertias, ~1e-4 kg·m²);
#  - stiffness K = 30 N·m/rad (gear-train compliance: ~1 mrad per 0.03 N·m),
#    √(K/B) ≈ 50 rad/s (8 Hz);
#  - damping D = 2ζ√(K·B), ζ = 0.05;
#  - motor friction: coulomb 0.03 N·m, viscous 0.02 N·m·s/rad.
extends: so100.yaml
name: so100_flexible
kind: flexible
flexibility:
  shoulder_pan:  {rotor_inertia: 0.012, stiffness: 30.0, damping: 0.06, motor_viscous_friction: 0.02, motor_coulomb_friction: 0.03}
  shoulder_lift: {rotor_inertia: 0.012, stiffness: 30.0, damping: 0.06, motor_viscous_friction: 0.02, motor_coulomb_friction: 0.03}
  elbow_flex:    {rotor_inertia: 0.012, stiffness: 30.0, damping: 0.06, motor_viscous_friction: 0.02, motor_coulomb_friction: 0.03}
  wrist_flex:    {rotor_inertia: 0.012, stiffness: 30.0, damping: 0.06, motor_viscous_friction: 0.02, motor_coulomb_friction: 0.03}
  wrist_roll:    {rotor_inertia: 0.012, stiffness: 30.0, damping: 0.06, motor_viscous_friction: 0.02, motor_coulomb_friction: 0.03}
