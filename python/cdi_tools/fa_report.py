"""False-alarm campaigns and calibration accuracy, from merged sweeps.

For each campaign (a merged collision-free sweep, config/sweeps/
false_alarms.yaml, calibration_10.yaml, calibration_100.yaml) calibrated for
a target rate R, per arm x sensor x detector at threshold scale 1 (the
threshold calibrated for R): the false alarms k in H hours of exposure,
the measured rate k/H with its exact two-sided 95 % Poisson interval
(Garwood), and measured / target with the same interval divided by R. A
calibration is within a factor f of its target when the whole interval of
measured / target lies in [1/f, f]; "consistent" when the interval holds 1.
Beside scale 1, each detector's 1/h operating point from the campaign
(summary.json "equal_rate"): its most sensitive scale whose measured rate
is <= 1/h. That point is chosen on the same hours it is measured on, so its
rate is biased low; scale 1 is not.

A sharded sweep still running (cdi-sweep --shard i/N into one folder, the
shards run one after the other) reports on the shards finished so far with
`--partial DIR`: a sample of the whole sweep when N is coprime to its cycle
of model errors x motions; the tables name the shards.

A sweep with a target-rate axis (calibration.target_rates_per_hour: one
set of runs scored with thresholds calibrated for each rate) is one
campaign per rate: `--campaign DIR` takes them all, `--campaign R:DIR` the
one for R. With more than one campaign a last table puts measured / target
at every rate side by side.

    python -m cdi_tools.fa_report --campaign 1:DIR [--campaign 10:DIR ...] [--out FILE.md]
    python -m cdi_tools.fa_report --campaign DIR [--out FILE.md]
    python -m cdi_tools.fa_report --partial DIR [--out FILE.md]
"""

import argparse
import glob
import math
import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from cdi_tools import atomic, exit_codes, sweep, sweep_summary
from cdi_tools.argtypes import Parser
from cdi_tools.sweep_summary import EqualRate, FalseAlarms, SweepSummary

# A campaign: the target rate [1/h] its thresholds were calibrated for, its folder (the tables' heading)
# and its sweep's summary.
Campaign = tuple[float, str, SweepSummary]


def _log_poisson_cdf(k: int, mu: float) -> float:
    """log P(X <= k) for X ~ Poisson(mu), summed in log space (no underflow for large k or mu)."""
    if mu <= 0.0:
        return 0.0
    # Terms more than 40 standard deviations below min(k, mu) add less than e^-800 of the largest.
    first = max(0, int(min(k, mu) - 40.0 * math.sqrt(max(mu, k, 1.0)) - 50.0))
    terms = [-mu + i * math.log(mu) - math.lgamma(i + 1) for i in range(first, k + 1)]
    top = max(terms)
    return top + math.log(sum(math.exp(t - top) for t in terms))


def _solve(f: Callable[[float], float], lo: float, hi: float) -> float:
    """The root of a decreasing f on [lo, hi] by bisection."""
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if f(mid) > 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-12 * max(1.0, hi):
            break
    return 0.5 * (lo + hi)


def poisson_interval(k: int, confidence: float = 0.95) -> tuple[float, float]:
    """Exact (Garwood) two-sided interval of a Poisson mean after k events.

    @param k observed count (>= 0)
    @param confidence coverage, e.g. 0.95: each tail holds (1 - confidence) / 2
    @returns (lower, upper) bounds of the mean (events, not per hour); lower is 0 for k = 0
    @throws ValueError for k < 0 or a confidence outside (0, 1)
    """
    if k < 0 or not 0.0 < confidence < 1.0:
        raise ValueError(f"poisson_interval({k}, {confidence}): expected k >= 0 and 0 < confidence < 1")
    tail = math.log((1.0 - confidence) / 2.0)
    hi_bracket = k + 20.0 * math.sqrt(k + 1.0) + 20.0
    # upper: P(X <= k; mu) = tail; lower: P(X >= k; mu) = tail, i.e. P(X <= k - 1; mu) = 1 - tail
    upper = _solve(lambda mu: _log_poisson_cdf(k, mu) - tail, 0.0, hi_bracket)
    if k == 0:
        return 0.0, upper
    log_keep = math.log1p(-(1.0 - confidence) / 2.0)
    lower = _solve(lambda mu: _log_poisson_cdf(k - 1, mu) - log_keep, 0.0, hi_bracket)
    return lower, upper


