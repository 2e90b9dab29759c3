# Second-order momentum observer (the paper's r_new, stable reading of eq. 10):
#   r/τ_e = (K1 s + K2)/(s² + (K1 + K3) s + K2)     (eq. 12)
# Poles at −321 and −779 /s; r reaches ≈ 70 % of a step in τ_e after one
# 1 ms period. High gains amplify velocity noise (K1 is the high-frequency gain).
name: second_order
kind: second_order
k1: 1000.0                    # [1/s]
k2: 250000.0                  # [1/s²]
k3: 100.0                     # [1/s]  (K3 ≠ 0: the damping term of eq. 10)
friction_compensation: true
model_mass_scale: 1.03
