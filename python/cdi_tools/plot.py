"""cdi-plot LOG [--observer NAME ...] [--truth LOG] [--out PNG] — one
readable figure for any cdi log (live, replayed, imported). A replay's log
holds only the observers' output: --truth names the log with GROUND_TRUTH
(the replay's input).

Per observer one row of three panels, so a noisy observer never hides a
quiet one:
  1. the whole run: r per joint with its band (shaded), the true τ_e where
     the log has GROUND_TRUTH (dashed), the onset (first sample in contact)
     and the detection (latch) as vertical lines;
  2. a zoom around the detection (or the onset, if none latched);
  3. the force: the true |F| where known, and the observer's estimate |F̂|
     at the latch (from COLLISION_EVENT; the least-squares force at the
     isolated link's distal end that explains r).
Bands wider than 1e3 N·m (the infinite band of the start-up hold-off) are
not drawn.
"""
import argparse
import math
import os
import sys

from . import logs, paths

JOINT_COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]


def observer_names(log):
    prefix = "OBSERVER_STATUS_"
    return sorted(ch[len(prefix):] for ch in log if ch.startswith(prefix))


def _finite(v):
    return v if abs(v) < 1e3 else float("nan")


def figure(log_path, observers=None, zoom_s=0.06, truth_path=None):
    """The matplotlib Figure for a log (see the module doc); ground truth from
    `truth_path` if given, else from the log itself."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    log = logs.read(log_path)
    names = observer_names(log)
    if observers:
        unknown = [o for o in observers if o not in names]
        if unknown:
            raise ValueError(f"{log_path}: no OBSERVER_STATUS_ channel for {unknown}; the log has {names}")
        names = list(observers)
    if not names:
        raise ValueError(f"{log_path}: no OBSERVER_STATUS_<name> channel: expected a log with observers "
                         "(live, replayed with cdi-observer, or imported and replayed)")
    truth = logs.messages(logs.read(truth_path) if truth_path else log, "GROUND_TRUTH")
    onset = next((m.sim_time for m in truth if m.in_contact), None)
    fig, axes = plt.subplots(len(names), 3, figsize=(15, 3.6 * len(names)), squeeze=False,
                             gridspec_kw={"width_ratios": [2.2, 1.4, 1.2]})
    for row, name in enumerate(names):
        status = logs.messages(log, f"OBSERVER_STATUS_{name}")
        events = logs.messages(log, f"COLLISION_EVENT_{name}")
        latched = next((m for m in status if m.collision), None)
        t_det = latched.collision_time if latched else None
        center = t_det if t_det is not None else onset
        t = [m.sim_time for m in status]
        n = status[0].num_joints if status else 0
        for col in (0, 1):
            ax = axes[row][col]
            if col == 1 and center is not None:
                lo_t, hi_t = center - zoom_s, center + zoom_s
            else:
                lo_t, hi_t = (t[0], t[-1]) if t else (0.0, 1.0)
            sel = [m for m in status if lo_t <= m.sim_time <= hi_t]
            ts = [m.sim_time for m in sel]
            for j in range(n):
                c = JOINT_COLORS[j % len(JOINT_COLORS)]
                ax.plot(ts, [m.residual[j] for m in sel], color=c, lw=1, label=f"r{j + 1}")
                ax.fill_between(ts, [_finite(m.band_lower[j]) for m in sel], [_finite(m.band_upper[j]) for m in sel],
                                color=c, alpha=0.15, lw=0, label=f"band {j + 1}")
                tt = [m for m in truth if lo_t <= m.sim_time <= hi_t]
                if tt:
                    ax.plot([m.sim_time for m in tt], [m.tau_ext[j] for m in tt], color=c, ls="--", lw=1,
                            label=f"true τ_e{j + 1}")
            if onset is not None and lo_t <= onset <= hi_t:
                ax.axvline(onset, color="k", ls=":", lw=1.2, label="onset")
            if t_det is not None and lo_t <= t_det <= hi_t:
                ax.axvline(t_det, color="tab:red", lw=1.2, label=f"detection (link {latched.collision_link})")
            ax.set_xlim(lo_t, hi_t)
            ax.set_xlabel("t [s]")
            ax.set_ylabel("residual r [N·m]")
            ax.grid(alpha=0.3)
            ax.set_title(f"{name}: residual and band" if col == 0 else
                         f"{name}: zoom at {'detection' if t_det is not None else 'onset'}")
            if col == 0:
                ax.legend(fontsize=7, ncol=2, loc="upper left")
        ax = axes[row][2]
        if center is not None:
            lo_t, hi_t = center - 2 * zoom_s, center + 4 * zoom_s
            tt = [m for m in truth if lo_t <= m.sim_time <= hi_t]
            ax.plot([m.sim_time for m in tt],
                    [sum(math.hypot(f.force_world[0], f.force_world[1]) for f in m.forces) for m in tt],
                    "k-", lw=1.2, label="true |F|")
            if events:
                e = events[0]
                ax.plot([e.sim_time], [math.hypot(e.force_estimate_world[0], e.force_estimate_world[1])], "o",
                        color="tab:red", label=f"estimate |F̂| at the latch (link {e.link})")
            ax.set_xlim(lo_t, hi_t)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("force [N]")
        ax.grid(alpha=0.3)
        ax.set_title(f"{name}: force estimate")
        ax.legend(fontsize=7, loc="upper left")
    fig.suptitle(os.path.basename(log_path) + (f" — onset {onset:.3f} s" if onset is not None else " — no ground truth"))
    fig.tight_layout()
    return fig


def write(log_path, out=None, observers=None, truth_path=None):
    """Writes the PNG (default: the log's name with .png); returns its path."""
    import matplotlib.pyplot as plt
    out = out or os.path.splitext(log_path)[0] + ".png"
    fig = figure(log_path, observers, truth_path=truth_path)
    fig.savefig(out, dpi=80)
    plt.close(fig)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="cdi-plot", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log")
    ap.add_argument("--observer", action="append", help="only this observer (repeat); default: every one")
    ap.add_argument("--out", help="PNG to write (default: LOG with .png)")
    ap.add_argument("--truth", help="log to take GROUND_TRUTH from (default: LOG itself)")
    ap.add_argument("--version", action="version", version=f"cdi-plot {paths.version()}")
    args = ap.parse_args(argv)
    try:
        print(f"cdi-plot: wrote {write(args.log, args.out, args.observer, args.truth)}")
    except (ValueError, OSError) as e:
        print(f"cdi-plot: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
