"""Moving objects, as in the course simulator: a shape moving between two positions.

Each ``Mover`` is a pymunk kinematic body carrying its object's shapes (so it pushes and is
felt like any obstacle). It waits until PICO comes within its trigger radius, then moves at
its speed toward the target (translation only); it pauses while PICO is within its safety
radius of it (the course simulator's ``safety_radius``), goes back and forth with ``repeat``,
and with ``leave_at_end`` it is taken out of the world once it arrives (someone walking
through). Maps declare them with ``moves:`` (``pico_bt.worlds.maps.Motion``); the
``moving_object`` fault spawns them (``faults``).

Distances are from the robot's centre to the object's bounding circle, in m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pico_bt.core.io import ROBOT_RADIUS
from pico_bt.worlds.maps import MapObject

from .obstacles import Piece, object_pieces

_ARRIVED_M = 1e-9  # m: the object is at its target
SIDE_MARGIN_M = 0.05  # m: PICO is in the object's way when its disc is this near its path


@dataclass
class Mover:
    """One moving object: its pieces where it starts, its path and its state."""

    name: str
    pieces: list[Piece]  # where it starts, world frame
    start: tuple[float, float]  # centre where it starts, m
    target: tuple[float, float]  # centre at the other end, m
    speed: float  # m/s
    trigger_radius: float  # m of clearance to PICO
    safety_radius: float  # m of clearance to PICO
    repeat: bool = False
    leave_at_end: bool = False
    state: str = "waiting"  # waiting | moving | done | gone
    offset: tuple[float, float] = (0.0, 0.0)  # m, displacement from the start
    paused: bool = False
    heading_back: bool = False  # with repeat: on the way back to the start

    @property
    def radius(self) -> float:
        """Bounding radius of the pieces around the centre, m."""
        cx, cy = self.start
        r = 0.0
        for p in self.pieces:
            if p.segment is not None:
                x1, y1, x2, y2 = p.segment
                r = max(r, math.hypot(x1 - cx, y1 - cy), math.hypot(x2 - cx, y2 - cy))
            else:
                assert p.circle is not None
                r = max(r, math.hypot(p.circle[0] - cx, p.circle[1] - cy) + p.circle[2])
        return r

    @property
    def centre(self) -> tuple[float, float]:
        return self.start[0] + self.offset[0], self.start[1] + self.offset[1]

    @property
    def goal(self) -> tuple[float, float]:
        return self.start if self.heading_back else self.target

    def half_width(self, ux: float, uy: float) -> float:
        """Half the width of the band the pieces sweep moving along the unit ``(ux, uy)``, m:
        their farthest reach across the motion (a 0.4 m box moving along an axis: 0.2 m; its
        bounding circle, 0.28 m, would count a PICO 0.1 m clear of the band as in its way)."""
        cx, cy = self.start
        w = 0.0
        for p in self.pieces:
            if p.segment is not None:
                x1, y1, x2, y2 = p.segment
                for x, y in ((x1, y1), (x2, y2)):
                    w = max(w, abs((x - cx) * uy - (y - cy) * ux))
            else:
                assert p.circle is not None
                x, y, r = p.circle
                w = max(w, abs((x - cx) * uy - (y - cy) * ux) + r)
        return w

    def clearance_to(self, x: float, y: float) -> float:
        """Distance from the robot disc at (x, y) to the object's bounding circle, m."""
        cx, cy = self.centre
        return math.hypot(x - cx, y - cy) - self.radius - ROBOT_RADIUS

    def velocity(self, robot_xy: tuple[float, float]) -> tuple[float, float]:
        """Update the state for PICO at ``robot_xy``; the velocity for the next step, m/s."""
        if self.state == "waiting" and self.clearance_to(*robot_xy) <= self.trigger_radius:
            self.state = "moving"
        if self.state != "moving":
            return 0.0, 0.0
        cx, cy = self.centre
        gx, gy = self.goal
        d = math.hypot(gx - cx, gy - cy)
        if d <= _ARRIVED_M:
            self.paused = False
            return 0.0, 0.0
        ux, uy = (gx - cx) / d, (gy - cy) / d
        rx, ry = robot_xy[0] - cx, robot_xy[1] - cy
        in_way = rx * ux + ry * uy > 0.0 and abs(rx * uy - ry * ux) < (
            self.half_width(ux, uy) + ROBOT_RADIUS + SIDE_MARGIN_M
        )
        self.paused = in_way and self.clearance_to(*robot_xy) < self.safety_radius
        if self.paused:
            return 0.0, 0.0
        return self.speed * ux, self.speed * uy

    def advance(self, vx: float, vy: float, dt: float) -> bool:
        """Move one step at (vx, vy) m/s (its ``velocity``); True when it moved or arrived."""
        if self.state != "moving" or self.paused:
            return False
        cx, cy = self.centre
        gx, gy = self.goal
        if self.speed * dt >= math.hypot(gx - cx, gy - cy) - _ARRIVED_M:
            self.offset = (gx - self.start[0], gy - self.start[1])
            if self.repeat:
                self.heading_back = not self.heading_back
            else:
                self.state = "gone" if self.leave_at_end else "done"
        else:
            self.offset = (self.offset[0] + vx * dt, self.offset[1] + vy * dt)
        return True


def object_centre(obj: MapObject) -> tuple[float, float]:
    """The centre of an object: its circle's centre or the mean of its polygon's vertices."""
    if obj.circle is not None:
        return float(obj.circle.center[0]), float(obj.circle.center[1])
    assert obj.polygon is not None
    v = np.asarray(obj.polygon, dtype=float)
    return float(v[:, 0].mean()), float(v[:, 1].mean())


def declared_movers(objects: tuple[MapObject, ...]) -> list[Mover]:
    """A ``Mover`` for every object of a map that declares ``moves:``."""
    out = []
    for obj in objects:
        if obj.moves is None:
            continue
        m = obj.moves
        out.append(
            Mover(
                name=obj.name,
                pieces=object_pieces(obj),
                start=object_centre(obj),
                target=(float(m.to[0]), float(m.to[1])),
                speed=m.speed,
                trigger_radius=m.trigger_radius,
                safety_radius=m.safety_radius,
                repeat=m.repeat,
            )
        )
    return out


def box_pieces(name: str, cx: float, cy: float, side: float) -> list[Piece]:
    """The four edges of an axis-aligned square box centred at (cx, cy), m."""
    h = side / 2.0
    corners = [(cx - h, cy - h), (cx + h, cy - h), (cx + h, cy + h), (cx - h, cy + h)]
    return [Piece("object", name, (*corners[i], *corners[(i + 1) % 4]), None) for i in range(4)]
