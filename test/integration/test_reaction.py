"""Reaction over LCM: cdi-plant with the compliant obstacle, cdi-observer,
cdi-reaction following the observer in lockstep, lcm-logger.

Checks: a collision switches the controller to reflex within one control
period of the collision event; the reflex lowers the peak contact force and
the contact duration against no reaction; the arm then holds still; killing
the observer mid-run makes the controller reach safe stop, the launcher fail,
and the log stay readable.
"""

import os
import signal
import unittest
from typing import Any

import support
from cdi_tools import launcher, logs

import cdi

RIGID = "config/arms/rigid_2link.yaml"
OBSTACLE = "config/scenarios/obstacle.yaml"
OBSERVER = "config/observers/second_order.yaml"


def contact_figures(log: logs.Log) -> tuple[float, float]:
    forces = []
    for m in logs.messages(log, "GROUND_TRUTH"):
        f = sum(
            (x.force_world[0] ** 2 + x.force_world[1] ** 2) ** 0.5
            for x in m.forces
            if x.source == cdi.external_force_t.OBSTACLE
        )
        forces.append(f)
    return max(forces), sum(1 for f in forces if f > 0) * 1e-3


class Reaction(unittest.TestCase):
    # set by setUpClass
    dir: str
    threshold: str

    @classmethod
    def setUpClass(cls) -> None:
        cls.dir = support.out_dir("react")
        cls.threshold = launcher.calibrate(RIGID, OBSERVER, os.path.join(cls.dir, "th.yaml"))

    def setUp(self) -> None:
        support.require_private_netns(self)

    def run_obstacle(self, port: int, strategy: str, during: support.During | None = None) -> support.RunResult:
        return support.run_distributed(
            port,
            f"react-{strategy}",
            [
                ("observer", launcher.observer_argv(RIGID, [OBSERVER], [self.threshold])),
                (
                    "reaction",
                    launcher.reaction_argv(
                        RIGID,
                        OBSTACLE,
                        reaction=f"config/controllers/reaction_{strategy}.yaml",
                        observer="second_order",
                    ),
                ),
                ("plant", launcher.plant_argv(RIGID, OBSTACLE, wait_for=("reaction", "observer"))),
            ],
            during=during,
            expect_failure=True,
        )

    def test_reflex_within_one_period_lowers_force_and_holds_still(self) -> None:
        path_none, codes_none, _ = self.run_obstacle(17721, "none")
        path, codes, _ = self.run_obstacle(17722, "reflex")
        self.assertEqual(codes, {"plant": 0, "reaction": 0, "observer": 0})
        self.assertEqual(codes_none, {"plant": 0, "reaction": 0, "observer": 0})
        log, log_none = logs.read(path), logs.read(path_none)
        event = logs.messages(log, "COLLISION_EVENT_second_order")[0]
        status = logs.messages(log, "REACTION_STATUS")
        reflex = [m for m in status if m.mode == cdi.reaction_status_t.REFLEX]
        self.assertTrue(reflex, "never entered reflex")
        self.assertLessEqual(reflex[0].step - event.step, 1)  # within one control period
        self.assertEqual(reflex[0].last_cause, cdi.reaction_status_t.CAUSE_COLLISION)
        peak_none, dur_none = contact_figures(log_none)
        peak, dur = contact_figures(log)
        print(f"\nno reaction: peak {peak_none:.1f} N for {dur_none:.3f} s; reflex: {peak:.1f} N for {dur:.3f} s")
        self.assertLess(peak, 0.5 * peak_none)
        self.assertLess(dur, 0.5 * dur_none)
        self.assertEqual(status[-1].mode, cdi.reaction_status_t.POST_REFLEX_HOLD)
        truth = logs.messages(log, "GROUND_TRUTH")
        end = [m for m in truth if m.sim_time >= truth[-1].sim_time - 1.0]
        self.assertLess(max(abs(a - b) for a, b in zip(end[0].q, end[-1].q)), 1e-3)  # holds still

    def test_observer_death_leads_to_safe_stop_and_a_failed_run(self) -> None:
        def during(run: launcher.Run) -> support.OnState:
            def on_state(s: Any) -> None:
                if s.step == 1000 and run.procs["observer"].poll() is None:
                    os.kill(run.procs["observer"].pid, signal.SIGKILL)

            return on_state

        path, codes, failure = self.run_obstacle(17723, "reflex", during=during)
        self.assertIsNotNone(failure, "the launcher did not report the death")
        self.assertIn("observer exited", str(failure))
        log = logs.read(path)  # readable after the failure
        status = logs.messages(log, "REACTION_STATUS")
        safe = [m for m in status if m.mode == cdi.reaction_status_t.SAFE_STOP]
        self.assertTrue(safe, "controller never reached safe stop")
        self.assertEqual(safe[0].last_cause, cdi.reaction_status_t.CAUSE_OBSERVER_TIMEOUT)
        h = logs.last_health(log, "reaction")
        self.assertEqual(h.state, cdi.health_t.FAULT)
        self.assertEqual(h.fault_code, cdi.health_t.FAULT_OBSERVER_TIMEOUT)


if __name__ == "__main__":
    unittest.main()
