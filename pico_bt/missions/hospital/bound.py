"""The hospital's lower bound: the shortest closed tour from the start that enters every room."""

from __future__ import annotations

import math

import numpy as np

from pico_bt.control.paths import GRID_RESOLUTION, FreeGrid, distances_from, free_grid
from pico_bt.core.io import MAX_TRANSLATION, ROBOT_RADIUS, FloatArray
from pico_bt.worlds.maps import WorldMap

ROOM_ENTRY_DEPTH = ROBOT_RADIUS  # m past a door's line: the whole disc is in the room
_SAME_DOOR = 0.05  # m: door annotations this close are one door


def _door_key(door: tuple[tuple[float, float], tuple[float, float]]) -> tuple[float, float]:
    (x1, y1), (x2, y2) = door
    return (round((x1 + x2) / 2 / _SAME_DOOR), round((y1 + y2) / 2 / _SAME_DOOR))


def room_entry_points(world: WorldMap) -> dict[str, FloatArray]:
    """For each annotated room, the point ``ROOM_ENTRY_DEPTH`` inside the door it is entered
    by from the hallway (the first door on the way in: rooms and doors form a tree)."""
    from pico_bt.worlds.maps import point_in_polygon, point_segment_distance

    ann = world.annotations
    rooms = {r.name: r for r in ann.rooms}
    corridor = ann.corridor
    # doors by key -> rooms that list them; a door on the corridor's boundary opens from it
    by_door: dict[tuple[float, float], list[str]] = {}
    doors: dict[tuple[float, float], tuple[tuple[float, float], tuple[float, float]]] = {}
    for r in ann.rooms:
        for d in r.doors:
            k = _door_key(d)
            by_door.setdefault(k, []).append(r.name)
            doors[k] = d
    hall_edges = (
        np.hstack([np.asarray(corridor), np.roll(np.asarray(corridor), -1, axis=0)])
        if corridor
        else np.zeros((0, 4))
    )
    entry: dict[str, FloatArray] = {}
    frontier: list[str] = []
    for k, names in by_door.items():
        c = np.mean(np.asarray(doors[k], dtype=float), axis=0)
        if len(hall_edges) and float(point_segment_distance(c, hall_edges).min()) < _SAME_DOOR:
            for name in names:
                if name not in entry:
                    entry[name] = _inside(doors[k], rooms[name].polygon)
                    frontier.append(name)
    while frontier:
        here = frontier.pop()
        for d in rooms[here].doors:
            for name in by_door[_door_key(d)]:
                if name not in entry:
                    entry[name] = _inside(d, rooms[name].polygon)
                    frontier.append(name)
    del point_in_polygon
    return entry


def _inside(
    door: tuple[tuple[float, float], tuple[float, float]], polygon: list[tuple[float, float]]
) -> FloatArray:
    from pico_bt.worlds.maps import point_in_polygon

    a, b = np.asarray(door[0], dtype=float), np.asarray(door[1], dtype=float)
    c = (a + b) / 2.0
    t = (b - a) / float(np.hypot(*(b - a)))
    n = np.array([-t[1], t[0]])
    p = c + ROOM_ENTRY_DEPTH * n
    return p if point_in_polygon(p, polygon) else c - ROOM_ENTRY_DEPTH * n


def hospital_tour_lower_bound(
    world: WorldMap, resolution: float = GRID_RESOLUTION
) -> tuple[float, float]:
    """(length m, time s at 0.5 m/s) of the shortest closed tour from the start that enters
    every room: shortest collision-free paths between the start and the point just inside
    each room's door from the hallway side (``room_entry_points``), in the best order
    (brute force over the orders: the challenge has at most 6 rooms)."""
    import itertools

    if _has_loops_or_many_rooms(world):
        return _course_tour_lower_bound(world, resolution)
    entry = room_entry_points(world)
    names = sorted(entry)
    grid = free_grid(world, resolution)
    points = [np.array([world.start.x, world.start.y])] + [entry[n] for n in names]
    cells = [grid.cell(float(p[0]), float(p[1])) for p in points]
    dist = np.zeros((len(points), len(points)))
    for i, p in enumerate(points):
        d = distances_from(grid, float(p[0]), float(p[1]))
        dist[i] = [d[r, c] for r, c in cells]
    dist = np.minimum(dist, dist.T)  # the grid's paths are symmetric up to rounding
    best = math.inf
    for order in itertools.permutations(range(1, len(points))):
        tour = (0, *order, 0)
        best = min(best, float(sum(dist[a, b] for a, b in zip(tour[:-1], tour[1:], strict=True))))
    return best, best / MAX_TRANSLATION


