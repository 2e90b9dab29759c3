"""Data users bring, and plots people can read:
- a CSV made from a cdi run's own log imports (cdi-import) into a log on
  which replay reproduces the original detections, bit for bit, on the rigid
  and on the flexible arm;
- malformed CSVs (missing column, non-numeric cell, time going backwards or
  repeated, wrong units) are refused with the row and column named, exit code != 0,
  and no log written;
- thresholds calibrate from an imported collision-free recording alone
  (cdi-calibrate --log), and detect the collision in the imported rest;
- cdi-plot draws a figure for every kind of log (live, replayed, imported),
  one row of panels per observer with its title, axis labels and legend."""

import csv
import os
import subprocess
import unittest
from collections.abc import Callable, Sequence
from typing import Any

import support
from cdi_tools import auth, launcher, logs, paths, plot

CASE_A = "config/scenarios/paper_case_a.yaml"
CASE_B = "config/scenarios/paper_case_b.yaml"
ARMS = {"rigid": "config/arms/rigid_2link.yaml", "flexible": "config/arms/flexible_2link.yaml"}
OBSERVERS = [
    "config/observers/first_order.yaml",
    "config/observers/second_order_low_gain.yaml",
    "config/observers/momentum_glr.yaml",
]
NAMES = ["first_order", "second_order_low_gain", "momentum_glr"]
F = "{:.17g}".format


