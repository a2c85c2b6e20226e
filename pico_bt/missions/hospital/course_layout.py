"""Course-style hospitals: the layouts of the EMC course's later hospital maps.

The default generator (``generator.py``) draws the 2018 rules: a straight hallway, rooms
with one door, a tree of rooms. The course's later hospitals (the EMC 2019 map among them)
break every one of those: this module draws, from a seeded generator,

* a hallway that is straight, L-shaped (a second arm leaves its far end to one side) or
  T-shaped (a branch leaves its side part-way down), 1.2-1.5 m wide;
* rooms along both sides of every arm, each with a door into the hallway; rooms nested
  behind them; doors between neighbouring rooms (loops: a room reached through two or
  three doorways); *bays*: rooms whose whole side toward the hallway is open (an opening
  of 1.5-2.5 m with no door, at most a short stub of wall at its ends);
* cabinets (0.4-0.6 m deep boxes) along room walls, away from the doors;
* unmapped static obstacles the annotations do not know: free-standing lines, slanted
  walls leaning off a wall, triangles and arcs, in rooms and (leaning off a side wall) in
  the hallway, each leaving passages of at least ``PASSAGE_M``;
* the object (after parking) in a room with the most doors from the start, possibly near
  clutter (``OBJECT_CLUTTER_M`` from an obstacle, ``OBJECT_CLEARANCE_M`` from walls).

The structure is drawn in integer millimetres on a 50 mm grid, as the default generator
does, so walls two spaces share are one line; obstacles are drawn in metres. A map is then
written as a vector map or, for part of the family, as an EMC heightmap with the course's
drawing imperfections (``course_raster``). ``course_rules.check_course_hospital`` checks
every map before it is written.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pico_bt.missions.hospital.generator import (
    _draw_mm,
    _edge_points,
    _m,
    _too_close,
    _wall_edges,
    object_at,
)
from pico_bt.missions.hospital.map_rules import (
    OBJECT_CLEARANCE_M,
    OBJECT_RADIUS_M,
    START_TO_PARKING_WALL_MAX_M,
    START_YAW_MAX_RAD,
    in_front_of_door,
)
from pico_bt.worlds.generation import MapGenerationError
from pico_bt.worlds.layout_checks import dist_to_segs, round_to

Edge = tuple[str, int, int, int]  # ("h", y, x_lo, x_hi) or ("v", x, y_lo, y_hi), mm
draw_mm = _draw_mm  # a multiple of 50 mm, uniform in [lo, hi]

# --- the drawing: integer millimetres on a 50 mm grid ---------------------------------------
STEP_MM = 50
HALLWAY_WIDTH_MM = (1200, 1500)
MAIN_ARM_MM = (8000, 14000)  # the arm from the parking wall
SECOND_ARM_MM = (4000, 8000)  # the L's second arm or the T's branch
SHAPE_SHARES = {"straight": 0.3, "L": 0.35, "T": 0.35}
DOOR_WIDTH_MM = (600, 1300)
BAY_OPENING_MM = (1500, 2500)  # wider than any door: an open side
BAY_STUB_MM = (0, 300)  # wall left at an end of a bay's opening
ROOM_WIDTH_MM = (2500, 4500)
ROOM_DEPTH_MM = (2500, 4000)
BAY_DEPTH_MM = (1800, 3000)
JAMB_MM = 300
DOUBLE_WALL_MM = 300
MIN_SHARED_WALL_MM = DOOR_WIDTH_MM[0] + 2 * JAMB_MM
ROW_GAP_SHARE = 0.3
ROW_GAP_MM = (600, 1500)
ROOMS_TOTAL = (4, 8)  # rooms and bays
BAY_SHARE = 0.25  # of the rooms along the hallway
NESTED = (1, 3)
LOOP_DOORS = (1, 3)  # extra doors between neighbouring rooms (each closes a loop)
MAX_NESTING = 3
ATTEMPTS = 300
FAR_MM = 10**9

# --- the object, metres ------------------------------------------------------------------------
OBJECT_CLUTTER_M = 0.35  # the object may stand this near an obstacle (near clutter)
OBJECT_BOX_M = 0.3
START_WALL_CLEARANCE_M = 0.45


@dataclass
class Space:
    """A rectangle of floor, mm: a hallway arm, a room or a bay."""

    x0: int
    y0: int
    x1: int
    y1: int
    kind: str  # "arm", "room" or "bay"
    depth: int = 0  # doors from the hallway (arms 0)
    parent: int | None = None  # the space it was attached to

    def edge(self, side: str) -> Edge:
        return {
            "S": ("h", self.y0, self.x0, self.x1),
            "N": ("h", self.y1, self.x0, self.x1),
            "W": ("v", self.x0, self.y0, self.y1),
            "E": ("v", self.x1, self.y0, self.y1),
        }[side]

    def edges(self) -> list[Edge]:
        return [self.edge(s) for s in "NSEW"]

    def overlaps(self, o: Space) -> bool:
        return min(self.x1, o.x1) > max(self.x0, o.x0) and min(self.y1, o.y1) > max(self.y0, o.y0)

    def polygon(self) -> list[list[float]]:
        return [
            [_m(self.x0), _m(self.y0)],
            [_m(self.x1), _m(self.y0)],
            [_m(self.x1), _m(self.y1)],
            [_m(self.x0), _m(self.y1)],
        ]

    def contains_m(self, p: np.ndarray, inset: float = 0.0) -> bool:
        return bool(
            _m(self.x0) + inset <= p[0] <= _m(self.x1) - inset
            and _m(self.y0) + inset <= p[1] <= _m(self.y1) - inset
        )


@dataclass
class Opening:
    """A door or a bay's open side between two spaces (indices), mm."""

    edge: Edge
    a: int
    b: int
    bay: bool = False


