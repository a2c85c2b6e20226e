"""The physical world: a pymunk space built from a ``WorldMap``, and PICO's base in it.

Walls and polygon edges are static segments of radius 0, circle objects static circles;
objects that appear ``after_parking`` are added by ``reveal_hidden_objects()``. PICO is a
dynamic disc (``ROBOT_RADIUS``) dragged by a kinematic control body through a PivotJoint and
a GearJoint with zero ``max_bias`` and finite ``max_force`` (pymunk's top-down friction /
"tank" pattern): the joints make the base track the commanded velocity with bounded force,
so against a wall it stalls on the contact instead of tunnelling or sinking in. The
command is in the robot frame and is turned into the world frame every physics step.

Contacts are pymunk *begin* events; every physics step the true pose is recorded in
``GroundTruth``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import pymunk
from pymunk._chipmunk_cffi import lib as _cp

from pico_bt.core.io import ROBOT_RADIUS
from pico_bt.worlds.maps import WorldMap

from .moving import Mover, declared_movers
from .obstacles import Obstacles, Piece
from .truth import Contact, GroundTruth

ROBOT_MASS_KG = 5.0
# The joints' force limits: 60 N accelerates the 5 kg base at 12 m/s^2 (0 -> 0.5 m/s in
# 0.04 s), so an acceleration barely shows in the filtered effort while a stall saturates.
DRIVE_MAX_FORCE_N = 60.0
DRIVE_MAX_TORQUE_NM = 6.0
ROBOT_FRICTION = 0.3  # bumper on wall (pymunk multiplies both shapes' friction)
OBSTACLE_FRICTION = 1.0
COLLISION_SLOP_M = 0.0005  # allowed overlap; pymunk's default 0.1 is in "pixels"
SOLVER_ITERATIONS = 10

ROBOT_COLLISION_TYPE = 1
OBSTACLE_COLLISION_TYPE = 2


def _step_space(space: pymunk.Space, dt: float) -> None:
    """``space.step(dt)``, as pymunk 7's ``Space.step`` does it: Chipmunk's step under the
    space's lock, then what the callbacks queued (nothing, here: the contact callback only
    records). Its wrapper's bookkeeping around the step (an ``add()`` of nothing, the loops over
    empty queues) costs as much as the step itself, ten steps a tick; a space with a body to
    check first or a threaded one goes through ``Space.step`` itself."""
    if space._bodies_to_check or space.threaded:
        space.step(dt)
        return
    space._locked = True
    try:
        _cp.cpSpaceStep(space._space, dt)
        space._removed_shapes.clear()
    finally:
        space._locked = False
    if space._add_later or space._remove_later or space._post_step_callbacks:
        # (the rest of ``Space.step``, step for step)
        space.add(*space._add_later)
        space._add_later.clear()
        removed = set()
        while space._remove_later:
            to_remove, _ = space._remove_later.popitem()
            if to_remove not in removed:
                removed.add(to_remove)
                space._remove(to_remove)
        for key in space._post_step_callbacks:
            space._post_step_callbacks[key](space)
        space._post_step_callbacks.clear()


class DriveLoad(NamedTuple):
    """Force the drive applied in the last step, as fractions of its limits, robot frame.

    (A named tuple, immutable as a frozen dataclass and cheaper to make: one a physics step.)
    """

    x: float
    y: float
    th: float


class SimWorld:
    """pymunk world + robot; ``step(vx, vy, va)`` advances one fixed physics step."""

    def __init__(
        self,
        world_map: WorldMap,
        physics_step_s: float = 0.01,
        start: tuple[float, float, float] | None = None,
        radius: float = ROBOT_RADIUS,
    ) -> None:
        self.map = world_map
        self.dt = float(physics_step_s)
        self.radius = radius
        self.steps = 0
        self.space = pymunk.Space()
        self.space.gravity = (0.0, 0.0)
        self.space.collision_slop = COLLISION_SLOP_M
        self.space.iterations = SOLVER_ITERATIONS
        self.obstacles = Obstacles(world_map)
        self._shape_piece: dict[pymunk.Shape, Piece] = {}
        self.movers: list[Mover] = declared_movers(world_map.objects)
        self._mover_shapes: dict[str, tuple[pymunk.Body, list[pymunk.Shape]]] = {}
        self.geometry_version = 0  # counts changes of the obstacles (the laser follows)
        moving = {m.name for m in self.movers}
        self._add_pieces(
            [p for p in self.obstacles.pieces if not (p.kind == "object" and p.name in moving)]
        )
        for mover in self.movers:
            self._attach_mover(mover)

        x0, y0, yaw0 = (
            start
            if start is not None
            else (world_map.start.x, world_map.start.y, world_map.start.yaw)
        )
        moment = pymunk.moment_for_circle(ROBOT_MASS_KG, 0.0, radius)
        self.robot = pymunk.Body(ROBOT_MASS_KG, moment)
        self.robot.position = (x0, y0)
        self.robot.angle = yaw0
        disc = pymunk.Circle(self.robot, radius)
        disc.friction = ROBOT_FRICTION
        disc.elasticity = 0.0
        disc.collision_type = ROBOT_COLLISION_TYPE
        self.control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.control.position = (x0, y0)
        self.control.angle = yaw0
        self.pivot = pymunk.PivotJoint(self.control, self.robot, (0.0, 0.0), (0.0, 0.0))
        self.pivot.max_bias = 0.0
        self.pivot.max_force = DRIVE_MAX_FORCE_N
        self.gear = pymunk.GearJoint(self.control, self.robot, 0.0, 1.0)
        self.gear.max_bias = 0.0
        self.gear.max_force = DRIVE_MAX_TORQUE_NM
        self.space.add(self.robot, disc, self.control, self.pivot, self.gear)
        # the Chipmunk objects behind them, for ``step``'s direct reads and writes
        self._robot_c = self.robot._body
        self._control_c = self.control._body
        self._pivot_c = self.pivot._constraint
        self._gear_c = self.gear._constraint
        self.space.on_collision(ROBOT_COLLISION_TYPE, OBSTACLE_COLLISION_TYPE, begin=self._on_begin)

        self.truth = GroundTruth(self.obstacles, radius)
        self.truth.record_pose(0.0, x0, y0, yaw0)
        self.load = DriveLoad(0.0, 0.0, 0.0)

    # -- geometry ------------------------------------------------------------------------
    def _add_pieces(
        self, pieces: list[Piece], body: pymunk.Body | None = None
    ) -> list[pymunk.Shape]:
        body = body if body is not None else self.space.static_body
        shapes: list[pymunk.Shape] = []
        for piece in pieces:
            shape: pymunk.Shape
            if piece.segment is not None:
                x1, y1, x2, y2 = piece.segment
                shape = pymunk.Segment(body, (x1, y1), (x2, y2), 0.0)
            else:
                assert piece.circle is not None
                cx, cy, r = piece.circle
                shape = pymunk.Circle(body, r, offset=(cx, cy))
            shape.friction = OBSTACLE_FRICTION
            shape.elasticity = 0.0
            shape.collision_type = OBSTACLE_COLLISION_TYPE
            self._shape_piece[shape] = piece
            shapes.append(shape)
        if shapes:
            self.space.add(*shapes)
        return shapes

    def _attach_mover(self, mover: Mover) -> None:
        """Put a moving object's shapes on a kinematic body of its own (at the origin, so
        their local coordinates are the world's at the start)."""
        body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.space.add(body)
        self._mover_shapes[mover.name] = (body, self._add_pieces(mover.pieces, body))

    def add_mover(self, mover: Mover) -> None:
        """A moving object steps into the world (the ``moving_object`` fault)."""
        self.truth.geometry_changed()
        self.obstacles.add_pieces(mover.pieces)
        self.movers.append(mover)
        self._attach_mover(mover)
        self.geometry_version += 1

    def add_wall(self, piece: Piece) -> None:
        """A wall segment appears (a door is closed)."""
        self.truth.geometry_changed()
        self.obstacles.add_pieces([piece])
        self._add_pieces([piece])
        self.geometry_version += 1

    def _move_objects(self, velocities: list[tuple[float, float]]) -> None:
        """After a physics step: move the moving objects' pieces with their bodies."""
        changed = False
        for mover, (vx, vy) in zip(list(self.movers), velocities, strict=True):
            if not mover.advance(vx, vy, self.dt):
                continue
            if not changed:
                self.truth.geometry_changed()  # fold the poses so far against the old places
                changed = True
            body, shapes = self._mover_shapes[mover.name]
            if mover.state == "gone":
                self.space.remove(body, *shapes)
                self.obstacles.remove_object(mover.name)
                self.movers.remove(mover)
            else:
                body.position = mover.offset
                body.velocity = (0.0, 0.0)
                self.obstacles.translate_object(mover.name, mover.pieces, *mover.offset)
        if changed:
            self.geometry_version += 1

    def reveal_hidden_objects(self) -> bool:
        """Place the ``after_parking`` objects; False if there were none left to place."""
        if not self.obstacles.has_hidden:
            return False
        self.truth.geometry_changed()
        self._add_pieces(self.obstacles.reveal_hidden())
        return True

    def _on_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        a, b = arbiter.shapes
        other = b if a.collision_type == ROBOT_COLLISION_TYPE else a
        piece = self._shape_piece[other]
        points = arbiter.contact_point_set.points
        if points:
            px = sum(p.point_b.x for p in points) / len(points)
            py = sum(p.point_b.y for p in points) / len(points)
        else:  # pragma: no cover - a begin event always has a contact point
            px, py = self.robot.position
        self.truth.record_contact(
            Contact(
                time=(self.steps + 1) * self.dt,
                x=float(px),
                y=float(py),
                label=piece.label,
                segment=piece.segment,
                parking=piece.parking,
            )
        )

    # -- state -----------------------------------------------------------------------------
    @property
    def pose(self) -> tuple[float, float, float]:
        """True pose: x, y (m), yaw (rad, unwrapped)."""
        p = self.robot.position
        return p.x, p.y, self.robot.angle

    def robot_velocity(self) -> tuple[float, float, float]:
        """The base's true velocity now: vx, vy (m/s, world frame), angular (rad/s)."""
        v = _cp.cpBodyGetVelocity(self._robot_c)
        return v.x, v.y, _cp.cpBodyGetAngularVelocity(self._robot_c)

    @property
    def time(self) -> float:
        return self.steps * self.dt

    def step(
        self, vx: float, vy: float, va: float, push: tuple[float, float] = (0.0, 0.0)
    ) -> tuple[float, float, float]:
        """One physics step with the velocity reference (vx, vy, va) in the robot frame;
        ``push`` (m/s, world frame) is added to the drive's target (a bump). Returns the true
        pose after it (``pose``, read once: the step's caller needs it next)."""
        # (Chipmunk's accessors called directly: the same numbers as the bodies' properties,
        # without a Vec2d built for each read; ten steps a tick read and write a dozen)
        robot, control = self._robot_c, self._control_c
        yaw = _cp.cpBodyGetAngle(robot)
        c, s = math.cos(yaw), math.sin(yaw)
        wvx = c * vx - s * vy
        wvy = s * vx + c * vy
        v = _cp.cpBodyGetVelocity(robot)  # (a copy: the velocity before the step)
        w = _cp.cpBodyGetAngularVelocity(robot)
        _cp.cpBodySetVelocity(control, (wvx + push[0], wvy + push[1]))
        _cp.cpBodySetAngularVelocity(control, va)
        velocities: list[tuple[float, float]] = []
        if self.movers:
            here = (float(self.robot.position.x), float(self.robot.position.y))
            velocities = [m.velocity(here) for m in self.movers]
            for m, vel in zip(self.movers, velocities, strict=True):
                self._mover_shapes[m.name][0].velocity = vel
        _step_space(self.space, self.dt)
        self.steps += 1
        if self.movers:
            self._move_objects(velocities)
        # Drive load: the joints' impulse, in the direction of the velocity error they
        # corrected (robot frame), as a fraction of their force limits.
        ex, ey = wvx - v.x, wvy - v.y
        en = math.hypot(ex, ey)
        frac = _cp.cpConstraintGetImpulse(self._pivot_c) / (DRIVE_MAX_FORCE_N * self.dt)
        if en > 0.0:
            fx = frac * (c * ex + s * ey) / en
            fy = frac * (c * ey - s * ex) / en
        else:
            fx = fy = 0.0
        torque = _cp.cpConstraintGetImpulse(self._gear_c) / (DRIVE_MAX_TORQUE_NM * self.dt)
        self.load = DriveLoad(fx, fy, math.copysign(torque, va - w) if va != w else 0.0)
        p = _cp.cpBodyGetPosition(robot)
        x, y, yaw = p.x, p.y, _cp.cpBodyGetAngle(robot)
        self.truth.record_pose(self.steps * self.dt, x, y, yaw)
        return x, y, yaw
