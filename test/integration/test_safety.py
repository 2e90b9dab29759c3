"""Nothing lost, nothing silently wrong (docs/reference/safety.md): every
tool refuses what it cannot use, says why and exits non-zero, and never
destroys data:
- a replay whose output is its input is refused and the input is intact;
- a full disk (a small tmpfs mounted in a private mount namespace, and
  /dev/full) makes cdi-calibrate, cdi-import and a replay fail naming the
  path, with the previous output intact and no 0-byte file;
- a replay of another arm's log (flexible vs rigid, 3 joints vs 2, a
  robot's 7 joints vs 6) is an error saying expected vs found; a replay that
  accepts nothing (no ARM_STATE, a wrong --prefix) or rejects more than
  --max-rejected-fraction exits 5 with the counts, and so do a calibration
  and an import that accept nothing; a failed replay leaves its output as
  it was;
- an output that is one of the run's inputs (threshold, key file, arm,
  a robot's URDF) is refused by the replay, cdi-import and cdi-calibrate;
- cdi-reference --json, cdi-plant --latency-out and cdi-sweep --emit-case
  write through the one writer (refusals, `replacing` notices, nothing
  written by a failed run);
- cdi-import names a BOM, ';' and tab separators and refuses hex cells,
  and range-checks --force-point.
The logs are made here (cdi-import of a synthetic recording, or states
signed by hand with cdi_tools.auth), not by a live run: no network is
needed. Every tool that reads or writes a log gets the test's bus key."""

import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest
from collections.abc import Iterable, Sequence
from typing import Any

import lcm

from cdi_tools import auth, paths

import cdi

RIGID = "config/arms/rigid_2link.yaml"
PANDA = "config/robots/panda.yaml"
UR5 = "config/robots/ur5.yaml"
FLEXIBLE = "config/arms/flexible_2link.yaml"
SECOND = "config/observers/second_order.yaml"
REJECTED = 5  # ExitCode::kRejected (common/include/cdi/common/exit_codes.h)
NOT_ARMED = 7  # ExitCode::kNotArmed
KEY = ""  # the bus key every log of the test is signed with (Safety.setUpClass)
KEYED = ("cdi-import", "cdi-observer")  # they refuse to run without --key-file (or --insecure)


def app(name: str, *args: object, key: str | None = None, **kw: Any) -> "subprocess.CompletedProcess[str]":
    """Runs a cdi app; the keyed ones get --key-file `key` (default: KEY)."""
    argv = [paths.app(name), *map(str, args)]
    if name in KEYED and "--help" not in args:
        argv += ["--key-file", key or KEY]
    # Calibration from recordings verifies them (or is told --insecure).
    if name == "cdi-calibrate" and "--log" in args and "--key-file" not in args and "--insecure" not in args:
        argv += ["--key-file", key or KEY]
    return subprocess.run(argv, capture_output=True, text=True, timeout=120, **kw)


def write_csv(
    path: str,
    rows: int = 2500,
    flexible: bool = False,
    header_extra: Sequence[str] | None = None,
    sep: str = ",",
    prefix_bytes: bytes = b"",
) -> None:
    """A smooth 2-link motion sampled at 1 kHz (values only need to be valid)."""
    header = ["t [s]", "q1 [rad]", "q2 [rad]", "qd1 [rad/s]", "qd2 [rad/s]", "tau1 [N*m]", "tau2 [N*m]"]
    if flexible:
        header += ["theta1 [rad]", "theta2 [rad]", "thetad1 [rad/s]", "thetad2 [rad/s]"]
    lines = [sep.join(header)]
    for k in range(rows):
        t = k * 1e-3
        q = [0.5 * math.sin(t), 0.3 * math.cos(t)]
        qd = [0.5 * math.cos(t), -0.3 * math.sin(t)]
        row = [t, *q, *qd, 1.0 + q[0], 0.5 + q[1]]
        if flexible:
            row += [*q, *qd]
        lines.append(sep.join(f"{v:.17g}" for v in row))
    with open(path, "wb") as f:
        f.write(prefix_bytes + ("\n".join(lines) + "\n").encode())


def write_robot_csv(path: str, joints: int, rows: int = 2500) -> None:
    """A smooth motion of a `joints`-joint robot at 1 kHz, within the Panda's
    and the UR5's joint ranges (the Panda's joint 4 about -1.5 rad)."""
    header = (
        ["t [s]"]
        + [f"q{j} [rad]" for j in range(1, joints + 1)]
        + [f"qd{j} [rad/s]" for j in range(1, joints + 1)]
        + [f"tau{j} [N*m]" for j in range(1, joints + 1)]
    )
    lines = [",".join(header)]
    for k in range(rows):
        t = k * 1e-3
        q = [(-1.5 if j == 3 else 0.3) + 0.2 * math.sin(t + j) for j in range(joints)]
        qd = [0.2 * math.cos(t + j) for j in range(joints)]
        lines.append(",".join(f"{v:.17g}" for v in [t, *q, *qd, *(1.0 + 0.1 * j for j in range(joints))]))
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def state_log(
    path: str, joints: int, arm_kind: int, channel: str = "ARM_STATE", steps: int = 50, nonfinite: Iterable[int] = ()
) -> None:
    """An lcm-logger-format log of ARM_STATE messages signed with KEY as the
    plant; the steps in `nonfinite` carry a NaN angle (rejected, counted)."""
    log = lcm.EventLog(path, "w", overwrite=True)
    signer = auth.Signer(auth.load_key_file(KEY), "plant")
    for k in range(steps):
        m = cdi.arm_state_t()
        m.utime, m.step, m.sim_time, m.control_period = k * 1000, k, k * 1e-3, 1e-3
        m.arm_kind = arm_kind
        m.plant_mode = m.PLANT_DONE if k == steps - 1 else m.PLANT_RUNNING
        m.num_joints = joints
        m.q = [math.nan if k in nonfinite else 0.0] + [0.0] * (joints - 1)
        m.qd = m.theta = m.thetad = [0.0] * joints
        m.tau_motor = m.tau_elastic = [0.0] * joints
        log.write_event(k * 1000, channel, signer.sign(channel, m.encode()))
    log.close()


def truth_log(path: str, joints: int, steps: int = 50) -> None:
    """A log of GROUND_TRUTH alone (no ARM_STATE), signed with KEY as the plant."""
    log = lcm.EventLog(path, "w", overwrite=True)
    signer = auth.Signer(auth.load_key_file(KEY), "plant")
    for k in range(steps):
        m = cdi.ground_truth_t()
        m.utime, m.step, m.sim_time, m.num_joints = k * 1000, k, k * 1e-3, joints
        m.q = m.qd = m.theta = m.thetad = m.tau_motor = m.tau_elastic = m.tau_ext = [0.0] * joints
        m.energy, m.in_contact, m.num_forces, m.forces = 0.0, False, 0, []
        log.write_event(k * 1000, "GROUND_TRUTH", signer.sign("GROUND_TRUTH", m.encode()))
    log.close()


def read(path: str) -> bytes:
    with open(path, "rb") as f:
        return f.read()


def can_mount() -> bool:
    return (
        shutil.which("unshare") is not None
        and os.geteuid() == 0
        and subprocess.run(["unshare", "-m", "true"], capture_output=True).returncode == 0
    )


