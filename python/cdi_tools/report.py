"""report.md and the PNG plots of the paper benchmark, from results.json and
the recorded LCM logs (read through the generated Python types)."""

import os
from collections.abc import Sequence
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from cdi_tools import atomic, logs, paper, plot, sweep, sweep_summary  # noqa: E402


def plot_run(out_dir: str, log_name: str, title: str) -> str:
    """The run's figure by cdi-plot (one row of panels per observer)."""
    png = log_name.replace(".lcm", ".png")
    plot.write(os.path.join(out_dir, log_name), os.path.join(out_dir, png))
    return png


MODES = ["tracking", "reflex", "post_reflex_hold", "stop", "zero_gravity", "safe_stop"]


def plot_obstacle(out_dir: str, obstacle: Sequence[paper.ObstacleRow]) -> str:
    fig, ax = plt.subplots(figsize=(10, 4))
    for row in obstacle:
        log = logs.read(os.path.join(out_dir, row.log))
        t: list[float] = []
        f: list[float] = []
        for m in logs.messages(log, "GROUND_TRUTH"):
            t.append(m.sim_time)
            f.append(sum((x.force_world[0] ** 2 + x.force_world[1] ** 2) ** 0.5 for x in m.forces if x.source == 1))
        ax.plot(t, f, lw=1.2, label=f"{row.strategy} (peak {row.peak_force_N:.1f} N)")
    ax.set_xlim(2.8, 6.0)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("contact force [N]")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Obstacle contact (rigid arm, ceiling at y = 0.25 m): contact force by reaction strategy")
    fig.tight_layout()
    with atomic.open_atomic(os.path.join(out_dir, "obstacle_contact_force.png"), "wb") as png:
        fig.savefig(png, dpi=90, format="png")
    plt.close(fig)
    return "obstacle_contact_force.png"


def udp_drop_summary(rows: Sequence[paper.ObserverRow | paper.ObstacleRow]) -> str:
    """Total kernel receive-buffer drops over the runs ("not measured" where
    /proc/net/snmp could not be read)."""
    counts: dict[str, Any] = {r.log: r.udp_receive_drops for r in rows}
    if any(v is None for v in counts.values()):
        return "not measured"
    return str(sum(counts.values()))


def fmt(v: float | None, spec: str = ".1f") -> str:
    return "—" if v is None else format(v, spec)