# --- the course family: rooms with several doors (loops), bays, up to ten rooms ----------------

BRUTE_FORCE_ROOMS = 7  # up to this many rooms (a tree of doors) the orders are tried one by one


def _room_doors(
    world: WorldMap,
) -> dict[str, list[tuple[tuple[float, float], tuple[float, float]]]]:
    return {r.name: list(r.doors) for r in world.annotations.rooms}


def _has_loops_or_many_rooms(world: WorldMap) -> bool:
    rooms = world.annotations.rooms
    doors = {_door_key(d) for r in rooms for d in r.doors}
    return len(rooms) > BRUTE_FORCE_ROOMS or len(doors) > len(rooms)


SNAP_M = 0.5  # m: a candidate point under clutter moves at most this far to free space


def _snap(grid: FreeGrid, p: FloatArray) -> FloatArray | None:
    """``p``, or the nearest free cell centre within ``SNAP_M`` (None: none)."""
    r, c = grid.cell(float(p[0]), float(p[1]))
    rows, cols = grid.free.shape
    if 0 <= r < rows and 0 <= c < cols and grid.free[r, c]:
        return p
    k = int(math.ceil(SNAP_M / grid.resolution))
    r0, c0 = max(r - k, 0), max(c - k, 0)
    patch = grid.free[r0 : r + k + 1, c0 : c + k + 1]
    cand = np.argwhere(patch)
    if len(cand) == 0:
        return None
    d = np.hypot(cand[:, 0] + r0 - r, cand[:, 1] + c0 - c)
    j = int(np.argmin(d))
    if d[j] * grid.resolution > SNAP_M:
        return None
    rr, cc = int(cand[j, 0]) + r0, int(cand[j, 1]) + c0
    return grid.origin + grid.resolution * np.array([cc, rr], dtype=float)


def _course_tour_lower_bound(world: WorldMap, resolution: float) -> tuple[float, float]:
    """The shortest closed tour from the start that enters every room through any of its
    doorways (a room of a loop, or a bay, may be entered by any): the point
    ``ROOM_ENTRY_DEPTH`` inside each doorway of each room is a candidate, and the best tour
    over one candidate per room is found by Held and Karp's dynamic programme over the
    subsets of rooms (``2^n n^2`` steps for ``n`` rooms and their doors)."""
    rooms = world.annotations.rooms
    cands: list[tuple[int, FloatArray]] = []  # (room index, point)
    for i, r in enumerate(rooms):
        for d in r.doors:
            cands.append((i, _inside(d, r.polygon)))
    grid = free_grid(world, resolution)
    # a doorway's inside point under clutter (a cabinet beside a bay's open side) moves to
    # the nearest free cell; one with none near is no candidate
    snapped = [(i, _snap(grid, p)) for i, p in cands]
    cands = [(i, p) for i, p in snapped if p is not None]
    points = [np.array([world.start.x, world.start.y])] + [p for _, p in cands]
    cells = [grid.cell(float(p[0]), float(p[1])) for p in points]
    dist = np.zeros((len(points), len(points)))
    for i, p in enumerate(points):
        far = distances_from(grid, float(p[0]), float(p[1]))
        dist[i] = [far[r, c] for r, c in cells]
    dist = np.minimum(dist, dist.T)
    n = len(rooms)
    of_room = [[k + 1 for k, (i, _) in enumerate(cands) if i == j] for j in range(n)]
    full = (1 << n) - 1
    # best[mask][k]: shortest path from the start visiting the rooms in mask, ending at point k
    best: dict[int, dict[int, float]] = {0: {0: 0.0}}
    for mask in range(full + 1):
        here = best.get(mask)
        if not here:
            continue
        for j in range(n):
            if mask & (1 << j):
                continue
            nxt = best.setdefault(mask | (1 << j), {})
            for k, cost in here.items():
                for q in of_room[j]:
                    c = cost + float(dist[k, q])
                    if c < nxt.get(q, math.inf):
                        nxt[q] = c
    length = min((c + float(dist[k, 0]) for k, c in best.get(full, {}).items()), default=math.inf)
    return length, length / MAX_TRANSLATION
