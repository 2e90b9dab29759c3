"""The false-alarm / calibration-accuracy report (cdi_tools.fa_report):
- the exact Poisson interval against published Garwood values and against
  its definition (each tail holds 2.5 %);
- measured / target and "within a factor 2" on synthetic counts whose answer
  is known;
- end to end on a tiny collision-free sweep (cdi-run sweep, then the
  report): every detector's count and hours are the sweep's own."""

import csv
import math
import os
import subprocess
import sys
import unittest
from collections.abc import Sequence

import support
from cdi_tools import fa_report, paths, sweep, sweep_summary
from cdi_tools.sweep_summary import FalseAlarms, FalseAlarmsAtTarget, LimitCheck, SweepSummary

HERE = os.path.dirname(os.path.abspath(__file__))
SMOKE = os.path.join(HERE, "fa_smoke_sweep.yaml")
CDI_RUN = [sys.executable, os.path.join(paths.REPO, "apps", "cdi-run", "cdi-run")]


def poisson_cdf(k: int, mu: float) -> float:
    """P(X <= k), plain summation (fine for the small k and mu used here)."""
    return sum(math.exp(-mu) * mu**i / math.factorial(i) for i in range(k + 1))


def false_alarms(arm: str, sensor: str, det: str, scale: float, count: int, hours: float) -> FalseAlarms:
    return FalseAlarms(arm, sensor, det, scale, count, hours, count / hours, sweep.poisson_upper95(count) / hours)


def summary_of(
    counts: Sequence[FalseAlarms],
    targets: tuple[float, ...] | None = None,
    by_target: tuple[FalseAlarmsAtTarget, ...] | None = None,
) -> SweepSummary:
    """A summary with these false-alarm rows and no collision runs."""
    return SweepSummary(
        rates_per_hour=(1.0,),
        detectors=tuple(dict.fromkeys(f.detector for f in counts)),
        scales=tuple(sorted({f.scale for f in counts})),
        generalization=(),
        collision_cases=0,
        free_runs=1,
        collision_rows=0,
        simulated_hours_in_rows=1.0,
        false_alarms=tuple(counts),
        equal_rate=(),
        curves=(),
        conditions=(),
        per_detector=(),
        per_profile=(),
        limit_check=LimitCheck(
            checked=0, violations=(), max_rate_per_h=1000.0, not_checked_high_rate=0, below_approximation=()
        ),
        targets_per_hour=targets,
        false_alarms_by_target=by_target,
    )


def summary_with(counts: Sequence[tuple[str, str, str, int, float]]) -> SweepSummary:
    """A summary with false-alarm rows (arm, sensor, detector, count, hours) at scale 1."""
    return summary_of(
        [false_alarms(a, s, d, 1.0, k, h) for a, s, d, k, h in counts]
        + [false_alarms("rigid", "realistic", "glr", 2.0, 0, 10.0)]
    )


class PoissonIntervalTest(unittest.TestCase):
    def test_published_values(self) -> None:
        # Garwood 95 % limits (e.g. Ulm, Am. J. Epidemiol. 1990, table 1), 4 significant digits.
        table = {
            0: (0.0, 3.689),
            1: (0.02532, 5.572),
            2: (0.2422, 7.225),
            10: (4.795, 18.39),
            100: (81.36, 121.6),
            1000: (939.0, 1064.0),
        }
        for k, (lo, hi) in table.items():
            got = fa_report.poisson_interval(k)
            self.assertAlmostEqual(got[0], lo, delta=5e-4 * max(lo, 1.0), msg=k)
            self.assertAlmostEqual(got[1], hi, delta=5e-4 * hi, msg=k)

    def test_each_tail_holds_two_and_a_half_percent(self) -> None:
        for k in (0, 1, 3, 7, 20, 60):
            lo, hi = fa_report.poisson_interval(k)
            self.assertAlmostEqual(poisson_cdf(k, hi), 0.025, places=9, msg=k)
            if k:
                self.assertAlmostEqual(1.0 - poisson_cdf(k - 1, lo), 0.025, places=9, msg=k)
        # The one-sided 95 % bound of the sweep's tables is the two-sided 90 % upper limit.
        for k in (0, 1, 5, 30):
            self.assertAlmostEqual(fa_report.poisson_interval(k, 0.90)[1], sweep.poisson_upper95(k), places=6)

    def test_large_counts_do_not_underflow(self) -> None:
        lo, hi = fa_report.poisson_interval(20000)
        self.assertLess(lo, 20000)
        self.assertGreater(hi, 20000)
        # Normal approximation at this size: 20000 ± 1.96·√20000 within a count.
        self.assertAlmostEqual(lo, 20000 - 1.96 * math.sqrt(20000), delta=2.0)
        self.assertAlmostEqual(hi, 20000 + 1.96 * math.sqrt(20000), delta=3.0)

    def test_bad_input_is_refused(self) -> None:
        with self.assertRaises(ValueError):
            fa_report.poisson_interval(-1)
        with self.assertRaises(ValueError):
            fa_report.poisson_interval(3, 1.0)


