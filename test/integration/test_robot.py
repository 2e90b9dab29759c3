"""A 7-joint robot through the LCM processes: the flexible-joint Franka Panda
(config/robots/panda_flexible.yaml), realistic encoders, a minimum-jerk move,
5 N at the middle of link 4 (config/scenarios/panda_link4.yaml). cdi-plant,
cdi-observer (the GLR and the sliding-mode observer, calibrated by
cdi-calibrate on reachable moves) and cdi-reaction run as separate
processes, lcm-logger records; the detectors latch after the force and name
link 4, and the recorded states replayed into a fresh cdi-observer give the
same statuses and events byte for byte.
"""

import os
import subprocess
import unittest

import support
from cdi_tools import launcher, logs

PANDA = "config/robots/panda_flexible.yaml"
SCENARIO = "config/scenarios/panda_link4.yaml"
SENSOR = "config/sensors/realistic.yaml"
OBSERVERS = ["config/observers/momentum_glr.yaml", "config/observers/sliding_mode.yaml"]
ONSET = 2.6  # [s], the scenario's force
# Seven joints: refine the isolated link on band exits that persist and let
# the contact episode outlast the residual's chatter at its band's edge
# (IsolationOptions, docs/guides/own-robot.md).
ISOLATION = ["--isolation-persistence", "3", "--episode-gap", "100"]


class Robot(unittest.TestCase):
    # set by setUpClass
    dir: str
    thresholds: list[str]

    @classmethod
    def setUpClass(cls) -> None:
        cls.dir = support.out_dir("robot")
        cls.thresholds = [
            launcher.calibrate(
                PANDA, o, os.path.join(cls.dir, f"th{i}.yaml"), sensor=SENSOR, extra=["--moves", "3", "--duration", "6"]
            )
            for i, o in enumerate(OBSERVERS)
        ]

    def setUp(self) -> None:
        support.require_private_netns(self)

    def test_panda_force_on_link_4_detected_isolated_and_replayed_bit_for_bit(self) -> None:
        observer = launcher.observer_argv(PANDA, OBSERVERS, self.thresholds, extra=ISOLATION)
        path, codes, _ = support.run_distributed(
            17731,
            "robot-live",
            [
                ("observer", observer),
                ("reaction", launcher.reaction_argv(PANDA, SCENARIO)),
                (
                    "plant",
                    launcher.plant_argv(
                        PANDA, SCENARIO, sensor=SENSOR, duration=3.6, wait_for=("reaction", "observer")
                    ),
                ),
            ],
        )
        self.assertEqual(codes, {"plant": 0, "reaction": 0, "observer": 0})
        log = logs.read(path)
        self.assertEqual({ch: k for ch, k in logs.missing_steps(log).items() if k}, {}, "incomplete log")
        truth = logs.messages(log, "GROUND_TRUTH")
        self.assertEqual(truth[0].num_joints, 7)
        for name in ("momentum_glr", "sliding_mode"):
            events = logs.messages(log, f"COLLISION_EVENT_{name}")
            self.assertEqual(len(events), 1, f"{name}: one latched collision expected")
            e = events[0]
            self.assertGreaterEqual(e.sim_time, ONSET, f"{name}: latched before the force")
            self.assertLess(e.sim_time, ONSET + 0.05, name)
            statuses = logs.messages(log, f"OBSERVER_STATUS_{name}")
            self.assertEqual(statuses[-1].collision_link, 4, f"{name}: isolated link")
            self.assertEqual([m.step for m in statuses], list(range(3601)))

        replay = os.path.join(os.path.dirname(path), "replay.lcm")
        key = ["--key-file", support.run_key(path)]
        rc = subprocess.run(
            observer + key + ["--input-url", f"file://{path}?speed=0", "--lcm-url", f"file://{replay}?mode=w"],
            capture_output=True,
            timeout=300,
        )
        self.assertEqual(rc.returncode, 0, rc.stderr.decode())
        rlog = logs.read(replay)
        for name in ("momentum_glr", "sliding_mode"):
            for ch in (f"OBSERVER_STATUS_{name}", f"COLLISION_EVENT_{name}"):
                live = [raw for _, raw, _ in log[ch]]
                again = [raw for _, raw, _ in rlog[ch]]
                self.assertEqual(len(again), len(live), f"{ch}: replay has another length")
                self.assertEqual(
                    [k for k, (x, y) in enumerate(zip(live, again)) if x != y], [], f"{ch}: replay differs"
                )


if __name__ == "__main__":
    unittest.main()
