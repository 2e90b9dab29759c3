"""The distributed system's benchmark (issue "Faults, packet loss and
separate hosts"; docs/guides/hosts.md). Prints its figures and the command that
made them; asserts nothing (timing is measured, never tested).

1. Traffic: a flat-out lockstep run (plant, observer, reaction, loggers;
   case A, 10 s) with two busy loops competing for both CPUs, once with
   every channel on one port (--traffic shared) and once by need: datagrams
   each process's sockets delivered (HEALTH datagrams_received, per step) and
   the kernel's receive-buffer drops.
2. Lockstep loop rate, plant + controller with the loggers recording (rigid
   planar arm, case A, 10 s; and unpinned only, the Panda rigid and
   flexible, config/scenarios/panda_link4.yaml, 4 s), per placement: unpinned; plant and controller on CPU 0 with
   the loggers on the last CPU; the same with idle CPUs polling
   (--cpu-dma-latency 0, the launcher's default with that placement). Rate = simulated time / the plant's loop
   wall time (step 0 to the final state); also the whole run with start-up.
3. Real time (plant, observer, reaction; 10 s): command latency (state
   published → command received) p50/p99/max and late commands, with and
   without the real-time options (SCHED_FIFO, mlockall, CPU pinning, idle
   CPUs polling); and
   the control periods from an observer killed to the reaction's SAFE_STOP,
   with the default watchdog (faults.WATCHDOG_PERIODS).
4. The authenticated bus (--only auth): the lockstep loop rate of 2. with
   and without authentication, interleaved, and cdi-bench-auth's sign and
   check cost per datagram.
"""

import json
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Sequence
from typing import Any

from cdi_tools import atomic, faults, launcher, logs, paths

Rows = list[dict[str, Any]]  # one dict per run, as bench_distributed.json holds them

RIGID = "config/arms/rigid_2link.yaml"
CASE_A = "config/scenarios/paper_case_a.yaml"


class Hogs:
    """Two busy loops (the test suite's load), for the duration of a block."""

    def __enter__(self) -> None:
        self.p = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]

    def __exit__(self, *exc: object) -> None:
        for p in self.p:
            p.kill()
            p.wait()


def traffic(out: str, repeats: int) -> Rows:
    rows: Rows = []
    for rep in range(repeats):
        for mode in ("shared", "by-need"):
            with Hogs():
                r = faults.run(
                    out,
                    f"traffic_{mode}_{rep}",
                    duration=10.0,
                    sensor="config/sensors/ideal.yaml",
                    traffic=mode,
                    url=launcher.DEFAULT_URL,
                )
            log = logs.read(r.log)
            h = faults.health(log)
            rows.append(
                {
                    "traffic": mode,
                    "repeat": rep,
                    "per_step": {p: h[p].datagrams_received / max(h[p].steps, 1) for p in h},
                    "datagrams": {p: h[p].datagrams_received for p in h},
                    "udp_receive_drops": r.udp_receive_drops,
                    "complete": not any(logs.missing_steps(log).values()),
                }
            )
    return rows


# (name, launcher placement, launcher idle)
LOOP_PLACEMENTS = (
    ("unpinned", "free", "default"),
    ("loop on CPU 0, loggers on the last CPU", "loop", "default"),
    ("same, idle CPUs poll (cpu_dma_latency 0)", "loop", "poll"),
)


# The arms of the loop-rate part: (name, arm, scenario, its duration [s]).
# The robots run unpinned only, beside the planar arm in the same run.
PANDA_SCENARIO = "config/scenarios/panda_link4.yaml"
LOOP_ARMS = (
    ("rigid planar", RIGID, CASE_A, 10.0),
    ("Panda (7 joints)", "config/robots/panda.yaml", PANDA_SCENARIO, 4.0),
    ("Panda flexible", "config/robots/panda_flexible.yaml", PANDA_SCENARIO, 4.0),
)


def loop_rate(out: str, repeats: int) -> Rows:
    rows: Rows = []
    lat = os.path.join(out, "latency.json")
    for rep in range(repeats):
        for name, arm, scenario, duration in LOOP_ARMS:
            for placement, place, idle in LOOP_PLACEMENTS if arm == RIGID else LOOP_PLACEMENTS[:1]:
                with launcher.Run(out, log_name=f"loop_{rep}.lcm", placement=place, idle=idle) as r:
                    if idle == "poll" and not r.idle_polling:
                        print("   (no write access to /dev/cpu_dma_latency: idle CPUs halt)", flush=True)
                    r.start_logger()
                    t0 = time.monotonic()
                    r.start("reaction", launcher.reaction_argv(arm, scenario))
                    r.start("plant", launcher.plant_argv(arm, scenario, extra=["--latency-out", lat]))
                    r.wait(["plant", "reaction"])
                    wall = time.monotonic() - t0
                    r.drain_logger()
                    r.stop_all()
                    complete = not any(logs.missing_steps(logs.read(r.log_path)).values())
                with open(lat) as f:
                    j = json.load(f)
                steps = duration * 1000  # 1 kHz
                rows.append(
                    {
                        "arm": name,
                        "placement": placement,
                        "repeat": rep,
                        "loop_rate": duration / j["loop_s"],
                        "run_rate": duration / wall,
                        "integrate_us": j["integrate_s"] / steps * 1e6,
                        "publish_us": j["publish_s"] / steps * 1e6,
                        "other_us": (j["loop_s"] - j["integrate_s"] - j["publish_s"]) / steps * 1e6,
                        "complete": complete,
                    }
                )
    return rows