class AccuracyRowsTest(unittest.TestCase):
    def test_measured_over_target_on_synthetic_counts(self) -> None:
        s = summary_with(
            [
                ("rigid", "realistic", "on_target", 100, 10.0),  # 10/h: ratio 1, 0.81-1.22
                ("rigid", "realistic", "too_few_hours", 10, 1.0),  # 10/h but 0.48-1.84: not proven
                ("rigid", "realistic", "three_times", 300, 10.0),  # 30/h: ratio 3
                ("flexible", "realistic", "silent", 0, 10.0),
            ]
        )  # 0 in 10 h: 0-0.37
        rows = {r.detector: r for r in fa_report.accuracy_rows(s, 10.0)}
        self.assertEqual(list(rows), ["on_target", "too_few_hours", "three_times", "silent"])  # scale 2 left out
        r = rows["on_target"]
        self.assertAlmostEqual(r.ratio, 1.0)
        self.assertAlmostEqual(r.ratio_lower95, 0.8136, places=3)
        self.assertAlmostEqual(r.ratio_upper95, 1.2163, places=3)
        self.assertTrue(r.within_factor_2 and r.consistent)
        self.assertTrue(rows["too_few_hours"].consistent)
        self.assertFalse(rows["too_few_hours"].within_factor_2)
        self.assertAlmostEqual(rows["three_times"].ratio, 3.0)
        self.assertFalse(rows["three_times"].within_factor_2 or rows["three_times"].consistent)
        self.assertEqual(rows["silent"].ratio_lower95, 0.0)
        self.assertAlmostEqual(rows["silent"].ratio_upper95, 3.689 / 100.0, places=4)
        self.assertFalse(rows["silent"].within_factor_2)

    def test_a_summary_without_that_scale_is_an_error(self) -> None:
        with self.assertRaisesRegex(ValueError, r"no false-alarm rows at threshold scale 0.5"):
            fa_report.accuracy_rows(summary_with([]), 10.0, scale=0.5)


