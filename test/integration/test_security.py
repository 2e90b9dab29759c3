"""The authenticated bus (messages/auth.h, docs/guides/security.md) against
an attacker (attacker.py): a process that knows the channels but not the
run's key, one with another deployment's key, replays of captured datagrams
and of a previous run's, flipped bytes, relabelled channels, and legitimate
processes publishing where they may not.

- Lockstep, one host and separate hosts (the attacker on a host of its own):
  trajectory, measured states, commands, residuals and detections are
  bit-identical to the run without the attacker, and every datagram it sent
  is refused by every process that receives it, counted under its cause in
  HEALTH (the ground truth, which no process receives, in the log's check);
  the burst raises the launcher's warning.
- Real time: the reaction's mode never changes because of it.
- A restarted observer rejoins, and its first incarnation's datagrams
  replayed after the restart are refused.
- A key file others may read is refused with a clear error; unsigned traffic
  is refused unless --insecure, which is loud and stated in HEALTH and the
  report.
- The Python side computes the C++ side's tag (a shared test vector).
"""

import json
import os
import subprocess
import sys
import unittest
from collections.abc import Sequence
from typing import Any

import lcm

import support
from cdi_tools import auth, closed_loop, faults, launcher, logs, paths

import cdi

HERE = os.path.dirname(os.path.abspath(__file__))
ATTACKER = os.path.join(HERE, "attacker.py")
RUN_KEY = "<the run's key>"  # in attacker_args: replaced by the attacked run's key file when it starts
# The channels a process subscribes (the reaction follows the observer):
# a datagram sent there reaches it and must be refused by it.
RECEIVES = {
    "plant": ("ARM_COMMAND", "HEALTH", "OPERATOR"),
    "observer": ("ARM_STATE", "HEALTH", "OPERATOR"),
    "reaction": ("ARM_STATE", "OBSERVER_STATUS", "HEALTH", "OPERATOR"),
}
CAUSES = auth.HEALTH_FIELDS  # cause -> health_t field
COMPARED = (
    "ARM_STATE",
    "GROUND_TRUTH",
    "ARM_COMMAND",
    "REACTION_STATUS",
    "OBSERVER_STATUS_" + faults.OBSERVER_NAME,
    "COLLISION_EVENT_" + faults.OBSERVER_NAME,
)
SPEED = 2.0  # lockstep paced at 2x real time, so that the attack lands mid-run


def expected(sent: dict[str, Any], process: str) -> dict[str, int]:
    out = {c: 0 for c in CAUSES}
    for base in RECEIVES[process]:
        for cause, n in sent.get(base, {}).items():
            out[cause] += n
    return out


