"""cdi-observer as a separate process beside plant and controller over LCM:
detection and isolation of the paper's case A, exact replay of the recorded
run through LCM's file provider, and rejection of bad states.
"""

import math
import os
import subprocess
import unittest
from typing import Any

import lcm

import support
from cdi_tools import auth, launcher, logs, paths

import cdi

RIGID = "config/arms/rigid_2link.yaml"
CASE_A = "config/scenarios/paper_case_a.yaml"
OBSERVERS = ["config/observers/first_order.yaml", "config/observers/second_order.yaml"]


class Observer(unittest.TestCase):
    # set by setUpClass
    dir: str
    thresholds: list[str]

    @classmethod
    def setUpClass(cls) -> None:
        cls.dir = support.out_dir("obs")
        # Paper-style threshold: r0 table along the 2 rad/s motion (seeds 101, 102).
        cls.thresholds = [
            launcher.calibrate(
                RIGID, o, os.path.join(cls.dir, f"th{i}.yaml"), extra=["--speeds", "2", "--table-speed", "2"]
            )
            for i, o in enumerate(OBSERVERS)
        ]

    def setUp(self) -> None:
        support.require_private_netns(self)

    def run_live(
        self, port: int, duration: float = 6.5, during: support.During | None = None
    ) -> tuple[str, dict[str, int] | None]:
        path, codes, _ = support.run_distributed(
            port,
            "obs-live",
            [
                ("observer", launcher.observer_argv(RIGID, OBSERVERS, self.thresholds)),
                ("reaction", launcher.reaction_argv(RIGID, CASE_A)),
                ("plant", launcher.plant_argv(RIGID, CASE_A, duration=duration, wait_for=("reaction", "observer"))),
            ],
            during=during,
        )
        return path, codes

    def test_case_a_detected_isolated_and_replayed_bit_for_bit(self) -> None:
        path, codes = self.run_live(17711)
        self.assertEqual(codes, {"plant": 0, "reaction": 0, "observer": 0})
        log = logs.read(path)
        for name in ("first_order", "second_order"):
            events = logs.messages(log, f"COLLISION_EVENT_{name}")
            self.assertEqual(len(events), 1, f"{name}: one latched collision expected")
            e = events[0]
            self.assertEqual(e.link, 1)  # paper case A: link 1
            self.assertGreaterEqual(e.sim_time, 6.0)  # no false alarm before
            self.assertLess(e.sim_time, 6.05)
            self.assertLess(e.first_exit_time[1], 0.0)  # joint 2 stays in its band
            statuses = logs.messages(log, f"OBSERVER_STATUS_{name}")
            self.assertEqual([m.step for m in statuses], list(range(6501)))
        second = logs.messages(log, "COLLISION_EVENT_second_order")[0]
        self.assertLessEqual(second.sim_time, 6.0011)  # within one 1 ms control period

        # Replay the recorded states into a fresh observer, writing its own log.
        replay = os.path.join(os.path.dirname(path), "replay.lcm")
        key = ["--key-file", support.run_key(path)]  # the run's: every replayed event is verified
        rc = subprocess.run(
            launcher.observer_argv(RIGID, OBSERVERS, self.thresholds)
            + key
            + ["--input-url", f"file://{path}?speed=0", "--lcm-url", f"file://{replay}?mode=w"],
            capture_output=True,
            timeout=120,
        )
        self.assertEqual(rc.returncode, 0, rc.stderr.decode())
        rlog = logs.read(replay)
        self.assertEqual({ch: k for ch, k in logs.missing_steps(log).items() if k}, {}, "incomplete log")
        for name in ("first_order", "second_order"):
            ch = f"OBSERVER_STATUS_{name}"
            live = [raw for _, raw, _ in log[ch]]
            again = [raw for _, raw, _ in rlog[ch]]
            self.assertEqual(len(again), len(live), f"{ch}: replay has another length")
            self.assertEqual([k for k, (x, y) in enumerate(zip(live, again)) if x != y], [], f"{ch}: replay differs")
            self.assertEqual(
                [raw for _, raw, _ in rlog[f"COLLISION_EVENT_{name}"]],
                [raw for _, raw, _ in log[f"COLLISION_EVENT_{name}"]],
            )

        # The same log through the real lcm-logplayer (ARM_STATE only, 4x
        # speed) into a fresh cdi-observer on another bus: same detections.
        u2 = support.url(17713)
        got: dict[str, Any] = {}
        lc = lcm.LCM(u2)  # the admin class: HEALTH
        event_bus = lcm.LCM(paths.channel_url(u2, "COLLISION_EVENT"))
        for name in ("first_order", "second_order"):
            event_bus.subscribe(
                f"COLLISION_EVENT_{name}", lambda ch, data: got.setdefault(ch, cdi.collision_event_t.decode(data))
            )
        observer = subprocess.Popen(
            launcher.observer_argv(RIGID, OBSERVERS, self.thresholds) + key + ["--lcm-url", u2, "--state-timeout", "2"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )
        # Wait for its READY before playing (handshake, no sleep).
        ready: dict[str, int] = {}

        def on_health(channel: str, data: bytes) -> None:
            ready.setdefault(cdi.health_t.decode(data).process, 1)

        lc.subscribe("HEALTH", on_health)
        while "observer" not in ready:
            lc.handle_timeout(100)
        # Traffic by need: the states go to the state class's port.
        player = subprocess.Popen(
            [
                paths.lcm_tool("lcm-logplayer"),
                "-s",
                "4",
                "-e",
                "^ARM_STATE$",
                f"--lcm-url={paths.channel_url(u2, 'ARM_STATE')}",
                path,
            ],
            stdout=subprocess.DEVNULL,
        )
        while observer.poll() is None:
            event_bus.handle_timeout(50)
        player.wait(timeout=60)
        while event_bus.handle_timeout(100) > 0:  # drain what is still queued
            pass
        for name in ("first_order", "second_order"):
            live_event = logs.messages(log, f"COLLISION_EVENT_{name}")[0]
            played = got.get(f"COLLISION_EVENT_{name}")
            if played is None:
                self.fail(f"{name}: no detection in the lcm-logplayer replay")
            self.assertEqual((played.sim_time, played.link), (live_event.sim_time, live_event.link), name)

    def test_plant_fault_brake_is_not_taken_for_a_collision(self) -> None:
        """Killing the controller at 3 s makes the plant brake (τ = −b θ̇,
        ≈ −40 N·m in one step); seen through the model's mass error that reads
        as a hit, so cdi-observer disarms detection on PLANT_BRAKING."""
        killed: dict[str, int] = {}
        during = support.kill_at_step("reaction", 3000, killed)

        path, _, failure = support.run_distributed(
            17714,
            "obs-brake",
            [
                ("observer", launcher.observer_argv(RIGID, OBSERVERS, self.thresholds)),
                ("reaction", launcher.reaction_argv(RIGID, CASE_A)),
                (
                    "plant",
                    launcher.plant_argv(
                        RIGID,
                        CASE_A,
                        duration=5.5,
                        wait_for=("reaction", "observer"),
                        extra=("--command-timeout", "0.3"),
                    ),
                ),
            ],
            during=during,
            expect_failure=True,
        )
        self.assertEqual(killed.get("at"), 3000)
        self.assertIn("reaction", str(failure))
        log = logs.read(path)
        braking = [m.step for m in logs.messages(log, "ARM_STATE") if m.plant_mode == cdi.arm_state_t.PLANT_BRAKING]
        self.assertGreater(len(braking), 100, "the plant did not brake for long")
        for name in ("first_order", "second_order"):
            self.assertEqual(logs.messages(log, f"COLLISION_EVENT_{name}"), [], name)
            statuses = logs.messages(log, f"OBSERVER_STATUS_{name}")
            self.assertGreater(statuses[-1].step, braking[0] + 100, f"{name} stopped during the brake")
            self.assertFalse(any(m.collision for m in statuses), name)
            # The brake really drives the residual out of its band (held off,
            # so `outside` stays false; compare with the band itself).
            self.assertTrue(
                any(
                    not lo <= r <= hi
                    for m in statuses
                    if m.step >= braking[0]
                    for r, lo, hi in zip(m.residual, m.band_lower, m.band_upper)
                ),
                name,
            )

    def test_truncated_or_corrupt_log_replay_says_where_and_fails(self) -> None:
        path, codes = self.run_live(17714, duration=2.0)
        self.assertEqual(codes, {"plant": 0, "reaction": 0, "observer": 0})
        with open(path, "rb") as f:
            whole = f.read()

        def replay(data: bytes, name: str) -> tuple["subprocess.CompletedProcess[bytes]", str, str]:
            damaged = os.path.join(os.path.dirname(path), name)
            with open(damaged, "wb") as f:
                f.write(data)
            out = damaged + ".replay.lcm"
            rc = subprocess.run(
                launcher.observer_argv(RIGID, OBSERVERS, self.thresholds)
                + ["--key-file", support.run_key(path)]
                + ["--input-url", f"file://{damaged}?speed=0", "--lcm-url", f"file://{out}?mode=w"],
                capture_output=True,
                timeout=120,
            )
            return rc, out, damaged

        # Cut 100 bytes short: the last event is incomplete.
        rc, out, damaged = replay(whole[:-100], "cut.lcm")
        err = rc.stderr.decode()
        self.assertEqual(rc.returncode, 4, err)
        self.assertIn("truncated", err)
        self.assertIn("events before byte", err)
        # What came before the damage was replayed, and that output is whole.
        statuses = logs.messages(logs.read(out), "OBSERVER_STATUS_second_order")
        self.assertGreater(len(statuses), 1900)
        self.assertEqual([m.step for m in statuses], list(range(len(statuses))))
        # Calibration from the damaged recording refuses it, saying why.
        cal = subprocess.run(
            [
                paths.app("cdi-calibrate"),
                "--insecure",  # the recording is read unauthenticated
                "--arm",
                paths.config(RIGID),
                "--observer",
                paths.config(OBSERVERS[1]),
                "--log",
                damaged,
                "--out",
                damaged + ".th.yaml",
            ],
            capture_output=True,
            timeout=120,
        )
        self.assertEqual(cal.returncode, 1)
        self.assertIn("truncated", cal.stderr.decode())

        # One byte flipped in the middle of the log, in a state's data and in
        # a channel's name: corrupt, found, non-zero. (The log format has no
        # header checksum: a timestamp's low bits are not protected.)
        name = whole.find(b"ARM_STATE", len(whole) // 2)
        for at, what in (
            (name + len("ARM_STATE") + 40, "fails authentication (bad MAC)"),
            (name + 4, "not one of cdi's"),
        ):
            data = bytearray(whole)
            data[at] ^= 0x20
            rc, out, _ = replay(bytes(data), "flipped.lcm")
            self.assertEqual(rc.returncode, 4, rc.stderr.decode())
            self.assertIn(what, rc.stderr.decode())
            # The output holds the states before the damage and none after it
            # (LCM's reader would go on after a damaged event).
            # The damage is past the log's middle, well before its last state.
            last_step = logs.messages(logs.read(path), "ARM_STATE")[-1].step
            steps = [m.step for m in logs.messages(logs.read(out), "OBSERVER_STATUS_second_order")]
            self.assertGreater(len(steps), 100)
            self.assertEqual(steps, list(range(len(steps))))
            self.assertLess(steps[-1], last_step - 100, "states after the damage were replayed")

    def test_bad_states_are_rejected_and_counted_in_health(self) -> None:
        def during(run: launcher.Run) -> support.OnState:
            pub = lcm.LCM(paths.channel_url(run.url, "ARM_STATE"))
            done: dict[Any, Any] = {}
            # Signed with the run's key by a process that may publish states
            # (the table's importer): these reach the validation behind it.
            assert run.keys is not None  # a signed run
            signer = auth.Signer(run.keys, "import")

            def seal(data: bytes) -> bytes:
                return signer.sign("ARM_STATE", data)

            def on_state(s: Any) -> None:
                if s.step != 400 or done:
                    return
                done[1] = True
                pub.publish("ARM_STATE", seal(b"garbage"))
                pub.publish("ARM_STATE", seal(b"\x00" * 64))
                pub.publish("ARM_STATE", s.encode())  # unsigned
                flipped = bytearray(seal(s.encode()))
                flipped[40] ^= 0x01
                pub.publish("ARM_STATE", bytes(flipped))
                bad = cdi.arm_state_t.decode(s.encode())
                bad.num_joints = 3
                for f in ("q", "qd", "theta", "thetad", "tau_motor", "tau_elastic"):
                    setattr(bad, f, [0.0] * 3)
                pub.publish("ARM_STATE", seal(bad.encode()))
                nan = cdi.arm_state_t.decode(s.encode())
                nan.q = [math.nan, 0.0]
                nan.step = s.step + 500
                pub.publish("ARM_STATE", seal(nan.encode()))
                stale = cdi.arm_state_t.decode(s.encode())
                stale.step = s.step - 5
                pub.publish("ARM_STATE", seal(stale.encode()))

            return on_state

        path, codes = self.run_live(17712, duration=1.0, during=during)  # paced: support.WATCHED_LOCKSTEP_SPEED
        self.assertEqual(codes, {"plant": 0, "reaction": 0, "observer": 0})
        log = logs.read(path)
        for process in ("observer", "reaction"):
            h = logs.last_health(log, process)
            self.assertEqual(
                (
                    h.rejected_decode,
                    h.rejected_size,
                    h.rejected_nonfinite,
                    h.rejected_sequence,
                    h.rejected_unsigned,
                    h.rejected_bad_mac,
                ),
                (2, 1, 1, 1, 1, 1),
                process,
            )
            self.assertEqual(h.lost_messages, 0, process)
        # Never integrated: the residual stays finite and no collision latched.
        for m in logs.messages(log, "OBSERVER_STATUS_second_order"):
            self.assertTrue(all(math.isfinite(v) for v in m.residual))
            self.assertFalse(m.collision)


if __name__ == "__main__":
    unittest.main()
