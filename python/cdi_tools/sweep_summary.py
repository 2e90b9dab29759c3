"""A sweep's summary (summary.json) as typed records: what cdi_tools.sweep.summarize
builds from the rows, what merge writes and what the reports read.

The definitions of every figure are cdi_tools.sweep's (its docstring). In
memory a delay statistic that is a miss (an infinite median, p95 or maximum)
is float("inf"); summary.json and conditions.csv write it "miss". to_json()
gives each record as summary.json holds it (the file is written with sorted
keys, so the order of a record's keys is not the file's); load() reads a file
back, refusing one whose keys or values are not a summary's, naming the file
and the key.
"""

import json
import math
import typing
from collections.abc import Callable, Mapping
from dataclasses import MISSING, dataclass, field, fields, is_dataclass
from typing import Any, TypeVar

MISS = "miss"  # summary.json's word for an infinite delay statistic
LIMIT = "limit"  # the detector name of a curve of the statistical limit


def _delay_out(v: float | None) -> float | str | None:
    return MISS if v is not None and math.isinf(v) else v


class _Obj:
    """One JSON object of a file, read key by key: a missing key or a value of
    the wrong type is a ValueError naming the file and the key's path."""

    def __init__(self, path: str, value: Any, where: str) -> None:
        if not isinstance(value, dict):
            raise ValueError(f"{path}: key {where or '(top level)'}: {_short(value)} (expected an object)")
        self.path, self.d, self.where = path, value, where

    def key_path(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def _bad(self, key: str, expected: str) -> ValueError:
        if key not in self.d:
            return ValueError(f"{self.path}: key {self.key_path(key)} is missing (expected {expected})")
        return ValueError(f"{self.path}: key {self.key_path(key)}: {_short(self.d[key])} (expected {expected})")

    def has(self, key: str) -> bool:
        return key in self.d

    def text(self, key: str) -> str:
        v = self.d.get(key)
        if not isinstance(v, str):
            raise self._bad(key, "a string")
        return v

    def integer(self, key: str) -> int:
        v = self.d.get(key)
        if not isinstance(v, int) or isinstance(v, bool):
            raise self._bad(key, "an integer")
        return v

    def opt_integer(self, key: str) -> int | None:
        if key in self.d and self.d[key] is None:
            return None
        return self.integer(key)

    def flag(self, key: str) -> bool:
        v = self.d.get(key)
        if not isinstance(v, bool):
            raise self._bad(key, "true or false")
        return v

    def number(self, key: str) -> float:
        v = self.d.get(key)
        n = _as_num(v)
        if n is None:
            raise self._bad(key, "a number")
        return n

    def opt_number(self, key: str) -> float | None:
        if key in self.d and self.d[key] is None:
            return None
        v = self.d.get(key)
        n = _as_num(v)
        if n is None:
            raise self._bad(key, "a number or null")
        return n

    def delay(self, key: str) -> float | None:
        """A delay statistic: a number, "miss" (read as inf) or null."""
        v = self.d.get(key)
        if v == MISS:
            return math.inf
        if key in self.d and v is None:
            return None
        n = _as_num(v)
        if n is None:
            raise self._bad(key, f'a number, "{MISS}" or null')
        return n

    def numbers(self, key: str) -> tuple[float, ...]:
        v = self.d.get(key)
        out = [_as_num(x) for x in v] if isinstance(v, list) else [None]
        if not all(x is not None for x in out):
            raise self._bad(key, "a list of numbers")
        return tuple(x for x in out if x is not None)

    def texts(self, key: str) -> tuple[str, ...]:
        v = self.d.get(key)
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            raise self._bad(key, "a list of strings")
        return tuple(v)

    def obj(self, key: str) -> "_Obj":
        if key not in self.d:
            raise self._bad(key, "an object")
        return _Obj(self.path, self.d[key], self.key_path(key))

    def objs(self, key: str) -> list["_Obj"]:
        v = self.d.get(key)
        if not isinstance(v, list):
            raise self._bad(key, "a list of objects")
        return [_Obj(self.path, x, f"{self.key_path(key)}[{i}]") for i, x in enumerate(v)]

    def raw_list(self, key: str) -> list[Any]:
        v = self.d.get(key)
        if not isinstance(v, list):
            raise self._bad(key, "a list")
        return v


def _as_num(v: Any) -> float | None:
    """v if it is a number as JSON holds one (an int or a float, not a bool), else None."""
    return v if isinstance(v, (int, float)) and not isinstance(v, bool) else None


def _is_num(v: Any) -> bool:
    return _as_num(v) is not None


def _short(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 80 else text[:77] + "..."


# How a record's field is read from its JSON object when its type does not say (dataclasses.field
# metadata; _read_field has the rules by type):
_READ = "read"  # a function (the object, the key) -> the value
_SAME_OBJECT = "same_object"  # a record whose keys are in the object itself (a row's DelayStats), not under the key
_DELAY = {_READ: _Obj.delay}  # a delay statistic: a number, "miss" (inf) or null
_STATS = {_SAME_OBJECT: True}


@dataclass(frozen=True)
class DelayStats:
    """Delay statistics over a set of collision runs (a miss counts as an infinite delay)."""

    runs: int
    detected: int
    p_detect: float | None  # detected / runs (None: no run)
    delay_median_ms: float | None = field(metadata=_DELAY)  # [ms]; inf: a miss
    delay_p95_ms: float | None = field(metadata=_DELAY)  # nearest rank [ms]; inf: a miss
    delay_max_ms: float | None = field(metadata=_DELAY)  # [ms]; inf: a miss
    isolation_accuracy: float | None  # of the detected runs that name a link, the share naming the link hit
    force_error_latch_median_N: float | None  # [N]
    force_error_settled_median_N: float | None  # [N]
    limit_median_ms: float | None  # the statistical limit at 1/h [ms]
    ratio_median: float | None  # median delay / limit over the detected runs whose limit is > 0

    def to_json(self) -> dict[str, Any]:
        return {
            "runs": self.runs,
            "detected": self.detected,
            "p_detect": self.p_detect,
            "delay_median_ms": _delay_out(self.delay_median_ms),
            "delay_p95_ms": _delay_out(self.delay_p95_ms),
            "delay_max_ms": _delay_out(self.delay_max_ms),
            "isolation_accuracy": self.isolation_accuracy,
            "force_error_latch_median_N": self.force_error_latch_median_N,
            "force_error_settled_median_N": self.force_error_settled_median_N,
            "limit_median_ms": self.limit_median_ms,
            "ratio_median": self.ratio_median,
        }


@dataclass(frozen=True)
class FalseAlarms:
    """False alarms of one arm x sensor x detector x threshold scale (summary.json "false_alarms")."""

    arm: str
    sensor: str
    detector: str
    scale: float
    count: int
    hours: float  # force-free exposure after the hold-off [h]
    rate_per_h: float | None  # count / hours (None: no exposure)
    upper95_per_h: float | None  # the exact Poisson 95 % upper bound / hours

    def to_json(self) -> dict[str, Any]:
        return {
            "arm": self.arm,
            "sensor": self.sensor,
            "detector": self.detector,
            "scale": self.scale,
            "count": self.count,
            "hours": self.hours,
            "rate_per_h": self.rate_per_h,
            "upper95_per_h": self.upper95_per_h,
        }


@dataclass(frozen=True)
class FalseAlarmsAtTarget(FalseAlarms):
    """The same at one rate of a target axis (summary.json "false_alarms_by_target")."""

    target_per_h: float  # the rate the thresholds were calibrated for [1/h]

    def to_json(self) -> dict[str, Any]:
        return {**super().to_json(), "target_per_h": self.target_per_h}


@dataclass(frozen=True)
class OperatingPoint:
    """A detector's scale that reaches a target rate, its false alarms there and its delays."""

    scale: float
    fa_count: int
    fa_hours: float  # [h]
    fa_per_h: float  # [1/h]
    fa_upper95_per_h: float  # [1/h]
    stats: DelayStats = field(metadata=_STATS)

    def to_json(self) -> dict[str, Any]:
        return {
            "scale": self.scale,
            "fa_count": self.fa_count,
            "fa_hours": self.fa_hours,
            "fa_per_h": self.fa_per_h,
            "fa_upper95_per_h": self.fa_upper95_per_h,
            **self.stats.to_json(),
        }


def _operating_point(o: _Obj, _key: str) -> OperatingPoint | None:
    """An equal-rate row's point: its keys are the row's own, "scale" null where no scale reaches the target."""
    return _read(OperatingPoint, o) if o.opt_number("scale") is not None else None


@dataclass(frozen=True)
class EqualRate:
    """One detector of an arm x sensor at a target rate (summary.json "equal_rate")."""

    arm: str
    sensor: str
    target: str  # "1 per hour" or "lowest common"
    target_per_h: float  # [1/h]
    detector: str
    # its most sensitive scale at <= the target; None: no scale reaches it
    point: OperatingPoint | None = field(metadata={_READ: _operating_point})

    @property
    def scale(self) -> float | None:
        return self.point.scale if self.point is not None else None

    def to_json(self) -> dict[str, Any]:
        head = {
            "arm": self.arm,
            "sensor": self.sensor,
            "target": self.target,
            "target_per_h": self.target_per_h,
            "detector": self.detector,
        }
        return {**head, **self.point.to_json()} if self.point is not None else {**head, "scale": None}


@dataclass(frozen=True)
class Curve:
    """One detector's false alarms and delays at one threshold scale (summary.json "curves")."""

    arm: str
    sensor: str
    detector: str
    scale: float
    fa_per_h: float | None  # [1/h]
    fa_upper95_per_h: float | None  # [1/h]
    fa_count: int
    fa_hours: float  # [h]
    stats: DelayStats = field(metadata=_STATS)

    def to_json(self) -> dict[str, Any]:
        return {
            "arm": self.arm,
            "sensor": self.sensor,
            "detector": self.detector,
            "scale": self.scale,
            "fa_per_h": self.fa_per_h,
            "fa_upper95_per_h": self.fa_upper95_per_h,
            "fa_count": self.fa_count,
            "fa_hours": self.fa_hours,
            **self.stats.to_json(),
        }


@dataclass(frozen=True)
class LimitAtRate:
    """The statistical limit's median delay at one false-alarm rate."""

    rate_per_h: float  # [1/h]
    limit_median_ms: float | None  # [ms]; None: the limit is beyond the window for most runs

    def to_json(self) -> dict[str, Any]:
        return {"rate_per_h": self.rate_per_h, "limit_median_ms": self.limit_median_ms}


@dataclass(frozen=True)
class LimitCurve:
    """The statistical limit of an arm x sensor at each rate (summary.json "curves", detector "limit")."""

    arm: str
    sensor: str
    by_rate: tuple[LimitAtRate, ...]

    def to_json(self) -> dict[str, Any]:
        return {
            "arm": self.arm,
            "sensor": self.sensor,
            "detector": LIMIT,
            "by_rate": [p.to_json() for p in self.by_rate],
        }


@dataclass(frozen=True)
class Condition:
    """One condition x detector at its 1/h operating point (summary.json "conditions", conditions.csv)."""

    arm: str
    model_error: str
    motion: str
    sensor: str
    profile: str
    link: int | None
    detector: str
    scale: float  # the 1/h operating point, or the largest scale if none reaches it
    at_1_per_h: bool  # the scale reaches 1/h
    stats: DelayStats = field(metadata=_STATS)

    def to_json(self) -> dict[str, Any]:
        return {
            "arm": self.arm,
            "model_error": self.model_error,
            "motion": self.motion,
            "sensor": self.sensor,
            "profile": self.profile,
            "link": self.link,
            "detector": self.detector,
            "scale": self.scale,
            "at_1_per_h": self.at_1_per_h,
            **self.stats.to_json(),
        }


@dataclass(frozen=True)
class WorstCondition:
    """One of a detector's conditions with the largest median delay / limit (summary.json "per_detector")."""

    arm: str
    model_error: str
    motion: str
    sensor: str
    profile: str
    link: int | None
    ratio_median: float
    delay_median_ms: float | None = field(metadata=_DELAY)  # [ms]; inf: a miss
    limit_median_ms: float | None  # [ms]
    p_detect: float | None

    def to_json(self) -> dict[str, Any]:
        return {
            "arm": self.arm,
            "model_error": self.model_error,
            "motion": self.motion,
            "sensor": self.sensor,
            "profile": self.profile,
            "link": self.link,
            "ratio_median": self.ratio_median,
            "delay_median_ms": _delay_out(self.delay_median_ms),
            "limit_median_ms": self.limit_median_ms,
            "p_detect": self.p_detect,
        }


@dataclass(frozen=True)
class PerDetector:
    """One detector across the sweep at its 1/h operating point (summary.json "per_detector")."""

    detector: str
    conditions: int  # conditions with a median delay / limit
    median_ratio: float | None  # median over them
    worst: tuple[WorstCondition, ...]  # the five largest, largest first
    # the smallest armed_fraction of its rows (every run, scale and sensor); None: no row has one
    armed_fraction_min: float | None

    def to_json(self) -> dict[str, Any]:
        return {
            "detector": self.detector,
            "conditions": self.conditions,
            "median_ratio": self.median_ratio,
            "worst": [w.to_json() for w in self.worst],
            "armed_fraction_min": self.armed_fraction_min,
        }


@dataclass(frozen=True)
class PerProfile:
    """One detector on one force profile of an arm x sensor at its 1/h operating point (summary.json
    "per_profile"): the collision runs of every motion, model error and link with that profile."""

    arm: str
    sensor: str
    detector: str
    profile: str  # rows.csv's profile, and "push_still": a push on a motion that holds still
    scale: float  # the 1/h operating point, or the largest scale if none reaches it
    at_1_per_h: bool  # the scale reaches 1/h
    stats: DelayStats = field(metadata=_STATS)

    def to_json(self) -> dict[str, Any]:
        return {
            "arm": self.arm,
            "sensor": self.sensor,
            "detector": self.detector,
            "profile": self.profile,
            "scale": self.scale,
            "at_1_per_h": self.at_1_per_h,
            **self.stats.to_json(),
        }


@dataclass(frozen=True)
class ConditionKey:
    """A condition x detector x scale (summary.json: a list in this order)."""

    arm: str
    model_error: str
    motion: str
    sensor: str
    profile: str
    link: int | None
    detector: str
    scale: float

    def as_list(self) -> list[Any]:
        return [
            self.arm,
            self.model_error,
            self.motion,
            self.sensor,
            self.profile,
            self.link,
            self.detector,
            self.scale,
        ]


def _condition_key(o: _Obj, key: str) -> ConditionKey:
    """A limit-check item's condition: a list in ConditionKey.as_list's order."""
    c = o.raw_list(key)
    strs = all(isinstance(x, str) for x in c[:5]) and len(c) == 8 and isinstance(c[6], str)
    link_ok = len(c) == 8 and (c[5] is None or (isinstance(c[5], int) and not isinstance(c[5], bool)))
    if not (strs and link_ok and _is_num(c[7])):
        raise ValueError(
            f"{o.path}: key {o.key_path(key)}: {_short(c)} (expected [arm, model error, motion, sensor, "
            "profile, link or null, detector, scale])"
        )
    return ConditionKey(*c)


@dataclass(frozen=True)
class BelowLimit:
    """A median delay below the strict bound or the limit (summary.json "limit_check")."""

    condition: ConditionKey = field(metadata={_READ: _condition_key})
    delay_median_s: float  # [s]
    limit_median_s: float  # [s]; inf where most runs have no limit within the window
    bound_median_s: float  # [s]; as the limit
    rate_per_h: float  # the listed rate the check used [1/h]

    def to_json(self) -> dict[str, Any]:
        return {
            "condition": self.condition.as_list(),
            "delay_median_s": self.delay_median_s,
            "limit_median_s": self.limit_median_s,
            "bound_median_s": self.bound_median_s,
            "rate_per_h": self.rate_per_h,
        }


@dataclass(frozen=True)
class LimitCheck:
    """No median delay may be below the strict bound (summary.json "limit_check")."""

    checked: int
    violations: tuple[BelowLimit, ...]  # below the strict bound
    max_rate_per_h: float  # conditions above this false-alarm rate are not checked [1/h]
    not_checked_high_rate: int
    below_approximation: tuple[BelowLimit, ...]  # below the white-quantization limit, not the bound

    def to_json(self) -> dict[str, Any]:
        return {
            "checked": self.checked,
            "violations": [v.to_json() for v in self.violations],
            "max_rate_per_h": self.max_rate_per_h,
            "not_checked_high_rate": self.not_checked_high_rate,
            "below_approximation": [v.to_json() for v in self.below_approximation],
        }


@dataclass(frozen=True)
class Generalization:
    """At scale 1: the calibration's motion family or the unseen motions (summary.json "generalization")."""

    arm: str
    sensor: str
    detector: str
    motions: str  # which family
    fa_count: int
    fa_hours: float  # [h]
    fa_per_h: float | None  # [1/h]
    fa_upper95_per_h: float | None  # [1/h]
    stats: DelayStats = field(metadata=_STATS)

    def to_json(self) -> dict[str, Any]:
        return {
            "arm": self.arm,
            "sensor": self.sensor,
            "detector": self.detector,
            "motions": self.motions,
            "fa_count": self.fa_count,
            "fa_hours": self.fa_hours,
            "fa_per_h": self.fa_per_h,
            "fa_upper95_per_h": self.fa_upper95_per_h,
            **self.stats.to_json(),
        }


def _curves(o: _Obj, key: str) -> tuple[Curve | LimitCurve, ...]:
    """summary.json "curves": each item a detector's (a Curve) or the limit's (detector "limit", a LimitCurve)."""
    return tuple(_read(LimitCurve, c) if c.text("detector") == LIMIT else _read(Curve, c) for c in o.objs(key))


@dataclass(frozen=True)
class SweepSummary:
    """A sweep's summary (summary.json)."""

    rates_per_hour: tuple[float, ...]  # the limit's rates [1/h]
    detectors: tuple[str, ...]
    scales: tuple[float, ...]  # ascending
    generalization: tuple[Generalization, ...]
    collision_cases: int
    free_runs: int
    collision_rows: int
    simulated_hours_in_rows: float  # [h]
    false_alarms: tuple[FalseAlarms, ...]
    equal_rate: tuple[EqualRate, ...]
    # per arm x sensor: each detector's scales, then the limit
    curves: tuple[Curve | LimitCurve, ...] = field(metadata={_READ: _curves})
    conditions: tuple[Condition, ...]
    per_detector: tuple[PerDetector, ...]
    per_profile: tuple[PerProfile, ...]
    limit_check: LimitCheck
    # A sweep with a target axis (calibration.target_rates_per_hour): its rates and the false alarms at
    # each; the rest of the summary is the first rate's. Both None without an axis (summary.json: no key).
    targets_per_hour: tuple[float, ...] | None = None
    false_alarms_by_target: tuple[FalseAlarmsAtTarget, ...] | None = None

    def to_json(self) -> dict[str, Any]:
        """As summary.json holds it."""
        out: dict[str, Any] = {
            "rates_per_hour": list(self.rates_per_hour),
            "detectors": list(self.detectors),
            "scales": list(self.scales),
            "generalization": [g.to_json() for g in self.generalization],
            "collision_cases": self.collision_cases,
            "free_runs": self.free_runs,
            "collision_rows": self.collision_rows,
            "simulated_hours_in_rows": self.simulated_hours_in_rows,
            "false_alarms": [f.to_json() for f in self.false_alarms],
            "equal_rate": [e.to_json() for e in self.equal_rate],
            "curves": [c.to_json() for c in self.curves],
            "conditions": [c.to_json() for c in self.conditions],
            "per_detector": [p.to_json() for p in self.per_detector],
            "per_profile": [p.to_json() for p in self.per_profile],
            "limit_check": self.limit_check.to_json(),
        }
        if self.targets_per_hour is not None:
            out["targets_per_hour"] = list(self.targets_per_hour)
        if self.false_alarms_by_target is not None:
            out["false_alarms_by_target"] = [f.to_json() for f in self.false_alarms_by_target]
        return out

    def dumps(self) -> str:
        """summary.json's text."""
        return json.dumps(self.to_json(), indent=1, sort_keys=True) + "\n"

    def operating_points(self, target: str = "1 per hour") -> list[EqualRate]:
        """The equal-rate rows at one target ("1 per hour" or "lowest common"), in the summary's order."""
        return [e for e in self.equal_rate if e.target == target]


T = TypeVar("T")
_Reader = Callable[[_Obj], Any]

# The accessor of a field by its type (a field with no _READ or _SAME_OBJECT metadata).
_BY_TYPE: dict[Any, Callable[[_Obj, str], Any]] = {
    str: _Obj.text,
    int: _Obj.integer,
    (int | None): _Obj.opt_integer,
    float: _Obj.number,
    (float | None): _Obj.opt_number,
    bool: _Obj.flag,
    tuple[float, ...]: _Obj.numbers,
    tuple[str, ...]: _Obj.texts,
}


def _read_field(key: str, tp: Any, meta: Mapping[str, Any], default: Any) -> _Reader:
    """How a record's field (its key, type, metadata and default) is read from the record's object.

    By its metadata (_READ, _SAME_OBJECT), else: a field that defaults to None is None where the key is
    absent (summary.json writes no key for it) and otherwise its type without None; an accessor of _BY_TYPE;
    a record (a dataclass) from the object at key; a tuple of records from the list of objects at key.
    @throws TypeError for a type none of these reads (a record's declaration, not a file)
    """
    if _READ in meta:
        read = meta[_READ]
        return lambda o: read(o, key)
    if meta.get(_SAME_OBJECT):
        return lambda o: _read(tp, o)
    if default is None:
        (inner,) = (t for t in typing.get_args(tp) if t is not type(None))
        present = _read_field(key, inner, meta, MISSING)
        return lambda o: present(o) if o.has(key) else None
    if tp in _BY_TYPE:
        get = _BY_TYPE[tp]
        return lambda o: get(o, key)
    if isinstance(tp, type) and is_dataclass(tp):
        return lambda o: _read(tp, o.obj(key))
    item, *rest = typing.get_args(tp) or (None,)
    if typing.get_origin(tp) is tuple and rest == [Ellipsis] and isinstance(item, type) and is_dataclass(item):
        return lambda o: tuple(_read(item, x) for x in o.objs(key))
    raise TypeError(f"{key}: {tp} has no reader (give the field metadata {{_READ: function}})")


_READERS: dict[Any, tuple[tuple[str, _Reader], ...]] = {}  # _readers' by record class


def _readers(cls: Any) -> tuple[tuple[str, _Reader], ...]:
    """Each field of the record class cls, in their order, with its reader (_read_field)."""
    if cls not in _READERS:
        hints = typing.get_type_hints(cls)
        _READERS[cls] = tuple((f.name, _read_field(f.name, hints[f.name], f.metadata, f.default)) for f in fields(cls))
    return _READERS[cls]


def _read(cls: type[T], o: _Obj) -> T:
    """A record of class cls from o, its fields read in their order: the first key refused is named."""
    return cls(**{name: read(o) for name, read in _readers(cls)})


def from_json(data: Any, path: str) -> SweepSummary:
    """A summary from summary.json's parsed content.

    @param data the parsed JSON
    @param path the file it came from (named in errors)
    @throws ValueError naming the file and the key for a missing key or a value of the wrong type
    """
    o = _Obj(path, data, "")
    o.obj("limit_check")  # named first where it is missing or not an object, before the target axis's keys
    if o.has("targets_per_hour") != o.has("false_alarms_by_target"):
        key = "false_alarms_by_target" if o.has("targets_per_hour") else "targets_per_hour"
        raise ValueError(f"{path}: key {key} is missing (expected beside the other key of a target axis)")
    return _read(SweepSummary, o)


def load(path: str) -> SweepSummary:
    """A summary.json file (a merged sweep's, cdi_tools.sweep.merge).

    @param path the file
    @throws OSError for a file that cannot be read
    @throws ValueError naming the file for one that is not JSON, and the key for a missing key or a value
        of the wrong type
    """
    with open(path, encoding="utf-8") as f:
        text = f.read()
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise ValueError(f"{path}: not JSON: {e}") from e
    return from_json(data, path)
