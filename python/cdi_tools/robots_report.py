"""The robots report: every detector at its 1/h operating point on each
robot of a robots sweep, beside the planar arms of a planar sweep.

From two merged sweeps' summary.json (cdi-run sweep): the planar one (the
main job's config/sweeps/quick.yaml) and the robots one
(config/sweeps/robots_quick.yaml, or config/sweeps/robots.yaml). Per arm,
for one sensor (realistic by default), per detector at its operating point
for 1 false alarm per hour (summary "equal_rate": the most sensitive
threshold scale whose measured rate is <= 1/h on that sweep's
collision-free hours): false alarms / hours, P_d within the window, median
and p95 delay (a miss counts as infinite), the median of delay / limit,
isolation accuracy and the median force error 0.1 s after the latch. The
best detector per arm is the one with the lowest median delay / limit
among those detecting at least half the collisions. Then every detector on
each force profile (summary "per_profile", the slow push, push while holding
still and clamp beside the fast contacts): P_d, median delay, the limit and
their ratio at the same operating point.

    python -m cdi_tools.robots_report --planar DIR --robots DIR [--sensor S] [--out FILE.md]
"""

import argparse
import math
import os
import sys
from dataclasses import dataclass
from typing import cast

from cdi_tools import atomic, exit_codes, sweep_summary
from cdi_tools.argtypes import Parser
from cdi_tools.sweep import fmt, profile_table
from cdi_tools.sweep_summary import PerProfile

ONE_PER_HOUR = "1 per hour"


@dataclass
class OperatingPoint:
    """One detector's 1/h operating point on one arm (a row of summary.json "equal_rate")."""

    arm: str
    detector: str
    scale: float | None
    fa_count: int
    fa_hours: float
    p_detect: float | None
    delay_median_ms: float | None  # inf: a miss
    delay_p95_ms: float | None  # inf: a miss
    ratio_median: float | None
    isolation_accuracy: float | None
    force_error_settled_median_N: float | None


def operating_points(sweep_dir: str, sensor: str) -> list[OperatingPoint]:
    """The 1/h operating points of one merged sweep, for one sensor, in the sweep's order."""
    path = os.path.join(sweep_dir, "summary.json")
    summary = sweep_summary.load(path)
    out = []
    for e in summary.operating_points(ONE_PER_HOUR):
        if e.sensor != sensor:
            continue
        p = e.point
        if p is None:  # a detector that no scale brings to 1/h has its name and no figures
            out.append(OperatingPoint(e.arm, e.detector, None, 0, 0.0, None, None, None, None, None, None))
            continue
        out.append(
            OperatingPoint(
                e.arm,
                e.detector,
                p.scale,
                p.fa_count,
                p.fa_hours,
                p.stats.p_detect,
                p.stats.delay_median_ms,
                p.stats.delay_p95_ms,
                p.stats.ratio_median,
                p.stats.isolation_accuracy,
                p.stats.force_error_settled_median_N,
            )
        )
    if not out:
        raise ValueError(f"{path}: no operating point for 1 false alarm per hour with sensor '{sensor}'")
    return out


def profile_points(sweep_dir: str, sensor: str) -> list[PerProfile]:
    """Every detector on each force profile of one merged sweep at its 1/h operating point, for one sensor."""
    summary = sweep_summary.load(os.path.join(sweep_dir, "summary.json"))
    return [p for p in summary.per_profile if p.sensor == sensor]


def best(points: list[OperatingPoint]) -> OperatingPoint | None:
    """The lowest median delay / limit among the points detecting at least half the collisions."""
    ok = [
        p
        for p in points
        if p.p_detect is not None
        and p.p_detect >= 0.5
        and p.ratio_median is not None
        and not math.isinf(p.ratio_median)
    ]
    return min(ok, key=lambda p: cast(float, p.ratio_median)) if ok else None  # ok: ratio_median is not None


