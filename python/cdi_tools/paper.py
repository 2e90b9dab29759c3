"""The paper benchmark (Zhang et al. 2021, §4; docs/guides/paper-benchmark.md), over LCM.

For each arm {rigid, flexible} and case {A: 2 N at the end of link 1,
B: at the end of link 2} one distributed run (cdi-plant, cdi-reaction in
tracking mode, cdi-observer with every observer side by side, lcm-logger),
once with ideal sensors (the paper's noise-free simulation) and once with the
realistic sensor profile. Thresholds come from cdi-calibrate on the paper's
2 rad/s motion (r0 table, seeds 101 and 102; the runs use seed 7). Results
are computed from the recorded logs only.
"""

import json
import os
import subprocess
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

from cdi_tools import atomic, launcher, logs, paths

ARMS = {"rigid": "config/arms/rigid_2link.yaml", "flexible": "config/arms/flexible_2link.yaml"}
CASES = {"A": "config/scenarios/paper_case_a.yaml", "B": "config/scenarios/paper_case_b.yaml"}
OBSERVERS = {
    "first_order": "config/observers/first_order.yaml",
    "second_order": "config/observers/second_order.yaml",
    "second_order_low_gain": "config/observers/second_order_low_gain.yaml",
    "momentum_glr": "config/observers/momentum_glr.yaml",
    "sliding_mode": "config/observers/sliding_mode.yaml",  # peers from the literature
    "kalman": "config/observers/kalman.yaml",
}
SENSORS = {"ideal": "config/sensors/ideal.yaml", "realistic": "config/sensors/realistic.yaml"}
ONSET_S = 6.0
# Paper Figs. 8-11 (second order = the paper's r_new, first order = r_old);
# None: "residual unchanged" / not reported.
PAPER: dict[tuple[str, str], dict[str, float | None]] = {
    ("A", "second_order"): {"joint1": 6.000, "joint2": None},
    ("A", "first_order"): {"joint1": 6.6, "joint2": None},
    ("B", "second_order"): {"joint1": 6.002, "joint2": 6.002},
    ("B", "first_order"): {"joint1": 6.47, "joint2": 6.625},
}


@dataclass(frozen=True)
class ObserverRow:
    """One run x observer of the paper benchmark (analyse): its detection and residual figures."""

    arm: str
    case: str
    sensor: str
    observer: str
    true_link: int  # the link the force acts on
    detected: bool
    detect_time_s: float | None  # the latched collision's time [s]
    delay_ms: float | None  # detect_time_s - ONSET_S [ms]
    false_alarm: bool  # latched before the onset
    latch_link: int | None
    isolated_link: int | None  # the link the last status names
    joint_first_exit_s: list[float | None]  # per joint, when its residual first left the band [s]
    force_estimate_N: list[float] | None  # the first COLLISION_EVENT's planar force estimate [N]
    steady_r_Nm: list[float]  # mean residual over 9-10 s [N m]
    steady_r_minus_r0_Nm: list[float]  # the same with the calibrated model error removed [N m]
    steady_tau_e_Nm: list[float]  # mean true external torque over 9-10 s [N m]
    paper_detect_time_s: float | None  # the paper's detection time for this case and observer [s]
    paper_joint_times_s: dict[str, float | None] | None  # the paper's times per joint [s]
    log: str  # the run's log, beside results.json
    log_complete: bool  # every per-step channel holds every step
    udp_receive_drops: int | None = None  # the kernel's drops during the run (None: not counted)

    def to_dict(self) -> dict[str, Any]:
        """As results.json holds it (the fields in this order)."""
        return asdict(self)


