# Position-based GLR on the twice-integrated momentum balance
# (observer/include/cdi/observer/momentum_glr.h): no differentiated encoder
# enters it; a bank of windows tests for a step of τ_e against a quadratic
# baseline, all joints together (g = |M⁻¹θ̂|²/(σ²|w|²), χ² with 2 dof under
# noise alone). Its threshold is a limit on g (cdi-calibrate: the largest g
# of the calibration runs × 1.2); its band, for isolation and plots, is
# ±√limit times the standard deviation of θ̂.
name: momentum_glr
kind: momentum_glr
windows: [4, 8, 16, 32]       # [samples] test windows (a step at their start)
baseline: 48                  # [samples] before the window, for the quadratic baseline
noise_std: 8.5e-6             # [rad] encoder noise g is scaled by (the realistic profile's)
velocity_window: 4            # [samples] β's velocity terms use (q_k − q_{k−4})/4Δt: the smallest
                              # window whose velocity noise √2σ/(mΔt) = 3e-3 rad/s is under a third of
                              # the Coulomb model's 0.01 rad/s (1 sample: 0.012, friction switches at
                              # random at rest); lag 2 ms
friction_compensation: true
model_mass_scale: 1.03        # observer model: link masses +3 % (model error)
