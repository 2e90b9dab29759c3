"""Lockstep under network faults (docs/theory/faults.md, issue "Faults, packet loss
and separate hosts").

The paper's closed loop (plant, observer, reaction following the observer
with the reflex strategy; case A, realistic sensors, 7 s) runs once without
faults and then under fault plans applied at every cdi receiver on every
channel. Each faulty run must complete, and every stepped stream — state,
ground truth, command, reaction status, observer status, collision event —
must equal the lossless run's byte for byte: loss is recovered by re-sending
by step, duplicates and reordered copies are recognised and never applied,
corrupted datagrams are caught by the bus's MAC, duplicated ones as replays.
"""

import json
import os
import subprocess
import sys
import tempfile
import unittest

import support
from cdi_tools import faults, paths


class NetworkFaults(unittest.TestCase):
    # set by setUpClass
    out: str
    lossless: faults.FaultRun
    base: faults.FaultSummary

    @classmethod
    def setUpClass(cls) -> None:
        support.require_private_netns()
        cls.out = tempfile.mkdtemp(prefix="cdi-faults-net-")
        cls.lossless = faults.run(cls.out, "lossless", url=support.url(17801))
        cls.base = faults.summarize(cls.lossless)

    def check_faulty_run_equals_lossless(self, plan: str, port: int, hosts: int = 1) -> faults.FaultSummary:
        r = faults.run(
            self.out,
            os.path.splitext(os.path.basename(plan))[0] + f"_hosts{hosts}",
            faults=paths.config(plan),
            url=support.url(port),
            hosts=hosts,
        )
        s = faults.summarize(r)
        self.assertEqual(r.codes, {"plant": 0, "observer": 0, "reaction": 0}, s)
        self.assertEqual(
            faults.compare(self.lossless.log, r.log),
            {ch: None for ch in faults.COMPARED},
            "streams differ from the lossless run",
        )
        self.assertFalse(any(s.missing_steps.values()), s.missing_steps)
        # The run was really lossy, and recovered by re-sending.
        for p in ("plant", "observer", "reaction"):
            c = s.processes[p]
            self.assertGreater(c.counters["fault_dropped"], 100, p)
            self.assertGreater(c.counters["fault_duplicated"], 10, p)
            self.assertGreater(c.counters["duplicates"], 10, p)
            # Every duplicated datagram's second copy is a replay (unless corrupted too).
            self.assertLessEqual(c.counters["rejected_replay"], c.counters["fault_duplicated"], p)
            self.assertGreaterEqual(
                c.counters["rejected_replay"], c.counters["fault_duplicated"] - c.counters["fault_corrupted"], p
            )
            self.assertEqual(c.state, "DONE", p)
            self.assertEqual(c.counters["lost_messages"], 0, p)  # lockstep: no step was ever skipped
        self.assertGreater(s.processes["plant"].counters["resent"], 100)
        # The reflex fired at the same step as without faults.
        self.assertIsNotNone(self.base.detection_step)
        self.assertEqual(s.detection_step, self.base.detection_step)
        self.assertEqual(s.modes, self.base.modes)
        return s

    def test_five_percent_loss_duplicates_and_reordering_change_nothing(self) -> None:
        s = self.check_faulty_run_equals_lossless("config/faults/lossy_network.yaml", 17802)
        for p in ("plant", "observer", "reaction"):
            self.assertGreater(s.processes[p].counters["fault_reordered"], 10, p)

    def test_bursts_delays_and_corruption_change_nothing(self) -> None:
        s = self.check_faulty_run_equals_lossless("config/faults/harsh_network.yaml", 17803)
        for p in ("plant", "observer", "reaction"):
            c = s.processes[p]
            self.assertGreater(c.counters["fault_corrupted"], 10, p)
            self.assertGreater(c.counters["fault_delayed"], 10, p)
            # Every corrupted datagram was refused by the bus's MAC (or, with
            # its magic hit, as unsigned; a corrupted one that was also
            # duplicated is refused twice).
            refused = c.counters["rejected_bad_mac"] + c.counters["rejected_unsigned"]
            self.assertGreaterEqual(refused, c.counters["fault_corrupted"], p)
            self.assertLessEqual(refused, c.counters["fault_corrupted"] + c.counters["fault_duplicated"], p)
            self.assertEqual(c.counters["rejected_decode"], 0, p)

    def test_separate_hosts_under_loss_equal_one_lossless_host(self) -> None:
        # Plant, observer, reaction and the loggers each in a network
        # namespace of their own, joined by veth to a bridge, ttl=1.
        s = self.check_faulty_run_equals_lossless("config/faults/lossy_network.yaml", 17810, hosts=4)
        for p in ("plant", "observer", "reaction"):
            self.assertGreater(s.processes[p].counters["fault_reordered"], 10, p)
        # Nothing left behind: the LAN's namespaces are gone.
        left = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
        self.assertNotIn(f"cdi{os.getpid() % 100000}", left)

    def test_a_failed_check_exits_6(self) -> None:
        # Every command to the plant lost: the loop cannot step, its processes
        # end without exit 0, and cdi-run faults says the check failed with
        # ExitCode::kCheckFailed (6), not 2 (peers not in time) or 1 (an error).
        out = tempfile.mkdtemp(prefix="cdi-faults-check-")
        plan = os.path.join(out, "no_commands.yaml")
        with open(plan, "w") as f:
            f.write("seed: 1\nnetwork:\n  - {channels: [ARM_COMMAND], receivers: [plant], drop: 1.0}\n")
        r = subprocess.run(
            [
                sys.executable,
                os.path.join(paths.REPO, "apps", "cdi-run", "cdi-run"),
                "faults",
                "--out",
                out,
                "--plan",
                plan,
                "--duration",
                "0.5",
            ],
            capture_output=True,
            text=True,
            timeout=600,
        )
        self.assertEqual(r.returncode, 6, r.stdout + r.stderr)
        self.assertIn(f"see {os.path.join(out, 'report.md')}", r.stderr)
        self.assertNotIn("Traceback", r.stderr)
        with open(os.path.join(out, "results.json")) as f:
            results = json.load(f)
        self.assertEqual(results[0]["codes"], {"plant": 0, "observer": 0, "reaction": 0})  # the lossless run
        self.assertNotEqual(results[1]["codes"]["plant"], 0, results[1]["codes"])


if __name__ == "__main__":
    unittest.main()