class Security(unittest.TestCase):
    # set by setUpClass
    out: str
    port: int
    other_key: str

    @classmethod
    def setUpClass(cls) -> None:
        support.require_private_netns()
        cls.out = support.out_dir("security")
        cls.port = 17860
        cls.other_key = auth.write_key_file(os.path.join(cls.out, "other-deployment.key"))

    def run_closed_loop(
        self,
        name: str,
        attacker_args: Sequence[str] | None = None,
        mode: str = "lockstep",
        hosts: int = 1,
        faults_plan: str | None = None,
        scenario: str = faults.SCENARIO,
        duration: float = 6.5,
        key_file: str | None = None,
    ) -> tuple[str, dict[str, int], Any, launcher.Run]:  # sent: the attack JSON or None
        """The observer, the reaction following it and the plant, recorded;
        with attacker_args, attacker.py runs beside them (its own host with
        hosts > 1). Returns (log, codes, sent or None, run)."""
        type(self).port += 1
        th = faults.threshold(self.out)
        url = support.url(self.port)
        plant_x = [] if mode == "lockstep" else ["--command-timeout", "0.4"]
        reaction_x = [] if mode == "lockstep" else ["--state-timeout", "0.2", "--observer-timeout", "0.2"]
        with launcher.Run(
            self.out, url=url, log_name=f"{name}.lcm", hosts=hosts, faults=faults_plan, key_file=key_file
        ) as r:
            r.exits_judged_by_caller = faults_plan is not None
            r.start_logger()
            r.start("observer", launcher.observer_argv(faults.ARM, [faults.OBSERVER], [th]))
            r.start(
                "reaction",
                launcher.reaction_argv(
                    faults.ARM, scenario, reaction=faults.REACTION, observer=faults.OBSERVER_NAME, extra=reaction_x
                ),
            )
            attack_out = os.path.join(self.out, f"{name}.attack.json")
            if attacker_args is not None:
                # The attacker's "legitimate process" holds the run's own key (the processes' key file).
                args = [r.key_file or "" if a == RUN_KEY else a for a in attacker_args]
                argv = [sys.executable, ATTACKER, "--url", r.url, "--out", attack_out] + args
                r._spawn("attacker", r._place("attacker", argv))
            r.start(
                "plant",
                launcher.plant_argv(
                    faults.ARM,
                    scenario,
                    sensor=faults.SENSOR,
                    mode=mode,
                    duration=duration,
                    seed=7,
                    wait_for=("reaction", "observer"),
                    extra=plant_x,
                    lockstep_speed=SPEED,
                ),
            )
            names = ["plant", "observer", "reaction"] + (["attacker"] if attacker_args is not None else [])
            codes = r.wait(names, timeout=300.0)
            r.drain_logger()
            r.stop_all()
            sent = None
            if attacker_args is not None:
                with open(attack_out) as f:
                    sent = json.load(f)
            return r.log_path, codes, sent, r

    def check_refused(self, log_path: str, sent: dict[str, Any], run: launcher.Run) -> None:
        log = logs.read(log_path)
        for p in ("plant", "observer", "reaction"):
            h = logs.last_health(log, p)
            got = {c: getattr(h, f) for c, f in CAUSES.items()}
            self.assertEqual(got, expected(sent["sent"], p), p)
            self.assertGreaterEqual(h.auth_alarms, 1, p)  # the burst was noticed
            self.assertEqual((h.rejected_decode, h.rejected_size, h.rejected_nonfinite), (0, 0, 0), p)
            self.assertFalse(h.insecure, p)
        # The ground truth reaches no process: the log's check refuses it.
        gt = sent["sent"]["GROUND_TRUTH"]
        self.assertEqual(
            log.refused.get("unsigned", 0),
            sent["sent"]["ARM_COMMAND"]["unsigned"]
            + sent["sent"]["OPERATOR"]["unsigned"]
            + sent["sent"]["ARM_STATE"]["unsigned"]
            + gt["unsigned"],
        )
        self.assertGreaterEqual(log.refused.get("not_permitted", 0), gt.get("not_permitted", 0))
        # The launcher warned, and its report says what each process refused.
        self.assertTrue(run.auth_warnings)
        report = run.auth_report()
        self.assertFalse(report.insecure)
        self.assertEqual(report.processes["plant"].refused["bad_mac"], expected(sent["sent"], "plant")["bad_mac"])

    def test_lockstep_attack_one_host_and_separate_hosts_changes_nothing_and_is_counted(self) -> None:
        base_log, codes, _, _ = self.run_closed_loop("base")
        self.assertEqual(codes, {"plant": 0, "observer": 0, "reaction": 0})
        self.assertTrue(logs.messages(logs.read(base_log), "COLLISION_EVENT_" + faults.OBSERVER_NAME), "no detection")
        for hosts in (1, 5):  # 5: plant, observer, reaction, loggers and the attacker each on a host
            with self.subTest(hosts=hosts):
                path, codes, sent, run = self.run_closed_loop(
                    f"attacked_{hosts}",
                    hosts=hosts,
                    attacker_args=[
                        "--other-key",
                        self.other_key,
                        "--legit-key",
                        RUN_KEY,
                        "--previous-log",
                        base_log,
                    ],
                )
                self.assertEqual(codes, {"plant": 0, "observer": 0, "reaction": 0, "attacker": 0}, sent)
                self.assertEqual(
                    faults.compare(base_log, path, COMPARED), {c: None for c in COMPARED}, "the attack changed the run"
                )
                for cause in ("unsigned", "bad_mac", "replay", "not_permitted", "unknown_sender"):
                    self.assertGreater(sum(v.get(cause, 0) for v in sent["sent"].values()), 0, cause)
                self.check_refused(path, sent, run)

    def test_realtime_attack_never_changes_the_reactions_mode(self) -> None:
        free = "config/scenarios/free_motion.yaml"
        path, codes, sent, run = self.run_closed_loop(
            "attacked_realtime",
            mode="realtime",
            scenario=free,
            duration=3.0,
            attacker_args=["--other-key", self.other_key, "--at-step", "1000"],
        )
        self.assertEqual(codes["attacker"], 0, sent)
        log = logs.read(path)
        modes = {m.mode for m in logs.messages(log, "REACTION_STATUS")}
        self.assertEqual(modes, {cdi.reaction_status_t.TRACKING})
        self.assertFalse(any(m.plant_mode == cdi.arm_state_t.PLANT_BRAKING for m in logs.messages(log, "ARM_STATE")))
        for p in ("plant", "observer", "reaction"):
            h = logs.last_health(log, p)
            self.assertEqual(h.state, cdi.health_t.DONE, p)
            want = expected(sent["sent"], p)
            self.assertEqual(h.rejected_unsigned, want["unsigned"], p)
            self.assertEqual(h.rejected_bad_mac, want["bad_mac"], p)
            self.assertEqual(h.rejected_replay, want["replay"], p)

    def test_an_installed_key_still_refuses_the_previous_runs_datagrams(self) -> None:
        # One operator key for both runs: each run derives its own keys from it and a fresh run id.
        installed = auth.write_key_file(os.path.join(self.out, "installed.key"))
        first, codes, _, _ = self.run_closed_loop("installed_1", duration=1.0, key_file=installed)
        self.assertEqual(codes, {"plant": 0, "observer": 0, "reaction": 0})
        path, codes, sent, _ = self.run_closed_loop(
            "installed_2", duration=2.0, key_file=installed, attacker_args=["--at-step", "300", "--previous-log", first]
        )
        self.assertEqual(codes["attacker"], 0, sent)
        log = logs.read(path)  # verified with the run's derived keys, <log>.key
        self.assertEqual(len(logs.messages(log, "ARM_STATE")), 2001)
        for p in ("plant", "observer", "reaction"):
            h = logs.last_health(log, p)
            self.assertEqual({c: getattr(h, f) for c, f in CAUSES.items()}, expected(sent["sent"], p), p)
        # The previous run's datagrams were among them, each one refused as a bad MAC.
        self.assertEqual(sent["sent"]["HEALTH"], {"bad_mac": 10})

    def test_restarted_observer_rejoins_and_its_old_datagrams_are_refused(self) -> None:
        plan = os.path.join(self.out, "restart_observer.yaml")
        with open(plan, "w") as f:
            f.write("seed: 1\nprocesses:\n  - {process: observer, action: restart, at: 2.0}\n")
        path, codes, sent, run = self.run_closed_loop(
            "restart", faults_plan=plan, duration=5.0, attacker_args=["--at-step", "300", "--restart-replay"]
        )
        self.assertEqual(sent["observer_sessions"], 2, sent)
        self.assertEqual(sent["sent"]["OBSERVER_STATUS"], {"replay": 10})
        log = logs.read(path)
        statuses = logs.messages(log, "OBSERVER_STATUS_" + faults.OBSERVER_NAME)
        self.assertEqual(statuses[-1].restarts, 1)  # the restarted observer rejoined and ran to the end
        self.assertEqual(statuses[-1].step, 5000)
        h = logs.last_health(log, "reaction")
        self.assertEqual(h.state, cdi.health_t.DONE)
        # Refused: the replayed old-session statuses, plus the captured states replayed.
        self.assertEqual(h.rejected_replay, expected(sent["sent"], "reaction")["replay"])
        self.assertEqual(codes["reaction"], 0)

    def test_key_files_others_may_read_and_unsigned_traffic_are_refused(self) -> None:
        key = os.path.join(self.out, "open.key")
        auth.write_key_file(key)
        os.chmod(key, 0o644)
        r = subprocess.run(
            [paths.app("cdi-plant"), "--key-file", key, "--duration", "0.1"],
            capture_output=True,
            text=True,
            timeout=30,
            cwd=paths.REPO,
        )
        self.assertNotEqual(r.returncode, 0)
        self.assertIn(f"key file {key}: mode 0644 lets group or others access it", r.stderr)
        r = subprocess.run(
            [paths.app("cdi-plant"), "--duration", "0.1"], capture_output=True, text=True, timeout=30, cwd=paths.REPO
        )
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("no --key-file", r.stderr)
        with self.assertRaisesRegex(launcher.ProcessFailed, "mode 0644 lets group or others access it"):
            launcher.Run(os.path.join(self.out, "open"), key_file=key)


