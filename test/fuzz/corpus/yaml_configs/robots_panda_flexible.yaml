# Franka Emika Panda with elastic joints (Spong 1987 model): everything of
# panda.yaml, plus a rotor and an elastic transmission per joint. Units: SI.
#
# M(q)q̈ + C q̇ + g + τ_f = K(θ−q) + D(θ̇−q̇) + τ_e
# B θ̈ + K(θ−q) + D(θ̇−q̇) + τ_f,θ = τ
# (M. W. Spong, "Modeling and Control of Elastic Joint Robots", ASME J. Dyn.
# Syst. Meas. Control 109(4):310–319, 1987.)
#
# Franka publishes no joint stiffness, rotor inertia or motor friction; none
# is identified here. The values are harmonic-drive-like, of the literature's
# order, and stated with how they were chosen:
#  - stiffness K: ~1e4 N·m/rad for the large joints, as for the harmonic-drive
#    joints of the DLR LWR III / KUKA LWR (A. Albu-Schäffer, C. Ott,
#    G. Hirzinger, "A Unified Passivity-based Control Framework for Position,
#    Torque and Impedance Control of Flexible Joint Robots", IJRR 26(1), 2007;
#    A. Albu-Schäffer, G. Hirzinger, "Parameter identification and passivity
#    based joint control for a 7 DOF torque controlled light weight robot",
#    ICRA 2001), half that for the small wrist drives (12 N·m joints);
#  - rotor inertia B, reflected to the link side, B = J_m·N²: J_m ≈ 3e-5 kg·m²
#    (large frameless motors) and 1e-5 kg·m² (wrist), N = 100 (harmonic drive)
#    → 0.3 and 0.1 kg·m²; the locked-link resonance √(K/B) ≈ 180 and 220 rad/s
#    (≈ 30 Hz), as for the planar flexible arm;
#  - damping D = 2ζ√(K·B) with ζ = 0.05 (lightly damped transmission);
#  - motor-side friction, a modest assumption: Coulomb ≈ 0.25 % (large) and
#    0.8 % (wrist) of the effort limit, viscous 0.1 and 0.05 N·m·s/rad.
# The link-side friction stays Gaz et al. 2019's (panda.yaml): the Panda's
# joint torque sensors sit on the link side, so that is the friction they saw.
extends: panda.yaml
name: panda_flexible
kind: flexible
flexibility:
  panda_joint1: {rotor_inertia: 0.3, stiffness: 1.0e4, damping: 5.5, motor_viscous_friction: 0.1, motor_coulomb_friction: 0.2}
  panda_joint2: {rotor_inertia: 0.3, stiffness: 1.0e4, damping: 5.5, motor_viscous_friction: 0.1, motor_coulomb_friction: 0.2}
  panda_joint3: {rotor_inertia: 0.3, stiffness: 1.0e4, damping: 5.5, motor_viscous_friction: 0.1, motor_coulomb_friction: 0.2}
  panda_joint4: {rotor_inertia: 0.3, stiffness: 1.0e4, damping: 5.5, motor_viscous_friction: 0.1, motor_coulomb_friction: 0.2}
  panda_joint5: {rotor_inertia: 0.1, stiffness: 5.0e3, damping: 2.2, motor_viscous_friction: 0.05, motor_coulomb_friction: 0.1}
  panda_joint6: {rotor_inertia: 0.1, stiffness: 5.0e3, damping: 2.2, motor_viscous_friction: 0.05, motor_coulomb_friction: 0.1}
  panda_joint7: {rotor_inertia: 0.1, stiffness: 5.0e3, damping: 2.2, motor_viscous_friction: 0.05, motor_coulomb_friction: 0.1}
