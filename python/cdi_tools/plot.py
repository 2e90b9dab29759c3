"""cdi-plot LOG [--observer NAME ...] [--truth LOG] [--out PNG] [--layout L] [--key-file K | --insecure] —
one readable figure for any cdi log (live, replayed, imported), of any arm
(any number of joints) at any sample rate. A replay's log holds only the
observers' output: --truth names the log with GROUND_TRUTH (the replay's
input).

Every event is authenticated, as cdi's processes authenticate what they
receive: with --key-file, or by default the run's key beside the log (LOG.key). A log
with no key is refused unless --insecure; events that fail (a forgery, a
replayed datagram, a flipped byte) are refused too, exit 4, unless
--allow-damaged, which plots the rest and names what was left out.

Per observer one row of three panels, so a noisy observer never hides a
quiet one (with more than OVERLAY_MAX_JOINTS joints, or --layout per-joint,
panels 1 and 2 get one row per joint, each on its own scale, and panel 3
spans the observer's rows):
  1. the whole run: r per joint with its band (shaded), the true τ_e where
     the log has GROUND_TRUTH (dashed), the onset (first sample in contact)
     and the detection (latch) as vertical lines;
  2. a zoom around the detection (or the onset, if none latched);
  3. the force: the true |F| where known, and the observer's estimate |F̂|
     at the latch (from COLLISION_EVENT; the least-squares force at the
     isolated link's distal end that explains r).
Times are the log's own (seconds), so a recording at 500 Hz plots as one
at 1 kHz does; the title gives the joint count and the sample rate.
Bands wider than 1e3 N·m (the infinite band of the start-up hold-off) are
not drawn.
"""

import argparse
import math
import os
import sys
from collections.abc import Sequence
from typing import Any

from cdi_tools import atomic, auth, exit_codes, input_files, logs, paths
from cdi_tools.argtypes import Parser
from cdi_tools.exit_codes import ExitCode

JOINT_COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink"]


def observer_names(log: logs.Log) -> list[str]:
    prefix = "OBSERVER_STATUS_"
    return sorted(ch[len(prefix) :] for ch in log if ch.startswith(prefix))


def _finite(v: float) -> float:
    return v if abs(v) < 1e3 else float("nan")


def _norm(v: Sequence[float]) -> float:
    """|v| of a message's 3-vector (a planar arm's z is 0)."""
    return math.hypot(v[0], v[1], v[2])


def sample_rate(status: list) -> float | None:
    """The log's sample rate [Hz] from its status times (the median interval
    of the first 200), or None with fewer than two samples."""
    t = [m.sim_time for m in status[:200]]
    dts = sorted(b - a for a, b in zip(t, t[1:]) if b > a)
    return 1.0 / dts[len(dts) // 2] if dts else None


def _residual_panel(
    ax: Any,
    status: list,
    truth: list,
    joints: list[int],
    lo_t: float,
    hi_t: float,
    onset: float | None,
    latched: Any,
    legend: bool,
) -> None:
    """r_j with its band and the true τ_e,j for each j in `joints` over
    [lo_t, hi_t], the onset and the detection marked."""
    t_det = latched.collision_time if latched else None
    sel = [m for m in status if lo_t <= m.sim_time <= hi_t]
    ts = [m.sim_time for m in sel]
    for j in joints:
        c = JOINT_COLORS[j % len(JOINT_COLORS)]
        ax.plot(ts, [m.residual[j] for m in sel], color=c, lw=1, label=f"r{j + 1}")
        ax.fill_between(
            ts,
            [_finite(m.band_lower[j]) for m in sel],
            [_finite(m.band_upper[j]) for m in sel],
            color=c,
            alpha=0.15,
            lw=0,
            label=f"band {j + 1}",
        )
        tt = [m for m in truth if lo_t <= m.sim_time <= hi_t]
        if tt:
            ax.plot(
                [m.sim_time for m in tt], [m.tau_ext[j] for m in tt], color=c, ls="--", lw=1, label=f"true τ_e{j + 1}"
            )
    if onset is not None and lo_t <= onset <= hi_t:
        ax.axvline(onset, color="k", ls=":", lw=1.2, label="onset")
    if t_det is not None and lo_t <= t_det <= hi_t:
        ax.axvline(t_det, color="tab:red", lw=1.2, label=f"detection (link {latched.collision_link})")
    ax.set_xlim(lo_t, hi_t)
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=7, ncol=2, loc="upper left")


