"""Checks of a loaded map as a whole, beyond its file's shape (``specs/map-format.md``,
"What a loader must refuse"): at least one wall, no zero-length wall, every coordinate
finite and within ``MAX_COORD_M``, and the start inside the building.

"Inside the building" is judged by casting ``ENCLOSURE_RAYS`` rays from the start in equally
spaced directions: it is inside when more than half of them hit a wall or an object. Seen
from any point outside the convex hull of the walls, the walls lie within an angle of less
than 180 degrees, so at most half of the rays can hit them; a start in a room, a hallway or
a room with one exit corridor (open only down the corridor) sees walls almost all round. The test
needs no closed outline, so it suits rasters, EMC JSON maps and hand-drawn maps alike.
"""

from __future__ import annotations

import numpy as np

from pico_bt.core.io import FloatArray
from pico_bt.core.limits import MAX_COORD_M
from pico_bt.core.problems import Problem
from pico_bt.core.yaml_source import LineIndex

# rays cast from the start: 1 degree apart
ENCLOSURE_RAYS = 360
# more than this share of them must hit something (a point outside the walls' convex hull
# sees them in fewer than half of all directions)
ENCLOSED_SHARE = 0.5
# m: a wall shorter than this has no length (invisible to the laser, yet a collision shape)
MIN_WALL_LENGTH_M = 1e-6
# segments per block of the ray cast (bounds its memory to ~3 MB a block)
_RAY_BLOCK = 1024


def wall_problems(walls: FloatArray, index: LineIndex, key: str = "walls") -> list[Problem]:
    """No wall at all, non-finite or out-of-range coordinates, zero-length walls."""
    if len(walls) == 0:
        return [
            index.problem(
                (key,),
                "the map has no wall at all: a robot in it would see nothing and could drive "
                "off for ever; give at least one wall",
            )
        ]
    problems = []
    bad = ~np.isfinite(walls).all(axis=1) | (np.abs(walls) > MAX_COORD_M).any(axis=1)
    for k in np.flatnonzero(bad)[:5]:
        problems.append(
            index.problem(
                (key,),
                f"wall segment {k} {walls[k].tolist()} has a coordinate that is not finite or "
                f"beyond +-{MAX_COORD_M:g} m",
            )
        )
    if problems:
        return problems
    length = np.hypot(walls[:, 2] - walls[:, 0], walls[:, 3] - walls[:, 1])
    for k in np.flatnonzero(length < MIN_WALL_LENGTH_M)[:5]:
        problems.append(
            index.problem(
                (key,),
                f"wall segment {k} from {walls[k, :2].tolist()} to {walls[k, 2:].tolist()} has "
                "zero length: the laser cannot see it, yet the robot would collide with it",
            )
        )
    return problems


def polyline_problems(
    polylines: list[list[tuple[float, float]]], index: LineIndex
) -> list[Problem]:
    """Zero-length pieces of vector-map wall polylines, at their vertex (with its line)."""
    problems = []
    for i, line in enumerate(polylines):
        for j in range(1, len(line)):
            (x1, y1), (x2, y2) = line[j - 1], line[j]
            if abs(x2 - x1) < MIN_WALL_LENGTH_M and abs(y2 - y1) < MIN_WALL_LENGTH_M:
                problems.append(
                    index.problem(
                        ("walls", i, j),
                        f"zero-length wall: vertex {j} repeats vertex {j - 1} [{x1}, {y1}]: the "
                        "laser cannot see it, yet the robot would collide with it; remove one",
                    )
                )
    return problems


def enclosed_share(x: float, y: float, segs: FloatArray, rays: int = ENCLOSURE_RAYS) -> float:
    """The share of ``rays`` equally spaced rays from (x, y) that hit a segment of ``segs``."""
    if len(segs) == 0:
        return 0.0
    angles = np.arange(rays) * (2.0 * np.pi / rays)
    d = np.column_stack([np.cos(angles), np.sin(angles)])  # (R, 2)
    hit = np.zeros(rays, dtype=bool)
    for k in range(0, len(segs), _RAY_BLOCK):
        s = segs[k : k + _RAY_BLOCK]
        a = s[:, 0:2] - np.array([x, y])  # (M, 2): from the start to each segment's first end
        e = s[:, 2:4] - s[:, 0:2]  # (M, 2)
        denom = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]  # (R, M)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (a[None, :, 0] * e[None, :, 1] - a[None, :, 1] * e[None, :, 0]) / denom
            u = (a[None, :, 0] * d[:, None, 1] - a[None, :, 1] * d[:, None, 0]) / denom
        ok = (denom != 0) & (t > 0) & (u >= 0) & (u <= 1)
        hit |= ok.any(axis=1)
    return float(hit.mean())


def start_problems(x: float, y: float, segs: FloatArray, index: LineIndex) -> list[Problem]:
    """The start must be inside the building (see the module docstring)."""
    share = enclosed_share(x, y, segs)
    if share > ENCLOSED_SHARE:
        return []
    return [
        index.problem(
            ("start",),
            f"start pose ({x:g}, {y:g}) is outside the building: walls lie in only "
            f"{share:.0%} of the directions from it (inside, they lie in more than "
            f"{ENCLOSED_SHARE:.0%}); move the start inside the walls",
        )
    ]
