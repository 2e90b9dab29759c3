"""Plant + tracking controller as separate processes over LCM, lockstep.

Checks: tracking with bounded error, bit-identical state streams from two
runs, a complete lcm-logger log, rejection and counting of malformed,
wrong-size, NaN and stale commands, and the plant's brake-and-fault when the
controller dies.
"""

import math
import os
import subprocess
import sys
import unittest
from collections.abc import Sequence
from typing import Any

import lcm

import support
from cdi_tools import auth, launcher, logs, paths

import cdi

RIGID = "config/arms/rigid_2link.yaml"
FLEX = "config/arms/flexible_2link.yaml"
FREE = "config/scenarios/free_motion.yaml"


# The shipped table plus a test publisher that may send commands: its forged
# commands are authentic, so they reach the plant's validation behind it.
TESTER_PERMISSIONS = """publishers:
  - {process: plant, channels: [ARM_STATE, GROUND_TRUTH, HEALTH]}
  - {process: reaction, channels: [ARM_COMMAND, REACTION_STATUS, HEALTH]}
  - {process: observer, channels: [OBSERVER_STATUS_*, COLLISION_EVENT_*, HEALTH]}
  - {process: launcher, channels: [OPERATOR, HEALTH]}
  - {process: tester, channels: [ARM_COMMAND]}
"""


# What run_pair's last run measured beside its log.
LAST_RUN: dict[str, int | None] = {}


def run_pair(
    port: int,
    arm: str,
    scenario: str = FREE,
    duration: float = 2.0,
    sensor: str = "config/sensors/ideal.yaml",
    seed: int = 1,
    during: support.During | None = None,
    plant_extra: Sequence[str] = (),
    expect_fail: bool = False,
    permissions: str | None = None,
) -> tuple[str, dict[str, int]]:
    out = support.out_dir("cl")
    u = support.url(port)
    if permissions:
        path = os.path.join(out, "permissions.yaml")
        with open(path, "w") as f:
            f.write(permissions)
        permissions = path
    with launcher.Run(out, url=u, permissions=permissions) as r:
        r.start_logger()
        assert r.logger_placement == "co-located", r.logger_placement
        watcher = support.StateWatcher(u, during(r)) if during else None
        if watcher:
            watcher.start()
        r.start("reaction", launcher.reaction_argv(arm, scenario))
        plant = launcher.plant_argv(arm, scenario, sensor=sensor, duration=duration, seed=seed, extra=plant_extra)
        r.start("plant", support.paced(plant) if during else plant)
        codes = {"plant": r.procs["plant"].wait(timeout=300)}
        if not expect_fail:
            codes.update(r.wait(["reaction"]))
        r.drain_logger()
        if watcher:
            watcher.stop = True
        r.stop_all()
        LAST_RUN["udp_receive_drops"] = r.udp_receive_drops
        return r.log_path, codes


def max_tracking_error(log: logs.Log) -> float:
    worst = 0.0
    for m in logs.messages(log, "GROUND_TRUTH"):
        for i in range(m.num_joints):
            worst = max(worst, abs(m.q[i] - 2.0 * m.sim_time))
    return worst


