"""The fault vocabulary: named, parametrised faults a run can be put through.

``--faults laser_outage:2s,wheel_slip`` composes faults with commas; each is
``NAME[:VALUE][:KEY=VALUE]...`` where a bare ``VALUE`` sets the fault's main parameter and
values carry their unit (``2s``, ``200ms``, ``0.1m``, ``40deg``, ``0.2rad``, ``0.3m/s``; a bare
number is in the parameter's unit). Every parameter has a default, so a bare name is the
fault "at its default strength". The defaults are pessimistic for a PICO-class robot, not
extreme: a 0.1 s (+ up to 0.05 s) late scan or command is several times what a laser or a
base on the robot's own computer shows; ``bench/bench_faults.py`` also runs 0.2 s.

This module only names and checks faults (``FaultSet.parse``, all problems at once, with the
closest name); the simulator applies the sensor, base and world faults (``pico_bt.sim.faults``)
and the runner charges the tree's compute time (``pico_bt.runtime.compute``). Where and when a
fault strikes is drawn from the run's seed with ``FaultSet.rng``: a stream of its own per
fault, so a fault never changes the noise the run would have had without it, and a seed
repeats a faulted run exactly.

Episodic faults (outages, sectors, jumps, bumps) strike first at a time uniform in
``[FIRST_MIN_S, FIRST_MIN_S + every / 2]`` and then every ``every`` seconds, each gap scaled by
a factor uniform in ``1 +- EPISODE_JITTER``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from pico_bt.core.problems import InputError, Problem, closest_name

FIRST_MIN_S = 2.0  # s: no fault strikes before this (the robot has taken its first scans)
EPISODE_JITTER = 0.25  # relative: spread of the gaps between two episodes of a fault
_FAULT_STREAM = 0xFA17  # seeds a fault's own random stream apart from the simulator's

# unit suffix -> (dimension, factor to the SI unit)
_UNITS: dict[str, tuple[str, float]] = {
    "s": ("s", 1.0),
    "ms": ("s", 1e-3),
    "m": ("m", 1.0),
    "cm": ("m", 1e-2),
    "mm": ("m", 1e-3),
    "rad": ("rad", 1.0),
    "deg": ("rad", math.pi / 180.0),
    "m/s": ("m/s", 1.0),
    "x": ("", 1.0),
    "": ("", 1.0),
}
_VALUE = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([a-z/]*)\s*$")


@dataclass(frozen=True)
class Param:
    """One parameter of a fault: its unit (SI), default and allowed range."""

    name: str
    unit: str  # "s", "m", "rad", "m/s" or "" (a plain number)
    default: float
    low: float
    high: float
    doc: str


@dataclass(frozen=True)
class FaultKind:
    """A named fault: what it does, who applies it and its parameters (the first is the main one)."""

    name: str
    side: str  # "sim" (sensors, base, world) or "runner" (the tree's compute time)
    doc: str
    params: tuple[Param, ...]

    def param(self, name: str) -> Param:
        return next(p for p in self.params if p.name == name)


def _p(name: str, unit: str, default: float, low: float, high: float, doc: str) -> Param:
    return Param(name, unit, default, low, high, doc)


_EVERY = _p("every", "s", 30.0, 1.0, 3600.0, "mean time between two episodes")
KINDS: dict[str, FaultKind] = {
    k.name: k
    for k in (
        FaultKind(
            "laser_outage",
            "sim",
            "no scans at all for `duration` (the laser driver stalls), every `every`",
            (_p("duration", "s", 2.0, 0.1, 60.0, "length of one outage"), _EVERY),
        ),
        FaultKind(
            "scan_latency",
            "sim",
            "every scan arrives `latency` + U(0, `jitter`) late (timestamps stay true)",
            (
                _p("latency", "s", 0.1, 0.0, 2.0, "fixed delay of each scan"),
                _p("jitter", "s", 0.05, 0.0, 2.0, "extra delay, uniform in [0, jitter]"),
            ),
        ),
        FaultKind(
            "blanked_sector",
            "sim",
            "a sector of `width` reads no return for `duration` (someone's hand on the laser)",
            (
                _p("width", "rad", math.radians(40.0), 0.01, 4.0, "angular width of the sector"),
                _p("duration", "s", 5.0, 0.1, 600.0, "length of one episode"),
                _EVERY,
            ),
        ),
        FaultKind(
            "odometry_jump",
            "sim",
            "odometry jumps by `distance` in a random direction and `angle` in yaw",
            (
                _p("distance", "m", 0.1, 0.0, 2.0, "size of the jump in position"),
                _p("angle", "rad", 0.05, 0.0, math.pi, "size of the jump in heading"),
                _EVERY,
            ),
        ),
        FaultKind(
            "wheel_slip",
            "sim",
            "while the base is stalled, odometry reports `gain` x the commanded motion",
            (_p("gain", "", 1.0, 0.0, 2.0, "fraction of the commanded motion odometry shows"),),
        ),
        FaultKind(
            "bump",
            "sim",
            "the base is pushed `distance` in a random direction (odometry does not see it)",
            (
                _p("distance", "m", 0.1, 0.01, 1.0, "how far the push moves the base"),
                _p("every", "s", 60.0, 1.0, 3600.0, "mean time between two bumps"),
            ),
        ),
        FaultKind(
            "moving_object",
            "sim",
            "a box steps out across PICO's way at `speed`, waits while PICO is within "
            "`safety` of it and in its way, and leaves on the other side",
            (
                _p("speed", "m/s", 0.3, 0.05, 2.0, "walking speed of the box"),
                _p("size", "m", 0.4, 0.1, 1.0, "side of the square box"),
                _p("safety", "m", 0.5, 0.0, 3.0, "the box waits while PICO is this close"),
                _p("every", "s", 40.0, 1.0, 3600.0, "mean time between two crossings"),
            ),
        ),
        FaultKind(
            "door_closed",
            "sim",
            "a door (an annotated room door) is closed `delay` after PICO first saw it",
            (
                _p("delay", "s", 2.0, 0.0, 600.0, "time from first seen to closed"),
                _p("seen", "m", 2.0, 0.3, 20.0, "PICO has seen a door within this distance"),
            ),
        ),
        FaultKind(
            "command_latency",
            "sim",
            "every velocity command reaches the base `latency` + U(0, `jitter`) late",
            (
                _p("latency", "s", 0.1, 0.0, 2.0, "fixed delay of each command"),
                _p("jitter", "s", 0.05, 0.0, 2.0, "extra delay, uniform in [0, jitter]"),
            ),
        ),
        FaultKind(
            "tick_overrun",
            "runner",
            "sim time is charged for the tree's compute on a CPU `cpu` times as fast as the "
            "reference (a deterministic cost per node ticked and per scan processed)",
            (_p("cpu", "", 0.02, 0.001, 100.0, "CPU speed factor against the reference"),),
        ),
    )
}


@dataclass(frozen=True)
class Fault:
    """One fault with every parameter resolved (SI units)."""

    name: str
    values: tuple[tuple[str, float], ...]  # in the order of the kind's parameters

    @property
    def kind(self) -> FaultKind:
        return KINDS[self.name]

    def __getitem__(self, key: str) -> float:
        return dict(self.values)[key]

    def __str__(self) -> str:
        """Canonical text: the name and every parameter that differs from its default."""
        kind = self.kind
        parts = [self.name]
        for key, value in self.values:
            p = kind.param(key)
            if value != p.default:
                parts.append(f"{key}={_format(value, p.unit)}")
        return ":".join(parts)


def _format(value: float, unit: str) -> str:
    shown = f"{value:.6g}"
    return f"{shown}{unit}" if unit else shown


@dataclass(frozen=True)
class FaultSet:
    """The faults of one run (possibly none), in the order given."""

    faults: tuple[Fault, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.faults)

    def __iter__(self) -> Iterator[Fault]:
        return iter(self.faults)

    def __str__(self) -> str:
        return ",".join(str(f) for f in self.faults) if self.faults else "none"

    def get(self, name: str) -> Fault | None:
        return next((f for f in self.faults if f.name == name), None)

    def side(self, side: str) -> FaultSet:
        return FaultSet(tuple(f for f in self.faults if f.kind.side == side))

    def rng(self, seed: int, fault: Fault) -> np.random.Generator:
        """The random stream of ``fault`` in a run with ``seed`` (independent of the simulator's)."""
        k = list(KINDS).index(fault.name)
        return np.random.default_rng([int(seed), _FAULT_STREAM, k])

    @staticmethod
    def parse(text: str | None, where: str = "--faults") -> FaultSet:
        """``FaultSet`` from ``name[:value][:key=value],...``; ``InputError`` with every problem."""
        if text is None or text.strip() in ("", "none"):
            return FaultSet()
        problems: list[Problem] = []
        faults: list[Fault] = []
        for item in text.split(","):
            fault = _parse_one(item.strip(), where, problems)
            if fault is None:
                continue
            if any(f.name == fault.name for f in faults):
                problems.append(Problem(where, None, fault.name, "named twice; give it once"))
                continue
            faults.append(fault)
        if problems:
            raise InputError(problems)
        return FaultSet(tuple(faults))


def _parse_one(item: str, where: str, problems: list[Problem]) -> Fault | None:
    name, *args = item.split(":")
    kind = KINDS.get(name)
    if kind is None:
        problems.append(
            Problem(
                where,
                None,
                name or "(empty)",
                f"unknown fault; valid: {', '.join(KINDS)}",
                closest_name(name, KINDS),
            )
        )
        return None
    values = {p.name: p.default for p in kind.params}
    for k, arg in enumerate(args):
        key, sep, raw = arg.partition("=")
        if not sep:
            if k != 0:
                problems.append(
                    Problem(where, None, name, f"'{arg}': only the first value may omit its name")
                )
                continue
            key, raw = kind.params[0].name, arg
        if key not in values:
            problems.append(
                Problem(
                    where,
                    None,
                    name,
                    f"unknown parameter '{key}'; {name} takes {', '.join(values)}",
                    closest_name(key, values),
                )
            )
            continue
        value = _parse_value(raw, kind.param(key), f"{name}:{key}", where, problems)
        if value is not None:
            values[key] = value
    return Fault(name, tuple(values.items()))


def _parse_value(
    raw: str, p: Param, place: str, where: str, problems: list[Problem]
) -> float | None:
    m = _VALUE.match(raw.lower())
    unit = _UNITS.get(m.group(2)) if m else None
    if m is None or unit is None or (m.group(2) and unit[0] != p.unit):
        want = f"a number in {p.unit} (e.g. {_format(p.default, p.unit)})" if p.unit else "a number"
        problems.append(Problem(where, None, place, f"'{raw}' is not {want}"))
        return None
    value = float(m.group(1)) * unit[1]
    if not (math.isfinite(value) and p.low <= value <= p.high):
        problems.append(
            Problem(
                where,
                None,
                place,
                f"{_format(value, p.unit)} is out of range "
                f"[{_format(p.low, p.unit)}, {_format(p.high, p.unit)}]",
            )
        )
        return None
    return value
