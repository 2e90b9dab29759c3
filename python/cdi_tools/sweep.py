"""The detection benchmark at scale (cdi-run sweep): runs cdi-sweep (C++, in
process, all cores), merges its shards, and turns the rows into
summary.json, conditions.csv, report.md and plots.

Definitions (docs/theory/statistical-limit.md; the rows come from ground truth only):
- false alarms per hour, per arm x sensor x detector x threshold scale: the
  latches while no force acted, over the force-free time after the hold-off
  (collision-free runs plus the time before onset of collision runs); with a
  count of k in H hours the exact Poisson 95 % upper bound (3.0/H for k = 0);
- a condition: arm, model error, motion, sensor, force profile, link; its
  delay statistics over its runs at one detector and scale, where a miss
  counts as an infinite delay (so the median is "miss" when P_d < 1/2);
- the limit: per run the clairvoyant matched-filter delay at each rate of
  the sweep's limit_rates_per_hour (statistical_limit.h); ratios delay/limit
  use the limit at 1 per hour, over the detected runs whose limit is > 0;
- the strict bound beside the limit: the same clairvoyant test with the
  encoder's white noise alone (no quantization): by the data-processing
  inequality no detector on quantized readings beats it; the limit (white
  quantization noise added) is the approximation the tables quote;
- the limit check: per condition x detector x scale, the median delay must
  not be below the median strict bound (and is reported where it is below
  the limit) at that detector's false-alarm rate on that
  arm, sensor, model error and motion (its 95 % upper bound, rounded up to a
  listed rate); conditions whose bound exceeds 1000 per hour are not
  checked (there a chance latch after the onset is likely: MAX_CHECKED_RATE);
- the operating point of a detector for an arm x sensor at a target rate:
  its most sensitive threshold scale whose false-alarm rate (point estimate)
  is <= the target.
The summary is a pure function of the rows in plan order, so merged shards
give the same summary.json, byte for byte, as one unsharded run.
"""

import csv
import functools
import glob
import json
import math
import os
import re
import statistics
import subprocess
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from cdi_tools import atomic, paths
from cdi_tools.sweep_summary import (
    BelowLimit,
    Condition,
    ConditionKey,
    Curve,
    DelayStats,
    EqualRate,
    FalseAlarms,
    FalseAlarmsAtTarget,
    Generalization,
    LimitAtRate,
    LimitCheck,
    LimitCurve,
    OperatingPoint,
    PerDetector,
    PerProfile,
    SweepSummary,
    WorstCondition,
)

INF = float("inf")
# The limit check needs a detector whose false alarms are rare next to its
# delay: above this rate (per motion, 95 % bound) a latch right after the
# onset is as likely a false alarm as a detection (the sub-limit medians come
# from such detectors, most on the least sensitive motion with the coarse
# encoder).
MAX_CHECKED_RATE = 1000.0  # [1/h]
# The force profiles in the order the tables show them: rows.csv's, with a push
# on a motion that holds still (motion_kind hold) as "push_still" beside the
# push on a moving arm. A profile not listed follows them.
PROFILE_ORDER = ("step", "ramp", "half_sine", "obstacle", "push", "push_still", "clamp")


def profile_group(profile: str, motion_kind: str) -> str:
    """The column a collision row's profile has in the tables per profile: its
    profile, "push_still" for a push while the arm holds still."""
    return "push_still" if profile == "push" and motion_kind == "hold" else profile


def _profile_rank(profile: str) -> tuple[int, str]:
    return (PROFILE_ORDER.index(profile) if profile in PROFILE_ORDER else len(PROFILE_ORDER), profile)


# The columns of rows.csv (cdi-sweep writes its header from this file) and of conditions.csv.
COLUMNS_FILE = os.path.join(paths.REPO, "sweep", "report_columns.json")


@dataclass(frozen=True)
class ReportColumns:
    """The sweep report's CSV columns (sweep/report_columns.json, which names what each field holds)."""

    rows_always: tuple[str, ...]  # rows.csv: in every sweep, first, in this order
    rows_spatial: str  # rows.csv: in a sweep with a spatial arm
    rows_target_axis: str  # rows.csv: in a sweep with calibration.target_rates_per_hour
    rows_per_limit_rate: tuple[str, ...]  # rows.csv: prefixes, each followed by R/h per limit rate R
    rows_last: str  # rows.csv: the last column
    conditions: tuple[str, ...]  # conditions.csv, in this order


def load_report_columns(path: str) -> ReportColumns:
    """A columns file such as sweep/report_columns.json.

    @throws ValueError naming the file and the key for a file that is not JSON,
        a missing key or a value that is not a column name (a list of them)
    """
    with open(path, encoding="utf-8") as f:
        try:
            data = json.load(f)
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}: not JSON: {e}") from e

    def names(obj: Any, key: str, where: str) -> tuple[str, ...]:
        v = obj.get(key) if isinstance(obj, dict) else None
        if not isinstance(v, list) or not v or not all(isinstance(x, str) and x for x in v):
            raise ValueError(f"{path}: key {where}{key}: {v!r} (expected a list of column names)")
        return tuple(v)

    def name(obj: Any, key: str, where: str) -> str:
        v = obj.get(key) if isinstance(obj, dict) else None
        if not isinstance(v, str) or not v:
            raise ValueError(f"{path}: key {where}{key}: {v!r} (expected a column name)")
        return v

    rows = data.get("rows") if isinstance(data, dict) else None
    return ReportColumns(
        rows_always=names(rows, "always", "rows."),
        rows_spatial=name(rows, "spatial", "rows."),
        rows_target_axis=name(rows, "target_axis", "rows."),
        rows_per_limit_rate=names(rows, "per_limit_rate", "rows."),
        rows_last=name(rows, "last", "rows."),
        conditions=names(data, "conditions", ""),
    )


@functools.cache
def report_columns() -> ReportColumns:
    """sweep/report_columns.json, read once."""
    return load_report_columns(COLUMNS_FILE)


def run_cdi_sweep(
    sweep_file: str,
    out_dir: str,
    jobs: int | None = None,
    shard: str | None = None,
    quiet: bool = False,
    force: bool = False,
) -> None:
    argv = [paths.app("cdi-sweep"), sweep_file, "--out", out_dir, "--root", paths.REPO]
    if force:
        argv += ["--force"]
    if jobs:
        argv += ["--jobs", str(jobs)]
    if shard:
        argv += ["--shard", shard]
    if quiet:
        argv += ["--quiet"]
    subprocess.run(argv, check=True)


