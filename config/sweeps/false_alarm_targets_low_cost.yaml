# The false-alarm and calibration-accuracy campaign of false_alarm_targets.yaml
# with the 14-bit encoder (config/sensors/low_cost.yaml) instead of the
# realistic one, the detectors assuming its noise (detector_noise: profile);
# everything else as there, its own evaluation seed. Run and report it as
# that one:
#   .venv/bin/python apps/cdi-run/cdi-run sweep --sweep config/sweeps/false_alarm_targets_low_cost.yaml --out $SCRATCH/fa_low_cost --slurm --shards 21 --cpus-per-task 4
# then: .venv/bin/python -m cdi_tools.fa_report --campaign $SCRATCH/fa_low_cost
name: false_alarm_targets_low_cost
seed: 20261220                    # evaluation seeds derive from it (never the calibration seeds)
plant:
  integrator: rk2                 # the ≥ 50× setting for long sweeps (docs/reference/choices.md)
  accuracy: 1.0e-4
controller: config/controllers/tracking.yaml
arms:
  - {name: rigid, file: config/arms/rigid_2link.yaml}
  - {name: flexible, file: config/arms/flexible_2link.yaml}
model_errors:                     # the detectors' model of the plant (as config/sweeps/full.yaml)
  - {name: m+3_f+20, mass_scale: 1.03, friction_scale: 1.2}
  - {name: m-3_f-20, mass_scale: 0.97, friction_scale: 0.8}
motions:                          # none of them a calibration motion
  - name: sine                    # the sweeps' evaluated sinusoid
    trajectory: {type: sinusoid, q0: [0.0, 0.5], amplitude: [0.8, 0.6], frequency: [0.4, 0.6]}
  - name: sine_slow
    trajectory: {type: sinusoid, q0: [-0.3, 0.8], amplitude: [0.6, 0.8], frequency: [0.25, 0.5]}
  - name: p2p
    trajectory: {type: min_jerk, q0: [-0.5, 0.3], q1: [0.7, 1.2], move_time: 1.0, dwell: 0.25}
  - name: p2p_long
    trajectory: {type: min_jerk, q0: [0.9, -0.6], q1: [-0.4, 0.9], move_time: 1.5, dwell: 0.5}
  - name: hold
    trajectory: {type: hold, q0: [0.4, 0.8]}
sensors:
  - {name: low_cost, file: config/sensors/low_cost.yaml, detector_noise: profile}   # the detectors assume its 14-bit noise
detectors:
  observers:
    - {file: config/observers/first_order.yaml}
    - {file: config/observers/second_order.yaml}
    - {file: config/observers/second_order_low_gain.yaml}
    - {file: config/observers/momentum_glr.yaml}
    - {file: config/observers/sliding_mode.yaml}
    - {file: config/observers/kalman.yaml}
  threshold_scales: [0.85, 1.0, 1.25, 1.6, 2.0]   # × the band calibrated for each target rate
calibration:                      # per arm × model error × sensor, every detector
  speeds: [0.5, 1.0, 2.0, 3.0]
  seeds: [101, 102]
  duration: 8.0
  settle: 1.5
  margin: 0.2
  margin_abs: 0.02
  target_rates_per_hour: [1.0, 10.0, 100.0]   # thresholds for each, from these runs (the axis)
  null_floor: episodes            # the GLR's χ² floor counted per excursion, as alarms are (calibration.h)
  identify_model: true
  reversal_motions:
    - {type: sinusoid, q0: [0.3, -0.2], amplitude: [0.5, 0.9], frequency: [0.7, 0.3]}
collisions:                       # draws: 0, no collision runs; the rest only has to be valid
  profiles: [step]
  links: [1]
  draws: 0
  magnitude: [0.5, 10.0]
  point: [0.2, 1.0]
  direction_deg: [30.0, 150.0]
  onset: [2.0, 4.0]
  ramp_time: 0.02
  impact_duration: 0.01
  window: 0.5
  settle_estimate: 0.1
false_alarms:
  hours_per_arm_sensor: 10.3      # [h] of collision-free runs, cycled over model errors and motions:
                                  # ≥ 10 h of exposure after each run's 1.5 s hold-off
  run_duration: 60.0              # [s] per run (the first calibration.settle of each is hold-off)
limit_rates_per_hour: [100, 10, 1]