def auth_cost(out: str, repeats: int) -> tuple[Rows, str]:
    """The lockstep loop (plant + controller, loggers recording, the default
    placement) with the authenticated bus and with --insecure (nothing
    signed or checked), interleaved in one run of the benchmark; and the
    per-datagram cost from cdi-bench-auth."""
    rows: Rows = []
    lat = os.path.join(out, "latency_auth.json")
    for rep in range(repeats):
        for name, insecure in (("authenticated", False), ("insecure", True)):
            with launcher.Run(out, log_name=f"auth_{rep}.lcm", insecure=insecure) as r:
                r.start_logger()
                r.start("reaction", launcher.reaction_argv(RIGID, CASE_A))
                r.start("plant", launcher.plant_argv(RIGID, CASE_A, extra=["--latency-out", lat]))
                r.wait(["plant", "reaction"])
                r.drain_logger()
                r.stop_all()
            with open(lat) as f:
                j = json.load(f)
            rows.append(
                {
                    "bus": name,
                    "repeat": rep,
                    "loop_rate": 10.0 / j["loop_s"],
                    "publish_us": j["publish_s"] / 10000 * 1e6,
                }
            )
    micro = subprocess.run(
        [os.path.join(paths.BUILD, "bench", "cdi-bench-auth"), "200000"], capture_output=True, text=True
    )
    return rows, micro.stdout.strip() or micro.stderr.strip()


def _print_auth(res: dict[str, Any], rows: Rows, micro: str) -> None:
    res["auth"] = {"loop": rows, "per_datagram": micro}
    print("\n4. the authenticated bus: lockstep loop rate, plant + controller, loggers recording (rigid, 10 s):")
    med: dict[str, float] = {}
    for name in ("authenticated", "insecure"):
        rs = [r for r in rows if r["bus"] == name]
        med[name] = statistics.median(r["loop_rate"] for r in rs)
        print(
            f"   {name:14} loop {_join(rs, 'loop_rate', '.2f')} x real time (median {med[name]:.2f}); publish per "
            f"step {statistics.median(r['publish_us'] for r in rs):.1f} us"
        )
    print(
        f"   authentication costs {100.0 * (1.0 - med['authenticated'] / med['insecure']):.1f} % of the loop rate "
        "(medians)"
    )
    print("   per datagram (" + micro.splitlines()[0].replace("command: ", "") + "):")
    for line in micro.splitlines()[1:]:
        print("     " + line)


RT_OPTIONS = {
    "plain (unpinned)": {},
    "SCHED_FIFO + mlockall + pinned + idle polls": {
        "plant": ["--rt-priority", "80", "--mlockall", "--cpu", "0", "--cpu-dma-latency", "0"],
        "reaction": ["--rt-priority", "80", "--mlockall", "--cpu", "0", "--cpu-dma-latency", "0"],
        "observer": ["--rt-priority", "79", "--mlockall", "--cpu", "0", "--cpu-dma-latency", "0"],
    },
}


def realtime(out: str, repeats: int) -> Rows:
    rows: Rows = []
    lat = os.path.join(out, "latency_rt.json")
    for rep in range(repeats):
        for name, extra in RT_OPTIONS.items():
            x = {p: list(a) for p, a in extra.items()}
            x.setdefault("plant", []).extend(["--latency-out", lat])
            r = faults.run(
                out,
                f"rt_{rep}",
                mode="realtime",
                duration=10.0,
                sensor="config/sensors/ideal.yaml",
                extra=x,
                url=launcher.DEFAULT_URL,
                exits_judged_by_caller=True,
                placement="loop" if extra else "free",
            )
            s = faults.summarize(r)
            with open(lat) as f:
                j = json.load(f)
            rows.append(
                {
                    "options": name,
                    "repeat": rep,
                    "p50_us": j["p50_s"] * 1e6,
                    "p99_us": j["p99_s"] * 1e6,
                    "max_us": j["max_s"] * 1e6,
                    "late": s.processes["plant"].counters["late_commands"],
                    "safe_stops": [m for m in s.modes if m[1] == "SAFE_STOP"],
                    "faults": {p: c.fault for p, c in s.processes.items() if c.fault},
                }
            )
    return rows


