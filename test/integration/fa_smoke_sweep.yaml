# A collision-free smoke sweep for test_fa_report.py: the false-alarm
# campaign's pipeline (cdi-sweep, merge, fa_report) in seconds of CPU.
name: fa_smoke
seed: 5150
plant: {integrator: rk2, accuracy: 1.0e-4}
controller: config/controllers/tracking.yaml
arms:
  - {name: rigid, file: config/arms/rigid_2link.yaml}
model_errors:
  - {name: m+3, mass_scale: 1.03, friction_scale: 1.0}
motions:
  - name: sine
    trajectory: {type: sinusoid, q0: [0.0, 0.5], amplitude: [0.8, 0.6], frequency: [0.4, 0.6]}
sensors:
  - {name: realistic, file: config/sensors/realistic.yaml}
detectors:
  observers:
    - {file: config/observers/second_order.yaml}
    - {file: config/observers/momentum_glr.yaml}
  threshold_scales: [0.5, 1.0]
calibration: {speeds: [2.0], seeds: [101, 102], duration: 3.5, settle: 1.5, margin: 0.2, margin_abs: 0.02, target_rate_per_hour: 100.0}
collisions:
  profiles: [step]
  links: [1]
  draws: 0                        # collision-free: false alarms only
  magnitude: [1.0, 10.0]
  point: [0.3, 1.0]
  direction_deg: [60.0, 120.0]
  onset: [2.0, 2.5]
  ramp_time: 0.02
  impact_duration: 0.01
  window: 0.3
  settle_estimate: 0.1
false_alarms: {hours_per_arm_sensor: 0.01, run_duration: 12.0}
limit_rates_per_hour: [100, 1]