def in_small_tmpfs(mnt: str, script: str) -> "subprocess.CompletedProcess[str]":
    """Runs a shell script with a 32 KiB tmpfs on `mnt`, in a private mount namespace."""
    return subprocess.run(
        ["unshare", "-m", "sh", "-c", f"mount --make-rprivate / && mount -t tmpfs -o size=32k tmpfs {mnt} && {script}"],
        capture_output=True,
        text=True,
        timeout=300,
    )


class Safety(unittest.TestCase):
    # set by setUpClass
    dir: str
    csv: str
    log: str
    th: str
    robot_log: dict[str, str]
    robot_th: dict[str, str]

    @classmethod
    def setUpClass(cls) -> None:
        global KEY
        cls.dir = tempfile.mkdtemp(prefix="cdi-safety-")
        KEY = auth.write_key_file(os.path.join(cls.dir, "bus.key"))
        cls.csv = os.path.join(cls.dir, "rec.csv")
        write_csv(cls.csv)
        cls.log = os.path.join(cls.dir, "rec.lcm")
        r = app("cdi-import", cls.csv, "--arm", paths.config(RIGID), "--out", cls.log)
        assert r.returncode == 0, r.stderr
        cls.th = os.path.join(cls.dir, "th.yaml")
        r = app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--log",
            cls.log,
            "--out",
            cls.th,
        )
        assert r.returncode == 0, r.stderr
        # Two robots' recordings (7 and 6 joints) and thresholds calibrated from them.
        cls.robot_log, cls.robot_th = {}, {}
        for arm, joints in ((PANDA, 7), (UR5, 6)):
            name = os.path.splitext(os.path.basename(arm))[0]
            csv_path = os.path.join(cls.dir, f"{name}.csv")
            write_robot_csv(csv_path, joints)
            cls.robot_log[arm] = os.path.join(cls.dir, f"{name}.lcm")
            r = app("cdi-import", csv_path, "--arm", paths.config(arm), "--out", cls.robot_log[arm])
            assert r.returncode == 0, r.stderr
            cls.robot_th[arm] = os.path.join(cls.dir, f"th_{name}.yaml")
            r = app(
                "cdi-calibrate",
                "--arm",
                paths.config(arm),
                "--observer",
                paths.config(SECOND),
                "--log",
                cls.robot_log[arm],
                "--key-file",
                KEY,
                "--out",
                cls.robot_th[arm],
            )
            assert r.returncode == 0, r.stderr

    def replay(
        self,
        log: str,
        out: str,
        arm: str = RIGID,
        extra: Sequence[str] = (),
        threshold: str | None = None,
        key: str | None = None,
        observer: str = SECOND,
    ) -> "subprocess.CompletedProcess[str]":
        return app(
            "cdi-observer",
            "--arm",
            paths.config(arm),
            "--observer",
            paths.config(observer),
            "--threshold",
            threshold or self.th,
            "--input-url",
            f"file://{log}?speed=0",
            "--lcm-url",
            f"file://{out}?mode=w",
            *extra,
            key=key,
        )

    def copy(self, source: str, name: str) -> str:
        """A copy of `source` in the test's folder (an input the test may lose)."""
        path = os.path.join(self.dir, name)
        shutil.copyfile(source, path)
        return path

    def assert_refused_as_input(self, r: "subprocess.CompletedProcess[str]", path: str, before: bytes) -> None:
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn(f"{path}: is the same file as the input", r.stderr)
        self.assertEqual(read(path), before)
        self.assertEqual([n for n in os.listdir(self.dir) if ".tmp-" in n], [])

    def test_a_failed_replay_leaves_its_output_as_it_was(self) -> None:
        # Exit 1 (another arm's log) and 5 (nothing accepted; too many
        # rejected) write nothing: the previous output stays, whole.
        flex_csv, flex_log = os.path.join(self.dir, "flex_keep.csv"), os.path.join(self.dir, "flex_keep.lcm")
        write_csv(flex_csv, flexible=True)
        self.assertEqual(app("cdi-import", flex_csv, "--arm", paths.config(FLEXIBLE), "--out", flex_log).returncode, 0)
        other = os.path.join(self.dir, "keep_other_prefix.lcm")
        state_log(other, 2, cdi.arm_state_t.RIGID, channel="LAB_ARM_STATE")
        noisy = os.path.join(self.dir, "keep_noisy.lcm")
        state_log(noisy, 2, cdi.arm_state_t.RIGID, nonfinite=range(10, 20))
        out = os.path.join(self.dir, "kept.lcm")
        for log, code in ((flex_log, 1), (other, REJECTED), (noisy, REJECTED)):
            with self.subTest(os.path.basename(log)):
                with open(out, "wb") as f:
                    f.write(b"previous")
                r = self.replay(log, out)
                self.assertEqual(r.returncode, code, r.stderr)
                self.assertEqual(read(out), b"previous")
                self.assertNotIn("replacing", r.stderr)
                self.assertIn(f"{out}: not written (exit {code}), the existing file is untouched", r.stderr)
                self.assertEqual([n for n in os.listdir(self.dir) if ".tmp-" in n], [])
        absent = os.path.join(self.dir, "never.lcm")
        r = self.replay(other, absent)
        self.assertEqual(r.returncode, REJECTED, r.stderr)
        self.assertFalse(os.path.exists(absent))

    def test_a_replay_rejecting_more_than_the_fraction_exits_5_with_counts(self) -> None:
        noisy = os.path.join(self.dir, "noisy.lcm")
        state_log(noisy, 2, cdi.arm_state_t.RIGID, nonfinite=range(10, 20))  # 10 of 50 states: a NaN angle
        out = os.path.join(self.dir, "noisy_replay.lcm")
        r = self.replay(noisy, out)  # the default --max-rejected-fraction 0.01
        self.assertEqual(r.returncode, REJECTED, r.stderr)
        self.assertIn(
            "40 ARM_STATE accepted on 'ARM_STATE', 10 rejected (decode 0, size 0, nonfinite 10, sequence 0", r.stderr
        )
        self.assertIn("expected at most 0.01", r.stderr)
        self.assertFalse(os.path.exists(out))
        # 10/50 = 0.2 rejected; 50 states end before the threshold's settle (armed on none of them: exit 7)
        r = self.replay(noisy, out, extra=["--max-rejected-fraction", "0.25"])
        self.assertEqual(r.returncode, NOT_ARMED, r.stderr)
        self.assertIn("no sample after the threshold's settle (1.5 s)", r.stderr)
        self.assertTrue(os.path.getsize(out) > 0)  # written: the replay ran
        r = self.replay(noisy, out, extra=["--max-rejected-fraction", "0.25", "--min-armed-fraction", "0"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.getsize(out) > 0)

    def test_a_log_without_arm_state_is_rejected_by_replay_and_calibration(self) -> None:
        truth = os.path.join(self.dir, "truth_only.lcm")
        truth_log(truth, 2)
        out = os.path.join(self.dir, "truth_replay.lcm")
        r = self.replay(truth, out)
        self.assertEqual(r.returncode, REJECTED, r.stderr)
        self.assertIn("0 ARM_STATE accepted on 'ARM_STATE', 0 rejected", r.stderr)
        self.assertFalse(os.path.exists(out))
        th = os.path.join(self.dir, "truth_th.yaml")
        r = app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--log",
            truth,
            "--key-file",
            KEY,
            "--out",
            th,
        )
        self.assertEqual(r.returncode, REJECTED, r.stderr)
        self.assertIn("0 ARM_STATE accepted on 'ARM_STATE', 50 events on other channels (GROUND_TRUTH)", r.stderr)
        self.assertIn("check --prefix", r.stderr)
        self.assertFalse(os.path.exists(th))
        # A wrong --prefix the same way.
        r = app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--log",
            self.log,
            "--key-file",
            KEY,
            "--prefix",
            "LAB_",
            "--out",
            th,
        )
        self.assertEqual(r.returncode, REJECTED, r.stderr)
        self.assertIn("0 ARM_STATE accepted on 'LAB_ARM_STATE', 2500 events on other channels (ARM_STATE)", r.stderr)
        self.assertFalse(os.path.exists(th))

    def test_an_import_that_accepts_nothing_exits_5_with_counts(self) -> None:
        header = os.path.join(self.dir, "header_only.csv")
        write_csv(header, rows=0)
        one = os.path.join(self.dir, "one_row.csv")
        write_csv(one, rows=1)
        for path, count in ((header, "0 rows"), (one, "1 row")):
            with self.subTest(os.path.basename(path)):
                out = path + ".lcm"
                r = app("cdi-import", path, "--arm", paths.config(RIGID), "--out", out)
                self.assertEqual(r.returncode, REJECTED, r.stderr)
                self.assertIn(f"{path}: {count} accepted after the header, 0 rejected", r.stderr)
                self.assertIn("expected at least 2 rows; nothing written", r.stderr)
                self.assertFalse(os.path.exists(out))

    def test_an_output_that_is_an_input_is_refused(self) -> None:
        key = self.copy(KEY, "copy.key")
        os.chmod(key, 0o600)
        cases = {
            "threshold": (self.copy(self.th, "copy_th.yaml"), lambda p: dict(threshold=p)),
            "observer": (self.copy(paths.config(SECOND), "copy_observer.yaml"), lambda p: dict(observer=p)),
            "arm": (self.copy(paths.config(RIGID), "copy_arm.yaml"), lambda p: dict(arm=p)),
            "faults": (
                self.copy(paths.config("config/faults/lossy_network.yaml"), "copy_faults.yaml"),
                lambda p: dict(extra=["--faults", p]),
            ),
            "permissions": (
                self.copy(paths.config("config/security/permissions.yaml"), "copy_permissions.yaml"),
                lambda p: dict(extra=["--permissions", p]),
            ),
            "key file": (key, lambda p: {}),
        }
        for name, (path, option) in cases.items():
            with self.subTest(f"replay onto its {name}"):
                before = read(path)
                r = self.replay(self.log, path, key=key, **option(path))
                self.assert_refused_as_input(r, path, before)
        # cdi-import: the key file, and a robot's URDF (a copy of the Panda's,
        # named by a copy of its robot file).
        before = read(key)
        r = app("cdi-import", self.csv, "--arm", paths.config(RIGID), "--out", key, key=key)
        self.assert_refused_as_input(r, key, before)
        with open(paths.config(PANDA)) as f:
            robot = f.read()
        urdf_line = next(line for line in robot.splitlines() if line.startswith("urdf:"))
        source_urdf = next(
            p
            for p in (
                os.path.join(d, "example-robot-data/robots/panda_description/urdf/panda.urdf")
                for d in self.package_path()
            )
            if os.path.exists(p)
        )
        urdf = self.copy(source_urdf, "copy_panda.urdf")
        robot_file = os.path.join(self.dir, "copy_panda.yaml")
        with open(robot_file, "w") as f:
            f.write(robot.replace(urdf_line, f"urdf: {urdf}"))
        before = read(urdf)
        r = app("cdi-import", self.robot_csv(), "--arm", robot_file, "--out", urdf)
        self.assert_refused_as_input(r, urdf, before)
        # cdi-calibrate: the key file.
        before = read(key)
        r = app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--log",
            self.log,
            "--key-file",
            key,
            "--out",
            key,
        )
        self.assert_refused_as_input(r, key, before)

    def package_path(self) -> list[str]:
        """Where the robots' package:// URDFs are (cdi/model/robot.h: the venv's cmeel.prefix/share)."""
        import glob

        return glob.glob(os.path.join(paths.REPO, ".venv", "lib", "python3*", "site-packages", "cmeel.prefix", "share"))

    def robot_csv(self) -> str:
        return os.path.join(self.dir, "panda.csv")

    def test_a_robots_threshold_and_log_are_refused_on_another_robot(self) -> None:
        out = os.path.join(self.dir, "robot_replay.lcm")
        # A threshold calibrated for the Panda, given with the UR5 (6 joints)
        # or the flexible Panda.
        r = self.replay(self.robot_log[PANDA], out, arm=UR5, threshold=self.robot_th[PANDA])
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn(
            f"{self.robot_th[PANDA]}: key 'identity.arm.joints': value '7': expected 6 (the --arm's "
            "joints): this threshold was calibrated for the rigid arm 'panda' with 7 joints",
            r.stderr,
        )
        r = self.replay(
            self.robot_log[PANDA], out, arm="config/robots/panda_flexible.yaml", threshold=self.robot_th[PANDA]
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("key 'identity.arm.name': value 'panda': expected 'panda_flexible'", r.stderr)
        # Each robot's own threshold, the other robot's log: 7 joints vs 6.
        r = self.replay(self.robot_log[PANDA], out, arm=UR5, threshold=self.robot_th[UR5])
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn(
            "ARM_STATE step 0 is from a rigid arm with 7 joints: expected the rigid arm 'ur5' with 6 joints", r.stderr
        )
        r = self.replay(self.robot_log[UR5], out, arm=PANDA, threshold=self.robot_th[PANDA])
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn(
            "ARM_STATE step 0 is from a rigid arm with 6 joints: expected the rigid arm 'panda' with 7 joints", r.stderr
        )
        self.assertFalse(os.path.exists(out))
        # Its own arm and threshold: accepted.
        r = self.replay(self.robot_log[PANDA], out, arm=PANDA, threshold=self.robot_th[PANDA])
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_force_point_is_range_checked(self) -> None:
        for value in ("nan", "inf", "1e300", "-11"):
            with self.subTest(value):
                out = os.path.join(self.dir, "force_point.lcm")
                r = app(
                    "cdi-import",
                    self.csv,
                    "--arm",
                    paths.config(RIGID),
                    "--out",
                    out,
                    "--force-link",
                    "2",
                    "--force-point",
                    value,
                    "0",
                )
                self.assertEqual(r.returncode, 64, r.stderr)  # ExitCode::kUsage
                self.assertIn(f"--force-point: value '{value}': expected a finite number in [-10, 10]", r.stderr)
                self.assertFalse(os.path.exists(out))

    def test_json_and_latency_files_go_through_the_writer(self) -> None:
        # cdi-reference --json: refused before the run, replaced with a notice.
        short = os.path.join(self.dir, "short_case_a.yaml")
        with open(paths.config("config/scenarios/paper_case_a.yaml")) as f:
            text = f.read()
        with open(short, "w") as f:
            f.write(re.sub(r"onset: [0-9.]+", "onset: 0.5", re.sub(r"(?m)^duration: .*$", "duration: 1.0", text)))
        arm = self.copy(paths.config(RIGID), "reference_arm.yaml")
        before = read(arm)
        reference = [
            "--arm",
            arm,
            "--scenario",
            short,
            "--controller",
            paths.config("config/controllers/tracking.yaml"),
            "--observer",
            paths.config(SECOND),
        ]
        r = app("cdi-reference", *reference, "--json", arm)
        self.assert_refused_as_input(r, arm, before)
        r = app("cdi-reference", *reference, "--json", "/dev/full")
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("/dev/full: not a regular file", r.stderr)
        self.assertNotIn("1. continuous", r.stdout)  # refused before the run
        js = os.path.join(self.dir, "reference.json")
        with open(js, "w") as f:
            f.write("previous")
        r = app("cdi-reference", *reference, "--json", js)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn(f"cdi-reference: replacing {js}", r.stderr)
        with open(js) as f:
            self.assertEqual(json.load(f)["arm"], "rigid_2link")
        # cdi-plant --latency-out: a plant alone on a file:// bus (no peer:
        # its command timeout brakes it, exit 3), a few steps.
        plant = [
            "--arm",
            arm,
            "--scenario",
            short,
            "--sensor",
            paths.config("config/sensors/ideal.yaml"),
            "--wait-for",
            "",
            "--duration",
            "0.02",
            "--command-timeout",
            "0.01",
            "--lcm-url",
            f"file://{os.path.join(self.dir, 'plant_bus.lcm')}?mode=w",
            "--key-file",
            KEY,
        ]
        before = read(short)
        r = app("cdi-plant", *plant, "--latency-out", short)
        self.assert_refused_as_input(r, short, before)
        r = app("cdi-plant", *plant, "--latency-out", "/dev/full")
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("/dev/full: not a regular file", r.stderr)
        # A braked run (no reaction answered: exit 3) is no result: the file stays.
        latency = os.path.join(self.dir, "latency.json")
        with open(latency, "w") as f:
            f.write("previous")
        r = app("cdi-plant", *plant, "--latency-out", latency)
        self.assertEqual(r.returncode, 3, r.stderr)
        self.assertIn(f"cdi-plant: {latency}: not written (exit 3), the existing file is untouched", r.stderr)
        self.assertEqual(read(latency), b"previous")
        self.assertEqual([n for n in os.listdir(self.dir) if ".tmp-" in n], [])

    def test_replay_onto_its_own_input_is_refused_and_the_input_kept(self) -> None:
        with open(self.log, "rb") as f:
            before = f.read()
        for spelling in (self.log, os.path.join(self.dir, ".", "rec.lcm")):
            r = self.replay(self.log, spelling)
            self.assertEqual(r.returncode, 1, r.stderr)
            self.assertIn("same file as the input", r.stderr)
        link = os.path.join(self.dir, "hardlink.lcm")
        os.link(self.log, link)
        r = self.replay(self.log, link)
        self.assertEqual(r.returncode, 1, r.stderr)
        with open(self.log, "rb") as f:
            self.assertEqual(f.read(), before)

    def test_replay_replaces_an_existing_output_and_says_so(self) -> None:
        out = os.path.join(self.dir, "again.lcm")
        self.assertEqual(self.replay(self.log, out).returncode, 0)
        r = self.replay(self.log, out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn(f"replacing {out}", r.stderr)
        self.assertEqual([n for n in os.listdir(self.dir) if ".tmp-" in n], [])

    def test_another_arms_log_is_an_error_naming_expected_and_found(self) -> None:
        flex_csv, flex_log = os.path.join(self.dir, "flex.csv"), os.path.join(self.dir, "flex.lcm")
        write_csv(flex_csv, flexible=True)
        self.assertEqual(app("cdi-import", flex_csv, "--arm", paths.config(FLEXIBLE), "--out", flex_log).returncode, 0)
        r = self.replay(flex_log, os.path.join(self.dir, "flex_replay.lcm"))
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("from a flexible arm with 2 joints: expected the rigid arm 'rigid_2link' with 2 joints", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "flex_replay.lcm")))  # a failed replay writes nothing
        three = os.path.join(self.dir, "three.lcm")
        state_log(three, 3, cdi.arm_state_t.RIGID)
        r = self.replay(three, os.path.join(self.dir, "three_replay.lcm"))
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("rigid arm with 3 joints: expected the rigid arm 'rigid_2link' with 2 joints", r.stderr)
        # Calibration from it refuses the same way.
        r = app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--log",
            flex_log,
            "--out",
            os.path.join(self.dir, "flex_th.yaml"),
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("from a flexible arm", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "flex_th.yaml")))

    def test_a_replay_that_accepts_nothing_exits_non_zero_with_counts(self) -> None:
        other = os.path.join(self.dir, "other_prefix.lcm")
        state_log(other, 2, cdi.arm_state_t.RIGID, channel="LAB_ARM_STATE")
        r = self.replay(other, os.path.join(self.dir, "none.lcm"))  # no --prefix LAB_
        self.assertEqual(r.returncode, REJECTED, r.stderr)
        self.assertIn("0 ARM_STATE accepted on 'ARM_STATE'", r.stderr)
        self.assertIn("check --prefix", r.stderr)
        r = self.replay(
            other, os.path.join(self.dir, "lab.lcm"), extra=["--prefix", "LAB_", "--min-armed-fraction", "0"]
        )
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_full_disk_fails_loudly_and_keeps_the_previous_output(self) -> None:
        if not can_mount():
            self.skipTest("needs root and unshare -m (a private mount namespace)")
        mnt = os.path.join(self.dir, "small")
        os.makedirs(mnt, exist_ok=True)
        big_csv = os.path.join(self.dir, "big.csv")
        write_csv(big_csv, rows=5000)
        calibrate = (
            f"{paths.app('cdi-calibrate')} --arm {paths.config(RIGID)} --observer {paths.config(SECOND)} "
            f"--log {self.log} --out {mnt}/th.yaml --key-file {KEY}"
        )
        cases = {
            "cdi-import": (
                f"{paths.app('cdi-import')} {big_csv} --arm {paths.config(RIGID)} --out {mnt}/out --key-file {KEY}"
            ),
            "replay": (
                f"{paths.app('cdi-observer')} --arm {paths.config(RIGID)} --observer {paths.config(SECOND)} "
                f"--threshold {self.th} --input-url 'file://{self.log}?speed=0' "
                f"--lcm-url 'file://{mnt}/out?mode=w' --key-file {KEY}"
            ),
            # The threshold file is small: fill the disk first.
            "cdi-calibrate": f"(dd if=/dev/zero of={mnt}/fill bs=1k count=40 2>/dev/null || true) && {calibrate}",
        }
        for name, cmd in cases.items():
            with self.subTest(name):
                target = "th.yaml" if name == "cdi-calibrate" else "out"
                r = in_small_tmpfs(
                    mnt,
                    f"printf previous > {mnt}/{target} && {{ {cmd}; echo rc=$?; }}; "
                    f"cat {mnt}/{target}; echo; ls -a {mnt}",
                )
                self.assertIn("rc=1", r.stdout, r.stdout + r.stderr)
                self.assertIn(f"{mnt}/{target}", r.stderr)
                self.assertTrue("No space left on device" in r.stderr or "incomplete" in r.stderr, r.stderr)
                self.assertIn("\nprevious\n", r.stdout)  # the old output, whole
                self.assertNotIn(".tmp-", r.stdout)  # no temporary file left
        r = app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--log",
            self.log,
            "--out",
            "/dev/full",
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("/dev/full: not a regular file", r.stderr)

    def test_a_run_log_merged_on_a_full_ram_disk_keeps_the_live_files(self) -> None:
        # The launcher's live files (one per traffic class) are merged beside
        # them, in RAM, before the run's log is replaced. Here the merge fits
        # but for its last partial buffer, which LCM's writer drops at close
        # without a word: commit_log must see the merged file is short, keep
        # the live files and the previous log, and name them.
        if not can_mount():
            self.skipTest("needs root and unshare -m (a private mount namespace)")
        mnt = os.path.join(self.dir, "ram")
        os.makedirs(mnt, exist_ok=True)
        out = os.path.join(self.dir, "run.lcm")
        script = os.path.join(self.dir, "commit_on_full_disk.py")
        with open(script, "w") as f:
            f.write(
                "import os, sys, lcm\n"
                "from cdi_tools import atomic, launcher\n"
                "mnt, out = sys.argv[1], sys.argv[2]\n"
                "parts = [os.path.join(mnt, 'control.lcm'), os.path.join(mnt, 'state.lcm')]\n"
                # 8 + 4 events of 1037 bytes: 3 + 2 of the tmpfs's 8 pages, and
                # 12 444 bytes to merge into the 3 pages left.
                "for path, n in zip(parts, (8, 4)):\n"
                "    w = lcm.EventLog(path, 'w')\n"
                "    for i in range(n):\n"
                "        w.write_event(1000 * i + n, 'ARM_STATE', bytes([i]) * 1000)\n"
                "    w.close()\n"
                "try:\n"
                "    launcher.commit_log(parts, out)\n"
                "    print('committed')\n"
                "except atomic.OutputError as e:\n"
                "    print('refused:', e.strerror)\n"
                "for p in parts:\n"
                "    print(p, sum(1 for _ in lcm.EventLog(p, 'r')) if os.path.exists(p) else 'gone')\n"
                "print('left', sorted(n for n in os.listdir(mnt) if n.startswith('.')))\n"
            )
        with open(out, "wb") as f:
            f.write(b"the previous run's log")
        python = f"PYTHONPATH={os.path.join(paths.REPO, 'python')} {sys.executable}"
        r = in_small_tmpfs(mnt, f"{python} {script} {mnt} {out}")
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn(f"refused: {out}: merging the live files", r.stdout, r.stdout + r.stderr)
        self.assertIn("of the 12444 its 12 events take", r.stdout)
        self.assertIn(f"the recording is kept in {mnt}/control.lcm, {mnt}/state.lcm", r.stdout)
        self.assertIn(f"{mnt}/control.lcm 8\n{mnt}/state.lcm 4\n", r.stdout)  # both whole
        self.assertIn("left []", r.stdout)  # the short merge is removed
        self.assertEqual(read(out), b"the previous run's log")

    def test_calibration_knows_its_data(self) -> None:
        # Outlier windows (sim/calibration.h, kOutlierFactor): a 12 s recording,
        # and the same with 20 N·m more on joint 1 for 0.1 s at t = 6 s (a knock
        # no ground truth reports). The clean one calibrates without a word; on
        # the other every detector says which window sets its threshold, on
        # stderr and in the file, and the threshold is still written (exit 0).
        clean_csv, knock_csv = os.path.join(self.dir, "clean12.csv"), os.path.join(self.dir, "knock12.csv")
        write_csv(clean_csv, rows=12000)
        with open(clean_csv) as f:
            lines = f.read().splitlines()
        for k in range(6001, 6101):  # rows 6000 .. 6099 after the header: t = 6.000 .. 6.099 s
            cells = lines[k].split(",")
            cells[5] = repr(float(cells[5]) + 20.0)
            lines[k] = ",".join(cells)
        with open(knock_csv, "w") as f:
            f.write("\n".join(lines) + "\n")
        logs = {}
        for name, csv_path in (("clean", clean_csv), ("knock", knock_csv)):
            logs[name] = csv_path[:-4] + ".lcm"
            r = app("cdi-import", csv_path, "--arm", paths.config(RIGID), "--out", logs[name])
            self.assertEqual(r.returncode, 0, r.stderr)
        for observer, what in ((SECOND, "joint 1"), ("config/observers/momentum_glr.yaml", "its statistic")):
            kind = os.path.splitext(os.path.basename(observer))[0]
            out = os.path.join(self.dir, f"th_clean12_{kind}.yaml")
            r = app(
                "cdi-calibrate",
                "--arm",
                paths.config(RIGID),
                "--observer",
                paths.config(observer),
                "--log",
                logs["clean"],
                "--out",
                out,
            )
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertNotIn("WARNING", r.stderr)
            self.assertNotIn("WARNING", read(out).decode())
            out = os.path.join(self.dir, f"th_knock12_{kind}.yaml")
            r = app(
                "cdi-calibrate",
                "--arm",
                paths.config(RIGID),
                "--observer",
                paths.config(observer),
                "--log",
                logs["knock"],
                "--out",
                out,
            )
            self.assertEqual(r.returncode, 0, r.stderr)
            warning = (
                f"WARNING: detector '{kind}': {what}: outlier window: recording 1 ({logs['knock']}), "
                "5.5 to 6.5 s, peaks at "
            )
            self.assertIn(f"cdi-calibrate: {warning}", r.stderr)
            self.assertIn(f"# {warning}", read(out).decode())
            self.assertEqual(r.stderr.count("WARNING"), 1, r.stderr)  # that window only
        # The detectors' windows against the runs: a GLR on a recording shorter
        # than its baseline and longest window, and a target rate whose runs
        # hold no Gumbel block after the settle, are refused naming the values.
        short_csv, short_log = os.path.join(self.dir, "short50.csv"), os.path.join(self.dir, "short50.lcm")
        write_csv(short_csv, rows=50)
        self.assertEqual(app("cdi-import", short_csv, "--arm", paths.config(RIGID), "--out", short_log).returncode, 0)
        out = os.path.join(self.dir, "windows.yaml")
        r = app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config("config/observers/momentum_glr.yaml"),
            "--log",
            short_log,
            "--settle",
            "0",
            "--out",
            out,
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn(
            "detector 'momentum_glr': baseline 48 + longest window 32 = 80 samples, and the longest run "
            "holds 50: expected runs of at least 80 samples",
            r.stderr,
        )
        r = app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--sensor",
            paths.config("config/sensors/realistic.yaml"),
            "--controller",
            paths.config("config/controllers/tracking.yaml"),
            "--speeds",
            "1",
            "--duration",
            "1",
            "--settle",
            "0.5",
            "--target-rate",
            "1",
            "--out",
            out,
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn(
            "the target rate's Gumbel fit needs at least 2 block maxima of 1 s after the settle; the runs give 0",
            r.stderr,
        )
        self.assertIn("expected runs of at least settle + block = 1.5 s", r.stderr)
        self.assertFalse(os.path.exists(out))

    def test_calibration_without_data_is_refused(self) -> None:
        out = os.path.join(self.dir, "nodata.yaml")
        r = app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--speeds",
            "1",
            "--table-speed",
            "3",
            "--out",
            out,
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("--table-speed 3.000000: no run at that speed (--speeds 1)", r.stderr)
        short_csv, short_log = os.path.join(self.dir, "short.csv"), os.path.join(self.dir, "short.lcm")
        write_csv(short_csv, rows=500)  # 0.5 s: all of it inside the 1 s settle time
        self.assertEqual(app("cdi-import", short_csv, "--arm", paths.config(RIGID), "--out", short_log).returncode, 0)
        r = app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--log",
            short_log,
            "--out",
            out,
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("no sample after the settle time", r.stderr)
        self.assertFalse(os.path.exists(out))
        # A recording whose ground truth holds a contact.
        touch_csv, touch_log = os.path.join(self.dir, "touch.csv"), os.path.join(self.dir, "touch.lcm")
        write_csv(touch_csv)
        with open(touch_csv) as f:
            lines = f.read().splitlines()
        lines = [lines[0] + ",fx [N],fy [N]"] + [
            line + (",5,0" if 1500 < k < 1600 else ",0,0") for k, line in enumerate(lines[1:])
        ]
        with open(touch_csv, "w") as f:
            f.write("\n".join(lines) + "\n")
        r = app(
            "cdi-import",
            touch_csv,
            "--arm",
            paths.config(RIGID),
            "--out",
            touch_log,
            "--force-link",
            "2",
            "--force-point",
            "0.4",
            "0",
            "--contact-threshold",
            "0.5",
        )
        self.assertEqual(r.returncode, 0, r.stderr)
        r = app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--log",
            touch_log,
            "--out",
            out,
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("ground truth reports contact at t = 1.501", r.stderr)
        self.assertFalse(os.path.exists(out))
        # A sensor too coarse to calibrate.
        coarse = os.path.join(self.dir, "coarse.yaml")
        with open(paths.config("config/sensors/low_cost.yaml")) as f:
            text = f.read()
        with open(coarse, "w") as f:
            f.write(text.replace("encoder_counts_per_rev: 16384", "encoder_counts_per_rev: 1"))
        r = app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--sensor",
            coarse,
            "--out",
            out,
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("key 'encoder_counts_per_rev': value '1'", r.stderr)
        self.assertFalse(os.path.exists(out))
        # A sweep with that sensor is refused when it is read, before any run,
        # naming the sensor, its file and the value; nothing is written.
        sweep_file = os.path.join(self.dir, "coarse_sweep.yaml")
        with open(os.path.join(paths.REPO, "test", "integration", "micro_sweep.yaml")) as f:
            text = f.read().replace("file: config/sensors/realistic.yaml", f"file: {coarse}", 1)
        with open(sweep_file, "w") as f:
            f.write(text)
        sweep_out = os.path.join(self.dir, "coarse_sweep")
        r = app("cdi-sweep", sweep_file, "--root", paths.REPO, "--quiet", "--out", sweep_out)
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn(
            f"{coarse} (sensor 'realistic' of {sweep_file}): key 'encoder_counts_per_rev': value '1' "
            "(a step of 6.28319 rad): expected 0 (no quantization) or at least 1024 counts per revolution",
            r.stderr,
        )
        self.assertFalse(os.path.exists(sweep_out))

    def test_python_writer_keeps_the_old_file_on_error(self) -> None:
        from cdi_tools import atomic

        target = os.path.join(self.dir, "py.txt")
        atomic.write_atomic(target, "old\n")
        with self.assertRaises(RuntimeError):
            with atomic.open_atomic(target) as f:
                f.write("half")
                raise RuntimeError("failed midway")
        with open(target) as f:
            self.assertEqual(f.read(), "old\n")
        with self.assertRaises(atomic.OutputError) as e:
            atomic.write_atomic("/dev/full", "x")
        self.assertIn("/dev/full: not a regular file", str(e.exception))
        with self.assertRaises(atomic.OutputError) as e:
            atomic.write_atomic("/proc/x", "x")
        self.assertIn("/proc/x", str(e.exception))
        self.assertEqual([n for n in os.listdir(self.dir) if ".tmp-" in n], [])

    def test_cli_numbers_are_range_checked_without_tracebacks(self) -> None:
        import sys

        cdi_run = os.path.join(paths.REPO, "apps", "cdi-run", "cdi-run")
        cases = [
            (
                ["cdi-plant", "--duration", "inf"],
                "--duration: value 'inf': expected a finite number in [0.001, 100000] s",
            ),
            (["cdi-plant", "--duration", "1e12"], "--duration: value '1e12'"),
            (["cdi-calibrate", "--out", "x.yaml", "--speeds", "nan"], "--speeds: value 'nan'"),
            (["cdi-calibrate", "--out", "x.yaml", "--speeds", "1e6"], "--speeds: value '1e6'"),
            (["cdi-calibrate", "--out", "x.yaml", "--table-speed", "1e-9"], "--table-speed: value '1e-9'"),
        ]
        for argv, message in cases:
            with self.subTest(" ".join(argv)):
                r = app(*argv)
                self.assertEqual(r.returncode, 64, r.stderr)  # ExitCode::kUsage
                self.assertIn(message, r.stderr)
        r = app("cdi-sweep", paths.config("config/sweeps/quick.yaml"), "--out", self.dir, "--emit-case", "0:ideal")
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("--emit-case '0:ideal' SENSOR: value 'ideal': expected an integer", r.stderr)
        runs = [
            (
                ["closed-loop", "--out", self.dir, "--hosts", "0"],
                64,
                "--hosts: value '0': expected an integer in [1, 4]",
            ),
            (["sweep", "--out", self.dir, "--jobs", "0"], 64, "--jobs: value '0'"),
            (
                ["sweep", "--out", self.dir, "--slurm", "--shards", "0"],
                64,
                "--shards: value '0': expected an integer in [1, 1000]",
            ),
            (["sweep", "--out", self.dir, "--slurm", "--cpus-per-task", "0"], 64, "--cpus-per-task: value '0'"),
            (["sweep", "--out", self.dir, "--slurm", "--poll", "nan"], 64, "--poll: value 'nan'"),
            (["faults", "--out", self.dir, "--duration", "-1"], 64, "--duration: value '-1'"),
            (["bench-distributed", "--out", self.dir, "--repeats", "0"], 64, "--repeats: value '0'"),
            (["closed-loop", "--out", "/proc/x"], 1, "/proc/x"),
            # The plan's own error, not a multicast problem (no network is touched).
            (["closed-loop", "--out", self.dir, "--faults", os.path.join(self.dir, "missing.yaml")], 1, "missing.yaml"),
        ]
        for argv, code, message in runs:
            with self.subTest(" ".join(argv)):
                r = subprocess.run([sys.executable, cdi_run, *argv], capture_output=True, text=True, timeout=120)
                self.assertEqual(r.returncode, code, r.stderr)
                self.assertIn(message, r.stderr)
                self.assertNotIn("Traceback", r.stderr)
                self.assertNotIn("multicast", r.stderr)
        for name in (
            "cdi-plant",
            "cdi-observer",
            "cdi-reaction",
            "cdi-calibrate",
            "cdi-import",
            "cdi-sweep",
            "cdi-faults",
            "cdi-reference",
        ):
            self.assertIn("Exit codes: 0 ok; 1 bad input", app(name, "--help").stdout, name)

    def test_a_threshold_for_another_detector_is_refused(self) -> None:
        glr = os.path.join(self.dir, "th_glr.yaml")
        r = app(
            "cdi-calibrate",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config("config/observers/momentum_glr.yaml"),
            "--log",
            self.log,
            "--out",
            glr,
        )
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(glr) as f:
            self.assertIn("detector: {kind: momentum_glr", f.read())
        r = app(
            "cdi-observer",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--threshold",
            glr,
            "--input-url",
            f"file://{self.log}?speed=0",
            "--lcm-url",
            f"file://{os.path.join(self.dir, 'glr_replay.lcm')}?mode=w",
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("key 'identity.detector.kind': value 'momentum_glr': expected 'second_order'", r.stderr)
        r = app(
            "cdi-observer",
            "--arm",
            paths.config(FLEXIBLE),
            "--observer",
            paths.config(SECOND),
            "--threshold",
            self.th,
            "--input-url",
            f"file://{self.log}?speed=0",
            "--lcm-url",
            f"file://{os.path.join(self.dir, 'arm_replay.lcm')}?mode=w",
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("key 'identity.arm.name': value 'rigid_2link': expected 'flexible_2link'", r.stderr)

    def test_shards_named_from_different_folders_are_one_sweep(self) -> None:
        # One sweep file given by two relative paths from two working directories (the default --root, the
        # repository): both shards record it by its path relative to the root, join one folder and merge.
        from cdi_tools import sweep

        out = os.path.join(self.dir, "sweep_cwd")
        for i, (cwd, path) in enumerate(
            (
                (paths.REPO, "test/integration/micro_sweep.yaml"),
                (os.path.join(paths.REPO, "test"), "integration/micro_sweep.yaml"),
            )
        ):
            r = app(
                "cdi-sweep",
                path,
                "--root",
                paths.REPO,
                "--quiet",
                "--jobs",
                "2",
                "--out",
                out,
                "--shard",
                f"{i}/2",
                cwd=cwd,
            )
            self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "manifest.txt")) as f:
            files = sweep.input_files(f.read())
        self.assertIn("test/integration/micro_sweep.yaml", files)
        sweep.merge(out)
        self.assertTrue(os.path.isfile(os.path.join(out, "summary.json")))

    def test_sweep_folders_cannot_mix_runs(self) -> None:
        from cdi_tools import sweep

        # The micro sweep with its ideal sensor read from a copy here, so that
        # the test can change one of the sweep's inputs.
        sensor = self.copy(paths.config("config/sensors/ideal.yaml"), "sweep_ideal.yaml")
        micro = os.path.join(self.dir, "micro_sweep.yaml")
        with open(os.path.join(paths.REPO, "test", "integration", "micro_sweep.yaml")) as f:
            text = f.read().replace("file: config/sensors/ideal.yaml", f"file: {sensor}", 1)
        self.assertIn(sensor, text)
        with open(micro, "w") as f:
            f.write(text)
        other = os.path.join(self.dir, "micro_other_seed.yaml")
        with open(other, "w") as f:
            f.write(text.replace("\nseed: ", "\nseed: 1", 1))
        out = os.path.join(self.dir, "sweep")

        def cdi_sweep(path: str, *args: str) -> "subprocess.CompletedProcess[str]":
            return app("cdi-sweep", path, "--root", paths.REPO, "--quiet", "--jobs", "2", "--out", out, *args)

        for i in range(2):
            self.assertEqual(cdi_sweep(micro, "--shard", f"{i}/2").returncode, 0)
        first = sweep.merge(out)
        # The manifest names the code's commit: the one cdi-sweep was built
        # from (cmake/GitCommit.cmake's header in the build, "-dirty" for a
        # changed tree), a commit of this repository; and a hash over the
        # sweep's inputs: the sweep file, both arms' files, the controller,
        # two sensors and four detectors.
        manifest = sweep.read_manifest(out)
        with open(os.path.join(paths.BUILD, "apps", "generated", "cdi_git_commit.h")) as f:
            built = re.search(r'#define CDI_GIT_COMMIT "([^"]*)"', f.read())
        assert built is not None
        self.assertEqual(manifest.code_commit, built.group(1))
        if manifest.code_commit != "unknown":
            self.assertRegex(manifest.code_commit, r"^[0-9a-f]{40}(-dirty)?$")
            known = subprocess.run(
                ["git", "-C", paths.REPO, "cat-file", "-e", manifest.code_commit[:40] + "^{commit}"],
                capture_output=True,
            )
            self.assertEqual(known.returncode, 0, manifest.code_commit)
        self.assertEqual(manifest.inputs, 10)
        self.assertEqual(manifest.shards, 2)
        self.assertRegex(manifest.inputs_hash, r"^[0-9a-f]{16}$")
        # And each input's own hash, by its path relative to --root (a file outside it, such as the sensor
        # copy here, by its own path).
        with open(os.path.join(out, "manifest.txt")) as f:
            files = sweep.input_files(f.read())
        self.assertEqual(len(files), 10, files)
        with open(sensor) as f:
            self.assertEqual(files[sensor], sweep.fnv1a64(f.read()))
        inside = [p for p in files if not p.startswith("/")]
        self.assertTrue(inside, files)
        for p in inside:
            self.assertTrue(os.path.isfile(os.path.join(paths.REPO, p)), p)
        # A shard run after one of the inputs changed does not join the folder.
        with open(sensor, "a") as f:
            f.write("# an edit\n")
        r = cdi_sweep(micro, "--shard", "1/2")
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn(f"inputs_hash {manifest.inputs_hash}\n", r.stderr)
        changed = re.findall(r"inputs_hash ([0-9a-f]{16})", r.stderr)
        self.assertEqual(len(set(changed)), 2, r.stderr)
        self.assertIn(f"input files that differ: {sensor};", r.stderr)
        with open(sensor) as f:
            edited = f.read()
        with open(sensor, "w") as f:
            f.write(edited.replace("# an edit\n", ""))
        # The merge refuses a shard of other inputs or another commit, naming both values.
        info = os.path.join(out, "run-1-of-2.txt")
        with open(info) as f:
            kept = f.read()
        self.assertIn(f"\ninputs_hash {manifest.inputs_hash}\n", kept)
        for key, kept_value, value in (
            ("inputs_hash", manifest.inputs_hash, "0123456789abcdef"),
            ("code_commit", manifest.code_commit, "f" * 40),
        ):
            with open(info, "w") as f:
                f.write(kept.replace(f"\n{key} {kept_value}\n", f"\n{key} {value}\n", 1))
            if key == "code_commit" and kept_value == "unknown":
                continue  # without git only the version is compared
            with self.assertRaisesRegex(
                ValueError, f"run-1-of-2.txt: {key} {value}: expected {re.escape(kept_value)}, this folder's {key}"
            ):
                sweep.read_rows(out)
        # It names the input files whose own hash differs, and those only one side read.
        edited = kept.replace(f"\ninputs_hash {manifest.inputs_hash}\n", "\ninputs_hash 0123456789abcdef\n", 1)
        edited = edited.replace(f"\ninput_file {files[sensor]} {sensor}\n", f"\ninput_file {'0' * 16} {sensor}\n", 1)
        self.assertNotIn(f"input_file {files[sensor]} ", edited)
        with open(info, "w") as f:
            f.write(edited.replace(f"input_file {files[inside[0]]} {inside[0]}\n", "input_file 0 elsewhere.yaml\n"))
        with self.assertRaises(ValueError) as refused:
            sweep.read_rows(out)
        self.assertIn(
            f"a shard of other inputs ({sensor} differs; only manifest.txt reads {inside[0]}; only the "
            "shard read elsewhere.yaml); run it again",
            str(refused.exception),
        )
        # Without a commit on one side, the versions are compared.
        with open(info, "w") as f:
            f.write(
                kept.replace(f"\ncode_commit {manifest.code_commit}\n", "\ncode_commit unknown\n", 1).replace(
                    f"\ncode_version {manifest.code_version}\n", "\ncode_version 0.0.0\n", 1
                )
            )
        with self.assertRaisesRegex(ValueError, f"code_version 0.0.0: expected {re.escape(manifest.code_version)}"):
            sweep.read_rows(out)
        with open(info, "w") as f:
            f.write(kept)
        r = cdi_sweep(other)  # another seed, unsharded, into the same folder
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("holds another sweep's files", r.stderr)
        self.assertIn("give --force", r.stderr)
        # A shard of another sweep (its manifest's hash) is refused by the merge.
        with open(info, "w") as f:
            f.write(kept.replace("manifest ", "manifest 0", 1))
        with self.assertRaisesRegex(ValueError, "a shard of another sweep or code version"):
            sweep.read_rows(out)
        with open(info, "w") as f:
            f.write(kept)
        # --force clears the old sweep: the summary is the new one's alone.
        r = cdi_sweep(other, "--force")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(sorted(n for n in os.listdir(out) if n.startswith("rows")), ["rows.csv"])
        second = sweep.merge(out)
        self.assertNotEqual(first, second)
        _, rows = sweep.read_rows(out)
        with open(os.path.join(out, "rows.csv")) as f:
            self.assertEqual(len(rows), len(f.read().splitlines()) - 1)
        # The same sweep again: its files are replaced, and it says so.
        r = cdi_sweep(other)
        self.assertEqual(r.returncode, 0, r.stderr)
        for name in ("rows.csv", "run-0-of-1.txt", "thresholds/rigid_m+3_f+20_ideal_first_order.yaml"):
            self.assertIn(f"cdi-sweep: replacing {out}/{name}\n", r.stderr)

    def test_emit_case_writes_through_the_writer(self) -> None:
        micro = os.path.join(paths.REPO, "test", "integration", "micro_sweep.yaml")
        folder = os.path.join(self.dir, "emit")
        os.makedirs(folder, exist_ok=True)
        # A sweep file named as one of the case's files, emitted into its own folder.
        sweep_file = self.copy(micro, "emit/scenario.yaml")
        before = read(sweep_file)
        r = app("cdi-sweep", sweep_file, "--root", paths.REPO, "--jobs", "2", "--out", folder, "--emit-case", "0:0")
        self.assert_refused_as_input(r, os.path.join(folder, "scenario.yaml"), before)
        case = os.path.join(self.dir, "case")
        for _run in range(2):
            r = app("cdi-sweep", micro, "--root", paths.REPO, "--jobs", "2", "--out", case, "--emit-case", "0:0")
            self.assertEqual(r.returncode, 0, r.stderr)
        for name in (
            "scenario.yaml",
            "observer_first_order.yaml",
            "threshold_first_order.yaml",
            "case.txt",
            "expected.csv",
        ):
            self.assertIn(f"cdi-sweep: replacing {case}/{name}\n", r.stderr)
        with open(os.path.join(case, "expected.csv")) as f:
            lines = f.read().splitlines()
        self.assertEqual(lines[0], "step,observer,r1,r2,lower1,lower2,upper1,upper2,collision_link")
        self.assertTrue(lines[1].startswith("0,first_order,"))
        self.assertEqual([n for n in os.listdir(case) if ".tmp-" in n], [])

    def test_two_observers_of_one_name_are_refused(self) -> None:
        r = app(
            "cdi-observer",
            "--arm",
            paths.config(RIGID),
            "--observer",
            paths.config(SECOND),
            "--threshold",
            self.th,
            "--observer",
            paths.config(SECOND),
            "--threshold",
            self.th,
            "--input-url",
            f"file://{self.log}?speed=0",
            "--lcm-url",
            f"file://{os.path.join(self.dir, 'twice.lcm')}?mode=w",
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("observer name 'second_order' is taken by another --observer", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "twice.lcm")))

    def test_import_that_fails_leaves_no_file(self) -> None:
        bad = os.path.join(self.dir, "bad.csv")
        write_csv(bad)
        with open(bad, "a") as f:
            f.write("0.9,0,0,0,0,0,abc\n")
        out = os.path.join(self.dir, "bad.lcm")
        r = app("cdi-import", bad, "--arm", paths.config(RIGID), "--out", out)
        self.assertEqual(r.returncode, 1)
        self.assertFalse(os.path.exists(out))
        self.assertEqual([n for n in os.listdir(self.dir) if ".tmp-" in n], [])

    def test_csv_encoding_separators_and_hex_cells_are_named(self) -> None:
        cases: dict[str, tuple[dict[str, Any], str]] = {
            "bom": (dict(prefix_bytes=b"\xef\xbb\xbf"), "byte-order mark"),
            "semicolon": (dict(sep=";"), "separator ';'"),
            "tab": (dict(sep="\t"), "separator tab"),
        }
        for name, (kw, message) in cases.items():
            with self.subTest(name):
                p = os.path.join(self.dir, f"{name}.csv")
                write_csv(p, rows=10, **kw)
                r = app("cdi-import", p, "--arm", paths.config(RIGID), "--out", p + ".lcm")
                self.assertEqual(r.returncode, 1)
                self.assertIn(message, r.stderr)
                self.assertIn("row 1", r.stderr)
        p = os.path.join(self.dir, "hex.csv")
        write_csv(p, rows=10)
        with open(p) as f:
            lines = f.read().splitlines()
        cells = lines[3].split(",")
        cells[5] = "0x1A"
        lines[3] = ",".join(cells)
        with open(p, "w") as f:
            f.write("\n".join(lines) + "\n")
        r = app("cdi-import", p, "--arm", paths.config(RIGID), "--out", p + ".lcm")
        self.assertEqual(r.returncode, 1)
        self.assertIn("row 4, column 'tau1 [N*m]': value '0x1A'", r.stderr)
        self.assertFalse(os.path.exists(p + ".lcm"))


if __name__ == "__main__":
    unittest.main()
