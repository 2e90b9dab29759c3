# Ideal sensors: the true state, exactly.
name: ideal
encoder_counts_per_rev: 0        # 0 = no quantization
position_noise_std: 0.0          # [rad]
velocity: true                   # true | difference (backward difference of measured angle)
velocity_noise_std: 0.0          # [rad/s], added to the true velocity (velocity: true only)
