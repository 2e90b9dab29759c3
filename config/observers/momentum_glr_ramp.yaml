# The GLR of momentum_glr.yaml with a second bank of windows that test for a
# ramp of τ_e (a torque that rises over 0.2–3 s: a person's push, a clamp),
# docs/theory/glr.md#slow-contacts. The step bank and everything else are
# momentum_glr's; g is the largest statistic of both banks, so one
# calibrated limit serves both. The ramp windows bracket the statistical
# limit's delay for a push rising over 1 s on the shipped robots, after a
# baseline of twice the longest window; the trend keeps the model error's
# drift over those 192 samples of motion out of θ̂. The fit's efficiency
# for each window and the calibrated limits with and without the trend:
# the theory page. On a flexible arm the test integrates the momentum of
# links and rotors together, in which the elastic torque of the two
# encoders cancels (balance: total); a rigid arm has one balance. A third
# bank, the still windows, tests for a ramp over a baseline of 384 samples
# without the trend, only while the arm stands still (every link angle
# within ±0.5 mrad over the window): at rest the model error is a constant
# torque the baseline takes whole, so those windows gather what a push adds
# over a few hundred milliseconds (docs/theory/glr.md#an-arm-that-holds-still).
name: momentum_glr_ramp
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
ramp_windows: [16, 32, 64]    # [samples] ramp test windows (a ramp of τ_e from their start; θ its value now)
ramp_baseline: 128            # [samples] before each ramp window
ramp_trend: true              # the ramp windows' baseline also absorbs a linear trend of the torque
still_windows: [32, 64, 128, 256]   # [samples] ramp windows tested only while the arm stands still
still_baseline: 384           # [samples] before each still window (a constant torque: no trend)
still_range: 1.0e-3           # [rad] the still windows are tested while every link angle stays within ±still_range/2
balance: total                # flexible arms: the momentum of links and rotors together (the elastic torque cancels)
friction_compensation: true
model_mass_scale: 1.03        # observer model: link masses +3 % (model error)
