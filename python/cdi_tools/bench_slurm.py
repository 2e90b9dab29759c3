"""Throughput past one machine, measured on a single-node Slurm cluster
(slurm_cluster.LocalCluster): a sweep in process, then through
`cdi-run sweep --slurm` with 1, 2 and 4 shards; prints, per setting, the
wall time from start to merged report, what every shard spent on
calibration and on its runs (cdi-sweep's run-<i>-of-<N>.txt), the merge,
and the scheduling overhead left over, and checks that every summary.json
equals the in-process one. The cost model these figures fill in is in
docs/guides/cluster.md.

    scripts/in-netns.sh .venv/bin/python -m cdi_tools.bench_slurm --out DIR [--sweep FILE] [--cpus C]
"""

import argparse
import filecmp
import glob
import math
import os
import re
import shutil
import subprocess
import sys
import time

from cdi_tools import exit_codes, paths, slurm_cluster
from cdi_tools.argtypes import Parser, integer_in

CDI_RUN = [sys.executable, os.path.join(paths.REPO, "apps", "cdi-run", "cdi-run")]


def shard_records(out: str) -> list[dict[str, float]]:
    """run-<i>-of-<N>.txt of every shard: wall, calibration wall, simulated seconds."""
    recs = []
    for path in sorted(glob.glob(os.path.join(out, "run-*-of-*.txt"))):
        with open(path) as f:
            kv = dict(line.split(" ", 1) for line in f.read().splitlines() if " " in line)
        recs.append(
            {
                k: float(kv.get(k, "nan"))
                for k in ("wall_s", "calibration_wall_s", "simulated_s", "calibration_simulated_s", "jobs")
            }
        )
    return recs


