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

Parts of one campaign (the same sweep file but for its seed, so the same
calibration and thresholds: each part's thresholds/ must be byte-identical)
pool with `--pool DIR --pool DIR ...`: counts and hours add up, and the 1/h
operating point is chosen on the pooled counts.

A sweep with a target-rate axis (calibration.target_rates_per_hour: one
set of runs scored with thresholds calibrated for each rate) is one
campaign per rate: `--campaign DIR` takes them all, `--campaign R:DIR` the
one for R. With more than one campaign a last table puts measured / target
at every rate side by side.

    python -m cdi_tools.fa_report --campaign 1:DIR [--campaign 10:DIR ...] [--out FILE.md]
    python -m cdi_tools.fa_report --campaign DIR [--out FILE.md]
    python -m cdi_tools.fa_report --pool DIR1 --pool DIR2 ... [--out FILE.md]
"""
import argparse
import json
import math
import os
import sys
from typing import Dict, List, Optional, Tuple


def _log_poisson_cdf(k: int, mu: float) -> float:
    """log P(X <= k) for X ~ Poisson(mu), summed in log space (no underflow for large k or mu)."""
    if mu <= 0.0:
        return 0.0
    # Terms more than 40 standard deviations below min(k, mu) add less than e^-800 of the largest.
    first = max(0, int(min(k, mu) - 40.0 * math.sqrt(max(mu, k, 1.0)) - 50.0))
    terms = [-mu + i * math.log(mu) - math.lgamma(i + 1) for i in range(first, k + 1)]
    top = max(terms)
    return top + math.log(sum(math.exp(t - top) for t in terms))


def _solve(f, lo: float, hi: float) -> float:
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


def poisson_interval(k: int, confidence: float = 0.95) -> Tuple[float, float]:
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


def accuracy_rows(summary: Dict, target: float, scale: float = 1.0) -> List[Dict]:
    """Per arm x sensor x detector at `scale`: count, hours, rate, interval, measured / target.

    @param summary a merged sweep's summary.json
    @param target the rate the campaign's thresholds were calibrated for [1/h]
    @param scale the threshold scale measured (1: the calibrated threshold)
    @returns rows in the summary's order
    @throws ValueError when the summary has no false-alarm hours at that scale
    """
    if "false_alarms_by_target" in summary:
        if target not in summary["targets_per_hour"]:
            raise ValueError(f"no rows calibrated for {target:g} per hour (the sweep's targets: "
                             f"{', '.join(format(t, 'g') for t in summary['targets_per_hour'])} per hour)")
        counts = [f for f in summary["false_alarms_by_target"] if f["target_per_h"] == target]
    else:
        counts = summary["false_alarms"]
    rows = []
    for f in counts:
        if f["scale"] != scale:
            continue
        k, hours = int(f["count"]), float(f["hours"])
        if hours <= 0.0:
            raise ValueError(f"{f['arm']} {f['sensor']} {f['detector']}: no false-alarm hours")
        lo, hi = poisson_interval(k)
        ratio, rlo, rhi = k / hours / target, lo / hours / target, hi / hours / target
        rows.append({"arm": f["arm"], "sensor": f["sensor"], "detector": f["detector"], "target_per_h": target,
                     "count": k, "hours": hours, "rate_per_h": k / hours, "lower95_per_h": lo / hours,
                     "upper95_per_h": hi / hours, "ratio": ratio, "ratio_lower95": rlo, "ratio_upper95": rhi,
                     "within_factor_2": rlo >= 0.5 and rhi <= 2.0, "consistent": rlo <= 1.0 <= rhi})
    if not rows:
        raise ValueError(f"no false-alarm rows at threshold scale {scale:g} (scales: "
                         f"{sorted({f['scale'] for f in counts})})")
    return rows


def _thresholds(path: str) -> Dict[str, bytes]:
    folder = os.path.join(path, "thresholds")
    out = {}
    for name in sorted(os.listdir(folder)):
        with open(os.path.join(folder, name), "rb") as f:
            out[name] = f.read()
    return out


def pool(parts: List[Tuple[str, Dict]]) -> Dict:
    """One summary of the false alarms of several parts of one campaign.

    @param parts (folder, summary.json) per part; every folder's thresholds/ must hold the same files, byte
           for byte (the same calibration: the parts differ in their evaluation seed only)
    @returns a summary with the pooled false_alarms (and false_alarms_by_target, targets_per_hour when the
             parts have a target axis) and equal_rate at 1 per hour from the pooled counts of the first target
    @throws ValueError when the parts' thresholds, targets or rows differ
    """
    if not parts:
        raise ValueError("nothing to pool")
    first_path, first = parts[0]
    reference = _thresholds(first_path)
    if not reference:
        raise ValueError(f"{first_path}/thresholds: empty (expected the sweep's calibrated thresholds)")
    key_names = ("arm", "sensor", "detector", "target_per_h", "scale")
    pooled: Dict[Tuple, Dict] = {}
    for path, summary in parts:
        if _thresholds(path) != reference:
            raise ValueError(f"{path}/thresholds differ from {first_path}/thresholds: not parts of one campaign "
                             "(expected the same sweep file but for its seed)")
        if summary.get("targets_per_hour") != first.get("targets_per_hour"):
            raise ValueError(f"{path}: target rates {summary.get('targets_per_hour')} differ from {first_path}'s")
        counts = summary.get("false_alarms_by_target", summary["false_alarms"])
        keys = set()
        for f in counts:
            k = tuple(f.get(n) for n in key_names)
            keys.add(k)
            c = pooled.setdefault(k, {n: f.get(n) for n in key_names} | {"count": 0, "hours": 0.0})
            c["count"] += int(f["count"])
            c["hours"] += float(f["hours"])
        if keys != set(pooled):
            raise ValueError(f"{path}: its arms, sensors, detectors, targets or scales differ from {first_path}'s")
    rows = list(pooled.values())
    for c in rows:
        c["rate_per_h"] = c["count"] / c["hours"] if c["hours"] else None
    out: Dict = {"parts": [p for p, _ in parts]}
    targets = first.get("targets_per_hour")
    if targets:
        out["targets_per_hour"] = targets
        out["false_alarms_by_target"] = rows
        primary = [dict(c) for c in rows if c["target_per_h"] == targets[0]]
    else:
        primary = rows
    for c in primary:
        c.pop("target_per_h", None)
    out["false_alarms"] = primary
    # The 1/h operating point on the pooled counts: the most sensitive scale whose rate is <= 1/h.
    equal = []
    groups = list(dict.fromkeys((c["arm"], c["sensor"], c["detector"]) for c in primary))
    for arm, sensor, det in groups:
        mine = sorted((c for c in primary if (c["arm"], c["sensor"], c["detector"]) == (arm, sensor, det)),
                      key=lambda c: c["scale"])
        ok = [c for c in mine if c["rate_per_h"] is not None and c["rate_per_h"] <= 1.0]
        e: Dict = {"arm": arm, "sensor": sensor, "detector": det, "target": "1 per hour", "target_per_h": 1.0,
                   "scale": ok[0]["scale"] if ok else None}
        if ok:
            e.update({"fa_count": ok[0]["count"], "fa_hours": ok[0]["hours"], "fa_per_h": ok[0]["rate_per_h"]})
        equal.append(e)
    out["equal_rate"] = equal
    return out


def campaigns_of(summary: Dict, path: str, rate: Optional[float]) -> List[Tuple[float, str, Dict]]:
    """The campaigns one merged sweep holds: `rate` (None: every rate of its target axis).

    @param summary the sweep's summary.json
    @param path its folder (for the tables' headings)
    @param rate the target rate [1/h] its thresholds were calibrated for, or None
    @returns (target, path, summary) per campaign
    @throws ValueError for None on a sweep without a target axis, or a rate the axis does not hold
    """
    targets = summary.get("targets_per_hour")
    if rate is None:
        if not targets:
            raise ValueError(f"{path}: the sweep has no target axis (calibration.target_rates_per_hour): "
                             "expected RATE:DIR, the rate its thresholds were calibrated for")
        return [(float(t), path, summary) for t in targets]
    if targets and rate not in targets:
        raise ValueError(f"{path}: no rows calibrated for {rate:g} per hour (the sweep's targets: "
                         f"{', '.join(format(t, 'g') for t in targets)} per hour)")
    return [(rate, path, summary)]


def operating_points(summary: Dict) -> Dict[Tuple[str, str, str], Dict]:
    """Each detector's 1/h operating point (summary "equal_rate", target 1 per hour)."""
    return {(e["arm"], e["sensor"], e["detector"]): e for e in summary["equal_rate"] if e["target"] == "1 per hour"}


def _f(v: Optional[float], spec: str = ".2f") -> str:
    return "–" if v is None else format(v, spec)


def markdown(campaigns: List[Tuple[float, str, Dict]]) -> str:
    """The tables: per campaign, measured / target at scale 1; for the 1/h campaign also the operating points."""
    L = []
    for target, path, summary in campaigns:
        L.append(f"### Calibrated for {target:g} per hour ({path})\n")
        L.append("| arm | sensor | detector | false alarms | hours | rate [1/h] | 95 % interval [1/h] | "
                 "measured / target | 95 % interval | within 2× |")
        L.append("|---|---|---|---|---|---|---|---|---|---|")
        for r in accuracy_rows(summary, target):
            L.append(f"| {r['arm']} | {r['sensor']} | {r['detector']} | {r['count']} | {r['hours']:.3g} | "
                     f"{r['rate_per_h']:.3g} | {r['lower95_per_h']:.3g}–{r['upper95_per_h']:.3g} | {r['ratio']:.3g} | "
                     f"{r['ratio_lower95']:.3g}–{r['ratio_upper95']:.3g} | {'yes' if r['within_factor_2'] else 'no'} |")
        L.append("")
        if target == 1.0 and summary.get("targets_per_hour", [1.0])[0] == 1.0:
            L.append("Each detector at its 1/h operating point (most sensitive scale with ≤ 1 per hour on these "
                     "hours; chosen on the same hours, so biased low):\n")
            L.append("| arm | sensor | detector | scale | false alarms | hours | rate [1/h] | 95 % interval [1/h] |")
            L.append("|---|---|---|---|---|---|---|---|")
            for (arm, sensor, det), e in operating_points(summary).items():
                if e["scale"] is None:
                    L.append(f"| {arm} | {sensor} | {det} | not reached | | | | |")
                    continue
                lo, hi = poisson_interval(int(e["fa_count"]))
                L.append(f"| {arm} | {sensor} | {det} | {e['scale']:g} | {e['fa_count']} | {e['fa_hours']:.2f} | "
                         f"{_f(e['fa_per_h'], '.3g')} | {lo / e['fa_hours']:.3g}–{hi / e['fa_hours']:.3g} |")
            L.append("")
    if len(campaigns) > 1:
        L.append("### Measured / target at every calibrated rate (scale 1, 95 % interval)\n")
        heads = [f"{t:g}/h" for t, _, _ in campaigns]
        L.append("| arm | sensor | detector | " + " | ".join(heads) + " |")
        L.append("|---|---|---|" + "---|" * len(heads))
        cells: Dict[Tuple[str, str, str], List[str]] = {}
        for i, (target, _, summary) in enumerate(campaigns):
            for r in accuracy_rows(summary, target):
                row = cells.setdefault((r["arm"], r["sensor"], r["detector"]), [""] * len(campaigns))
                row[i] = (f"{r['ratio']:.2f} ({r['ratio_lower95']:.2f}–{r['ratio_upper95']:.2f}), "
                          f"{r['count']} in {r['hours']:.3g} h")
        for (arm, sensor, det), row in cells.items():
            L.append(f"| {arm} | {sensor} | {det} | " + " | ".join(c or "–" for c in row) + " |")
        L.append("")
    return "\n".join(L) + "\n"


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cdi_tools.fa_report", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--campaign", action="append", default=[], metavar="[RATE:]DIR",
                    help="target rate [1/h] the sweep in DIR was calibrated for, and its merged output folder; "
                         "DIR alone: every rate of its target axis")
    ap.add_argument("--pool", action="append", default=[], metavar="DIR",
                    help="a part of one campaign (repeat: pooled into one campaign per target rate)")
    ap.add_argument("--out", default=None, help="also write the tables to this Markdown file")
    args = ap.parse_args(argv)
    try:
        campaigns = gather(args.campaign, args.pool)
        text = markdown(campaigns)
    except (KeyError, ValueError, OSError) as e:
        print(f"fa_report: {e}", file=sys.stderr)
        return 1
    print(text, end="")
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)
    return 0


