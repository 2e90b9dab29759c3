# Second-order observer tuned for noisy (differenced) velocity: K1 = 20 /s is
# the high-frequency gain that passes velocity noise; the double pole at
# −10 /s (K2 = 100, K3 = 0) gives about the noise bandwidth of first_order.yaml
# (K_O = 5 /s) while still reacting with slope K1 at the step.
name: second_order_low_gain
kind: second_order
k1: 20.0                      # [1/s]
k2: 100.0                     # [1/s²]
k3: 0.0                       # [1/s]
friction_compensation: true
model_mass_scale: 1.03