class WireFormat(unittest.TestCase):
    """No network: the Python side computes what the C++ side does."""

    def test_the_tag_is_the_one_libsodium_computes(self) -> None:
        # The vector of messages/test/auth_test.cc (libsodium's crypto_generichash).
        s = auth.Signer(auth.KeyRing(1, bytes(range(32))), "plant", 0x0123456789ABCDEF)
        d = s.sign("ARM_STATE", bytes([1, 2, 3]))
        self.assertEqual(
            d[3:43].hex(), "4344490100000001706c616e7400000000000000000000000123456789abcdef0000000000000001"
        )
        self.assertEqual(d[43:].hex(), "5440ffe9012ae49dcbb48f3df2f04f8cb342c62d24efb8af4ae279fbc341075c")
        run = auth.derive_run_keys(auth.KeyRing(7, bytes(range(32))), "run-1")  # as DeriveRunKeys
        self.assertEqual(
            (run.current_id, run.current.hex()), (7, "2360aa9245631ba4603b04e262b6e1a189aefd18cd342893f39678cb38c2d440")
        )
        v = auth.Verifier(auth.KeyRing(1, bytes(range(32))))
        self.assertEqual(v.check("ARM_STATE", d), ("accepted", bytes([1, 2, 3])))
        self.assertEqual(v.check("ARM_STATE", d)[0], "replay")
        self.assertEqual(v.check("ARM_COMMAND", d)[0], "bad_mac")
        self.assertEqual(v.check("ARM_STATE", d[:3])[0], "unsigned")


