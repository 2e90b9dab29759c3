"""A closed-loop run of cdi-plant and cdi-reaction over LCM, recorded by
lcm-logger, and its summary."""

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

from cdi_tools import launcher, logs

# The launcher's auth_report() of the last run() (for the run's report; None before the first).
last_auth: launcher.AuthReport | None = None
# The LCM URL the last run() had its bus on (the leased one when none was given).
last_url: str | None = None


def run(
    out_dir: str,
    arm: str,
    scenario: str,
    sensor: str = "config/sensors/ideal.yaml",
    duration: float | None = None,
    seed: int = 1,
    prefix: str = "",
    url: str | None = None,
    log_name: str = "closed_loop.lcm",
    mode: str = "lockstep",
    traffic: str = "by-need",
    extra: Sequence[str] = (),
    hosts: int = 1,
    faults: str | None = None,
    insecure: bool = False,
    key_file: str | None = None,
) -> tuple[str, float]:
    """Runs plant + reaction (lockstep or realtime); returns (log path, wall
    seconds). The launcher places plant and reaction on the first CPU and
    the loggers on the last; `extra` goes to both processes. `insecure`:
    the bus unsigned; `key_file`: an operator-installed key instead of a
    fresh one (docs/guides/security.md)."""
    with launcher.Run(
        out_dir,
        url=url,
        prefix=prefix,
        log_name=log_name,
        traffic=traffic,
        hosts=hosts,
        faults=faults,
        insecure=insecure,
        key_file=key_file,
    ) as r:
        r.start_logger()
        t0 = time.monotonic()
        r.start("reaction", launcher.reaction_argv(arm, scenario, extra=list(extra)))
        r.start(
            "plant",
            launcher.plant_argv(
                arm, scenario, sensor=sensor, duration=duration, seed=seed, mode=mode, extra=list(extra)
            ),
        )
        r.wait(["plant", "reaction"])
        wall = time.monotonic() - t0
        r.drain_logger()
        r.stop_all()
        global last_auth, last_url
        last_auth = r.auth_report()
        last_url = r.url
        return r.log_path, wall


@dataclass(frozen=True)
class ClosedLoopSummary:
    """A closed-loop run's log in numbers (summarize)."""

    log: str
    states: int  # ARM_STATE messages
    commands: int  # ARM_COMMAND messages
    ground_truth: int  # GROUND_TRUTH messages
    sim_time_s: float  # the last GROUND_TRUTH's simulated time [s] (nan without one)
    max_tracking_error_rad: list[float] | None  # per joint [rad]; None without a reference in the log
    plant_final_state: int | None  # the plant's last HEALTH state (None without one)
    plant_rejected: tuple[int, int, int, int] | None  # the plant's (decode, size, nonfinite, sequence) rejections
    late_commands: int | None
    missed_deadlines: int | None
    max_tau_ext_Nm: float  # the largest |external torque| of any joint [N m] (nan without ground truth)


def summarize(log_path: str) -> ClosedLoopSummary:
    """Tracking error against the reference the controller tracked (its
    REACTION_STATUS q_desired of the same step; None if the log has none),
    and counts."""
    log = logs.read(log_path)
    truth = logs.messages(log, "GROUND_TRUTH")
    states = logs.messages(log, "ARM_STATE")
    commands = logs.messages(log, "ARM_COMMAND")
    reference = {m.step: m.q_desired for m in logs.messages(log, "REACTION_STATUS")}
    worst: list[float] | None = None
    for m in truth:
        ref = reference.get(m.step)
        if ref is None:
            continue
        worst = worst or [0.0] * m.num_joints
        for i in range(m.num_joints):
            worst[i] = max(worst[i], abs(m.q[i] - ref[i]))
    plant = logs.last_health(log, "plant")
    return ClosedLoopSummary(
        log=log_path,
        states=len(states),
        commands=len(commands),
        ground_truth=len(truth),
        sim_time_s=truth[-1].sim_time if truth else float("nan"),
        max_tracking_error_rad=worst,
        plant_final_state=plant.state if plant else None,
        plant_rejected=(
            plant.rejected_decode,
            plant.rejected_size,
            plant.rejected_nonfinite,
            plant.rejected_sequence,
        )
        if plant
        else None,
        late_commands=plant.late_commands if plant else None,
        missed_deadlines=plant.missed_deadlines if plant else None,
        max_tau_ext_Nm=max((max(abs(x) for x in m.tau_ext) for m in truth), default=math.nan),
    )


def describe_auth(report: launcher.AuthReport) -> str:
    """One line for a run's report: the bus's mode and what its processes refused, by cause."""
    if report.insecure:
        return "INSECURE (--insecure): nothing signed, unsigned datagrams accepted"
    refused = {p: {c: n for c, n in r.refused.items() if n} for p, r in report.processes.items()}
    warnings = f"; {len(report.warnings)} burst warning(s)" if report.warnings else ""
    return (
        f"authenticated (key {report.key_file}); refused by cause: "
        + (", ".join(f"{p} {r}" for p, r in refused.items() if r) or "none")
        + warnings
    )