@dataclass
class Layout:
    arms: list[int] = field(default_factory=list)
    spaces: list[Space] = field(default_factory=list)
    openings: list[Opening] = field(default_factory=list)
    joins: list[Edge] = field(default_factory=list)  # where two arms meet (no wall)
    shape: str = "straight"


def _pick(rng: np.random.Generator, shares: dict[str, float]) -> str:
    names = list(shares)
    p = np.array([shares[n] for n in names])
    return names[int(rng.choice(len(names), p=p / p.sum()))]


def _hallway(rng: np.random.Generator) -> Layout:
    lay = Layout(shape=_pick(rng, SHAPE_SHARES))
    w = _draw_mm(rng, *HALLWAY_WIDTH_MM)
    hw = w // 2
    length = _draw_mm(rng, *MAIN_ARM_MM)
    lay.spaces.append(Space(0, -hw, length, hw, "arm"))
    if lay.shape != "straight":
        arm = _draw_mm(rng, *SECOND_ARM_MM)
        north = bool(rng.random() < 0.5)
        # the T's branch leaves 4 m or more from the parking wall and 3 m from the end (or
        # as near as a short arm allows)
        x0 = length - w if lay.shape == "L" else _draw_mm(rng, 4000, max(4000, length - w - 3000))
        y0, y1 = (hw, hw + arm) if north else (-hw - arm, -hw)
        lay.spaces.append(Space(x0, y0, x0 + w, y1, "arm"))
        lay.joins.append(("h", hw if north else -hw, x0, x0 + w))
    lay.arms = list(range(len(lay.spaces)))
    return lay


def _lines(lay: Layout) -> list[Edge]:
    return [e for s in lay.spaces for e in s.edges()]


def _fits(lay: Layout, cand: Space) -> bool:
    if cand.x0 < 0:  # nothing behind the parking wall's line
        return False
    if any(cand.overlaps(s) for s in lay.spaces):
        return False
    return not any(_too_close(e, f) for e in cand.edges() for f in _lines(lay))


def _opening_in(rng: np.random.Generator, lo: int, hi: int, bay: bool) -> tuple[int, int] | None:
    """An opening in the shared wall interval [lo, hi] (mm): a door with jambs, or a bay's
    open side (the whole interval less a short stub at each end)."""
    if bay:
        s0 = _draw_mm(rng, *BAY_STUB_MM)
        s1 = _draw_mm(rng, *BAY_STUB_MM)
        if hi - lo - s0 - s1 < BAY_OPENING_MM[0]:
            return None
        return lo + s0, min(hi - s1, lo + s0 + BAY_OPENING_MM[1])
    room = hi - lo - 2 * JAMB_MM
    if room < DOOR_WIDTH_MM[0]:
        return None
    width = _draw_mm(rng, DOOR_WIDTH_MM[0], min(DOOR_WIDTH_MM[1], room))
    at = _draw_mm(rng, lo + JAMB_MM, hi - JAMB_MM - width)
    return at, at + width


