"""A 7-joint robot's recordings at 500 Hz and 100 Hz, as a lab would bring
them: the Franka Panda, rigid (config/robots/panda.yaml) and with flexible
joints (panda_flexible.yaml), runs in cdi's own closed loop over LCM
(cdi-plant and cdi-reaction as processes, realistic encoders, lcm-logger
records), once collision-free and once with 5 N on the middle of link 4
(config/scenarios/panda_link4.yaml, onset 2.6 s). Each log becomes a CSV at
a lower rate (every 2nd or 10th 1 kHz sample; the torque column is the mean
torque of its period, written as motor currents i_j = τ_j / (N·KT_j); an
extra temperature column the importer is told to ignore). Then, per case
(rigid 500 Hz, flexible 500 Hz, rigid 100 Hz):
- cdi-import --torque-constant .. --gear-ratio .. turns them into logs at
  their rate R, found from the rows (the free recording) or given as
  --rate R (the contact recording): control period 1/R, one step per row,
  the torques back from the currents, the measured force as ground truth
  τ_e = Jᵀ(q) F;
- cdi-calibrate --log calibrates thresholds from the free recording alone
  at its logged period; cdi-observer --rate R replays the contact recording:
  nothing fires before the contact, every detector latches once after it
  (within 0.1 s at 500 Hz, 0.15 s at 100 Hz) and names link 4 (at 100 Hz:
  the detectors whose gains and windows suit the rate,
  docs/guides/recording.md#the-sample-rate);
- a log at another rate than --rate, or than its thresholds were
  calibrated at, is refused by cdi-observer and cdi-calibrate, naming both;
- cdi-plot draws the 7-joint replays, a row of panels per joint;
- n-joint CSVs the importer cannot use are refused by name, nothing written."""

import csv
import os
import subprocess
import unittest
from collections.abc import Callable
from typing import Any

import support
from cdi_tools import auth, launcher, logs, paths, plot

PANDA = "config/robots/panda.yaml"
ARMS = {"rigid": PANDA, "flexible": "config/robots/panda_flexible.yaml"}
SCENARIO = "config/scenarios/panda_link4.yaml"
SENSOR = "config/sensors/realistic.yaml"
OBSERVERS = ["config/observers/momentum_glr.yaml", "config/observers/sliding_mode.yaml"]
# At 100 Hz: the GLR with its windows counted for that rate, the low-gain
# observers, and the sliding-mode observer (its 10 ms intervals in substeps).
OBSERVERS_100HZ = [
    "config/observers/momentum_glr_100hz.yaml",
    "config/observers/first_order.yaml",
    "config/observers/kalman.yaml",
    "config/observers/sliding_mode.yaml",
]
# (arm, every n-th 1 kHz sample, observers)
CASES = {
    "rigid_500hz": ("rigid", 2, OBSERVERS),
    "flexible_500hz": ("flexible", 2, OBSERVERS),
    "rigid_100hz": ("rigid", 10, OBSERVERS_100HZ),
}
ONSET = 2.6  # [s], the scenario's force
FORCE_POINT = ["-0.04125", "0.192", "0.0"]  # the scenario's point on link 4 [m]
# Seven joints: as in test_robot (IsolationOptions, docs/guides/own-robot.md).
ISOLATION = ["--isolation-persistence", "3", "--episode-gap", "100"]
# The lab's motor data: torque constants per joint [N·m/A], one gear ratio for all.
TORQUE_CONSTANT = [0.22, 0.22, 0.22, 0.18, 0.12, 0.12, 0.12]
GEAR_RATIO = 100.0
J = 7
F = "{:.17g}".format


def free_scenario(path: str) -> str:
    """panda_link4's motion without its force, 6 s."""
    with open(paths.config(SCENARIO)) as f:
        text = f.read()
    text = text[: text.index("forces:")] + "forces: []\n"
    text = text.replace("name: panda_link4", "name: panda_free").replace("duration: 4.0", "duration: 6.0")
    with open(path, "w") as f:
        f.write(text)
    return path


