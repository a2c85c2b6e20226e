"""Random hospitals that follow the EMC 2018 challenge rules (``specs/mission.md``).

A straight hallway along +x from the parking wall (x = 0) to an end wall, with rooms on
both sides: first a row of rooms on each side whose doors open into the hallway, then rooms
attached to a wall of an existing room (behind it or beside it) whose only door opens into
that room, so the door graph is a tree rooted at the hallway, with nesting. Rooms are
axis-aligned rectangles on a 50 mm grid in integer millimetres, so a wall two spaces share
is exactly one line, and all walls are built by merging the collinear edges of the hallway
and the rooms and cutting the door openings out of them: no double walls. The object stands
in the deepest room. ``pico_bt.missions.hospital.map_rules`` checks every map drawn.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass
from typing import Any

import numpy as np

from pico_bt.missions.hospital.map_rules import (
    OBJECT_CLEARANCE_M,
    OBJECT_RADIUS_M,
    ROOM_COUNT_RULE,
    START_TO_PARKING_WALL_MAX_M,
    START_YAW_MAX_RAD,
    in_front_of_door,
)
from pico_bt.worlds.generation import MapGenerationError
from pico_bt.worlds.layout_checks import (
    round_to,
)

# --- the drawing: sizes in integer millimetres on a 50 mm grid -------------------------------
OBJECT_BOX_M = 0.3  # side of a box object
START_WALL_CLEARANCE_M = 0.45  # start pose to the hallway's side walls (robot radius + margin)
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
        free &= ~in_front_of_door(grid, reach, d, polygon)
    candidates = grid[free]
    if not len(candidates):
        raise MapGenerationError("no place for the object in its room")
    cx, cy = (round_to(v, 3) for v in candidates[int(rng.integers(len(candidates)))])
    return object_at(rng, cx, cy, round_object)


def object_at(rng: np.random.Generator, cx: float, cy: float, round_object: bool) -> dict[str, Any]:
    """The after-parking object centred at (cx, cy): a bin (circle) or a box at a yaw drawn
    from ``rng``."""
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
        [round_to(cx + c * dx - s * dy, 4), round_to(cy + s * dx + c * dy, 4)]
        for dx, dy in ((-half, -half), (half, -half), (half, half), (-half, half))
    ]
    return {"name": "object", "polygon": corners, "appears": "after_parking"}


def draw_hospital(rng: np.random.Generator, seed: int) -> dict[str, Any]:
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
        "x": round_to(rng.uniform(0.4, START_TO_PARKING_WALL_MAX_M), 3),
        "y": round_to(rng.uniform(-1.0, 1.0) * (_m(hw) - START_WALL_CLEARANCE_M), 3),
        "yaw": round_to(rng.uniform(-START_YAW_MAX_RAD, START_YAW_MAX_RAD), 4),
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