class InsecureMode(unittest.TestCase):
    def setUp(self) -> None:
        support.require_private_netns(self)

    def test_insecure_runs_unsigned_says_so_loudly_and_in_health_and_the_report(self) -> None:
        out = support.out_dir("insecure")
        log, _ = closed_loop.run(
            out, faults.ARM, "config/scenarios/free_motion.yaml", duration=0.5, url=support.url(17879), insecure=True
        )
        report = closed_loop.last_auth
        assert report is not None, "closed_loop.run left no auth report"
        self.assertTrue(report.insecure)
        self.assertIn("INSECURE", closed_loop.describe_auth(report))
        for p in ("plant", "reaction"):
            with open(os.path.join(out, f"{p}.stderr")) as f:
                self.assertIn("WARNING: INSECURE MODE", f.read())
            self.assertTrue(report.processes[p].insecure, p)
            self.assertGreater(report.processes[p].accepted_unsigned, 0, p)
        # What third-party LCM tools see: bare LCM encodings, no trailer.
        ev = next(e for e in lcm.EventLog(log, "r") if e.channel == "ARM_STATE")
        self.assertIsNone(auth.parse_trailer(ev.data))
        self.assertEqual(cdi.arm_state_t.decode(ev.data).encode(), ev.data)


if __name__ == "__main__":
    unittest.main()
