"""Semantic world model of a building: hallway, rooms, their corners and doors, PICO's pose.

The team's design (``specs/mission.md``, "World model / mapping"): a list of rooms, each with
its corners and exits (the entrance among them) in global coordinates; detections made in the
robot frame are placed with the current global pose; a detected door that matches no known
door is a new door, and passing through it makes a new room. The rooms and doors form a tree
(the challenge guarantees no loops): the hallway is the root, every other room hangs from the
door it was entered through (its *entrance*), and its *depth* is the number of doors from the
hallway (where PICO starts).

Everything here is pure: a ``WorldModel`` (frozen pydantic model) goes in, a new model or a
query result comes out. Matching uses the team's 0.05 m uncertainty margin plus the spread of
the detection (the scatter of a feature averaged over 10 scans).

Rules, in the design's words and where we chose:

* a door sighting matches a known door when both its end points lie within
  ``margin + spread`` of the known door's end points (either order); a match refines the known
  door (running mean over its sightings), no match adds a door to the room PICO is in;
* a feature seen *through* a door of the current room (the sight line crosses the door's span)
  belongs to the room behind that door when it is known, and is ignored when it is not yet
  known (it will be seen again from inside);
* a corner lying within ``margin + spread`` of a door's span is a door jamb, not a room corner;
  a corner within ``margin + spread`` of a known corner of its room refines that corner;
* crossing a door's span (the segment between two consecutive poses intersects it) moves PICO
  into the room on its other side, creating that room on the first passage.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from pico_bt.core.geometry import segment_distances
from pico_bt.core.io import FloatArray

Point = tuple[float, float]

UNCERTAINTY_MARGIN = 0.05  # m, the team's world-model margin for "the same feature"
HALLWAY_ID = 0  # the root of the room tree: PICO starts in the hallway


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Pose2D(_Model):
    """A global pose: m, m, rad (yaw counter-clockwise from +x)."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0

    @property
    def xy(self) -> FloatArray:
        return np.array([self.x, self.y])


class Corner(_Model):
    """A room corner in global coordinates, averaged over ``seen`` sightings."""

    x: float
    y: float
    spread: float = Field(default=0.0, ge=0.0)  # m, scatter of the averaged sightings
    seen: int = Field(default=1, ge=1)


class Door(_Model):
    """An opening between two rooms; ``rooms[0]`` is the side it was first seen from.

    ``normal`` is the unit normal of the door's span pointing into ``rooms[0]``; ``rooms`` has
    one entry until PICO passes the door (the room behind it is then known).
    """

    id: int = Field(ge=0)
    p1: Point
    p2: Point
    spread: float = Field(default=0.0, ge=0.0)  # m
    seen: int = Field(default=1, ge=1)
    rooms: tuple[int, ...] = Field(min_length=1, max_length=2)
    normal: Point

    @property
    def center(self) -> FloatArray:
        return (np.asarray(self.p1) + np.asarray(self.p2)) / 2.0

    @property
    def width(self) -> float:
        return float(math.dist(self.p1, self.p2))

    @property
    def segment(self) -> FloatArray:
        return np.array([*self.p1, *self.p2], dtype=float)

    def other_side(self, room_id: int) -> int | None:
        """The room on the other side of the door from ``room_id`` (None if not known yet)."""
        others = [r for r in self.rooms if r != room_id]
        return others[0] if others and room_id in self.rooms else None


RoomKind = Literal["hallway", "room"]


class Room(_Model):
    """The hallway or a room: its corners and doors (ids), place in the tree, explored flag."""

    id: int = Field(ge=0)
    name: str
    kind: RoomKind = "room"
    parent: int | None = None  # the room it was entered from (None for the hallway)
    entrance: int | None = None  # door id through which it was entered (None for the hallway)
    depth: int = Field(default=0, ge=0)  # doors from the hallway
    doors: tuple[int, ...] = ()
    corners: tuple[Corner, ...] = ()
    explored: bool = False
    # a point well inside it (the farthest from its walls): where to look from (m)
    view: tuple[float, float] | None = None


Wall = tuple[float, float, float, float]