@dataclass(frozen=True)
class AccuracyRow:
    """One arm x sensor x detector's false alarms at a threshold scale, measured against the target rate."""

    arm: str
    sensor: str
    detector: str
    target_per_h: float  # the rate the thresholds were calibrated for [1/h]
    count: int  # false alarms
    hours: float  # false-alarm exposure [h]
    rate_per_h: float  # count / hours [1/h]
    lower95_per_h: float  # the rate's exact Poisson 95 % interval [1/h]
    upper95_per_h: float
    ratio: float  # rate / target
    ratio_lower95: float  # the ratio's 95 % interval
    ratio_upper95: float
    within_factor_2: bool  # the ratio's interval lies within [1/2, 2]
    consistent: bool  # the ratio's interval holds 1


def accuracy_rows(summary: SweepSummary, target: float, scale: float = 1.0) -> list[AccuracyRow]:
    """Per arm x sensor x detector at `scale`: count, hours, rate, interval, measured / target.

    @param summary a merged sweep's summary.json
    @param target the rate the campaign's thresholds were calibrated for [1/h]
    @param scale the threshold scale measured (1: the calibrated threshold)
    @returns rows in the summary's order
    @throws ValueError when the summary has no false-alarm hours at that scale
    """
    counts: Sequence[FalseAlarms]
    if summary.false_alarms_by_target is not None and summary.targets_per_hour is not None:
        if target not in summary.targets_per_hour:
            raise ValueError(
                f"no rows calibrated for {target:g} per hour (the sweep's targets: "
                f"{', '.join(format(t, 'g') for t in summary.targets_per_hour)} per hour)"
            )
        counts = [f for f in summary.false_alarms_by_target if f.target_per_h == target]
    else:
        counts = summary.false_alarms
    rows = []
    for f in counts:
        if f.scale != scale:
            continue
        k, hours = f.count, f.hours
        if hours <= 0.0:
            raise ValueError(f"{f.arm} {f.sensor} {f.detector}: no false-alarm hours")
        lo, hi = poisson_interval(k)
        ratio, rlo, rhi = k / hours / target, lo / hours / target, hi / hours / target
        rows.append(
            AccuracyRow(
                arm=f.arm,
                sensor=f.sensor,
                detector=f.detector,
                target_per_h=target,
                count=k,
                hours=hours,
                rate_per_h=k / hours,
                lower95_per_h=lo / hours,
                upper95_per_h=hi / hours,
                ratio=ratio,
                ratio_lower95=rlo,
                ratio_upper95=rhi,
                within_factor_2=rlo >= 0.5 and rhi <= 2.0,
                consistent=rlo <= 1.0 <= rhi,
            )
        )
    if not rows:
        raise ValueError(
            f"no false-alarm rows at threshold scale {scale:g} (scales: {sorted({f.scale for f in counts})})"
        )
    return rows


@dataclass(frozen=True)
class PartialSummary:
    """The summary of the shards of a sharded sweep finished so far (partial_summary)."""

    summary: SweepSummary  # sweep.summarize of their rows, as a merged sweep's summary.json holds its own
    shards: int  # N, the sweep's split
    shards_done: list[int]  # the i of the finished shards, ascending


