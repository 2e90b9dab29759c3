# Joint-space tracking controller (cdi-reaction, tracking mode).
# Rigid arm: computed torque on the controller's model
#   τ = M̂(q)(q̈_d + Kp e + Kd ė) + Ĉ(q,q̇)q̇ + ĝ(q) + τ̂_f(q̇),  e = q_d − q.
# Flexible arm: motor-side PD around the rigid feedforward
#   τ_d = M̂(q_d)q̈_d + Ĉ(q_d,q̇_d)q̇_d + ĝ(q_d) + τ̂_f(q̇_d),  θ_d = q_d + K⁻¹τ_d,
#   τ = τ_d + τ̂_f,θ(q̇_d) + Kp_m(θ_d − θ) + Kd_m(q̇_d − θ̇).
computed_torque:
  kp: [400.0, 400.0]      # [1/s²]  (ω = 20 rad/s)
  kd: [40.0, 40.0]        # [1/s]   (critically damped)
motor_pd:
  kp: [300.0, 150.0]      # [N·m/rad]
  kd: [6.0, 3.0]          # [N·m·s/rad]
torque_limit: [60.0, 30.0] # symmetric saturation [N·m]
model_mass_scale: 1.0     # controller's model mass = plant mass × this
