"""Process faults (docs/theory/faults.md): stall (SIGSTOP/SIGCONT), kill, and kill
and restart of each process, in lockstep and in real time, applied by the
launcher from a fault plan at plant step 1000 of a 3 s run of the paper's
closed loop (plant, observer, reaction following it with the reflex).

Each must end in the defined safe state with the right FAULT cause in HEALTH,
and leave a readable log:
- plant silent (stalled or killed): the reaction holds (SAFE_STOP, cause
  state timeout), the observer faults on the same silence; a plant that
  comes back finds no controller and brakes (COMMAND_TIMEOUT);
- observer silent: the reaction holds (SAFE_STOP, cause observer timeout)
  and keeps the plant commanded to the end (plant DONE);
- reaction silent: the plant brakes (COMMAND_TIMEOUT) and keeps stepping to
  the end; the observer stays DONE.
Restarted observer or reaction rejoin: the run completes, the newcomer's
HEALTH says where it joined, the restarted observer re-initialised
(`restarts` = 1) and in lockstep the trajectory equals the run without a
fault up to the collision, which latches within two samples of it.

Real-time watchdogs here are 200 control periods, not the default 20: this
VM stalls a vCPU for 20-60 ms every few seconds, which a 20 ms watchdog
rightly takes for a dead peer (the benchmark measures the default).
"""

import os
import tempfile
import unittest

import support
from cdi_tools import faults, logs

import cdi

RT_WATCHDOG_PERIODS = 200
SAFE_STOP = "SAFE_STOP"