def fnv1a64(text: str) -> str:
    """ParameterHash of cdi/observer/threshold_identity.h (16 hex digits)."""
    h = 1469598103934665603
    for b in text.encode():
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def input_files(text: str) -> dict[str, str]:
    """{path: hash} of a manifest's or run file's "input_file HASH PATH" lines
    (one per input of the sweep; the path relative to cdi-sweep's --root).

    @param text the file's content
    @returns every input file's hash, by path; empty for a text without such lines
    """
    out: dict[str, str] = {}
    for line in text.splitlines():
        parts = line.split(" ", 2)
        if len(parts) == 3 and parts[0] == "input_file":
            out[parts[2]] = parts[1]
    return out


def changed_inputs(shard: dict[str, str], manifest: dict[str, str]) -> str:
    """Which input files differ between a shard's run file and the manifest.

    @param shard input_files() of the shard's run file
    @param manifest input_files() of manifest.txt
    @returns a clause naming each file whose hash differs, or that only one side names
    """
    if not shard:
        return "the shard's run file names no input file"
    differ = sorted(p for p in manifest if p in shard and shard[p] != manifest[p])
    only_manifest = sorted(p for p in manifest if p not in shard)
    only_shard = sorted(p for p in shard if p not in manifest)
    parts = [f"{', '.join(differ)} differ{'s' if len(differ) == 1 else ''}"] if differ else []
    if only_manifest:
        parts.append(f"only manifest.txt reads {', '.join(only_manifest)}")
    if only_shard:
        parts.append(f"only the shard read {', '.join(only_shard)}")
    return "; ".join(parts) if parts else "every input file's hash agrees"


@dataclass(frozen=True)
class Manifest:
    """A sweep folder's manifest.txt (cdi-sweep writes it): what every shard in the folder ran under."""

    sweep_name: str
    sweep_file_hash: str  # fnv1a64 of the sweep file
    seed: int
    shards: int  # N of the split into run-<i>-of-<N> (1: unsharded)
    code_version: str
    code_commit: str  # the build's git commit ("-dirty" for a changed tree), or "unknown" without git
    inputs: int  # how many files the sweep reads
    inputs_hash: str  # a hash over every file the sweep reads (input_files() gives each one's own)


def _manifest(path: str, values: dict[str, str]) -> Manifest:
    """A Manifest from manifest.txt's keys and values.

    @throws ValueError naming the file and the key for a missing key or a count that is not an integer
    """

    def text(key: str) -> str:
        if key not in values:
            raise ValueError(f"{path}: key {key} is missing (expected the manifest cdi-sweep writes)")
        return values[key]

    def count(key: str) -> int:
        v = text(key)
        try:
            return int(v)
        except ValueError:
            raise ValueError(f"{path}: key {key}: {v!r} (expected an integer)") from None

    return Manifest(
        sweep_name=text("sweep_name"),
        sweep_file_hash=text("sweep_file_hash"),
        seed=count("seed"),
        shards=count("shards"),
        code_version=text("code_version"),
        code_commit=text("code_commit"),
        inputs=count("inputs"),
        inputs_hash=text("inputs_hash"),
    )


def read_manifest(out_dir: str) -> Manifest:
    """The folder's manifest.txt (written by cdi-sweep), after
    checking that every run-<i>-of-<N>.txt was written under it: a shard of
    other code (its git commit; when either commit is "unknown", a source
    tree without git, its version), of other inputs (the hash over every
    file the sweep reads; the refusal names the files whose own hash
    differs) or of another sweep, seed or split is refused.

    @param out_dir the sweep's folder
    @returns the manifest (its input_file lines left out: input_files() reads them)
    @throws ValueError for a folder without manifest.txt, a manifest that lacks a key, or a shard written under
        another manifest, naming both values (and, for other inputs, the files that differ)
    """
    path = os.path.join(out_dir, "manifest.txt")
    try:
        with open(path) as f:
            text = f.read()
    except FileNotFoundError:
        raise ValueError(
            f"{out_dir}: no manifest.txt: expected a folder written by cdi-sweep (run the sweep into it again)"
        ) from None
    manifest = dict(
        line.split(" ", 1) for line in text.splitlines() if " " in line and not line.startswith("input_file ")
    )
    parsed = _manifest(path, manifest)
    stamp = fnv1a64(text)
    for info in sorted(glob.glob(os.path.join(out_dir, "run-*-of-*.txt"))):
        with open(info) as f:
            run_text = f.read()
        kv = dict(line.split(" ", 1) for line in run_text.splitlines() if " " in line)
        commits = (kv.get("code_commit", "unknown"), manifest.get("code_commit", "unknown"))
        for key in ("code_version" if "unknown" in commits else "code_commit", "inputs_hash"):
            if kv.get(key) != manifest.get(key):
                found, expected = kv.get(key, "<missing>"), manifest.get(key, "<missing>")
                what = "other code"
                if key == "inputs_hash":
                    what = f"other inputs ({changed_inputs(input_files(run_text), input_files(text))})"
                raise ValueError(
                    f"{info}: {key} {found}: expected {expected}, this folder's {key} (manifest.txt): "
                    f"a shard of {what}; run it again"
                )
        if kv.get("manifest") != stamp:
            raise ValueError(
                f"{info}: manifest {kv.get('manifest', '<missing>')}: expected {stamp}, this folder's "
                f"sweep ({' '.join(text.split())}): a shard of another sweep or code version"
            )
    return parsed


def shard_index(path: str) -> int:
    """i of a shard's rows file rows-<i>-of-<N>.csv.

    @throws ValueError for a file not named so
    """
    m = re.match(r"rows-(\d+)-of-\d+\.csv$", os.path.basename(path))
    if not m:
        raise ValueError(f"{path}: expected a shard's rows named rows-<i>-of-<N>.csv")
    return int(m.group(1))


