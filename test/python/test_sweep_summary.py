"""Unit tests of summary.json's reader (cdi_tools.sweep_summary.load): a
summary holding every kind of record (an equal-rate row without a scale, the
limit's curve, a null link, a miss, the limit check's items, a target axis,
the rows per force profile)
reads back as the records it was written from, and a file with a missing key
or a value of the wrong type is refused naming the file, the key's path and
what was expected. integration.sweep does the same on a real sweep's summary,
which has no limit-check items. No process runs."""

import dataclasses
import json
import math
import os
import tempfile
import unittest
from collections.abc import Callable
from typing import Any

from cdi_tools import sweep_summary
from cdi_tools.sweep_summary import (
    BelowLimit,
    Condition,
    ConditionKey,
    Curve,
    DelayStats,
    EqualRate,
    FalseAlarms,
    FalseAlarmsAtTarget,
    Generalization,
    LimitAtRate,
    LimitCheck,
    LimitCurve,
    OperatingPoint,
    PerDetector,
    PerProfile,
    SweepSummary,
    WorstCondition,
)


def stats(median_ms: float, limit_ms: float | None) -> DelayStats:
    return DelayStats(
        runs=4,
        detected=3,
        p_detect=0.75,
        delay_median_ms=median_ms,
        delay_p95_ms=math.inf,
        delay_max_ms=math.inf,
        isolation_accuracy=None,
        force_error_latch_median_N=1.5,
        force_error_settled_median_N=None,
        limit_median_ms=limit_ms,
        ratio_median=median_ms / limit_ms if limit_ms else None,
    )


def summary() -> SweepSummary:
    """A small summary with every kind of record and of value (None, inf, a null link)."""
    key = ("rigid", "none", "const2", "realistic", "step")
    below = BelowLimit(
        ConditionKey(*key, None, "glr", 1.0),
        delay_median_s=0.004,
        limit_median_s=0.005,
        bound_median_s=0.0045,
        rate_per_h=1.0,
    )
    return SweepSummary(
        rates_per_hour=(1.0, 10.0),
        detectors=("glr", "momentum"),
        scales=(0.5, 1.0),
        generalization=(Generalization("rigid", "realistic", "glr", "unseen", 2, 0.5, 4.0, 14.4, stats(8.0, 5.0)),),
        collision_cases=6,
        free_runs=2,
        collision_rows=12,
        simulated_hours_in_rows=0.75,
        false_alarms=(FalseAlarms("rigid", "realistic", "glr", 1.0, 0, 0.5, 0.0, 7.38),),
        equal_rate=(
            EqualRate(
                "rigid", "realistic", "1 per hour", 1.0, "glr", OperatingPoint(1.0, 0, 0.5, 0.0, 7.38, stats(9.0, 5.0))
            ),
            EqualRate("rigid", "realistic", "1 per hour", 1.0, "momentum", None),
        ),
        curves=(
            Curve("rigid", "realistic", "glr", 0.5, None, None, 0, 0.0, stats(7.0, None)),
            LimitCurve("rigid", "realistic", (LimitAtRate(1.0, 5.0), LimitAtRate(10.0, None))),
        ),
        conditions=(
            Condition(*key, None, "glr", 1.0, True, stats(math.inf, 5.0)),
            Condition(*key, 3, "momentum", 1.0, False, stats(12.0, 5.0)),
        ),
        per_detector=(
            PerDetector("glr", 1, 1.8, (WorstCondition(*key, 3, 1.8, math.inf, 5.0, None),), 0.999),
            PerDetector("momentum", 0, None, (), None),
        ),
        per_profile=(
            PerProfile("rigid", "realistic", "glr", "push_still", 1.0, True, stats(400.0, 250.0)),
            PerProfile("rigid", "realistic", "momentum", "clamp", 1.0, False, stats(math.inf, 300.0)),
        ),
        limit_check=LimitCheck(
            checked=2,
            violations=(below,),
            max_rate_per_h=1000.0,
            not_checked_high_rate=1,
            below_approximation=(dataclasses.replace(below, condition=ConditionKey(*key, 2, "momentum", 0.5)),),
        ),
        targets_per_hour=(1.0, 10.0),
        false_alarms_by_target=(
            FalseAlarmsAtTarget("rigid", "realistic", "glr", 1.0, 0, 0.5, 0.0, 7.38, target_per_h=1.0),
            FalseAlarmsAtTarget("rigid", "realistic", "glr", 1.0, 3, 0.5, 6.0, 17.5, target_per_h=10.0),
        ),
    )


