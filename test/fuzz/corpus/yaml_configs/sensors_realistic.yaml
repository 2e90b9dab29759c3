# A realistic encoder: 2^18 counts per revolution (≈ 24 µrad), 5 µrad of
# white noise, velocity from the backward difference of the measured angle
# over one control period (noise σ_v ≈ √2·σ_q/Δt plus quantization ≈ 0.02 rad/s at 1 kHz).
name: realistic
encoder_counts_per_rev: 262144
position_noise_std: 5.0e-6       # [rad]
velocity: difference
velocity_noise_std: 0.0          # [rad/s]
