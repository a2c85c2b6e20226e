"""Missions by name: the built-in ones and those installed through entry points.

``default_missions()`` is what the composition root (the CLI) uses: the course challenges
this package ships (``escape_room``, ``hospital``) plus every entry point of the group
``pico_bt.missions``, each naming a ``Mission`` instance or subclass::

    [project.entry-points."pico_bt.missions"]
    patrol = "my_package.patrol:PatrolMission"

An entry point that cannot be loaded, or that is not a mission, is reported
(``MissionRegistry.broken``) and left out; the others still work.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from importlib.metadata import entry_points
from typing import Any

from pico_bt.core.problems import InputError, Problem, closest_name
from pico_bt.missions.base import Mission

ENTRY_POINT_GROUP = "pico_bt.missions"


class MissionRegistry:
    """Missions by name; ``get`` refuses an unknown name with the closest known one."""

    def __init__(self, missions: Iterable[Mission] = ()) -> None:
        self._missions: dict[str, Mission] = {}
        self.broken: list[str] = []  # entry points that could not be loaded, and why
        for m in missions:
            self.register(m)

    def register(self, mission: Mission | type[Mission]) -> Mission:
        m = mission() if isinstance(mission, type) else mission
        if not isinstance(m, Mission):
            raise TypeError(f"{mission!r} is not a pico_bt.missions.Mission")
        if not m.name or not m.name.isidentifier():
            raise ValueError(f"mission name {m.name!r} must be an identifier")
        if m.name in self._missions and self._missions[m.name] is not m:
            raise ValueError(f"mission '{m.name}' is registered twice")
        self._missions[m.name] = m
        return m

    def names(self) -> list[str]:
        return sorted(self._missions)

    def __contains__(self, name: object) -> bool:
        return name in self._missions

    def __iter__(self) -> Iterator[Mission]:
        return iter(self._missions[n] for n in self.names())

    def get(self, name: str, *, where: str = "mission") -> Mission:
        """The mission called ``name``; ``InputError`` naming ``where`` otherwise."""
        try:
            return self._missions[name]
        except KeyError:
            raise InputError([self.unknown(name, where)]) from None

    def unknown(self, name: str, where: str = "mission") -> Problem:
        return Problem(
            where,
            None,
            "",
            f"unknown mission '{name}'; installed: {', '.join(self.names()) or 'none'}",
            closest_name(name, self.names()),
        )

    def load_entry_points(self, group: str = ENTRY_POINT_GROUP) -> None:
        """Register every mission of the entry-point ``group``."""
        for ep in entry_points(group=group):
            try:
                obj: Any = ep.load()
                self.register(obj)
            except Exception as exc:  # a broken plug-in must not take the others down
                self.broken.append(f"entry point {ep.name} = {ep.value}: {exc}")


def builtin_missions() -> list[Mission]:
    """The course challenges shipped with pico-bt."""
    from pico_bt.missions.escape_room import MISSION as ESCAPE_ROOM
    from pico_bt.missions.hospital import MISSION as HOSPITAL

    return [ESCAPE_ROOM, HOSPITAL]


def default_missions() -> MissionRegistry:
    """The built-in missions and every installed plug-in."""
    registry = MissionRegistry(builtin_missions())
    registry.load_entry_points()
    return registry