def render(
    planar: list[OperatingPoint],
    robots: list[OperatingPoint],
    sensor: str,
    command: str,
    profiles: list[PerProfile] | None = None,
) -> str:
    lines = [
        "# cdi robots report\n",
        f"Made by `{command}`. Every detector at its operating point for 1 false alarm per hour "
        f"({sensor} sensors): the most sensitive threshold scale whose measured rate on each sweep's "
        "collision-free hours is <= 1/h (few hours make that rate a coarse estimate: the false alarms / "
        "hours column says how many). P_d: detected within the window; delays count a miss as infinite; "
        "delay / limit: the median ratio to the statistical limit at 1/h; isolation: the link named 0.1 s "
        "after the latch is the link hit; force error: median |F̂ − F| then [N]. The planar arms come from "
        "the planar sweep, the robots from the robots sweep (their motions are drawn inside the joint "
        "limits, docs/guides/sweep.md).\n",
        "## Every detector at 1 false alarm per hour\n",
        "| arm | detector | scale | false alarms / hours | P_d | median [ms] | p95 [ms] | delay / limit | "
        "isolation | force error [N] |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for group in (planar, robots):
        for p in group:
            if p.scale is None:
                lines.append(f"| {p.arm} | {p.detector} | – | no scale reaches 1/h | | | | | | |")
                continue
            lines.append(
                f"| {p.arm} | {p.detector} | {p.scale:g} | {p.fa_count} / {p.fa_hours:.2f} h | "
                f"{fmt(p.p_detect, '.2f')} | {fmt(p.delay_median_ms)} | {fmt(p.delay_p95_ms)} | "
                f"{fmt(p.ratio_median, '.2f')} | {fmt(p.isolation_accuracy, '.2f')} | "
                f"{fmt(p.force_error_settled_median_N, '.2f')} |"
            )
    lines += [
        "",
        "## Best detector per arm\n",
        "| arm | detector | P_d | median [ms] | delay / limit |",
        "|---|---|---|---|---|",
    ]
    for group in (planar, robots):
        for arm in dict.fromkeys(p.arm for p in group):
            b = best([p for p in group if p.arm == arm])
            if b is None:
                lines.append(f"| {arm} | none detects half the collisions at 1/h | | | |")
            else:
                lines.append(
                    f"| {arm} | {b.detector} | {fmt(b.p_detect, '.2f')} | {fmt(b.delay_median_ms)} | "
                    f"{fmt(b.ratio_median, '.2f')} |"
                )
    if profiles:
        lines += [
            "",
            "## Every detector on each force profile at 1 false alarm per hour\n",
            "Each cell: P_d · median delay [ms] · median limit at 1/h [ms] · median delay / limit over the "
            "collision runs of that profile (every motion, model error and link); `push` is a push rising over "
            "the sweep's push_rise_time and holding on a moving arm, `push_still` the same while the arm holds "
            "still, `clamp` the arm creeping into an obstacle that blocks it. `*`: no scale reaches 1/h, the "
            "largest is used.\n",
            *profile_table(profiles),
        ]
    return "\n".join(lines) + "\n"


def parser() -> Parser:
    """robots_report's command line."""
    ap = Parser(
        prog="cdi_tools.robots_report", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--planar", required=True, help="merged planar sweep folder (summary.json)")
    ap.add_argument("--robots", required=True, help="merged robots sweep folder (summary.json)")
    ap.add_argument("--sensor", default="realistic")
    ap.add_argument("--out", help="write the report here (default: print it)")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        planar = operating_points(args.planar, args.sensor)
        robots = operating_points(args.robots, args.sensor)
        profiles = profile_points(args.planar, args.sensor) + profile_points(args.robots, args.sensor)
    except (OSError, ValueError, KeyError) as e:
        print(f"robots_report: {e}", file=sys.stderr)
        return 1
    command = " ".join(
        ["python -m cdi_tools.robots_report", "--planar", args.planar, "--robots", args.robots]
        + (["--sensor", args.sensor] if args.sensor != "realistic" else [])
    )
    text = render(planar, robots, args.sensor, command, profiles)
    if args.out:
        atomic.write_atomic(args.out, text, tool="robots_report")
        print(f"robots_report: wrote {args.out}")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(exit_codes.run_interruptible("cdi_tools.robots_report", main))
