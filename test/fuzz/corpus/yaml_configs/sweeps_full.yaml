# The full sweep (one documented command; it prints its wall time):
#   scripts/in-netns.sh .venv/bin/python apps/cdi-run/cdi-run sweep --sweep config/sweeps/full.yaml --out out/sweep-full
# Both arms; model errors of the detectors' model: link masses ±3 % and
# friction ±20 %; six motions (constant speed 0.5, 2 and 3 rad/s, sinusoid,
# minimum-jerk point-to-point, holding still); four force profiles on both
# links with 3 draws each of magnitude, point, direction and onset; three
# sensor profiles; every shipped detector at seven threshold scales; and
# 1 collision-free hour per arm × sensor for the false-alarm rates.
name: full
seed: 20261214
plant:
  integrator: rk2
  accuracy: 1.0e-4
controller: config/controllers/tracking.yaml
arms:
  - {name: rigid, file: config/arms/rigid_2link.yaml}
  - {name: flexible, file: config/arms/flexible_2link.yaml}
model_errors:
  - {name: m+3_f+20, mass_scale: 1.03, friction_scale: 1.2}
  - {name: m-3_f-20, mass_scale: 0.97, friction_scale: 0.8}
motions:
  - name: const0.5
    trajectory: {type: constant_velocity, q0: [0.0, 0.0], velocity: [0.5, 0.5]}
  - name: const2
    trajectory: {type: constant_velocity, q0: [0.0, 0.0], velocity: [2.0, 2.0]}
  - name: const3
    trajectory: {type: constant_velocity, q0: [0.0, 0.0], velocity: [3.0, -3.0]}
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
  threshold_scales: [0.7, 0.85, 1.0, 1.25, 1.6, 2.0, 2.5]
calibration:
  speeds: [0.5, 1.0, 2.0, 3.0]
  seeds: [101, 102]
  duration: 8.0
  settle: 1.5
  margin: 0.2
  margin_abs: 0.02
  target_rate_per_hour: 1.0
  # Model-error compensation (sim/include/cdi/sim/calibration.h): the
  # detectors' link parameters are identified from these runs first. A
  # motion that reverses excites inertia and friction: a sinusoid unlike the
  # evaluated one (other amplitudes, frequencies, centre); the evaluated
  # sinusoid, point-to-point moves and holding still stay unseen.
  identify_model: true
  reversal_motions:
    - {type: sinusoid, q0: [0.3, -0.2], amplitude: [0.5, 0.9], frequency: [0.7, 0.3]}
collisions:
  profiles: [step, ramp, half_sine, obstacle]
  links: [1, 2]
  draws: 3
  magnitude: [0.5, 10.0]
  point: [0.2, 1.0]
  direction_deg: [30.0, 150.0]
  onset: [2.0, 4.0]
  ramp_time: 0.02
  impact_duration: 0.01
  window: 0.5
  settle_estimate: 0.1
  obstacle_stiffness: 1.0e6
  obstacle_dissipation: 0.5
  obstacle_radius: 0.03
false_alarms:
  hours_per_arm_sensor: 1.0
  run_duration: 60.0
limit_rates_per_hour: [10000, 1000, 100, 10, 1, 0.1]
