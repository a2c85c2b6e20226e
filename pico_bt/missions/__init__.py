"""Missions: the course challenges as plug-ins, and the registry that finds them by name.

A mission (``base.Mission``) is everything that differs between challenges: its default
tree and time limit, the files it reads and writes, what it puts on the blackboard before
the first tick, its summary fields, success rule and scoring against the map's annotations,
extra tracks for the run picture, a map generator and a lower bound. The engine (runner,
CLI, replay, viewer) asks the registry (``registry.default_missions``) and names none;
``escape_room/`` and ``hospital/`` are the two built in, others install through the
entry-point group ``pico_bt.missions``. This is the only package of the engine that names a
mission. It may import ``pico_bt.core``, ``pico_bt.perception``, ``pico_bt.mapping``,
``pico_bt.worlds`` and ``pico_bt.control``; the runtime, review and CLI import it.
"""

from pico_bt.missions.base import (
    FileInput,
    FileOutput,
    Mission,
    PoseTrack,
    RunFiles,
    RunResult,
    Score,
)
from pico_bt.missions.registry import MissionRegistry, default_missions

__all__ = [
    "FileInput",
    "FileOutput",
    "Mission",
    "MissionRegistry",
    "PoseTrack",
    "RunFiles",
    "RunResult",
    "Score",
    "default_missions",
]
