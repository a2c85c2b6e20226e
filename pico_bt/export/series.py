"""The time series of a run, as read from its run log: what both exports write.

Frames (REP 105's names): ``map`` is the map file's frame (the simulator's ground truth);
``odom`` is odometry's frame, which starts at the run's start pose; the localised pose
(``/pose``) is in the run's global frame, which also starts at the start pose (``start``).
Both hang below ``map`` at the start pose, when the log knows it (a simulated run), or at
the identity (a real robot: no ground truth, never invented).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from pico_bt.core.io import Command, LaserData, OdometryData
from pico_bt.review.runlog import STATUS_CODE, RunLog

Pose = tuple[float, float, float]  # x, y (m), yaw (rad)
LOCALISED_KEY = "/pose"  # the blackboard key of the localised pose (``pico_bt.core.keys``)


@dataclass
class RunSeries:
    """Time-stamped series of one run (times in s, the IO's clock)."""

    start: Pose  # the start pose in the map frame (identity when unknown)
    has_truth: bool
    walls: list[tuple[float, float, float, float]]
    nodes: list[dict[str, Any]]  # index, path, type of each tree node
    scans: list[LaserData] = field(default_factory=list)
    odometry: list[OdometryData] = field(default_factory=list)
    truth: list[tuple[float, Pose]] = field(default_factory=list)
    localised: list[tuple[float, Pose]] = field(default_factory=list)
    commands: list[tuple[float, Command]] = field(default_factory=list)
    statuses: list[tuple[float, int, str, list[int]]] = field(default_factory=list)
    speech: list[tuple[float, str]] = field(default_factory=list)
    events: list[tuple[float, dict[str, Any]]] = field(default_factory=list)


def _pose(v: Any) -> Pose | None:
    if isinstance(v, list | tuple) and len(v) == 3 and all(isinstance(x, int | float) for x in v):
        return (float(v[0]), float(v[1]), float(v[2]))
    if isinstance(v, dict) and {"x", "y"} <= set(v):
        yaw = v.get("a", v.get("yaw", 0.0))
        return (float(v["x"]), float(v["y"]), float(yaw if yaw is not None else 0.0))
    return None


# a status's letter by its value: a dict keyed by the enum would call Enum.__hash__ (Python
# code) for every node of every tick, a sixth of a 10-minute run's export
_CODE_OF_VALUE = {status._value_: code for status, code in STATUS_CODE.items()}


def run_series(log: RunLog) -> RunSeries:
    """The series of ``log`` (each message once, when it was new)."""
    start = log.header.start
    series = RunSeries(
        start=start if start is not None else (0.0, 0.0, 0.0),
        has_truth=any(t.pose is not None for t in log.ticks),
        walls=[tuple(map(float, w)) for w in log.header.walls],  # type: ignore[misc]
        nodes=[{"index": n.index, "path": n.path, "type": n.type} for n in log.nodes],
    )
    last_pose: Pose | None = _pose(log.header.raw.get("initial_blackboard", {}).get(LOCALISED_KEY))
    for rec in log.ticks:
        t = rec.time
        if rec.laser is not None:
            series.scans.append(rec.laser)
        if rec.odometry is not None:
            series.odometry.append(rec.odometry)
        if rec.pose is not None:
            series.truth.append((t, rec.pose))
        if LOCALISED_KEY in rec.blackboard:
            last_pose = _pose(rec.blackboard[LOCALISED_KEY])
            if last_pose is not None:
                series.localised.append((t, last_pose))
        series.commands.append((t, rec.command))
        codes = "".join([_CODE_OF_VALUE[status._value_] for status in rec.statuses])
        series.statuses.append((t, rec.tick, codes, list(rec.ticked)))
        for ev in rec.events:
            if ev.get("kind") == "speech":
                series.speech.append((float(ev.get("time", t)), str(ev.get("text", ""))))
            else:
                series.events.append((float(ev.get("time", t)), dict(ev)))
    return series
