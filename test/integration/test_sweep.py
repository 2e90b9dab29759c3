"""The sweep benchmark (cdi-sweep, cdi-run sweep) on a small sweep:
- shards merged give the unsharded rows and the same summary, byte for byte;
- summary.json reads back (sweep_summary.load) as the summary merge wrote,
  and a malformed one is refused naming the file and the key;
- no detector's median delay is below the strict bound (nor, on these
  sensors, below the white-quantization limit);
- the slow contacts (push, clamp) are planned after every other item, whose
  rows they leave byte for byte as a sweep without them writes them, run
  their longer window, and have their column in the table per profile; the
  armed fraction is a share, its least per detector in the summary;
- sweep cases run as separate processes over LCM (cdi-plant, cdi-reaction,
  cdi-observer, lcm-logger) give every detector's status stream exactly as
  the in-process sweep engine does."""

import csv
import filecmp
import json
import math
import os
import re
import subprocess
import unittest

import support
from cdi_tools import launcher, logs, paths, robots_report, sweep, sweep_summary

HERE = os.path.dirname(os.path.abspath(__file__))
MICRO = os.path.join(HERE, "micro_sweep.yaml")


def cdi_sweep(*args: str) -> None:
    subprocess.run(
        [paths.app("cdi-sweep"), MICRO, "--root", paths.REPO, "--quiet", *args], check=True, stdout=subprocess.DEVNULL
    )