@dataclass(frozen=True)
class ObstacleRow:
    """One obstacle run (contact_figures): the contact and the reaction's modes."""

    peak_force_N: float
    contact_duration_s: float
    impulse_Ns: float  # [N s]
    first_contact_s: float | None
    detect_time_s: float | None
    mode_switches: list[tuple[float, int]]  # (time [s], reaction mode) as the mode changed
    log: str  # the run's log, beside results.json
    log_complete: bool  # every per-step channel holds every step
    strategy: str | None = None  # the reaction strategy (run_obstacle)
    detector: str | None = None  # the detector the reflex follows, realistic sensors (run_obstacle_detectors)
    udp_receive_drops: int | None = None  # the kernel's drops during the run (None: not counted)

    def to_dict(self) -> dict[str, Any]:
        """As results.json holds it: the figures, then strategy or detector where set, then the drops."""
        d = asdict(self)
        for k in ("strategy", "detector"):
            if d[k] is None:
                del d[k]
        return d


def _mean(vectors: Sequence[Sequence[float]]) -> list[float]:
    n = len(vectors)
    return [sum(v[i] for v in vectors) / n for i in range(len(vectors[0]))] if n else []


def analyse(log_path: str, arm: str, case: str, sensor: str, scenario_link: int) -> list[ObserverRow]:
    """Per observer: the detection and residual figures, from the log."""
    log = logs.read(log_path)
    truth = logs.messages(log, "GROUND_TRUTH")
    complete = not any(logs.missing_steps(log).values()) and len(logs.messages(log, "ARM_STATE")) == 10001
    tail_truth = [m.tau_ext for m in truth if m.sim_time >= 9.0]
    rows: list[ObserverRow] = []
    for name in OBSERVERS:
        # Detection from the per-step status stream (one lost message cannot
        # hide it); the single COLLISION_EVENT only adds the force estimate.
        status = logs.messages(log, f"OBSERVER_STATUS_{name}")
        latched = next((m for m in status if m.collision), None)
        events = logs.messages(log, f"COLLISION_EVENT_{name}")
        e = events[0] if events else None
        last = status[-1] if status else None
        exits = [next((m.sim_time for m in status if m.outside[j]), None) for j in range(2)]
        paper = PAPER.get((case, name), {})
        paper_time = paper.get("joint1") if scenario_link == 1 else (paper.get("joint2") or paper.get("joint1"))
        t_det = latched.collision_time if latched else None
        rows.append(
            ObserverRow(
                arm=arm,
                case=case,
                sensor=sensor,
                observer=name,
                true_link=scenario_link,
                detected=latched is not None,
                detect_time_s=t_det,
                delay_ms=(t_det - ONSET_S) * 1e3 if t_det is not None else None,
                false_alarm=bool(t_det is not None and t_det < ONSET_S),
                latch_link=latched.collision_link if latched else None,
                isolated_link=last.collision_link if last and last.collision else None,
                joint_first_exit_s=exits,
                force_estimate_N=list(e.force_estimate_world[:2]) if e else None,
                steady_r_Nm=_mean([m.residual for m in status if m.sim_time >= 9.0]),
                # r − r0: the estimate with the calibrated model error removed (what should equal τ_e).
                steady_r_minus_r0_Nm=_mean(
                    [[r - r0 for r, r0 in zip(m.residual, m.r0)] for m in status if m.sim_time >= 9.0]
                ),
                steady_tau_e_Nm=_mean(tail_truth),
                paper_detect_time_s=paper_time,
                paper_joint_times_s=paper or None,
                log=os.path.basename(log_path),
                log_complete=complete,
            )
        )
    return rows


STRATEGIES = ["none", "stop", "zero_gravity", "reflex"]
OBSTACLE = "config/scenarios/obstacle.yaml"