def _force_panel(ax: Any, name: str, truth: list, events: list, center: float | None, zoom_s: float) -> None:
    if center is not None:
        lo_t, hi_t = center - 2 * zoom_s, center + 4 * zoom_s
        tt = [m for m in truth if lo_t <= m.sim_time <= hi_t]
        ax.plot(
            [m.sim_time for m in tt],
            [sum(_norm(f.force_world) for f in m.forces) for m in tt],
            "k-",
            lw=1.2,
            label="true |F|",
        )
        if events:
            e = events[0]
            ax.plot(
                [e.sim_time],
                [_norm(e.force_estimate_world)],
                "o",
                color="tab:red",
                label=f"estimate |F̂| at the latch (link {e.link})",
            )
        ax.set_xlim(lo_t, hi_t)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("force [N]")
    ax.grid(alpha=0.3)
    ax.set_title(f"{name}: force estimate")
    ax.legend(fontsize=7, loc="upper left")


# Up to this many joints share one residual panel; more get a row each.
OVERLAY_MAX_JOINTS = 3


def figure(
    log_path: str,
    observers: list[str] | None = None,
    zoom_s: float = 0.06,
    truth_path: str | None = None,
    layout: str = "auto",
    key_file: str | None = "auto",
    insecure: bool = False,
    allow_damaged: bool = False,
    notes: Sequence[str] = (),
) -> Any:
    """The matplotlib Figure for a log (see the module doc); ground truth from
    `truth_path` if given, else from the log itself. `layout`: "overlay"
    (every joint in one residual panel per observer), "per-joint" (a row per
    joint, each with its own scale), or "auto" (overlay up to
    OVERLAY_MAX_JOINTS joints). Every event is authenticated (read_verified:
    `key_file`, "auto" the run's <log>.key; `insecure` plots a log without
    a key); events that fail are left out and named at the figure's foot,
    with `notes` (a damaged log's).
    @throws Unauthenticated for a log without a key unless `insecure`
    @throws DamagedLog if events failed authentication and not `allow_damaged`"""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if layout not in ("auto", "overlay", "per-joint"):
        raise ValueError(f"layout '{layout}': expected auto, overlay or per-joint")
    log = read_verified(log_path, key_file, insecure)
    truth_log = read_verified(truth_path, key_file, insecure) if truth_path else log
    dropped = [
        f"{p}: {authentication_drops(lg)}"
        for p, lg in ((log_path, log), (truth_path, truth_log))
        if p and lg.refused and (p == log_path or truth_log is not log)
    ]
    # A copy of a datagram already taken (cause "replay": a resent or twice-received datagram, which the
    # logger records as the bus carried it) is left out and said; a forged or unsigned one refuses the log.
    forged = [lg for lg in (log, truth_log) if any(n for c, n in lg.refused.items() if c != "replay")]
    if forged and not allow_damaged:
        raise DamagedLog("; ".join(dropped) + "; --allow-damaged plots the events that authenticate")
    for d in dropped:
        print(f"cdi-plot: {d}", file=sys.stderr)
    notes = list(notes) + dropped
    names = observer_names(log)
    if observers:
        unknown = [o for o in observers if o not in names]
        if unknown:
            raise ValueError(f"{log_path}: no OBSERVER_STATUS_ channel for {unknown}; the log has {names}")
        names = list(observers)
    if not names:
        raise ValueError(
            f"{log_path}: no OBSERVER_STATUS_<name> channel: expected a log with observers "
            "(live, replayed with cdi-observer, or imported and replayed)"
        )
    truth = logs.messages(truth_log, "GROUND_TRUTH")
    onset = next((m.sim_time for m in truth if m.in_contact), None)
    statuses = {name: logs.messages(log, f"OBSERVER_STATUS_{name}") for name in names}
    joints = max((s[0].num_joints for s in statuses.values() if s), default=0)
    per_joint = layout == "per-joint" or (layout == "auto" and joints > OVERLAY_MAX_JOINTS)
    rows_per_observer = joints if per_joint and joints > 0 else 1
    row_height = 1.8 if per_joint else 3.6
    fig = plt.figure(figsize=(15, row_height * rows_per_observer * len(names)))
    grid = fig.add_gridspec(rows_per_observer * len(names), 3, width_ratios=[2.2, 1.4, 1.2])
    rate = None
    for row, name in enumerate(names):
        status = statuses[name]
        events = logs.messages(log, f"COLLISION_EVENT_{name}")
        latched = next((m for m in status if m.collision), None)
        t_det = latched.collision_time if latched else None
        center = t_det if t_det is not None else onset
        t = [m.sim_time for m in status]
        n = status[0].num_joints if status else 0
        rate = rate or sample_rate(status)
        groups = [[j] for j in range(n)] if per_joint else [list(range(n))]
        first = row * rows_per_observer
        for g, group in enumerate(groups):
            for col in (0, 1):
                ax = fig.add_subplot(grid[first + g, col])
                if col == 1 and center is not None:
                    lo_t, hi_t = center - zoom_s, center + zoom_s
                else:
                    lo_t, hi_t = (t[0], t[-1]) if t else (0.0, 1.0)
                _residual_panel(ax, status, truth, group, lo_t, hi_t, onset, latched, legend=col == 0)
                if per_joint:
                    ax.set_ylabel(f"r{group[0] + 1} [N·m]")
                    if g == len(groups) - 1:
                        ax.set_xlabel("t [s]")
                else:
                    ax.set_xlabel("t [s]")
                    ax.set_ylabel("residual r [N·m]")
                if g == 0:
                    ax.set_title(
                        f"{name}: residual and band"
                        if col == 0
                        else f"{name}: zoom at {'detection' if t_det is not None else 'onset'}"
                    )
        _force_panel(fig.add_subplot(grid[first : first + max(1, len(groups)), 2]), name, truth, events, center, zoom_s)
    fig.suptitle(
        os.path.basename(log_path)
        + (f" — onset {onset:.3f} s" if onset is not None else " — no ground truth")
        + (f" — {joints} joints, {rate:.4g} Hz" if rate else "")
    )
    if notes:
        fig.text(
            0.5,
            0.005,
            "damaged log, whole events only: " + "; ".join(notes),
            ha="center",
            va="bottom",
            fontsize=7,
            color="tab:red",
            wrap=True,
        )
    if per_joint:  # keep the title clear of the first row's titles
        fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.45 / fig.get_figheight()))
    else:
        fig.tight_layout()
    return fig