def log_to_csv(
    log_path: str, csv_path: str, flexible: bool, force_columns: bool = True, until: float | None = None
) -> None:
    """What a lab would record: time, encoders, motor torque, and (here from
    ground truth) the measured contact force; optionally only before `until` [s]."""
    log = logs.read(log_path)
    states = [m for m in logs.messages(log, "ARM_STATE") if until is None or m.sim_time < until]
    truth = {m.step: m for m in logs.messages(log, "GROUND_TRUTH")}
    header = ["t [s]", "q1 [rad]", "q2 [rad]", "qd1 [rad/s]", "qd2 [rad/s]", "tau1 [N*m]", "tau2 [N*m]"]
    if flexible:
        header += ["theta1 [rad]", "theta2 [rad]", "thetad1 [rad/s]", "thetad2 [rad/s]"]
    if force_columns:
        header += ["fx [N]", "fy [N]"]
    with open(csv_path, "w", newline="") as f:
        f.write("# exported from a cdi log by test_import_plot\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        for m in states:
            row = [F(m.sim_time), *map(F, m.q), *map(F, m.qd), *map(F, m.tau_motor)]
            if flexible:
                row += [*map(F, m.theta), *map(F, m.thetad)]
            if force_columns:
                fs = truth[m.step].forces
                row += [F(sum(x.force_world[0] for x in fs)), F(sum(x.force_world[1] for x in fs))]
            w.writerow(row)


def replay(arm: str, thresholds: Sequence[str], log_path: str, out_path: str) -> logs.Log:
    """Replays with the log's key (the run's, or the one that signed the imports)."""
    key = logs.run_key_file(log_path) or ImportAndPlot.key_file
    rc = subprocess.run(
        launcher.observer_argv(arm, OBSERVERS, thresholds)
        + ["--key-file", key]
        + ["--input-url", f"file://{log_path}?speed=0", "--lcm-url", f"file://{out_path}?mode=w"],
        capture_output=True,
        timeout=120,
    )
    assert rc.returncode == 0, rc.stderr.decode()
    return logs.read(out_path)


def cdi_import(*args: str) -> "subprocess.CompletedProcess[str]":
    """cdi-import signing with the key of the directory it writes into (ImportAndPlot.dir)."""
    return subprocess.run(
        [paths.app("cdi-import"), *args, "--key-file", ImportAndPlot.key_file],
        capture_output=True,
        text=True,
        timeout=60,
    )


class ImportAndPlot(unittest.TestCase):
    # set by setUpClass
    dir: str
    key_file: str
    runs: dict[str, Any]
    imported_replay: dict[str, list[logs.Event]]  # the first arm's replay of its import (a logs.Log)

    @classmethod
    def setUpClass(cls) -> None:
        support.require_private_netns(cls)
        cls.dir = support.out_dir("import")
        cls.key_file = auth.write_key_file(os.path.join(cls.dir, "imports.key"))  # signs the imports
        cls.runs = {}
        for port, (arm, case) in zip((17751, 17752), (("rigid", CASE_A), ("flexible", CASE_B))):
            th = [
                launcher.calibrate(
                    ARMS[arm],
                    o,
                    os.path.join(cls.dir, f"th_{arm}_{i}.yaml"),
                    sensor="config/sensors/realistic.yaml",
                    extra=["--speeds", "2", "--table-speed", "2", "--duration", "5"],
                )
                for i, o in enumerate(OBSERVERS)
            ]
            path, _, _ = support.run_distributed(
                port,
                f"import-live-{arm}",
                [
                    ("observer", launcher.observer_argv(ARMS[arm], OBSERVERS, th)),
                    ("reaction", launcher.reaction_argv(ARMS[arm], case)),
                    (
                        "plant",
                        launcher.plant_argv(
                            ARMS[arm],
                            case,
                            sensor="config/sensors/realistic.yaml",
                            seed=7,
                            duration=6.6,
                            wait_for=("reaction", "observer"),
                        ),
                    ),
                ],
            )
            cls.runs[arm] = (path, th)

    def test_imported_recording_replays_to_the_same_detections(self) -> None:
        for arm, (live_path, th) in self.runs.items():
            with self.subTest(arm=arm):
                csv_path = os.path.join(self.dir, f"{arm}.csv")
                log_to_csv(live_path, csv_path, flexible=arm == "flexible")
                point = ["0.5", "0"] if arm == "rigid" else ["0.4", "0"]
                imported = os.path.join(self.dir, f"{arm}_imported.lcm")
                r = cdi_import(
                    csv_path,
                    "--arm",
                    paths.config(ARMS[arm]),
                    "--out",
                    imported,
                    "--force-link",
                    "1" if arm == "rigid" else "2",
                    "--force-point",
                    *point,
                )
                self.assertEqual(r.returncode, 0, r.stderr)
                live = logs.read(live_path)
                ilog = logs.read(imported)
                # The imported states are the live ones, byte for byte.
                self.assertEqual([raw for _, raw, _ in ilog["ARM_STATE"]], [raw for _, raw, _ in live["ARM_STATE"]])
                # Ground truth from the measured force: contact from the onset, τ_e = Jᵀ(q) F,
                # with J at the measured angles: |Δτ| ≤ |F|·0.9 m·|Δq|, |Δq| ≤ 5e-5 rad
                # (≈ 6σ of the realistic encoder) → 1e-4 N·m for the 2 N force.
                lt, it = logs.messages(live, "GROUND_TRUTH"), logs.messages(ilog, "GROUND_TRUTH")
                self.assertEqual([m.in_contact for m in it], [m.in_contact for m in lt])
                for a, b in zip(lt, it):
                    for j in range(2):
                        self.assertAlmostEqual(a.tau_ext[j], b.tau_ext[j], delta=1e-4)
                again = replay(ARMS[arm], th, imported, os.path.join(self.dir, f"{arm}_imported_replay.lcm"))
                for name in NAMES:
                    ch = f"OBSERVER_STATUS_{name}"
                    self.assertEqual([raw for _, raw, _ in again[ch]], [raw for _, raw, _ in live[ch]], ch)
                    self.assertEqual(
                        [raw for _, raw, _ in again[f"COLLISION_EVENT_{name}"]],
                        [raw for _, raw, _ in live[f"COLLISION_EVENT_{name}"]],
                    )
                self.assertTrue(any(logs.messages(live, f"COLLISION_EVENT_{n}") for n in NAMES), "nothing detected")
                self.__class__.imported_replay = getattr(self.__class__, "imported_replay", again)

    def test_malformed_csvs_are_refused_with_row_and_column(self) -> None:
        good = os.path.join(self.dir, "good.csv")
        log_to_csv(self.runs["rigid"][0], good, flexible=False, force_columns=False)
        with open(good) as f:
            lines = f.read().splitlines()

        # lines[0] comment, lines[1] header, lines[2..] rows; row numbers are 1-based file lines.
        def variant(name: str, edit: Callable[[list[str]], object]) -> str:
            ls = list(lines)
            edit(ls)
            p = os.path.join(self.dir, name)
            with open(p, "w") as f:
                f.write("\n".join(ls) + "\n")
            return p

        cases = {
            "missing_column": (
                variant(
                    "missing.csv",
                    lambda ls: [
                        ls.__setitem__(i, ",".join(ls[i].split(",")[:4] + ls[i].split(",")[5:]))
                        for i in range(1, len(ls))
                    ],
                ),
                ["row 2", "column 'qd2'", "<missing>"],
            ),
            "non_numeric": (
                variant("nonnum.csv", lambda ls: ls.__setitem__(10, ls[10].replace(ls[10].split(",")[2], "abc", 1))),
                ["row 11", "column 'q2 [rad]'", "'abc'", "a finite number"],
            ),
            "time_backwards": (
                variant("back.csv", lambda ls: ls.__setitem__(20, ls[18])),
                ["row 21", "column 't [s]'", "previous row's (row 20,", "time goes backwards (time must increase)"],
            ),
            "time_repeated": (
                variant("repeat.csv", lambda ls: ls.__setitem__(20, ls[19])),
                ["row 21", "column 't [s]'", "previous row's (row 20,", "the same time twice"],
            ),
            "wrong_units": (
                variant("units.csv", lambda ls: ls.__setitem__(1, ls[1].replace("qd1 [rad/s]", "qd1 [rpm]"))),
                ["row 2", "column 'qd1 [rpm]'", "'rpm'", "rad/s"],
            ),
        }
        for name, (path, needles) in cases.items():
            with self.subTest(name):
                out = os.path.join(self.dir, f"{name}.lcm")
                r = cdi_import(path, "--arm", paths.config(ARMS["rigid"]), "--out", out)
                self.assertNotEqual(r.returncode, 0, name)
                for n in needles:
                    self.assertIn(n, r.stderr)
                self.assertIn(path, r.stderr)
                self.assertFalse(os.path.exists(out), f"{name}: a log was written")
        r = cdi_import(good, "--arm", paths.config(ARMS["rigid"]), "--out", os.path.join(self.dir, "good.lcm"))
        self.assertEqual(r.returncode, 0, r.stderr)

    def test_thresholds_calibrate_from_an_imported_recording(self) -> None:
        # The lab's workflow: a collision-free recording (here the run before
        # its 6 s onset) imported, thresholds calibrated from it alone, then
        # the recording with the collision replayed against them.
        live_path, _ = self.runs["rigid"]
        free_csv = os.path.join(self.dir, "free.csv")
        log_to_csv(live_path, free_csv, flexible=False, force_columns=False, until=5.9)
        free_log = os.path.join(self.dir, "free.lcm")
        self.assertEqual(cdi_import(free_csv, "--arm", paths.config(ARMS["rigid"]), "--out", free_log).returncode, 0)
        th = []
        for i, o in enumerate(OBSERVERS):
            out = os.path.join(self.dir, f"th_from_recording_{i}.yaml")
            r = subprocess.run(
                [
                    paths.app("cdi-calibrate"),
                    "--insecure",  # the recording is read unauthenticated
                    "--arm",
                    paths.config(ARMS["rigid"]),
                    "--observer",
                    paths.config(o),
                    "--log",
                    free_log,
                    "--out",
                    out,
                ],
                capture_output=True,
                text=True,
            )
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(out) as f:
                self.assertIn(f"recording {free_log}", f.read())
            th.append(out)
        full_csv = os.path.join(self.dir, "full.csv")
        log_to_csv(live_path, full_csv, flexible=False)
        full_log = os.path.join(self.dir, "full.lcm")
        self.assertEqual(
            cdi_import(
                full_csv,
                "--arm",
                paths.config(ARMS["rigid"]),
                "--out",
                full_log,
                "--force-link",
                "1",
                "--force-point",
                "0.5",
                "0",
            ).returncode,
            0,
        )
        again = replay(ARMS["rigid"], th, full_log, os.path.join(self.dir, "full_replay.lcm"))
        for name in NAMES:  # no false alarm before the onset
            events = logs.messages(again, f"COLLISION_EVENT_{name}")
            self.assertTrue(all(e.sim_time >= 6.0 for e in events), f"{name}: false alarm")
        # A constant r0 from one recording is a wide band for the observers
        # (the low-gain one does not latch within the 0.6 s left); the GLR,
        # which needs no r0, latches within 50 ms on link 1 (case A).
        glr = logs.messages(again, "COLLISION_EVENT_momentum_glr")
        self.assertEqual(len(glr), 1)
        self.assertLess(glr[0].sim_time, 6.05)
        self.assertEqual(glr[0].link, 1)
        # A log that is not a recording of this arm is refused by name.
        r = subprocess.run(
            [
                paths.app("cdi-calibrate"),
                "--insecure",  # the recording is read unauthenticated
                "--arm",
                paths.config(ARMS["flexible"]),
                "--observer",
                paths.config(OBSERVERS[0]),
                "--log",
                os.path.join(self.dir, "nope.csv"),
                "--out",
                os.path.join(self.dir, "x.yaml"),
            ],
            capture_output=True,
            text=True,
        )
        self.assertNotEqual(r.returncode, 0)

    def test_cdi_plot_draws_every_kind_of_log_with_its_panels(self) -> None:
        live_path, th = self.runs["rigid"]
        replayed = os.path.join(self.dir, "plot_replay.lcm")
        replay(ARMS["rigid"], th, live_path, replayed)
        csv_path = os.path.join(self.dir, "plot.csv")
        log_to_csv(live_path, csv_path, flexible=False)
        imported = os.path.join(self.dir, "plot_imported.lcm")
        self.assertEqual(
            cdi_import(
                csv_path,
                "--arm",
                paths.config(ARMS["rigid"]),
                "--out",
                imported,
                "--force-link",
                "1",
                "--force-point",
                "0.5",
                "0",
            ).returncode,
            0,
        )
        imported_replay = os.path.join(self.dir, "plot_imported_replay.lcm")
        replay(ARMS["rigid"], th, imported, imported_replay)
        # A replay's log holds the observers' output only: its ground truth comes from the replayed input.
        for path, truth in (
            (live_path, None),
            (self.runs["flexible"][0], None),
            (replayed, live_path),
            (imported_replay, imported),
        ):
            with self.subTest(log=os.path.basename(path)):
                # The key that signed it: a replay is signed with its input's key.
                key = logs.run_key_file(truth or path) or self.key_file
                fig = plot.figure(path, truth_path=truth, key_file=key)
                axes = fig.get_axes()
                self.assertEqual(len(axes), 3 * len(NAMES))
                for row, name in enumerate(sorted(NAMES)):  # cdi-plot's order: by name
                    a, z, f = axes[3 * row : 3 * row + 3]
                    self.assertEqual(a.get_title(), f"{name}: residual and band")
                    self.assertEqual(z.get_title(), f"{name}: zoom at detection")
                    self.assertEqual(f.get_title(), f"{name}: force estimate")
                    self.assertEqual(a.get_ylabel(), "residual r [N·m]")
                    self.assertEqual(f.get_ylabel(), "force [N]")
                    labels = [t.get_text() for t in a.get_legend().get_texts()]
                    for want in ("r1", "r2", "band 1", "true τ_e1", "onset"):
                        self.assertIn(want, labels)
                    self.assertTrue(any(lbl.startswith("detection (link") for lbl in labels), labels)
                    self.assertTrue(
                        any(
                            lbl.startswith("estimate |F̂|") for lbl in (t.get_text() for t in f.get_legend().get_texts())
                        )
                    )
                    lo, hi = z.get_xlim()
                    self.assertLess(hi - lo, 0.2)  # a zoom, not the run
                # Through the command line: a PNG of the right size.
                png = path.replace(".lcm", ".png")
                r = subprocess.run(
                    [paths.REPO + "/.venv/bin/cdi-plot", path, "--out", png, "--key-file", key]
                    + (["--truth", truth] if truth else []),
                    capture_output=True,
                    text=True,
                    timeout=120,
                )
                self.assertEqual(r.returncode, 0, r.stderr)
                with open(png, "rb") as fh:
                    head = fh.read(24)
                self.assertEqual(head[:8], b"\x89PNG\r\n\x1a\n")
                width, height = int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
                self.assertEqual((width, height), (1200, int(3.6 * len(NAMES) * 80)))
        # An observer the log does not have is an error that names what it has.
        r = subprocess.run(
            [paths.REPO + "/.venv/bin/cdi-plot", live_path, "--observer", "nope"], capture_output=True, text=True
        )
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("first_order", r.stderr)

    def test_cdi_plot_refuses_a_damaged_log_and_its_own_input(self) -> None:
        live_path, _ = self.runs["rigid"]
        with open(live_path, "rb") as fh:
            whole = fh.read()
        cut = os.path.join(self.dir, "cut.lcm")
        with open(cut, "wb") as fh:
            fh.write(whole[: len(whole) - 7])  # ends inside its last event
        png = os.path.join(self.dir, "cut.png")
        key = ["--key-file", support.run_key(live_path)]
        r = subprocess.run(
            [paths.REPO + "/.venv/bin/cdi-plot", cut, "--out", png, *key], capture_output=True, text=True, timeout=120
        )
        self.assertEqual(r.returncode, 4, r.stderr)
        self.assertIn("truncated: the file ends inside event", r.stderr)
        self.assertIn("nothing written", r.stderr)
        self.assertFalse(os.path.exists(png))
        # Asked for, the whole events are plotted.
        r = subprocess.run(
            [paths.REPO + "/.venv/bin/cdi-plot", cut, "--out", png, "--allow-damaged", *key],
            capture_output=True,
            text=True,
            timeout=120,
        )
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(png, "rb") as fh:
            self.assertEqual(fh.read(8), b"\x89PNG\r\n\x1a\n")
        # The output may not be the log it plots; the log stays as it was.
        r = subprocess.run(
            [paths.REPO + "/.venv/bin/cdi-plot", cut, "--out", cut, "--allow-damaged", *key],
            capture_output=True,
            text=True,
            timeout=120,
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("is the same file as the input", r.stderr)
        with open(cut, "rb") as fh:
            self.assertEqual(fh.read(), whole[: len(whole) - 7])
        # A device (no end to read to) is refused, with or without --allow-damaged.
        r = subprocess.run(
            [paths.REPO + "/.venv/bin/cdi-plot", "/dev/zero", "--out", png, "--allow-damaged"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertIn("/dev/zero: not a regular file", r.stderr)
        # A bad option is a usage error (64), the exit codes are in --help.
        r = subprocess.run(
            [paths.REPO + "/.venv/bin/cdi-plot", cut, "--layout", "nope"], capture_output=True, text=True
        )
        self.assertEqual(r.returncode, 64, r.stderr)
        r = subprocess.run([paths.REPO + "/.venv/bin/cdi-plot", "--help"], capture_output=True, text=True)
        self.assertIn("4 damaged replay log", r.stdout)
        self.assertIsNone(logs.structure_problem(live_path))


if __name__ == "__main__":
    unittest.main()
