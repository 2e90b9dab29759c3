"""Fault runs (docs/theory/faults.md): the paper's closed loop — cdi-plant,
cdi-observer, cdi-reaction following the observer in lockstep, lcm-logger —
under a fault plan, beside the same run without faults.

What a run reports, from its log and the processes' HEALTH:
- whether it completed, every exit code, the FAULT cause of each process;
- the reaction's modes (the safe state: SAFE_STOP, or the plant's brake);
- the counters: datagrams received, injected drops/duplicates/reorders/
  delays/corruptions, checksum rejections, duplicates recognised, re-sent;
- against the lossless run: every stepped channel compared message by
  message (after the log's byte-identical re-sent copies are left out).
"""

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from cdi_tools import atomic, launcher, logs

import cdi

ARM = "config/arms/rigid_2link.yaml"
SCENARIO = "config/scenarios/paper_case_a.yaml"
SENSOR = "config/sensors/realistic.yaml"
OBSERVER = "config/observers/second_order_low_gain.yaml"
OBSERVER_NAME = "second_order_low_gain"
REACTION = "config/controllers/reaction_reflex.yaml"
# Real time: the reaction reaches its safe state within SAFE_STATE_PERIODS
# control periods of silence (libfranka stops after a set number of lost
# cycles). Its watchdogs (state and observer silence) trip 2 periods earlier:
# it notices at its next wake-up and answers the next state, ≤ 2 periods
# (cdi-run bench-distributed measures it). The plant brakes after twice the
# watchdog without a command, so a silent observer ends in the reaction's
# SAFE_STOP hold and only a silent reaction in the plant's brake.
SAFE_STATE_PERIODS = 20
WATCHDOG_PERIODS = SAFE_STATE_PERIODS - 2
COMPARED = (
    "ARM_STATE",
    "GROUND_TRUTH",
    "ARM_COMMAND",
    "REACTION_STATUS",
    "OBSERVER_STATUS_" + OBSERVER_NAME,
    "COLLISION_EVENT_" + OBSERVER_NAME,
)


@dataclass(frozen=True)
class FaultRun:
    """One closed-loop run (run()): what its log and processes give summarize()."""

    name: str
    log: str  # the run's LCM log
    codes: dict[str, int]  # {process: exit code}
    fault_events: list[dict[str, Any]]  # the process faults applied, as launcher.Run.fault_events
    udp_receive_drops: int | None  # the kernel's UDP receive drops during the run (None: not counted)
    hosts: int  # the network namespaces the processes ran in


@dataclass(frozen=True)
class ProcessSummary:
    """A process's last cdi.health_t in a run."""

    counters: dict[str, Any]  # {counter of COUNTERS: its value}, in COUNTERS' order
    state: Any  # STATES' name of its state (the number when unknown)
    fault: Any  # FAULTS' name of its fault code ("" for none; the number when unknown)
    fault_text: str

    def to_dict(self) -> dict[str, Any]:
        """As results.json holds it: the counters, then state, fault, fault_text."""
        return dict(self.counters, state=self.state, fault=self.fault, fault_text=self.fault_text)


@dataclass(frozen=True)
class FaultSummary:
    """What a run reports (summarize(); the module's docstring)."""

    name: str
    codes: dict[str, int]  # {process: exit code}
    fault_events: list[dict[str, Any]]  # the process faults applied
    processes: dict[str, ProcessSummary]  # {process: its last HEALTH}
    modes: list[tuple[int, Any, int]]  # the reaction's modes as they changed: (step, MODES' name, cause)
    plant_braking_from_step: int | None
    detection_step: int | None  # the observer's first latched collision
    observer_restarts: int | None
    log_duplicates_left_out: dict[str, int]  # {channel: re-sent copies the log reader left out}
    missing_steps: dict[str, int]  # {channel: steps missing}
    last_state_step: int | None
    udp_receive_drops: int | None
    # {channel: None if equal to the lossless run's, else (len, lossless len, first index that differs)};
    # None: not compared (a plan with process faults, or real time)
    equal_to_lossless: dict[str, tuple[int, int, int | None] | None] | None = field(default=None)

    def to_dict(self) -> dict[str, Any]:
        """As results.json holds it, in this order; equal_to_lossless only where compared."""
        d: dict[str, Any] = {
            "name": self.name,
            "codes": self.codes,
            "fault_events": self.fault_events,
            "processes": {p: c.to_dict() for p, c in self.processes.items()},
            "modes": self.modes,
            "plant_braking_from_step": self.plant_braking_from_step,
            "detection_step": self.detection_step,
            "observer_restarts": self.observer_restarts,
            "log_duplicates_left_out": self.log_duplicates_left_out,
            "missing_steps": self.missing_steps,
            "last_state_step": self.last_state_step,
            "udp_receive_drops": self.udp_receive_drops,
        }
        if self.equal_to_lossless is not None:
            d["equal_to_lossless"] = self.equal_to_lossless
        return d


