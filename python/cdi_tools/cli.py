# The docstring is cdi-run --help's description, laid out by its indentation, which ruff format would remove.
# fmt: off
"""cdi-run — launches cdi's processes over LCM and runs a job.

  cdi-run paper --out DIR
      the paper benchmark: {rigid, flexible} x {case A, case B} x {ideal,
      realistic sensors}, every observer side by side, separate processes over
      LCM, then the obstacle scenario with the four reaction strategies;
      writes results.json, report.md, PNG plots and the logs into DIR.
      Exit code 0 only if every run completed.

  cdi-run sweep --out DIR [--sweep FILE] [--jobs N] [--shard i/N] [--merge-only]
      the detection benchmark at scale: runs cdi-sweep (in process, all
      cores; default config/sweeps/quick.yaml) and writes rows.csv,
      summary.json, conditions.csv, report.md and plots. --shard runs one
      part only; --merge-only merges the parts in DIR into the same summary.
      --slurm [--shards N] [--cpus-per-task C] [--partition P] [--time T]
      submits it as a Slurm array job (one shard per task), follows it,
      resubmits failed shards once and merges (docs/guides/cluster.md).

  cdi-run closed-loop --out DIR [--arm A] [--scenario S] [--sensor P] [--hosts N] [--traffic T] [--faults PLAN]
      plant + tracking controller in lockstep, recorded by lcm-logger;
      prints a summary (tracking error, message counts, real-time factor).

  cdi-run faults --out DIR [--plan PLAN ...] [--mode lockstep|realtime] [--hosts N]
      the paper's closed loop (plant, observer, reaction with the reflex)
      under each fault plan (config/faults/), beside the run without faults:
      completion, exit codes, FAULT causes, safe state, every counter, and
      whether each stepped stream equals the lossless one; report.md.
      Exit code 6 if under a plan with network faults only a process did
      not exit 0 or (lockstep) a stepped stream differs from the lossless run.

  cdi-run bench-distributed --out DIR [--repeats R]
      the distributed system's benchmark: datagrams per socket before and
      after traffic by need, lockstep loop rate per placement, real-time
      command latency with and without the real-time options.

  --hosts N puts plant, observer, reaction and the loggers in N network
  namespaces on a bridged LAN (4: one each), LCM with ttl=1.
"""
# fmt: on
import argparse
import json
import os
import subprocess
import sys
from typing import NoReturn

from cdi_tools import bench_distributed, closed_loop, exit_codes, faults, launcher, paper, paths, report, slurm, sweep
from cdi_tools.argtypes import Parser, integer_in, number_in
from cdi_tools.exit_codes import ExitCode
from cdi_tools.sweep_summary import SweepSummary


def paths_config(p: str) -> str:
    """A config path given on the command line, as the user means it: an
    absolute path as is, a relative one against the working directory. The
    options' defaults name the repository's files (DEFAULT_CONFIG)."""
    path = os.path.abspath(p)
    if not os.path.isfile(path):
        raise ValueError(
            f"{p}: no such file ({path}): expected a config file (a relative path is the working directory's)"
        )
    return path


# The files the options name by default, in the repository (the working
# directory plays no part in them).
DEFAULT_CONFIG = {
    "sweep": paths.config("config/sweeps/quick.yaml"),
    "arm": paths.config("config/arms/rigid_2link.yaml"),
    "scenario": paths.config("config/scenarios/paper_case_a.yaml"),
    "sensor": paths.config("config/sensors/ideal.yaml"),
}