def measure(label: str, argv: list[str], out: str, env: dict[str, str]) -> dict:
    t0 = time.monotonic()
    r = subprocess.run(argv, env=env, capture_output=True, text=True)
    total = time.monotonic() - t0
    if r.returncode != 0:
        raise RuntimeError(f"{label}: {' '.join(argv)} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    recs = shard_records(out)
    m = re.search(r"merged \d+ shards in ([0-9.]+) s", r.stdout)
    shard_wall = sum(x["wall_s"] for x in recs)
    merge = float(m.group(1)) if m else total - shard_wall  # in process: everything after cdi-sweep
    return {"label": label, "total_s": total, "merge_s": merge, "shards": len(recs), "recs": recs, "out": out}


def merge_cost(src: str, rows: int, out: str) -> tuple[int, float]:
    """Merge (summary.json, conditions.csv) of `src`'s rows replicated to about
    `rows` rows, each copy under new item numbers: (rows, seconds)."""
    from cdi_tools import sweep

    header, raw = sweep.read_rows(src)
    items = max(int(r[0]) for r in raw) + 1
    copies = max(1, rows // len(raw))
    big = [[str(int(r[0]) + c * items)] + r[1:] for c in range(copies) for r in raw]
    os.makedirs(out, exist_ok=True)
    sweep.write_rows(os.path.join(out, "rows.csv"), header, big)
    t0 = time.monotonic()
    sweep.merge(out)
    return len(big), time.monotonic() - t0


def parser() -> Parser:
    """bench_slurm's command line."""
    ap = Parser(
        prog="python -m cdi_tools.bench_slurm",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--out", required=True)
    ap.add_argument("--sweep", default=os.path.join(paths.REPO, "config", "sweeps", "tiny.yaml"))
    ap.add_argument(
        "--cpus", type=integer_in(1, 1024), default=os.cpu_count() or 1, help="CPUs of the node (default: all)"
    )
    ap.add_argument("--shards", type=integer_in(1, 1000), nargs="+", default=[1, 2, 4])
    ap.add_argument(
        "--merge-rows",
        type=integer_in(1, 100_000_000),
        nargs="*",
        default=[10000, 100000],
        help="also time the merge of the in-process rows replicated to these many rows",
    )
    return ap


def main() -> int:
    args = parser().parse_args()
    if os.geteuid() != 0:
        print("bench_slurm: needs root (slurmd, a network namespace)", file=sys.stderr)
        return 1
    out = os.path.abspath(args.out)
    if os.path.exists(out):
        shutil.rmtree(out)
    os.makedirs(out)
    sweep = os.path.abspath(args.sweep)
    cmd = " ".join(["scripts/in-netns.sh", ".venv/bin/python", "-m", "cdi_tools.bench_slurm"] + sys.argv[1:])
    results = []
    d = os.path.join(out, "inprocess")
    results.append(
        measure(
            f"in process, --jobs {args.cpus}",
            CDI_RUN + ["sweep", "--sweep", sweep, "--out", d, "--jobs", str(args.cpus)],
            d,
            dict(os.environ),
        )
    )
    with slurm_cluster.LocalCluster(cpus=args.cpus) as c:
        for n in args.shards:
            cpt = max(1, args.cpus // n)
            d = os.path.join(out, f"slurm-{n}")
            results.append(
                measure(
                    f"--slurm --shards {n} --cpus-per-task {cpt}",
                    c.wrap(
                        CDI_RUN
                        + [
                            "sweep",
                            "--sweep",
                            sweep,
                            "--out",
                            d,
                            "--slurm",
                            "--shards",
                            str(n),
                            "--cpus-per-task",
                            str(cpt),
                            "--poll",
                            "0.5",
                        ]
                    ),
                    d,
                    c.env(),
                )
            )
    ref = os.path.join(results[0]["out"], "summary.json")
    print(f"# {cmd}")
    print(
        f"# sweep {os.path.relpath(sweep, paths.REPO)}, node of {args.cpus} CPUs, load average "
        f"{os.getloadavg()[0]:.1f} at the end"
    )
    print(
        f"{'setting':42} {'total[s]':>8} {'shards':>6} {'Σshard[s]':>9} {'Σcal[s]':>8} {'Σruns[s]':>8} "
        f"{'merge[s]':>8} {'sched[s]':>8} {'sim s/wall s':>12} {'summary':>8}"
    )
    for r in results:
        recs = r["recs"]
        shard_wall = sum(x["wall_s"] for x in recs)
        cal = sum(x["calibration_wall_s"] for x in recs)
        sim = sum(x["simulated_s"] for x in recs)
        parallel = min(len(recs), max(1, args.cpus // int(recs[0]["jobs"]))) if recs else 1
        waves = math.ceil(len(recs) / parallel)
        critical = waves * shard_wall / len(recs)  # shards are balanced (items i mod N)
        sched = r["total_s"] - r["merge_s"] - critical
        same = filecmp.cmp(ref, os.path.join(r["out"], "summary.json"), shallow=False)
        print(
            f"{r['label']:42} {r['total_s']:8.1f} {len(recs):6d} {shard_wall:9.1f} {cal:8.1f} "
            f"{shard_wall - cal:8.1f} {r['merge_s']:8.1f} {sched:8.1f} {sim / r['total_s']:12.1f} "
            f"{'equal' if same else 'DIFFERS':>8}"
        )
    print(
        "Σshard: cdi-sweep wall summed over shards; Σcal: its calibration part (each shard calibrates for "
        "itself); merge: merge, plots and report; sched: total − merge − the shards' critical path "
        "(submission, queue, start-up, polling)"
    )
    for n in args.merge_rows:
        got, secs = merge_cost(results[0]["out"], n, os.path.join(out, f"merge-{n}"))
        print(
            f"merge of {got} rows (summary.json, conditions.csv; no plots): {secs:.1f} s "
            f"({secs / got * 1e6:.0f} µs per row)"
        )
    return 0 if all(filecmp.cmp(ref, os.path.join(r["out"], "summary.json"), shallow=False) for r in results) else 2


if __name__ == "__main__":
    sys.exit(exit_codes.run_interruptible("cdi_tools.bench_slurm", main))
