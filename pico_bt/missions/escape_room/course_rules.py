"""The rules of a course-style escape room, checked on its document as the robot meets it.

``check_course_room`` re-derives the style's promises (``course``) from the annotations and
the picture alone (``image``: a uint8 array, or the PNG beside a sidecar), not from the
generator's bookkeeping:

* the room: a quadrilateral with sides of 3-8 m and corners at most 8 degrees off square;
* the exit: one gap in one wall, 0.5-1.0 m free, either 0.3 m from the corners or flush
  with a side wall; its corridor square to the wall within 8 degrees, walled on both sides,
  open at its far end, with the finish line more than 3 m in and 0.5-1 m before the end;
* the picture: the room is closed except through the corridor (its free space, cut across
  the corridor, does not reach the picture's edge), the passage is as wide as drawn (to a
  pixel) and free, clutter in the room comes in pieces no bigger than a cabinet, and the
  start is 0.5 m from every wall pixel;
* solvable: a free path for the robot disc from the start to wholly past the finish line,
  keeping the team's 0.15 m from every wall pixel in the room, where the rules promise it,
  and the disc itself (plus a centimetre) in front of the mouth and in the corridor, which
  may be as narrow as 0.5 m (``free_path``).

Pixels: 255 is free, anything darker is wall (the heightmap loader's rule); the EMC frame
(image centre = origin, image-up = +x, image-left = +y). Clearances come from the Euclidean
distance transform of the free pixels, less ``PIXEL_REACH`` of a pixel (the nearest wall
pixel's square reaches at most that far toward a pixel centre beyond its own centre's
distance): a pixel's clearance is never overstated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from pico_bt.core.io import ROBOT_RADIUS, FloatArray
from pico_bt.missions.escape_room.course import (
    BEYOND_FINISH_RULE_M,
    CLUTTER_BOX_M,
    CORNER_RULE_RAD,
    CORRIDOR_SKEW_RULE_RAD,
    EXIT_WIDTH_RULE_M,
    FINISH_DEPTH_MIN_M,
    MOUTH_ZONE_M,
    SIDE_RULE_M,
    START_CLEARANCE_M,
)
from pico_bt.worlds.layout_checks import (
    JAMB_WALL_M,
    interior_angles,
    loop_segs,
    on_walls,
    side_lengths,
)
from pico_bt.worlds.maps import point_in_polygon
from pico_bt.worlds.raster import FREE, Frame, mask_of_polygon

SAFETY_M = 0.15  # the team's clearance to walls, promised in the room
SQUEEZE_M = 0.01  # the disc's clearance in front of the mouth and in the corridor
PIXEL_REACH = math.sqrt(0.5)  # px: half a pixel's diagonal (see the module docstring)
TOL_M = 1e-3  # coordinates are rounded to 0.1 mm
WIDTH_PX_TOL = 2.5  # the passage may differ from its drawn width by this many px
CLUTTER_INSET_M = 0.15  # clutter is looked for this far inside the room's faces
WALL_PROBE_PX = 2  # a corridor side has a wall pixel within this many px of it
CUT_PX = 2  # thickness of the cut across the corridor for the enclosure test


@dataclass(frozen=True)
class Picture:
    """A course room's picture: wall pixels, their frame and the free pixels' clearance."""

    wall: npt.NDArray[np.bool_]
    frame: Frame
    clearance: FloatArray  # m, from each pixel centre to the nearest wall pixel (0 on walls)

    @staticmethod
    def of(image: npt.NDArray[np.uint8], resolution: float) -> Picture:
        wall = np.asarray(image) < FREE
        h, w = wall.shape
        edt = np.asarray(ndimage.distance_transform_edt(~wall), dtype=float)
        clearance = np.where(wall, 0.0, np.maximum(edt - PIXEL_REACH, 0.0) * resolution)
        return Picture(wall, Frame(h, w, resolution), clearance)

    def at(self, pts: FloatArray) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """Row and column indices of world points ``(N, 2)`` (clipped to the picture)."""
        p = np.asarray(pts, dtype=float).reshape(-1, 2)
        f = self.frame
        rows = np.floor(f.h / 2 - p[:, 0] / f.resolution).astype(np.int64)
        cols = np.floor(f.w / 2 - p[:, 1] / f.resolution).astype(np.int64)
        return np.clip(rows, 0, f.h - 1), np.clip(cols, 0, f.w - 1)


BOX_TURNS = np.radians(np.arange(0.0, 90.0, 1.0))  # the box orientations tried, 1 deg apart


def _box_side_px(rows: npt.NDArray[np.int64], cols: npt.NDArray[np.int64]) -> float:
    """The side (px) of the smallest square box, at any orientation (1 deg steps), that
    holds the pixels: a cabinet's size whichever way the map is turned. Image-aligned (the
    first orientation) it is the pixel span, max(rows, columns)."""
    r = rows.astype(float)[:, None]
    c = cols.astype(float)[:, None]
    u = r * np.cos(BOX_TURNS) + c * np.sin(BOX_TURNS)
    v = -r * np.sin(BOX_TURNS) + c * np.cos(BOX_TURNS)
    spans = np.maximum(np.ptp(u, axis=0), np.ptp(v, axis=0)) + 1.0
    return float(spans.min())


def _unit(v: FloatArray) -> FloatArray:
    return np.asarray(v / np.linalg.norm(v), dtype=float)


def _line(a: FloatArray, b: FloatArray, step: float) -> FloatArray:
    n = max(2, math.ceil(float(np.linalg.norm(b - a)) / step) + 1)
    s = np.linspace(0.0, 1.0, n)[:, None]
    return np.asarray(a + (b - a) * s)


def _beyond(pts_x: FloatArray, pts_y: FloatArray, finish: FloatArray, start: FloatArray) -> Any:
    """Signed distance of points past the finish line, on the side away from the start."""
    a, b = finish
    t = _unit(b - a)
    n = np.array([-t[1], t[0]])
    if float((start - a) @ n) > 0:
        n = -n
    return (pts_x - a[0]) * n[0] + (pts_y - a[1]) * n[1]


def free_path(
    pic: Picture,
    start: FloatArray,
    finish: FloatArray,
    relaxed: npt.NDArray[np.bool_],
    safety: float = SAFETY_M,
) -> bool:
    """Whether the robot disc can go from ``start`` to wholly past the ``finish`` line on the
    picture, keeping ``safety`` from every wall pixel, and only ``SQUEEZE_M`` where
    ``relaxed`` (in front of the mouth and in the corridor)."""
    need = np.where(relaxed, ROBOT_RADIUS + SQUEEZE_M, ROBOT_RADIUS + safety)
    passable = pic.clearance >= need
    labels, _ = ndimage.label(passable)  # four-connected
    r, c = pic.at(start)
    mine = int(labels[r[0], c[0]])
    if mine == 0:
        return False
    xs, ys = pic.frame.centres()
    past = _beyond(xs, ys, finish, start) >= ROBOT_RADIUS
    return bool((past & (labels == mine)).any())


def _room_rules(poly: FloatArray) -> list[str]:
    problems = []
    if len(poly) != 4:
        return ["the room is not a quadrilateral"]
    sides = side_lengths(poly)
    lo, hi = SIDE_RULE_M
    if sides.min() < lo - TOL_M or sides.max() > hi + TOL_M:
        problems.append(f"room sides {np.round(sides, 3).tolist()} m, outside {lo}-{hi} m")
    bend = float(np.abs(interior_angles(poly) - math.pi / 2).max())
    if bend > CORNER_RULE_RAD + 1e-6:
        problems.append(f"a room corner is {math.degrees(bend):.1f} deg off square")
    return problems


def _exit_rules(
    poly: FloatArray, door: FloatArray, cor: FloatArray, finish: FloatArray
) -> tuple[list[str], float]:
    """Problems of the exit, its corridor and the finish line; and the free width (m)."""
    problems: list[str] = []
    g1, g2 = door
    edges = loop_segs(poly)
    host = [k for k, e in enumerate(edges) if on_walls(door, e[None, :]).all()]
    if len(host) != 1:
        return ["the exit does not lie in one wall of the room"], 0.0
    e = edges[host[0]]
    u = _unit(e[2:4] - e[0:2])
    out = np.array([u[1], -u[0]])
    if not (np.allclose(cor[0], g1, atol=TOL_M) and np.allclose(cor[3], g2, atol=TOL_M)):
        return ["the corridor polygon must be [exit start, far, far, exit end]"], 0.0
    d1, d2 = _unit(cor[1] - cor[0]), _unit(cor[2] - cor[3])
    for d in (d1, d2):
        skew = math.acos(float(np.clip(d @ out, -1.0, 1.0)))
        if skew > CORRIDOR_SKEW_RULE_RAD + 1e-6:
            problems.append(f"a corridor wall is {math.degrees(skew):.1f} deg off square")
    if abs(float(d1[0] * d2[1] - d1[1] * d2[0])) > 1e-3:
        problems.append("the corridor's walls are not parallel")
    across = np.array([-d1[1], d1[0]])
    width = abs(float((g2 - g1) @ across))
    lo, hi = EXIT_WIDTH_RULE_M
    if not lo - TOL_M <= width <= hi + TOL_M:
        problems.append(f"the exit is {width:.3f} m wide, outside {lo}-{hi} m")
    # beside each jamb: the wall goes on for 0.3 m, or the jamb is a room corner (flush)
    for jamb in (g1, g2):
        corner = float(np.linalg.norm(poly - jamb, axis=1).min())
        if TOL_M < corner < JAMB_WALL_M - TOL_M:
            problems.append(
                f"the exit's jamb {np.round(jamb, 3).tolist()} is {corner:.3f} m from a room "
                f"corner: neither flush with the side wall nor {JAMB_WALL_M} m from it"
            )
    # the finish line across the corridor, more than 3 m in, 0.5-1 m before its end
    sides = np.array([[*cor[0], *cor[1]], [*cor[3], *cor[2]]])
    if not (on_walls(finish[0:1], sides[0:1]).all() and on_walls(finish[1:2], sides[1:2]).all()):
        problems.append("the finish line does not run from one corridor wall to the other")
    depth = float((finish.mean(axis=0) - g1) @ out)
    if depth <= FINISH_DEPTH_MIN_M:
        problems.append(f"the finish line is {depth:.3f} m into the corridor, not more than 3 m")
    for a, b, f in ((cor[0], cor[1], finish[0]), (cor[3], cor[2], finish[1])):
        beyond = float(np.linalg.norm(b - a) - np.linalg.norm(f - a))
        blo, bhi = BEYOND_FINISH_RULE_M
        if not blo - TOL_M <= beyond <= bhi + TOL_M:
            problems.append(
                f"the corridor runs {beyond:.3f} m past the finish line, not {blo}-{bhi}"
            )
    return problems, width


def _picture_rules(
    pic: Picture, poly: FloatArray, cor: FloatArray, finish: FloatArray, width: float,
    start: FloatArray,
) -> list[str]:  # fmt: skip
    problems: list[str] = []
    res = pic.frame.resolution
    g1, e1, e2, g2 = cor
    d = _unit(e1 - g1)
    across = _unit(g2 - g1 - ((g2 - g1) @ d) * d)  # from g1's side toward g2's
    # the passage: free, and as wide as drawn, from the mouth to the far end
    inner = (
        mask_of_polygon(
            pic.frame,
            np.array(
                [
                    g1 + across * 2 * res,
                    e1 + across * 2 * res,
                    e2 - across * 2 * res,
                    g2 - across * 2 * res,
                ]
            ),
        )  # fmt: skip
        & ~mask_of_polygon(pic.frame, np.array([e1, e1 + d, e2 + d, e2]))
    )
    if (pic.wall & inner).any():
        problems.append("there is wall inside the corridor's passage")
    centre = _line(0.5 * (g1 + g2), 0.5 * (e1 + e2), res)
    r, c = pic.at(centre)
    narrowest = 2 * float(pic.clearance[r, c].min())
    if narrowest < width - WIDTH_PX_TOL * res * 2:
        problems.append(f"the passage is {narrowest:.3f} m wide somewhere; drawn {width:.3f} m")
    # the corridor's walls: a wall pixel next to each side, all along it
    for a, b, away in ((g1, e1, -across), (g2, e2, across)):
        rr, cc = pic.at(_line(a + d * 0.05, b - d * 0.05, res) + away * res)
        if (pic.clearance[rr, cc] > WALL_PROBE_PX * res).any():
            problems.append("a corridor side has no wall somewhere")
    # open at the far end: free across the corridor's end and 0.3 m beyond
    for k in range(0, 12):
        rr, cc = pic.at(_line(e1 + across * 2 * res, e2 - across * 2 * res, res) + d * k * res)
        if pic.wall[rr, cc].any():
            problems.append("the corridor is not open at its far end")
            break
    # closed: cut across the corridor at the finish line; the start's free space stays inside
    free = ~pic.wall
    xs, ys = pic.frame.centres()
    a, b = finish
    t = _unit(b - a)
    off = (xs - a[0]) * (-t[1]) + (ys - a[1]) * t[0]
    along = (xs - a[0]) * t[0] + (ys - a[1]) * t[1]
    cut = (np.abs(off) <= CUT_PX * res) & (along >= -0.2) & (along <= np.linalg.norm(b - a) + 0.2)
    labels, _ = ndimage.label(free & ~cut)
    sr, sc = pic.at(start)
    mine = labels == labels[sr[0], sc[0]]
    if labels[sr[0], sc[0]] == 0:
        problems.append("the start is on a wall pixel")
    elif mine[0].any() or mine[-1].any() or mine[:, 0].any() or mine[:, -1].any():
        problems.append("the room is open somewhere other than through its corridor")
    # clutter in the room: pieces no bigger than a cabinet; nothing scattered in the room
    n = len(poly)
    inset = []
    for i in range(n):  # the room shrunk by CLUTTER_INSET_M (corner bisectors, small angles)
        prev, nxt = _unit(poly[i - 1] - poly[i]), _unit(poly[(i + 1) % n] - poly[i])
        bis = _unit(prev + nxt)
        half = math.acos(float(np.clip(prev @ nxt, -1.0, 1.0))) / 2
        inset.append(poly[i] + bis * CLUTTER_INSET_M / math.sin(half))
    room_wall = pic.wall & mask_of_polygon(pic.frame, np.asarray(inset))
    pieces, count = ndimage.label(room_wall, structure=np.ones((3, 3)))
    for label, sl in enumerate(ndimage.find_objects(pieces), start=1):
        if sl is None:
            continue
        rr, cc = np.nonzero(pieces[sl] == label)
        extent = _box_side_px(rr, cc) * res
        if extent > CLUTTER_BOX_M:
            problems.append(f"a piece of clutter in the room is {extent:.2f} m across")
            break
    # the start: in the room, 0.5 m from every wall pixel
    if not point_in_polygon(start, poly):
        problems.append("the start is not inside the room")
    sr, sc = pic.at(start)
    clear = float(pic.clearance[sr[0], sc[0]])
    if clear < START_CLEARANCE_M - res:
        problems.append(f"the start is {clear:.3f} m from a wall pixel, less than 0.5 m")
    # solvable, on the picture as loaded
    relaxed = mask_of_polygon(pic.frame, cor, grow=0.0) | mask_of_polygon(
        pic.frame, np.array([g1 - d * MOUTH_ZONE_M, g1, g2, g2 - d * MOUTH_ZONE_M])
    )
    relaxed |= _beyond(xs, ys, finish, start) > 0
    if not free_path(pic, start, finish, relaxed):
        problems.append(
            "no free path for the robot from the start past the finish line keeping "
            f"{SAFETY_M} m from the walls in the room"
        )
    return problems


def check_course_room(doc: dict[str, Any], image: npt.NDArray[np.uint8] | None = None) -> list[str]:
    """Every way a course-style escape-room document breaks the style's rules; [] if none.

    ``image``: the picture, when the document names a file instead of holding it."""
    picture = doc.get("image") if image is None else image
    if not isinstance(picture, np.ndarray):
        return ["a course-style room carries its picture (image: a uint8 array)"]
    ann = doc["annotations"]
    if len(ann["rooms"]) != 1 or len(ann["rooms"][0]["doors"]) != 1:
        return ["an escape room has one room with exactly one exit"]
    poly = np.asarray(ann["rooms"][0]["polygon"], dtype=float)
    door = np.asarray(ann["rooms"][0]["doors"][0], dtype=float)
    cor = np.asarray(ann["corridor"], dtype=float)
    finish = np.asarray(ann["finish_line"], dtype=float)
    s = doc["start"]
    start = np.array([s["x"], s["y"]], dtype=float)
    problems = _room_rules(poly)
    exit_problems, width = _exit_rules(poly, door, cor, finish)
    problems += exit_problems
    if exit_problems and width == 0.0:
        return problems
    pic = Picture.of(picture, float(doc.get("resolution", 0.025)))
    return problems + _picture_rules(pic, poly, cor, finish, width, start)


def course_lower_bound(
    image: npt.NDArray[np.uint8], resolution: float, start: FloatArray, finish: FloatArray
) -> float:
    """The shortest way (m) for the robot disc's centre from ``start`` to wholly past the
    finish line on the picture, touching nothing (a lower bound on the escape path)."""
    from pico_bt.control.paths import FreeGrid, distances_from

    pic = Picture.of(image, resolution)
    f = pic.frame
    free = pic.clearance > ROBOT_RADIUS
    # FreeGrid rows run along +y and columns along +x: the picture's columns are -y, rows -x
    grid = FreeGrid(
        origin=np.array([(f.h / 2 - (f.h - 1) - 0.5) * resolution,
                         (f.w / 2 - (f.w - 1) - 0.5) * resolution]),
        resolution=resolution,
        free=free[::-1, ::-1].T,
    )  # fmt: skip
    dist = distances_from(grid, float(start[0]), float(start[1]))
    gx, gy = grid.centres()
    past = _beyond(gx, gy, finish, start) >= ROBOT_RADIUS
    return float(np.where(past & grid.free, dist, np.inf).min())