class GridSnapshot(_Model):
    """The occupancy grid's cell states (0 unknown, 1 free, 2 occupied) as saved: its cell
    (0, 0) centre, m, cell size, m, shape and the states (``occupancy.encode_states``)."""

    origin: tuple[float, float]
    resolution: float = Field(gt=0.0)
    rows: int = Field(ge=1)
    cols: int = Field(ge=1)
    cells: str


class WorldModel(_Model):
    """The whole semantic map plus PICO's global pose and the room it is in.

    ``walls`` are the wall segments mapped in phase 1 (x1, y1, x2, y2, m), kept so that phase 2
    can localise against the known map.
    """

    rooms: tuple[Room, ...]
    doors: tuple[Door, ...] = ()
    pose: Pose2D = Pose2D()
    current_room: int = HALLWAY_ID
    walls: tuple[Wall, ...] = ()
    axis: float = 0.0  # rad, the building's axis (the hallway's direction at the start)
    occupancy: GridSnapshot | None = None  # everything seen in phase 1, clutter included

    def room(self, room_id: int) -> Room:
        for r in self.rooms:
            if r.id == room_id:
                return r
        raise KeyError(f"no room with id {room_id}")

    def door(self, door_id: int) -> Door:
        for d in self.doors:
            if d.id == door_id:
                return d
        raise KeyError(f"no door with id {door_id}")


@dataclass(frozen=True)
class WorldModelParams:
    margin: float = UNCERTAINTY_MARGIN  # m, same-feature margin (the team's 0.05 m)


@dataclass(frozen=True)
class DoorSighting:
    """A detected door (exit) in the robot frame: its two end points, m, and their spread, m."""

    p1: Point
    p2: Point
    spread: float = 0.0


@dataclass(frozen=True)
class CornerSighting:
    """A detected corner in the robot frame, m, with its spread, m."""

    xy: Point
    spread: float = 0.0


# --- geometry ---------------------------------------------------------------------------


def to_global(pose: Pose2D, xy: FloatArray | Sequence[float]) -> FloatArray:
    """Robot-frame points ``(..., 2)`` to global coordinates with ``pose``."""
    p = np.asarray(xy, dtype=float)
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    rot = np.array([[c, -s], [s, c]])
    return np.asarray(p @ rot.T + np.array([pose.x, pose.y]))