def partial_summary(path: str) -> PartialSummary:
    """The summary of the shards a sharded sweep has finished so far (cdi-sweep --shard i/N into one folder).

    A shard holds the items whose index is i modulo N, so with N coprime to a
    collision-free sweep's cycle of model errors x motions every shard spreads
    over all of them; the finished shards are a sample of the whole sweep.
    @param path the sweep's folder
    @returns sweep.summarize of their rows, the split N and the i finished
    @throws ValueError when no shard has finished, or for another sweep's shards (sweep.read_manifest)
    """
    n = sweep.read_manifest(path).shards
    done = sorted(sweep.shard_index(f) for f in glob.glob(os.path.join(path, f"rows-*-of-{n}.csv")))
    if n < 2 or not done:
        raise ValueError(f"{path}: no finished shard of a sharded sweep (expected rows-<i>-of-<N>.csv, N >= 2)")
    header, rows = sweep.read_row_files([os.path.join(path, f"rows-{i}-of-{n}.csv") for i in done])
    return PartialSummary(summary=sweep.summarize(header, rows), shards=n, shards_done=done)


def campaigns_of(summary: SweepSummary, path: str, rate: float | None) -> list[Campaign]:
    """The campaigns one merged sweep holds: `rate` (None: every rate of its target axis).

    @param summary the sweep's summary.json
    @param path its folder (for the tables' headings)
    @param rate the target rate [1/h] its thresholds were calibrated for, or None
    @returns (target, path, summary) per campaign
    @throws ValueError for None on a sweep without a target axis, or a rate the axis does not hold
    """
    targets = summary.targets_per_hour
    if rate is None:
        if not targets:
            raise ValueError(
                f"{path}: the sweep has no target axis (calibration.target_rates_per_hour): "
                "expected RATE:DIR, the rate its thresholds were calibrated for"
            )
        return [(float(t), path, summary) for t in targets]
    if targets and rate not in targets:
        raise ValueError(
            f"{path}: no rows calibrated for {rate:g} per hour (the sweep's targets: "
            f"{', '.join(format(t, 'g') for t in targets)} per hour)"
        )
    return [(rate, path, summary)]


def operating_points(summary: SweepSummary) -> dict[tuple[str, str, str], EqualRate]:
    """Each detector's 1/h operating point (summary "equal_rate", target 1 per hour), by arm, sensor, detector."""
    return {(e.arm, e.sensor, e.detector): e for e in summary.operating_points()}


def _f(v: float | None, spec: str = ".2f") -> str:
    return "–" if v is None else format(v, spec)


def markdown(campaigns: list[Campaign]) -> str:
    """The tables: per campaign, measured / target at scale 1; for the 1/h campaign also the operating points."""
    L = []
    for target, path, summary in campaigns:
        L.append(f"### Calibrated for {target:g} per hour ({path})\n")
        L.append(
            "| arm | sensor | detector | false alarms | hours | rate [1/h] | 95 % interval [1/h] | "
            "measured / target | 95 % interval | within 2× |"
        )
        L.append("|---|---|---|---|---|---|---|---|---|---|")
        for r in accuracy_rows(summary, target):
            L.append(
                f"| {r.arm} | {r.sensor} | {r.detector} | {r.count} | {r.hours:.3g} | "
                f"{r.rate_per_h:.3g} | {r.lower95_per_h:.3g}–{r.upper95_per_h:.3g} | {r.ratio:.3g} | "
                f"{r.ratio_lower95:.3g}–{r.ratio_upper95:.3g} | {'yes' if r.within_factor_2 else 'no'} |"
            )
        L.append("")
        if target == 1.0 and (summary.targets_per_hour or (1.0,))[0] == 1.0:
            L.append(
                "Each detector at its 1/h operating point (most sensitive scale with ≤ 1 per hour on these "
                "hours; chosen on the same hours, so biased low):\n"
            )
            L.append("| arm | sensor | detector | scale | false alarms | hours | rate [1/h] | 95 % interval [1/h] |")
            L.append("|---|---|---|---|---|---|---|---|")
            for (arm, sensor, det), e in operating_points(summary).items():
                p = e.point
                if p is None:
                    L.append(f"| {arm} | {sensor} | {det} | not reached | | | | |")
                    continue
                lo, hi = poisson_interval(p.fa_count)
                L.append(
                    f"| {arm} | {sensor} | {det} | {p.scale:g} | {p.fa_count} | {p.fa_hours:.2f} | "
                    f"{_f(p.fa_per_h, '.3g')} | {lo / p.fa_hours:.3g}–{hi / p.fa_hours:.3g} |"
                )
            L.append("")
    if len(campaigns) > 1:
        L.append("### Measured / target at every calibrated rate (scale 1, 95 % interval)\n")
        heads = [f"{t:g}/h" for t, _, _ in campaigns]
        L.append("| arm | sensor | detector | " + " | ".join(heads) + " |")
        L.append("|---|---|---|" + "---|" * len(heads))
        cells: dict[tuple[str, str, str], list[str]] = {}
        for i, (target, _, summary) in enumerate(campaigns):
            for r in accuracy_rows(summary, target):
                row = cells.setdefault((r.arm, r.sensor, r.detector), [""] * len(campaigns))
                row[i] = f"{r.ratio:.2f} ({r.ratio_lower95:.2f}–{r.ratio_upper95:.2f}), {r.count} in {r.hours:.3g} h"
        for (arm, sensor, det), row in cells.items():
            L.append(f"| {arm} | {sensor} | {det} | " + " | ".join(c or "–" for c in row) + " |")
        L.append("")
    return "\n".join(L) + "\n"


