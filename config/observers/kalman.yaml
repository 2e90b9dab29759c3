# A Kalman-filter disturbance observer on the generalized momentum, the peer
# of ext_observer's Kalman observer (Mamedov & Mikhel 2020;
# observer/include/cdi/observer/kalman_momentum_observer.h): state (p, τ_e)
# per joint, τ_e a random walk. The measurement noise is the realistic
# encoder's differenced velocity, √2 · 8.5 µrad / 1 ms; the random walk's
# intensity q sets the bandwidth, ≈ (q / (M² σ_v² Δt))^¼ ≈ 30 rad/s for M ≈ 1
# kg·m², about the other peers'. Its band is calibrated like every other's.
name: kalman
kind: kalman
torque_rate_variance: 0.1     # q [(N·m)²/s]
velocity_noise_std: 0.012     # σ_v [rad/s]
friction_compensation: true
model_mass_scale: 1.03