class ClosedLoop(unittest.TestCase):
    def setUp(self) -> None:
        support.require_private_netns(self)

    def check_complete(self, log: logs.Log, steps: int) -> None:
        """lcm-logger kept every message: each state, ground truth and
        command step exactly once, in order, and every event decodes."""
        for ch, n in (("ARM_STATE", steps + 1), ("GROUND_TRUTH", steps + 1), ("ARM_COMMAND", steps)):
            self.assertEqual([m.step for m in logs.messages(log, ch)], list(range(n)), f"{ch}: not every step once")
        self.assertEqual({ch: k for ch, k in logs.missing_steps(log).items() if k}, {})
        self.assertTrue(
            all(m is not None for ch in ("ARM_STATE", "GROUND_TRUTH", "ARM_COMMAND") for _, _, m in log[ch]),
            "undecodable event in the log",
        )

    def test_rigid_tracks_and_log_is_complete(self) -> None:
        path, codes = run_pair(17701, RIGID)
        self.assertEqual(codes, {"plant": 0, "reaction": 0})
        log = logs.read(path)
        self.check_complete(log, 2000)
        # Exact model, ideal sensors: only the zero-order hold errs (≈1e-4 rad).
        self.assertLess(max_tracking_error(log), 1e-3)

    def test_log_complete_flat_out_under_cpu_load(self) -> None:
        """The recorder keeps every message of a lockstep run going as fast as
        it can while two busy loops compete for both CPUs (without the thread
        placement of launcher.place_logger_threads it lost 0-7.6 % here)."""
        hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
        try:
            path, codes = run_pair(17706, RIGID, duration=10.0)
        finally:
            for h in hogs:
                h.kill()
                h.wait()
        self.assertEqual(codes, {"plant": 0, "reaction": 0})
        self.check_complete(logs.read(path), 10000)
        # No socket of the run overflowed (4 MiB receive buffers, channels.h).
        self.assertEqual(LAST_RUN["udp_receive_drops"], 0)

    def test_flexible_tracks(self) -> None:
        path, codes = run_pair(17702, FLEX)
        self.assertEqual(codes, {"plant": 0, "reaction": 0})
        log = logs.read(path)
        self.check_complete(log, 2000)
        self.assertLess(max_tracking_error(log), 0.05)  # the motor-side PD's lag

    def test_two_runs_give_bit_identical_streams(self) -> None:
        # Seeded realistic sensor noise: determinism includes the noise.
        a, _ = run_pair(
            17703,
            RIGID,
            scenario="config/scenarios/paper_case_a.yaml",
            duration=6.5,
            sensor="config/sensors/realistic.yaml",
            seed=5,
        )
        b, _ = run_pair(
            17703,
            RIGID,
            scenario="config/scenarios/paper_case_a.yaml",
            duration=6.5,
            sensor="config/sensors/realistic.yaml",
            seed=5,
        )
        la, lb = logs.read(a), logs.read(b)
        for ch in ("ARM_STATE", "GROUND_TRUTH", "ARM_COMMAND"):
            ra = [raw for _, raw, _ in la[ch]]
            rb = [raw for _, raw, _ in lb[ch]]
            self.assertEqual(len(ra), 6501 if ch != "ARM_COMMAND" else 6500, f"{ch}: incomplete log")
            differing = [k for k, (x, y) in enumerate(zip(ra, rb)) if x != y]
            self.assertEqual((len(ra), differing[:5]), (len(rb), []), f"{ch}: streams differ")
        # and the force really acted in them
        self.assertTrue(any(m.in_contact for m in logs.messages(la, "GROUND_TRUTH")))

    def test_bad_commands_are_rejected_counted_and_never_applied(self) -> None:
        injected = {"decode": 0, "size": 0, "nonfinite": 0, "sequence": 0, "unsigned": 0, "bad_mac": 0, "duplicate": 0}

        def during(run: launcher.Run) -> support.OnState:
            pub = lcm.LCM(paths.channel_url(run.url, "ARM_COMMAND"))
            assert run.keys is not None  # a signed run
            signer = auth.Signer(run.keys, "tester")

            def seal(data: bytes) -> bytes:
                return signer.sign("ARM_COMMAND", data)

            fired: list[bool] = []

            def on_state(s: Any) -> None:
                # Once: the plant re-sends a state whose command is late (under
                # load step 300 can arrive twice).
                if s.step != 300 or fired:
                    return
                fired.append(True)
                for _ in range(3):
                    pub.publish("ARM_COMMAND", seal(b"\x01\x02\x03 not an lcm message"))
                    injected["decode"] += 1
                for n in (1, 3):
                    c = cdi.arm_command_t()
                    c.step, c.num_joints, c.tau = s.step, n, [1e3] * n
                    pub.publish("ARM_COMMAND", seal(c.encode()))
                    injected["size"] += 1
                for bad in (math.nan, math.inf, -math.inf, math.nan):
                    c = cdi.arm_command_t()
                    c.step, c.num_joints, c.tau = s.step, 2, [bad, 0.0]
                    pub.publish("ARM_COMMAND", seal(c.encode()))
                    injected["nonfinite"] += 1
                c = cdi.arm_command_t()
                c.step, c.num_joints, c.tau = s.step + 100000, 2, [1e3, 1e3]  # never reached
                pub.publish("ARM_COMMAND", seal(c.encode()))
                injected["sequence"] += 1
                # A valid command for a step already applied: a duplicate.
                c.step = s.step - 10
                pub.publish("ARM_COMMAND", seal(c.encode()))
                injected["duplicate"] += 1
                # Valid but unsigned, and signed then corrupted: refused by the bus.
                c.step = s.step
                pub.publish("ARM_COMMAND", c.encode())
                injected["unsigned"] += 1
                corrupt = bytearray(seal(c.encode()))
                corrupt[-12 - auth.TRAILER_BYTES] ^= 0x40  # in tau: decodes to a different torque
                pub.publish("ARM_COMMAND", bytes(corrupt))
                injected["bad_mac"] += 1

            return on_state

        path, codes = run_pair(17704, RIGID, during=during, permissions=TESTER_PERMISSIONS)
        self.assertEqual(codes, {"plant": 0, "reaction": 0})
        log = logs.read(path)
        h = logs.last_health(log, "plant")
        self.assertEqual(
            injected,
            {"decode": 3, "size": 2, "nonfinite": 4, "sequence": 1, "unsigned": 1, "bad_mac": 1, "duplicate": 1},
        )
        self.assertEqual(
            (
                h.rejected_decode,
                h.rejected_size,
                h.rejected_nonfinite,
                h.rejected_sequence,
                h.rejected_unsigned,
                h.rejected_bad_mac,
            ),
            (3, 2, 4, 1, 1, 1),
        )
        self.assertGreaterEqual(h.duplicates, 1)
        self.assertEqual(h.state, cdi.health_t.DONE)
        # Never applied: the applied torque stayed finite and tracking unharmed.
        for m in logs.messages(log, "GROUND_TRUTH"):
            self.assertTrue(all(math.isfinite(t) and abs(t) < 100 for t in m.tau_motor))
        self.assertLess(max_tracking_error(log), 1e-3)

    def test_controller_death_makes_plant_brake_and_fault(self) -> None:
        killed: dict[str, int] = {}
        during = support.kill_at_step("reaction", 500, killed)

        path, codes = run_pair(
            17705, RIGID, duration=3.0, during=during, plant_extra=("--command-timeout", "0.3"), expect_fail=True
        )
        self.assertEqual(killed.get("at"), 500)
        self.assertEqual(codes["plant"], 3)
        log = logs.read(path)  # readable after the failure
        states = logs.messages(log, "ARM_STATE")
        braking = [s for s in states if s.plant_mode == cdi.arm_state_t.PLANT_BRAKING]
        self.assertGreater(len(braking), 1000, "plant did not keep stepping and publishing")
        # It stepped on to the end of the run, and the log holds every state.
        self.assertEqual([m.step for m in states], list(range(3001)))
        self.assertIn(states[-1].plant_mode, (cdi.arm_state_t.PLANT_BRAKING, cdi.arm_state_t.PLANT_DONE))
        h = logs.last_health(log, "plant")
        self.assertEqual(h.state, cdi.health_t.FAULT)
        self.assertEqual(h.fault_code, cdi.health_t.FAULT_COMMAND_TIMEOUT)
        # The brake takes the speed out: far below the 2 rad/s of tracking.
        self.assertLess(max(abs(v) for v in states[-1].qd), 1.0)


if __name__ == "__main__":
    unittest.main()
