"""Unit tests of the log reader's copy check and the Verifier's replay window
(cdi_tools.logs.StepWindow, cdi_tools.auth.CounterWindow): a copy and a
replay are still refused, and the memory each keeps per stream stays bounded
however long the log. Real LCM logs (lcm.EventLog) and the real messages;
no process runs."""

import os
import re
import tempfile
import unittest

import lcm

from cdi_tools import auth, input_files, logs, paths

import cdi  # generated package (paths puts it on sys.path)

W = logs.STEP_WINDOW
EVENTS = 100_000


def state(step: int) -> bytes:
    m = cdi.arm_state_t()
    m.step = step
    m.utime = step * 1000
    m.sim_time = step * 1e-3
    m.control_period = 1e-3
    m.num_joints = 2
    for name in ("q", "qd", "theta", "thetad", "tau_motor", "tau_elastic"):
        setattr(m, name, [0.001 * step, -0.002 * step])
    return m.encode()


class ReplayWindowTest(unittest.TestCase):
    def test_window_is_the_receivers(self) -> None:
        with open(os.path.join(paths.REPO, "messages", "include", "cdi", "messages", "auth.h")) as f:
            found = re.search(r"kReplayWindow = (\d+);", f.read())
        assert found is not None, "auth.h declares no kReplayWindow"
        self.assertEqual(auth.REPLAY_WINDOW, int(found.group(1)))


