# xArm7 with elastic joints (Spong 1987 model): everything of xarm7.yaml plus
# a rotor and an elastic transmission per joint. Units: SI.
#
# UFACTORY publishes no joint stiffness or rotor inertia; nothing here is
# identified. Harmonic-drive-like values of the literature's order (the
# xArm's joints use harmonic reducers), chosen as for panda_flexible.yaml
# (see its comments for the references), scaled to the joints' effort limits:
#  - stiffness K: 1e4 (50 N·m joints), 5e3 (30 N·m), 3e3 N·m/rad (20 N·m);
#  - rotor inertia B = J_m·N², N = 100: 0.2, 0.1, 0.05 kg·m² (link side);
#    √(K/B) ≈ 220–245 rad/s (35–39 Hz);
#  - damping D = 2ζ√(K·B), ζ = 0.05;
#  - motor friction, a modest assumption: Coulomb 0.5 % of the effort limit,
#    viscous 0.1 / 0.05 / 0.05 N·m·s/rad.
extends: xarm7.yaml
name: xarm7_flexible
kind: flexible
flexibility:
  joint1: {rotor_inertia: 0.2, stiffness: 1.0e4, damping: 4.5, motor_viscous_friction: 0.1, motor_coulomb_friction: 0.25}
  joint2: {rotor_inertia: 0.2, stiffness: 1.0e4, damping: 4.5, motor_viscous_friction: 0.1, motor_coulomb_friction: 0.25}
  joint3: {rotor_inertia: 0.1, stiffness: 5.0e3, damping: 2.2, motor_viscous_friction: 0.05, motor_coulomb_friction: 0.15}
  joint4: {rotor_inertia: 0.1, stiffness: 5.0e3, damping: 2.2, motor_viscous_friction: 0.05, motor_coulomb_friction: 0.15}
  joint5: {rotor_inertia: 0.1, stiffness: 5.0e3, damping: 2.2, motor_viscous_friction: 0.05, motor_coulomb_friction: 0.15}
  joint6: {rotor_inertia: 0.05, stiffness: 3.0e3, damping: 1.2, motor_viscous_friction: 0.05, motor_coulomb_friction: 0.1}
  joint7: {rotor_inertia: 0.05, stiffness: 3.0e3, damping: 1.2, motor_viscous_friction: 0.05, motor_coulomb_friction: 0.1}