def read_row_files(files: Sequence[str]) -> tuple[list[str], list[list[str]]]:
    """The header and rows of the rows files of one sweep (rows.csv, or shards), in plan order.

    @param files at least one CSV file, each with the same header row
    @returns (header, rows); rows sorted by item (column 0), stable: within an item the file order stands
    @throws ValueError for no file, an empty file, a header that differs from the first file's or lacks
        a column of sweep/report_columns.json
    """
    if not files:
        raise ValueError("no rows file to read")
    header: list[str] | None = None
    rows: list[list[str]] = []
    for f in files:
        with open(f, newline="") as fh:
            r = csv.reader(fh)
            h = next(r, None)
            if h is None:
                raise ValueError(f"{f}: empty: expected a header row")
            if header is not None and h != header:
                raise ValueError(f"{f}: header differs from the other shards")
            cols = report_columns()
            missing = [c for c in (*cols.rows_always, cols.rows_last) if c not in h]
            if missing:
                raise ValueError(
                    f"{f}: header lacks the columns {', '.join(missing)} (expected those of {COLUMNS_FILE}: "
                    "a rows file of another cdi-sweep version?)"
                )
            header = h
            rows.extend(r)
    rows.sort(key=lambda r: int(r[0]))
    assert header is not None  # files is not empty
    return header, rows


def read_rows(out_dir: str) -> tuple[list[str], list[list[str]]]:
    """Rows of rows.csv, or of every shard rows-<i>-of-<N>.csv (all N of the
    manifest's split must be there, each with its run-<i>-of-<N>.txt), in
    plan order."""
    n = read_manifest(out_dir).shards
    whole = os.path.join(out_dir, "rows.csv")
    shards = sorted(glob.glob(os.path.join(out_dir, "rows-*-of-*.csv")))
    if n > 1:
        stray = [os.path.basename(x) for x in shards if not x.endswith(f"-of-{n}.csv")]
        if stray:
            raise ValueError(f"{out_dir}: {', '.join(stray)}: expected shards of the manifest's split into {n}")
        have = {shard_index(x) for x in shards}
        missing = sorted(set(range(n)) - have)
        if missing:
            raise ValueError(f"{out_dir}: shards {missing} of {n} are missing")
        files = [os.path.join(out_dir, f"rows-{i}-of-{n}.csv") for i in range(n)]
    else:
        if shards:
            raise ValueError(
                f"{out_dir}: {', '.join(os.path.basename(x) for x in shards)}: shard files beside an "
                "unsharded sweep's rows.csv (expected none)"
            )
        if not os.path.exists(whole):
            raise FileNotFoundError(f"{out_dir}: no rows.csv")
        files = [whole]
    # cdi-sweep writes a shard's run file after its rows: rows without one
    # are from a shard that did not finish, or were not written under this
    # manifest (read_manifest checks the run files that are there).
    for i in range(n):
        info = os.path.join(out_dir, f"run-{i}-of-{n}.txt")
        if not os.path.exists(info):
            raise ValueError(
                f"{os.path.join(out_dir, os.path.basename(files[i]))}: no {os.path.basename(info)} beside "
                "it: expected the run file cdi-sweep writes when the shard is done (run the shard again)"
            )
    return read_row_files(files)


def write_rows(path: str, header: Sequence[str], rows: Sequence[Sequence[str]]) -> None:
    with atomic.open_atomic(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)


def _num(s: str) -> float | None:
    return float(s) if s != "" else None


def poisson_upper95(k: int) -> float:
    """Exact one-sided 95 % upper bound of a Poisson mean after k events."""
    lo, hi = 0.0, 10.0 + 10.0 * k
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid < 700.0:
            term, cdf = math.exp(-mid), 0.0
            for i in range(k + 1):
                cdf += term
                term *= mid / (i + 1)
        else:  # e^-mid underflows: sum the terms in log space
            logs = [-mid + i * math.log(mid) - math.lgamma(i + 1) for i in range(k + 1)]
            top = max(logs)
            cdf = math.exp(top) * math.fsum(math.exp(v - top) for v in logs)
        lo, hi = (mid, hi) if cdf > 0.05 else (lo, mid)
    return 0.5 * (lo + hi)


def _median(xs: Sequence[float]) -> float | None:
    return statistics.median(xs) if xs else None


def _median_of(xs: Sequence[float]) -> float:
    """The median of a list that is not empty."""
    return statistics.median(xs)


def _limit_rate(column: str) -> float:
    """R of a rows column limit_s@<R>/h [1/h].

    @throws ValueError for a column not named so
    """
    m = re.match(r"limit_s@(.*)/h", column)
    if not m:
        raise ValueError(f"rows column {column!r}: expected limit_s@<rate>/h")
    return float(m.group(1))


def _pct(xs: Sequence[float], p: float) -> float | None:
    """Nearest-rank percentile."""
    if not xs:
        return None
    s = sorted(xs)
    return s[max(0, math.ceil(p / 100.0 * len(s)) - 1)]


