"""Inputs that were accepted, or refused, for the wrong reason
(docs/reference/safety.md), each with the tool as a user runs it:

- an unsigned log of `cdi-import --insecure` replays and calibrates with
  --insecure (it was refused as corrupt);
- the same recording given twice to `cdi-calibrate --log` is refused;
- `cdi-reference` runs a robot file as it runs a planar arm;
- a recording imports at its own rate, found from its rows; one with many
  gaps (lost rows) is a warning on stderr naming the longest;
- an empty log given to a replay is named as such (exit 5), not in liblcm's words;
- relative paths given to `cdi-run closed-loop` are the working directory's.
"""

import json
import math
import os
import subprocess
import sys
import unittest

import support
from cdi_tools import logs, paths

CDI_RUN = os.path.join(paths.REPO, "apps", "cdi-run", "cdi-run")
RIGID = paths.config("config/arms/rigid_2link.yaml")
OBSERVER = paths.config("config/observers/first_order.yaml")


def free_motion_csv(path: str, rows: int = 3000, rate: float = 1000.0) -> str:
    """A collision-free recording of the rigid planar arm, 1 kHz: a slow
    sinusoid, torques from gravity alone (the observer's residual stays near
    zero: what matters here is that the tools accept the file)."""
    with open(path, "w") as f:
        f.write("t [s],q1 [rad],q2 [rad],qd1 [rad/s],qd2 [rad/s],tau1 [N*m],tau2 [N*m]\n")
        for k in range(rows):
            t = k / rate
            q = 0.3 * math.sin(t)
            qd = 0.3 * math.cos(t)
            f.write(f"{t:.6f},{q:.9f},{q:.9f},{qd:.9f},{qd:.9f},0,0\n")
    return path


