"""Sample times as robots log them (docs/guides/recording.md, Sample times).

A cdi run of the rigid planar arm at 2 kHz (paper case A's motion, both
joints at 2 rad/s, with 6 N on the end of link 1 from 6 s: 3 N·m; cdi-plant
and cdi-reaction over LCM, realistic encoders) is written twice as a lab would log it:
- on a regular 1 kHz grid (every second state);
- re-timed as a real controller logs (intervals of 0.5 to 9 ms, most of
  them 1 ms, and four lost cycles of 10 to 48 ms before the contact).
Each row's torque is the mean over its interval (the momentum the observers
integrate), its velocity the 1 ms backward difference of the angles (a
1 kHz sensor's). Both import with no rate given, at 1000 Hz nominal; one
threshold per shipped 1 kHz detector is calibrated from both recordings'
collision-free parts (cdi-calibrate --log, twice), so that the two replays
differ only in their sample times. Replayed:
- every detector is armed on at least 99 % of the samples after the
  settle, on both recordings;
- on the samples both hold, the first-order observer's residuals agree
  within 10 % of its band;
- nothing fires before the contact (the GLR on the irregular recording
  excepted: docs/reference/known-problems.md), and the latch times are printed.
A recording whose gaps exceed the detectors' bridging is not a silent exit
0: the replay exits 7 and calibration refuses the threshold."""

import os
import random
import re
import subprocess
import unittest
from typing import Any

import support
from cdi_tools import auth, launcher, logs, paths

ARM = "config/arms/rigid_2link.yaml"
SCENARIO = "config/scenarios/paper_case_a.yaml"
SENSOR = "config/sensors/realistic.yaml"
# The first-order observer is discretized exactly for any interval
# (momentum_observer.h): on the samples the two recordings share, its
# residual differs by the trapezoid rule's β over the irregular intervals
# (mN·m) and by its noise, filtered from two different sets of samples (its
# noise std, a few % of the band): within 10 % of the band's half-width.
# The second-order observers pass more of the noise (the high-gain one most):
# their residuals at a common time differ by their noise, not by the time
# handling, and are not compared.
EXACT = ["first_order"]
OBSERVERS = [
    "config/observers/first_order.yaml",
    "config/observers/second_order.yaml",
    "config/observers/second_order_low_gain.yaml",
    "config/observers/momentum_glr.yaml",
    "config/observers/sliding_mode.yaml",
    "config/observers/kalman.yaml",
]
ONSET = 6.0  # [s], the scenario's force
FREE_UNTIL = 5.9  # [s]: the collision-free part the thresholds are calibrated on
HALF_MS = 0.5e-3  # the run's control period [s]
# Lost cycles, before the contact: (time [s], length in 0.5 ms periods).
GAPS = [(2.2, 20), (3.3, 50), (4.4, 80), (5.5, 96)]
F = "{:.17g}".format
NOT_ARMED = 7  # ExitCode::kNotArmed


def irregular_indices(count: int, seed: int = 28) -> list[int]:
    """Indices into the 2 kHz states as a jittered logger keeps them: steps of
    one period (0.5 ms) 10 % of the time, two (1 ms) 80 %, three to 18
    (1.5 to 9 ms) 10 %, and the lost cycles of GAPS."""
    rng = random.Random(seed)
    gaps = {round(t / HALF_MS): n for t, n in GAPS}
    out, k = [0], 0
    while True:
        u = rng.random()
        step = 1 if u < 0.1 else 2 if u < 0.9 else rng.randint(3, 18)
        for at in [a for a in gaps if k < a <= k + step]:
            step = at - k + gaps.pop(at)
        k += step
        if k >= count:
            return out
        out.append(k)


def write_csv(states: list[Any], kept: list[int], path: str, until: float = float("inf")) -> None:
    """The kept states as CSV rows; each row's torque the mean of the run's
    torques over the interval that ended at it (each state carries the
    torque applied over the period before it), its velocity the angles'
    backward difference over 1 ms (two of the run's periods)."""
    with open(path, "w") as f:
        f.write("# a 2 kHz cdi run of the rigid planar arm, logged by test_sample_times\n")
        f.write("t [s],q1 [rad],q2 [rad],qd1 [rad/s],qd2 [rad/s],tau1 [N*m],tau2 [N*m]\n")
        previous = None
        for k in kept:
            m = states[k]
            if m.sim_time >= until:
                break
            period = [states[i].tau_motor for i in range((previous + 1) if previous is not None else k, k + 1)]
            tau = [sum(c) / len(period) for c in zip(*period)]
            qd = [(a - b) / (2 * HALF_MS) for a, b in zip(m.q, states[k - 2].q)] if k >= 2 else m.qd
            f.write(",".join([F(m.sim_time), *map(F, m.q), *map(F, qd), *map(F, tau)]) + "\n")
            previous = k