def contact_figures(log_path: str, observer: str = "second_order") -> ObstacleRow:
    """Peak contact force [N], contact duration [s], impulse [N·s], first
    contact [s], the reaction's mode switches, from the log."""
    log = logs.read(log_path)
    t: list[float] = []
    f: list[float] = []
    for m in logs.messages(log, "GROUND_TRUTH"):
        t.append(m.sim_time)
        f.append(
            sum((x.force_world[0] ** 2 + x.force_world[1] ** 2) ** 0.5 for x in m.forces if x.source == 1)
        )  # external_force_t.OBSTACLE
    dt = t[1] - t[0] if len(t) > 1 else 1e-3
    touching = [ti for ti, fi in zip(t, f) if fi > 0]
    status = logs.messages(log, "REACTION_STATUS")
    switches: list[tuple[float, int]] = []
    last = None
    for m in status:
        if m.mode != last:
            switches.append((m.sim_time, m.mode))
            last = m.mode
    latched = next((m for m in logs.messages(log, f"OBSERVER_STATUS_{observer}") if m.collision), None)
    return ObstacleRow(
        peak_force_N=max(f) if f else 0.0,
        contact_duration_s=len(touching) * dt,
        impulse_Ns=sum(f) * dt,
        first_contact_s=touching[0] if touching else None,
        detect_time_s=latched.collision_time if latched else None,
        mode_switches=switches,
        log=os.path.basename(log_path),
        log_complete=not any(logs.missing_steps(log).values()),
    )


def run_obstacle(out_dir: str, url: str | None, progress: Callable[[str], None]) -> list[ObstacleRow]:
    cfg = OBSERVERS["second_order"]
    th = launcher.calibrate(ARMS["rigid"], cfg, os.path.join(out_dir, "threshold_obstacle.yaml"))
    rows = []
    for strategy in STRATEGIES:
        progress(f"cdi-run paper: obstacle, reaction '{strategy}' over LCM ...")
        with launcher.Run(out_dir, url=url, log_name=f"obstacle_{strategy}.lcm") as r:
            r.start_logger()
            r.start("observer", launcher.observer_argv(ARMS["rigid"], [cfg], [th]))
            r.start(
                "reaction",
                launcher.reaction_argv(
                    ARMS["rigid"],
                    OBSTACLE,
                    reaction=f"config/controllers/reaction_{strategy}.yaml",
                    observer="second_order",
                ),
            )
            r.start("plant", launcher.plant_argv(ARMS["rigid"], OBSTACLE, wait_for=("reaction", "observer")))
            r.wait(["plant", "reaction", "observer"])
            r.drain_logger()
            r.stop_all()
        rows.append(replace(contact_figures(r.log_path), strategy=strategy, udp_receive_drops=r.udp_receive_drops))
    return rows


# What the obstacle stands for, and its limits (ISO/TS 15066:2016, Annex A,
# Table A.2, maximum permissible force for quasi-static contact; transient
# contact: twice that for this region). Check against your copy of the
# standard before relying on them.
ISO_TS_15066_REGION = "hand and fingers (palm)"
ISO_TS_15066_QUASI_STATIC_N = 140.0
ISO_TS_15066_TRANSIENT_N = 280.0


def run_obstacle_detectors(out_dir: str, url: str | None, progress: Callable[[str], None]) -> list[ObstacleRow]:
    """The obstacle with realistic sensors, the reflex triggered by each
    detector in turn, each calibrated for 1 false alarm per hour on the
    constant-velocity family (seeds 101, 102; the run uses seed 7)."""
    rows = []
    for name, cfg in OBSERVERS.items():
        th = launcher.calibrate(
            ARMS["rigid"],
            cfg,
            os.path.join(out_dir, f"threshold_obstacle_realistic_{name}.yaml"),
            sensor=SENSORS["realistic"],
            extra=["--target-rate", "1"],
        )
        progress(f"cdi-run paper: obstacle, realistic sensors, reflex on '{name}' over LCM ...")
        with launcher.Run(out_dir, url=url, log_name=f"obstacle_realistic_{name}.lcm") as r:
            r.start_logger()
            r.start("observer", launcher.observer_argv(ARMS["rigid"], [cfg], [th]))
            r.start(
                "reaction",
                launcher.reaction_argv(
                    ARMS["rigid"], OBSTACLE, reaction="config/controllers/reaction_reflex.yaml", observer=name
                ),
            )
            r.start(
                "plant",
                launcher.plant_argv(
                    ARMS["rigid"], OBSTACLE, sensor=SENSORS["realistic"], seed=7, wait_for=("reaction", "observer")
                ),
            )
            r.wait(["plant", "reaction", "observer"])
            r.drain_logger()
            r.stop_all()
        rows.append(
            replace(contact_figures(r.log_path, observer=name), detector=name, udp_receive_drops=r.udp_receive_drops)
        )
    return rows