def equal_rate_section(out_dir: str) -> list[str]:
    """Every detector at one false-alarm rate with the limit beside it: the
    quick sweep's table (main job: sweep/summary.json beside this report)."""
    path = os.path.join(out_dir, "sweep", "summary.json")
    if not os.path.exists(path):
        return [
            "(Run the quick sweep into `sweep/` first for every detector at equal false-alarm rate "
            "beside the statistical limit: `scripts/main.sh` does.)",
            "",
        ]
    summary = sweep_summary.load(path)
    out = [
        "### Every detector at 1 false alarm per hour, beside the statistical limit",
        "",
        "From the quick sweep (`sweep/report.md`): the paper's motion and others, forces 0.5–10 N anywhere "
        "on either link; each detector at its most sensitive threshold scale whose false-alarm rate on the "
        "collision-free hours is ≤ 1 per hour; the limit is the clairvoyant matched filter's median delay "
        "at that rate (docs/theory/statistical-limit.md).",
        "",
        "| arm | sensor | detector | scale | false alarms / h | P_d | median delay [ms] | limit [ms] | delay / limit |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    show = sweep.fmt  # a miss and None read as they do in the sweep's report
    for e in summary.operating_points():
        p = e.point
        if p is None:  # no scale of this detector reached the rate
            out.append(f"| {e.arm} | {e.sensor} | {e.detector} | none ≤ 1/h | | | | | |")
            continue
        out.append(
            f"| {e.arm} | {e.sensor} | {e.detector} | {show(p.scale, 'g')} | "
            f"{show(p.fa_per_h, '.2f')} | {show(p.stats.p_detect, '.2f')} | {show(p.stats.delay_median_ms)} | "
            f"{show(p.stats.limit_median_ms)} | {show(p.stats.ratio_median, '.1f')} |"
        )
    return out + [""]


def write(
    out_dir: str, rows: list[paper.ObserverRow], obstacle: list[paper.ObstacleRow], reference: dict[str, Any]
) -> None:
    pngs = sorted({r.log for r in rows})
    images = [plot_run(out_dir, name, name.replace(".lcm", "").replace("_", " ")) for name in pngs]
    lines = [
        "# cdi — the paper benchmark",
        "",
        "Zhang et al., *Collision detection and isolation for manipulators based on the momentum "
        "observer*, J. Machine Design 38(9), 2021, §4: both joints track 2 rad/s; at t = 6 s a 2 N "
        "force acts at the distal end of link 1 (case A) or link 2 (case B). Every number below was "
        "computed from the lcm-logger logs of separate processes (cdi-plant, cdi-reaction, "
        "cdi-observer) over LCM, lockstep at 1 kHz.",
        "",
        "Made by `scripts/main.sh` (= `cdi-run paper --out DIR`).",
        "",
        "## Parameters (the paper gives none; cdi's choices)",
        "",
        "- Arms: `config/arms/rigid_2link.yaml`, `flexible_2link.yaml` (0.5 m/2 kg and 0.4 m/1.2 kg, "
        "vertical plane, viscous + smooth Coulomb friction; flexible: K = 3000/1500 N·m/rad).",
        "- Force: 2 N step at 6.000 s, perpendicular to the link (body frame), at its distal end.",
        "- Controller: computed torque Kp = 400 /s², Kd = 40 /s (rigid); motor-side PD (flexible).",
        "- Observers: first order K_O = 5 /s; second order K1 = 1000, K2 = 250000, K3 = 100; "
        "second order low gain K1 = 20, K2 = 100, K3 = 0. Observer models: link masses +3 %.",
        "- Threshold: eq. 15, widened band, r0 table along the 2 rad/s motion, K5 from the largest "
        "collision-free excursion × 1.2 + 0.02 N·m (cdi-calibrate, seeds 101, 102); runs use seed 7; "
        "detection armed from 1.5 s.",
        "- Sensors: `ideal` (the paper's noise-free simulation) and `realistic` (2¹⁸ counts/rev, "
        "5 µrad noise, velocity by backward difference).",
        "",
    ]
    for sensor in paper.SENSORS:
        lines += [
            f"## Detection — {sensor} sensors",
            "",
            "| arm | case | observer | detected | delay [ms] | latched link | isolated link | true link | "
            "joint 1 first exit [s] | joint 2 first exit [s] | paper [s] |",
            "|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in rows:
            if r.sensor != sensor:
                continue
            ex = r.joint_first_exit_s or [None, None]
            ex = [None if (e is None or e < 0) else e for e in ex]
            lines.append(
                f"| {r.arm} | {r.case} | {r.observer} | {'yes' if r.detected else 'no'} | "
                f"{fmt(r.delay_ms)} | {fmt(r.latch_link, 'd')} | {fmt(r.isolated_link, 'd')} | "
                f"{r.true_link} | {fmt(ex[0], '.3f')} | {fmt(ex[1], '.3f')} | "
                f"{fmt(r.paper_detect_time_s, '.3f')} |"
            )
        lines.append("")
    lines += [
        "Paper: second order 6.000 s (A, joint 1), 6.002 s (B, both joints); first order 6.6 s (A), "
        "6.47 / 6.625 s (B, joints 1 / 2); in case A joint 2's residual stays unchanged.",
        "",
        "## A fair comparison",
        "",
        "With ideal sensors both observers' bands are nearly zero-width, so the comparison is one of "
        "transfer functions only. With realistic sensors every observer was calibrated by the same "
        "procedure to the same false-alarm rate (none on the calibration runs and none before the "
        "force here): the K1 = 1000 /s second-order observer passes so much velocity noise that its "
        "band hides the 2 N force altogether, while the low-gain second-order observer, at about the "
        "first-order observer's noise bandwidth, detects as fast or faster. The paper's advantage of the "
        "second-order observer is a property of its gains, bought with noise.",
        "",
    ]
    lines += equal_rate_section(out_dir)
    lines += [
        "## Steady state (mean over 9–10 s)",
        "",
        "r − r0 is the estimate with the calibrated model error (the threshold's r0 along the motion) "
        "removed: it is what should read as τ_e.",
        "",
        "| sensor | arm | case | observer | r [N·m] | r − r0 [N·m] | true τ_e [N·m] |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.sensor} | {r.arm} | {r.case} | {r.observer} | "
            f"{', '.join(f'{v:.4f}' for v in r.steady_r_Nm)} | "
            f"{', '.join(f'{v:.4f}' for v in r.steady_r_minus_r0_Nm)} | "
            f"{', '.join(f'{v:.4f}' for v in r.steady_tau_e_Nm)} |"
        )
    lines += [
        "",
        "## The CVODE reference (cdi-reference, case A)",
        "",
        "| arm | Simbody vs CVODE max dq [rad] | observer | continuous |r−τ_e|/|τ_e| | "
        "discrete vs continuous max dr [N·m] | bound [N·m] |",
        "|---|---|---|---|---|---|",
    ]
    for arm, ref in reference.items():
        for o in ref["observers"]:
            lines.append(
                f"| {arm} | {ref['plant_max_angle_difference_rad']:.2e} | {o['name']} | "
                f"{o['steady_state_relative_error']:.2e} | {o['discrete_max_difference_Nm']:.2e} | "
                f"{o['discrete_bound_Nm']:.2e} |"
            )
    lines += [
        "",
        "## Reaction strategies at an obstacle",
        "",
        "`config/scenarios/obstacle.yaml`: the rigid arm swings joint 1 up at 0.5 rad/s and the 3 cm "
        "sphere at the tip of link 2 meets a compliant ceiling (Simbody compliant contact, Hertz "
        "modulus 1 MPa, Hunt–Crossley 0.5 s/m) at about 3.0 s. Second-order observer, constant-r0 "
        "widened band calibrated at 0.5–3 rad/s; reaction strategies from "
        "`config/controllers/reaction_*.yaml` (reflex: eq. 16 with Kp = 2, then hold still).",
        "",
        "| strategy | detected [s] | first contact [s] | peak force [N] | contact [s] | impulse [N·s] | modes |",
        "|---|---|---|---|---|---|---|",
    ]
    by_detector = [o for o in obstacle if o.detector is not None]
    obstacle = [o for o in obstacle if o.detector is None]
    for o in obstacle:
        modes = " → ".join(f"{MODES[m]} ({t:.3f} s)" for t, m in o.mode_switches)
        lines.append(
            f"| {o.strategy} | {fmt(o.detect_time_s, '.3f')} | {fmt(o.first_contact_s, '.3f')} | "
            f"{o.peak_force_N:.1f} | {o.contact_duration_s:.3f} | {o.impulse_Ns:.2f} | {modes} |"
        )
    lines += [
        "",
        "### The obstacle with realistic sensors: the reflex triggered by each detector",
        "",
        "Realistic sensors (seed 7), every detector calibrated for 1 false alarm per hour on the "
        "constant-velocity family (`cdi-calibrate --target-rate 1`, seeds 101, 102), the reflex "
        f"following it. The obstacle stands for an operator's {paper.ISO_TS_15066_REGION}: ISO/TS 15066 "
        f"(Annex A, Table A.2) allows {paper.ISO_TS_15066_QUASI_STATIC_N:.0f} N in quasi-static and "
        f"{paper.ISO_TS_15066_TRANSIENT_N:.0f} N in transient contact there (check your copy of the "
        "standard).",
        "",
        "| detector | detected after first contact [ms] | peak force [N] | of the transient limit | "
        "contact [s] | impulse [N·s] | modes |",
        "|---|---|---|---|---|---|---|",
    ]
    for o in by_detector:
        modes = " → ".join(f"{MODES[m]} ({t:.3f} s)" for t, m in o.mode_switches)
        after = (
            (o.detect_time_s - o.first_contact_s) * 1e3
            if o.detect_time_s is not None and o.first_contact_s is not None
            else None
        )
        lines.append(
            f"| {o.detector} | {fmt(after, '.0f')} | {o.peak_force_N:.1f} | "
            f"{o.peak_force_N / paper.ISO_TS_15066_TRANSIENT_N:.0%} | {o.contact_duration_s:.3f} | "
            f"{o.impulse_Ns:.2f} | {modes} |"
        )
    obstacle = obstacle + by_detector
    images.append(plot_obstacle(out_dir, [o for o in obstacle if o.detector is None]))
    images += [plot_run(out_dir, o.log, o.log) for o in obstacle]  # every log of the job through cdi-plot
    every: list[paper.ObserverRow | paper.ObstacleRow] = [*rows, *obstacle]
    incomplete = [r.log for r in every if not r.log_complete]
    drops = udp_drop_summary(every)
    lines += [
        "",
        "## Logs",
        "",
        "Each run's lcm-logger log sits beside this report (`*.lcm`; replay with lcm-logplayer or "
        "`cdi-observer --input-url file://...`). "
        + (
            "All logs are complete: every per-step channel holds every step."
            if not incomplete
            else f"INCOMPLETE (steps missing from a per-step channel): {', '.join(sorted(set(incomplete)))}."
        )
        + f" UDP datagrams the kernel dropped for a full socket buffer during the runs: {drops}.",
        "",
        "## Plots",
        "",
    ]
    lines += [f"![{png}]({png})" for png in images]
    with atomic.open_atomic(os.path.join(out_dir, "report.md")) as f:
        f.write("\n".join(lines) + "\n")
