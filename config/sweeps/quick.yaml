# The quick sweep, part of the main job (a few minutes on 2 cores): both
# arms, one model error, four motions, the three sensor profiles, every
# shipped detector at five threshold scales; 2 force draws per case and
# 0.1 collision-free hours per arm × sensor (too few for a false-alarm rate
# of 1/h: the full sweep, config/sweeps/full.yaml, has ≥ 1 h).
name: quick
seed: 20261213                    # evaluation seeds derive from it (never the calibration seeds)
plant:
  integrator: rk2                 # the ≥ 50× setting for long sweeps (docs/reference/choices.md)
  accuracy: 1.0e-4
controller: config/controllers/tracking.yaml
arms:
  - {name: rigid, file: config/arms/rigid_2link.yaml}
  - {name: flexible, file: config/arms/flexible_2link.yaml}
model_errors:                     # the detectors' model of the plant
  - {name: m+3, mass_scale: 1.03, friction_scale: 1.0}
motions:
  - name: const2                  # the paper's motion
    trajectory: {type: constant_velocity, q0: [0.0, 0.0], velocity: [2.0, 2.0]}
  - name: sine
    trajectory: {type: sinusoid, q0: [0.0, 0.5], amplitude: [0.8, 0.6], frequency: [0.4, 0.6]}
  - name: p2p
    trajectory: {type: min_jerk, q0: [-0.5, 0.3], q1: [0.7, 1.2], move_time: 1.0, dwell: 0.25}
  - name: hold
    trajectory: {type: hold, q0: [0.4, 0.8]}
sensors:
  - {name: ideal, file: config/sensors/ideal.yaml}
  - {name: realistic, file: config/sensors/realistic.yaml}
  - {name: low_cost, file: config/sensors/low_cost.yaml}
detectors:
  observers:
    - {file: config/observers/first_order.yaml}
    - {file: config/observers/second_order.yaml}
    - {file: config/observers/second_order_low_gain.yaml}
    - {file: config/observers/momentum_glr.yaml}
    - {file: config/observers/sliding_mode.yaml}   # peers from the literature
    - {file: config/observers/kalman.yaml}
    - {file: config/observers/momentum_glr_ramp.yaml}   # the GLR with its ramp bank (slow contacts)
  threshold_scales: [0.7, 0.85, 1.0, 1.25, 1.6]   # × the calibrated band half-width
calibration:                      # per arm × model error × sensor, every detector
  speeds: [0.5, 1.0, 2.0, 3.0]    # constant-velocity runs [rad/s]
  seeds: [101, 102]
  duration: 8.0                   # [s] per run
  settle: 1.5                     # [s] skipped; no detection before (hold-off)
  margin: 0.2                     # K5 = (1 + margin) × largest excursion + margin_abs
  margin_abs: 0.02                # [N·m]
  target_rate_per_hour: 1.0       # scale 1 = this false-alarm rate: Gumbel fit of 1 s block maxima
                                  # of the calibration runs (margins then only shape the band)
  identify_model: true            # fit the detectors' link parameters to these runs first (calibration.h)
  reversal_motions:               # a motion that reverses: excites inertia and friction for the fit
    - {type: sinusoid, q0: [0.3, -0.2], amplitude: [0.5, 0.9], frequency: [0.7, 0.3]}
                                  # unlike the evaluated sinusoid: that one, p2p and hold stay unseen
collisions:
  profiles: [step, ramp, half_sine, obstacle, push, clamp]
                                  # push: a person pushing (on `hold`: while the arm holds still, the
                                  # reports' push_still); clamp: creeping into an obstacle that blocks
                                  # it; both follow every other run of the plan (their seeds too)
  links: [1, 2]
  draws: 2
  magnitude: [0.5, 10.0]          # [N], log-uniform
  point: [0.2, 1.0]               # × link length, uniform
  direction_deg: [45.0, 135.0]    # in the link frame from the link axis, uniform
  onset: [2.0, 4.0]               # [s], uniform: a random phase of the motion
  ramp_time: 0.02                 # [s]
  impact_duration: 0.01           # [s] half-sine impact
  window: 0.5                     # [s] a latch later than this after onset is a miss
  settle_estimate: 0.1            # [s] second force estimate after the latch
  obstacle_stiffness: 1.0e6       # [Pa] Hertz modulus (a padded surface)
  obstacle_dissipation: 0.5       # [s/m] Hunt–Crossley
  obstacle_radius: 0.03           # [m] sphere on the link
  push_rise_time: 1.0             # [s] the push's linear rise, then it holds; window: + window
  clamp_rise_time: 1.0            # [s] the clamp's creep brings the static force to the drawn magnitude
                                  # this long after the onset, and it grows on; window: + window
false_alarms:
  hours_per_arm_sensor: 0.1       # collision-free time per arm × sensor [h]
  run_duration: 60.0              # [s] per run
limit_rates_per_hour: [10000, 1000, 100, 10, 1, 0.1]