class TargetAxisTest(unittest.TestCase):
    """A sweep with calibration.target_rates_per_hour: one campaign per rate from one set of runs."""

    @staticmethod
    def axis_summary() -> SweepSummary:
        by = []
        for target, k in ((1.0, 12), (10.0, 100), (100.0, 3000)):
            for scale, count in ((1.0, k), (2.0, 0)):
                f = false_alarms("rigid", "realistic", "glr", scale, count, 10.0)
                by.append(
                    FalseAlarmsAtTarget(
                        f.arm, f.sensor, f.detector, f.scale, f.count, f.hours, f.rate_per_h, f.upper95_per_h, target
                    )
                )
        first = [f for f in by if f.target_per_h == 1.0]
        return summary_of(first, targets=(1.0, 10.0, 100.0), by_target=tuple(by))

    def test_each_target_is_measured_against_its_own_rate(self) -> None:
        s = self.axis_summary()
        got = {t: fa_report.accuracy_rows(s, t)[0] for t in (1.0, 10.0, 100.0)}
        self.assertEqual([got[t].count for t in (1.0, 10.0, 100.0)], [12, 100, 3000])
        self.assertAlmostEqual(got[1.0].ratio, 1.2)
        self.assertAlmostEqual(got[10.0].ratio, 1.0)
        self.assertAlmostEqual(got[100.0].ratio, 3.0)
        self.assertTrue(got[10.0].within_factor_2)
        self.assertFalse(got[100.0].within_factor_2)
        with self.assertRaisesRegex(ValueError, r"no rows calibrated for 3 per hour .*1, 10, 100 per hour"):
            fa_report.accuracy_rows(s, 3.0)
        self.assertEqual([c[0] for c in fa_report.campaigns_of(s, "d", None)], [1.0, 10.0, 100.0])
        self.assertEqual([c[0] for c in fa_report.campaigns_of(s, "d", 10.0)], [10.0])
        with self.assertRaisesRegex(ValueError, r"no target axis"):
            fa_report.campaigns_of(summary_with([]), "d", None)
        md = fa_report.markdown(fa_report.campaigns_of(s, "d", None))
        for t in ("1", "10", "100"):
            self.assertIn(f"### Calibrated for {t} per hour", md)
        self.assertIn(
            "| rigid | realistic | glr | 1.20 (0.62–2.10), 12 in 10 h | 1.00 (0.81–1.22), 100 in 10 h | "
            "3.00 (2.89–3.11), 3000 in 10 h |",
            md,
        )

    def test_finished_shards_of_a_sweep_still_running_report_as_a_sample(self) -> None:
        # The tiny axis sweep split in 3 shards (one run each): with shards 0 and 2 done, --partial reports
        # exactly their rows; with all three, the same as the merged sweep.
        out = support.out_dir("fa-partial")
        os.makedirs(out, exist_ok=True)
        with open(SMOKE) as f:
            text = f.read()
        axis_file = os.path.join(out, "fa_smoke_axis.yaml")
        with open(axis_file, "w") as f:
            f.write(text.replace("target_rate_per_hour: 100.0", "target_rates_per_hour: [1.0, 10.0, 100.0]"))

        def shard(i: int) -> None:
            subprocess.run(
                [
                    paths.app("cdi-sweep"),
                    axis_file,
                    "--out",
                    out,
                    "--root",
                    paths.REPO,
                    "--jobs",
                    "1",
                    "--shard",
                    f"{i}/3",
                    "--quiet",
                ],
                check=True,
                stdout=subprocess.DEVNULL,
                timeout=300,
            )

        shard(0)
        shard(2)
        campaigns = fa_report.gather([], [out])
        self.assertEqual([c[0] for c in campaigns], [1.0, 10.0, 100.0])
        self.assertIn("2 of its 3 shards: 0, 2", campaigns[0][1])
        rows = []
        for i in (0, 2):
            with open(os.path.join(out, f"rows-{i}-of-3.csv")) as f:
                rows += list(csv.DictReader(f))
        for target, _, summary in campaigns:
            for r in fa_report.accuracy_rows(summary, target):
                mine = [
                    x
                    for x in rows
                    if (x["detector"], float(x["target_per_h"]), float(x["scale"])) == (r.detector, target, 1.0)
                ]
                self.assertEqual(len(mine), 2)
                self.assertEqual(r.count, sum(int(x["false_alarms"]) for x in mine))
        with self.assertRaisesRegex(ValueError, r"shards \[1\] of 3 are missing"):
            sweep.merge(out)  # the merge itself still wants every shard
        shard(1)
        merged = sweep.merge(out)
        self.assertEqual(fa_report.partial_summary(out).summary.false_alarms_by_target, merged.false_alarms_by_target)
        self.assertEqual(fa_report.main(["--partial", support.out_dir("fa-partial-none")]), 1)

    def test_a_tiny_sweep_with_a_target_axis_reports_every_rate(self) -> None:
        out = support.out_dir("fa-smoke-axis")
        with open(SMOKE) as f:
            text = f.read()
        self.assertIn("target_rate_per_hour: 100.0", text)
        axis_file = os.path.join(out, "fa_smoke_axis.yaml")
        os.makedirs(out, exist_ok=True)
        with open(axis_file, "w") as f:
            f.write(text.replace("target_rate_per_hour: 100.0", "target_rates_per_hour: [1.0, 10.0, 100.0]"))
        subprocess.run(
            CDI_RUN + ["sweep", "--sweep", axis_file, "--out", out, "--jobs", "1", "--force"],
            check=True,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            timeout=300,
        )
        summary = sweep_summary.load(os.path.join(out, "summary.json"))
        self.assertEqual(summary.targets_per_hour, (1.0, 10.0, 100.0))
        assert summary.false_alarms_by_target is not None  # a target axis
        with open(os.path.join(out, "rows.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 3 * 2 * 3 * 2)  # runs x detectors x targets x scales
        for fa in summary.false_alarms_by_target:
            mine = [
                r
                for r in rows
                if (r["detector"], float(r["target_per_h"]), float(r["scale"]))
                == (fa.detector, fa.target_per_h, fa.scale)
            ]
            self.assertEqual(len(mine), 3)
            self.assertEqual(fa.count, sum(int(r["false_alarms"]) for r in mine))
            self.assertAlmostEqual(fa.hours, sum(float(r["exposure_s"]) for r in mine) / 3600.0, places=12)
        # The rest of the summary is the first target's, as a sweep calibrated for it alone.
        first = {(x.detector, x.scale): x.count for x in summary.false_alarms_by_target if x.target_per_h == 1.0}
        self.assertEqual({(x.detector, x.scale): x.count for x in summary.false_alarms}, first)
        md = os.path.join(out, "accuracy.md")
        self.assertEqual(fa_report.main(["--campaign", out, "--out", md]), 0)
        with open(md) as f:
            report = f.read()
        for target in (1.0, 10.0, 100.0):
            self.assertIn(f"### Calibrated for {target:g} per hour", report)
            for r in fa_report.accuracy_rows(summary, target):
                self.assertIn(f"| rigid | realistic | {r.detector} | {r.count} |", report)
        self.assertEqual(fa_report.main(["--campaign", f"1000:{out}"]), 1)  # not a rate of its axis
        # The page's opening tables (scripts/gen_docs.py false-alarms): every detector at
        # its 1/h operating point, and the GLR's measured / target at each rate.
        sys.path.insert(0, os.path.join(paths.REPO, "scripts"))
        import gen_docs  # noqa: E402 (the project's script, not a package)

        page = str(gen_docs.false_alarm_pages([out], [], "commands")["docs/results/false-alarms.md"])
        block = page[page.index("## At the operating point") : page.index("## What ran")]
        for (_, _, det), e in fa_report.operating_points(summary).items():
            point = e.point
            if point is None:
                self.assertIn(f"| {det} | not reached |", block)
                continue
            lo, hi = fa_report.poisson_interval(point.fa_count)
            h = point.fa_hours
            self.assertIn(f"| {det} | {point.fa_count} in {h:.1f} h ({lo / h:.2f}–{hi / h:.2f}) |", block)
        glr = {
            t: next(r for r in fa_report.accuracy_rows(summary, t) if r.detector == "momentum_glr")
            for t in (1.0, 10.0, 100.0)
        }
        cells = " | ".join(f"{r.ratio:.2f} ({r.ratio_lower95:.2f}–{r.ratio_upper95:.2f})" for r in glr.values())
        self.assertIn(f"| rigid | realistic | {glr[1.0].hours:.2f} | {cells} |", block)


class TinyCampaignTest(unittest.TestCase):
    def test_a_tiny_collision_free_sweep_reports_its_own_counts(self) -> None:
        out = support.out_dir("fa-smoke")
        subprocess.run(
            CDI_RUN + ["sweep", "--sweep", SMOKE, "--out", out, "--jobs", "1"],
            check=True,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            timeout=300,
        )
        summary = sweep_summary.load(os.path.join(out, "summary.json"))
        self.assertEqual(summary.collision_cases, 0)
        self.assertEqual(summary.free_runs, 3)  # ceil(0.01 h / 12 s)
        md = os.path.join(out, "accuracy.md")
        self.assertEqual(fa_report.main(["--campaign", f"100:{out}", "--out", md]), 0)
        with open(md) as f:
            text = f.read()
        rows = fa_report.accuracy_rows(summary, 100.0)
        self.assertEqual([r.detector for r in rows], ["second_order", "momentum_glr"])
        for r in rows:
            # three runs after the hold-off, within a sample (1 ms) per run
            self.assertAlmostEqual(r.hours, 3 * (12.0 - 1.5) / 3600.0, delta=3 * 1e-3 / 3600.0)
            self.assertIn(f"| rigid | realistic | {r.detector} | {r.count} |", text)
        # A malformed --campaign names what it expected.
        self.assertEqual(fa_report.main(["--campaign", out]), 1)


if __name__ == "__main__":
    unittest.main()