def _cross(a: FloatArray, b: FloatArray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _segments_cross(p: FloatArray, q: FloatArray, a: FloatArray, b: FloatArray) -> bool:
    """Whether segment p-q properly crosses segment a-b (touching end points do not count)."""
    r, s = q - p, b - a
    den = _cross(r, s)
    if abs(den) < 1e-12:
        return False
    t = _cross(a - p, s) / den
    u = _cross(a - p, r) / den
    return 0.0 < t < 1.0 and 0.0 <= u <= 1.0


def door_distance(p1: Point | FloatArray, p2: Point | FloatArray, door: Door) -> float:
    """The larger end-point distance between span p1-p2 and ``door``, in the better order, m."""
    a1, a2 = np.asarray(p1, float), np.asarray(p2, float)
    b1, b2 = np.asarray(door.p1, float), np.asarray(door.p2, float)
    same = max(np.hypot(*(a1 - b1)), np.hypot(*(a2 - b2)))
    swapped = max(np.hypot(*(a1 - b2)), np.hypot(*(a2 - b1)))
    return float(min(same, swapped))


def approach_point(door: Door, room_id: int, distance: float) -> FloatArray:
    """A point ``distance`` m in front of the door's centre, on the side of ``room_id``."""
    n = np.asarray(door.normal, dtype=float)
    sign = 1.0 if room_id == door.rooms[0] else -1.0
    if room_id not in door.rooms:
        raise KeyError(f"door {door.id} does not open into room {room_id}")
    return np.asarray(door.center + sign * distance * n)


# --- building the model -----------------------------------------------------------------


def new_world_model(start: Pose2D | None = None, hallway_name: str = "hallway") -> WorldModel:
    """A model holding only the hallway (unexplored), PICO at ``start`` in it."""
    hall = Room(id=HALLWAY_ID, name=hallway_name, kind="hallway", depth=0)
    return WorldModel(rooms=(hall,), pose=start or Pose2D(), current_room=HALLWAY_ID)


def _replace_room(model: WorldModel, room: Room) -> WorldModel:
    rooms = tuple(room if r.id == room.id else r for r in model.rooms)
    return model.model_copy(update={"rooms": rooms})


def _replace_door(model: WorldModel, door: Door) -> WorldModel:
    doors = tuple(door if d.id == door.id else d for d in model.doors)
    return model.model_copy(update={"doors": doors})


def _room_name(index: int) -> str:
    """A, B, ..., Z, AA, AB, ...: rooms are named in the order PICO enters them."""
    name = ""
    i = index
    while True:
        name = chr(ord("A") + i % 26) + name
        i = i // 26 - 1
        if i < 0:
            return name


def _sight_room(model: WorldModel, target: FloatArray) -> int | None:
    """The room a feature at ``target`` belongs to, judged by the line of sight from PICO.

    The room PICO is in, unless the sight line crosses one of that room's doors: then the
    room behind it (None when that room is not known yet).
    """
    here = model.pose.xy
    room = model.room(model.current_room)
    for door_id in room.doors:
        d = model.door(door_id)
        if _segments_cross(here, target, np.asarray(d.p1, float), np.asarray(d.p2, float)):
            return d.other_side(room.id)
    return room.id


def match_door(
    model: WorldModel,
    p1: Point | FloatArray,
    p2: Point | FloatArray,
    spread: float = 0.0,
    params: WorldModelParams = WorldModelParams(),
) -> Door | None:
    """The known door whose end points both lie within ``margin + spread`` of p1-p2 (global)."""
    best: Door | None = None
    best_d = math.inf
    for d in model.doors:
        dist = door_distance(p1, p2, d)
        if dist <= params.margin + spread and dist < best_d:
            best, best_d = d, dist
    return best


def add_door_sightings(
    model: WorldModel,
    sightings: Iterable[DoorSighting],
    params: WorldModelParams = WorldModelParams(),
) -> WorldModel:
    """Place door sightings (robot frame) with the model's pose: refine known doors, add new."""
    for s in sightings:
        g = to_global(model.pose, np.array([s.p1, s.p2]))
        a, b = g[0], g[1]
        known = match_door(model, a, b, s.spread, params)
        if known is not None:
            model = _replace_door(model, _refine_door(known, a, b, s.spread))
            continue
        room_id = _sight_room(model, (a + b) / 2.0)
        if room_id is None:
            continue  # seen through a door into a room not known yet
        model = _add_door(model, room_id, a, b, s.spread)
    return model


def _refine_door(d: Door, a: FloatArray, b: FloatArray, spread: float) -> Door:
    b1, b2 = np.asarray(d.p1, float), np.asarray(d.p2, float)
    if max(np.hypot(*(a - b1)), np.hypot(*(b - b2))) > max(
        np.hypot(*(a - b2)), np.hypot(*(b - b1))
    ):
        a, b = b, a
    n = d.seen
    q1 = (b1 * n + a) / (n + 1)
    q2 = (b2 * n + b) / (n + 1)
    return d.model_copy(
        update={
            "p1": (float(q1[0]), float(q1[1])),
            "p2": (float(q2[0]), float(q2[1])),
            "spread": (d.spread * n + spread) / (n + 1),
            "seen": n + 1,
        }
    )


def _add_door(
    model: WorldModel, room_id: int, a: FloatArray, b: FloatArray, spread: float
) -> WorldModel:
    new_id = max((d.id for d in model.doors), default=-1) + 1
    t = b - a
    n = np.array([-t[1], t[0]]) / max(float(np.hypot(*t)), 1e-12)
    # Point the normal into the room it was seen from: that is where PICO stands, or, for a
    # door seen through another door, the side of the sight line's origin.
    if float(n @ (model.pose.xy - (a + b) / 2.0)) < 0.0:
        n = -n
    door = Door(
        id=new_id,
        p1=(float(a[0]), float(a[1])),
        p2=(float(b[0]), float(b[1])),
        spread=spread,
        rooms=(room_id,),
        normal=(float(n[0]), float(n[1])),
    )
    room = model.room(room_id)
    model = model.model_copy(update={"doors": (*model.doors, door)})
    return _replace_room(model, room.model_copy(update={"doors": (*room.doors, new_id)}))


def add_corner_sightings(
    model: WorldModel,
    sightings: Iterable[CornerSighting],
    params: WorldModelParams = WorldModelParams(),
) -> WorldModel:
    """Place corner sightings (robot frame): jambs of known doors are dropped, known corners
    of the room refined, the rest added to the room they are seen in."""
    for s in sightings:
        p = to_global(model.pose, np.asarray(s.xy, float))
        tol = params.margin + s.spread
        doors = np.array([d.segment for d in model.doors]).reshape(-1, 4)
        if bool((segment_distances(p, doors) <= tol).any()):
            continue  # a door jamb, not a corner of the room
        room_id = _sight_room(model, p)
        if room_id is None:
            continue
        room = model.room(room_id)
        corners = list(room.corners)
        dists = [math.hypot(c.x - p[0], c.y - p[1]) for c in corners]
        k = int(np.argmin(dists)) if dists else -1
        if k >= 0 and dists[k] <= tol:
            c = corners[k]
            n = c.seen
            corners[k] = Corner(
                x=(c.x * n + float(p[0])) / (n + 1),
                y=(c.y * n + float(p[1])) / (n + 1),
                spread=(c.spread * n + s.spread) / (n + 1),
                seen=n + 1,
            )
        else:
            corners.append(Corner(x=float(p[0]), y=float(p[1]), spread=s.spread))
        model = _replace_room(model, room.model_copy(update={"corners": tuple(corners)}))
    return model


def observe(
    model: WorldModel,
    doors: Iterable[DoorSighting] = (),
    corners: Iterable[CornerSighting] = (),
    params: WorldModelParams = WorldModelParams(),
) -> WorldModel:
    """Doors first (so a new door's jambs are not taken for corners), then corners."""
    return add_corner_sightings(add_door_sightings(model, doors, params), corners, params)


def move_to(model: WorldModel, pose: Pose2D) -> WorldModel:
    """Set PICO's global pose; crossing a door's span changes the room PICO is in.

    The first passage through a door creates the room behind it: parent = the room PICO came
    from, depth = parent's depth + 1, entrance = that door.
    """
    old, new = model.pose.xy, pose.xy
    model = model.model_copy(update={"pose": pose})
    if _allclose(old, new):
        return model
    here = model.room(model.current_room)
    for door_id in here.doors:
        d = model.door(door_id)
        if not _segments_cross(old, new, np.asarray(d.p1, float), np.asarray(d.p2, float)):
            continue
        beyond = d.other_side(here.id)
        if beyond is None:
            model, beyond = _new_room_behind(model, d, here)
        return model.model_copy(update={"current_room": beyond})
    return model


def _allclose(a: FloatArray, b: FloatArray) -> bool:
    """``np.allclose(a, b)`` (rtol 1e-5, atol 1e-8) of two short vectors, element by element
    in floats: numpy's formula (``|a - b| <= atol + rtol |b|`` where ``b`` is finite, or
    ``a == b``) without the tens of microseconds of its wrappers, per tick."""
    return all(
        (abs(x - y) <= 1e-8 + 1e-5 * abs(y) and math.isfinite(y)) or x == y
        for x, y in zip(a.tolist(), b.tolist(), strict=True)
    )


def _new_room_behind(model: WorldModel, door: Door, parent: Room) -> tuple[WorldModel, int]:
    new_id = max(r.id for r in model.rooms) + 1
    n_rooms = sum(1 for r in model.rooms if r.kind == "room")
    room = Room(
        id=new_id,
        name=_room_name(n_rooms),
        kind="room",
        parent=parent.id,
        entrance=door.id,
        depth=parent.depth + 1,
        doors=(door.id,),
    )
    model = model.model_copy(update={"rooms": (*model.rooms, room)})
    model = _replace_door(model, door.model_copy(update={"rooms": (*door.rooms, new_id)}))
    return model, new_id


WALL_DECIMALS = 4  # saved wall coordinates are rounded to 0.1 mm: far below the laser's noise


def with_walls(model: WorldModel, walls: FloatArray | None) -> WorldModel:
    """``model`` carrying the mapped ``walls`` ``(N, 4)`` (m), rounded to 0.1 mm."""
    w = np.zeros((0, 4)) if walls is None else np.asarray(walls, dtype=float).reshape(-1, 4)
    w = np.round(w, WALL_DECIMALS)
    rows = tuple((float(a), float(b), float(c), float(d)) for a, b, c, d in w)
    return model.model_copy(update={"walls": rows})


def mark_explored(model: WorldModel, room_id: int, explored: bool = True) -> WorldModel:
    return _replace_room(model, model.room(room_id).model_copy(update={"explored": explored}))


# --- queries ----------------------------------------------------------------------------


def current_room(model: WorldModel) -> Room:
    """The room PICO is in."""
    return model.room(model.current_room)


def door_graph(model: WorldModel) -> dict[int, dict[int, int]]:
    """The room tree as adjacency: room id -> {neighbouring room id: door id}.

    Only passed doors (both sides known) are edges; the hallway is the root.
    """
    graph: dict[int, dict[int, int]] = {r.id: {} for r in model.rooms}
    for d in model.doors:
        if len(d.rooms) == 2:
            a, b = d.rooms
            graph[a][b] = d.id
            graph[b][a] = d.id
    return graph


def _tree_paths(model: WorldModel, start: int) -> dict[int, list[int]]:
    """Door-id paths from room ``start`` to every reachable room (breadth first on the tree)."""
    paths: dict[int, list[int]] = {start: []}
    queue = deque([start])
    while queue:
        r = queue.popleft()
        for door_id in model.room(r).doors:
            nxt = model.door(door_id).other_side(r)
            if nxt is not None and nxt not in paths:
                paths[nxt] = [*paths[r], door_id]
                queue.append(nxt)
    return paths


def route(model: WorldModel, from_room: int, to_room: int) -> list[Door]:
    """The doors to pass, in order, from one room to another; [] for the same room.

    Raises ``KeyError`` for an unknown room and ``ValueError`` when no passage is known.
    """
    model.room(from_room)
    model.room(to_room)
    paths = _tree_paths(model, from_room)
    if to_room not in paths:
        raise ValueError(f"no known route from room {from_room} to room {to_room}")
    return [model.door(i) for i in paths[to_room]]


def is_door_unexplored(model: WorldModel, door: Door) -> bool:
    """Whether the far side of ``door`` (seen from the room PICO is in) is unknown or unexplored."""
    paths = _tree_paths(model, model.current_room)
    far = _far_side(door, paths)
    return far is None or not model.room(far).explored


def _far_side(door: Door, paths: dict[int, list[int]]) -> int | None:
    if len(door.rooms) < 2:
        return None
    a, b = door.rooms
    da, db = len(paths.get(a, [])), len(paths.get(b, []))
    return b if da <= db else a


def _near_side(door: Door, paths: dict[int, list[int]]) -> int:
    if len(door.rooms) < 2:
        return door.rooms[0]
    a, b = door.rooms
    return a if len(paths.get(a, [])) <= len(paths.get(b, [])) else b


def travel_distance(model: WorldModel, door: Door) -> float:
    """Distance PICO travels to the door's centre through the doors on the way, m."""
    paths = _tree_paths(model, model.current_room)
    near = _near_side(door, paths)
    if near not in paths:
        return math.inf
    pts = [model.pose.xy] + [model.door(i).center for i in paths[near]] + [door.center]
    return float(sum(math.dist(p, q) for p, q in zip(pts[:-1], pts[1:], strict=True)))


def nearest_unexplored_door(model: WorldModel) -> Door | None:
    """The door with an unknown or unexplored room behind it that is nearest to travel to.

    Nearest by the distance driven through the doors on the way, so the doors of the room
    PICO is in come first: exploring by this query is depth first.
    """
    paths = _tree_paths(model, model.current_room)
    best: tuple[float, int] | None = None
    for d in model.doors:
        far = _far_side(d, paths)
        if far is not None and model.room(far).explored:
            continue
        if _near_side(d, paths) not in paths:
            continue
        key = (travel_distance(model, d), d.id)
        if best is None or key < best:
            best = key
    return None if best is None else model.door(best[1])


def deepest_rooms(model: WorldModel) -> list[Room]:
    """The rooms with the most doors from the start (the hallway), all of them when tied."""
    top = max(r.depth for r in model.rooms)
    return [r for r in model.rooms if r.depth == top]


def all_explored(model: WorldModel) -> bool:
    """Every known room explored and no door left whose far side is unknown."""
    return all(r.explored for r in model.rooms) and all(len(d.rooms) == 2 for d in model.doors)