class SweepTest(unittest.TestCase):
    # set by setUpClass
    whole: str
    sharded: str
    summary: sweep_summary.SweepSummary

    @classmethod
    def setUpClass(cls) -> None:
        cls.whole = support.out_dir("sweep-whole")
        cls.sharded = support.out_dir("sweep-sharded")
        cdi_sweep("--out", cls.whole)
        for i in range(3):
            cdi_sweep("--out", cls.sharded, "--shard", f"{i}/3", "--jobs", "1")
        cls.summary = sweep.merge(cls.whole)
        sweep.merge(cls.sharded)

    def test_merged_shards_equal_the_unsharded_sweep(self) -> None:
        self.assertTrue(
            filecmp.cmp(os.path.join(self.whole, "rows.csv"), os.path.join(self.sharded, "rows.csv"), shallow=False)
        )
        for name in ("summary.json", "conditions.csv"):
            self.assertTrue(
                filecmp.cmp(os.path.join(self.whole, name), os.path.join(self.sharded, name), shallow=False), name
            )
        # A shard whose run file is missing did not finish: refused, by name.
        info = os.path.join(self.sharded, "run-2-of-3.txt")
        os.rename(info, info + ".away")
        with self.assertRaisesRegex(ValueError, r"rows-2-of-3.csv: no run-2-of-3.txt beside it"):
            sweep.read_rows(self.sharded)
        os.rename(info + ".away", info)
        # A missing shard is an error, not a smaller summary.
        os.remove(os.path.join(self.sharded, "rows-1-of-3.csv"))
        with self.assertRaisesRegex(ValueError, r"shards \[1\] of 3 are missing"):
            sweep.read_rows(self.sharded)

    def test_every_condition_has_a_limit_and_no_detector_beats_it(self) -> None:
        with open(os.path.join(self.whole, "rows.csv")) as f:
            rows = [r for r in csv.DictReader(f) if r["kind"] == "collision"]
        self.assertTrue(rows)
        for r in rows:
            self.assertNotEqual(r["onset_s"], "", r)  # every force reached the arm
            self.assertNotEqual(r["limit_s@1/h"], "", r)  # and has a limit within the window
            self.assertNotEqual(r["bound_s@1/h"], "", r)
            self.assertLessEqual(float(r["bound_s@1/h"]), float(r["limit_s@1/h"]), r)  # the bound is below
            if r["sensor"] == "realistic":
                self.assertGreater(float(r["limit_s@1/h"]), 0.0, r)
        lc = self.summary.limit_check
        self.assertGreater(lc.checked, 100)
        self.assertEqual(lc.violations, ())
        self.assertEqual(lc.below_approximation, ())

    def test_summary_json_reads_back_as_written(self) -> None:
        path = os.path.join(self.whole, "summary.json")
        loaded = sweep_summary.load(path)
        self.assertEqual(loaded, self.summary)
        with open(path) as f:
            text = f.read()
        self.assertEqual(loaded.dumps(), text)
        # A miss is an infinite delay in memory and "miss" in the file.
        misses = [c for c in loaded.conditions if c.stats.delay_median_ms == math.inf]
        self.assertTrue(misses)
        self.assertEqual(misses[0].to_json()["delay_median_ms"], "miss")
        self.assertIn('"delay_median_ms": "miss"', text)
        # Every to-1/h row without a scale has no figures; the others have all of them.
        for e in loaded.operating_points():
            self.assertEqual("fa_count" in e.to_json(), e.point is not None, e)

    def test_a_malformed_summary_is_refused_naming_the_file_and_the_key(self) -> None:
        with open(os.path.join(self.whole, "summary.json")) as f:
            good = f.read()
        bad_dir = support.out_dir("sweep-bad-summary")
        os.makedirs(bad_dir, exist_ok=True)
        bad = os.path.join(bad_dir, "summary.json")
        cases = (
            (
                lambda d: d["equal_rate"][2].__setitem__("detector", 3),
                "key equal_rate[2].detector: 3 (expected a string)",
            ),
            (lambda d: d["limit_check"].pop("checked"), "key limit_check.checked is missing (expected an integer)"),
            (
                lambda d: d["conditions"][0].__setitem__("delay_p95_ms", "late"),
                "key conditions[0].delay_p95_ms: 'late' (expected a number, \"miss\" or null)",
            ),
            (lambda d: d.__setitem__("targets_per_hour", [1.0]), "key false_alarms_by_target is missing"),
        )
        for change, message in cases:
            data = json.loads(good)
            change(data)
            with open(bad, "w") as f:
                json.dump(data, f)
            with self.assertRaisesRegex(ValueError, "^" + re.escape(f"{bad}: {message}")):
                sweep_summary.load(bad)
        with open(bad, "w") as f:
            f.write(good[:-10])
        with self.assertRaisesRegex(ValueError, "^" + re.escape(f"{bad}: not JSON")):
            sweep_summary.load(bad)
        # The reports read it through the same loader.
        with self.assertRaisesRegex(ValueError, "^" + re.escape(f"{bad}: not JSON")):
            robots_report.operating_points(bad_dir, "realistic")

    def test_slow_contacts_follow_the_other_items_and_leave_their_rows_alone(self) -> None:
        # The same sweep without push and clamp: its rows, byte for byte, are
        # the first rows of the sweep with them (every item's seed comes from
        # its place in the plan, and the slow contacts are planned last).
        with open(MICRO) as f:
            text = f.read()
        fast = text.replace(
            "profiles: [step, half_sine, obstacle, push, clamp]", "profiles: [step, half_sine, obstacle]"
        )
        self.assertNotEqual(fast, text)
        out = support.out_dir("sweep-fast-only")
        os.makedirs(out, exist_ok=True)
        fast_file = os.path.join(out, "micro_fast.yaml")
        with open(fast_file, "w") as f:
            f.write(fast)
        subprocess.run(
            [paths.app("cdi-sweep"), fast_file, "--root", paths.REPO, "--quiet", "--force", "--out", out],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        with open(os.path.join(out, "rows.csv")) as f:
            without = f.read().splitlines()
        with open(os.path.join(self.whole, "rows.csv")) as f:
            with_slow = f.read().splitlines()
        self.assertGreater(len(with_slow), len(without))
        self.assertEqual(with_slow[: len(without)], without)
        header = with_slow[0].split(",")
        profile = header.index("profile")
        self.assertEqual({r.split(",")[profile] for r in with_slow[len(without) :]}, {"push", "clamp"})

    def test_slow_contacts_have_their_window_and_a_column_per_profile(self) -> None:
        with open(os.path.join(self.whole, "rows.csv")) as f:
            rows = list(csv.DictReader(f))
        slow = [r for r in rows if r["profile"] in ("push", "clamp")]
        self.assertEqual({r["profile"] for r in slow}, {"push", "clamp"})
        for r in slow:
            # The run lasts past the rise (0.5 s in micro_sweep.yaml) and the window (0.3 s) after the
            # contact (a clamp's, late by the arm's tracking error, within the run's 0.25 s margin).
            self.assertGreaterEqual(float(r["simulated_s"]) - float(r["onset_s"]), 0.5 + 0.3 - 2e-3, r)
            self.assertEqual(r["magnitude_N"] == "", r["profile"] == "clamp", r)
        # A push is found on the slow rise: some latch later than the fast window of 0.3 s.
        late = [r for r in slow if r["detected"] == "1" and float(r["delay_s"]) > 0.3]
        self.assertTrue(late)
        # The armed fraction: a share, and its least per detector in the summary.
        least: dict[str, float] = {}
        for r in rows:
            a = float(r["armed_fraction"])
            self.assertGreaterEqual(a, 0.0, r)
            self.assertLessEqual(a, 1.0, r)
            least[r["detector"]] = min(least.get(r["detector"], 1.0), a)
        self.assertEqual({p.detector: p.armed_fraction_min for p in self.summary.per_detector}, least)
        # Every arm x sensor x detector has a row for each profile in the table per profile, over
        # the runs of that profile at the detector's scale.
        per = {(p.arm, p.sensor, p.detector, p.profile): p for p in self.summary.per_profile}
        for arm in ("rigid", "flexible"):
            for sensor in ("ideal", "realistic"):
                for det in self.summary.detectors:
                    for profile in ("step", "half_sine", "obstacle", "push", "clamp"):
                        p = per[(arm, sensor, det, profile)]
                        runs = [
                            r
                            for r in rows
                            if (r["kind"], r["arm"], r["sensor"], r["detector"], r["profile"])
                            == ("collision", arm, sensor, det, profile)
                            and float(r["scale"]) == p.scale
                        ]
                        self.assertEqual(p.stats.runs, len(runs), (arm, sensor, det, profile))
                        self.assertEqual(p.stats.detected, sum(r["detected"] == "1" for r in runs))
        # The report's table per profile: a column for each, a line for each arm x sensor x detector.
        sweep.write_report(self.whole, self.summary, [], "test", "")
        with open(os.path.join(self.whole, "report.md")) as f:
            report = f.read()
        table = report.split("## Each detector on each force profile")[1].split("\n## ")[0]
        lines = [line for line in table.splitlines() if line.startswith("| ")]
        self.assertEqual(lines[0], "| arm | sensor | detector | step | half_sine | obstacle | push | clamp |")
        self.assertEqual(len(lines) - 1, 2 * 2 * len(self.summary.detectors))
        for line in lines[1:]:
            cells = [c.strip() for c in line.strip("|").split("|")]
            self.assertEqual(len(cells), 8, line)
            self.assertTrue(all(c.count(" · ") == 3 for c in cells[3:]), line)

    def test_lcm_processes_reproduce_the_in_process_status_streams(self) -> None:
        support.require_private_netns(self)
        with open(os.path.join(self.whole, "rows.csv")) as f:
            hits = [r for r in csv.DictReader(f) if r["kind"] == "collision"]
        items = {}
        # A step on the rigid arm, an obstacle on the flexible arm, an impact during a point-to-point move.
        for want in (("rigid", "const2", "step"), ("flexible", "const2", "obstacle"), ("rigid", "p2p", "half_sine")):
            r = next(r for r in hits if (r["arm"], r["motion"], r["profile"]) == want)
            items[want] = int(r["item"])
        port = 17741
        for (arm, motion, profile), item in items.items():
            case = support.out_dir(f"sweep-case-{item}")
            cdi_sweep("--emit-case", f"{item}:1", "--out", case)  # sensor 1: realistic
            info = {}
            observers = []
            with open(os.path.join(case, "case.txt")) as f:
                for line in f:
                    k, v = line.split(" ", 1)
                    if k == "observer":
                        observers.append(v.split())
                    else:
                        info[k] = v.strip()
            scenario = os.path.join(case, "scenario.yaml")
            path, _, _ = support.run_distributed(
                port,
                f"sweep-lcm-{item}",
                [
                    (
                        "observer",
                        launcher.observer_argv(info["arm"], [o for o, _ in observers], [t for _, t in observers]),
                    ),
                    ("reaction", launcher.reaction_argv(info["arm"], scenario)),
                    (
                        "plant",
                        launcher.plant_argv(
                            info["arm"],
                            scenario,
                            sensor=info["sensor"],
                            seed=int(info["seed"]),
                            wait_for=("reaction", "observer"),
                            extra=["--integrator", info["integrator"], "--accuracy", info["accuracy"]],
                        ),
                    ),
                ],
            )
            port += 1
            log = logs.read(path)
            self.assertEqual(logs.missing_steps(log), {k: 0 for k in logs.missing_steps(log)})
            expected: dict[str, list[dict[str, str]]] = {}
            with open(os.path.join(case, "expected.csv")) as f:
                for r in csv.DictReader(f):
                    expected.setdefault(r["observer"], []).append(r)
            for name, exp in expected.items():
                status = logs.messages(log, f"OBSERVER_STATUS_{name}")
                self.assertEqual(len(status), len(exp), name)
                for m, e in zip(status, exp):
                    got_step = (list(m.residual), list(m.band_lower), list(m.band_upper), m.collision_link)
                    want_step = (
                        [float(e["r1"]), float(e["r2"])],
                        [float(e["lower1"]), float(e["lower2"])],
                        [float(e["upper1"]), float(e["upper2"])],
                        int(e["collision_link"]),
                    )
                    if got_step != want_step:
                        self.fail(
                            f"{arm} {motion} {profile} item {item}, {name}, step {m.step}: LCM {got_step} != "
                            f"in process {want_step}"
                        )


if __name__ == "__main__":
    unittest.main()


class PoissonBoundTest(unittest.TestCase):
    """The exact one-sided 95 % bound the reports print beside every rate."""

    def test_small_counts_match_the_published_table(self) -> None:
        from cdi_tools.sweep import poisson_upper95

        # Garwood's table: 2.996, 4.744, 6.296 for 0, 1, 2 events.
        for k, bound in [(0, 2.996), (1, 4.744), (2, 6.296)]:
            self.assertAlmostEqual(poisson_upper95(k), bound, places=3)

    def test_large_counts_keep_growing(self) -> None:
        from cdi_tools.sweep import poisson_upper95

        # Where e^-mu underflows the bound must still lie above the count,
        # within 1 % of the normal approximation k + 1.645 sqrt(k) + 1.
        for k in (745, 1000, 5000, 20000):
            self.assertGreater(poisson_upper95(k), k)
            self.assertAlmostEqual(poisson_upper95(k) / (k + 1.645 * k**0.5 + 1.0), 1.0, delta=0.01)