def run(
    out_dir: str, url: str | None = None, progress: Callable[[str], None] = print
) -> tuple[list[ObserverRow], list[ObstacleRow], dict[str, Any]]:
    """cdi-run paper: calibrates, runs every arm x sensor x case and the obstacle, writes results.json.

    @returns (rows per run x observer, obstacle rows, the reference's JSON per arm)
    """
    os.makedirs(out_dir, exist_ok=True)
    t_start = time.monotonic()
    thresholds: dict[tuple[str, str, str], str] = {}
    for arm, arm_cfg in ARMS.items():
        for sensor, sensor_cfg in SENSORS.items():
            for name, cfg in OBSERVERS.items():
                path = os.path.join(out_dir, f"threshold_{arm}_{sensor}_{name}.yaml")
                launcher.calibrate(arm_cfg, cfg, path, sensor=sensor_cfg, extra=["--speeds", "2", "--table-speed", "2"])
                thresholds[(arm, sensor, name)] = path
    progress(f"cdi-run paper: thresholds calibrated ({time.monotonic() - t_start:.0f} s)")
    rows = []
    for arm, arm_cfg in ARMS.items():
        for sensor, sensor_cfg in SENSORS.items():
            for case, case_cfg in CASES.items():
                tag = f"{arm}_{sensor}_case{case}"
                progress(f"cdi-run paper: {tag}: plant + reaction + observer + lcm-logger over LCM ...")
                with launcher.Run(out_dir, url=url, log_name=f"{tag}.lcm") as r:
                    r.start_logger()
                    r.start(
                        "observer",
                        launcher.observer_argv(
                            arm_cfg, list(OBSERVERS.values()), [thresholds[(arm, sensor, n)] for n in OBSERVERS]
                        ),
                    )
                    r.start("reaction", launcher.reaction_argv(arm_cfg, case_cfg))
                    r.start(
                        "plant",
                        launcher.plant_argv(
                            arm_cfg, case_cfg, sensor=sensor_cfg, seed=7, wait_for=("reaction", "observer")
                        ),
                    )
                    r.wait(["plant", "reaction", "observer"])
                    r.drain_logger()
                    r.stop_all()
                link = 1 if case == "A" else 2
                rows += [
                    replace(row, udp_receive_drops=r.udp_receive_drops)
                    for row in analyse(r.log_path, arm, case, sensor, link)
                ]
    obstacle = run_obstacle(out_dir, url, progress)
    obstacle_detectors = run_obstacle_detectors(out_dir, url, progress)
    reference = {}
    for arm, arm_cfg in ARMS.items():
        path = os.path.join(out_dir, f"reference_{arm}.json")
        subprocess.run(
            [
                paths.app("cdi-reference"),
                "--arm",
                paths.config(arm_cfg),
                "--scenario",
                paths.config(CASES["A"]),
                "--controller",
                paths.config("config/controllers/tracking.yaml"),
                "--observer",
                paths.config(OBSERVERS["first_order"]),
                "--observer",
                paths.config(OBSERVERS["second_order"]),
                "--json",
                path,
            ],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        with open(path) as f:
            reference[arm] = json.load(f)
    with atomic.open_atomic(os.path.join(out_dir, "results.json")) as f:
        json.dump(
            {
                "runs": [row.to_dict() for row in rows],
                "obstacle": [row.to_dict() for row in obstacle],
                "obstacle_detectors": [row.to_dict() for row in obstacle_detectors],
                "reference": reference,
                "wall_time_s": time.monotonic() - t_start,
            },
            f,
            indent=2,
        )
    return rows, obstacle + obstacle_detectors, reference
