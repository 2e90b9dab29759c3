# First-order momentum observer (De Luca & Mattone 2003; the paper's r_old):
#   r/τ_e = K_O/(s + K_O). K_O = 5 /s (time constant 0.2 s) stands in for the
# paper's slow baseline (it detected after 0.47–0.6 s); the paper gives no gains.
name: first_order
kind: first_order
k_o: 5.0                      # [1/s]
friction_compensation: true   # β includes the model's τ̂_f(q̇)
model_mass_scale: 1.03        # observer model: link masses +3 % (model error)