def safe_state(out: str, repeats: int) -> Rows:
    """Periods from the observer's kill to SAFE_STOP (default watchdog)."""
    rows: Rows = []
    plan = os.path.join(out, "kill_observer.yaml")
    with open(plan, "w") as f:
        f.write("seed: 1\nprocesses:\n  - {process: observer, action: kill, at: 3.0}\n")
    for rep in range(repeats):
        r = faults.run(
            out,
            f"safe_{rep}",
            faults=plan,
            mode="realtime",
            duration=5.0,
            url=launcher.DEFAULT_URL,
            exits_judged_by_caller=True,
        )
        log = logs.read(r.log)
        status = logs.messages(log, "OBSERVER_STATUS_" + faults.OBSERVER_NAME)
        last = status[-1].step if status else None
        stop = next((m.step for m in logs.messages(log, "REACTION_STATUS") if m.mode == 5), None)
        cause = faults.summarize(r).processes["reaction"].fault
        rows.append(
            {
                "repeat": rep,
                "last_status_step": last,
                "safe_stop_step": stop,
                "periods": (stop - last) if stop is not None and last is not None else None,
                "cause": cause,
            }
        )
    return rows


def _join(rows: Rows, key: str, spec: str) -> str:
    return " ".join(format(r[key], spec) for r in rows)


def main(out: str, repeats: int = 3, parts: Sequence[str] = ("traffic", "loop", "realtime")) -> dict[str, Any]:
    os.makedirs(out, exist_ok=True)
    res: dict[str, Any] = {
        "command": "scripts/in-netns.sh .venv/bin/python apps/cdi-run/cdi-run bench-distributed --out " + out
    }
    print(res["command"], flush=True)
    if "traffic" in parts:
        _print_traffic(res, traffic(out, repeats))
    if "loop" in parts:
        _print_loop(res, loop_rate(out, repeats))
    if "realtime" in parts:
        _print_realtime(res, realtime(out, repeats), safe_state(out, repeats))
    if "auth" in parts:
        _print_auth(res, *auth_cost(out, repeats))
    with atomic.open_atomic(os.path.join(out, "bench_distributed.json")) as f:
        json.dump(res, f, indent=1, default=str)
    print(f"\nwrote {out}/bench_distributed.json")
    return res


def _print_traffic(res: dict[str, Any], rows: Rows) -> None:
    res["traffic"] = rows
    print("\n1. datagrams delivered per step to each process, flat out, two busy loops:")
    for mode in ("shared", "by-need"):
        rs = [r for r in res["traffic"] if r["traffic"] == mode]
        per = {p: statistics.median(r["per_step"][p] for r in rs) for p in ("plant", "observer", "reaction")}
        print(
            f"   {mode:8} "
            + "  ".join(f"{p} {v:5.2f}" for p, v in per.items())
            + f"   kernel drops {[r['udp_receive_drops'] for r in rs]}  logs complete {[r['complete'] for r in rs]}"
        )


def _print_loop(res: dict[str, Any], rows: Rows) -> None:
    res["loop"] = rows
    print(
        "\n2. lockstep loop rate, plant + controller, loggers recording (planar: case A, 10 s; Panda: "
        f"{PANDA_SCENARIO}, 4 s), x real time:"
    )
    for arm, placement in dict.fromkeys((r["arm"], r["placement"]) for r in res["loop"]):
        rs = [r for r in res["loop"] if r["placement"] == placement and r["arm"] == arm]
        print(
            f"   {arm + ', ' + placement:58} loop {_join(rs, 'loop_rate', '.1f')}  "
            f"(whole run {_join(rs, 'run_rate', '.1f')}); "
            f"per step: integrate {statistics.median(r['integrate_us'] for r in rs):.0f} us, publish "
            f"{statistics.median(r['publish_us'] for r in rs):.0f} us, rest "
            f"{statistics.median(r['other_us'] for r in rs):.0f} us; complete {[r['complete'] for r in rs]}"
        )


def _print_realtime(res: dict[str, Any], rows: Rows, safe: Rows) -> None:
    res["realtime"] = rows
    print("\n3. real time, command latency (state published -> command received), 10 s:")
    for name in RT_OPTIONS:
        rs = [r for r in res["realtime"] if r["options"] == name]
        print(
            f"   {name:32} p50 {_join(rs, 'p50_us', '.0f')} us, p99 {_join(rs, 'p99_us', '.0f')} us, max "
            f"{_join(rs, 'max_us', '.0f')} us, late commands {[r['late'] for r in rs]}, spurious safe stops "
            f"{[len(r['safe_stops']) for r in rs]} {[r['faults'] for r in rs]}"
        )
    res["safe_state"] = safe
    print(
        f"   observer killed at 3 s: control periods from its last status to SAFE_STOP (watchdog "
        f"{faults.WATCHDOG_PERIODS}, required <= {faults.SAFE_STATE_PERIODS}): "
        f"{[r['periods'] for r in res['safe_state']]}, cause {[r['cause'] for r in res['safe_state']]}"
    )
