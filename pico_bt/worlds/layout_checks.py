"""Geometry checks that generated maps share: walls, openings, enclosure, double walls.

Pure numpy functions on a map document's plain data (``specs/map-format.md``): a mission's
map generator draws a map, then re-derives its challenge rules from the geometry alone with
these, so tests check the maps, not the generator's bookkeeping
(``pico_bt.missions.<name>.map_rules``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from pico_bt.core.io import FloatArray

# --- the course's rules for openings and what a fair map needs (specs/mission.md) ------------
OPENING_WIDTH_RULE_M = (0.5, 1.5)  # doors and exits: the course's rule
JAMB_WALL_M = 0.3  # wall kept beside each jamb (door away from corners) so jambs are detectable
DOUBLE_WALL_GAP_M = 0.3  # parallel walls closer than this look like one wall to the laser

# --- tolerances of the checks ----------------------------------------------------------------
# check_generated tolerances
ON_WALL_TOL_M = 1e-3  # a point this close to a wall is on it (coordinates are rounded)
SAMPLE_STEP_M = 0.05  # spacing of the points that test wall coverage
ANGLE_TOL_RAD = math.radians(0.5)  # on top of the rule, for rounding
PARALLEL_TOL_RAD = math.radians(5.0)  # walls this close in angle are parallel (double walls)

BoolArray = npt.NDArray[np.bool_]


def round_to(v: float, digits: int) -> float:
    """``v`` rounded, without a negative zero (it would print as -0.0)."""
    return round(float(v), digits) + 0.0


def polyline_segs(line: npt.ArrayLike) -> FloatArray:
    p = np.asarray(line, dtype=float)
    return np.hstack([p[:-1], p[1:]])


def loop_segs(poly: npt.ArrayLike) -> FloatArray:
    p = np.asarray(poly, dtype=float)
    return np.hstack([p, np.roll(p, -1, axis=0)])


def wall_segs(doc: dict[str, Any]) -> FloatArray:
    return np.vstack([polyline_segs(w) for w in doc["walls"]])


def dist_to_segs(pts: FloatArray, segs: FloatArray) -> FloatArray:
    """Distances ``(K, N)`` from points ``(K, 2)`` to segments ``(N, 4)``."""
    a = segs[None, :, 0:2]
    d = segs[None, :, 2:4] - a
    len2 = np.maximum(np.einsum("knj,knj->kn", d, d), 1e-18)
    rel = pts[:, None, :] - a
    t = np.clip(np.einsum("knj,knj->kn", rel, d) / len2, 0.0, 1.0)
    return np.asarray(np.linalg.norm(rel - d * t[..., None], axis=2))


def samples(a: npt.ArrayLike, b: npt.ArrayLike, *, trim: float = 0.0) -> FloatArray:
    """Points every SAMPLE_STEP_M along a..b, leaving ``trim`` metres free at both ends."""
    pa, pb = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    ell = float(np.linalg.norm(pb - pa))
    if ell <= 2 * trim:
        return np.zeros((0, 2))
    n = max(2, math.ceil((ell - 2 * trim) / SAMPLE_STEP_M) + 1)
    s = np.linspace(trim, ell - trim, n) / ell
    return np.asarray(pa + (pb - pa) * s[:, None])


def on_walls(pts: FloatArray, segs: FloatArray) -> BoolArray:
    """Which points lie on one of the segments."""
    if len(segs) == 0 or len(pts) == 0:
        return np.zeros(len(pts), dtype=bool)
    return np.asarray(dist_to_segs(pts, segs).min(axis=1) <= ON_WALL_TOL_M)


def double_walls(walls: FloatArray) -> list[str]:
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


def cross(a: FloatArray, b: FloatArray) -> float:
    """z of the cross product of two 2-vectors."""
    return float(a[0] * b[1] - a[1] * b[0])


def side_lengths(poly: FloatArray) -> FloatArray:
    return np.asarray(np.linalg.norm(np.roll(poly, -1, axis=0) - poly, axis=1))


def interior_angles(poly: FloatArray) -> FloatArray:
    prev = np.roll(poly, 1, axis=0) - poly
    nxt = np.roll(poly, -1, axis=0) - poly
    cos = np.einsum("ij,ij->i", prev, nxt) / (
        np.linalg.norm(prev, axis=1) * np.linalg.norm(nxt, axis=1)
    )
    return np.asarray(np.arccos(np.clip(cos, -1.0, 1.0)))


def check_openings(doors: Sequence[npt.ArrayLike], walls: FloatArray, what: str) -> list[str]:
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
        opening = samples(a, b, trim=0.01)
        jambs = [samples(e + s * u * 0.01, e + s * u * JAMB_WALL_M) for e, s in ((a, -1), (b, 1))]
        on = on_walls(np.vstack([opening, *jambs]), walls)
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


def check_enclosed(
    poly: npt.ArrayLike, doors: FloatArray, walls: FloatArray, what: str
) -> list[str]:
    """Every edge of ``poly`` is wall or door: nothing leaks."""
    pts = np.vstack([samples(s[0:2], s[2:4]) for s in loop_segs(poly)])
    covered = on_walls(pts, np.vstack([walls, doors.reshape(-1, 4)]))
    if covered.all():
        return []
    gap = pts[~covered][0]
    return [f"{what} is open at {np.round(gap, 3).tolist()} (no wall, no door)"]
