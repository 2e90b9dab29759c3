# A small sweep for the tests (test_sweep.py): both arms, two motions, two
# sensor profiles, five force profiles (three fast, the slow push and
# clamp), two threshold scales.
name: micro
seed: 4242
plant: {integrator: rk2, accuracy: 1.0e-4}
controller: config/controllers/tracking.yaml
arms:
  - {name: rigid, file: config/arms/rigid_2link.yaml}
  - {name: flexible, file: config/arms/flexible_2link.yaml}
model_errors:
  - {name: m+3_f+20, mass_scale: 1.03, friction_scale: 1.2}
motions:
  - name: const2
    trajectory: {type: constant_velocity, q0: [0.0, 0.0], velocity: [2.0, 2.0]}
  - name: p2p
    trajectory: {type: min_jerk, q0: [-0.5, 0.3], q1: [0.7, 1.2], move_time: 1.0, dwell: 0.25}
sensors:
  - {name: ideal, file: config/sensors/ideal.yaml}
  - {name: realistic, file: config/sensors/realistic.yaml}
detectors:
  observers:
    - {file: config/observers/first_order.yaml}
    - {file: config/observers/second_order.yaml}
    - {file: config/observers/second_order_low_gain.yaml}
    - {file: config/observers/momentum_glr.yaml}
  threshold_scales: [1.0, 1.6]
calibration: {speeds: [1.0, 2.0], seeds: [101, 102], duration: 4.0, settle: 1.5, margin: 0.2, margin_abs: 0.02, target_rate_per_hour: 1.0}
collisions:
  profiles: [step, half_sine, obstacle, push, clamp]
  links: [1, 2]
  draws: 1
  magnitude: [1.0, 10.0]
  point: [0.3, 1.0]
  direction_deg: [60.0, 120.0]
  onset: [2.0, 3.0]
  ramp_time: 0.02
  impact_duration: 0.01
  window: 0.3
  settle_estimate: 0.1
  push_rise_time: 0.5
  clamp_rise_time: 0.5
false_alarms: {hours_per_arm_sensor: 0.005, run_duration: 20.0}
limit_rates_per_hour: [10000, 1000, 100, 10, 1]
