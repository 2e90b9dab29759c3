# The GLR of momentum_glr.yaml for a recording at 100 Hz (cdi-import
# --rate 100, cdi-observer --rate 100). Its windows, baseline and velocity
# window count samples: at 100 Hz momentum_glr.yaml's would span ten times
# the time they span at 1 kHz (a quadratic baseline over most of a move).
# Here they span about what they span at 1 kHz, one sample (10 ms) at least:
# windows 10–40 ms, baseline 50 ms, velocity difference over 10 ms.
# Everything else is momentum_glr.yaml's (docs/guides/recording.md#the-sample-rate).
name: momentum_glr_100hz
kind: momentum_glr
windows: [1, 2, 4]            # [samples] test windows (a step at their start)
baseline: 5                   # [samples] before the window, for the quadratic baseline
noise_std: 8.5e-6             # [rad] encoder noise g is scaled by (the realistic profile's)
velocity_window: 1            # [samples] β's velocity terms: the second-order backward difference over 10 ms
velocity_order: 2             # (3q_k − 4q_{k−1} + q_{k−2})/(2Δt)
noise_tracking_time: 0.2      # [s] running estimate of the encoders' noise (third differences); scales Cov up, never down
friction_velocity_error: 1.0  # the friction's velocity error once more as if independent per sample (near rest)
max_gap: 0.05                 # [s] the longest interval bridged (integrated over); a longer one restarts the test
long_interval: 0.01           # [s] a longer interval (and > 1.5 periods) inside a window gets an offset and a slope of D from its end on
friction_compensation: true
model_mass_scale: 1.03        # observer model: link masses +3 % (model error)
