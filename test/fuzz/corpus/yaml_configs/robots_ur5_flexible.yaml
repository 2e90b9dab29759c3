# UR5 with elastic joints (Spong 1987 model): everything of ur5.yaml plus a
# rotor and an elastic transmission per joint. Units: SI.
#
# Universal Robots publishes no joint stiffness or rotor inertia; nothing
# here is identified. Harmonic-drive-like values of the literature's order,
# chosen as for panda_flexible.yaml (see its comments for the references):
#  - stiffness K: 2e4 N·m/rad for the three 150 N·m joints (larger drives
#    than the Panda's 87 N·m ones; harmonic drives of this size are rated
#    at 1e4–1e5 N·m/rad), 4e3 N·m/rad for the 28 N·m wrist joints;
#  - rotor inertia B = J_m·N²: J_m ≈ 4e-5 and 1e-5 kg·m², N = 100 → 0.4 and
#    0.1 kg·m² (link side); √(K/B) ≈ 220 and 200 rad/s (≈ 35 Hz);
#  - damping D = 2ζ√(K·B), ζ = 0.05;
#  - motor friction, a modest assumption: Coulomb 0.5 % of the effort limit,
#    viscous 0.2 (large) and 0.05 (wrist) N·m·s/rad.
extends: ur5.yaml
name: ur5_flexible
kind: flexible
flexibility:
  shoulder_pan_joint:  {rotor_inertia: 0.4, stiffness: 2.0e4, damping: 8.9, motor_viscous_friction: 0.2, motor_coulomb_friction: 0.75}
  shoulder_lift_joint: {rotor_inertia: 0.4, stiffness: 2.0e4, damping: 8.9, motor_viscous_friction: 0.2, motor_coulomb_friction: 0.75}
  elbow_joint:         {rotor_inertia: 0.4, stiffness: 2.0e4, damping: 8.9, motor_viscous_friction: 0.2, motor_coulomb_friction: 0.75}
  wrist_1_joint:       {rotor_inertia: 0.1, stiffness: 4.0e3, damping: 2.0, motor_viscous_friction: 0.05, motor_coulomb_friction: 0.14}
  wrist_2_joint:       {rotor_inertia: 0.1, stiffness: 4.0e3, damping: 2.0, motor_viscous_friction: 0.05, motor_coulomb_friction: 0.14}
  wrist_3_joint:       {rotor_inertia: 0.1, stiffness: 4.0e3, damping: 2.0, motor_viscous_friction: 0.05, motor_coulomb_friction: 0.14}
