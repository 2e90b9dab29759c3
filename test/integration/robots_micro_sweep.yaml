# A small robots sweep for the tests (test_robots_report.py): the rigid
# Panda, one drawn move and a hold, realistic sensors, two detectors, a
# step, a push (on the hold: a push while the arm holds still) and a clamp
# (on the move) on links 2 and 4, and a few collision-free seconds.
name: robots_micro
seed: 4343
plant: {integrator: rk2, accuracy: 1.0e-4}
controller: config/controllers/robot_tracking.yaml
arms:
  - {name: panda, file: config/robots/panda.yaml, links: [2, 4]}
model_errors:
  - {name: m+3, mass_scale: 1.03, friction_scale: 1.0}
motions:
  - name: move
    trajectory: {type: reachable_move, seed: 501}
  - name: hold
    trajectory: {type: reachable_hold, seed: 602}
sensors:
  - {name: realistic, file: config/sensors/realistic.yaml}
detectors:
  observers:
    - {file: config/observers/momentum_glr.yaml}
    - {file: config/observers/sliding_mode.yaml}
  threshold_scales: [1.0, 1.6]
calibration: {seeds: [101], moves: {count: 1, seed: 9001}, duration: 4.0, settle: 1.5, margin: 0.2,
              margin_abs: 0.02, target_rate_per_hour: 1.0, identify_model: false}
collisions:
  profiles: [step, push, clamp]
  links: [2]
  draws: 2
  magnitude: [8.0, 12.0]
  point: [0.5, 1.0]
  direction_deg: [70.0, 110.0]
  onset: [2.0, 2.5]
  ramp_time: 0.02
  impact_duration: 0.01
  window: 0.3
  settle_estimate: 0.1
  push_rise_time: 0.5
  clamp_rise_time: 0.5
false_alarms: {hours_per_arm_sensor: 0.003, run_duration: 5.0}
limit_rates_per_hour: [100, 1]