class StepWindowTest(unittest.TestCase):
    def test_copy_refused_and_memory_bounded(self) -> None:
        window = logs.StepWindow()
        copies = 0
        largest = 0
        for step in range(EVENTS):
            data = step.to_bytes(8, "big")
            self.assertEqual(window.accept(step, data), "new", step)
            if step % 10 == 0:  # a re-send of a recent step, up to W - 1 steps late
                late = step - min(step, (step // 10) % W)
                self.assertEqual(window.accept(late, late.to_bytes(8, "big")), "copy", (step, late))
                copies += 1
            if step % 7 == 0:  # another message at the same step is no copy
                self.assertEqual(window.accept(step, b"other" + data), "new", step)
            largest = max(largest, window.size())
        self.assertEqual(copies, EVENTS // 10)
        # Every step's one or two messages, of at most 2 W + 1 steps: not EVENTS.
        self.assertLessEqual(largest, 2 * (2 * W + 1))
        self.assertGreater(largest, W)  # the window holds what it must to find a copy W - 1 steps late

    def test_too_old_starts_over_and_is_kept(self) -> None:
        window = logs.StepWindow()
        for step in range(2 * W):
            window.accept(step, step.to_bytes(8, "big"))
        last = 2 * W - 1
        self.assertEqual(window.accept(last - W + 1, (last - W + 1).to_bytes(8, "big")), "copy")
        # A stream starting over (a second run in one log): kept, and copies are found from there on.
        self.assertEqual(window.accept(0, b"second run"), "restart")
        self.assertEqual(window.accept(1, b"second run 1"), "new")
        self.assertEqual(window.accept(0, b"second run"), "copy")
        self.assertLessEqual(window.size(), 2)

    def test_undecodable_copies_bounded(self) -> None:
        window = logs.StepWindow()
        for i in range(EVENTS):
            self.assertEqual(window.accept(None, i.to_bytes(8, "big")), "new")
            if i % 10 == 0:
                self.assertEqual(window.accept(None, i.to_bytes(8, "big")), "copy")
        self.assertEqual(window.size(), W)


class CounterWindowTest(unittest.TestCase):
    def test_replay_refused_and_memory_bounded(self) -> None:
        window = auth.CounterWindow()
        for counter in range(1, EVENTS + 1):
            self.assertTrue(window.accept(counter))
            if counter % 10 == 0:
                self.assertFalse(window.accept(counter - (counter // 10) % W), counter)
            self.assertLessEqual(window.bits.bit_length(), auth.REPLAY_WINDOW)
        self.assertFalse(window.accept(EVENTS - auth.REPLAY_WINDOW))  # too old to tell: refused
        self.assertTrue(window.accept(EVENTS + 5))
        self.assertTrue(window.accept(EVENTS + 2))  # reordered within the window: accepted once
        self.assertFalse(window.accept(EVENTS + 2))


class ReadTest(unittest.TestCase):
    """logs.read on real logs: a copy and a replay still left out and counted."""

    def setUp(self) -> None:
        self.dir = tempfile.TemporaryDirectory(prefix="cdi-test-logs-")
        self.path = os.path.join(self.dir.name, "run.lcm")

    def tearDown(self) -> None:
        self.dir.cleanup()

    def write(self, events: list[tuple[str, bytes]]) -> None:
        log = lcm.EventLog(self.path, "w", overwrite=True)
        for i, (channel, data) in enumerate(events):
            log.write_event(i, channel, data)
        log.close()

    def test_unsigned_copies(self) -> None:
        steps = 3 * W
        events = [("ARM_STATE", state(k)) for k in range(steps)]
        events.insert(100, ("ARM_STATE", state(99)))  # a re-send right after
        # After states 0..W + 498 (and the re-send): a copy of step 499, W - 1 below the highest, is found.
        events.insert(W + 500, ("ARM_STATE", state(499)))
        events.append(("ARM_STATE", state(10)))  # far behind: the stream starts over, kept
        self.write(events)
        log = logs.read(self.path, key_file=None)
        self.assertEqual(log.duplicates, {"ARM_STATE": 2})
        self.assertEqual(log.restarts, {"ARM_STATE": 1})
        self.assertEqual([m.step for m in logs.messages(log, "ARM_STATE")], [*range(steps), 10])
        kept = logs.read(self.path, keep_duplicates=True, key_file=None)
        self.assertEqual(len(kept["ARM_STATE"]), steps + 3)

    def test_signed_copy_and_replay(self) -> None:
        key_file = auth.write_key_file(os.path.join(self.dir.name, "bus.key"))
        signer = auth.Signer(auth.load_key_file(key_file), "plant")
        signed = [signer.sign("ARM_STATE", state(k)) for k in range(10)]
        resent = signer.sign("ARM_STATE", state(4))  # a lockstep re-send: a new counter, the same state
        self.write(
            [("ARM_STATE", d) for d in signed[:6]]
            + [("ARM_STATE", signed[2]), ("ARM_STATE", resent)]
            + [("ARM_STATE", d) for d in signed[6:]]
        )
        log = logs.read(self.path, key_file=key_file)
        self.assertEqual(log.refused.get("replay"), 1)
        self.assertEqual(log.duplicates, {"ARM_STATE": 1})
        self.assertEqual([m.step for m in logs.messages(log, "ARM_STATE")], list(range(10)))


class StructureTest(unittest.TestCase):
    def test_a_device_is_not_a_log(self) -> None:
        # /dev/zero has no size and no end: a reader of it would never stop.
        problem = logs.structure_problem("/dev/zero")
        self.assertIsNotNone(problem)
        self.assertIn("not a regular file", problem or "")

    def test_a_fifo_is_refused_unopened(self) -> None:
        # No writer ever opens it: LCM's reader would wait for one for ever
        # (the test runs under ctest's timeout).
        with tempfile.TemporaryDirectory() as d:
            fifo = os.path.join(d, "run.lcm")
            os.mkfifo(fifo)
            with self.assertRaises(input_files.NotARegularFile) as e:
                logs.read(fifo, key_file=None)
            self.assertEqual(
                str(e.exception),
                f"{fifo}: not a regular file (a FIFO): expected a regular file ({logs.LOG_WHAT})",
            )
            self.assertIn("(a FIFO)", logs.structure_problem(fifo) or "")
            input_files.require_regular_file(os.path.join(d, "missing.lcm"), "an LCM log")  # the open names it


if __name__ == "__main__":
    unittest.main()
