# The robots' quick sweep, part of the main job (a few minutes on 2 cores):
# the Franka Panda (7 joints) and the UR5 (6), rigid and with flexible
# joints, realistic sensors, every shipped detector. Motions are drawn for
# each robot inside its joint limits and clear of the table
# (model/include/cdi/model/chain_motions.h), from seeds the calibration's moves do not use.
# 0.05 collision-free hours per robot: too few for a false-alarm rate of 1/h
# (config/sweeps/robots.yaml has ≥ 1 h per robot × sensor).
name: robots_quick
seed: 20261215                    # evaluation seeds derive from it (never the calibration seeds)
plant:
  integrator: rk2                 # as the planar sweeps (docs/reference/choices.md)
  accuracy: 1.0e-4
controller: config/controllers/robot_tracking.yaml   # computed torque (rigid), motor PD (flexible)
arms:                             # links: the ones with a segment to hit (a link whose next joint sits
                                  # at its own origin, as the Panda's links 1 and 5, has none)
  - {name: panda, file: config/robots/panda.yaml, links: [2, 4, 7]}
  - {name: panda_flexible, file: config/robots/panda_flexible.yaml, links: [2, 4, 7]}
  - {name: ur5, file: config/robots/ur5.yaml, links: [2, 3, 6]}
  - {name: ur5_flexible, file: config/robots/ur5_flexible.yaml, links: [2, 3, 6]}
model_errors:                     # the detectors' model of the plant
  - {name: m+3, mass_scale: 1.03, friction_scale: 1.0}
motions:
  - name: move                    # min-jerk back and forth between two reachable configurations
    trajectory: {type: reachable_move, seed: 501, speed_fraction: 0.3, min_move_time: 1.0, dwell: 0.25}
  - name: hold
    trajectory: {type: reachable_hold, seed: 502}
sensors:
  - {name: realistic, file: config/sensors/realistic.yaml}
detectors:
  observers:
    - {file: config/observers/first_order.yaml}
    - {file: config/observers/second_order.yaml}
    - {file: config/observers/second_order_low_gain.yaml}
    - {file: config/observers/momentum_glr.yaml}
    - {file: config/observers/sliding_mode.yaml}
    - {file: config/observers/kalman.yaml}
    - {file: config/observers/momentum_glr_ramp.yaml}   # the GLR with its ramp bank (slow contacts)
  threshold_scales: [0.85, 1.0, 1.25, 1.6]   # × the calibrated band half-width
calibration:                      # per robot × model error × sensor, every detector
  seeds: [101, 102]
  moves: {count: 4, seed: 9001, speed_fraction: 0.3}   # reachable min-jerk moves (ReachableCalibrationMoves)
  sinusoids: {count: 2, seed: 9101, amplitude_fraction: 0.1, frequency: [0.1, 0.8], speed_fraction: 0.3}
                                  # and a motion that reverses, as the planar arms' calibration: sinusoids
                                  # about reachable centres (ReachableCalibrationSinusoids), every joint at
                                  # its own frequency; the envelope of the moves' speeds, not a motion evaluated
  duration: 8.0                   # [s] per run
  settle: 1.5                     # [s] skipped; no detection before (hold-off)
  margin: 0.2
  margin_abs: 0.02                # [N·m]
  target_rate_per_hour: 1.0
  identify_model: true            # the detectors' link parameters identified from the calibration runs first
                                  # (docs/theory/identification.md), as the planar sweeps do: the +3 % mass
                                  # error otherwise stays in the residual, and a band calibrated on the moves
                                  # then fails on motions with more acceleration
collisions:
  profiles: [step, half_sine, obstacle, push, clamp]   # push on `hold`: the reports' push_still
  links: [2]                      # replaced by each robot's own links
  draws: 1
  magnitude: [2.0, 20.0]          # [N], log-uniform
  point: [0.3, 1.0]               # × the link's segment
  direction_deg: [60.0, 120.0]    # from the segment, at a uniform azimuth about it
  onset: [2.0, 4.0]               # [s], uniform
  ramp_time: 0.02
  impact_duration: 0.01
  window: 0.5
  settle_estimate: 0.1
  obstacle_stiffness: 1.0e6       # [Pa]
  obstacle_dissipation: 0.5       # [s/m]
  obstacle_radius: 0.03           # [m]
  push_rise_time: 1.0             # [s] a push rises linearly, then holds
  clamp_rise_time: 1.0            # [s] a clamp's creep reaches the drawn force this long after the onset
# isolation: the defaults (eq. 14 on every sample of the episode), as for
# the planar arms; isolation.refine_persistence_samples and
# isolation.episode_gap_samples change them (docs/guides/sweep.md).
false_alarms:
  hours_per_arm_sensor: 0.05
  run_duration: 60.0
limit_rates_per_hour: [10000, 1000, 100, 10, 1, 0.1]