def _beside(
    rng: np.random.Generator, host: Space, side: str, c0: int, along: int, depth: int, kind: str
) -> Space:
    """A space of ``along`` x ``depth`` mm against wall ``side`` of ``host``, from ``c0``."""
    if side == "N":
        return Space(c0, host.y1, c0 + along, host.y1 + depth, kind)
    if side == "S":
        return Space(c0, host.y0 - depth, c0 + along, host.y0, kind)
    if side == "E":
        return Space(host.x1, c0, host.x1 + depth, c0 + along, kind)
    return Space(host.x0 - depth, c0, host.x0, c0 + along, kind)


def _shared(a: Space, b: Space) -> Edge | None:
    """The wall interval two touching spaces share (mm), or None."""
    if a.y1 == b.y0 or a.y0 == b.y1:
        y = a.y1 if a.y1 == b.y0 else a.y0
        lo, hi = max(a.x0, b.x0), min(a.x1, b.x1)
        return ("h", y, lo, hi) if hi > lo else None
    if a.x1 == b.x0 or a.x0 == b.x1:
        x = a.x1 if a.x1 == b.x0 else a.x0
        lo, hi = max(a.y0, b.y0), min(a.y1, b.y1)
        return ("v", x, lo, hi) if hi > lo else None
    return None


def _clear_of_joins(lay: Layout, e: Edge) -> tuple[int, int] | None:
    """The part of a shared wall ``e`` away from the arms' junctions and ends (mm)."""
    o, c, lo, hi = e
    for jo, jc, jlo, jhi in lay.joins:
        if jo == o and jc == c and min(hi, jhi) > max(lo, jlo):
            return None
    # stay off the corners of the arm the wall belongs to
    return lo, hi


def _hallway_rooms(rng: np.random.Generator, lay: Layout, n: int) -> None:
    """Rooms and bays in rows along the sides of every arm, each opening into it; rows
    without gaps share walls (where loop doors can go)."""
    slots: list[tuple[int, str]] = []
    for i in lay.arms:
        arm = lay.spaces[i]
        long_sides = "NS" if arm.x1 - arm.x0 >= arm.y1 - arm.y0 else "EW"
        slots += [(i, s) for s in long_sides]
    order = [slots[k] for k in rng.permutation(len(slots))]
    cursor = {}
    for i, side in order:
        arm = lay.spaces[i]
        a0 = arm.x0 if side in "NS" else arm.y0
        cursor[(i, side)] = a0 + draw_mm(rng, 0, 1500)
    placed, misses = 0, 0
    while placed < n and misses < ATTEMPTS:
        i, side = order[(placed + misses) % len(order)]
        arm = lay.spaces[i]
        a1 = arm.x1 if side in "NS" else arm.y1
        bay = bool(rng.random() < BAY_SHARE)
        along = draw_mm(rng, *ROOM_WIDTH_MM) if not bay else draw_mm(rng, 1800, 3500)
        depth = draw_mm(rng, *(BAY_DEPTH_MM if bay else ROOM_DEPTH_MM))
        c0 = cursor[(i, side)]
        if placed and rng.random() < ROW_GAP_SHARE:
            c0 += draw_mm(rng, *ROW_GAP_MM)
        if c0 + along > a1:
            misses += 1
            continue
        cand = _beside(rng, arm, side, c0, along, depth, "bay" if bay else "room")
        cand.depth, cand.parent = 1, i
        shared = _shared(arm, cand)
        span = None
        if _fits(lay, cand) and shared is not None and _clear_of_joins(lay, shared) is not None:
            o, c, slo, shi = shared
            a_lo = arm.x0 if o == "h" else arm.y0
            a_hi = arm.x1 if o == "h" else arm.y1
            # a bay keeps off the arm's ends, so its open side meets wall at both ends
            if not (bay and (slo <= a_lo or shi >= a_hi)):
                span = _opening_in(rng, slo, shi, bay)
        if span is None:
            cursor[(i, side)] = c0 + STEP_MM * 10
            misses += 1
            continue
        assert shared is not None
        lay.spaces.append(cand)
        lay.openings.append(Opening((shared[0], shared[1], *span), i, len(lay.spaces) - 1, bay))
        cursor[(i, side)] = c0 + along
        placed += 1
    if placed < 2:
        raise MapGenerationError("could not place two rooms along the hallway")


