"""No tool destroys data (docs/reference/safety.md): each case here is a way
an output could replace a file a user needs, and each must leave it as it was.

- a `cdi-run closed-loop` re-run that fails keeps the previous run's log and
  key; its own recording goes to <log>.failed.lcm, with its key;
- an operator's installed key given as the run's own key path is refused and kept;
- `cdi-plot --out` over the log's key (or the --truth log's) is refused, and so is a
  replay's output over the input log's key;
- a robot file whose name holds ", " is still protected from `cdi-import --out`;
- `cdi-sweep --force` removes only the files cdi wrote into the folder;
- recorded data that shapes a threshold or a figure is authenticated, or the
  waiver is explicit: `cdi-calibrate --log` and `cdi-plot` refuse a log with
  no key unless --insecure, and `cdi-plot` refuses events that fail
  authentication unless --allow-damaged, naming what it left out.
"""

import hashlib
import os
import shutil
import subprocess
import sys
import unittest

import support
from cdi_tools import auth, paths

CDI_RUN = os.path.join(paths.REPO, "apps", "cdi-run", "cdi-run")
PLOT = os.path.join(paths.REPO, ".venv", "bin", "cdi-plot")
RIGID = "config/arms/rigid_2link.yaml"
FREE = "config/scenarios/free_motion.yaml"


def digest(path: str) -> str:
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def scenario_with_duration(path: str, duration: str) -> str:
    """A copy of config/scenarios/free_motion.yaml with another duration."""
    with open(paths.config(FREE)) as f:
        lines = [f"duration: {duration}\n" if line.startswith("duration:") else line for line in f]
    with open(path, "w") as f:
        f.writelines(lines)
    return path


def closed_loop(out: str, port: int, *args: str) -> "subprocess.CompletedProcess[str]":
    return subprocess.run(
        [sys.executable, CDI_RUN, "closed-loop", "--out", out, "--lcm-url", support.url(port), *args],
        capture_output=True,
        text=True,
        timeout=300,
    )