class SweepSummaryTest(unittest.TestCase):
    def setUp(self) -> None:
        tmp = tempfile.TemporaryDirectory()
        self.addCleanup(tmp.cleanup)
        self.path = os.path.join(tmp.name, "summary.json")

    def write(self, text: str) -> None:
        with open(self.path, "w", encoding="utf-8") as f:
            f.write(text)

    def test_a_summary_reads_back_as_written(self) -> None:
        for s in (summary(), dataclasses.replace(summary(), targets_per_hour=None, false_alarms_by_target=None)):
            self.write(s.dumps())
            loaded = sweep_summary.load(self.path)
            self.assertEqual(loaded, s)
            self.assertEqual(loaded.dumps(), s.dumps())
            self.assertEqual("targets_per_hour" in json.loads(s.dumps()), s.targets_per_hour is not None)
        # The records are the classes written, not only equal values.
        self.assertIsInstance(loaded.curves[1], LimitCurve)
        self.assertIsNone(loaded.equal_rate[1].point)
        self.assertEqual(loaded.conditions[0].stats.delay_median_ms, math.inf)

    def test_a_malformed_summary_is_refused_naming_the_file_and_the_key(self) -> None:
        def put(value: Any, *keys: Any) -> Callable[[Any], None]:
            def change(d: Any) -> None:
                for k in keys[:-1]:
                    d = d[k]
                d[keys[-1]] = value

            return change

        def pop(*keys: Any) -> Callable[[Any], None]:
            def change(d: Any) -> None:
                for k in keys[:-1]:
                    d = d[k]
                del d[keys[-1]]

            return change

        cases: list[tuple[Callable[[Any], None], str]] = [
            (pop("scales"), "key scales is missing (expected a list of numbers)"),
            (pop("limit_check", "max_rate_per_h"), "key limit_check.max_rate_per_h is missing (expected a number)"),
            (pop("conditions", 1, "profile"), "key conditions[1].profile is missing (expected a string)"),
            (pop("generalization", 0, "runs"), "key generalization[0].runs is missing (expected an integer)"),
            (pop("equal_rate", 0, "fa_hours"), "key equal_rate[0].fa_hours is missing (expected a number)"),
            (
                pop("curves", 1, "by_rate", 1, "rate_per_h"),
                "key curves[1].by_rate[1].rate_per_h is missing (expected a number)",
            ),
            (
                pop("false_alarms_by_target", 1, "target_per_h"),
                "key false_alarms_by_target[1].target_per_h is missing (expected a number)",
            ),
            (
                pop("targets_per_hour"),
                "key targets_per_hour is missing (expected beside the other key of a target axis)",
            ),
            (put(5, "false_alarms", 0, "arm"), "key false_alarms[0].arm: 5 (expected a string)"),
            (put("x", "false_alarms", 0, "hours"), "key false_alarms[0].hours: 'x' (expected a number)"),
            (put(True, "simulated_hours_in_rows"), "key simulated_hours_in_rows: True (expected a number)"),
            (put("x", "curves", 0, "fa_per_h"), "key curves[0].fa_per_h: 'x' (expected a number or null)"),
            (
                put("late", "per_detector", 0, "worst", 0, "delay_median_ms"),
                "key per_detector[0].worst[0].delay_median_ms: 'late' (expected a number, \"miss\" or null)",
            ),
            (put(1.5, "conditions", 1, "link"), "key conditions[1].link: 1.5 (expected an integer)"),
            (pop("per_profile", 1, "profile"), "key per_profile[1].profile is missing (expected a string)"),
            (
                put("all", "per_detector", 0, "armed_fraction_min"),
                "key per_detector[0].armed_fraction_min: 'all' (expected a number or null)",
            ),
            (put(1, "conditions", 0, "at_1_per_h"), "key conditions[0].at_1_per_h: 1 (expected true or false)"),
            (put([1, "a"], "rates_per_hour"), "key rates_per_hour: [1, 'a'] (expected a list of numbers)"),
            (put("glr", "detectors"), "key detectors: 'glr' (expected a list of strings)"),
            (put([], "conditions", 0), "key conditions[0]: [] (expected an object)"),
            (put({}, "generalization"), "key generalization: {} (expected a list of objects)"),
            (
                put(["rigid", "none"], "limit_check", "violations", 0, "condition"),
                "key limit_check.violations[0].condition: ['rigid', 'none'] (expected [arm, model error, motion, "
                "sensor, profile, link or null, detector, scale])",
            ),
        ]
        good = summary().to_json()
        for change, message in cases:
            data = json.loads(json.dumps(good))
            change(data)
            self.write(json.dumps(data))
            with self.assertRaises(ValueError) as caught:
                sweep_summary.load(self.path)
            self.assertEqual(str(caught.exception), f"{self.path}: {message}")
        self.write("[]")
        with self.assertRaises(ValueError) as caught:
            sweep_summary.load(self.path)
        self.assertEqual(str(caught.exception), f"{self.path}: key (top level): [] (expected an object)")


if __name__ == "__main__":
    unittest.main()