def _stem(path: str) -> str:
    return os.path.splitext(os.path.basename(path))[0]


def threshold(out_dir: str, arm: str = ARM, sensor: str = SENSOR) -> str:
    """The observer's threshold, calibrated once per output directory."""
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, f"threshold_{_stem(arm)}_{_stem(sensor)}.yaml")
    return path if os.path.exists(path) else launcher.calibrate(arm, OBSERVER, path, sensor=sensor)


def run(
    out_dir: str,
    name: str,
    faults: str | None = None,
    mode: str = "lockstep",
    arm: str = ARM,
    scenario: str = SCENARIO,
    sensor: str = SENSOR,
    duration: float = 7.0,
    seed: int = 7,
    url: str | None = None,
    watchdog_periods: int = WATCHDOG_PERIODS,
    rate: float = 1000.0,
    extra: dict[str, list[str]] | None = None,
    hosts: int = 1,
    traffic: str = "by-need",
    exits_judged_by_caller: bool = False,
    placement: str = "loop",
) -> FaultRun:
    """One closed-loop run; returns its log, exit codes, applied process
    faults and UDP drops. `extra` = {process: [args]}."""
    extra = extra or {}
    th = threshold(out_dir, arm, sensor)
    plant_x, reaction_x = list(extra.get("plant", [])), list(extra.get("reaction", []))
    if mode == "realtime":
        w = watchdog_periods / rate
        plant_x = ["--command-timeout", str(2 * w)] + plant_x
        reaction_x = ["--state-timeout", str(w), "--observer-timeout", str(w)] + reaction_x
    with launcher.Run(
        out_dir,
        url=url,
        log_name=f"{name}.lcm",
        faults=faults,
        rate=rate,
        hosts=hosts,
        traffic=traffic,
        placement=placement,
    ) as r:
        r.exits_judged_by_caller = exits_judged_by_caller
        r.start_logger()
        r.start("observer", launcher.observer_argv(arm, [OBSERVER], [th], extra=extra.get("observer", [])))
        r.start(
            "reaction",
            launcher.reaction_argv(arm, scenario, reaction=REACTION, observer=OBSERVER_NAME, extra=reaction_x),
        )
        r.start(
            "plant",
            launcher.plant_argv(
                arm,
                scenario,
                sensor=sensor,
                mode=mode,
                duration=duration,
                seed=seed,
                wait_for=("reaction", "observer"),
                extra=plant_x,
            ),
        )
        codes = r.wait(["plant", "observer", "reaction"], timeout=300.0)
        r.drain_logger()
        r.stop_all()
        return FaultRun(
            name=name,
            log=r.log_path,
            codes=codes,
            fault_events=r.fault_events,
            udp_receive_drops=r.udp_receive_drops,
            hosts=hosts,
        )


def health(log: logs.Log) -> dict[str, Any]:
    """{process: its last cdi.health_t}."""
    out = {}
    for m in logs.messages(log, "HEALTH"):
        if m.process in launcher.CDI_PROCESSES:
            out[m.process] = m
    return out


COUNTERS = (
    "steps",
    "datagrams_received",
    "fault_dropped",
    "fault_duplicated",
    "fault_reordered",
    "fault_delayed",
    "fault_corrupted",
    "rejected_checksum",
    "rejected_decode",
    "rejected_sequence",
    "duplicates",
    "resent",
    "lost_messages",
    "late_commands",
    "first_step",
    "rejected_bad_mac",
    "rejected_unsigned",
    "rejected_replay",
    "rejected_unknown_sender",
    "rejected_not_permitted",
    "auth_alarms",
)
STATES = {0: "STARTING", 1: "READY", 2: "RUNNING", 3: "FAULT", 4: "DONE"}
FAULTS = {0: "", 1: "COMMAND_TIMEOUT", 2: "STATE_TIMEOUT", 3: "OBSERVER_TIMEOUT", 4: "INTERNAL"}
MODES = {0: "TRACKING", 1: "REFLEX", 2: "POST_REFLEX_HOLD", 3: "STOP", 4: "ZERO_GRAVITY", 5: "SAFE_STOP"}


def summarize(result: FaultRun) -> FaultSummary:
    """What the run's log and its processes' last HEALTH say (the module's docstring)."""
    log = logs.read(result.log)
    h = health(log)
    status = logs.messages(log, "REACTION_STATUS")
    states = logs.messages(log, "ARM_STATE")
    modes: list[tuple[int, Any, int]] = []
    last = None
    for m in status:
        if m.mode != last:
            modes.append((m.step, MODES.get(m.mode, m.mode), m.last_cause))
            last = m.mode
    obs = logs.messages(log, "OBSERVER_STATUS_" + OBSERVER_NAME)
    latched = next((m for m in obs if m.collision), None)
    braking = next((m.step for m in states if m.plant_mode == cdi.arm_state_t.PLANT_BRAKING), None)
    return FaultSummary(
        name=result.name,
        codes=result.codes,
        fault_events=result.fault_events,
        processes={
            p: ProcessSummary(
                counters={c: getattr(m, c) for c in COUNTERS},
                state=STATES.get(m.state, m.state),
                fault=FAULTS.get(m.fault_code, m.fault_code),
                fault_text=m.fault_text,
            )
            for p, m in h.items()
        },
        modes=modes,
        plant_braking_from_step=braking,
        detection_step=latched.step if latched else None,
        observer_restarts=obs[-1].restarts if obs else None,
        log_duplicates_left_out=dict(log.duplicates),
        missing_steps=logs.missing_steps(log),
        last_state_step=states[-1].step if states else None,
        udp_receive_drops=result.udp_receive_drops,
    )