def print_sweep(summary: SweepSummary, out: str) -> None:
    print(
        f"\n{'arm':9} {'sensor':10} {'detector':22} {'scale':>5} {'FA/h':>7} {'(count/h)':>11} {'P_d':>5} "
        f"{'median[ms]':>10} {'limit[ms]':>9} {'ratio':>6}"
    )
    for e in summary.operating_points():
        p = e.point
        if p is None:
            print(f"{e.arm:9} {e.sensor:10} {e.detector:22} {'no scale reaches 1 false alarm per hour':>40}")
            continue
        print(
            f"{e.arm:9} {e.sensor:10} {e.detector:22} {p.scale:5g} {sweep.fmt(p.fa_per_h, '.2f'):>7} "
            f"{p.fa_count:>4}/{p.fa_hours:.2f}h {sweep.fmt(p.stats.p_detect, '.2f'):>5} "
            f"{sweep.fmt(p.stats.delay_median_ms):>10} {sweep.fmt(p.stats.limit_median_ms):>9} "
            f"{sweep.fmt(p.stats.ratio_median, '.1f'):>6}"
        )
    lc = summary.limit_check
    print(
        f"\nlimit check: {lc.checked} medians checked at their own false-alarm rate; "
        f"{len(lc.violations)} below the strict bound, {len(lc.below_approximation)} below the "
        f"white-quantization limit (an approximation: report.md lists them)"
    )
    print(f"wrote {out}/report.md, summary.json, conditions.csv, rows.csv and plots")


LCM_URL_HELP = (
    "the LCM URL of the run's bus (held by the run while it lasts; another run on it is refused); "
    "default: the first block of ports from the default URL's on that no other run holds"
)


