"""Paths on the occupancy grid: around everything the laser saw, through doors and bays.

The robot's centre may be where the clearance to every occupied *or unknown* cell is at
least ``min_clearance`` (the disc plus a margin: the configuration space of a disc, as in
``pico_bt.control.paths``), or, at ``tight_weight`` times the cost, at least
``tight_clearance`` (the narrowest door the rules allow, 0.5 m, measures less than
``min_clearance`` at its middle on a 5 cm grid); unknown space is not driven into. The shortest path is
Dijkstra's algorithm over the 8-connected grid of those cells (``scipy.sparse.csgraph``),
with each step's length weighted up where the clearance is below ``preferred_clearance``,
so paths keep to the middle of doors and passages and away from clutter. The path is
then shortened to waypoints by line of sight (a straight stretch is kept while every cell
under it is as clear as the path it replaces, up to ``preferred_clearance``). The next
frontier is the one reached soonest (``nearest_group``): path cost plus the turn in place of
a route that sets off behind PICO (``turn_penalty``).

Pure functions on a window of the grid (``pico_bt.mapping.occupancy``); metres, global frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage, sparse
from scipy.sparse.csgraph import dijkstra

from pico_bt.control.drive import TURN_IN_MARGIN
from pico_bt.control.velocity_filter import MAX_SEEN_BEARING
from pico_bt.core.geometry import wrap_angle
from pico_bt.core.io import MAX_ROTATION, MAX_TRANSLATION, ROBOT_RADIUS, FloatArray
from pico_bt.mapping.occupancy import FREE, OCCUPIED, GridFrame, Window

# m before and after a door that the path runs along its normal (``waypoints``): PICO
# lines up with the door before its jambs could enter the velocity filter's swept band
TIGHT_APPROACH = 0.3
# m between the points of that line: FollowRoute passes a waypoint 0.15 m off
# (``navigation.PASS_RADIUS``), so PICO aims 0.15-0.25 m ahead on the line and keeps to it
# (the three points -0.3, 0, 0.3 let it aim at the middle from wherever it passed the first,
# 6.5 cm off it in the default map's 0.8 m doors: 0.13 m to a jamb, the e2e tests want 0.15)
DOOR_STEP = 0.1
DOOR_PROBE = 0.55  # m around a narrow cell where its nearest jamb is looked for ...
DOOR_MAX_WIDTH = 1.05  # m ... and the other at most this far from it (wider is no door)
DOOR_PASSED = 0.05  # m: a point of the line through a door this little ahead is passed
# m around each of those nearest cells where the ends of the opening's narrowest chord (its
# jambs) are looked for: under half the narrowest door (0.5 m), so never across it
JAMB_REFINE = 0.2
JAMB_TIE = 0.05  # m: chords this little longer than the narrowest count as as narrow (a cell)
# cosine: the two jambs stand on opposite sides of the narrow cell, over 120 deg apart as
# seen from it (a cell near a room's corner sees its two walls 90 deg apart: no door; the
# narrowest cell of a 0.5 m door 0.1 m before its plane sees its jambs 136 deg apart)
DOOR_OPPOSITE_COS = math.cos(math.radians(120.0))
# cells: a straight stretch of a simplified path is held to the path's clearance this many
# cells either side of the same share of the stretch (a path and its shortcut part and meet
# again unevenly)
SIMPLIFY_NEAR_CELLS = 4
_STEPS = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]
# m along the path from PICO whose direction says where a route sets off (FollowRoute
# aims past waypoints nearer than its pass radius)
SET_OFF_M = 0.4
# s: braking and accelerating the turn of a route that sets off behind PICO; ...
TURN_START_S = 0.5
# ... such a route turns in place (the base translates only toward the laser's seen cone,
# ``drive_to_setpoint``) by its bearing beyond the cone for this many s per rad: a frontier
# is chosen by the time to reach it, this turn included, as metres at full speed (nearest
# by path length alone, the next frontier behind PICO cost ~1 s standing and turning after
# each frontier ahead, generated maps 7000-7029: 0.11 of the exploration's time over
# the tour bound)
TURN_S_PER_RAD = 1.0 / MAX_ROTATION
# of the path cost from where the tour ends (``nearest_group``'s ``home``): a frontier that
# much nearer the end counts as that much farther now. Of two frontiers A and B, A first
# (then B, then home) is the shorter tour exactly when cost(A) - home(A) < cost(B) - home(B):
# weight 1 for two frontiers; less, as more appear on the way (course-style generated map
# 8400: the time until the search over the tour bound 1.76 -> 1.72)
HOME_WEIGHT = 0.5


@dataclass(frozen=True)
class GridPlannerParams:
    # m: the disc (0.2 m) and 0.035 m of margin: a 0.6 m passage leaves 0.3 m at its middle
    min_clearance: float = ROBOT_RADIUS + 0.035
    # m: below this clearance a step costs more (the safety distance beyond the disc) ...
    preferred_clearance: float = ROBOT_RADIUS + 0.35
    # ... up to (1 + this) times its length at min_clearance
    clearance_weight: float = 4.0
    # m: a start this far from a drivable cell is still planned from (the nearest one)
    snap_distance: float = 0.5
    # m: cells less clear than min_clearance but this clear are drivable at tight_weight
    # times the cost: a 0.5 m door (the rules' narrowest) measures 0.21-0.25 m at its middle
    # on the grid (occupied cells stand up to half a cell's diagonal, 3.5 cm, inside the
    # opening, and a grid turned to the walls notches its jambs; the smallest bundled map,
    # 17 deg off: 0.22 m), and the disc is 0.2 m
    tight_clearance: float = ROBOT_RADIUS
    # ... so that a path takes a tight passage only when no comfortable one is near: about
    # 0.3 m of a 0.5 m door then costs as much as a 10 m detour
    tight_weight: float = 10.0
    # m: a path less clear than this passes a narrow opening (under about 1 m: a door,
    # 0.5-1 m by the rules, however the grid measures it) straight through its middle along
    # its normal (``waypoints``): a 0.8 m door leaves 0.2 m to each jamb at its middle, and
    # the safety distance is 0.15 m (cut at a slant, as the grid's ridge leads into a door
    # from a hallway, the default map's doors were passed 0.13 m from a jamb)
    narrow_clearance: float = ROBOT_RADIUS + 0.3


@dataclass(frozen=True, eq=False)
class CostField:
    """Dijkstra from the robot over one grid window."""

    frame: GridFrame
    window: Window
    clearance: FloatArray  # (h, w) m to the nearest occupied or unknown cell
    drivable: np.ndarray  # (h, w) bool
    cost: FloatArray  # (h, w) path cost from the start (inf where unreachable)
    previous: np.ndarray  # (h, w) int: flat index of the previous cell (-1: none)
    start: tuple[int, int]  # window (row, col) the search began at
    occupied: np.ndarray  # (h, w) bool: the window's occupied cells

    def world(self, r: np.ndarray, c: np.ndarray) -> FloatArray:
        rr, cc = self.window.to_full(r, c)
        return self.frame.centre(rr, cc)

    def cell_of(self, xy: FloatArray) -> tuple[int, int] | None:
        r, c = self.frame.cells(np.asarray(xy, dtype=float).reshape(1, 2))
        r0, c0 = int(r[0]) - self.window.rows.start, int(c[0]) - self.window.cols.start
        h, w = self.cost.shape
        return (r0, c0) if 0 <= r0 < h and 0 <= c0 < w else None


def clearance_of(state: np.ndarray, resolution: float) -> FloatArray:
    """Distance (m) from each cell to the nearest occupied or unknown cell."""
    blocked = state != FREE
    return np.asarray(ndimage.distance_transform_edt(~blocked) * resolution)


def cost_field(
    state: np.ndarray,
    frame: GridFrame,
    window: Window,
    start_xy: FloatArray,
    params: GridPlannerParams = GridPlannerParams(),
) -> CostField | None:
    """Path costs from ``start_xy`` over the window (None when no drivable cell is near)."""
    sub = state[window.rows, window.cols]
    res = frame.resolution
    clear = clearance_of(sub, res)
    drivable = (sub == FREE) & (clear >= min(params.tight_clearance, params.min_clearance))
    h, w = sub.shape
    r, c = frame.cells(np.asarray(start_xy, dtype=float).reshape(1, 2))
    r0, c0 = int(r[0]) - window.rows.start, int(c[0]) - window.cols.start
    cand = np.argwhere(drivable)
    if len(cand) == 0:
        return None
    d = np.hypot(cand[:, 0] - r0, cand[:, 1] - c0) * res
    k = int(np.argmin(d))
    if d[k] > params.snap_distance:
        return None
    sr, sc = int(cand[k, 0]), int(cand[k, 1])
    index = np.full((h, w), -1, dtype=np.int64)
    index[drivable] = np.arange(int(drivable.sum()))
    pref = params.preferred_clearance
    penalty = 1.0 + params.clearance_weight * np.clip((pref - clear) / pref, 0.0, 1.0)
    penalty = np.where(clear < params.min_clearance, params.tight_weight * penalty, penalty)
    src, dst, wt = [], [], []
    for dr, dc in _STEPS:
        a = drivable[max(0, -dr) : h - max(0, dr), max(0, -dc) : w - max(0, dc)]
        b = drivable[max(0, dr) : h - max(0, -dr), max(0, dc) : w - max(0, -dc)]
        ok = a & b
        ia = index[max(0, -dr) : h - max(0, dr), max(0, -dc) : w - max(0, dc)][ok]
        ib = index[max(0, dr) : h - max(0, -dr), max(0, dc) : w - max(0, -dc)][ok]
        pa = penalty[max(0, -dr) : h - max(0, dr), max(0, -dc) : w - max(0, dc)][ok]
        pb = penalty[max(0, dr) : h - max(0, -dr), max(0, dc) : w - max(0, -dc)][ok]
        src.append(ia)
        dst.append(ib)
        wt.append(res * math.hypot(dr, dc) * 0.5 * (pa + pb))
    n = int(drivable.sum())
    graph = sparse.csr_matrix(
        (np.concatenate(wt), (np.concatenate(src), np.concatenate(dst))), shape=(n, n)
    )
    dist, pred = dijkstra(graph, indices=int(index[sr, sc]), return_predecessors=True)
    cost = np.full((h, w), np.inf)
    cost[drivable] = dist
    cells = np.argwhere(drivable)
    flat_of = cells[:, 0] * w + cells[:, 1]
    previous = np.full((h, w), -1, dtype=np.int64)
    has = pred >= 0
    previous[drivable] = np.where(has, flat_of[np.maximum(pred, 0)], -1)
    return CostField(frame, window, clear, drivable, cost, previous, (sr, sc), sub == OCCUPIED)


def path_to(field: CostField, goal: tuple[int, int]) -> list[tuple[int, int]]:
    """Window cells from the start to ``goal`` (empty when unreachable)."""
    if not np.isfinite(field.cost[goal]):
        return []
    w = field.cost.shape[1]
    out = [goal]
    cur = goal[0] * w + goal[1]
    start = field.start[0] * w + field.start[1]
    while cur != start:
        cur = int(field.previous.reshape(-1)[cur])
        if cur < 0:
            return []
        out.append((cur // w, cur % w))
    return out[::-1]


def _line_cells(a: tuple[int, int], b: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    n = max(abs(b[0] - a[0]), abs(b[1] - a[1])) * 2 + 1
    t = np.linspace(0.0, 1.0, n)
    r = np.rint(a[0] + t * (b[0] - a[0])).astype(np.int64)
    c = np.rint(a[1] + t * (b[1] - a[1])).astype(np.int64)
    return r, c


def simplify(
    field: CostField, cells: list[tuple[int, int]], params: GridPlannerParams = GridPlannerParams()
) -> list[tuple[int, int]]:
    """Waypoint cells along ``cells`` by line of sight, never less clear than the path
    *where it runs*: each point of a straight stretch at least as clear as the path's
    cells near the same share of the stretch (within ``SIMPLIFY_NEAR_CELLS``), up to
    ``preferred_clearance``. (Held to the least clearance of the whole stretch, a line from
    a door's mouth ran along the wall beside it at the door's clearance, 0.3 m from the
    wall, where the path kept to the hallway's middle: the default map, 0.13 m from a jamb.)"""
    if len(cells) <= 2:
        return cells
    clear = field.clearance
    pref = params.preferred_clearance
    along = np.array([min(float(clear[c]), pref) for c in cells])
    local = ndimage.minimum_filter1d(along, 2 * SIMPLIFY_NEAR_CELLS + 1, mode="nearest")
    out = [cells[0]]
    i = 0
    while i < len(cells) - 1:
        j = i + 1
        k = i + 2
        while k < len(cells):
            r, c = _line_cells(cells[i], cells[k])
            share = np.rint(np.linspace(i, k, len(r))).astype(np.int64)
            if not field.drivable[r, c].all() or (clear[r, c] < local[share] - 1e-9).any():
                break
            j = k
            k += 1
        out.append(cells[j])
        i = j
    return out


def door_line(
    field: CostField, cell: tuple[int, int], heading: FloatArray
) -> tuple[FloatArray, FloatArray] | None:
    """The middle (global, m) and unit normal (along ``heading``) of the narrow opening at
    window ``cell``: between the nearest occupied cell within ``DOOR_PROBE`` and the nearest
    on its other side; None when there are not two such, they stand wider apart than
    ``DOOR_MAX_WIDTH``, or not about opposite each other across the cell (no door)."""
    res = field.frame.resolution
    k = int(math.ceil(DOOR_MAX_WIDTH / res))
    h, w = field.occupied.shape
    r0, r1 = max(cell[0] - k, 0), min(cell[0] + k + 1, h)
    c0, c1 = max(cell[1] - k, 0), min(cell[1] + k + 1, w)
    rr, cc = np.nonzero(field.occupied[r0:r1, c0:c1])
    if len(rr) < 2:
        return None
    d = np.column_stack([cc + c0 - cell[1], rr + r0 - cell[0]]) * res  # (x, y), m
    dist = np.hypot(d[:, 0], d[:, 1])
    first = int(np.argmin(dist))
    if dist[first] > DOOR_PROBE or dist[first] < 1e-9:
        return None
    other = (d @ d[first]) < 0.0
    if not other.any():
        return None
    second = int(np.flatnonzero(other)[np.argmin(dist[other])])
    jamb_a, jamb_b = d[first], d[second]
    if float(np.hypot(*(jamb_b - jamb_a))) > DOOR_MAX_WIDTH:
        return None
    if float(jamb_a @ jamb_b) > DOOR_OPPOSITE_COS * dist[first] * dist[second]:
        return None
    jamb_a, jamb_b = _narrowest_chord(np.asarray(d, dtype=float), jamb_a, jamb_b)
    here = field.world(np.array([cell[0]]), np.array([cell[1]]))[0]
    middle = here + 0.5 * (jamb_a + jamb_b)
    across = (jamb_b - jamb_a) / float(np.hypot(*(jamb_b - jamb_a)))
    normal = np.array([-across[1], across[0]])
    if float(normal @ heading) < 0.0:
        normal = -normal
    return middle, normal


def _narrowest_chord(
    d: FloatArray, jamb_a: FloatArray, jamb_b: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """The ends of the narrowest chord across the opening, the cell (the origin of the
    occupied cells' offsets ``d``, (x, y) m) between them: one within ``JAMB_REFINE`` of
    each of the nearest cells either side (``jamb_a``, ``jamb_b``). Those two are where the
    cell happens to be nearest, a wall cell beside the jamb when the cell lies off the door's
    middle; the narrowest chord is between the jambs' ends, and its normal the door's."""
    near_a = d[np.hypot(*(d - jamb_a).T) <= JAMB_REFINE]
    near_b = d[np.hypot(*(d - jamb_b).T) <= JAMB_REFINE]
    ab = near_b[None, :, :] - near_a[:, None, :]  # (A, B, 2)
    length2 = (ab**2).sum(axis=2)
    # the cell's projection onto the chord lies within it: the chord passes the cell
    t = -(near_a[:, None, :] * ab).sum(axis=2) / np.maximum(length2, 1e-12)
    length2 = np.where((t > 0.0) & (t < 1.0), length2, np.inf)
    shortest = float(np.sqrt(length2.min())) if length2.size else math.inf
    if not math.isfinite(shortest):
        return jamb_a, jamb_b
    # the chords within a cell of the narrowest, averaged: a thick jamb's end is a face,
    # and a grid turned to the walls draws it in steps (the narrowest alone ran 8-10 deg off
    # the normal of a 0.7 m door in 0.1 m walls)
    i, j = np.nonzero(np.sqrt(length2) <= shortest + JAMB_TIE)
    unit = ab[i, j] / np.sqrt(length2[i, j])[:, None]
    across = unit.mean(axis=0)
    across = across / float(np.hypot(*across))
    middle = 0.5 * (near_a[i] + near_b[j]).mean(axis=0)
    return middle - 0.5 * shortest * across, middle + 0.5 * shortest * across


def waypoints(
    field: CostField, goal: tuple[int, int], params: GridPlannerParams = GridPlannerParams()
) -> FloatArray:
    """The simplified path to ``goal`` as global waypoints ``(K, 2)`` (the start excluded).

    Through a narrow stretch (less clear than ``narrow_clearance``: a door) it goes
    straight through the opening's middle along its normal (``door_line``), from
    ``TIGHT_APPROACH`` before it to as far behind, a point every ``DOOR_STEP``: cell by
    cell, the path's ridge wanders a cell (5 cm, the whole margin of a 0.5 m door) and
    meets the door at a slant, and the velocity filter then stops PICO at a jamb (the
    smallest bundled map, seeds 0, 1, 4), or PICO cuts the corner into it from a hallway
    (the default map's 0.8 m doors: 0.13 m from a jamb)."""
    path = path_to(field, goal)
    if not path:
        return np.zeros((0, 2))
    clear = field.clearance
    tight = np.flatnonzero([clear[c] < params.narrow_clearance for c in path])
    out: list[FloatArray] = []
    begin = 0
    res = field.frame.resolution
    span = int(math.ceil(TIGHT_APPROACH / res))
    i = 0
    while i < len(tight):
        j = i
        while j + 1 < len(tight) and tight[j + 1] - tight[j] <= 2:
            j += 1
        lo, hi = int(tight[i]), int(tight[j])
        worst = lo + int(np.argmin([clear[c] for c in path[lo : hi + 1]]))
        a, b = max(lo - span, begin), min(hi + span, len(path) - 1)
        pa = field.world(np.array([path[a][0]]), np.array([path[a][1]]))[0]
        pb = field.world(np.array([path[b][0]]), np.array([path[b][1]]))[0]
        door = door_line(field, path[worst], pb - pa) if b > a else None
        i = j + 1
        if door is None:
            continue
        middle, normal = door
        through = [pa, middle - TIGHT_APPROACH * normal, middle + TIGHT_APPROACH * normal, pb]
        if not _drivable_line(field, through):
            continue  # not a door in a wall (clutter): the path as planned
        out.extend(_cells_world(field, simplify(field, path[begin : a + 1], params)))
        # what of the line PICO is already along (planned again from inside the door, it
        # turned back to the point before it, again and again)
        along = float((pa - middle) @ normal) if a == 0 else -math.inf
        out.extend(middle + t * normal for t in door_steps() if t > along + DOOR_PASSED)
        begin = b
    out.extend(_cells_world(field, simplify(field, path[begin:], params)))
    if len(path) == 1:
        return field.world(np.array([path[0][0]]), np.array([path[0][1]]))
    return np.asarray(out[1:], dtype=float).reshape(-1, 2)  # the start left out


def door_steps() -> FloatArray:
    """Where the points of the line through a door stand along its normal, m from its
    middle: ``TIGHT_APPROACH`` before it to as far behind, ``DOOR_STEP`` apart, the middle
    among them."""
    n = int(math.ceil(TIGHT_APPROACH / DOOR_STEP))
    half = np.linspace(0.0, TIGHT_APPROACH, n + 1)
    return np.concatenate([-half[:0:-1], half])


def _drivable_line(field: CostField, points: list[FloatArray]) -> bool:
    """Whether the polyline of global ``points`` runs over drivable cells of the window only."""
    cells = [field.cell_of(p) for p in points]
    if any(c is None for c in cells):
        return False
    for a, b in zip(cells[:-1], cells[1:], strict=True):
        assert a is not None and b is not None
        r, c = _line_cells(a, b)
        if not field.drivable[r, c].all():
            return False
    return True


def _cells_world(field: CostField, cells: list[tuple[int, int]]) -> list[FloatArray]:
    """Window cells as global points (after a door, the path's cell where the line through
    it rejoins the path is one: left out, the route ran from the line's end straight to the
    next waypoint, along the wall beside the door)."""
    if not cells:
        return []
    rc = np.asarray(cells)
    return list(field.world(rc[:, 0], rc[:, 1]))


def _near_occupied(
    state: np.ndarray, frame: GridFrame, points: FloatArray, clearance: float
) -> tuple[FloatArray, FloatArray, np.ndarray, FloatArray, np.ndarray, np.ndarray]:
    """Samples along a polyline of global ``points`` (one per cell), their unit headings,
    and which cell offsets within ``clearance`` of each are occupied ``(samples, offsets)``,
    with the offsets' lengths (m) and (row, col) steps."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) < 2:
        empty = np.zeros(0)
        return pts, np.zeros((len(pts), 2)), np.zeros((len(pts), 0), bool), empty, empty, empty
    res = frame.resolution
    seg, heading = [], []
    for a, b in zip(pts[:-1], pts[1:], strict=True):
        n = max(int(math.ceil(float(np.hypot(*(b - a))) / res)), 1)
        t = np.linspace(0.0, 1.0, n + 1)[:, None]
        seg.append(a + t * (b - a))
        u = (b - a) / max(float(np.hypot(*(b - a))), 1e-9)
        heading.append(np.repeat(u[None, :], n + 1, axis=0))
    samples, along = np.vstack(seg), np.vstack(heading)
    reach = int(math.ceil(clearance / res))
    r, c = frame.cells(samples)
    occ = state == OCCUPIED
    offs = np.arange(-reach, reach + 1)
    dr, dc = np.meshgrid(offs, offs, indexing="ij")
    disc = (dr**2 + dc**2) * res * res < clearance**2
    dr, dc = dr[disc], dc[disc]
    rr = r[:, None] + dr[None, :]
    cc = c[:, None] + dc[None, :]
    ok = frame.inside(rr.ravel(), cc.ravel()).reshape(rr.shape)
    hit = np.zeros(rr.shape, dtype=bool)
    hit[ok] = occ[rr[ok], cc[ok]]
    return samples, along, hit, res * np.hypot(dr, dc), dr, dc


def _sides(
    state: np.ndarray, frame: GridFrame, points: FloatArray, clearance: float
) -> tuple[FloatArray, np.ndarray, np.ndarray]:
    """Samples along a polyline of global ``points`` (one per cell), and for each whether an
    occupied cell lies closer than ``clearance`` to it on its left, and on its right (or
    on the line: both)."""
    samples, along, hit, _, dr, dc = _near_occupied(state, frame, points, clearance)
    if not hit.size:
        none = np.zeros(len(samples), dtype=bool)
        return samples, none, none
    # the side of each offset (x along columns, y along rows): the cross product's sign
    cross = along[:, 0:1] * dr[None, :] - along[:, 1:2] * dc[None, :]
    left = (hit & (cross >= 0.0)).any(axis=1)
    right = (hit & (cross <= 0.0)).any(axis=1)
    return samples, left, right


def path_blocked(
    state: np.ndarray,
    frame: GridFrame,
    points: FloatArray,
    min_clearance: float,
) -> bool:
    """Whether a polyline of global ``points`` now runs closer than ``min_clearance`` to an
    occupied cell (clutter seen since it was planned)."""
    _, _, hit, _, _, _ = _near_occupied(state, frame, points, min_clearance)
    return bool(hit.any())


def clearance_along(state: np.ndarray, frame: GridFrame, points: FloatArray, reach: float) -> float:
    """The smallest distance (m) from a polyline of global ``points`` to an occupied cell's
    centre, up to ``reach`` (inf when none is that near)."""
    _, _, hit, dist, _, _ = _near_occupied(state, frame, points, reach)
    near = hit.any(axis=0)
    return float(dist[near].min()) if near.any() else math.inf


def narrow_points(
    state: np.ndarray, frame: GridFrame, points: FloatArray, half_width: float
) -> FloatArray:
    """The samples of a polyline of global ``points`` with an occupied cell closer than
    ``half_width`` on *both* sides (a narrow opening, not a wall beside the way), ``(K, 2)``."""
    samples, left, right = _sides(state, frame, points, half_width)
    return np.asarray(samples[left & right]).reshape(-1, 2)


def route_ahead(here: np.ndarray, waypoints: np.ndarray, skip: float) -> np.ndarray:
    """The polyline from ``here`` through ``waypoints``, less its first ``skip`` m."""
    line = np.vstack([here.reshape(1, 2), waypoints.reshape(-1, 2)])
    left = skip
    for k in range(len(line) - 1):
        step = float(np.hypot(*(line[k + 1] - line[k])))
        if step > left:
            start = line[k] + (line[k + 1] - line[k]) * (left / step)
            return np.vstack([start, line[k + 1 :]])
        left -= step
    return line[-1:]


def turn_penalty(field: CostField, cell: tuple[int, int], heading: float) -> float:
    """Metres at full speed that the route to window ``cell`` loses turning in place before
    it sets off: its direction ``SET_OFF_M`` along the path from PICO, beyond the cone the
    base translates toward (0 inside it)."""
    path = path_to(field, cell)
    if len(path) < 2:
        return 0.0
    res = field.frame.resolution
    steps = np.hypot(*np.diff(np.asarray(path, dtype=float), axis=0).T) * res
    along = np.cumsum(steps)
    k = min(int(np.searchsorted(along, SET_OFF_M)), len(path) - 2) + 1
    xy = field.world(np.array([path[0][0], path[k][0]]), np.array([path[0][1], path[k][1]]))
    d = xy[1] - xy[0]
    if float(np.hypot(*d)) < 1e-9:
        return 0.0
    bearing = abs(wrap_angle(math.atan2(float(d[1]), float(d[0])) - heading))
    beyond = bearing - (MAX_SEEN_BEARING - TURN_IN_MARGIN)
    if beyond <= 0.0:
        return 0.0
    return MAX_TRANSLATION * (TURN_START_S + beyond * TURN_S_PER_RAD)


def nearest_group(
    field: CostField,
    group_of: np.ndarray,
    near_any: np.ndarray,
    groups: np.ndarray,
    heading: float | None,
    home: CostField | None = None,
    home_weight: float = HOME_WEIGHT,
) -> int:
    """The frontier group (label) looked at soonest: the least path cost to a cell near it
    (``group_of``: each window cell's nearest frontier group), plus, given ``heading``,
    the ``turn_penalty`` of setting off there; given ``home`` (the path costs from where
    the tour ends, over the same window), less ``home_weight`` times the cost from there
    (``HOME_WEIGHT``: of two frontiers, the one nearer home is on the way back)."""
    cost = np.where(near_any, field.cost, np.inf).reshape(-1)
    back = np.zeros_like(cost)
    if home is not None and home.cost.shape == field.cost.shape:
        from_home = home.cost.reshape(-1)
        back = home_weight * np.where(np.isfinite(from_home), from_home, 0.0)
    if heading is None and home is None:
        k = int(np.argmin(cost))
        return int(group_of.reshape(-1)[k])
    flat = group_of.reshape(-1)
    best, best_score = 0, math.inf
    w = field.cost.shape[1]
    for g in groups:
        k = int(np.argmin(np.where(flat == g, cost, np.inf)))
        if not np.isfinite(cost[k]):
            continue
        turn = 0.0 if heading is None else turn_penalty(field, (k // w, k % w), heading)
        score = float(cost[k]) + turn - float(back[k])
        if score < best_score:
            best, best_score = int(g), score
    return best
