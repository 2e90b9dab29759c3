�# Joint-space tracking for any robot of config/robots/ (the laws of
# tracking.yaml), with one value for every joint where a value does not
# depend on the joint's size:
#   rigid:    computed torque on the controller's model, τ = M̂(q)(q̈_d + Kp e + Kd ė) + Ĉq̇ + ĝ + τ̂_f
#   flexible: motor-side PD around the rigid feedforward; each joint's gains
#             follow from its rotor inertia B: kp = B ω², kd = 2 ζ B ω.
computed_torque:
  kp: 400.0               # [1/s²]  (ω = 20 rad/s), every joint
  kd: 40.0                # [1/s]   (critically damped)
motor_pd:
  bandwidth: 30.0         # ω [rad/s] of the motor loop B θ̈ = −kp θ − kd θ̇
  damping_ratio: 1.0      # ζ [−]
# torque_limit: absent, so each joint saturates at its description's effort
# limit (the URDF's <limit effort=...>, or the robot YAML's effort_limit).
model_mass_scale: 1.0     # controller's model mass = plant mass × this