class DamagedLog(ValueError):
    """A log to plot is not whole (logs.structure_problem), or events failed authentication."""


class Unauthenticated(ValueError):
    """A log to plot has no key to authenticate it, and --insecure was not given."""


def read_verified(path: str, key_file: str | None = "auto", insecure: bool = False) -> logs.Log:
    """The log at `path`, every event authenticated with `key_file` or, for
    "auto", the run's key beside it (<log>.key); what fails is left out and
    counted (Log.refused).
    @throws Unauthenticated when there is no key and not `insecure`; with
        `insecure` and no key the log is read unauthenticated, and stderr says so"""
    key = logs.run_key_file(path) if key_file == "auto" else key_file
    if key is None:
        if not insecure:
            raise Unauthenticated(
                f"{path}: no key to authenticate it ({auth.run_key_path(path)} does not exist): expected "
                "--key-file FILE, the key it was signed with, or --insecure to plot it unauthenticated"
            )
        print(
            f"cdi-plot: WARNING: {path} is not authenticated (--insecure): anyone could have written it",
            file=sys.stderr,
        )
    return logs.read(path, key_file=key)


def authentication_drops(log: logs.Log) -> str:
    """What logs.read left out of a log for failing authentication, by cause."""
    causes = ", ".join(f"{n} {cause}" for cause, n in log.refused.items())
    return f"{sum(log.refused.values())} events failed authentication and are left out ({causes})"