def summarize(header: Sequence[str], raw: Sequence[Sequence[str]]) -> SweepSummary:
    """The summary (summary.json) of a sweep's rows in plan order; see the module's definitions."""
    col = {h: i for i, h in enumerate(header)}
    limit_cols = [h for h in header if h.startswith("limit_s@")]
    bound_cols = [h for h in header if h.startswith("bound_s@")]
    rates = [_limit_rate(h) for h in limit_cols]
    ref = min(range(len(rates)), key=lambda i: abs(math.log(rates[i])))  # the 1/h column
    rows: list[dict[str, Any]] = []
    for r in raw:
        d: dict[str, Any] = {
            h: r[col[h]]
            for h in ("item", "kind", "arm", "model_error", "motion", "motion_kind", "sensor", "detector", "profile")
        }
        d["scale"] = float(r[col["scale"]])
        d["link"] = int(r[col["link"]]) if r[col["link"]] else None
        for h in (
            "magnitude_N",
            "point_fraction",
            "onset_s",
            "delay_s",
            "force_error_latch_N",
            "force_error_settled_N",
            "exposure_s",
            "armed_fraction",
        ):
            d[h] = _num(r[col[h]])
        d["detected"] = r[col["detected"]] == "1"
        d["isolated_link"] = int(r[col["isolated_link"]]) if r[col["isolated_link"]] else None
        d["false_alarms"] = int(r[col["false_alarms"]])
        d["limits"] = [_num(r[col[h]]) for h in limit_cols]
        d["bounds"] = [_num(r[col[h]]) for h in bound_cols]
        d["simulated_s"] = float(r[col["simulated_s"]])
        rows.append(d)
    # A target-rate axis (calibration.target_rates_per_hour, column target_per_h):
    # false alarms per arm x sensor x detector x target x scale; everything
    # else from the first target's rows, as a sweep calibrated for it alone.
    by_target = None
    if "target_per_h" in col:
        for d, r in zip(rows, raw):
            d["target_per_h"] = float(r[col["target_per_h"]])
        targets = list(dict.fromkeys(d["target_per_h"] for d in rows))
        fa_t: dict[tuple[Any, ...], list[Any]] = {}  # key: [count, exposure [s]]
        for d in rows:
            c = fa_t.setdefault((d["arm"], d["sensor"], d["detector"], d["target_per_h"], d["scale"]), [0, 0.0])
            c[0] += d["false_alarms"]
            c[1] += d["exposure_s"] or 0.0
        by_target = []
        for (arm, sensor, det, target, scale), (count, secs) in fa_t.items():
            hours = secs / 3600.0
            by_target.append(
                FalseAlarmsAtTarget(
                    arm=arm,
                    sensor=sensor,
                    detector=det,
                    target_per_h=target,
                    scale=scale,
                    count=count,
                    hours=hours,
                    rate_per_h=count / hours if hours else None,
                    upper95_per_h=poisson_upper95(count) / hours if hours else None,
                )
            )
        rows = [d for d in rows if d["target_per_h"] == targets[0]]
    detectors = list(dict.fromkeys(d["detector"] for d in rows))
    scales = sorted({d["scale"] for d in rows})
    groups = list(dict.fromkeys((d["arm"], d["sensor"]) for d in rows))

    # False alarms per arm x sensor x detector x scale.
    fa: dict[tuple[Any, ...], list[Any]] = {}  # key: [count, exposure [s]]
    for d in rows:
        k = (d["arm"], d["sensor"], d["detector"], d["scale"])
        c = fa.setdefault(k, [0, 0.0])
        c[0] += d["false_alarms"]
        c[1] += d["exposure_s"] or 0.0
    fa_rows = []
    for (arm, sensor, det, scale), (count, secs) in fa.items():
        hours = secs / 3600.0
        fa_rows.append(
            FalseAlarms(
                arm=arm,
                sensor=sensor,
                detector=det,
                scale=scale,
                count=count,
                hours=hours,
                rate_per_h=count / hours if hours else None,
                upper95_per_h=poisson_upper95(count) / hours if hours else None,
            )
        )
    fa_of = {(f.arm, f.sensor, f.detector, f.scale): f for f in fa_rows}
    # The same per motion and model error (the limit check's rate: a threshold
    # calibrated on other motions can sit near the band edge on this one).
    fa_motion: dict[tuple[Any, ...], list[Any]] = {}
    for d in rows:
        c = fa_motion.setdefault(
            (d["arm"], d["sensor"], d["model_error"], d["motion"], d["detector"], d["scale"]), [0, 0.0]
        )
        c[0] += d["false_alarms"]
        c[1] += d["exposure_s"] or 0.0

    hits = [d for d in rows if d["kind"] == "collision" and d["onset_s"] is not None]

    def stats(sel: Sequence[dict[str, Any]]) -> DelayStats:
        delays = [d["delay_s"] * 1e3 if d["detected"] else INF for d in sel]
        det = [d for d in sel if d["detected"]]
        lim = [(d["limits"][ref] * 1e3 if d["limits"][ref] is not None else INF) for d in sel]
        ratios = [d["delay_s"] / d["limits"][ref] for d in det if d["limits"][ref]]
        iso = [d for d in det if d["isolated_link"] is not None]
        return DelayStats(
            runs=len(sel),
            detected=len(det),
            p_detect=len(det) / len(sel) if sel else None,
            delay_median_ms=_median(delays),
            delay_p95_ms=_pct(delays, 95),
            delay_max_ms=max(delays) if delays else None,
            isolation_accuracy=(sum(d["isolated_link"] == d["link"] for d in iso) / len(iso)) if iso else None,
            force_error_latch_median_N=_median([d["force_error_latch_N"] for d in det]),
            force_error_settled_median_N=_median(
                [d["force_error_settled_N"] for d in det if d["force_error_settled_N"] is not None]
            ),
            limit_median_ms=_median(lim) if _median(lim) != INF else None,
            ratio_median=_median(ratios),
        )

    # Operating points: per arm x sensor x detector, the most sensitive scale at <= target.
    def operating_scale(arm: str, sensor: str, det: str, target: float) -> float | None:
        ok = []
        for s in scales:
            f = fa_of.get((arm, sensor, det, s))
            if f is not None and f.rate_per_h is not None and f.rate_per_h <= target:
                ok.append(s)
        return min(ok) if ok else None

    equal_rate = []
    for arm, sensor in groups:
        lowest = {det: min(_rate(fa_of[(arm, sensor, det, s)]) for s in scales) for det in detectors}
        common = max(lowest.values())
        for label, target in (("1 per hour", 1.0), ("lowest common", common)):
            for det in detectors:
                s = operating_scale(arm, sensor, det, target)
                point = None
                if s is not None:
                    f = fa_of[(arm, sensor, det, s)]
                    point = OperatingPoint(
                        scale=s,
                        fa_count=f.count,
                        fa_hours=f.hours,
                        fa_per_h=_rate(f),
                        fa_upper95_per_h=_rate(f, upper=True),
                        stats=stats(
                            [
                                d
                                for d in hits
                                if (d["arm"], d["sensor"], d["detector"], d["scale"]) == (arm, sensor, det, s)
                            ]
                        ),
                    )
                equal_rate.append(
                    EqualRate(arm=arm, sensor=sensor, target=label, target_per_h=target, detector=det, point=point)
                )

    curves: list[Curve | LimitCurve] = []
    for arm, sensor in groups:
        for det in detectors:
            for s in scales:
                f = fa_of[(arm, sensor, det, s)]
                st = stats(
                    [d for d in hits if (d["arm"], d["sensor"], d["detector"], d["scale"]) == (arm, sensor, det, s)]
                )
                curves.append(
                    Curve(
                        arm=arm,
                        sensor=sensor,
                        detector=det,
                        scale=s,
                        fa_per_h=f.rate_per_h,
                        fa_upper95_per_h=f.upper95_per_h,
                        fa_count=f.count,
                        fa_hours=f.hours,
                        stats=st,
                    )
                )
        lim_by_rate = []
        for i, rate in enumerate(rates):
            sel = [
                d
                for d in hits
                if (d["arm"], d["sensor"]) == (arm, sensor)
                and d["detector"] == detectors[0]
                and d["scale"] == scales[0]
            ]
            m = _median([d["limits"][i] * 1e3 if d["limits"][i] is not None else INF for d in sel])
            lim_by_rate.append(LimitAtRate(rate_per_h=rate, limit_median_ms=m if m != INF else None))
        curves.append(LimitCurve(arm=arm, sensor=sensor, by_rate=tuple(lim_by_rate)))

    # Conditions at each detector's 1/h operating point (its largest scale if none reaches it).
    cond_keys = list(
        dict.fromkeys((d["arm"], d["model_error"], d["motion"], d["sensor"], d["profile"], d["link"]) for d in hits)
    )
    by: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for d in hits:
        by.setdefault(
            (d["arm"], d["model_error"], d["motion"], d["sensor"], d["profile"], d["link"], d["detector"], d["scale"]),
            [],
        ).append(d)
    conditions = []
    for cond in cond_keys:
        arm, me, motion, sensor, profile, link = cond
        for det in detectors:
            s = operating_scale(arm, sensor, det, 1.0)
            used = s if s is not None else scales[-1]
            conditions.append(
                Condition(
                    arm=arm,
                    model_error=me,
                    motion=motion,
                    sensor=sensor,
                    profile=profile,
                    link=link,
                    detector=det,
                    scale=used,
                    at_1_per_h=s is not None,
                    stats=stats(by.get(cond + (det, used), [])),
                )
            )

    per_detector = []
    for det in detectors:
        mine = [(c, c.stats.ratio_median) for c in conditions if c.detector == det and c.stats.ratio_median is not None]
        worst = sorted(mine, key=lambda cr: -cr[1])[:5]
        per_detector.append(
            PerDetector(
                detector=det,
                conditions=len(mine),
                median_ratio=_median([r for _, r in mine]),
                worst=tuple(
                    WorstCondition(
                        arm=c.arm,
                        model_error=c.model_error,
                        motion=c.motion,
                        sensor=c.sensor,
                        profile=c.profile,
                        link=c.link,
                        ratio_median=r,
                        delay_median_ms=c.stats.delay_median_ms,
                        limit_median_ms=c.stats.limit_median_ms,
                        p_detect=c.stats.p_detect,
                    )
                    for c, r in worst
                ),
                armed_fraction_min=min(
                    (d["armed_fraction"] for d in rows if d["detector"] == det and d["armed_fraction"] is not None),
                    default=None,
                ),
            )
        )

    # Per arm x sensor x detector x profile (a push while holding still apart)
    # at the detector's 1/h operating point: the table of every detector on
    # every force profile.
    by_profile: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for d in hits:
        group = (d["arm"], d["sensor"], d["detector"], d["scale"], profile_group(d["profile"], d["motion_kind"]))
        by_profile.setdefault(group, []).append(d)
    profiles = sorted({k[4] for k in by_profile}, key=_profile_rank)
    per_profile = []
    for arm, sensor in groups:
        for det in detectors:
            s = operating_scale(arm, sensor, det, 1.0)
            used = s if s is not None else scales[-1]
            for profile in profiles:
                runs = by_profile.get((arm, sensor, det, used, profile))
                if runs:
                    per_profile.append(
                        PerProfile(
                            arm=arm,
                            sensor=sensor,
                            detector=det,
                            profile=profile,
                            scale=used,
                            at_1_per_h=s is not None,
                            stats=stats(runs),
                        )
                    )

    # No detector's median delay may be below the limit at its own false-alarm
    # rate on that motion (taken conservatively: the 95 % upper bound, and the
    # listed rate at or above it, whose limit is the smaller).
    violations: list[BelowLimit] = []
    below_approximation: list[BelowLimit] = []
    checked, high_rate = 0, 0
    for key, sel in by.items():
        arm, me, motion, sensor, profile, link, det, s = key
        count, secs = fa_motion[(arm, sensor, me, motion, det, s)]
        bound = poisson_upper95(count) / (secs / 3600.0) if secs else INF
        above = [i for i, r in enumerate(rates) if r >= bound]
        if bound > MAX_CHECKED_RATE:
            high_rate += 1
            continue
        if not above:
            continue
        i = max(above, key=lambda j: -rates[j])  # smallest listed rate >= the bound
        delay = _median_of([d["delay_s"] if d["detected"] else INF for d in sel])
        limit = _median_of([d["limits"][i] if d["limits"][i] is not None else INF for d in sel])
        bound = _median_of([d["bounds"][i] if d["bounds"][i] is not None else INF for d in sel])
        checked += 1
        if delay < bound or delay < limit:
            below = BelowLimit(
                condition=ConditionKey(*key),
                delay_median_s=delay,
                limit_median_s=limit,
                bound_median_s=bound,
                rate_per_h=rates[i],
            )
            (violations if delay < bound else below_approximation).append(below)

    # At scale 1 (the calibrated operating point): the motions of the
    # calibration's family (constant velocity) against the unseen ones.
    generalization = []
    for arm, sensor in groups:
        for det in detectors:
            for family, seen in (("calibrated family (constant velocity)", True), ("unseen motions", False)):
                sel = [
                    d
                    for d in rows
                    if (d["arm"], d["sensor"], d["detector"], d["scale"]) == (arm, sensor, det, 1.0)
                    and (d["motion_kind"] == "constant_velocity") == seen
                ]
                if not sel:
                    continue
                count = sum(d["false_alarms"] for d in sel)
                hours = sum(d["exposure_s"] or 0.0 for d in sel) / 3600.0
                st = stats([d for d in sel if d["kind"] == "collision" and d["onset_s"] is not None])
                generalization.append(
                    Generalization(
                        arm=arm,
                        sensor=sensor,
                        detector=det,
                        motions=family,
                        fa_count=count,
                        fa_hours=hours,
                        fa_per_h=count / hours if hours else None,
                        fa_upper95_per_h=poisson_upper95(count) / hours if hours else None,
                        stats=st,
                    )
                )

    return SweepSummary(
        rates_per_hour=tuple(rates),
        detectors=tuple(detectors),
        scales=tuple(scales),
        generalization=tuple(generalization),
        collision_cases=len({d["item"] for d in hits}),
        free_runs=len({d["item"] for d in rows if d["kind"] == "free"}),
        collision_rows=len(hits),
        simulated_hours_in_rows=sum(
            d["simulated_s"] for d in rows if d["detector"] == detectors[0] and d["scale"] == scales[0]
        )
        / 3600.0,
        false_alarms=tuple(fa_rows),
        equal_rate=tuple(equal_rate),
        curves=tuple(curves),
        conditions=tuple(conditions),
        per_detector=tuple(per_detector),
        per_profile=tuple(per_profile),
        limit_check=LimitCheck(
            checked=checked,
            violations=tuple(violations),
            max_rate_per_h=MAX_CHECKED_RATE,
            not_checked_high_rate=high_rate,
            below_approximation=tuple(below_approximation),
        ),
        targets_per_hour=tuple(targets) if by_target is not None else None,
        false_alarms_by_target=tuple(by_target) if by_target is not None else None,
    )