class ProcessFaults(unittest.TestCase):
    # set by setUpClass
    out: str
    port: int

    @classmethod
    def setUpClass(cls) -> None:
        support.require_private_netns()
        cls.out = tempfile.mkdtemp(prefix="cdi-faults-proc-")
        cls.port = 17820

    def run_fault(
        self, mode: str, process: str, action: str, duration: float = 3.0, at: float = 1.0
    ) -> faults.FaultSummary:
        plan = os.path.join(self.out, f"{mode}_{process}_{action}.yaml")
        # Stalls last 2 s: clearly longer than every silence timeout (1 s).
        stall = ", duration: 2.0" if action == "stall" else ""
        with open(plan, "w") as f:
            f.write(f"seed: 1\nprocesses:\n  - {{process: {process}, action: {action}, at: {at}{stall}}}\n")
        type(self).port += 1
        r = faults.run(
            self.out,
            f"{mode}_{process}_{action}",
            faults=plan,
            mode=mode,
            duration=duration,
            url=support.url(self.port),
            watchdog_periods=RT_WATCHDOG_PERIODS,
        )
        s = faults.summarize(r)  # the log is readable after every fault
        self.assertEqual([e["action"] for e in s.fault_events if e["action"] != "continue"], [action], s)
        states = logs.messages(logs.read(r.log), "ARM_STATE")
        self.assertEqual([m.step for m in states], list(range(len(states))), "states not contiguous in the log")
        return s

    def check(self, s: faults.FaultSummary, process: str, state: str, fault: str = "") -> None:
        p = s.processes[process]
        self.assertEqual((p.state, p.fault), (state, fault), f"{process}: {p.fault_text} / {s}")

    def check_plant_silent(self, s: faults.FaultSummary) -> None:
        self.check(s, "reaction", "FAULT", "STATE_TIMEOUT")
        self.check(s, "observer", "FAULT", "STATE_TIMEOUT")
        self.assertEqual(s.modes[-1][1], SAFE_STOP, s.modes)
        self.assertEqual(s.modes[-1][2], cdi.reaction_status_t.CAUSE_STATE_TIMEOUT)

    def check_observer_silent(self, s: faults.FaultSummary) -> None:
        self.check(s, "reaction", "FAULT", "OBSERVER_TIMEOUT")
        self.assertEqual(s.modes[-1][1], SAFE_STOP, s.modes)
        self.assertEqual(s.modes[-1][2], cdi.reaction_status_t.CAUSE_OBSERVER_TIMEOUT)
        self.check(s, "plant", "DONE")  # held, never braked
        self.assertIsNone(s.plant_braking_from_step)
        self.assertEqual(s.last_state_step, 3000)

    def check_reaction_silent(self, s: faults.FaultSummary) -> None:
        self.check(s, "plant", "FAULT", "COMMAND_TIMEOUT")
        braking = s.plant_braking_from_step
        assert braking is not None, f"the plant never braked: {s}"
        self.assertGreaterEqual(braking, 1000)
        self.assertEqual(s.last_state_step, 3000)  # it stepped on to the end, braking
        self.check(s, "observer", "DONE")

    def test_plant_stall_and_kill(self) -> None:
        for mode in ("lockstep", "realtime"):
            with self.subTest(mode=mode, action="stall"):
                s = self.run_fault(mode, "plant", "stall")
                self.check_plant_silent(s)
                # Back from the stall it has no controller: it brakes.
                self.check(s, "plant", "FAULT", "COMMAND_TIMEOUT")
                self.assertEqual(s.last_state_step, 3000)
            with self.subTest(mode=mode, action="kill"):
                s = self.run_fault(mode, "plant", "kill")
                self.check_plant_silent(s)
                self.assertEqual(s.codes["plant"], -9)

    def test_observer_stall_and_kill(self) -> None:
        for mode in ("lockstep", "realtime"):
            for action in ("stall", "kill"):
                with self.subTest(mode=mode, action=action):
                    self.check_observer_silent(self.run_fault(mode, "observer", action))

    def test_reaction_stall_and_kill(self) -> None:
        for mode in ("lockstep", "realtime"):
            for action in ("stall", "kill"):
                with self.subTest(mode=mode, action=action):
                    self.check_reaction_silent(self.run_fault(mode, "reaction", action))

    def test_restarted_observer_and_reaction_rejoin(self) -> None:
        type(self).port += 1
        base = faults.run(self.out, "restart_base", duration=7.0, url=support.url(self.port))
        base_s = faults.summarize(base)
        det = base_s.detection_step
        assert det is not None, f"no collision latched without faults: {base_s}"
        for process in ("observer", "reaction"):
            with self.subTest(process=process, mode="lockstep"):
                s = self.run_fault("lockstep", process, "restart", duration=7.0, at=2.0)
                self.assertEqual(s.codes, {"plant": 0, "observer": 0, "reaction": 0}, s)
                self.assertGreaterEqual(s.processes[process].counters["first_step"], 2000)
                missing = dict(s.missing_steps)
                # A reaction killed between its command and its status for
                # the same step takes that one status with it.
                if process == "reaction":
                    self.assertLessEqual(missing.pop("REACTION_STATUS"), 1)
                self.assertFalse(any(missing.values()), s.missing_steps)
                if process == "observer":
                    self.assertEqual(s.observer_restarts, 1)
                # The rejoined loop is the loop without the fault up to the
                # collision, which is detected within a sample or two of it:
                # a restarted observer starts from the state it joins at, and
                # its residual still differs by ~1e-4 N·m from the
                # uninterrupted one seconds later (seen: 1.3e-4 at 3-6 s);
                # near a latch the residual climbs ~0.02 N·m per step, so
                # that moves the crossing by less than a step, either way.
                got = s.detection_step
                assert got is not None, f"no collision latched after the {process} restarted: {s}"
                if process == "reaction":  # the observer ran through: exact
                    self.assertEqual(got, det)
                self.assertLessEqual(abs(got - det), 2)
                diff = faults.compare(
                    base.log,
                    os.path.join(self.out, f"lockstep_{process}_restart.lcm"),
                    channels=("ARM_STATE", "GROUND_TRUTH", "ARM_COMMAND"),
                )
                for ch, d in diff.items():
                    self.assertTrue(d is None or (d[2] is not None and d[2] >= min(det, got)), f"{ch}: {d}")
        with self.subTest(process="observer", mode="realtime"):
            s = self.run_fault("realtime", "observer", "restart")
            self.check(s, "observer", "DONE")
            self.assertGreater(s.processes["observer"].counters["first_step"], 1000)
            self.assertEqual(s.observer_restarts, 1)


if __name__ == "__main__":
    unittest.main()
