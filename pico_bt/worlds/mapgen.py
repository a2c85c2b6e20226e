"""Random maps that follow the EMC 2018 challenge rules (``specs/mission.md``).

``generate_map(mission, seed)`` draws a hospital or an escape room from a seeded
``numpy.random.Generator`` and returns the map document of ``specs/map-format.md`` as plain
data (the same seed gives the same document); ``write_map`` writes it atomically;
``check_generated`` re-derives the challenge rules from a document's geometry alone (walls,
annotations, start, object), so tests check the maps, not the generator's bookkeeping.
``generate_map`` runs ``check_generated`` and ``pico_bt.worlds.maps.load_map`` on every map before
it returns it: a map that breaks a rule is a generator bug and raises ``MapGenerationError``.

Hospital. A straight hallway along +x from the parking wall (x = 0) to an end wall, with
rooms on both sides: first a row of rooms on each side whose doors open into the hallway,
then rooms attached to a wall of an existing room (behind it or beside it) whose only door
opens into that room, so the door graph is a tree rooted at the hallway, with nesting.
Rooms are axis-aligned rectangles on a 50 mm grid in integer millimetres, so a wall two
spaces share is exactly one line, and all walls are built by merging the collinear edges of
the hallway and the rooms and cutting the door openings out of them: no double walls.

Escape room. A rectangle (optionally with its corners perturbed so each wall is up to about
2 degrees off), one exit corridor perpendicular to a random wall, open at its far end, and a
finish line more than 3 m into it.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml

from pico_bt.core.io import ROBOT_RADIUS, FloatArray
from pico_bt.worlds.maps import point_in_polygon

MISSIONS = ("hospital", "escape_room")

BoolArray = npt.NDArray[np.bool_]

# --- the challenge rules (specs/mission.md); check_generated enforces these -------------------
HALLWAY_WIDTH_RULE_M = (1.2, 1.5)
ROOM_COUNT_RULE = (3, 6)
OPENING_WIDTH_RULE_M = (0.5, 1.5)  # hospital doors and the escape-room exit
START_TO_PARKING_WALL_MAX_M = 1.0
START_YAW_MAX_RAD = math.radians(10.0)  # "possibly not aligned": turned up to 10 degrees
ESCAPE_SIDE_RULE_M = (3.0, 6.0)
FINISH_DEPTH_MIN_M = 3.0  # the finish line is more than this far into the corridor
CORRIDOR_BEYOND_FINISH_M = (0.5, 1.0)  # corridor length past the finish line
CROOKED_MAX_RAD = math.radians(2.0)  # how far an escape-room wall may be off true

# --- what the generator adds so a map is fair to a 0.4 m robot and its laser ----------------
MIN_ROOM_SIDE_M = 2.5  # room for the robot to turn and scan inside
JAMB_WALL_M = 0.3  # wall kept beside each jamb (door away from corners) so jambs are detectable
DOUBLE_WALL_GAP_M = 0.3  # parallel walls closer than this look like one wall to the laser
OBJECT_CLEARANCE_M = 0.5  # free space around the object, to every wall
DOOR_FRONT_DEPTH_M = 1.0  # the strip this deep in front of a door stays free of the object
DOOR_FRONT_SIDE_M = ROBOT_RADIUS  # ... and this much wider than the door on each side
OBJECT_BOX_M = 0.3  # side of a box object
OBJECT_RADIUS_M = 0.15  # radius of a round object
START_WALL_CLEARANCE_M = 0.45  # start pose to the hallway's side walls (robot radius + margin)
START_CLEARANCE_M = ROBOT_RADIUS + 0.15  # hospital start to every wall: the team's safety distance
ESCAPE_START_CLEARANCE_M = 0.5  # escape room: start this far from every wall

# Hospital drawing ranges, integer millimetres on a 50 mm grid.
STEP_MM = 50
HALLWAY_WIDTH_MM = (1200, 1500)
DOOR_WIDTH_MM = (600, 1300)  # the rules allow 0.5-1.5 m; 0.6 m leaves 0.1 m beside a 0.4 m robot
ROOM_WIDTH_MM = (2500, 4500)  # along the wall the room is entered through
ROOM_DEPTH_MM = (2500, 4000)
FIRST_ROOM_OFFSET_MM = (0, 1500)  # first room's distance from the parking wall's line
ROW_GAP_SHARE = 0.3  # share of neighbouring hallway rooms with a gap between them ...
ROW_GAP_MM = (600, 1500)  # ... this wide (never under 0.6 m: no double walls)
HALLWAY_TAIL_SHARE = 0.5  # share of hallways that run on past their last room ...
HALLWAY_TAIL_MM = (600, 1500)  # ... by this much
MAX_NESTING = 3  # a room is at most this many doors from the hallway
ATTACH_ATTEMPTS = 200  # tries to place one nested room before giving up (a bug if it happens)
JAMB_MM = 300
DOUBLE_WALL_MM = 300
MIN_SHARED_WALL_MM = DOOR_WIDTH_MM[0] + 2 * JAMB_MM  # a door with its jambs must fit
FAR_MM = 10**9  # "unbounded" extent of the hallway walls while the rooms are placed

# Escape-room drawing ranges, metres.
ESCAPE_SIDE_DRAWN_M = (3.3, 5.7)  # inside the rule with room for the crooked corners
EXIT_WIDTH_DRAWN_M = (0.6, 1.5)  # the rules allow 0.5 m; see DOOR_WIDTH_MM
CROOKED_SHARE = 0.4  # share of escape rooms with slightly crooked walls
CROOKED_CORNER_SHIFT = 0.0165  # corner shift per metre of the shortest side: atan(2 * s) < 2 deg
CROOKED_CORRIDOR_RAD = math.radians(1.0)  # corridor walls off the wall's normal, at most
FINISH_DEPTH_DRAWN_M = (3.1, 4.0)
BEYOND_FINISH_DRAWN_M = (0.55, 0.95)
START_ATTEMPTS = 1000

# check_generated tolerances
ON_WALL_TOL_M = 1e-3  # a point this close to a wall is on it (coordinates are rounded)
SAMPLE_STEP_M = 0.05  # spacing of the points that test wall coverage
ANGLE_TOL_RAD = math.radians(0.5)  # on top of the rule, for rounding
PARALLEL_TOL_RAD = math.radians(5.0)  # walls this close in angle are parallel (double walls)


class MapGenerationError(RuntimeError):
    """A generated map broke a rule: a bug in the generator, not bad input."""


# --- public API -------------------------------------------------------------------------------


def generate_map(mission: str, seed: int) -> dict[str, Any]:
    """The map document (``specs/map-format.md``) for ``mission`` drawn from ``seed``.

    Raises ``ValueError`` for an unknown mission or a negative seed, and
    ``MapGenerationError`` if the map fails ``check_generated`` or the map file model (a
    bug). ``write_map`` then loads the written file with ``load_map`` before it is renamed
    into place.
    """
    if mission not in MISSIONS:
        raise ValueError(f"unknown mission '{mission}'; valid: {', '.join(MISSIONS)}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, not {seed!r}")
    rng = np.random.default_rng(seed)
    doc = _hospital(rng, seed) if mission == "hospital" else _escape_room(rng, seed)
    problems = check_generated(doc)
    if problems:
        raise MapGenerationError(f"{mission} seed {seed}: " + "; ".join(problems))
    _check_model(doc, f"{mission} seed {seed}")
    return doc


def write_map(doc: dict[str, Any], path: str | Path) -> Path:
    """Write ``doc`` as YAML to ``path`` atomically and validated; returns the path.

    The text goes to a temporary file beside ``path``, is fsynced, loaded back with
    ``pico_bt.worlds.maps.load_map``, and only then renamed over ``path`` (an existing file is
    replaced). On any error the old file (or no file) is left, never a half-written or
    invalid one. Raises ``OSError`` when the place cannot be written and ``InputError``
    (naming ``path``) when the loader refuses the map.
    """
    from pico_bt.core.problems import InputError
    from pico_bt.worlds.maps import load_map

    target = Path(path)
    text = map_yaml(doc)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        try:
            load_map(tmp)
        except InputError as exc:
            raise InputError(replace(p, file=str(target)) for p in exc.problems) from None
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    _fsync_dir(target.parent)
    return target


def map_yaml(doc: dict[str, Any]) -> str:
    """The YAML text of a map document: points and polylines in flow style, one per line."""
    header = f"# Generated by pico-bt map generate ({doc.get('name', '')}); edit freely.\n"
    body = yaml.dump(_flowed(doc), Dumper=_MapDumper, sort_keys=False, width=100)
    return header + body


def summarize(doc: dict[str, Any]) -> str:
    """One line about a generated map: rooms, doors and depth, or the exit."""
    ann = doc.get("annotations", {})
    if doc["mission"] == "hospital":
        rooms = ann.get("rooms", [])
        depths = _door_depths(doc)
        doors = {_door_key(d) for r in rooms for d in r["doors"]}
        nested = [r["name"] for r in rooms if depths.get(r["name"], 0) >= 2]
        deepest = max(depths.values(), default=0)
        return (
            f"hospital, {len(rooms)} rooms ({len(rooms) - len(nested)} with a hallway door, "
            f"{len(nested)} nested: {', '.join(nested) or 'none'}), {len(doors)} doors, "
            f"deepest {deepest} doors from the start, object in room {ann.get('object_room')}"
        )
    room = ann["rooms"][0]
    (a, b) = room["doors"][0]
    sides = _side_lengths(np.asarray(room["polygon"], dtype=float))
    return (
        f"escape room {sides[0]:.2f} x {sides[1]:.2f} m, exit "
        f"{math.dist(a, b):.2f} m wide, finish line {_finish_depth(doc):.2f} m into the corridor"
    )


# --- hospital ---------------------------------------------------------------------------------

Edge = tuple[str, int, int, int]  # ("h", y, x_lo, x_hi) or ("v", x, y_lo, y_hi), mm


@dataclass
class _Room:
    """A rectangular room, mm."""

    x0: int
    y0: int
    x1: int
    y1: int
    entrance: str  # the room's wall holding its entrance: N, S, E or W
    door: Edge  # the entrance opening
    parent: int | None  # the room the entrance opens into; None: the hallway
    depth: int  # doors from the hallway (the start)

    def edges(self) -> list[Edge]:
        return [self.edge(s) for s in "NSEW"]

    def edge(self, side: str) -> Edge:
        return {
            "S": ("h", self.y0, self.x0, self.x1),
            "N": ("h", self.y1, self.x0, self.x1),
            "W": ("v", self.x0, self.y0, self.y1),
            "E": ("v", self.x1, self.y0, self.y1),
        }[side]

    def overlaps(self, other: _Room) -> bool:
        return min(self.x1, other.x1) > max(self.x0, other.x0) and min(self.y1, other.y1) > max(
            self.y0, other.y0
        )


def _draw_mm(rng: np.random.Generator, lo: int, hi: int) -> int:
    """A multiple of STEP_MM above ``lo``, uniform in [lo, hi]."""
    return lo + STEP_MM * int(rng.integers(0, (hi - lo) // STEP_MM + 1))


def _door_in(rng: np.random.Generator, lo: int, hi: int) -> tuple[int, int]:
    """A door in the wall interval [lo, hi], mm, with JAMB_MM of wall beside each jamb."""
    width = _draw_mm(rng, DOOR_WIDTH_MM[0], min(DOOR_WIDTH_MM[1], hi - lo - 2 * JAMB_MM))
    at = _draw_mm(rng, lo + JAMB_MM, hi - JAMB_MM - width)
    return at, at + width


def _hallway_rooms(rng: np.random.Generator, n_north: int, n_south: int, hw: int) -> list[_Room]:
    """A row of rooms on each side of the hallway, each with a door into it."""
    rooms: list[_Room] = []
    for sign, count in ((1, n_north), (-1, n_south)):
        x = _draw_mm(rng, *FIRST_ROOM_OFFSET_MM)
        for i in range(count):
            if i > 0 and rng.random() < ROW_GAP_SHARE:
                x += _draw_mm(rng, *ROW_GAP_MM)
            width = _draw_mm(rng, *ROOM_WIDTH_MM)
            depth = _draw_mm(rng, *ROOM_DEPTH_MM)
            d0, d1 = _door_in(rng, x, x + width)
            if sign > 0:
                room = _Room(x, hw, x + width, hw + depth, "S", ("h", hw, d0, d1), None, 1)
            else:
                room = _Room(x, -hw - depth, x + width, -hw, "N", ("h", -hw, d0, d1), None, 1)
            rooms.append(room)
            x += width
    return rooms


_OPPOSITE = {"N": "S", "S": "N", "E": "W", "W": "E"}


def _attach(rng: np.random.Generator, rooms: list[_Room], parent: int, side: str) -> _Room | None:
    """A room against wall ``side`` of ``rooms[parent]`` with a door into it, or None."""
    p = rooms[parent]
    along = _draw_mm(rng, *ROOM_WIDTH_MM)
    depth = _draw_mm(rng, *ROOM_DEPTH_MM)
    a0, a1 = (p.x0, p.x1) if side in "NS" else (p.y0, p.y1)
    mode = int(rng.integers(3))  # flush with the low end, the high end, or anywhere
    if mode == 0:
        c0 = a0
    elif mode == 1:
        c0 = a1 - along
    else:
        lo, hi = a0 - along + MIN_SHARED_WALL_MM, a1 - MIN_SHARED_WALL_MM
        if hi < lo:
            return None
        c0 = _draw_mm(rng, lo, hi)
    c1 = c0 + along
    s0, s1 = max(a0, c0), min(a1, c1)
    if s1 - s0 < MIN_SHARED_WALL_MM:
        return None
    d0, d1 = _door_in(rng, s0, s1)
    entrance = _OPPOSITE[side]
    depth_from_start = p.depth + 1
    if side == "N":
        return _Room(
            c0, p.y1, c1, p.y1 + depth, entrance, ("h", p.y1, d0, d1), parent, depth_from_start
        )
    if side == "S":
        return _Room(
            c0, p.y0 - depth, c1, p.y0, entrance, ("h", p.y0, d0, d1), parent, depth_from_start
        )
    if side == "E":
        return _Room(
            p.x1, c0, p.x1 + depth, c1, entrance, ("v", p.x1, d0, d1), parent, depth_from_start
        )
    return _Room(
        p.x0 - depth, c0, p.x0, c1, entrance, ("v", p.x0, d0, d1), parent, depth_from_start
    )


def _too_close(a: Edge, b: Edge) -> bool:
    """Parallel edges that overlap side by side closer than DOUBLE_WALL_MM (but not on one line)."""
    if a[0] != b[0]:
        return False
    overlap = min(a[3], b[3]) - max(a[2], b[2])
    return overlap > 0 and 0 < abs(a[1] - b[1]) < DOUBLE_WALL_MM


def _fits(room: _Room, rooms: list[_Room], hw: int) -> bool:
    """Whether ``room`` can join ``rooms`` beside a hallway of half-width ``hw``."""
    if room.x0 < 0:  # nothing behind the parking wall's line
        return False
    if not (room.y0 >= hw or room.y1 <= -hw):  # clear of the hallway
        return False
    if any(room.overlaps(r) for r in rooms):
        return False
    lines: list[Edge] = [("h", hw, 0, FAR_MM), ("h", -hw, 0, FAR_MM), ("v", 0, -hw, hw)]
    lines += [e for r in rooms for e in r.edges()]
    return not any(_too_close(e, f) for e in room.edges() for f in lines)


def _nest_rooms(rng: np.random.Generator, rooms: list[_Room], n_nested: int, hw: int) -> None:
    """Add ``n_nested`` rooms, each reached only through an existing room."""
    for k in range(n_nested):
        for _ in range(ATTACH_ATTEMPTS):
            open_rooms = [i for i, r in enumerate(rooms) if r.depth < MAX_NESTING]
            parent = open_rooms[int(rng.integers(len(open_rooms)))]
            sides = [s for s in "NSEW" if s != rooms[parent].entrance]
            child = _attach(rng, rooms, parent, sides[int(rng.integers(len(sides)))])
            if child is not None and _fits(child, rooms, hw):
                rooms.append(child)
                break
        else:
            raise MapGenerationError(f"could not place nested room {k + 1} of {n_nested}")


def _union(intervals: list[tuple[int, int]]) -> list[tuple[int, int]]:
    out: list[tuple[int, int]] = []
    for lo, hi in sorted(intervals):
        if out and lo <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], hi))
        else:
            out.append((lo, hi))
    return out


def _subtract(intervals: list[tuple[int, int]], cut: tuple[int, int]) -> list[tuple[int, int]]:
    out = []
    for lo, hi in intervals:
        if cut[1] <= lo or cut[0] >= hi:
            out.append((lo, hi))
            continue
        if lo < cut[0]:
            out.append((lo, cut[0]))
        if cut[1] < hi:
            out.append((cut[1], hi))
    return out


def _wall_edges(edges: list[Edge], doors: list[Edge]) -> list[Edge]:
    """Edges merged per line, with the door openings cut out: each wall once."""
    lines: dict[tuple[str, int], list[tuple[int, int]]] = defaultdict(list)
    for o, c, lo, hi in edges:
        lines[(o, c)].append((lo, hi))
    cuts: dict[tuple[str, int], list[tuple[int, int]]] = defaultdict(list)
    for o, c, lo, hi in doors:
        cuts[(o, c)].append((lo, hi))
    out: list[Edge] = []
    for key in sorted(lines):
        merged = _union(lines[key])
        for cut in cuts[key]:
            merged = _subtract(merged, cut)
        out.extend((key[0], key[1], lo, hi) for lo, hi in merged if hi > lo)
    return out


def _m(v: int) -> float:
    return v / 1000.0


def _r(v: float, digits: int) -> float:
    """``v`` rounded, without a negative zero (it would print as -0.0)."""
    return round(float(v), digits) + 0.0


def _edge_points(e: Edge) -> list[list[float]]:
    o, c, lo, hi = e
    if o == "h":
        return [[_m(lo), _m(c)], [_m(hi), _m(c)]]
    return [[_m(c), _m(lo)], [_m(c), _m(hi)]]


def _name_rooms(rooms: list[_Room]) -> list[int]:
    """Room indices in naming order: depth-first from the hallway, doors in order along x, y."""
    children: dict[int | None, list[int]] = defaultdict(list)
    for i, r in enumerate(rooms):
        children[r.parent].append(i)

    def door_key(i: int) -> tuple[float, float]:
        _, c, lo, hi = rooms[i].door
        mid = (lo + hi) / 2
        return (mid, -c) if rooms[i].door[0] == "h" else (c, -mid)

    order: list[int] = []
    stack = sorted(children[None], key=door_key, reverse=True)
    while stack:
        i = stack.pop()
        order.append(i)
        stack.extend(sorted(children[i], key=door_key, reverse=True))
    return order


def _place_object(
    rng: np.random.Generator, room: _Room, polygon: list[list[float]], doors: list[Any]
) -> dict[str, Any]:
    """The object, ~0.3 m, inside ``room`` with clearance and not in front of a door."""
    round_object = bool(rng.random() < 0.5)
    reach = OBJECT_RADIUS_M if round_object else OBJECT_BOX_M / math.sqrt(2.0)  # any yaw
    margin = math.ceil((OBJECT_CLEARANCE_M + reach) * 1000 / STEP_MM) * STEP_MM
    xs = np.arange(room.x0 + margin, room.x1 - margin + 1, STEP_MM)
    ys = np.arange(room.y0 + margin, room.y1 - margin + 1, STEP_MM)
    grid = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2) / 1000.0
    free = np.ones(len(grid), dtype=bool)
    for d in doors:
        free &= ~_in_front_of_door(grid, reach, d, polygon)
    candidates = grid[free]
    if not len(candidates):
        raise MapGenerationError("no place for the object in its room")
    cx, cy = (_r(v, 3) for v in candidates[int(rng.integers(len(candidates)))])
    if round_object:
        return {
            "name": "object",
            "circle": {"center": [cx, cy], "radius": OBJECT_RADIUS_M},
            "appears": "after_parking",
        }
    yaw = float(rng.uniform(0.0, math.pi / 2))
    half = OBJECT_BOX_M / 2
    c, s = math.cos(yaw), math.sin(yaw)
    corners = [
        [_r(cx + c * dx - s * dy, 4), _r(cy + s * dx + c * dy, 4)]
        for dx, dy in ((-half, -half), (half, -half), (half, half), (-half, half))
    ]
    return {"name": "object", "polygon": corners, "appears": "after_parking"}


def _hospital(rng: np.random.Generator, seed: int) -> dict[str, Any]:
    n_rooms = int(rng.integers(ROOM_COUNT_RULE[0], ROOM_COUNT_RULE[1] + 1))
    n_hall = int(rng.integers(2, n_rooms))  # at least one room per side, at least one nested
    n_north = int(rng.integers(1, n_hall))
    width = _draw_mm(rng, *HALLWAY_WIDTH_MM)
    hw = width // 2
    rooms = _hallway_rooms(rng, n_north, n_hall - n_north, hw)
    _nest_rooms(rng, rooms, n_rooms - n_hall, hw)

    on_hallway = [r.x1 for r in rooms if r.y0 == hw or r.y1 == -hw]
    length = max(on_hallway)
    if rng.random() < HALLWAY_TAIL_SHARE:
        length += _draw_mm(rng, *HALLWAY_TAIL_MM)
    hallway: list[Edge] = [
        ("h", -hw, 0, length),
        ("h", hw, 0, length),
        ("v", 0, -hw, hw),
        ("v", length, -hw, hw),
    ]
    walls = _wall_edges(hallway + [e for r in rooms for e in r.edges()], [r.door for r in rooms])

    order = _name_rooms(rooms)
    names = {i: chr(ord("A") + k) for k, i in enumerate(order)}
    room_docs: list[dict[str, Any]] = []
    for i in order:
        r = rooms[i]
        doors = [r.door] + [c.door for j in order if (c := rooms[j]).parent == i]
        room_docs.append(
            {
                "name": names[i],
                "polygon": [
                    [_m(r.x0), _m(r.y0)],
                    [_m(r.x1), _m(r.y0)],
                    [_m(r.x1), _m(r.y1)],
                    [_m(r.x0), _m(r.y1)],
                ],
                "doors": [_edge_points(d) for d in doors],
            }
        )

    deepest = max(r.depth for r in rooms)
    tied = [i for i in order if rooms[i].depth == deepest]
    target = tied[int(rng.integers(len(tied)))]
    target_doc = room_docs[order.index(target)]
    obj = _place_object(rng, rooms[target], target_doc["polygon"], target_doc["doors"])

    start = {
        "x": _r(rng.uniform(0.4, START_TO_PARKING_WALL_MAX_M), 3),
        "y": _r(rng.uniform(-1.0, 1.0) * (_m(hw) - START_WALL_CLEARANCE_M), 3),
        "yaw": _r(rng.uniform(-START_YAW_MAX_RAD, START_YAW_MAX_RAD), 4),
    }

    nested = [
        f"{names[i]} only through {names[p]}" for i in order if (p := rooms[i].parent) is not None
    ]
    nested[0] = f"room {nested[0].replace(' only', ' is reached only', 1)}"
    if len(tied) > 1:
        tie = ", ".join(names[i] for i in tied)
        where = (
            f"rooms {tie} are tied deepest ({deepest} doors from the start); the object is in "
            f"{names[target]}"
        )
    else:
        where = f"the object is in {names[target]}, {deepest} doors from the start"
    description = (
        f"Generated hospital (seed {seed}): a {_m(length):.2f} m hallway {_m(width):.2f} m wide "
        f"with {n_rooms} rooms on both sides; {', '.join(nested)}; {where}, after parking."
    )
    return {
        "name": f"hospital-seed{seed}",
        "description": description,
        "mission": "hospital",
        "start": start,
        "walls": [_edge_points(e) for e in walls],
        "objects": [obj],
        "annotations": {
            "corridor": [
                [0.0, _m(-hw)],
                [_m(length), _m(-hw)],
                [_m(length), _m(hw)],
                [0.0, _m(hw)],
            ],
            "rooms": room_docs,
            "parking_wall": [[0.0, _m(-hw)], [0.0, _m(hw)]],
            "object_room": names[target],
        },
    }


# --- escape room ------------------------------------------------------------------------------


def _rot(v: FloatArray, a: float) -> FloatArray:
    c, s = math.cos(a), math.sin(a)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _pt(p: FloatArray) -> list[float]:
    return [_r(p[0], 4), _r(p[1], 4)]


def _compass(v: FloatArray) -> str:
    k = round(math.atan2(float(v[1]), float(v[0])) / (math.pi / 2)) % 4
    return ("east", "north", "west", "south")[k]


def _escape_room(rng: np.random.Generator, seed: int) -> dict[str, Any]:
    a = round(float(rng.uniform(*ESCAPE_SIDE_DRAWN_M)), 2)
    b = round(float(rng.uniform(*ESCAPE_SIDE_DRAWN_M)), 2)
    crooked = bool(rng.random() < CROOKED_SHARE)
    corners = np.array([[0.0, 0.0], [a, 0.0], [a, b], [0.0, b]])  # counter-clockwise
    if crooked:
        corners += rng.uniform(-1.0, 1.0, (4, 2)) * CROOKED_CORNER_SHIFT * min(a, b)
    corners = np.round(corners, 4)

    k = int(rng.integers(4))  # the exit is in the wall from corner k to corner k + 1
    p, q = corners[k], corners[(k + 1) % 4]
    ell = float(np.linalg.norm(q - p))
    u = (q - p) / ell
    out = np.array([u[1], -u[0]])  # outward normal of a counter-clockwise polygon's edge
    width = round(float(rng.uniform(*EXIT_WIDTH_DRAWN_M)), 2)
    t = float(rng.uniform(JAMB_WALL_M + 0.01, ell - JAMB_WALL_M - 0.01 - width))
    g1 = np.array(_pt(p + u * t))
    g2 = np.array(_pt(p + u * (t + width)))

    finish = round(float(rng.uniform(*FINISH_DEPTH_DRAWN_M)), 2)
    length = finish + float(rng.uniform(*BEYOND_FINISH_DRAWN_M))
    d1 = d2 = out
    if crooked:
        a1, a2 = rng.uniform(-CROOKED_CORRIDOR_RAD, CROOKED_CORRIDOR_RAD, 2)
        d1, d2 = _rot(out, float(a1)), _rot(out, float(a2))
        far_width = float(np.linalg.norm((g2 + length * d2) - (g1 + length * d1)))
        if not (EXIT_WIDTH_DRAWN_M[0] <= far_width <= OPENING_WIDTH_RULE_M[1]):
            d2 = d1
    f1, f2 = g1 + finish * d1, g2 + finish * d2
    e1, e2 = g1 + length * d1, g2 + length * d2

    room = [_pt(corners[(k + i) % 4]) for i in range(4)]  # starts at p, counter-clockwise
    walls = [
        [_pt(g2), room[1], room[2], room[3], room[0], _pt(g1)],
        [_pt(g1), _pt(e1)],
        [_pt(g2), _pt(e2)],
    ]
    segs = np.vstack([_polyline_segs(w) for w in walls])
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    for _ in range(START_ATTEMPTS):
        s = rng.uniform(lo + ESCAPE_START_CLEARANCE_M, hi - ESCAPE_START_CLEARANCE_M)
        s = np.round(s, 3) + 0.0
        if point_in_polygon(s, np.asarray(room)) and _dist_to_segs(s[None, :], segs).min() >= (
            ESCAPE_START_CLEARANCE_M + 0.01
        ):
            break
    else:
        raise MapGenerationError("no start pose in the escape room")
    yaw = _r(rng.uniform(-math.pi, math.pi), 4)

    look = "slightly crooked walls" if crooked else "straight walls"
    description = (
        f"Generated escape room (seed {seed}): a {a:.2f} x {b:.2f} m room with {look} and a "
        f"{width:.2f} m exit corridor in its {_compass(out)} wall; the finish line is "
        f"{finish:.2f} m into the corridor."
    )
    return {
        "name": f"escape-room-seed{seed}",
        "description": description,
        "mission": "escape_room",
        "start": {"x": float(s[0]), "y": float(s[1]), "yaw": yaw},
        "walls": walls,
        "annotations": {
            "corridor": [_pt(g1), _pt(e1), _pt(e2), _pt(g2)],
            "rooms": [{"name": "room", "polygon": room, "doors": [[_pt(g1), _pt(g2)]]}],
            "finish_line": [_pt(f1), _pt(f2)],
        },
    }


# --- checking the rules -----------------------------------------------------------------------


def check_generated(doc: dict[str, Any]) -> list[str]:
    """Every way ``doc`` breaks the challenge rules for its mission, as sentences; [] if none.

    Checked from the geometry: the walls, the annotations (rooms, doors, corridor, parking
    wall, finish line), the start pose and the object.
    """
    try:
        if doc.get("mission") == "hospital":
            return _check_hospital(doc)
        if doc.get("mission") == "escape_room":
            return _check_escape_room(doc)
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        return [f"malformed document: {type(exc).__name__}: {exc}"]
    return [f"unknown mission {doc.get('mission')!r}"]


def _polyline_segs(line: npt.ArrayLike) -> FloatArray:
    p = np.asarray(line, dtype=float)
    return np.hstack([p[:-1], p[1:]])


def _loop_segs(poly: npt.ArrayLike) -> FloatArray:
    p = np.asarray(poly, dtype=float)
    return np.hstack([p, np.roll(p, -1, axis=0)])


def _walls(doc: dict[str, Any]) -> FloatArray:
    return np.vstack([_polyline_segs(w) for w in doc["walls"]])


def _dist_to_segs(pts: FloatArray, segs: FloatArray) -> FloatArray:
    """Distances ``(K, N)`` from points ``(K, 2)`` to segments ``(N, 4)``."""
    a = segs[None, :, 0:2]
    d = segs[None, :, 2:4] - a
    len2 = np.maximum(np.einsum("knj,knj->kn", d, d), 1e-18)
    rel = pts[:, None, :] - a
    t = np.clip(np.einsum("knj,knj->kn", rel, d) / len2, 0.0, 1.0)
    return np.asarray(np.linalg.norm(rel - d * t[..., None], axis=2))


def _samples(a: npt.ArrayLike, b: npt.ArrayLike, *, trim: float = 0.0) -> FloatArray:
    """Points every SAMPLE_STEP_M along a..b, leaving ``trim`` metres free at both ends."""
    pa, pb = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    ell = float(np.linalg.norm(pb - pa))
    if ell <= 2 * trim:
        return np.zeros((0, 2))
    n = max(2, math.ceil((ell - 2 * trim) / SAMPLE_STEP_M) + 1)
    s = np.linspace(trim, ell - trim, n) / ell
    return np.asarray(pa + (pb - pa) * s[:, None])


def _on(pts: FloatArray, segs: FloatArray) -> BoolArray:
    """Which points lie on one of the segments."""
    if len(segs) == 0 or len(pts) == 0:
        return np.zeros(len(pts), dtype=bool)
    return np.asarray(_dist_to_segs(pts, segs).min(axis=1) <= ON_WALL_TOL_M)


def _double_walls(walls: FloatArray) -> list[str]:
    """Parallel walls side by side closer than DOUBLE_WALL_GAP_M, or overlapping on one line."""
    a, b = walls[:, 0:2], walls[:, 2:4]
    ell = np.linalg.norm(b - a, axis=1)
    u = (b - a) / ell[:, None]
    problems = []
    for i in range(len(walls)):
        cross = np.abs(u[i, 0] * u[:, 1] - u[i, 1] * u[:, 0])
        # the other walls' ends in wall i's frame: along its line and off it
        ta = (a - a[i]) @ u[i]
        tb = (b - a[i]) @ u[i]
        na = np.abs((a - a[i]) @ np.array([-u[i, 1], u[i, 0]]))
        nb = np.abs((b - a[i]) @ np.array([-u[i, 1], u[i, 0]]))
        overlap = np.minimum(np.maximum(ta, tb), ell[i]) - np.maximum(np.minimum(ta, tb), 0.0)
        gap = np.minimum(na, nb)
        bad = (cross < math.sin(PARALLEL_TOL_RAD)) & (overlap > SAMPLE_STEP_M)
        bad &= gap < DOUBLE_WALL_GAP_M - 1e-6
        bad[: i + 1] = False
        for j in np.flatnonzero(bad):
            kind = "overlap on one line" if gap[j] <= ON_WALL_TOL_M else f"are {gap[j]:.3f} m apart"
            problems.append(
                f"walls {np.round(walls[i], 3).tolist()} and {np.round(walls[j], 3).tolist()} "
                f"{kind} (a laser sees them as one; keep >= {DOUBLE_WALL_GAP_M} m or merge them)"
            )
    return problems


def _area(poly: FloatArray) -> float:
    if len(poly) < 3:
        return 0.0
    x, y = poly[:, 0], poly[:, 1]
    return float(abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))) / 2)


def _ccw(poly: FloatArray) -> FloatArray:
    x, y = poly[:, 0], poly[:, 1]
    signed = np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))
    return poly if signed > 0 else poly[::-1]


def _overlap_area(p: npt.ArrayLike, q: npt.ArrayLike) -> float:
    """Area shared by two convex polygons (Sutherland-Hodgman clipping), m^2."""
    subject = [tuple(v) for v in _ccw(np.asarray(p, dtype=float))]
    clip = _ccw(np.asarray(q, dtype=float))
    for i in range(len(clip)):
        c1, c2 = clip[i], clip[(i + 1) % len(clip)]
        ex, ey = c2 - c1

        def side(v: Sequence[float], c1: FloatArray = c1, ex: float = ex, ey: float = ey) -> float:
            return float(ex * (v[1] - c1[1]) - ey * (v[0] - c1[0]))

        out: list[tuple[float, ...]] = []
        for j in range(len(subject)):
            cur, nxt = subject[j], subject[(j + 1) % len(subject)]
            sc, sn = side(cur), side(nxt)
            if sc >= 0:
                out.append(cur)
            if (sc >= 0) != (sn >= 0):
                t = sc / (sc - sn)
                out.append((cur[0] + t * (nxt[0] - cur[0]), cur[1] + t * (nxt[1] - cur[1])))
        subject = out
        if not subject:
            return 0.0
    return _area(np.asarray(subject, dtype=float))


def _cross(a: FloatArray, b: FloatArray) -> float:
    """z of the cross product of two 2-vectors."""
    return float(a[0] * b[1] - a[1] * b[0])


def _side_lengths(poly: FloatArray) -> FloatArray:
    return np.asarray(np.linalg.norm(np.roll(poly, -1, axis=0) - poly, axis=1))


def _interior_angles(poly: FloatArray) -> FloatArray:
    prev = np.roll(poly, 1, axis=0) - poly
    nxt = np.roll(poly, -1, axis=0) - poly
    cos = np.einsum("ij,ij->i", prev, nxt) / (
        np.linalg.norm(prev, axis=1) * np.linalg.norm(nxt, axis=1)
    )
    return np.asarray(np.arccos(np.clip(cos, -1.0, 1.0)))


def _door_key(door: Sequence[Sequence[float]]) -> tuple[tuple[float, float], ...]:
    """A door's ends, rounded and ordered, so both rooms' copies of a door are one key."""
    a = (round(float(door[0][0]), 3), round(float(door[0][1]), 3))
    b = (round(float(door[1][0]), 3), round(float(door[1][1]), 3))
    return (a, b) if a <= b else (b, a)


def _on_boundary(pts: FloatArray, poly: npt.ArrayLike) -> bool:
    return bool(_on(pts, _loop_segs(poly)).all())


def _in_front_of_door(
    centres: npt.ArrayLike, reach: float, door: npt.ArrayLike, room: npt.ArrayLike
) -> BoolArray:
    """Which things of radius ``reach`` at ``centres`` ``(K, 2)`` are in front of ``door``.

    "In front" is the strip where the robot drives when it comes through: the door widened
    by DOOR_FRONT_SIDE_M on each side, reaching DOOR_FRONT_DEPTH_M into ``room``.
    """
    a, b = np.asarray(door, dtype=float)
    ell = float(np.linalg.norm(b - a))
    u = (b - a) / ell
    n = np.array([-u[1], u[0]])
    if float((np.mean(np.asarray(room, dtype=float), axis=0) - a) @ n) < 0:
        n = -n  # point into the room
    rel = np.asarray(centres, dtype=float).reshape(-1, 2) - a
    along, depth = rel @ u, rel @ n
    lateral = np.abs(along - ell / 2) < ell / 2 + DOOR_FRONT_SIDE_M + reach
    return np.asarray(lateral & (depth > -reach) & (depth < DOOR_FRONT_DEPTH_M + reach))


def _door_depths(doc: dict[str, Any]) -> dict[str, int]:
    """Doors from the hallway to each room (breadth-first over the rooms' shared doors)."""
    ann = doc["annotations"]
    rooms = ann["rooms"]
    corridor = ann["corridor"]
    owners: dict[tuple[tuple[float, float], ...], list[str]] = defaultdict(list)
    for r in rooms:
        for d in r["doors"]:
            owners[_door_key(d)].append(r["name"])
    depth: dict[str, int] = {}
    frontier = []
    for key, names in owners.items():
        ends = np.asarray(key, dtype=float)
        if _on_boundary(np.vstack([ends, ends.mean(axis=0)]), corridor):
            for n in names:
                if n not in depth:
                    depth[n] = 1
                    frontier.append(n)
    while frontier:
        nxt = []
        for name in frontier:
            for names in owners.values():
                if name in names:
                    for other in names:
                        if other not in depth:
                            depth[other] = depth[name] + 1
                            nxt.append(other)
        frontier = nxt
    return depth


def _check_openings(doors: Sequence[npt.ArrayLike], walls: FloatArray, what: str) -> list[str]:
    """Each door is a plain opening with JAMB_WALL_M of wall in line beside each jamb."""
    problems = []
    lo, hi = OPENING_WIDTH_RULE_M
    for door in doors:
        a, b = np.asarray(door, dtype=float)
        ell = float(np.linalg.norm(b - a))
        tag = f"{what} door {np.round(np.asarray(door), 3).tolist()}"
        if not lo - 1e-6 <= ell <= hi + 1e-6:
            problems.append(f"{tag} is {ell:.3f} m wide, outside {lo}-{hi} m")
            continue
        u = (b - a) / ell
        opening = _samples(a, b, trim=0.01)
        jambs = [_samples(e + s * u * 0.01, e + s * u * JAMB_WALL_M) for e, s in ((a, -1), (b, 1))]
        on = _on(np.vstack([opening, *jambs]), walls)
        if on[: len(opening)].any():
            problems.append(f"{tag} is blocked by a wall")
        for end, jamb_on in (
            (a, on[len(opening) : len(opening) + len(jambs[0])]),
            (b, on[-len(jambs[1]) :]),
        ):
            if not jamb_on.all():
                problems.append(
                    f"{tag} has less than {JAMB_WALL_M} m of wall beside its jamb at "
                    f"{np.round(end, 3).tolist()}"
                )
    return problems


def _check_enclosed(
    poly: npt.ArrayLike, doors: FloatArray, walls: FloatArray, what: str
) -> list[str]:
    """Every edge of ``poly`` is wall or door: nothing leaks."""
    pts = np.vstack([_samples(s[0:2], s[2:4]) for s in _loop_segs(poly)])
    covered = _on(pts, np.vstack([walls, doors.reshape(-1, 4)]))
    if covered.all():
        return []
    gap = pts[~covered][0]
    return [f"{what} is open at {np.round(gap, 3).tolist()} (no wall, no door)"]


def _object_problems(doc: dict[str, Any], room: dict[str, Any], walls: FloatArray) -> list[str]:
    problems = []
    objects = doc.get("objects", [])
    if len(objects) != 1:
        return [f"expected exactly one object, found {len(objects)}"]
    o = objects[0]
    if o.get("appears") != "after_parking":
        problems.append("the object must appear after parking")
    if "circle" in o:
        centre = np.asarray(o["circle"]["center"], dtype=float)
        r = float(o["circle"]["radius"])
        if not 0.1 <= r <= 0.2:
            problems.append(f"round object radius {r} m is not about {OBJECT_RADIUS_M} m")
        clearance = float(_dist_to_segs(centre[None, :], walls).min()) - r
        outline = centre[None, :] + r * np.array([[1, 0], [0, 1], [-1, 0], [0, -1]])
        reach = r
    else:
        poly = np.asarray(o["polygon"], dtype=float)
        centre = poly.mean(axis=0)
        reach = float(np.linalg.norm(poly - centre, axis=1).max())
        if not 0.1 <= reach <= 0.3:
            problems.append(f"object polygon reaches {reach:.3f} m from its centre, not ~0.3 m box")
        outline = np.vstack([_samples(s[0:2], s[2:4]) for s in _loop_segs(poly)])
        clearance = float(_dist_to_segs(outline, walls).min())
    if not all(point_in_polygon(p, room["polygon"]) for p in outline):
        problems.append(f"the object is not inside the object room {room['name']}")
    if clearance < OBJECT_CLEARANCE_M - 1e-6:
        problems.append(
            f"the object is {clearance:.3f} m from a wall, less than {OBJECT_CLEARANCE_M} m"
        )
    for d in room["doors"]:
        if _in_front_of_door(centre, reach, d, room["polygon"]).any():
            problems.append(f"the object is in front of door {np.round(np.asarray(d), 3).tolist()}")
    return problems


def _check_hospital(doc: dict[str, Any]) -> list[str]:
    problems: list[str] = []
    walls = _walls(doc)
    ann = doc["annotations"]
    corridor = np.asarray(ann["corridor"], dtype=float)
    rooms = ann["rooms"]
    problems += _double_walls(walls)

    # the hallway: a straight rectangle of the right width, closed except its doors
    sides = _side_lengths(corridor)
    angles = _interior_angles(corridor)
    if len(corridor) != 4 or np.abs(angles - math.pi / 2).max() > ANGLE_TOL_RAD:
        problems.append("the hallway is not a straight rectangle")
    width = float(sides.min())
    if not HALLWAY_WIDTH_RULE_M[0] - 1e-6 <= width <= HALLWAY_WIDTH_RULE_M[1] + 1e-6:
        problems.append(f"the hallway is {width:.3f} m wide, outside {HALLWAY_WIDTH_RULE_M} m")

    # rooms: count, rectangles, size, disjoint
    lo, hi = ROOM_COUNT_RULE
    if not lo <= len(rooms) <= hi:
        problems.append(f"{len(rooms)} rooms, outside {lo}-{hi}")
    spaces = [("the hallway", corridor)] + [
        (f"room {r['name']}", np.asarray(r["polygon"], dtype=float)) for r in rooms
    ]
    for r in rooms:
        poly = np.asarray(r["polygon"], dtype=float)
        if len(poly) != 4 or np.abs(_interior_angles(poly) - math.pi / 2).max() > ANGLE_TOL_RAD:
            problems.append(f"room {r['name']} is not rectangular")
        if _side_lengths(poly).min() < MIN_ROOM_SIDE_M - 1e-6:
            problems.append(f"room {r['name']} has a side under {MIN_ROOM_SIDE_M} m")
    for i in range(len(spaces)):
        for j in range(i + 1, len(spaces)):
            shared = _overlap_area(spaces[i][1], spaces[j][1])
            if shared > 1e-6:
                problems.append(f"{spaces[i][0]} and {spaces[j][0]} overlap by {shared:.3f} m^2")

    # doors: plain openings with jambs, away from room corners, each between two spaces
    doors_by_key: dict[tuple[tuple[float, float], ...], list[str]] = defaultdict(list)
    for r in rooms:
        for d in r["doors"]:
            doors_by_key[_door_key(d)].append(r["name"])
    all_doors = [list(k) for k in doors_by_key]
    door_segs = np.asarray(all_doors, dtype=float).reshape(-1, 4)
    problems += _check_openings(all_doors, walls, "the")
    for key, owners in doors_by_key.items():
        ends = np.asarray(key, dtype=float)
        pts = np.vstack([ends, ends.mean(axis=0)])
        between = [name for name, poly in spaces if _on_boundary(pts, poly)]
        tag = f"door {np.round(ends, 3).tolist()}"
        if len(between) != 2:
            problems.append(f"{tag} lies on the boundary of {between}, not of exactly two spaces")
        listed = {f"room {n}" for n in owners}
        if listed != {n for n in between if n != "the hallway"}:
            problems.append(f"{tag} is listed by {sorted(listed)} but joins {between}")
        for name, poly in spaces:
            if name in between and name != "the hallway":
                corner = float(
                    _dist_to_segs(np.asarray(poly), np.asarray([[*ends[0], *ends[1]]])).min()
                )
                if corner < JAMB_WALL_M - 1e-6:
                    problems.append(f"{tag} is {corner:.3f} m from a corner of {name}")
    for name, poly in spaces:
        problems += _check_enclosed(poly.tolist(), door_segs, walls, name)

    # the door graph: a tree rooted at the hallway, with a room behind another room
    depths = _door_depths(doc)
    n_doors = len(doors_by_key)
    if len(depths) != len(rooms):
        missing = sorted({r["name"] for r in rooms} - set(depths))
        problems.append(f"rooms {missing} cannot be reached from the hallway")
    if n_doors != len(rooms):
        problems.append(
            f"{n_doors} doors for {len(rooms)} rooms: the room/door graph is not a tree (has a loop)"
        )
    deepest = max(depths.values(), default=0)
    if deepest < 2:
        problems.append("no nested room: every room opens into the hallway")
    hall_rooms = [r for r in rooms if depths.get(r["name"]) == 1]
    axis = corridor[1] - corridor[0] if sides[0] >= sides[1] else corridor[2] - corridor[1]
    mid = corridor.mean(axis=0)
    side_signs = {
        float(np.sign(_cross(axis, np.asarray(r["polygon"], dtype=float).mean(axis=0) - mid)))
        for r in hall_rooms
    }
    if side_signs != {-1.0, 1.0}:
        problems.append("the rooms are not on both sides of the hallway")

    # start pose: in the hallway, within 1 m of the parking wall, facing away from it (10 deg)
    s = doc["start"]
    sp = np.array([s["x"], s["y"]], dtype=float)
    pw = np.asarray(ann["parking_wall"], dtype=float)
    if not _on(_samples(pw[0], pw[1]), walls).all():
        problems.append("the parking wall is not a wall")
    if not point_in_polygon(sp, corridor):
        problems.append("the start is not in the hallway")
    clearance = float(_dist_to_segs(sp[None, :], walls).min())
    if clearance < START_CLEARANCE_M - 1e-6:
        problems.append(
            f"the start is {clearance:.3f} m from a wall, less than {START_CLEARANCE_M} m"
        )
    dist = float(_dist_to_segs(sp[None, :], pw.reshape(1, 4))[0, 0])
    if dist > START_TO_PARKING_WALL_MAX_M + 1e-9:
        problems.append(f"the start is {dist:.3f} m from the parking wall, more than 1 m")
    t = (pw[1] - pw[0]) / np.linalg.norm(pw[1] - pw[0])
    away = np.array([-t[1], t[0]])
    if float((sp - pw[0]) @ away) < 0:
        away = -away
    heading = np.array([math.cos(s["yaw"]), math.sin(s["yaw"])])
    off = math.acos(float(np.clip(heading @ away, -1.0, 1.0)))
    if off > START_YAW_MAX_RAD + 1e-9:
        problems.append(
            f"the start is turned {math.degrees(off):.1f} deg from facing away from the parking "
            "wall, more than 10 deg"
        )

    # the object: in the deepest room
    target = ann.get("object_room")
    room = next((r for r in rooms if r["name"] == target), None)
    if room is None:
        problems.append(f"object_room {target!r} is not a room")
    else:
        if depths.get(target, 0) != deepest:
            problems.append(
                f"object room {target} is {depths.get(target)} doors from the start, but the "
                f"deepest room is {deepest}"
            )
        problems += _object_problems(doc, room, walls)
    return problems


def _finish_depth(doc: dict[str, Any]) -> float:
    """How far the finish line's centre is from the exit's line, m."""
    ann = doc["annotations"]
    g = np.asarray(ann["rooms"][0]["doors"][0], dtype=float)
    f = np.asarray(ann["finish_line"], dtype=float).mean(axis=0)
    u = (g[1] - g[0]) / np.linalg.norm(g[1] - g[0])
    return abs(_cross(u, f - g[0]))


def _check_escape_room(doc: dict[str, Any]) -> list[str]:
    problems: list[str] = []
    walls = _walls(doc)
    ann = doc["annotations"]
    problems += _double_walls(walls)
    if len(ann["rooms"]) != 1 or len(ann["rooms"][0]["doors"]) != 1:
        return problems + ["an escape room has one room with exactly one exit"]
    room = ann["rooms"][0]
    poly = np.asarray(room["polygon"], dtype=float)

    # the room: a rectangle 3-6 m per side, walls at most ~2 deg off true
    if len(poly) != 4:
        problems.append("the room is not a quadrilateral")
    sides = _side_lengths(poly)
    lo, hi = ESCAPE_SIDE_RULE_M
    if sides.min() < lo - 1e-6 or sides.max() > hi + 1e-6:
        problems.append(f"room sides {np.round(sides, 3).tolist()} m, outside {lo}-{hi} m")
    bend = float(np.abs(_interior_angles(poly) - math.pi / 2).max())
    if bend > 2 * CROOKED_MAX_RAD + ANGLE_TOL_RAD:
        problems.append(f"a room corner is {math.degrees(bend):.1f} deg off square")

    # the exit: one opening in one wall, 0.3 m from the corners
    exit_ = np.asarray(room["doors"][0], dtype=float)
    g1, g2 = exit_[0], exit_[1]
    edges = _loop_segs(poly)
    host = [
        k for k, e in enumerate(edges) if _on(exit_, e[None, :]).all()
    ]  # the wall holding the exit
    if len(host) != 1:
        return problems + ["the exit does not lie in one wall of the room"]
    k = host[0]
    corner = float(_dist_to_segs(poly, exit_.reshape(1, 4)).min())
    if corner < JAMB_WALL_M - 1e-6:
        problems.append(f"the exit is {corner:.3f} m from a room corner, less than {JAMB_WALL_M} m")
    problems += _check_openings([exit_], walls, "the exit")
    problems += _check_enclosed(poly, exit_.reshape(1, 4), walls, "the room")

    # the corridor: from the exit's ends, perpendicular to the wall, walled, open at its far end
    cor = np.asarray(ann["corridor"], dtype=float)
    if len(cor) != 4 or not (np.allclose(cor[0], g1) and np.allclose(cor[3], g2)):
        return problems + ["the corridor polygon must be [exit start, far, far, exit end]"]
    e = edges[k]
    wall_dir = (e[2:4] - e[0:2]) / np.linalg.norm(e[2:4] - e[0:2])
    out = np.array([wall_dir[1], -wall_dir[0]])
    if float((cor[1] - cor[0]) @ out) < 0:  # polygon given clockwise
        out = -out
    for a, b in ((cor[0], cor[1]), (cor[3], cor[2])):
        along = (b - a) / np.linalg.norm(b - a)
        off = math.acos(float(np.clip(along @ out, -1.0, 1.0)))
        if off > CROOKED_MAX_RAD + ANGLE_TOL_RAD:
            problems.append(f"a corridor wall is {math.degrees(off):.1f} deg off perpendicular")
        if not _on(_samples(a, b), walls).all():
            problems.append(f"the corridor side {np.round([a, b], 3).tolist()} is not all wall")
    far = _samples(cor[1], cor[2], trim=0.02)
    if _on(far, walls).any() or float(_dist_to_segs(far, walls).min()) < 0.01:
        problems.append("the corridor is not open at its far end")
    for a, b in ((cor[1], cor[2]), (cor[0], cor[3])):
        w = float(np.linalg.norm(b - a))
        if not OPENING_WIDTH_RULE_M[0] - 1e-6 <= w <= OPENING_WIDTH_RULE_M[1] + 1e-6:
            problems.append(f"the corridor is {w:.3f} m wide somewhere, outside 0.5-1.5 m")

    # the finish line: across the corridor, more than 3 m in, 0.5-1 m before its end
    fl = np.asarray(ann["finish_line"], dtype=float)
    sides_segs = np.asarray([[*cor[0], *cor[1]], [*cor[3], *cor[2]]])
    if not (_on(fl[0:1], sides_segs[0:1]).all() and _on(fl[1:2], sides_segs[1:2]).all()):
        problems.append("the finish line does not run from one corridor wall to the other")
    depth = _finish_depth(doc)
    if depth <= FINISH_DEPTH_MIN_M:
        problems.append(f"the finish line is {depth:.3f} m into the corridor, not more than 3 m")
    for a, b, f in ((cor[0], cor[1], fl[0]), (cor[3], cor[2], fl[1])):
        beyond = float(np.linalg.norm(b - a) - np.linalg.norm(f - a))
        blo, bhi = CORRIDOR_BEYOND_FINISH_M
        if not blo - 1e-3 <= beyond <= bhi + 1e-3:
            problems.append(
                f"the corridor runs {beyond:.3f} m past the finish line, not {blo}-{bhi} m"
            )

    # the start: inside the room, 0.5 m from every wall
    s = doc["start"]
    sp = np.array([s["x"], s["y"]], dtype=float)
    if not point_in_polygon(sp, poly):
        problems.append("the start is not inside the room")
    clearance = float(_dist_to_segs(sp[None, :], walls).min())
    if clearance < ESCAPE_START_CLEARANCE_M - 1e-6:
        problems.append(f"the start is {clearance:.3f} m from a wall, less than 0.5 m")
    return problems


# --- files ------------------------------------------------------------------------------------


class _Flow(list[Any]):
    """A list written in flow style: a point or a polyline on one line."""


class _FlowDict(dict[str, Any]):
    """A mapping written in flow style (the start pose)."""


class _MapDumper(yaml.SafeDumper):
    pass


_MapDumper.add_representer(
    _Flow, lambda d, v: d.represent_sequence("tag:yaml.org,2002:seq", v, flow_style=True)
)
_MapDumper.add_representer(
    _FlowDict, lambda d, v: d.represent_mapping("tag:yaml.org,2002:map", v, flow_style=True)
)


def _is_points(v: Any) -> bool:
    """A point, or a list of points / of point lists (polyline, polygon, segments)."""
    if not isinstance(v, list) or not v:
        return False
    if all(isinstance(x, int | float) for x in v):
        return True
    return all(_is_points(x) for x in v)


def _flowed(v: Any, key: str = "") -> Any:
    if isinstance(v, dict):
        out = {k: _flowed(x, k) for k, x in v.items()}
        return _FlowDict(out) if key in ("start", "circle") else out
    if isinstance(v, list):
        if _is_points(v) and key not in ("walls", "doors"):
            return _Flow(v)
        return [_flowed(x, "") for x in v]
    return v


def _check_model(doc: dict[str, Any], what: str) -> None:
    """Validate ``doc`` against the map file model (unknown keys, types, finite numbers)."""
    from pydantic import ValidationError

    from pico_bt.worlds.maps import VectorMapFile

    try:
        VectorMapFile.model_validate(doc)
    except ValidationError as exc:
        raise MapGenerationError(f"{what}: the map model refuses it: {exc}") from None


def _fsync_dir(folder: Path) -> None:
    """Make the rename durable (POSIX); a no-op where folders cannot be opened."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
