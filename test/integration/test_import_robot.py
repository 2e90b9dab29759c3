"""A 7-joint robot's recording at 500 Hz, as a lab would bring it: the rigid
Franka Panda (config/robots/panda.yaml) runs in cdi's own closed loop over
LCM (cdi-plant and cdi-reaction as processes, realistic encoders, lcm-logger
records), once collision-free and once with 5 N on the middle of link 4
(config/scenarios/panda_link4.yaml, onset 2.6 s). Each log becomes a CSV at
500 Hz (every other 1 kHz sample; the torque column is the mean of the two
1 ms torques of its 2 ms period, as motor currents i_j = τ_j / (N·KT_j); an
extra temperature column the importer is told to ignore). Then:
- cdi-import --rate 500 --torque-constant .. --gear-ratio .. turns them into
  logs at 500 Hz (control period 2 ms, one step per row), the torques back
  from the currents, the measured force as ground truth τ_e = Jᵀ(q) F;
- cdi-calibrate --log --rate 500 calibrates thresholds from the free
  recording alone; cdi-observer --rate 500 replays the contact recording:
  nothing fires before the contact, the GLR latches after it and names link 4;
- a log at another rate than --rate is refused by cdi-observer and
  cdi-calibrate, naming the rate to give;
- cdi-plot draws the 7-joint replay, a row of panels per joint;
- n-joint CSVs the importer cannot use are refused by name, nothing written."""
import csv
import os
import subprocess
import unittest

import support
from cdi_tools import auth, launcher, logs, paths, plot

PANDA = "config/robots/panda.yaml"
SCENARIO = "config/scenarios/panda_link4.yaml"
SENSOR = "config/sensors/realistic.yaml"
OBSERVERS = ["config/observers/momentum_glr.yaml", "config/observers/sliding_mode.yaml"]
NAMES = ["momentum_glr", "sliding_mode"]
ONSET = 2.6  # [s], the scenario's force
FORCE_POINT = ["-0.04125", "0.192", "0.0"]  # the scenario's point on link 4 [m]
# Seven joints: as in test_robot (IsolationOptions, docs/guides/own-robot.md).
ISOLATION = ["--isolation-persistence", "3", "--episode-gap", "100"]
# The lab's motor data: torque constants per joint [N·m/A], one gear ratio for all.
TORQUE_CONSTANT = [0.22, 0.22, 0.22, 0.18, 0.12, 0.12, 0.12]
GEAR_RATIO = 100.0
J = 7
F = "{:.17g}".format


def free_scenario(path):
    """panda_link4's motion without its force, 6 s."""
    with open(paths.config(SCENARIO)) as f:
        text = f.read()
    text = text[:text.index("forces:")] + "forces: []\n"
    text = text.replace("name: panda_link4", "name: panda_free").replace("duration: 4.0", "duration: 6.0")
    with open(path, "w") as f:
        f.write(text)
    return path