def log_to_csv(
    log_path: str, csv_path: str, force_columns: bool, every: int = 2, flexible: bool = False
) -> list[tuple[Any, Any]]:
    """The 1 kHz run recorded at 1000/`every` Hz: the states at steps that
    are multiples of `every`; the motor current of the mean torque over the
    period that ended there (the momentum the observers integrate over a
    period is that mean times the period); motor encoders for a flexible
    arm; the world force on the arm from ground truth; a column the
    importer is told to ignore. Returns [(kept 1 kHz state, its torque)]."""
    log = logs.read(log_path)
    states = logs.messages(log, "ARM_STATE")
    truth = {m.step: m for m in logs.messages(log, "GROUND_TRUTH")}
    by_step = {m.step: m for m in states}
    joints = range(1, J + 1)
    header = (
        ["t [s]"]
        + [f"q{j} [rad]" for j in joints]
        + [f"qd{j} [rad/s]" for j in joints]
        + [f"i{j} [A]" for j in joints]
        + ["temp1 [degC]"]
    )
    if flexible:
        header += [f"theta{j} [rad]" for j in joints] + [f"thetad{j} [rad/s]" for j in joints]
    if force_columns:
        header += ["fx [N]", "fy [N]", "fz [N]"]
    kept = []
    with open(csv_path, "w", newline="") as f:
        f.write(f"# a 1 kHz cdi run of the Panda, recorded at {1000 // every} Hz (test_import_robot)\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for m in states:
            if m.step % every:
                continue
            period = [by_step[k].tau_motor for k in range(m.step - every + 1, m.step + 1) if k in by_step]
            tau = [sum(c) / len(period) for c in zip(*period)]
            amps = [t / (GEAR_RATIO * kt) for t, kt in zip(tau, TORQUE_CONSTANT)]
            row = [F(m.sim_time), *map(F, m.q), *map(F, m.qd), *map(F, amps), "41.5"]
            if flexible:
                row += [*map(F, m.theta), *map(F, m.thetad)]
            if force_columns:
                fs = truth[m.step].forces
                row += [F(sum(x.force_world[k] for x in fs)) for k in range(3)]
            w.writerow(row)
            kept.append((m, tau))
    return kept


def observer_name(path: str) -> str:
    return os.path.splitext(os.path.basename(path))[0]


class ImportRobot(unittest.TestCase):
    # set by setUpClass
    dir: str
    key_file: str
    live: dict[Any, Any]
    csv: dict[Any, Any]
    kept: dict[Any, Any]
    imported: dict[Any, Any]
    stdout: dict[Any, Any]
    thresholds: dict[Any, Any]
    replayed: dict[Any, Any]

    @classmethod
    def setUpClass(cls) -> None:
        support.require_private_netns(cls)
        cls.dir = support.out_dir("import_robot")
        cls.key_file = auth.write_key_file(os.path.join(cls.dir, "imports.key"))  # signs the imports
        free = free_scenario(os.path.join(cls.dir, "panda_free.yaml"))
        cls.live = {}
        port = 17761
        for arm in ARMS:
            for kind, scenario, seed, duration in (("free", free, 11, 6.0), ("contact", SCENARIO, 12, 3.6)):
                path, codes, _ = support.run_distributed(
                    port,
                    f"import-robot-{arm}-{kind}",
                    [
                        ("reaction", launcher.reaction_argv(ARMS[arm], scenario)),
                        (
                            "plant",
                            launcher.plant_argv(
                                ARMS[arm], scenario, sensor=SENSOR, seed=seed, duration=duration, wait_for=("reaction",)
                            ),
                        ),
                    ],
                )
                assert codes == {"reaction": 0, "plant": 0}, codes
                cls.live[arm, kind] = path
                port += 1
        cls.csv, cls.kept, cls.imported, cls.stdout, cls.thresholds, cls.replayed = {}, {}, {}, {}, {}, {}
        for case, (arm, every, observers) in CASES.items():
            rate = str(1000 // every)
            for kind in ("free", "contact"):
                cls.csv[case, kind] = os.path.join(cls.dir, f"{case}_{kind}.csv")
                cls.kept[case, kind] = log_to_csv(
                    cls.live[arm, kind],
                    cls.csv[case, kind],
                    force_columns=kind == "contact",
                    every=every,
                    flexible=arm == "flexible",
                )
                cls.imported[case, kind] = os.path.join(cls.dir, f"{case}_{kind}.lcm")
                force = ["--force-link", "4", "--force-point", *FORCE_POINT] if kind == "contact" else []
                given = ["--rate", rate] if kind == "contact" else []  # the free recording's rate is found
                r = cls.cdi_import(
                    cls.csv[case, kind], "--out", cls.imported[case, kind], *given, *force, arm=ARMS[arm]
                )
                assert r.returncode == 0, r.stderr
                cls.stdout[case, kind] = r.stdout
            cls.thresholds[case] = []
            for o in observers:
                out = os.path.join(cls.dir, f"th_{case}_{observer_name(o)}.yaml")
                r = cls.calibrate(case, o, out)  # at the logs' control period
                assert r.returncode == 0, r.stderr
                cls.thresholds[case].append(out)
            cls.replayed[case] = os.path.join(cls.dir, f"{case}_contact_replay.lcm")
            r = cls.replay(case, cls.imported[case, "contact"], cls.replayed[case], "--rate", rate)
            assert r.returncode == 0, r.stderr

    @classmethod
    def cdi_import(
        cls, csv_path: str, *args: str, arm: str = PANDA, currents: bool = True
    ) -> "subprocess.CompletedProcess[str]":
        motor = ["--torque-constant", *map(str, TORQUE_CONSTANT), "--gear-ratio", str(GEAR_RATIO)] if currents else []
        return subprocess.run(
            [
                paths.app("cdi-import"),
                csv_path,
                "--arm",
                paths.config(arm),
                *motor,
                "--ignore-column",
                "temp1",
                "--key-file",
                cls.key_file,
                *args,
            ],
            capture_output=True,
            text=True,
            timeout=120,
        )

    @classmethod
    def calibrate(cls, case: str, observer: str, out: str, *args: str) -> "subprocess.CompletedProcess[str]":
        arm = ARMS[CASES[case][0]]
        return subprocess.run(
            [
                paths.app("cdi-calibrate"),
                "--arm",
                paths.config(arm),
                "--observer",
                paths.config(observer),
                "--log",
                cls.imported[case, "free"],
                "--key-file",
                cls.key_file,
                "--out",
                out,
                *args,
            ],
            capture_output=True,
            text=True,
            timeout=300,
        )

    @classmethod
    def replay(cls, case: str, log_path: str, out_path: str, *args: str) -> "subprocess.CompletedProcess[str]":
        arm, _, observers = CASES[case]
        return subprocess.run(
            launcher.observer_argv(ARMS[arm], observers, cls.thresholds[case], extra=ISOLATION)
            + [
                "--key-file",
                cls.key_file,
                "--input-url",
                f"file://{log_path}?speed=0",
                "--lcm-url",
                f"file://{out_path}?mode=w",
                *args,
            ],
            capture_output=True,
            text=True,
            timeout=300,
        )

    def test_imported_at_its_rate_with_torques_from_currents(self) -> None:
        for case, (arm, every, _) in CASES.items():
            rate = 1000 // every
            out = self.stdout[case, "contact"]
            with self.subTest(case=case):
                self.assertIn(f"sample times: {rate} Hz nominal (--rate);", out)
                self.assertIn("0 gaps (> 1.5 periods)", out)
                self.assertIn(
                    f"sample times: {rate} Hz nominal (the median interval, {every / 1000:g} s);",
                    self.stdout[case, "free"],
                )
                self.assertIn(
                    "motor torque from current (gear ratio x torque constant) on joints 1, 2, 3, 4, 5, 6, 7", out
                )
                self.assertIn("ignored column 'temp1 [degC]'", out)
                self.assertIn(f"{arm} arm, 7 joints, with ground-truth force", out)
            for kind in ("free", "contact"):
                with self.subTest(case=case, kind=kind):
                    states = logs.messages(logs.read(self.imported[case, kind]), "ARM_STATE")
                    kept = self.kept[case, kind]
                    self.assertEqual(len(states), len(kept))
                    self.assertEqual([m.step for m in states], list(range(len(kept))))  # one step per row
                    self.assertTrue(all(m.control_period == every / 1000 and m.num_joints == J for m in states))
                    self.assertTrue(all(m.arm_kind == (m.FLEXIBLE if arm == "flexible" else m.RIGID) for m in states))
                    for m, (live, tau) in zip(states, kept):
                        # Printed with 17 digits: exact.
                        self.assertEqual(
                            (list(m.q), list(m.theta), m.sim_time), (list(live.q), list(live.theta), live.sim_time)
                        )
                        # τ = N·KT·(τ/(N·KT)): a few roundings of a double.
                        for a, b in zip(m.tau_motor, tau):
                            self.assertAlmostEqual(a, b, delta=1e-12 * max(1.0, abs(b)))
                        if arm == "flexible":  # K(θ − q) from the same encoders as the plant's sensors
                            self.assertEqual(list(m.tau_elastic), list(live.tau_elastic))
            # Ground truth from the measured force at the measured angles:
            # contact exactly where the live run had it; τ_e = Jᵀ(q̃) F against
            # the live Jᵀ(q) F differs by at most |F|·L·Σ|q̃ − q| to first
            # order, L = 1.5 m bounding the distance of any of the Panda's
            # joint axes to the point.
            live_truth = {m.step: m for m in logs.messages(logs.read(self.live[arm, "contact"]), "GROUND_TRUTH")}
            imported = logs.messages(logs.read(self.imported[case, "contact"]), "GROUND_TRUTH")
            with self.subTest(case=case, truth=True):
                self.assertEqual(len(imported), len(self.kept[case, "contact"]))
                self.assertTrue(any(m.in_contact for m in imported))
                for m in imported:
                    t = live_truth[every * m.step]
                    self.assertEqual(m.in_contact, t.in_contact)
                    if m.in_contact:
                        self.assertEqual(m.forces[0].link, 4)
                        dq = sum(abs(a - b) for a, b in zip(m.q, t.q))
                        for a, b in zip(m.tau_ext, t.tau_ext):
                            self.assertAlmostEqual(a, b, delta=5.0 * 1.5 * dq + 1e-12)

    def test_calibrated_at_its_rate_the_replay_finds_link_4_and_nothing_before(self) -> None:
        for case, (_arm, every, observers) in CASES.items():
            with self.subTest(case=case):
                for th in self.thresholds[case]:
                    with open(th) as f:
                        self.assertIn(f"recording {self.imported[case, 'free']}", f.read())
                log = logs.read(self.replayed[case])
                n = len(self.kept[case, "contact"])
                for name in map(observer_name, observers):
                    statuses = logs.messages(log, f"OBSERVER_STATUS_{name}")
                    self.assertEqual([m.step for m in statuses], list(range(n)), name)
                    self.assertTrue(all(m.steps_lost == 0 for m in statuses), name)
                    self.assertFalse(
                        any(m.collision for m in statuses if m.sim_time < ONSET),
                        f"{name}: false alarm before the contact",
                    )
                    # Each latches once after the force and names link 4:
                    # within 0.1 s at 500 Hz (test_robot: within 50 ms at
                    # 1 kHz with thresholds from simulation; here from one
                    # 6 s recording, at half the samples); at 100 Hz within
                    # 0.15 s, the low-gain observers' residual rising with
                    # their time constant (first order: 1/k_o = 0.2 s).
                    events = logs.messages(log, f"COLLISION_EVENT_{name}")
                    self.assertEqual(len(events), 1, name)
                    self.assertGreaterEqual(events[0].sim_time, ONSET, name)
                    self.assertLess(events[0].sim_time, ONSET + (0.1 if every == 2 else 0.15), name)
                    self.assertEqual(events[0].link, 4, name)
                    self.assertEqual(statuses[-1].collision_link, 4, name)

    def test_a_log_at_another_rate_is_refused_naming_the_rate(self) -> None:
        case = "rigid_500hz"
        out = os.path.join(self.dir, "wrong_rate_replay.lcm")
        with open(out, "wb") as f:
            f.write(b"previous")
        r = self.replay(case, self.imported[case, "contact"], out, "--rate", "1000")
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn(
            "key 'identity.sample_period': value '0.002' s (500 Hz): expected 0.001 s (1000 Hz, --rate)", r.stderr
        )
        # A failed replay writes nothing: the previous output is as it was.
        with open(out, "rb") as f:
            self.assertEqual(f.read(), b"previous")
        # The log's own period against thresholds calibrated at another.
        arm, _, observers = CASES["rigid_100hz"]
        r = subprocess.run(
            launcher.observer_argv(ARMS[arm], observers, self.thresholds["rigid_100hz"], extra=ISOLATION)
            + ["--key-file", self.key_file, "--input-url", f"file://{self.imported[case, 'contact']}?speed=0"]
            + ["--lcm-url", f"file://{out}?mode=w"],
            capture_output=True,
            text=True,
            timeout=300,
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("value '0.01' s (100 Hz): expected 0.002 s (500 Hz, the replayed log's control period)", r.stderr)
        self.assertIn(f"{out}: not written (exit 1), the existing file is untouched", r.stderr)
        with open(out, "rb") as f:
            self.assertEqual(f.read(), b"previous")
        th = os.path.join(self.dir, "th_wrong.yaml")
        r = self.calibrate("rigid_100hz", OBSERVERS_100HZ[0], th, "--rate", "500")
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("control period 0.01 s (100 Hz): expected 0.002 s (500 Hz; --rate)", r.stderr)
        self.assertIn(self.imported["rigid_100hz", "free"], r.stderr)
        self.assertFalse(os.path.exists(th))

    def test_cdi_plot_draws_seven_joints_at_any_rate(self) -> None:
        import matplotlib.pyplot as plt

        for case, (_arm, every, observers) in CASES.items():
            names = sorted(map(observer_name, observers))  # cdi-plot's order: by name
            block_size = 2 * J + 1  # per joint the run and the zoom, one force panel
            with self.subTest(case=case):
                fig = plot.figure(
                    self.replayed[case], truth_path=self.imported[case, "contact"], key_file=self.key_file
                )
                axes = fig.get_axes()
                self.assertEqual(len(axes), len(names) * block_size)
                self.assertIn(f"7 joints, {1000 // every} Hz", fig._suptitle.get_text())
                for row, name in enumerate(names):
                    block = axes[row * block_size : (row + 1) * block_size]
                    self.assertEqual(block[0].get_title(), f"{name}: residual and band")
                    self.assertEqual(block[1].get_title(), f"{name}: zoom at detection")
                    self.assertEqual(block[-1].get_title(), f"{name}: force estimate")
                    for j in range(J):
                        run = block[2 * j]
                        self.assertEqual(run.get_ylabel(), f"r{j + 1} [N·m]")
                        labels = [t.get_text() for t in run.get_legend().get_texts()]
                        for want in (f"r{j + 1}", f"band {j + 1}", f"true τ_e{j + 1}", "onset", "detection (link 4)"):
                            self.assertIn(want, labels)
                        lo, hi = block[2 * j + 1].get_xlim()
                        self.assertLess(hi - lo, 0.2)  # a zoom, not the run
                    self.assertTrue(
                        any(t.get_text().startswith("estimate |F̂|") for t in block[-1].get_legend().get_texts())
                    )
                plt.close(fig)
        case = "flexible_500hz"
        png = os.path.join(self.dir, f"{case}_contact_replay.png")
        r = subprocess.run(
            [
                paths.REPO + "/.venv/bin/cdi-plot",
                self.replayed[case],
                "--truth",
                self.imported[case, "contact"],
                "--out",
                png,
                "--key-file",
                self.key_file,
            ],
            capture_output=True,
            text=True,
            timeout=300,
        )
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(png, "rb") as fh:
            head = fh.read(24)
        self.assertEqual(head[:8], b"\x89PNG\r\n\x1a\n")
        width, height = int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
        self.assertEqual((width, height), (1200, int(round(1.8 * J * len(OBSERVERS) * 80))))
        # --layout overlay: one row per observer, as for the planar arms.
        fig = plot.figure(
            self.replayed[case], truth_path=self.imported[case, "contact"], layout="overlay", key_file=self.key_file
        )
        self.assertEqual(len(fig.get_axes()), 3 * len(OBSERVERS))

    def test_what_the_importer_cannot_use_is_refused_by_name(self) -> None:
        csv_path = self.csv["rigid_500hz", "contact"]
        with open(csv_path) as f:
            lines = f.read().splitlines()

        def variant(
            name: str,
            header_edit: Callable[[str], str] | None = None,
            columns_edit: Callable[[list[str]], list[str]] | None = None,
        ) -> str:
            ls = list(lines)
            if header_edit:
                ls[1] = header_edit(ls[1])
            if columns_edit:
                ls = [ls[0]] + [",".join(columns_edit(x.split(","))) for x in ls[1:]]
            p = os.path.join(self.dir, name)
            with open(p, "w") as f:
                f.write("\n".join(ls) + "\n")
            return p

        force = ["--force-link", "4", "--force-point", *FORCE_POINT]
        cases = {
            "joint 8": (
                variant("q8.csv", header_edit=lambda h: h.replace("q7 [rad]", "q8 [rad]")),
                force,
                True,
                ["row 2", "column 'q8 [rad]'", "q1..q7", "panda has 7 joints", "--ignore-column"],
            ),
            "no fz": (
                variant("nofz.csv", columns_edit=lambda c: c[:-1]),
                force,
                True,
                ["row 2", "2 of fx, fy, fz", "3-D vector"],
            ),
            "current without constants": (
                csv_path,
                force,
                False,
                ["row 2", "column 'i1 [A]'", "--torque-constant", "--gear-ratio"],
            ),
            "tau and current": (
                variant("both.csv", header_edit=lambda h: h.replace("i2 [A]", "tau1 [N*m]")),
                force,
                True,
                ["row 2", "one torque source per joint", "'tau1 [N*m]' or 'i1 [A]'"],
            ),
            "not at 1 kHz": (
                csv_path,
                force + ["--rate", "1000"],
                True,
                ["rows 0.002 s apart (median; 500 Hz)", "within [0.5, 1.5] / --rate 1000 Hz", "leave --rate out"],
            ),
            "force point in 2-D": (
                csv_path,
                ["--force-link", "4", "--force-point", "0", "0.1"],
                True,
                ["--force-point X Y Z", "spatial arm"],
            ),
            "ignoring a column it lacks": (
                csv_path,
                force + ["--ignore-column", "temp2"],
                True,
                ["value 'temp2'", "a column of the header for --ignore-column"],
            ),
        }
        # The rigid arm's recording given as the flexible arm's: no motor encoders.
        cases["flexible arm without motor encoders"] = (
            csv_path,
            force,
            True,
            ["row 2", "column 'theta1'", "<missing>"],
        )
        for name, (path, args, currents, needles) in cases.items():
            with self.subTest(name):
                out = os.path.join(self.dir, "refused.lcm")
                arm = ARMS["flexible"] if name.startswith("flexible") else PANDA
                r = self.cdi_import(path, "--out", out, *args, currents=currents, arm=arm)
                self.assertNotEqual(r.returncode, 0, name)
                for needle in needles:
                    self.assertIn(needle, r.stderr)
                self.assertIn(path, r.stderr)
                self.assertFalse(os.path.exists(out), f"{name}: a log was written")
        # A gear ratio per joint of the wrong count is refused before reading.
        r = subprocess.run(
            [
                paths.app("cdi-import"),
                csv_path,
                "--arm",
                paths.config(PANDA),
                "--out",
                os.path.join(self.dir, "refused.lcm"),
                "--torque-constant",
                "0.2",
                "--gear-ratio",
                "100",
                "50",
                "--key-file",
                self.key_file,
            ],
            capture_output=True,
            text=True,
        )
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("--gear-ratio: 2 values: expected 1 (every joint) or 7 (one per joint)", r.stderr)
        # A planar arm has no z: an fz column is refused, naming the arm.
        planar = os.path.join(self.dir, "planar_fz.csv")
        with open(planar, "w") as f:
            f.write(
                "t [s],q1 [rad],q2 [rad],qd1 [rad/s],qd2 [rad/s],tau1 [N*m],tau2 [N*m],fx [N],fy [N],fz [N]\n"
                "0,0,0,0,0,0,0,0,0,0\n0.001,0,0,0,0,0,0,0,0,0\n"
            )
        r = subprocess.run(
            [
                paths.app("cdi-import"),
                planar,
                "--arm",
                paths.config("config/arms/rigid_2link.yaml"),
                "--out",
                os.path.join(self.dir, "refused.lcm"),
                "--key-file",
                self.key_file,
                "--force-link",
                "2",
                "--force-point",
                "0.4",
                "0",
            ],
            capture_output=True,
            text=True,
        )
        self.assertNotEqual(r.returncode, 0)
        for needle in (planar, "row 1", "column 'fz [N]'", "planar arm", "--ignore-column fz"):
            self.assertIn(needle, r.stderr)


if __name__ == "__main__":
    unittest.main()