def parser() -> Parser:
    """fa_report's command line."""
    ap = Parser(
        prog="python -m cdi_tools.fa_report", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--campaign",
        action="append",
        default=[],
        metavar="[RATE:]DIR",
        help="target rate [1/h] the sweep in DIR was calibrated for, and its merged output folder; "
        "DIR alone: every rate of its target axis",
    )
    ap.add_argument(
        "--partial",
        action="append",
        default=[],
        metavar="DIR",
        help="the finished shards of a sharded sweep with a target axis (every rate)",
    )
    ap.add_argument("--out", default=None, help="also write the tables to this Markdown file")
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        campaigns = gather(args.campaign, args.partial)
        text = markdown(campaigns)
    except (KeyError, ValueError, OSError) as e:
        print(f"fa_report: {e}", file=sys.stderr)
        return 1
    print(text, end="")
    if args.out:
        try:
            atomic.write_atomic(args.out, text, tool="fa_report")
        except OSError as e:
            print(f"fa_report: {e}", file=sys.stderr)
            return 1
    return 0


def _load(path: str) -> SweepSummary:
    """The summary.json of a merged sweep's folder (sweep_summary.load).

    @throws ValueError for a folder without one, naming it; a malformed one, naming the file and the key
    """
    file = os.path.join(path, "summary.json")
    try:
        return sweep_summary.load(file)
    except OSError as e:
        raise ValueError(f"{file}: {e.strerror or e} (merge the sweep first: cdi-run sweep --merge-only)") from e


def gather(campaign_args: list[str], partial_args: list[str]) -> list[Campaign]:
    """The campaigns of --campaign [RATE:]DIR arguments, then of the --partial folders (every rate of each).

    @throws ValueError for a malformed argument, an unreadable summary or shards
    """
    campaigns: list[Campaign] = []
    for c in campaign_args:
        rate, sep, path = c.partition(":")
        target: float | None = None
        if sep:
            try:
                target = float(rate)
            except ValueError:
                target = None
            if target is None or not target > 0.0:
                raise ValueError(f"--campaign {c!r}: expected RATE:DIR with a rate > 0 per hour, or DIR")
        else:
            path = c
        try:
            campaigns.extend(campaigns_of(_load(path), path, target))
        except ValueError as e:
            raise ValueError(f"--campaign {c!r}: {e}") from e
    for path in partial_args:
        partial = partial_summary(path)
        done = partial.shards_done
        label = f"{path}, {len(done)} of its {partial.shards} shards: " + ", ".join(str(i) for i in done)
        campaigns.extend(campaigns_of(partial.summary, label, None))
    if not campaigns:
        raise ValueError("nothing to report: expected --campaign or --partial")
    return campaigns


if __name__ == "__main__":
    sys.exit(exit_codes.run_interruptible("cdi_tools.fa_report", main))