def _nest_rooms(rng: np.random.Generator, lay: Layout, n: int) -> None:
    """Rooms reached only through a room (not a bay), with a door into it."""
    for _ in range(n):
        for _ in range(ATTEMPTS):
            hosts = [
                k for k, s in enumerate(lay.spaces) if s.kind == "room" and s.depth < MAX_NESTING
            ]
            if not hosts:
                return
            k = hosts[int(rng.integers(len(hosts)))]
            host = lay.spaces[k]
            side = "NSEW"[int(rng.integers(4))]
            along = _draw_mm(rng, *ROOM_WIDTH_MM)
            depth = _draw_mm(rng, *ROOM_DEPTH_MM)
            a0, a1 = (host.x0, host.x1) if side in "NS" else (host.y0, host.y1)
            c0 = _draw_mm(rng, a0 - along + MIN_SHARED_WALL_MM, a1 - MIN_SHARED_WALL_MM)
            cand = _beside(rng, host, side, c0, along, depth, "room")
            cand.depth, cand.parent = host.depth + 1, k
            if not _fits(lay, cand):
                continue
            shared = _shared(host, cand)
            if shared is None or shared[3] - shared[2] < MIN_SHARED_WALL_MM:
                continue
            span = _opening_in(rng, shared[2], shared[3], False)
            if span is None:
                continue
            lay.spaces.append(cand)
            lay.openings.append(Opening((shared[0], shared[1], *span), k, len(lay.spaces) - 1))
            break


def _loop_doors(rng: np.random.Generator, lay: Layout, n: int) -> None:
    """Doors between neighbouring rooms that have none yet: each closes a loop."""
    pairs = []
    for a in range(len(lay.spaces)):
        for b in range(a + 1, len(lay.spaces)):
            sa, sb = lay.spaces[a], lay.spaces[b]
            if "arm" in (sa.kind, sb.kind):
                continue
            if any({o.a, o.b} == {a, b} for o in lay.openings):
                continue
            shared = _shared(sa, sb)
            if shared is not None and shared[3] - shared[2] >= MIN_SHARED_WALL_MM:
                pairs.append((a, b, shared))
    rng.shuffle(pairs)
    for a, b, shared in pairs[:n]:
        # keep off the other openings on the same line (each keeps its jambs)
        lo, hi = shared[2], shared[3]
        span = _opening_in(rng, lo, hi, False)
        if span is None:
            continue
        clash = any(
            o.edge[0] == shared[0]
            and o.edge[1] == shared[1]
            and min(o.edge[3], span[1] + JAMB_MM) > max(o.edge[2], span[0] - JAMB_MM)
            for o in lay.openings
        )
        if not clash:
            lay.openings.append(Opening((shared[0], shared[1], *span), a, b))


def _depths(lay: Layout) -> list[int]:
    """Doors from the hallway to each space (breadth first over the openings)."""
    depth = [0 if s.kind == "arm" else -1 for s in lay.spaces]
    frontier = list(lay.arms)
    while frontier:
        nxt = []
        for k in frontier:
            for o in lay.openings:
                if k in (o.a, o.b):
                    other = o.b if o.a == k else o.a
                    if depth[other] < 0:
                        depth[other] = depth[k] + 1
                        nxt.append(other)
        frontier = nxt
    return depth


def structure(rng: np.random.Generator) -> Layout:
    """The hallway, rooms, bays and their openings of one course-style hospital."""
    lay = _hallway(rng)
    total = int(rng.integers(ROOMS_TOTAL[0], ROOMS_TOTAL[1] + 1))
    nested = int(rng.integers(NESTED[0], NESTED[1] + 1))
    _hallway_rooms(rng, lay, max(2, total - nested))
    _nest_rooms(rng, lay, nested)
    _loop_doors(rng, lay, int(rng.integers(LOOP_DOORS[0], LOOP_DOORS[1] + 1)))
    return lay