def _rate(f: FalseAlarms, upper: bool = False) -> float:
    """A false-alarm row's rate (or its 95 % upper bound) [1/h], where it has exposure.

    @throws ValueError for a row without exposure (no rate)
    """
    v = f.upper95_per_h if upper else f.rate_per_h
    if v is None:
        raise ValueError(f"{f.arm} {f.sensor} {f.detector} at scale {f.scale:g}: no false-alarm exposure")
    return v


def merge(out_dir: str) -> SweepSummary:
    """Merges rows (shards or one file) and writes rows.csv (if sharded),
    summary.json and conditions.csv; returns the summary."""
    header, rows = read_rows(out_dir)
    if not os.path.exists(os.path.join(out_dir, "rows.csv")):
        write_rows(os.path.join(out_dir, "rows.csv"), header, rows)
    summary = summarize(header, rows)
    with atomic.open_atomic(os.path.join(out_dir, "summary.json"), "w") as f:
        f.write(summary.dumps())
    keys = list(report_columns().conditions)
    with atomic.open_atomic(os.path.join(out_dir, "conditions.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, keys, lineterminator="\n")
        w.writeheader()
        w.writerows(c.to_json() for c in summary.conditions)
    return summary


def fmt(v: Any, spec: str = ".1f", none: str = "–") -> str:
    if v is None:
        return none
    if isinstance(v, str):
        return v
    if isinstance(v, float) and math.isinf(v):
        return "miss"
    return format(v, spec)


def profile_table(rows: Sequence[PerProfile]) -> list[str]:
    """The Markdown table of every detector x force profile: a line per arm x
    sensor x detector, a column per profile, each cell "P_d · median delay ·
    limit · median delay/limit" at the detector's 1/h operating point ("*":
    no scale reaches 1/h, the largest is used). Empty for no rows."""
    if not rows:
        return []
    profiles = sorted({p.profile for p in rows}, key=_profile_rank)
    lines = [
        "| arm | sensor | detector | " + " | ".join(profiles) + " |",
        "|---|---|---|" + "---|" * len(profiles),
    ]
    cells: dict[tuple[str, str, str], dict[str, str]] = {}
    for p in rows:
        st = p.stats
        cells.setdefault((p.arm, p.sensor, p.detector), {})[p.profile] = (
            f"{fmt(st.p_detect, '.2f')} · {fmt(st.delay_median_ms)} · {fmt(st.limit_median_ms)} · "
            f"{fmt(st.ratio_median, '.1f')}{'' if p.at_1_per_h else ' *'}"
        )
    for (arm, sensor, det), by in cells.items():
        lines.append(f"| {arm} | {sensor} | {det} | " + " | ".join(by.get(p, "") for p in profiles) + " |")
    return lines


def plot(out_dir: str, summary: SweepSummary, header: Sequence[str], raw: Sequence[Sequence[str]]) -> list[str]:
    if not summary.collision_cases:  # a collision-free sweep (false alarms only): no delays to plot
        return []
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    col = {h: i for i, h in enumerate(header)}
    if summary.targets_per_hour is not None:  # a target-rate axis: the plots are the first target's, as the summary
        first = summary.targets_per_hour[0]
        raw = [r for r in raw if float(r[col["target_per_h"]]) == first]
    ref = [h for h in header if h.startswith("limit_s@")]
    ref_col = min(ref, key=lambda h: abs(math.log(_limit_rate(h))))
    groups = list(dict.fromkeys((c.arm, c.sensor) for c in summary.curves))
    colors = {d: f"C{i}" for i, d in enumerate(summary.detectors)}
    files: list[str] = []
    for arm, sensor in groups:
        fig, ax = plt.subplots(2, 2, figsize=(12, 9))
        # Delay versus false alarms.
        a = ax[0][0]
        for det in summary.detectors:
            mine = [
                c
                for c in summary.curves
                if isinstance(c, Curve) and (c.arm, c.sensor, c.detector) == (arm, sensor, det)
            ]
            xs = [c.fa_per_h if c.fa_count else c.fa_upper95_per_h for c in mine]
            ys = [
                c.stats.delay_median_ms
                if c.stats.delay_median_ms is not None and not math.isinf(c.stats.delay_median_ms)
                else None
                for c in mine
            ]
            a.plot(
                [x for x, y in zip(xs, ys) if y is not None],
                [y for y in ys if y is not None],
                "o-",
                color=colors[det],
                label=det,
            )
            for c, x, y in zip(mine, xs, ys):
                if c.fa_count == 0 and y is not None:
                    a.plot([x], [y], "o", mfc="white", color=colors[det])
        lim = next(c for c in summary.curves if isinstance(c, LimitCurve) and (c.arm, c.sensor) == (arm, sensor))
        lx = [p.rate_per_h for p in lim.by_rate if p.limit_median_ms is not None]
        ly = [p.limit_median_ms for p in lim.by_rate if p.limit_median_ms is not None]
        a.plot(lx, ly, "k--", label="statistical limit")
        a.set_xscale("log")
        a.set_yscale("log")
        a.set_xlabel("false alarms per hour (open: 0 seen, plotted at the 95 % bound)")
        a.set_ylabel("median delay [ms]")
        a.set_title("delay versus false alarms (threshold scales)")
        a.legend(fontsize=8)
        # Rows of this group at each detector's 1/h operating point.
        sel: dict[str, float] = {}
        for e in summary.equal_rate:
            if (e.arm, e.sensor, e.target) == (arm, sensor, "1 per hour") and e.point is not None:
                sel[e.detector] = e.point.scale
        # (delay [ms], magnitude [N] or None, point along the link [x length])
        pts: dict[str, list[tuple[float, float | None, float]]] = {det: [] for det in summary.detectors}
        limits: list[tuple[float, float | None, float]] = []
        for r in raw:
            if (r[col["kind"]], r[col["arm"]], r[col["sensor"]]) != ("collision", arm, sensor) or not r[col["onset_s"]]:
                continue
            det = r[col["detector"]]
            if det == summary.detectors[0] and float(r[col["scale"]]) == summary.scales[0] and r[col[ref_col]]:
                limits.append(
                    (float(r[col[ref_col]]) * 1e3, _num(r[col["magnitude_N"]]), float(r[col["point_fraction"]]))
                )
            if det in sel and float(r[col["scale"]]) == sel[det] and r[col["detected"]] == "1":
                pts[det].append(
                    (float(r[col["delay_s"]]) * 1e3, _num(r[col["magnitude_N"]]), float(r[col["point_fraction"]]))
                )
        a = ax[0][1]
        allv = [p[0] for v in pts.values() for p in v] + [lp[0] for lp in limits]
        bins = [0.5 * 1.25**i for i in range(40)] if allv else 10
        for det, v in pts.items():
            if v:
                a.hist(
                    [max(p[0], 0.5) for p in v],
                    bins=bins,
                    histtype="step",
                    color=colors[det],
                    label=f"{det} (n={len(v)})",
                )
        if limits:
            a.hist(
                [max(lp[0], 0.5) for lp in limits], bins=bins, histtype="step", color="k", ls="--", label="limit at 1/h"
            )
        a.set_xscale("log")
        a.set_xlabel("delay [ms] (0 shown at 0.5)")
        a.set_ylabel("runs")
        a.set_title("delay histogram at each detector's 1/h operating point")
        a.legend(fontsize=8)
        for a, idx, label, logx in (
            (ax[1][0], 1, "force magnitude [N]", True),
            (ax[1][1], 2, "point along the link [× length]", False),
        ):
            for det, v in pts.items():
                v = [p for p in v if p[idx] is not None]
                a.scatter([p[idx] for p in v], [max(p[0], 0.5) for p in v], s=10, color=colors[det], label=det)
            lv = [lp for lp in limits if lp[idx] is not None]
            a.scatter(
                [lp[idx] for lp in lv],
                [max(lp[0], 0.5) for lp in lv],
                s=14,
                marker="x",
                color="k",
                label="limit at 1/h",
            )
            a.set_yscale("log")
            if logx:
                a.set_xscale("log")
            a.set_xlabel(label)
            a.set_ylabel("delay [ms]")
            a.set_title(f"delay against {label.split(' [')[0]}")
            a.legend(fontsize=8)
        fig.suptitle(f"cdi sweep: {arm} arm, {sensor} sensors")
        fig.tight_layout()
        name = f"sweep_{arm}_{sensor}.png"
        record_outputs(out_dir, [name])  # before it is written: --force may remove it whatever happens next
        with atomic.open_atomic(os.path.join(out_dir, name), "wb") as f:
            fig.savefig(f, dpi=90, format="png")
        plt.close(fig)
        files.append(name)
    return files


def write_report(out_dir: str, summary: SweepSummary, plots: Sequence[str], command: str, throughput: str) -> None:
    L = []
    L.append("# cdi detection sweep\n")
    L.append(f"Made by `{command}`. {throughput}\n")
    L.append(
        "Definitions: `python/cdi_tools/sweep.py` (docstring) and docs/theory/statistical-limit.md. "
        "The statistical limit is the "
        "median delay of a clairvoyant matched filter that knows the onset, the force's closed-loop effect on "
        "every encoder (link angles; on the flexible arm also the motor angles) and the noise σ² = σ_n² + δ²/12, "
        "at a per-sample false-alarm probability R/(3600·1 kHz) (z = 5.0 at R = 1/h); ideal sensors: the first "
        "sample the force has moved any reading. Thresholds: calibrated per arm × model error × sensor with the "
        "calibration seeds (constant r0, widened band), a planar arm on constant-velocity runs and the reversal "
        "motions, a robot on reachable minimum-jerk moves (calibration.moves); the evaluated motions are ones "
        "they were not calibrated on.\n"
    )
    L.append("## False alarms per hour at each detector's operating points\n")
    L.append(
        "| arm | sensor | target | detector | scale | false alarms | hours | rate [1/h] | 95 % bound [1/h] | "
        "P_d | median [ms] | p95 [ms] | max [ms] | isolation | limit [ms] | median delay/limit |"
    )
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for e in summary.equal_rate:
        p = e.point
        if p is None:
            L.append(
                f"| {e.arm} | {e.sensor} | {e.target} ({fmt(e.target_per_h, '.2g')}) | "
                f"{e.detector} | not reached | | | | | | | | | | | |"
            )
            continue
        st = p.stats
        L.append(
            f"| {e.arm} | {e.sensor} | {e.target} ({fmt(e.target_per_h, '.2g')}) | "
            f"{e.detector} | {p.scale:g} | {p.fa_count} | {p.fa_hours:.2f} | "
            f"{fmt(p.fa_per_h, '.2f')} | "
            f"{fmt(p.fa_upper95_per_h, '.2f')} | {fmt(st.p_detect, '.2f')} | {fmt(st.delay_median_ms)} | "
            f"{fmt(st.delay_p95_ms)} | {fmt(st.delay_max_ms)} | {fmt(st.isolation_accuracy, '.2f')} | "
            f"{fmt(st.limit_median_ms)} | {fmt(st.ratio_median, '.1f')} |"
        )
    L.append(
        "\nA miss counts as an infinite delay: a median or p95 of `miss` means fewer than half (5 %) were "
        "detected within the window.\n"
    )
    if summary.generalization and 1.0 in summary.scales:
        L.append("## Calibrated for 1 false alarm per hour (scale 1): the calibration's motions and unseen ones\n")
        L.append(
            "| arm | sensor | detector | motions | false alarms / hours | rate [1/h] | 95 % bound | P_d | "
            "median [ms] | limit [ms] | median delay/limit |"
        )
        L.append("|---|---|---|---|---|---|---|---|---|---|---|")
        for g in summary.generalization:
            L.append(
                f"| {g.arm} | {g.sensor} | {g.detector} | {g.motions} | {g.fa_count} / "
                f"{g.fa_hours:.2f} h | {fmt(g.fa_per_h, '.2f')} | {fmt(g.fa_upper95_per_h, '.2f')} | "
                f"{fmt(g.stats.p_detect, '.2f')} | {fmt(g.stats.delay_median_ms)} | {fmt(g.stats.limit_median_ms)} | "
                f"{fmt(g.stats.ratio_median, '.1f')} |"
            )
        L.append("")
    L.append("## Each detector across the sweep (at its 1/h operating point)\n")
    L.append(
        "| detector | conditions | median of delay / limit | "
        "worst conditions (arm, motion, sensor, profile, link: ratio) | least armed fraction |"
    )
    L.append("|---|---|---|---|---|")
    for pd in summary.per_detector:
        worst = "; ".join(
            f"{w.arm} {w.motion} {w.sensor} {w.profile} link {w.link}: {fmt(w.ratio_median, '.0f')}"
            for w in pd.worst[:3]
        )
        L.append(
            f"| {pd.detector} | {pd.conditions} | {fmt(pd.median_ratio, '.1f')} | {worst} | "
            f"{fmt(pd.armed_fraction_min, '.4f')} |"
        )
    L.append(
        "\nLeast armed fraction: the smallest share, over the detector's runs, of the samples after the "
        "hold-off on which every edge of its band was finite (it could detect).\n"
    )
    if summary.per_profile:
        L.append("## Each detector on each force profile (at its 1/h operating point)\n")
        L.append(
            "Each cell: P_d · median delay [ms] · median limit at 1/h [ms] · median delay / limit, over the "
            "collision runs of that profile on every motion, model error and link; `push_still` is the push on "
            "a motion that holds still, `push` the one on a moving arm. `*`: no threshold scale reaches 1 false "
            "alarm per hour, the largest is used.\n"
        )
        L.extend(profile_table(summary.per_profile))
        L.append("")
    lc = summary.limit_check
    L.append(
        f"\nLimit check: {lc.checked} condition × detector × scale medians checked at their own false-alarm "
        f"rate on that motion: {len(lc.violations)} below the strict bound (unquantized noise), "
        f"{len(lc.below_approximation)} below the limit (white quantization: an approximation). Not checked: "
        f"{lc.not_checked_high_rate} at more than {lc.max_rate_per_h:g} false alarms per hour.\n"
    )
    if lc.below_approximation:
        L.append(
            "| condition (arm, model error, motion, sensor, profile, link, detector, scale) | median delay [ms] | "
            "limit [ms] | strict bound [ms] |"
        )
        L.append("|---|---|---|---|")
        for v in lc.below_approximation[:20]:
            L.append(
                f"| {' '.join(str(x) for x in v.condition.as_list())} | {v.delay_median_s * 1e3:.1f} | "
                f"{v.limit_median_s * 1e3:.1f} | {v.bound_median_s * 1e3:.1f} |"
            )
        L.append("")
    L.append("## Delay versus false alarms, by threshold scale\n")
    L.append("| arm | sensor | detector | scale | false alarms / hours | P_d | median [ms] | p95 [ms] |")
    L.append("|---|---|---|---|---|---|---|---|")
    for c in summary.curves:
        if isinstance(c, LimitCurve):
            lim = ", ".join(f"{r.rate_per_h:g}/h: {fmt(r.limit_median_ms)}" for r in c.by_rate)
            L.append(f"| {c.arm} | {c.sensor} | **limit** | | {lim} | | | |")
            continue
        L.append(
            f"| {c.arm} | {c.sensor} | {c.detector} | {c.scale:g} | "
            f"{c.fa_count} / {c.fa_hours:.2f} h | {fmt(c.stats.p_detect, '.2f')} | "
            f"{fmt(c.stats.delay_median_ms)} | {fmt(c.stats.delay_p95_ms)} |"
        )
    L.append(
        "\nPer condition (arm, model error, motion, sensor, profile, link) × detector: `conditions.csv`; "
        "every run: `rows.csv`.\n"
    )
    L.append("## Plots\n")
    for name in plots:
        L.append(f"![{name}]({name})\n")
    with atomic.open_atomic(os.path.join(out_dir, "report.md"), "w") as f:
        f.write("\n".join(L) + "\n")


def run(
    out_dir: str,
    sweep_file: str,
    jobs: int | None = None,
    shard: str | None = None,
    merge_only: bool = False,
    progress: Callable[..., None] = print,
    force: bool = False,
) -> SweepSummary | None:
    """cdi-run sweep: runs (unless merge_only) and reports. With `shard`
    only that part runs and nothing is merged. `force`: clear another
    sweep's files from out_dir first (cdi-sweep --force)."""
    os.makedirs(out_dir, exist_ok=True)
    if not merge_only:
        run_cdi_sweep(sweep_file, out_dir, jobs=jobs, shard=shard, force=force)
        if shard and shard.split("/")[1] != "1":
            return None
    return report(out_dir, sweep_file)


OUTPUTS_FILE = "outputs.txt"


def record_outputs(out_dir: str, names: Sequence[str]) -> None:
    """Adds file names to the sweep folder's outputs.txt (one plain name a
    line, written through the atomic writer): the files cdi-run wrote there,
    which `cdi-sweep --force` may remove besides cdi-sweep's own; a file it
    does not list is never removed."""
    path = os.path.join(out_dir, OUTPUTS_FILE)
    listed: list[str] = []
    if os.path.exists(path):
        with open(path) as f:
            listed = [line for line in f.read().splitlines() if line]
    new = [n for n in names if n not in listed]
    if new:
        atomic.write_atomic(path, "".join(f"{n}\n" for n in listed + new), tool="")


def report(out_dir: str, sweep_file: str) -> SweepSummary:
    """cdi-run sweep --merge-only: merges the rows in out_dir and writes the summary, plots and report.md.

    @param out_dir the sweep's folder (cdi-sweep's rows, shards and run-<i>-of-<N>.txt)
    @param sweep_file the sweep's YAML file, named in the report's command line
    @returns the summary (summary.json's content)
    @throws ValueError, OSError for rows or shards that are missing or of another sweep (read_rows)
    """
    record_outputs(out_dir, ["summary.json", "conditions.csv", "report.md"])
    summary = merge(out_dir)
    header, raw = read_rows(out_dir)
    plots = plot(out_dir, summary, header, raw)
    infos = sorted(glob.glob(os.path.join(out_dir, "run-*-of-*.txt")))
    sim = wall = 0.0
    for path in infos:
        with open(path) as f:
            kv = dict(line.split(" ", 1) for line in f.read().splitlines() if " " in line)
        sim += float(kv.get("simulated_s", 0))
        wall += float(kv.get("wall_s", 0))
    throughput = (
        f"Simulated {sim / 3600:.2f} h (runs, calibration and the limit's noise-free twins) in "
        f"{wall:.0f} s of wall time summed over shards ({sim / wall:.0f} simulated s per wall s)."
        if wall
        else ""
    )
    cmd = " ".join(
        [
            "cdi-run",
            "sweep",
            "--sweep",
            os.path.relpath(sweep_file, paths.REPO) if sweep_file else "?",
            "--out",
            out_dir,
        ]
    )
    write_report(out_dir, summary, plots, cmd, throughput)
    return summary
