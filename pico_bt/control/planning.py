"""Planning on the semantic map: routes as waypoints through doors, and the door stack.

The team's planning (``specs/mission.md``): per phase a final setpoint (a point in front of a
door, the room centre, the start) and the way there. Rooms and the hallway are convex
rectangles, so the straight line between two points inside one room, each at least the
robot's radius plus the safety distance from its walls, is collision-free. A way through
the building is therefore: in each room, straight to the point in front of the next door
(``PASSAGE_BEFORE`` before its span, on its centre line; a ``Route`` of waypoints), then
square through the door to the point ``PASSAGE_AFTER`` behind it (``passage_points``), and
on through the next room. Everything is global (start = origin), metres, radians.

The door stack of the depth-first exploration holds door ids, top last: a door is pushed
when its room is explored (if the room behind it is unknown) and popped when PICO passes it,
so nested rooms are explored before PICO backs out; phase 2 pushes the doors of its route
in reverse, so the top is always the next door to pass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pico_bt.core.io import FloatArray
from pico_bt.mapping.world_model import Door, WorldModel, route

# m: the points in front of and behind a door lie this far from its span, on its centre line:
# the robot (radius 0.2 m) is then clear of the wall (its front 0.2 m from it) and faces the
# opening square on.
PASSAGE_BEFORE = 0.4
PASSAGE_AFTER = 0.4

Point = tuple[float, float]


@dataclass(frozen=True)
class Route:
    """Waypoints to drive through (global, m), the heading wanted at the last (rad or None),
    and why (for feedback)."""

    waypoints: tuple[Point, ...]
    final_yaw: float | None = None
    purpose: str = ""
    max_speed: float = 0.5  # m/s

    def __post_init__(self) -> None:
        if not self.waypoints:
            raise ValueError("a route needs at least one waypoint")

    @property
    def goal(self) -> FloatArray:
        return np.asarray(self.waypoints[-1], dtype=float)

    def length_from(self, xy: FloatArray) -> float:
        """Path length (m) from ``xy`` through all waypoints."""
        pts = [np.asarray(xy, dtype=float)] + [np.asarray(w, dtype=float) for w in self.waypoints]
        return float(sum(np.hypot(*(b - a)) for a, b in zip(pts[:-1], pts[1:], strict=True)))


def side_sign(door: Door, room_id: int) -> float:
    """+1 when ``room_id`` lies on the side the door's normal points to, -1 on the other."""
    if room_id == door.rooms[0]:
        return 1.0
    if room_id in door.rooms:
        return -1.0
    raise KeyError(f"door {door.id} does not open into room {room_id}")


def passage_points(
    door: Door, from_room: int, before: float = PASSAGE_BEFORE, after: float = PASSAGE_AFTER
) -> tuple[FloatArray, FloatArray]:
    """(in front of the door on ``from_room``'s side, behind it on the other side), m.

    The far side need not be known yet: it is simply the other side of the span.
    """
    n = np.asarray(door.normal, dtype=float)
    sign = side_sign(door, from_room)
    c = door.center
    return c + sign * before * n, c - sign * after * n


def passage_heading(door: Door, from_room: int) -> float:
    """The heading (rad) of a passage through ``door`` out of ``from_room``."""
    n = -side_sign(door, from_room) * np.asarray(door.normal, dtype=float)
    return math.atan2(float(n[1]), float(n[0]))


def route_to_room(model: WorldModel, to_room: int) -> list[Door]:
    """The doors from the room PICO is in to ``to_room`` (``ValueError`` if not connected)."""
    return route(model, model.current_room, to_room)


def push_order(doors: list[Door], position: FloatArray) -> list[int]:
    """Door ids in the order to push them: farthest from ``position`` first, so the nearest
    door ends on top of the stack."""
    p = np.asarray(position, dtype=float)
    ranked = sorted(doors, key=lambda d: (-float(np.hypot(*(d.center - p))), d.id))
    return [d.id for d in ranked]


def doors_to_explore(
    model: WorldModel, room_id: int, exclude: set[int] | None = None
) -> list[Door]:
    """The doors of a room whose far side is unknown (the rooms still to explore behind them)."""
    skip = exclude or set()
    room = model.room(room_id)
    return [model.door(i) for i in room.doors if len(model.door(i).rooms) == 1 and i not in skip]