def write(
    log_path: str,
    out: str | None = None,
    observers: list[str] | None = None,
    truth_path: str | None = None,
    layout: str = "auto",
    allow_damaged: bool = False,
    key_file: str | None = "auto",
    insecure: bool = False,
) -> str:
    """Writes the PNG (default: the log's name with .png) through the one
    atomic writer; returns its path.
    @param allow_damaged plot the whole events of a truncated or corrupt log
        (the title says where it stops) instead of refusing it
    @param key_file, insecure how the logs are authenticated (read_verified)
    @throws DamagedLog if a log is not whole, or events failed authentication, and not allow_damaged
    @throws Unauthenticated for a log without a key unless insecure
    @throws ValueError if the output is one of the logs or their keys, or a log is not a regular file"""
    import matplotlib.pyplot as plt

    out = out or os.path.splitext(log_path)[0] + ".png"
    damage = []
    inputs = [log_path] + ([truth_path] if truth_path else [])
    try:  # the logs, their keys and a given key: writing the figure over one would destroy it
        atomic.refuse_same_files(
            out, inputs + [auth.run_key_path(p) for p in inputs] + [key_file if key_file != "auto" else None]
        )
    except atomic.OutputError as e:
        raise ValueError(f"--out {e.strerror}") from None
    for path in inputs:
        # A device or a pipe has no end to read to, even with --allow-damaged.
        input_files.require_regular_file(path, logs.LOG_WHAT)
        problem = logs.structure_problem(path)
        if problem:
            damage.append(f"{path}: {problem}")
    if damage and not allow_damaged:
        raise DamagedLog("; ".join(damage) + "; --allow-damaged plots the whole events")
    fig = figure(
        log_path,
        observers,
        truth_path=truth_path,
        layout=layout,
        key_file=key_file,
        insecure=insecure,
        allow_damaged=allow_damaged,
        notes=damage,
    )
    with atomic.open_atomic(out, "wb", tool="cdi-plot") as f:
        fig.savefig(f, dpi=80, format="png")
    plt.close(fig)
    return out


def parser() -> Parser:
    """cdi-plot's command line."""
    ap = Parser(
        prog="cdi-plot",
        description=__doc__,
        epilog=exit_codes.HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("log")
    ap.add_argument("--observer", action="append", help="only this observer (repeat); default: every one")
    ap.add_argument("--out", help="PNG to write (default: LOG with .png)")
    ap.add_argument("--truth", help="log to take GROUND_TRUTH from (default: LOG itself)")
    ap.add_argument(
        "--layout",
        choices=("auto", "overlay", "per-joint"),
        default="auto",
        help="residual panels: every joint in one (overlay), a row per joint (per-joint), "
        f"or auto: overlay up to {OVERLAY_MAX_JOINTS} joints",
    )
    ap.add_argument(
        "--allow-damaged",
        action="store_true",
        help="plot the whole events of a truncated or corrupt log (default: refuse it, exit 4)",
    )
    ap.add_argument(
        "--key-file",
        default="auto",
        help="the key the logs are signed with (a replay's or an import's key; default: the run's key "
        "beside each log, LOG.key)",
    )
    ap.add_argument(
        "--insecure",
        action="store_true",
        help="plot a log that has no key, unauthenticated (loud on stderr); default: refuse it",
    )
    ap.add_argument("--version", action="version", version=f"cdi-plot {paths.version()}")
    return ap


def main(argv: list[str] | None = None) -> int:
    """cdi-plot's command line; SIGINT and SIGTERM exit 130 with nothing written."""
    return exit_codes.run_interruptible("cdi-plot", lambda: _main(argv))


def _main(argv: list[str] | None) -> int:
    args = parser().parse_args(argv)
    try:
        written = write(
            args.log,
            args.out,
            args.observer,
            args.truth,
            args.layout,
            args.allow_damaged,
            key_file=args.key_file,
            insecure=args.insecure,
        )
        print(f"cdi-plot: wrote {written}")
    except DamagedLog as e:
        print(f"cdi-plot: {e}; nothing written", file=sys.stderr)
        return ExitCode.DAMAGED_LOG
    except (ValueError, OSError, auth.KeyFileError) as e:
        # An output error's text names the path and the step ("[Errno 28]" alone would not).
        print(f"cdi-plot: {e.strerror if isinstance(e, atomic.OutputError) else e}", file=sys.stderr)
        return ExitCode.ERROR
    return ExitCode.OK


if __name__ == "__main__":
    sys.exit(main())
