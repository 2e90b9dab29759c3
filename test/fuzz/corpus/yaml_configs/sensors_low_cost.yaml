# A low-cost encoder: 2^14 counts per revolution (δ ≈ 384 µrad; quantization
# σ = δ/√12 ≈ 111 µrad), 10 µrad of white noise, velocity by backward
# difference over one control period (σ_v ≈ √2·111 µrad/1 ms ≈ 0.16 rad/s at
# 1 kHz). Stands for the 14-bit magnetic encoders of hobby and education arms.
name: low_cost
encoder_counts_per_rev: 16384
position_noise_std: 1.0e-5       # [rad]
velocity: difference
velocity_noise_std: 0.0          # [rad/s]