def wall_edges(lay: Layout) -> list[Edge]:
    """Every space's edges merged per line, less the openings and the arms' junctions."""
    cuts = [o.edge for o in lay.openings] + list(lay.joins)
    return _wall_edges(_lines(lay), cuts)


# --- the object and the start --------------------------------------------------------------------


def place_object(
    rng: np.random.Generator,
    room: Space,
    doors: list[list[list[float]]],
    walls: np.ndarray,
    clutter_segs: np.ndarray,
) -> dict[str, Any]:
    """The object in ``room``: ``OBJECT_CLEARANCE_M`` from walls and cabinets,
    ``OBJECT_CLUTTER_M`` from obstacles, not in front of a door."""
    round_object = bool(rng.random() < 0.5)
    reach = OBJECT_RADIUS_M if round_object else OBJECT_BOX_M / math.sqrt(2.0)
    step = 0.05
    xs = np.arange(_m(room.x0) + 0.5, _m(room.x1) - 0.5 + 1e-9, step)
    ys = np.arange(_m(room.y0) + 0.5, _m(room.y1) - 0.5 + 1e-9, step)
    grid = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
    ok = dist_to_segs(grid, walls).min(axis=1) >= OBJECT_CLEARANCE_M + reach
    if len(clutter_segs):
        ok &= dist_to_segs(grid, clutter_segs).min(axis=1) >= OBJECT_CLUTTER_M + reach
    for d in doors:
        ok &= ~in_front_of_door(grid, reach, d, room.polygon())
    cand = grid[ok]
    if not len(cand):
        raise MapGenerationError("no place for the object in its room")
    # prefer a place near clutter when there is some (the course puts it there)
    if len(clutter_segs) and rng.random() < 0.5:
        near = dist_to_segs(cand, clutter_segs).min(axis=1) <= OBJECT_CLUTTER_M + reach + 0.4
        if near.any():
            cand = cand[near]
    cx, cy = (round_to(v, 3) for v in cand[int(rng.integers(len(cand)))])
    return object_at(rng, cx, cy, round_object)


def start_pose(rng: np.random.Generator, lay: Layout) -> dict[str, float]:
    hw = _m(lay.spaces[0].y1)
    return {
        "x": round_to(rng.uniform(0.4, START_TO_PARKING_WALL_MAX_M), 3),
        "y": round_to(rng.uniform(-1.0, 1.0) * (hw - START_WALL_CLEARANCE_M), 3),
        "yaw": round_to(rng.uniform(-START_YAW_MAX_RAD, START_YAW_MAX_RAD), 4),
    }


def corridor_polygon(lay: Layout) -> list[list[float]]:
    """The outline of the hallway's arms (straight, L or T), counter-clockwise, m."""
    main = lay.spaces[0]
    if lay.shape == "straight":
        return main.polygon()
    arm = lay.spaces[1]
    north = arm.y0 >= main.y1
    x0, y0, x1, y1 = main.x0, main.y0, main.x1, main.y1
    a0, a1 = arm.x0, arm.x1
    if north:
        pts = [
            (x0, y0),
            (x1, y0),
            (x1, y1),
            (a1, y1),
            (a1, arm.y1),
            (a0, arm.y1),
            (a0, y1),
            (x0, y1),
        ]
    else:
        pts = [
            (x0, y0),
            (a0, y0),
            (a0, arm.y0),
            (a1, arm.y0),
            (a1, y0),
            (x1, y0),
            (x1, y1),
            (x0, y1),
        ]
    out: list[list[float]] = []
    for p in pts:  # drop repeated corners (the L's arm is flush with the end wall)
        q = [_m(p[0]), _m(p[1])]
        if not out or q != out[-1]:
            out.append(q)
    cleaned = []
    n = len(out)
    for i in range(n):  # and collinear ones
        a, b, c = np.asarray(out[i - 1]), np.asarray(out[i]), np.asarray(out[(i + 1) % n])
        if abs((b - a)[0] * (c - b)[1] - (b - a)[1] * (c - b)[0]) > 1e-9:
            cleaned.append(out[i])
    return cleaned


def edge_points(e: Edge) -> list[list[float]]:
    return _edge_points(e)


def depths(lay: Layout) -> list[int]:
    return _depths(lay)
