# A tiny sweep, seconds of CPU: the Slurm test (test/integration/test_slurm.py)
# and the sharding benchmark (cdi_tools.bench_slurm) run it many times. Both
# arms, one motion, realistic sensors, two detectors at two threshold scales;
# its figures mean nothing beyond "it ran and merged".
name: tiny
seed: 777001
plant: {integrator: rk2, accuracy: 1.0e-4}
controller: config/controllers/tracking.yaml
arms:
  - {name: rigid, file: config/arms/rigid_2link.yaml}
  - {name: flexible, file: config/arms/flexible_2link.yaml}
model_errors:
  - {name: m+3, mass_scale: 1.03, friction_scale: 1.0}
motions:
  - name: const2
    trajectory: {type: constant_velocity, q0: [0.0, 0.0], velocity: [2.0, 2.0]}
sensors:
  - {name: realistic, file: config/sensors/realistic.yaml}
detectors:
  observers:
    - {file: config/observers/second_order.yaml}
    - {file: config/observers/momentum_glr.yaml}
  threshold_scales: [1.0, 1.6]
calibration: {speeds: [2.0], seeds: [101, 102], duration: 3.5, settle: 1.5, margin: 0.2, margin_abs: 0.02, target_rate_per_hour: 1.0}
collisions:
  profiles: [step, half_sine]
  links: [1, 2]
  draws: 1
  magnitude: [1.0, 10.0]
  point: [0.3, 1.0]
  direction_deg: [60.0, 120.0]
  onset: [2.0, 2.5]
  ramp_time: 0.02
  impact_duration: 0.01
  window: 0.3
  settle_estimate: 0.1
false_alarms: {hours_per_arm_sensor: 0.004, run_duration: 5.0}
limit_rates_per_hour: [100, 1]