def parser() -> Parser:
    """cdi-run's command line (test_options.py reads its numeric options)."""
    ap = Parser(
        prog="cdi-run",
        description=__doc__,
        epilog=exit_codes.HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--version", action="version", version=f"cdi-run {paths.version()}")
    sub = ap.add_subparsers(dest="job", required=True, parser_class=Parser)
    pp = sub.add_parser("paper", help="the paper benchmark (the main job)")
    pp.add_argument("--out", required=True)
    pp.add_argument("--lcm-url", default=None, help=LCM_URL_HELP)
    sw = sub.add_parser("sweep", help="the detection benchmark at scale (in process)")
    sw.add_argument("--out", required=True)
    sw.add_argument(
        "--sweep", default=DEFAULT_CONFIG["sweep"], help="sweep file (default: the repository's quick sweep)"
    )
    sw.add_argument("--jobs", type=integer_in(1, 1024), default=None)
    sw.add_argument("--shard", default=None, help="i/N: run part i of N only (merge later)")
    sw.add_argument("--merge-only", action="store_true")
    sw.add_argument("--force", action="store_true", help="clear another sweep's files from --out first")
    slurm.add_arguments(sw)
    cl = sub.add_parser("closed-loop", help="plant + tracking controller over LCM")
    cl.add_argument("--out", required=True)
    cl.add_argument("--arm", default=DEFAULT_CONFIG["arm"], help="arm or robot file, or 'both' (the two planar arms)")
    cl.add_argument("--scenario", default=DEFAULT_CONFIG["scenario"])
    cl.add_argument("--sensor", default=DEFAULT_CONFIG["sensor"])
    cl.add_argument("--lcm-url", default=None, help=LCM_URL_HELP)
    cl.add_argument("--prefix", default="")
    cl.add_argument("--mode", default="lockstep", choices=["lockstep", "realtime"])
    cl.add_argument("--hosts", type=integer_in(1, 4), default=1)
    cl.add_argument("--traffic", default="by-need", choices=["by-need", "shared"])
    cl.add_argument("--faults", default=None, help="fault plan YAML (config/faults/)")
    cl.add_argument(
        "--key-file",
        default=None,
        help="an operator-installed bus key (mode 0600; default: a fresh key per run, <log>.key)",
    )
    cl.add_argument(
        "--insecure",
        action="store_true",
        help="an unsigned bus, for third-party LCM tools (docs/guides/security.md): loud, and reported",
    )
    fa = sub.add_parser("faults", help="the closed loop under fault plans, beside the lossless run")
    fa.add_argument("--out", required=True)
    fa.add_argument(
        "--plan",
        action="append",
        default=None,
        help="fault plan YAML (repeatable; default config/faults/lossy_network.yaml)",
    )
    fa.add_argument("--mode", default="lockstep", choices=["lockstep", "realtime"])
    fa.add_argument("--hosts", type=integer_in(1, 4), default=1)
    fa.add_argument("--duration", type=number_in(0.1, 3600.0, "s"), default=7.0)
    bd = sub.add_parser("bench-distributed", help="traffic, loop rate and real-time latency benchmark")
    bd.add_argument("--out", required=True)
    bd.add_argument("--repeats", type=integer_in(1, 1000), default=3)
    bd.add_argument("--only", action="append", choices=["traffic", "loop", "realtime", "auth"], default=None)
    return ap


def main() -> int:
    args = parser().parse_args()
    launcher.install_interrupt_handler()
    if args.job == "paper":
        try:
            rows, obstacle, reference = paper.run(args.out, url=args.lcm_url, progress=lambda m: print(m, flush=True))
        except launcher.Interrupted:
            raise
        except (launcher.ProcessFailed, OSError) as e:
            print(f"cdi-run: FAILED: {e}", file=sys.stderr)
            return 1
        report.write(args.out, rows, obstacle, reference)
        print(
            f"\n{'sensor':10} {'arm':9} {'case':4} {'observer':22} {'detected':8} {'delay[ms]':>9} "
            f"{'link':>4} {'true':>4} {'paper[s]':>8}"
        )
        for r in rows:
            print(
                f"{r.sensor:10} {r.arm:9} {r.case:4} {r.observer:22} "
                f"{'yes' if r.detected else 'no':8} {report.fmt(r.delay_ms):>9} "
                f"{report.fmt(r.isolated_link, 'd'):>4} {r.true_link:>4} "
                f"{report.fmt(r.paper_detect_time_s, '.3f'):>8}"
            )
        print(f"\n{'strategy':14} {'peak [N]':>9} {'contact [s]':>11} {'impulse [N s]':>13}")
        for o in obstacle:
            what = o.strategy if o.strategy is not None else f"reflex/{o.detector} (realistic)"
            print(f"{what:14} {o.peak_force_N:9.1f} {o.contact_duration_s:11.3f} {o.impulse_Ns:13.2f}")
        every: list[paper.ObserverRow | paper.ObstacleRow] = [*rows, *obstacle]
        incomplete = sorted({r.log for r in every if not r.log_complete})
        print(
            f"\nlogs: {'all complete' if not incomplete else 'INCOMPLETE: ' + ', '.join(incomplete)}; "
            f"UDP receive-buffer drops: {report.udp_drop_summary(every)}"
        )
        print(f"wrote {args.out}/results.json, report.md, plots and logs")
        return 0
    if args.job == "sweep" and args.slurm:
        try:
            merged = slurm.run_from_args(args, paths_config(args.sweep))
        except (slurm.SlurmError, subprocess.CalledProcessError, ValueError, OSError) as e:
            print(f"cdi-run: FAILED: {e}", file=sys.stderr)
            return 1
        print_sweep(merged, args.out)
        return 0
    if args.job == "sweep":
        try:
            summary = sweep.run(
                args.out,
                paths_config(args.sweep),
                jobs=args.jobs,
                shard=args.shard,
                merge_only=args.merge_only,
                force=args.force,
            )
        except (subprocess.CalledProcessError, ValueError, OSError) as e:
            print(f"cdi-run: FAILED: {e}", file=sys.stderr)
            return 1
        if summary is None:
            print(f"cdi-run: shard {args.shard} done; merge with: cdi-run sweep --out {args.out} --merge-only")
            return 0
        print_sweep(summary, args.out)
        return 0
    if args.job == "closed-loop":
        for arm in (
            [paths_config(args.arm)]
            if args.arm != "both"
            else [paths.config("config/arms/rigid_2link.yaml"), paths.config("config/arms/flexible_2link.yaml")]
        ):
            name = os.path.splitext(os.path.basename(arm))[0]
            bus = args.lcm_url or "a block of ports of its own"
            print(f"cdi-run: {name}: plant + reaction over LCM ({bus}), {args.mode} ...", flush=True)
            try:
                log, wall = closed_loop.run(
                    args.out,
                    arm,
                    paths_config(args.scenario),
                    sensor=paths_config(args.sensor),
                    prefix=args.prefix,
                    url=args.lcm_url,
                    mode=args.mode,
                    log_name=f"closed_loop_{name}.lcm",
                    hosts=args.hosts,
                    traffic=args.traffic,
                    faults=paths_config(args.faults) if args.faults else None,
                    insecure=args.insecure,
                    key_file=args.key_file,
                )
            except launcher.Interrupted:
                raise
            except launcher.ProcessFailed as e:
                print(f"cdi-run: FAILED: {e}", file=sys.stderr)
                return 1
            s = closed_loop.summarize(log)
            print(
                f"  simulated {s.sim_time_s:.3f} s in {wall:.2f} s wall "
                f"(real-time factor {s.sim_time_s / wall:.1f}x, {args.mode}, 1 kHz)"
            )
            print(f"  messages: {s.states} ARM_STATE, {s.commands} ARM_COMMAND, {s.ground_truth} GROUND_TRUTH")
            if s.max_tracking_error_rad is None:
                print("  max tracking error: no reference in the log (no REACTION_STATUS)")
            else:
                print(
                    "  max tracking error against the controller's reference [rad]: "
                    + ", ".join(f"{e:.2e}" for e in s.max_tracking_error_rad)
                )
            print(
                f"  max |tau_e| [N m]: {s.max_tau_ext_Nm:.3f}; plant rejected "
                f"(decode, size, nonfinite, sequence): {s.plant_rejected}; late commands "
                f"{s.late_commands}, missed deadlines {s.missed_deadlines}"
            )
            assert closed_loop.last_auth is not None  # closed_loop.run sets it
            print("  bus: " + closed_loop.describe_auth(closed_loop.last_auth))
            print(f"  bus url: {closed_loop.last_url}")
            print(f"  log: {log}")
        return 0
    if args.job == "faults":
        try:
            ok = faults.job(
                args.out,
                [paths_config(p) for p in args.plan]
                if args.plan
                else [paths.config("config/faults/lossy_network.yaml")],
                mode=args.mode,
                hosts=args.hosts,
                duration=args.duration,
            )
        except (launcher.ProcessFailed, OSError) as e:
            print(f"cdi-run: FAILED: {e}", file=sys.stderr)
            return 1
        if not ok:
            print(
                f"cdi-run: a run under a network fault plan did not complete with exit 0 or differs from the "
                f"lossless run: see {os.path.join(args.out, 'report.md')}",
                file=sys.stderr,
            )
            return ExitCode.CHECK_FAILED
        return ExitCode.OK
    if args.job == "bench-distributed":
        bench_distributed.main(args.out, repeats=args.repeats, parts=args.only or ("traffic", "loop", "realtime"))
    return 0


def entry() -> NoReturn:
    """The cdi-run console script. No traceback reaches a user: an expected
    error (a process that failed, a file that cannot be read or written, a
    value out of range) becomes one line and an exit code (exit_codes.py)."""
    try:
        sys.exit(main())
    except (KeyboardInterrupt, launcher.Interrupted):  # the launcher has stopped every process
        print("cdi-run: interrupted; every process it started is stopped", file=sys.stderr)
        sys.exit(ExitCode.INTERRUPTED)
    except launcher.ProcessFailed as e:
        print(f"cdi-run: FAILED: {e}", file=sys.stderr)
        sys.exit(ExitCode.ERROR)
    except subprocess.CalledProcessError as e:
        print(f"cdi-run: FAILED: {' '.join(map(str, e.cmd))} exited {e.returncode}", file=sys.stderr)
        sys.exit(ExitCode.ERROR)
    except OSError as e:  # OutputError too: it names the path
        where = f"{e.filename}: " if getattr(e, "filename", None) else ""
        print(f"cdi-run: {where}{e.strerror or e}", file=sys.stderr)
        sys.exit(ExitCode.ERROR)
    except (ValueError, KeyError, json.JSONDecodeError) as e:
        print(f"cdi-run: {e}", file=sys.stderr)
        sys.exit(ExitCode.ERROR)


if __name__ == "__main__":
    entry()