class SampleTimes(unittest.TestCase):
    dir: str
    key_file: str
    states: list[Any]
    irregular: list[int]
    logs: dict[str, str]
    replays: dict[str, Any]
    stdout: dict[str, str]
    thresholds: list[str]

    @classmethod
    def setUpClass(cls) -> None:
        support.require_private_netns(cls)
        cls.dir = support.out_dir("sample-times")
        cls.key_file = auth.write_key_file(os.path.join(cls.dir, "imports.key"))
        with open(paths.config(SCENARIO)) as f:
            text = f.read()
        scenario = os.path.join(cls.dir, "case_a_6n.yaml")
        with open(scenario, "w") as f:
            f.write(
                text.replace("vector: [0.0, 2.0]", "vector: [0.0, 6.0]").replace(
                    "name: paper_case_a", "name: case_a_6n"
                )
            )
        path, codes, _ = support.run_distributed(
            17781,
            "sample-times-run",
            [
                ("reaction", launcher.reaction_argv(ARM, scenario)),
                (
                    "plant",
                    launcher.plant_argv(
                        ARM,
                        scenario,
                        sensor=SENSOR,
                        seed=28,
                        duration=7.0,
                        wait_for=("reaction",),
                        extra=["--rate", "2000"],
                    ),
                ),
            ],
        )
        assert codes == {"reaction": 0, "plant": 0}, codes
        cls.states = logs.messages(logs.read(path), "ARM_STATE")
        assert [m.step for m in cls.states] == list(range(len(cls.states))), "the 2 kHz run lost a state"
        regular = list(range(0, len(cls.states), 2))
        cls.irregular = irregular_indices(len(cls.states))
        cls.logs, cls.stdout = {}, {}
        for name, kept, until in (
            ("regular", regular, float("inf")),
            ("irregular", cls.irregular, float("inf")),
            ("regular_free", regular, FREE_UNTIL),
            ("irregular_free", cls.irregular, FREE_UNTIL),
        ):
            csv_path = os.path.join(cls.dir, f"{name}.csv")
            write_csv(cls.states, kept, csv_path, until)
            cls.logs[name] = os.path.join(cls.dir, f"{name}.lcm")
            r = cls.tool(paths.app("cdi-import"), csv_path, "--arm", paths.config(ARM), "--out", cls.logs[name])
            assert r.returncode == 0, r.stderr
            cls.stdout[name] = r.stdout
        cls.thresholds = []
        for o in OBSERVERS:
            th = os.path.join(cls.dir, f"th_{os.path.basename(o)}")
            r = cls.tool(
                paths.app("cdi-calibrate"), "--arm", paths.config(ARM), "--observer", paths.config(o),
                "--log", cls.logs["regular_free"], "--log", cls.logs["irregular_free"], "--out", th,
            )  # fmt: skip
            assert r.returncode == 0, r.stderr
            cls.thresholds.append(th)
        cls.replays = {}
        for name in ("regular", "irregular"):
            out = os.path.join(cls.dir, f"{name}_replay.lcm")
            r = cls.replay(cls.logs[name], out, cls.thresholds)
            assert r.returncode == 0, r.stdout + r.stderr
            cls.replays[name] = (logs.read(out), r.stdout)

    @classmethod
    def tool(cls, *argv: str) -> "subprocess.CompletedProcess[str]":
        return subprocess.run(list(argv) + ["--key-file", cls.key_file], capture_output=True, text=True, timeout=300)

    @classmethod
    def replay(cls, log: str, out: str, thresholds: list[str], *extra: str) -> "subprocess.CompletedProcess[str]":
        argv = launcher.observer_argv(ARM, OBSERVERS, thresholds)
        return cls.tool(*argv, "--input-url", f"file://{log}?speed=0", "--lcm-url", f"file://{out}?mode=w", *extra)

    def test_both_recordings_import_at_1_khz_with_no_rate_given(self) -> None:
        for name in ("regular", "irregular"):
            with self.subTest(name=name):
                self.assertIn("sample times: 1000 Hz nominal (the median interval, 0.001 s)", self.stdout[name])
                states = logs.messages(logs.read(self.logs[name]), "ARM_STATE")
                self.assertTrue(all(m.control_period == 1e-3 for m in states))
                # The true times, as recorded: the 2 kHz run's.
                kept = range(0, len(self.states), 2) if name == "regular" else self.irregular
                self.assertEqual([m.sim_time for m in states], [self.states[k].sim_time for k in kept])
        self.assertIn("gaps (> 1.5 periods), the longest 0.048", self.stdout["irregular"])
        intervals = [b - a for a, b in zip(self.irregular, self.irregular[1:])]
        self.assertEqual((min(intervals), max(intervals) // 2), (1, 48))  # 0.5 ms to 48 ms and a step

    def test_every_detector_is_armed_on_99_percent_after_the_settle(self) -> None:
        for name in ("regular", "irregular"):
            _, stdout = self.replays[name]
            for o in OBSERVERS:
                detector = os.path.splitext(os.path.basename(o))[0]
                with self.subTest(recording=name, detector=detector):
                    m = re.search(rf"cdi-observer: {detector}: armed on ([0-9.]+) % of (\d+) samples", stdout)
                    assert m is not None, stdout
                    self.assertGreaterEqual(float(m.group(1)), 99.0)
                    self.assertGreater(int(m.group(2)), 3000)  # 5.5 s after the settle, 0.7-1.5 ms apart

    def test_residuals_agree_on_the_samples_both_recordings_hold(self) -> None:
        for detector in EXACT:
            with self.subTest(detector=detector):
                status = {}
                for name in ("regular", "irregular"):
                    status[name] = {
                        round(m.sim_time / HALF_MS): m
                        for m in logs.messages(self.replays[name][0], f"OBSERVER_STATUS_{detector}")
                        if m.sim_time >= 1.5
                    }
                common = sorted(set(status["regular"]) & set(status["irregular"]))
                self.assertGreater(len(common), 1500)  # of 5.5 s after the settle, about a third
                worst = 0.0
                for k in common:
                    a, b = status["regular"][k], status["irregular"][k]
                    half = min(0.5 * (u - lo) for u, lo in zip(a.band_upper, a.band_lower))
                    worst = max(worst, max(abs(x - y) for x, y in zip(a.residual, b.residual)) / half)
                print(f"{detector}: |r(irregular) - r(regular)| <= {100 * worst:.2f} % of the band's half-width")
                self.assertLess(worst, 0.10)

    def test_latches_after_the_contact_on_both_recordings(self) -> None:
        irregular_times = [self.states[k].sim_time for k in self.irregular]
        for o in OBSERVERS:
            detector = os.path.splitext(os.path.basename(o))[0]
            with self.subTest(detector=detector):
                latch = {}
                for name in ("regular", "irregular"):
                    events = logs.messages(self.replays[name][0], f"COLLISION_EVENT_{detector}")
                    latch[name] = [e.sim_time for e in events]
                at = [t for t in irregular_times if t >= latch["regular"][0]][:3] if latch["regular"] else []
                print(f"{detector}: latches {latch}; the irregular samples from the regular latch on: {at}")
                # Nothing before the contact; the high-gain second-order observer's band,
                # on velocities differenced over 1 ms, is above 3 N·m: it may miss.
                self.assertTrue(all(t >= ONSET for t in latch["regular"]), latch)
                if detector != "second_order":
                    self.assertEqual(len(latch["regular"]), 1)
                if detector == "momentum_glr":
                    continue  # docs/reference/known-problems.md: the GLR on jittered intervals
                self.assertTrue(all(t >= ONSET for t in latch["irregular"]), latch)
                self.assertEqual(len(latch["irregular"]), len(latch["regular"]))

    def test_gaps_beyond_the_bridging_are_not_a_silent_exit_0(self) -> None:
        # Lost cycles of 60 ms every 40 ms: each restarts the observers (cdi-observer
        # --max-gap 0.05 s) with a 1.5 s hold-off, and the GLR's windows (its max_gap).
        kept = [k for k in range(0, len(self.states), 2) if (k * HALF_MS) % 0.1 < 0.04]
        csv_path = os.path.join(self.dir, "lossy.csv")
        write_csv(self.states, kept, csv_path, FREE_UNTIL)
        lossy = os.path.join(self.dir, "lossy.lcm")
        r = self.tool(paths.app("cdi-import"), csv_path, "--arm", paths.config(ARM), "--out", lossy)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("WARNING", r.stderr)
        out = os.path.join(self.dir, "lossy_replay.lcm")
        r = self.replay(lossy, out, self.thresholds)
        self.assertEqual(r.returncode, NOT_ARMED, r.stdout + r.stderr)
        self.assertIn("armed on 0.00 %", r.stderr)
        self.assertIn("--min-armed-fraction 0.95", r.stderr)
        self.assertTrue(os.path.getsize(out) > 0)  # the replay's output is written
        th = os.path.join(self.dir, "th_lossy.yaml")
        r = self.tool(
            paths.app("cdi-calibrate"), "--arm", paths.config(ARM), "--observer",
            paths.config("config/observers/momentum_glr.yaml"), "--log", lossy, "--out", th,
        )  # fmt: skip
        self.assertEqual(r.returncode, NOT_ARMED, r.stdout + r.stderr)
        self.assertIn("detector 'momentum_glr' was armed on", r.stderr)
        self.assertFalse(os.path.exists(th))


if __name__ == "__main__":
    unittest.main()