class DataLoss(unittest.TestCase):
    dir = ""
    log = ""

    @classmethod
    def setUpClass(cls) -> None:
        support.require_private_netns()
        cls.dir = support.out_dir("dataloss")
        short = scenario_with_duration(os.path.join(cls.dir, "short.yaml"), "1.0")
        r = closed_loop(cls.dir, 17790, "--scenario", short)
        assert r.returncode == 0, r.stderr
        cls.log = os.path.join(cls.dir, "closed_loop_rigid_2link.lcm")
        assert os.path.exists(cls.log + ".key"), os.listdir(cls.dir)

    def test_a_failed_rerun_keeps_the_previous_log_and_key(self) -> None:
        d = support.out_dir("rerun")
        for name in ("closed_loop_rigid_2link.lcm", "closed_loop_rigid_2link.lcm.key"):
            shutil.copy2(os.path.join(self.dir, name), d)
        log = os.path.join(d, "closed_loop_rigid_2link.lcm")
        before = (digest(log), digest(log + ".key"))
        bad = scenario_with_duration(os.path.join(d, "bad.yaml"), "-1")
        r = closed_loop(d, 17791, "--scenario", bad)
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertEqual((digest(log), digest(log + ".key")), before, "a failed run replaced the previous result")
        failed = os.path.join(d, "closed_loop_rigid_2link.failed.lcm")
        self.assertIn(f"the failed run's recording is kept in {failed}", r.stderr)
        self.assertTrue(os.path.exists(failed + ".key"), os.listdir(d))
        self.assertEqual([n for n in os.listdir(d) if n.startswith(".")], [], "a temporary file was left")

    def test_an_installed_key_at_the_runs_key_path_is_refused_and_kept(self) -> None:
        d = support.out_dir("installedkey")
        installed = auth.write_key_file(os.path.join(d, "closed_loop_rigid_2link.lcm.key"))
        before = digest(installed)
        r = closed_loop(d, 17792, "--scenario", paths.config(FREE), "--key-file", installed)
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("is the run's own output", r.stderr)
        self.assertEqual(digest(installed), before)
        self.assertEqual(sorted(os.listdir(d)), ["closed_loop_rigid_2link.lcm.key"])

    def test_a_plot_over_a_logs_key_is_refused(self) -> None:
        key = self.log + ".key"
        before = digest(key)
        for extra in ([], ["--truth", self.log]):
            r = subprocess.run([PLOT, self.log, "--out", key, *extra], capture_output=True, text=True, timeout=120)
            self.assertEqual(r.returncode, 1, r.stderr)
            self.assertIn("is the same file as the input", r.stderr)
            self.assertEqual(digest(key), before)
        other = os.path.join(support.out_dir("plotkey"), "other.lcm")
        shutil.copy2(self.log, other)
        shutil.copy2(key, other + ".key")
        r = subprocess.run(
            [PLOT, other, "--truth", self.log, "--out", key], capture_output=True, text=True, timeout=120
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertEqual(digest(key), before)

    def test_a_replay_over_its_input_logs_key_is_refused(self) -> None:
        key = self.log + ".key"
        before = digest(key)
        r = subprocess.run(
            [
                paths.app("cdi-observer"),
                "--arm",
                paths.config(RIGID),
                "--observer",
                paths.config("config/observers/first_order.yaml"),
                "--input-url",
                f"file://{self.log}?speed=0",
                "--lcm-url",
                f"file://{key}?mode=w",
                "--insecure",
            ],
            capture_output=True,
            text=True,
            timeout=120,
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("is the same file as the input", r.stderr)
        self.assertEqual(digest(key), before)

    def test_a_robot_file_named_with_a_comma_is_protected(self) -> None:
        d = support.out_dir("commarobot")
        base = os.path.join(d, "base, v2.yaml")
        with open(paths.config("config/robots/panda.yaml")) as f:
            text = f.read()
        with open(base, "w") as f:
            f.write(text)
        child = os.path.join(d, "child.yaml")
        with open(child, "w") as f:
            f.write(f'extends: "{base}"\n')
        before = digest(base)
        csv = os.path.join(d, "rec.csv")
        with open(csv, "w") as f:
            f.write("t [s]," + ",".join(f"q{j} [rad],qd{j} [rad/s],tau{j} [N*m]" for j in range(1, 8)) + "\n")
            for k in range(3):
                f.write(f"{k * 0.001}," + ",".join("0,0,0" for _ in range(7)) + "\n")
        r = subprocess.run(
            [paths.app("cdi-import"), csv, "--arm", child, "--out", base, "--insecure"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertIn("is the same file as the input", r.stderr)
        self.assertEqual(digest(base), before)

    def test_force_removes_only_what_cdi_wrote(self) -> None:
        d = support.out_dir("force")
        theirs = {"notes.png": b"a user's picture", "report.md": b"a user's notes"}
        for name, data in theirs.items():
            with open(os.path.join(d, name), "wb") as f:
                f.write(data)
        with open(os.path.join(d, "manifest.txt"), "w") as f:
            f.write("sweep_name another\n")
        with open(os.path.join(d, "rows.csv"), "w") as f:
            f.write("old rows\n")
        with open(os.path.join(d, "sweep_rigid_ideal.png"), "wb") as f:
            f.write(b"cdi's old plot")
        with open(os.path.join(d, "outputs.txt"), "w") as f:
            f.write("sweep_rigid_ideal.png\n")
        sweep = paths.config("test/integration/micro_sweep.yaml")
        refused = subprocess.run([paths.app("cdi-sweep"), sweep, "--out", d, "--quiet"], capture_output=True, text=True)
        self.assertEqual(refused.returncode, 1, refused.stderr)
        self.assertIn("give --force", refused.stderr)
        r = subprocess.run(
            [paths.app("cdi-sweep"), sweep, "--out", d, "--force", "--quiet", "--shard", "49/50"],
            capture_output=True,
            text=True,
            timeout=600,
        )
        self.assertEqual(r.returncode, 0, r.stderr)
        for name, data in theirs.items():
            with open(os.path.join(d, name), "rb") as f:
                self.assertEqual(f.read(), data, f"--force removed {name}, which cdi never wrote")
        self.assertFalse(os.path.exists(os.path.join(d, "sweep_rigid_ideal.png")))
        self.assertFalse(os.path.exists(os.path.join(d, "rows.csv")))

    def test_calibration_from_a_log_without_a_key_needs_insecure(self) -> None:
        out = os.path.join(support.out_dir("calkey"), "th.yaml")
        argv = [
            paths.app("cdi-calibrate"),
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config("config/observers/first_order.yaml"),
            "--log",
            self.log,
            "--out",
            out,
            "--settle",
            "0.2",
        ]
        r = subprocess.run(argv, capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("--log: expected --key-file FILE", r.stderr)
        self.assertFalse(os.path.exists(out))
        r = subprocess.run(argv + ["--insecure"], capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("WARNING: --insecure", r.stderr)
        r = subprocess.run(argv + ["--key-file", self.log + ".key"], capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertNotIn("WARNING", r.stderr)

    def test_a_plot_authenticates_its_log(self) -> None:
        d = support.out_dir("plotauth")
        bare = os.path.join(d, "bare.lcm")
        shutil.copy2(self.log, bare)  # the same log without its key beside it
        png = os.path.join(d, "out.png")
        r = subprocess.run([PLOT, bare, "--out", png], capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("no key to authenticate it", r.stderr)
        self.assertFalse(os.path.exists(png))
        r = subprocess.run([PLOT, bare, "--out", png, "--insecure"], capture_output=True, text=True, timeout=120)
        self.assertIn("is not authenticated (--insecure)", r.stderr)
        # With another run's key nothing authenticates: refused, then plotted with what is left, named.
        wrong = auth.write_key_file(os.path.join(d, "wrong.key"))
        r = subprocess.run([PLOT, bare, "--out", png, "--key-file", wrong], capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 4, r.stderr)
        self.assertIn("failed authentication and are left out", r.stderr)


if __name__ == "__main__":
    unittest.main()