def compare(
    log_a: str, log_b: str, channels: Sequence[str] = COMPARED
) -> dict[str, tuple[int, int, int | None] | None]:
    """{channel: None if the streams are identical, else (len a, len b, first
    index that differs)}; re-sent copies are left out of both."""
    a, b = logs.read(log_a), logs.read(log_b)
    out: dict[str, tuple[int, int, int | None] | None] = {}
    for ch in channels:
        ra = [raw for _, raw, _ in a.get(ch, [])]
        rb = [raw for _, raw, _ in b.get(ch, [])]
        first = next((i for i, (x, y) in enumerate(zip(ra, rb)) if x != y), None)
        out[ch] = None if ra == rb else (len(ra), len(rb), first)
    return out


def job(out: str, plans: Sequence[str], mode: str = "lockstep", hosts: int = 1, duration: float = 7.0) -> bool:
    """cdi-run faults: the lossless run, then one run per plan; prints and
    writes report.md and results.json. True if, under every plan with
    network faults only, every process exited 0 and (lockstep) every stepped
    channel equals the lossless run's; the exit codes under plans with
    process faults are reported, not judged.
    @throws launcher.ProcessFailed if the lossless run fails"""
    os.makedirs(out, exist_ok=True)
    base = run(out, "lossless", mode=mode, duration=duration, hosts=hosts)
    results = [summarize(base)]
    ok = True
    lines = [
        "# Fault runs",
        "",
        f"`cdi-run faults --out {out} " + " ".join(f"--plan {p}" for p in plans) + f" --mode {mode} --hosts {hosts}`",
        "",
        f"The paper's closed loop (rigid arm, case A, realistic sensors, {duration:g} s; plant, observer "
        f"`{OBSERVER_NAME}`, reaction with the reflex following it), {mode}, on {hosts} host(s).",
        "",
    ]
    for plan in plans:
        name = os.path.splitext(os.path.basename(plan))[0]
        # Every exit code is judged here, into the report: a process that
        # fails under a network plan is a failed check, not a crash of the job.
        r = run(out, name, faults=plan, mode=mode, duration=duration, hosts=hosts, exits_judged_by_caller=True)
        s = summarize(r)
        network_only = not launcher.load_fault_plan(plan).processes
        if network_only:
            ok = ok and all(c == 0 for c in s.codes.values())
            if mode == "lockstep":
                s = replace(s, equal_to_lossless=compare(base.log, r.log))
                ok = ok and all(v is None for v in (s.equal_to_lossless or {}).values())
        results.append(s)
    for s in results:
        lines += [
            f"## {s.name}",
            "",
            f"- exit codes {s.codes}; last state step {s.last_state_step}; reaction modes "
            f"(step, mode, cause) {s.modes}; plant brakes from step {s.plant_braking_from_step}; "
            f"collision latched at step {s.detection_step}",
            f"- process faults applied: {s.fault_events or 'none'}",
            f"- re-sent copies left out of the log: {s.log_duplicates_left_out or 'none'}; missing steps "
            f"{ {k: v for k, v in s.missing_steps.items() if v} or 'none' }; kernel drops "
            f"{s.udp_receive_drops}",
        ]
        if s.equal_to_lossless is not None:
            diff = {k: v for k, v in s.equal_to_lossless.items() if v is not None}
            lines.append(
                f"- every stepped stream equals the lossless run's: {'yes' if not diff else 'NO: ' + str(diff)}"
            )
        lines += [
            "",
            "| process | state | fault | " + " | ".join(COUNTERS) + " |",
            "|---|---|---|" + "---|" * len(COUNTERS),
        ]
        for p, c in sorted(s.processes.items()):
            lines.append(f"| {p} | {c.state} | {c.fault} | " + " | ".join(str(c.counters[k]) for k in COUNTERS) + " |")
        lines.append("")
    with atomic.open_atomic(os.path.join(out, "report.md")) as f:
        f.write("\n".join(lines) + "\n")
    with atomic.open_atomic(os.path.join(out, "results.json")) as f:
        json.dump([s.to_dict() for s in results], f, indent=1, default=str)
    print("\n".join(lines))
    return ok