def log_to_csv_500hz(log_path, csv_path, force_columns):
    """The 1 kHz run recorded at 500 Hz: the states at even steps; the motor
    current of the mean torque over the 2 ms period that ended there (the
    momentum the observers integrate over a period is that mean times the
    period); the world force on the arm from ground truth; a column the
    importer is told to ignore. Returns the 1 kHz states it kept."""
    log = logs.read(log_path)
    states = logs.messages(log, "ARM_STATE")
    truth = {m.step: m for m in logs.messages(log, "GROUND_TRUTH")}
    by_step = {m.step: m for m in states}
    header = (["t [s]"] + [f"q{j} [rad]" for j in range(1, J + 1)] + [f"qd{j} [rad/s]" for j in range(1, J + 1)]
              + [f"i{j} [A]" for j in range(1, J + 1)] + ["temp1 [degC]"])
    if force_columns:
        header += ["fx [N]", "fy [N]", "fz [N]"]
    kept = []
    with open(csv_path, "w", newline="") as f:
        f.write("# a 1 kHz cdi run of the Panda, recorded at 500 Hz (test_import_robot)\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for m in states:
            if m.step % 2:
                continue
            prev = by_step.get(m.step - 1)
            tau = [(a + b) / 2 for a, b in zip(prev.tau_motor, m.tau_motor)] if prev else list(m.tau_motor)
            amps = [t / (GEAR_RATIO * kt) for t, kt in zip(tau, TORQUE_CONSTANT)]
            row = [F(m.sim_time), *map(F, m.q), *map(F, m.qd), *map(F, amps), "41.5"]
            if force_columns:
                fs = truth[m.step].forces
                row += [F(sum(x.force_world[k] for x in fs)) for k in range(3)]
            w.writerow(row)
            kept.append((m, tau))
    return kept


class ImportRobot(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        support.require_private_netns(cls)
        cls.dir = support.out_dir("import_robot")
        cls.key_file = auth.write_key_file(os.path.join(cls.dir, "imports.key"))  # signs the imports
        free = free_scenario(os.path.join(cls.dir, "panda_free.yaml"))
        cls.live = {}
        for port, (kind, scenario, seed, duration) in zip((17761, 17762), (("free", free, 11, 6.0),
                                                                         ("contact", SCENARIO, 12, 3.6))):
            path, codes, _ = support.run_distributed(port, f"import-robot-{kind}", [
                ("reaction", launcher.reaction_argv(PANDA, scenario)),
                ("plant", launcher.plant_argv(PANDA, scenario, sensor=SENSOR, seed=seed, duration=duration,
                                              wait_for=("reaction",)))])
            assert codes == {"reaction": 0, "plant": 0}, codes
            cls.live[kind] = path
        cls.csv, cls.kept, cls.imported = {}, {}, {}
        for kind in ("free", "contact"):
            cls.csv[kind] = os.path.join(cls.dir, f"{kind}_500hz.csv")
            cls.kept[kind] = log_to_csv_500hz(cls.live[kind], cls.csv[kind], force_columns=kind == "contact")
            cls.imported[kind] = os.path.join(cls.dir, f"{kind}_500hz.lcm")
            force = ["--force-link", "4", "--force-point", *FORCE_POINT] if kind == "contact" else []
            r = cls.cdi_import(cls.csv[kind], "--out", cls.imported[kind], "--rate", "500", *force)
            assert r.returncode == 0, r.stderr
            cls.import_stdout = getattr(cls, "import_stdout", r.stdout)
        cls.thresholds = []
        for i, o in enumerate(OBSERVERS):
            out = os.path.join(cls.dir, f"th_{i}.yaml")
            r = cls.calibrate(o, out, "--rate", "500")
            assert r.returncode == 0, r.stderr
            cls.thresholds.append(out)
        cls.replayed = os.path.join(cls.dir, "contact_500hz_replay.lcm")
        cls.replay_result = cls.replay(cls.imported["contact"], cls.replayed, "--rate", "500")
        assert cls.replay_result.returncode == 0, cls.replay_result.stderr

    @classmethod
    def cdi_import(cls, csv_path, *args, arm=PANDA, currents=True):
        motor = (["--torque-constant", *map(str, TORQUE_CONSTANT), "--gear-ratio", str(GEAR_RATIO)]
                 if currents else [])
        return subprocess.run([paths.app("cdi-import"), csv_path, "--arm", paths.config(arm), *motor,
                               "--ignore-column", "temp1", "--key-file", cls.key_file, *args],
                              capture_output=True, text=True, timeout=120)

    @classmethod
    def calibrate(cls, observer, out, *args):
        return subprocess.run([paths.app("cdi-calibrate"), "--arm", paths.config(PANDA), "--observer",
                               paths.config(observer), "--log", cls.imported["free"], "--key-file", cls.key_file,
                               "--out", out, *args], capture_output=True, text=True, timeout=300)

    @classmethod
    def replay(cls, log_path, out_path, *args):
        return subprocess.run(launcher.observer_argv(PANDA, OBSERVERS, cls.thresholds, extra=ISOLATION) +
                              ["--key-file", cls.key_file, "--input-url", f"file://{log_path}?speed=0",
                               "--lcm-url", f"file://{out_path}?mode=w", *args],
                              capture_output=True, text=True, timeout=300)

    def test_imported_at_500_hz_with_torques_from_currents(self):
        self.assertIn("control period 0.002 s (--rate 500 Hz); 0 gaps", self.import_stdout)
        self.assertIn("motor torque from current (gear ratio x torque constant) on joints 1, 2, 3, 4, 5, 6, 7",
                      self.import_stdout)
        self.assertIn("ignored column 'temp1 [degC]'", self.import_stdout)
        for kind in ("free", "contact"):
            with self.subTest(kind=kind):
                states = logs.messages(logs.read(self.imported[kind]), "ARM_STATE")
                kept = self.kept[kind]
                self.assertEqual(len(states), len(kept))
                self.assertEqual([m.step for m in states], list(range(len(kept))))  # one step per row
                self.assertTrue(all(m.control_period == 0.002 and m.num_joints == J for m in states))
                for m, (live, tau) in zip(states, kept):
                    self.assertEqual(list(m.q), list(live.q))  # printed with 17 digits: exact
                    self.assertEqual(m.sim_time, live.sim_time)
                    # τ = N·KT·(τ/(N·KT)): a few roundings of a double.
                    for a, b in zip(m.tau_motor, tau):
                        self.assertAlmostEqual(a, b, delta=1e-12 * max(1.0, abs(b)))
        # Ground truth from the measured force at the measured angles: contact
        # exactly where the live run had it; τ_e = Jᵀ(q̃) F against the live
        # Jᵀ(q) F differs by at most |F|·L·Σ|q̃ − q| to first order, L = 1.5 m
        # bounding the distance of any of the Panda's joint axes to the point.
        live_truth = {m.step: m for m in logs.messages(logs.read(self.live["contact"]), "GROUND_TRUTH")}
        imported = logs.messages(logs.read(self.imported["contact"]), "GROUND_TRUTH")
        self.assertEqual(len(imported), len(self.kept["contact"]))
        self.assertTrue(any(m.in_contact for m in imported))
        for m in imported:
            t = live_truth[2 * m.step]
            self.assertEqual(m.in_contact, t.in_contact)
            if m.in_contact:
                self.assertEqual(m.forces[0].link, 4)
                dq = sum(abs(a - b) for a, b in zip(m.q, t.q))
                for a, b in zip(m.tau_ext, t.tau_ext):
                    self.assertAlmostEqual(a, b, delta=5.0 * 1.5 * dq + 1e-12)

    def test_calibrated_at_500_hz_the_replay_finds_link_4_and_nothing_before(self):
        for th in self.thresholds:
            with open(th) as f:
                self.assertIn(f"recording {self.imported['free']}", f.read())
        log = logs.read(self.replayed)
        n = len(self.kept["contact"])
        for name in NAMES:
            statuses = logs.messages(log, f"OBSERVER_STATUS_{name}")
            self.assertEqual([m.step for m in statuses], list(range(n)), name)
            self.assertTrue(all(m.steps_lost == 0 for m in statuses), name)
            events = logs.messages(log, f"COLLISION_EVENT_{name}")
            self.assertTrue(all(e.sim_time >= ONSET for e in events), f"{name}: false alarm before the contact")
            self.assertFalse(any(m.collision for m in statuses if m.sim_time < ONSET), name)
        # Each latches once after the force and names link 4, within 0.1 s
        # (test_robot: within 50 ms at 1 kHz with thresholds from
        # simulation; here from one 6 s recording, at half the samples).
        for name in NAMES:
            events = logs.messages(log, f"COLLISION_EVENT_{name}")
            self.assertEqual(len(events), 1, name)
            self.assertLess(events[0].sim_time, ONSET + 0.1, name)
            self.assertEqual(events[0].link, 4, name)
            self.assertEqual(logs.messages(log, f"OBSERVER_STATUS_{name}")[-1].collision_link, 4, name)

    def test_a_log_at_another_rate_is_refused_naming_the_rate(self):
        out = os.path.join(self.dir, "wrong_rate_replay.lcm")
        r = self.replay(self.imported["contact"], out)  # the default --rate 1000
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("control period 0.002 s (500 Hz) in the log: expected --rate 500 (given: 1000 Hz)", r.stderr)
        # Nothing of the log was applied: the output holds the fault, no status.
        out_log = logs.read(out)
        self.assertFalse(any(ch.startswith("OBSERVER_STATUS") for ch in out_log))
        self.assertIn("expected --rate 500", logs.messages(out_log, "HEALTH")[-1].fault_text)
        r = self.calibrate(OBSERVERS[0], os.path.join(self.dir, "th_wrong.yaml"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("control period 0.002 s (500 Hz): expected --rate 500 (given: 1000 Hz)", r.stderr)
        self.assertIn(self.imported["free"], r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "th_wrong.yaml")))

    def test_cdi_plot_draws_seven_joints_at_500_hz(self):
        fig = plot.figure(self.replayed, truth_path=self.imported["contact"])
        axes = fig.get_axes()
        self.assertEqual(len(axes), len(NAMES) * (2 * J + 1))  # per joint run and zoom, one force panel
        self.assertIn("7 joints, 500 Hz", fig._suptitle.get_text())
        for row, name in enumerate(sorted(NAMES)):
            block = axes[row * (2 * J + 1):(row + 1) * (2 * J + 1)]
            self.assertEqual(block[0].get_title(), f"{name}: residual and band")
            self.assertEqual(block[-1].get_title(), f"{name}: force estimate")
            for j in range(J):
                run = block[2 * j]
                self.assertEqual(run.get_ylabel(), f"r{j + 1} [N·m]")
                labels = [t.get_text() for t in run.get_legend().get_texts()]
                self.assertIn(f"r{j + 1}", labels)
                self.assertIn(f"true τ_e{j + 1}", labels)
                self.assertIn("onset", labels)
            lo, hi = block[1].get_xlim()
            self.assertLess(hi - lo, 0.2)  # a zoom, not the run
        glr = sorted(NAMES).index("momentum_glr") * (2 * J + 1)
        labels = [t.get_text() for t in axes[glr].get_legend().get_texts()]
        self.assertIn("detection (link 4)", labels)
        png = os.path.join(self.dir, "contact_500hz_replay.png")
        r = subprocess.run([paths.REPO + "/.venv/bin/cdi-plot", self.replayed, "--truth", self.imported["contact"],
                            "--out", png], capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(png, "rb") as fh:
            head = fh.read(24)
        self.assertEqual(head[:8], b"\x89PNG\r\n\x1a\n")
        width, height = int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
        self.assertEqual((width, height), (1200, int(round(1.8 * J * len(NAMES) * 80))))

    def test_what_the_importer_cannot_use_is_refused_by_name(self):
        with open(self.csv["contact"]) as f:
            lines = f.read().splitlines()

        def variant(name, header_edit=None, columns_edit=None):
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
            "joint 8": (variant("q8.csv", header_edit=lambda h: h.replace("q7 [rad]", "q8 [rad]")), force, True,
                        ["row 2", "column 'q8 [rad]'", "q1..q7", "panda has 7 joints", "--ignore-column"]),
            "no fz": (variant("nofz.csv", columns_edit=lambda c: c[:-1]), force, True,
                      ["row 2", "2 of fx, fy, fz", "3-D vector"]),
            "current without constants": (self.csv["contact"], force, False,
                                          ["row 2", "column 'i1 [A]'", "--torque-constant", "--gear-ratio"]),
            "tau and current": (variant("both.csv", header_edit=lambda h: h.replace("i2 [A]", "tau1 [N*m]")),
                                force, True, ["row 2", "one torque source per joint", "'tau1 [N*m]' or 'i1 [A]'"]),
            "not at 1 kHz": (self.csv["contact"], force + ["--rate", "1000"], True,
                             ["rows every 0.002 s on average (500 Hz)", "--rate 500"]),
            "force point in 2-D": (self.csv["contact"], ["--force-link", "4", "--force-point", "0", "0.1"], True,
                                   ["--force-point X Y Z", "spatial arm"]),
            "ignoring a column it lacks": (self.csv["contact"], force + ["--ignore-column", "temp2"], True,
                                           ["value 'temp2'", "a column of the header for --ignore-column"]),
        }
        for name, (path, args, currents, needles) in cases.items():
            with self.subTest(name):
                out = os.path.join(self.dir, "refused.lcm")
                r = self.cdi_import(path, "--out", out, *args, currents=currents)
                self.assertNotEqual(r.returncode, 0, name)
                for needle in needles:
                    self.assertIn(needle, r.stderr)
                self.assertIn(path, r.stderr)
                self.assertFalse(os.path.exists(out), f"{name}: a log was written")
        # A gear ratio per joint of the wrong count is refused before reading.
        r = subprocess.run([paths.app("cdi-import"), self.csv["free"], "--arm", paths.config(PANDA), "--out",
                            os.path.join(self.dir, "refused.lcm"), "--torque-constant", "0.2", "--gear-ratio",
                            "100", "50", "--key-file", self.key_file], capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("--gear-ratio: 2 values: expected 1 (every joint) or 7 (one per joint)", r.stderr)
        # A planar arm has no z: an fz column is refused, naming the arm.
        planar = os.path.join(self.dir, "planar_fz.csv")
        with open(planar, "w") as f:
            f.write("t [s],q1 [rad],q2 [rad],qd1 [rad/s],qd2 [rad/s],tau1 [N*m],tau2 [N*m],fx [N],fy [N],fz [N]\n"
                    "0,0,0,0,0,0,0,0,0,0\n0.001,0,0,0,0,0,0,0,0,0\n")
        r = subprocess.run([paths.app("cdi-import"), planar, "--arm", paths.config("config/arms/rigid_2link.yaml"),
                            "--out", os.path.join(self.dir, "refused.lcm"), "--key-file", self.key_file,
                            "--force-link", "2", "--force-point", "0.4", "0"], capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        for needle in (planar, "row 1", "column 'fz [N]'", "planar arm", "--ignore-column fz"):
            self.assertIn(needle, r.stderr)

if __name__ == "__main__":
    unittest.main()
