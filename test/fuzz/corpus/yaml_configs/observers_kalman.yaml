# A Kalman-filter disturbance observer on the generalized momentum, the peer
# of ext_observer's Kalman observer (Mamedov & Mikhel 2020;
# observer/include/cdi/observer/kalman_momentum_observer.h): state (p, τ_e)
# per joint, τ_e a random walk. The measurement noise is the realistic
# encoder's differenced velocity, √2 · 8.5 µrad / 1 ms; the random walk's
# intensity q sets the bandwidth, ≈ (q / (M² σ_v² Δt))^¼ (≈ 50 rad/s for
# q = 1 and M ≈ 1 kg·m²). q chosen on a tuning sweep with its own seed (777,
# realistic sensors, both arms; not the evaluation's): q ∈ {0.01, 0.1, 1,
# 10}, best at 1 false alarm per hour q = 1 (the tuning sweep's report has
# the figures). Its band is calibrated like every other's.
name: kalman
kind: kalman
torque_rate_variance: 1.0     # q [(N·m)²/s]
velocity_noise_std: 0.012     # σ_v [rad/s]
friction_compensation: true
model_mass_scale: 1.03
