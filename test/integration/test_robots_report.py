"""The robots report (cdi_tools.robots_report), end to end: a small planar
sweep and a small robots sweep (cdi-run sweep, the real in-process sweep),
then the report. Every arm × detector of both sweeps is in its table with
the sweep's own 1/h operating point, the best detector per arm is the
one with the lowest median delay / limit among those detecting half the
collisions or more, and every arm x detector has a cell per force profile
of its sweep, the slow push, push while holding still and clamp among them."""

import math
import os
import subprocess
import sys
import unittest

import support
from cdi_tools import paths, robots_report

HERE = os.path.dirname(os.path.abspath(__file__))
CDI_RUN = [sys.executable, os.path.join(paths.REPO, "apps", "cdi-run", "cdi-run")]


def run_sweep(sweep_file: str, out: str) -> None:
    subprocess.run(
        CDI_RUN + ["sweep", "--sweep", sweep_file, "--out", out, "--jobs", "2", "--force"],
        check=True,
        stdout=subprocess.DEVNULL,
    )


class RobotsReportTest(unittest.TestCase):
    # set by setUpClass
    planar: str
    robots: str
    out: str
    rc: int

    @classmethod
    def setUpClass(cls) -> None:
        cls.planar = support.out_dir("robots-report-planar")
        cls.robots = support.out_dir("robots-report-robots")
        run_sweep(os.path.join(HERE, "micro_sweep.yaml"), cls.planar)
        run_sweep(os.path.join(HERE, "robots_micro_sweep.yaml"), cls.robots)
        cls.out = os.path.join(cls.robots, "robots.md")
        if os.path.exists(cls.out):
            os.remove(cls.out)
        cls.rc = robots_report.main(["--planar", cls.planar, "--robots", cls.robots, "--out", cls.out])

    def test_every_arm_and_detector_at_its_own_operating_point(self) -> None:
        self.assertEqual(self.rc, 0)
        with open(self.out, encoding="utf-8") as f:
            text = f.read()
        rows = {}
        for line in text.splitlines():
            cells = [c.strip() for c in line.strip("|").split("|")]
            if len(cells) == 10 and cells[0] not in ("arm", "---"):
                rows[(cells[0], cells[1])] = cells
        planar = robots_report.operating_points(self.planar, "realistic")
        robots = robots_report.operating_points(self.robots, "realistic")
        self.assertEqual({p.arm for p in robots}, {"panda"})
        self.assertEqual({p.arm for p in planar}, {"rigid", "flexible"})
        for p in planar + robots:
            cells = rows[(p.arm, p.detector)]
            if p.scale is None:
                continue
            self.assertEqual(float(cells[2]), p.scale)
            self.assertEqual(cells[3], f"{p.fa_count} / {p.fa_hours:.2f} h")
            self.assertEqual(cells[4], f"{p.p_detect:.2f}")
        # The robot's steps of 8–12 N are found by the GLR (the two draws on link 2).
        glr = next(p for p in robots if p.detector == "momentum_glr")
        if glr.p_detect is None:
            self.fail("momentum_glr: no P_d")
        self.assertGreaterEqual(glr.p_detect, 0.5)

    def test_every_detector_on_each_force_profile(self) -> None:
        # The table per profile: the planar arms' profiles and the Panda's step, push on the move,
        # push while holding still (push_still) and clamp; a cell per arm x detector x profile of its sweep,
        # as summary.json's per_profile has it.
        with open(self.out, encoding="utf-8") as f:
            text = f.read()
        self.assertIn("## Every detector on each force profile at 1 false alarm per hour", text)
        table = text.split("## Every detector on each force profile at 1 false alarm per hour")[1]
        lines = [line for line in table.splitlines() if line.startswith("| ")]
        header = [c.strip() for c in lines[0].strip("|").split("|")]
        self.assertEqual(header[:3], ["arm", "sensor", "detector"])
        self.assertEqual(header[3:], ["step", "half_sine", "obstacle", "push", "push_still", "clamp"])
        cells = {}
        for line in lines[1:]:
            c = [x.strip() for x in line.strip("|").split("|")]
            self.assertEqual(len(c), len(header), line)
            cells[(c[0], c[2])] = dict(zip(header[3:], c[3:]))
        points = robots_report.profile_points(self.planar, "realistic") + robots_report.profile_points(
            self.robots, "realistic"
        )
        self.assertEqual({p.profile for p in points if p.arm == "panda"}, {"step", "push", "push_still", "clamp"})
        for p in points:
            cell = cells[(p.arm, p.detector)][p.profile]
            self.assertTrue(cell.startswith(f"{p.stats.p_detect:.2f} · "), (p, cell))
        self.assertEqual(cells[("panda", "momentum_glr")]["obstacle"], "")  # the robots sweep has none

    def test_best_detector_has_the_lowest_ratio_among_those_that_detect(self) -> None:
        for group in (
            robots_report.operating_points(self.planar, "realistic"),
            robots_report.operating_points(self.robots, "realistic"),
        ):
            for arm in {p.arm for p in group}:
                points = [p for p in group if p.arm == arm]
                b = robots_report.best(points)
                eligible = [
                    p
                    for p in points
                    if p.p_detect is not None
                    and p.p_detect >= 0.5
                    and p.ratio_median is not None
                    and not math.isinf(p.ratio_median)
                ]
                if not eligible:
                    self.assertIsNone(b)
                    continue
                if b is None:
                    self.fail(f"{arm}: no best detector among {len(eligible)} that detect")
                self.assertEqual(b.ratio_median, min(p.ratio_median for p in eligible if p.ratio_median is not None))

    def test_a_sweep_without_the_sensor_is_an_error(self) -> None:
        self.assertEqual(
            robots_report.main(
                ["--planar", self.planar, "--robots", self.robots, "--sensor", "low_cost", "--out", self.out + ".x"]
            ),
            1,
        )
        self.assertFalse(os.path.exists(self.out + ".x"))


if __name__ == "__main__":
    unittest.main()