class InputDefects(unittest.TestCase):
    dir = ""
    unsigned_log = ""

    @classmethod
    def setUpClass(cls) -> None:
        cls.dir = support.out_dir("inputdefects")
        csv = free_motion_csv(os.path.join(cls.dir, "free.csv"))
        cls.unsigned_log = os.path.join(cls.dir, "free.lcm")
        r = subprocess.run(
            [paths.app("cdi-import"), csv, "--arm", RIGID, "--out", cls.unsigned_log, "--insecure"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert r.returncode == 0, r.stderr

    def test_an_unsigned_import_replays_and_calibrates_with_insecure(self) -> None:
        th = os.path.join(self.dir, "th.yaml")
        argv = [paths.app("cdi-calibrate"), "--arm", RIGID, "--observer", OBSERVER, "--log", self.unsigned_log]
        r = subprocess.run(argv + ["--out", th, "--insecure"], capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        out = os.path.join(self.dir, "replay.lcm")
        r = subprocess.run(
            [
                paths.app("cdi-observer"),
                "--arm",
                RIGID,
                "--observer",
                OBSERVER,
                "--threshold",
                th,
                "--insecure",
                "--input-url",
                f"file://{self.unsigned_log}?speed=0",
                "--lcm-url",
                f"file://{out}?mode=w",
            ],
            capture_output=True,
            text=True,
            timeout=120,
        )
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.exists(out))

    def test_a_recording_imports_at_its_rate_and_gaps_are_said_on_stderr(self) -> None:
        csv = free_motion_csv(os.path.join(self.dir, "at700.csv"), rows=700, rate=700.0)
        argv = [paths.app("cdi-import"), csv, "--arm", RIGID, "--out", csv + ".lcm", "--insecure"]
        r = subprocess.run(argv, capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("sample times: 700 Hz nominal (the median interval", r.stdout)
        self.assertNotIn("gaps (>", r.stderr)
        self.assertTrue(all(m.control_period == 1 / 700 for m in logs.messages(logs.read(csv + ".lcm"), "ARM_STATE")))
        # 1 kHz with 3 rows lost after every 20th (a lossy link): 13 % of the
        # intervals are gaps of 4 ms, above the 1 % that is said.
        lossy = os.path.join(self.dir, "lossy.csv")
        with open(free_motion_csv(os.path.join(self.dir, "whole.csv"), rows=2000)) as f:
            lines = f.readlines()
        with open(lossy, "w") as f:
            f.writelines(lines[:1] + [line for k, line in enumerate(lines[1:]) if k % 23 < 20])
        r = subprocess.run(
            argv[:1] + [lossy] + argv[2:4] + ["--out", lossy + ".lcm", "--insecure"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("sample times: 1000 Hz nominal", r.stdout)
        self.assertIn("WARNING", r.stderr)
        self.assertIn("intervals are gaps (> 1.5 periods of 1000 Hz), the longest 0.004 s", r.stderr)

    def test_an_empty_log_is_named_and_rejected(self) -> None:
        empty = os.path.join(self.dir, "empty.lcm")
        open(empty, "wb").close()
        th = os.path.join(self.dir, "th.yaml")
        if not os.path.exists(th):
            self.test_an_unsigned_import_replays_and_calibrates_with_insecure()
        r = subprocess.run(
            [paths.app("cdi-observer"), "--arm", RIGID, "--observer", OBSERVER, "--threshold", th, "--insecure"]
            + ["--input-url", f"file://{empty}?speed=0", "--lcm-url", f"file://{empty}.out?mode=w"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        self.assertEqual(r.returncode, 5, r.stderr)
        self.assertIn("an empty log (0 events, 0 bytes)", r.stderr)
        self.assertNotIn("Failed to read first event", r.stderr)
        self.assertFalse(os.path.exists(empty + ".out"))

    def test_the_same_recording_twice_is_refused(self) -> None:
        link = os.path.join(self.dir, "free_again.lcm")
        if not os.path.exists(link):
            os.link(self.unsigned_log, link)
        th = os.path.join(self.dir, "th_twice.yaml")
        for second in (self.unsigned_log, link):
            r = subprocess.run(
                [paths.app("cdi-calibrate"), "--arm", RIGID, "--observer", OBSERVER, "--insecure"]
                + ["--log", self.unsigned_log, "--log", second, "--out", th],
                capture_output=True,
                text=True,
                timeout=120,
            )
            self.assertEqual(r.returncode, 1, r.stderr)
            self.assertIn("expected each recording once", r.stderr)
            self.assertFalse(os.path.exists(th))

    def test_cdi_reference_runs_a_robot(self) -> None:
        # The shipped Panda scenario cut to 1.2 s, its force moved to 0.6 s.
        with open(paths.config("config/scenarios/panda_link4.yaml")) as f:
            text = f.read().replace("duration: 4.0", "duration: 1.2").replace("onset: 2.6", "onset: 0.6")
        scenario = os.path.join(self.dir, "panda_short.yaml")
        with open(scenario, "w") as f:
            f.write(text)
        out = os.path.join(self.dir, "reference.json")
        r = subprocess.run(
            [
                paths.app("cdi-reference"),
                "--arm",
                paths.config("config/robots/panda.yaml"),
                "--scenario",
                scenario,
                "--controller",
                paths.config("config/controllers/robot_tracking.yaml"),
                "--observer",
                paths.config("config/observers/first_order.yaml"),
                paths.config("config/observers/second_order.yaml"),
                "--json",
                out,
            ],
            capture_output=True,
            text=True,
            timeout=300,
        )
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out) as f:
            figures = json.load(f)
        self.assertEqual(figures["arm"], "panda")
        # Simbody against CVODE, torque held per period: the plant's claim (simbody_chain.h).
        self.assertLess(figures["plant_max_angle_difference_rad"], 1e-6)
        for o in figures["observers"]:
            self.assertLess(o["discrete_max_difference_Nm"], o["discrete_bound_Nm"], o)
        help_text = subprocess.run([paths.app("cdi-reference"), "--help"], capture_output=True, text=True).stdout
        self.assertIn("config/robots/", help_text)

    def test_cdi_run_reads_relative_paths_from_the_working_directory(self) -> None:
        support.require_private_netns()
        here = support.out_dir("relative")
        with open(paths.config("config/scenarios/free_motion.yaml")) as f:
            lines = ["duration: 0.5\n" if line.startswith("duration:") else line for line in f]
        with open(os.path.join(here, "mine.yaml"), "w") as f:
            f.writelines(lines)
        r = subprocess.run(
            [sys.executable, CDI_RUN, "closed-loop", "--out", "out", "--scenario", "mine.yaml"]
            + ["--lcm-url", support.url(17793)],
            capture_output=True,
            text=True,
            timeout=300,
            cwd=here,
        )
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.exists(os.path.join(here, "out", "closed_loop_rigid_2link.lcm")))
        # A relative path that names no file there is an error naming it, not a file of the repository.
        r = subprocess.run(
            [sys.executable, CDI_RUN, "closed-loop", "--out", "out2", "--scenario", "config/scenarios/free_motion.yaml"]
            + ["--lcm-url", support.url(17794)],
            capture_output=True,
            text=True,
            timeout=300,
            cwd=here,
        )
        self.assertNotEqual(r.returncode, 0)
        self.assertIn(os.path.join(here, "config/scenarios/free_motion.yaml"), r.stderr)


if __name__ == "__main__":
    unittest.main()