def _load(path: str) -> Dict:
    try:
        with open(os.path.join(path, "summary.json")) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        raise ValueError(f"{path}/summary.json: {e} (merge the sweep first: cdi-run sweep --merge-only)") from e


def gather(campaign_args: List[str], pool_args: List[str]) -> List[Tuple[float, str, Dict]]:
    """The campaigns of --campaign [RATE:]DIR arguments, then the pooled --pool parts (one per target rate).

    @throws ValueError for a malformed argument, an unreadable summary or parts that are not one campaign
    """
    campaigns: List[Tuple[float, str, Dict]] = []
    for c in campaign_args:
        rate, sep, path = c.partition(":")
        target: Optional[float] = None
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
    if pool_args:
        pooled = pool([(p, _load(p)) for p in pool_args])
        label = f"{len(pool_args)} parts pooled: " + ", ".join(pool_args)
        targets = pooled.get("targets_per_hour")
        if targets:
            campaigns.extend((float(t), label, pooled) for t in targets)
        else:
            raise ValueError("--pool: the parts have no target axis (calibration.target_rates_per_hour); "
                             "pool parts of a sweep that has one")
    if not campaigns:
        raise ValueError("nothing to report: expected --campaign or --pool")
    return campaigns


if __name__ == "__main__":
    sys.exit(main())
