# Position-based GLR on the twice-integrated momentum balance
# (observer/include/cdi/observer/momentum_glr.h): no differentiated encoder
# enters it; a bank of windows tests for a step of τ_e against a quadratic
# baseline, all joints together (g = θ̂ᵀ Cov(θ̂)⁻¹ θ̂, χ² with 2 dof under
# noise alone; Cov from M̂(q), the friction's slope and, flexible, the
# joint stiffness, and the encoders' noise as tracked online). Its threshold
# is a limit on g (cdi-calibrate: the largest g of the calibration runs × 1.2,
# or the target-rate level; never below χ²₂ at that rate); its band, for
# isolation and plots, is ±√limit times the standard deviation of θ̂.
name: momentum_glr
kind: momentum_glr
windows: [4, 8, 16, 32]       # [samples] test windows (a step at their start)
baseline: 48                  # [samples] before the window, for the quadratic baseline
noise_std: 8.5e-6             # [rad] encoder noise g is scaled by (the realistic profile's)
velocity_window: 8            # [samples] β's velocity terms (friction, Cᵀq̇) use the second-order
velocity_order: 2             # backward difference (3q_k − 4q_{k−8} + q_{k−16})/(16Δt): no lag at a
                              # velocity reversal, noise 5.1σ/(16Δt) = 2.7e-3 rad/s, under a third of the
                              # Coulomb model's 0.01 rad/s (the differenced velocity's 0.012 would switch the
                              # model's friction at random near rest; a plain 4-sample average would
                              # lag the plant's switch at each reversal of a sinusoid)
noise_tracking_time: 0.2      # [s] running estimate of the encoders' noise (third differences); scales Cov up, never down
friction_velocity_error: 1.0  # the friction's velocity error once more as if independent per sample (near rest)
max_gap: 0.05                 # [s] the longest interval bridged (integrated over); a longer one restarts the test
long_interval: 0.01           # [s] a longer interval (and > 1.5 periods) inside a window gets an offset and a slope of D from its end on
friction_compensation: true
model_mass_scale: 1.03        # observer model: link masses +3 % (model error)
