"""Course-style escape rooms: drawn as EMC heightmaps with the course maps' imperfections.

The default style (``generator``) draws clean vector rooms; the course's own escape rooms
are hand-drawn pictures (``../shared/data/emc/ER_*.png``, and the rooms of issue 9), and a
robot that only ever saw clean rooms fails there. This style draws a vector layout first:

* a quadrilateral room 3 x 3 to 8 x 8 m, its corners up to ``CORNER_DRAWN_RAD`` off square;
* one exit 0.5-1.0 m wide in any wall (including the one behind the start), either away from
  the corners or flush with a side wall (a corridor leaving a corner of the room, its one side
  the side wall's continuation), with a corridor whose finish line is more than 3 m in;
* small blocks (~0.1 m) and cabinets in the room, some near the mouth;
* the start anywhere in the room 0.5 m from everything, sometimes facing a wall 0.5 m ahead;

then paints it (``pico_bt.worlds.raster``) at 0.025 m/px (some at 0.0125): every wall its own
thickness of 1-4 px (as a filled band outside the free space, so the drawn widths are the
free widths), some walls with grey (anti-aliased) edge pixels, jagged edges, notches and
stubs (some right beside the mouth), stray pixels and short wall pieces outside the room.
The corridor's passage and the start's surroundings are kept free of imperfections.

``pico_bt.missions.escape_room.course_rules`` then checks the document as the robot will
meet it: the rules from the annotations and the picture, and a free path for the robot
disc from the start past the finish line on the picture as loaded.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy import ndimage

from pico_bt.core.io import FloatArray
from pico_bt.worlds.generation import MapGenerationError
from pico_bt.worlds.layout_checks import round_to
from pico_bt.worlds.raster import (
    FREE,
    GREY_LEVELS,
    WALL,
    Frame,
    RasterStyle,
    centre_on_origin,
    cut_notches,
    disc_mask,
    frame_for,
    mask_of_polygon,
    rasterize,
)

# --- what the style promises (course_rules checks these) -----------------------------------
SIDE_RULE_M = (3.0, 8.0)  # room sides
EXIT_WIDTH_RULE_M = (0.5, 1.0)  # the exit's free width
CORNER_RULE_RAD = math.radians(8.0)  # room corners at most this far off square
CORRIDOR_SKEW_RULE_RAD = math.radians(8.0)  # corridor walls off the exit wall's normal
FINISH_DEPTH_MIN_M = 3.0  # the finish line is more than this far into the corridor
BEYOND_FINISH_RULE_M = (0.5, 1.0)  # corridor length past the finish line
START_CLEARANCE_M = 0.5  # the start's centre at least this far from every wall pixel
CLUTTER_BOX_M = 1.05  # every piece of clutter in the room fits in a box this big

# --- the drawing ---------------------------------------------------------------------------
FINE_SHARE = 0.2  # share of maps drawn at 0.0125 m/px (the rest at the EMC 0.025)
RESOLUTIONS_M = (0.025, 0.0125)
SIDE_DRAWN_M = (3.1, 7.9)  # room sides, with room for the corner perturbation
CORNER_SHIFT = 0.03  # corner shift per metre of the shortest side: corners up to ~7 deg off
SKEWED_SHARE = 0.6  # share of rooms with non-right corners
FLUSH_SHARE = 0.4  # share of exits flush with a side wall (a corridor leaving a corner)
CENTRED_SHARE = 0.3  # of the others, share exactly centred in their wall
JAMB_WALL_DRAWN_M = 0.3  # wall kept beside a jamb that is not flush
CORRIDOR_SKEW_DRAWN_RAD = math.radians(2.0)  # a non-flush corridor off the wall's normal
FINISH_DEPTH_DRAWN_M = (3.1, 4.0)
BEYOND_FINISH_DRAWN_M = (0.55, 0.95)
WALL_PX = (1, 4)  # wall thickness, px, per wall
GREY_SHARE = 0.35  # share of walls drawn with grey (anti-aliased) edge pixels
BLOCK_SIDE_M = (0.06, 0.16)  # small blocks ("~0.1 m")
BLOCKS = (0.3, 0.4, 0.3)  # probabilities of 0, 1, 2 small blocks
NEAR_MOUTH_SHARE = 0.5  # share of clutter placed near the mouth
NEAR_MOUTH_M = (0.45, 1.3)  # clutter near the mouth: this far from the mouth's centre
CABINET_DEPTH_M = (0.3, 0.6)
CABINET_WIDTH_M = (0.4, 1.0)
CABINETS = (0.5, 0.35, 0.15)  # probabilities of 0, 1, 2 cabinets
CLUTTER_GAP_M = 0.75  # free gap between clutter and walls or other clutter, or touching
MOUTH_ZONE_M = 0.5  # the zone in front of the mouth kept clear of clutter
START_FACING_SHARE = 0.3  # share of starts facing a wall close ahead
START_FACING_M = (0.5, 0.7)  # ... this far (centre to wall face)
START_FACING_YAW_RAD = math.radians(15.0)  # ... within this of square to it
START_KEEP_M = START_CLEARANCE_M + 0.06  # the start's disc kept free of imperfections (2 px spare)
MOUTH_STUBS = (0, 3)  # stubs beside the jambs, on the room side (inclusive range)
MOUTH_NOTCHES = (0, 3)  # one-pixel notches near the jambs
MOUTH_REACH_M = 0.35  # "beside the jamb": within this of it
OUTSIDE_GROW_M = 0.3  # the room and corridor grown by this are "inside" for stray pixels
BEYOND_END_KEEP_M = 1.5  # no stray pieces this far past the corridor's open end
ATTEMPTS = 200


@dataclass(frozen=True)
class Layout:
    """The vector drawing of one course room (metres, world frame)."""

    resolution: float  # m per pixel of the picture
    room: FloatArray  # (4, 2) the free space's corners, counter-clockwise
    exit_wall: int  # the exit is in the wall from corner k to k + 1
    corridor: FloatArray  # (4, 2) g1, e1, e2, g2: the passage (g1, g2 the jambs)
    finish: FloatArray  # (2, 2)
    width: float  # m, the exit's free width (square to the corridor)
    flush: str  # "", or which jamb lies on a room corner: "first" / "second"
    bands: tuple[tuple[FloatArray, bool], ...]  # wall bands (filled polygons), grey edges?
    clutter: tuple[tuple[str, FloatArray], ...]  # ("block" | "cabinet", polygon)
    start: tuple[float, float, float]

    def shifted(self, dx: float, dy: float) -> Layout:
        """The same layout moved by (dx, dy)."""
        d = np.array([dx, dy])
        x, y, yaw = self.start
        return Layout(
            self.resolution,
            self.room + d,
            self.exit_wall,
            self.corridor + d,
            self.finish + d,
            self.width,
            self.flush,
            tuple((poly + d, grey) for poly, grey in self.bands),
            tuple((kind, poly + d) for kind, poly in self.clutter),
            (x + dx, y + dy, yaw),
        )

    def wall_segments(self) -> FloatArray:
        """Every band's outline as segments (the picture's extent)."""
        polys = [p for p, _ in self.bands] + [p for _, p in self.clutter]
        return np.vstack([np.hstack([p, np.roll(p, -1, axis=0)]) for p in polys])


def _unit(v: FloatArray) -> FloatArray:
    return np.asarray(v / np.linalg.norm(v), dtype=float)


def _normal_out(u: FloatArray) -> FloatArray:
    """The outward normal of a counter-clockwise polygon's edge along ``u``."""
    return np.array([u[1], -u[0]])


def _cross(a: FloatArray, b: FloatArray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _meet(p: FloatArray, u: FloatArray, q: FloatArray, v: FloatArray) -> FloatArray:
    """Where the lines p + s u and q + t v cross."""
    s = _cross(q - p, v) / _cross(u, v)
    return np.asarray(p + s * u)


def _room(rng: np.random.Generator) -> FloatArray:
    """A room within the rules: drawn until its sides and corners are."""
    from pico_bt.worlds.layout_checks import interior_angles, side_lengths

    for _ in range(ATTEMPTS):
        a, b = (float(rng.uniform(*SIDE_DRAWN_M)) for _ in range(2))
        corners = np.array([[0.0, 0.0], [a, 0.0], [a, b], [0.0, b]])
        if rng.random() < SKEWED_SHARE:
            corners += rng.uniform(-1.0, 1.0, (4, 2)) * CORNER_SHIFT * min(a, b)
        sides = side_lengths(corners)
        bend = float(np.abs(interior_angles(corners) - math.pi / 2).max())
        square_enough = bend <= CORNER_RULE_RAD - math.radians(0.5)
        if SIDE_RULE_M[0] <= sides.min() and sides.max() <= SIDE_RULE_M[1] and square_enough:
            return corners
    raise MapGenerationError("no course room within the rules")


def _room_bands(room: FloatArray, thick: FloatArray) -> list[FloatArray]:
    """Each wall's band outside the room: between its face and its face offset by its
    thickness, mitred with its neighbours' offsets at the corners."""
    n = len(room)
    edges = [(room[i], _unit(room[(i + 1) % n] - room[i])) for i in range(n)]
    outer = []
    for i in range(n):  # corner i: between edge i - 1 and edge i
        (p0, u0), (p1, u1) = edges[i - 1], edges[i]
        o0 = p0 + thick[i - 1] * _normal_out(u0)
        o1 = p1 + thick[i] * _normal_out(u1)
        outer.append(_meet(o0, u0, o1, u1))
    return [np.array([room[i], room[(i + 1) % n], outer[(i + 1) % n], outer[i]]) for i in range(n)]


def _split_band(band: FloatArray, g1: FloatArray, g2: FloatArray, t: float) -> list[FloatArray]:
    """The exit wall's band without the gap g1..g2 (on its face line)."""
    p, q, oq, op = band
    u = _unit(q - p)
    n = _normal_out(u)
    pieces = []
    if float(np.linalg.norm(g1 - p)) > 1e-9:
        pieces.append(np.array([p, g1, g1 + t * n, op]))
    if float(np.linalg.norm(q - g2)) > 1e-9:
        pieces.append(np.array([g2, q, oq, g2 + t * n]))
    return pieces


def _corridor_band(
    g: FloatArray, e: FloatArray, away: FloatArray, u: FloatArray, t: float
) -> FloatArray:
    """A corridor wall's band: from the exit wall's face line (through g along u) to the
    corridor's end e, ``t`` thick on the side ``away`` from the passage."""
    d = _unit(e - g)
    start = _meet(g + t * away, d, g, u)  # the band's outer side meets the face line
    return np.array([g, e, e + t * away, start])


def _exit(
    rng: np.random.Generator, room: FloatArray
) -> tuple[int, FloatArray, FloatArray, FloatArray, str, float]:
    """(wall k, g1, g2, corridor direction, flush, width)."""
    k = int(rng.integers(4))
    p, q = room[k], room[(k + 1) % 4]
    ell = float(np.linalg.norm(q - p))
    u = _unit(q - p)
    width = float(rng.uniform(*EXIT_WIDTH_RULE_M))
    flush = ""
    if rng.random() < FLUSH_SHARE:
        flush = "first" if rng.random() < 0.5 else "second"
    if flush == "first":  # the corridor continues the side wall ending at p
        d = _unit(p - room[(k - 1) % 4])
        g1 = p
        g2 = p + u * width / abs(_cross(d, u))
    elif flush == "second":  # ... the side wall starting at q
        d = _unit(q - room[(k + 2) % 4])
        g2 = q
        g1 = q - u * width / abs(_cross(d, u))
    else:
        d = _normal_out(u)
        skew = float(rng.uniform(-CORRIDOR_SKEW_DRAWN_RAD, CORRIDOR_SKEW_DRAWN_RAD))
        c, s = math.cos(skew), math.sin(skew)
        d = np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]])
        span = width / abs(_cross(d, u))
        if rng.random() < CENTRED_SHARE:
            t = 0.5 * (ell - span)
        else:
            t = float(rng.uniform(JAMB_WALL_DRAWN_M, ell - JAMB_WALL_DRAWN_M - span))
        g1, g2 = p + u * t, p + u * (t + span)
    return k, g1, g2, d, flush, width


def _polygon_distance(pt: FloatArray, poly: FloatArray) -> float:
    """Distance from a point to a polygon (0 inside)."""
    from pico_bt.worlds.maps import point_in_polygon, point_segment_distance

    if point_in_polygon(pt, poly):
        return 0.0
    segs = np.hstack([poly, np.roll(poly, -1, axis=0)])
    return float(point_segment_distance(pt, segs).min())


def _polygons_gap(a: FloatArray, b: FloatArray) -> float:
    """Smallest distance between two convex polygons' outlines (0 when they overlap)."""
    if any(_polygon_distance(p, b) == 0.0 for p in a) or any(
        _polygon_distance(p, a) == 0.0 for p in b
    ):
        return 0.0
    return min(min(_polygon_distance(p, b) for p in a), min(_polygon_distance(p, a) for p in b))


def _mouth_zone(corridor: FloatArray, depth: float) -> FloatArray:
    """The passage's continuation ``depth`` m into the room, in front of the mouth."""
    g1, e1, e2, g2 = corridor
    back = -_unit(e1 - g1) * depth
    return np.array([g1 + back, g1, g2, g2 + back])


def _square(rng: np.random.Generator, centre: FloatArray, side: float) -> FloatArray:
    a = float(rng.uniform(0.0, math.pi / 2))
    c, s = math.cos(a), math.sin(a)
    h = side / 2
    corners = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
    return np.asarray(centre + corners @ np.array([[c, s], [-s, c]]))


def _clutter_ok(
    poly: FloatArray,
    room: FloatArray,
    zone: FloatArray,
    placed: list[tuple[str, FloatArray]],
    touches_wall: bool,
) -> bool:
    from pico_bt.worlds.maps import point_in_polygon

    inner = poly.mean(axis=0) + 0.9 * (poly - poly.mean(axis=0))  # a cabinet reaches into its wall
    if not all(point_in_polygon(p, room) for p in inner):
        return False
    if _polygons_gap(poly, zone) < 0.1:
        return False
    if not touches_wall:
        walls = np.hstack([room, np.roll(room, -1, axis=0)])
        from pico_bt.worlds.maps import point_segment_distance

        gap = min(float(point_segment_distance(p, walls).min()) for p in poly)
        if gap < CLUTTER_GAP_M:
            return False
    return all(_polygons_gap(poly, other) >= CLUTTER_GAP_M for _, other in placed)


def _clutter(
    rng: np.random.Generator, room: FloatArray, corridor: FloatArray
) -> list[tuple[str, FloatArray]]:
    zone = _mouth_zone(corridor, MOUTH_ZONE_M)
    mouth = 0.5 * (corridor[0] + corridor[3])
    inward = -_unit(corridor[1] - corridor[0])
    placed: list[tuple[str, FloatArray]] = []
    n_blocks = int(rng.choice(len(BLOCKS), p=BLOCKS))
    n_cabinets = int(rng.choice(len(CABINETS), p=CABINETS))
    lo, hi = room.min(axis=0), room.max(axis=0)
    for kind in ["block"] * n_blocks + ["cabinet"] * n_cabinets:
        for _ in range(ATTEMPTS):
            near = rng.random() < NEAR_MOUTH_SHARE
            if kind == "block":
                side = float(rng.uniform(*BLOCK_SIDE_M))
                if near:
                    r = float(rng.uniform(*NEAR_MOUTH_M))
                    a = float(rng.uniform(-1.2, 1.2))
                    c, s = math.cos(a), math.sin(a)
                    centre = mouth + r * np.array(
                        [c * inward[0] - s * inward[1], s * inward[0] + c * inward[1]]
                    )
                else:
                    centre = rng.uniform(lo, hi)
                poly = _square(rng, centre, side)
                touches = False
            else:
                k = int(rng.integers(4))
                p, q = room[k], room[(k + 1) % 4]
                u = _unit(q - p)
                inner = -_normal_out(u)
                width = float(rng.uniform(*CABINET_WIDTH_M))
                depth = float(rng.uniform(*CABINET_DEPTH_M))
                ell = float(np.linalg.norm(q - p))
                if width > ell - 0.2:
                    continue
                t = float(rng.uniform(0.1, ell - 0.1 - width))
                a0 = p + u * t - inner * 0.01  # reaching 1 cm into the wall: no sliver gap
                poly = np.array(
                    [a0, a0 + u * width, a0 + u * width + inner * depth, a0 + inner * depth]
                )
                touches = True
            if _clutter_ok(poly, room, zone, placed, touches):
                placed.append((kind, poly))
                break
    return placed


def _start(
    rng: np.random.Generator,
    room: FloatArray,
    clutter: list[tuple[str, FloatArray]],
    zone: FloatArray,
) -> tuple[float, float, float]:
    from pico_bt.worlds.maps import point_in_polygon, point_segment_distance

    walls = np.hstack([room, np.roll(room, -1, axis=0)])
    lo, hi = room.min(axis=0), room.max(axis=0)
    facing = rng.random() < START_FACING_SHARE
    margin = START_CLEARANCE_M + 0.05  # pixels: the drawn faces may lie a pixel inside
    for _ in range(ATTEMPTS * 10):
        if facing:
            k = int(rng.integers(4))
            p, q = room[k], room[(k + 1) % 4]
            u = _unit(q - p)
            at = p + u * float(rng.uniform(0.2, 0.8)) * float(np.linalg.norm(q - p))
            s = at - _normal_out(u) * float(rng.uniform(*START_FACING_M))
            out = _normal_out(u)
            yaw = math.atan2(out[1], out[0]) + float(
                rng.uniform(-START_FACING_YAW_RAD, START_FACING_YAW_RAD)
            )
            others = np.delete(walls, k, axis=0)
            ok = float(point_segment_distance(s, others).min()) >= margin
        else:
            s = rng.uniform(lo, hi)
            yaw = float(rng.uniform(-math.pi, math.pi))
            ok = float(point_segment_distance(s, walls).min()) >= margin
        if not ok or not point_in_polygon(s, room):
            continue
        if any(_polygon_distance(s, poly) < margin for _, poly in clutter):
            continue
        if _polygon_distance(s, zone) < margin:
            continue
        return float(s[0]), float(s[1]), math.atan2(math.sin(yaw), math.cos(yaw))
    raise MapGenerationError("no start pose in the course room")


def draw_layout(rng: np.random.Generator) -> Layout:
    """The vector layout of one course room (module docstring)."""
    resolution = RESOLUTIONS_M[1] if rng.random() < FINE_SHARE else RESOLUTIONS_M[0]
    room = _room(rng)
    k, g1, g2, d, flush, width = _exit(rng, room)
    p, q = room[k], room[(k + 1) % 4]
    u = _unit(q - p)
    n = _normal_out(u)
    finish_depth = float(rng.uniform(*FINISH_DEPTH_DRAWN_M))
    length = finish_depth + float(rng.uniform(*BEYOND_FINISH_DRAWN_M))
    along, f_along = length / float(d @ n), finish_depth / float(d @ n)  # square to the wall
    e1, e2 = g1 + along * d, g2 + along * d
    corridor = np.array([g1, e1, e2, g2])
    finish = np.array([g1 + f_along * d, g2 + f_along * d])

    px = rng.integers(WALL_PX[0], WALL_PX[1] + 1, size=6)
    thick = np.asarray(px * resolution, dtype=float)
    grey = rng.random(6) < GREY_SHARE
    room_bands = _room_bands(room, thick[:4])
    bands: list[tuple[FloatArray, bool]] = []
    for i, band in enumerate(room_bands):
        pieces = _split_band(band, g1, g2, float(thick[i])) if i == k else [band]
        bands += [(piece, bool(grey[i])) for piece in pieces]
    across = _normal_out(d)
    if float((g2 - g1) @ across) < 0:
        across = -across  # from g1's side of the passage toward g2's
    bands.append((_corridor_band(g1, e1, -across, u, float(thick[4])), bool(grey[4])))
    bands.append((_corridor_band(g2, e2, across, u, float(thick[5])), bool(grey[5])))

    clutter = _clutter(rng, room, corridor)
    start = _start(rng, room, clutter, _mouth_zone(corridor, MOUTH_ZONE_M))
    return Layout(
        resolution, room, k, corridor, finish, width, flush, tuple(bands), tuple(clutter), start
    )


# --- painting ------------------------------------------------------------------------------


def _four_neighbours(mask: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    return np.asarray(ndimage.binary_dilation(mask, ndimage.generate_binary_structure(2, 1)))


def _grey_edges(
    img: npt.NDArray[np.uint8],
    band: npt.NDArray[np.bool_],
    keep: npt.NDArray[np.bool_],
    rng: np.random.Generator,
) -> None:
    """A ring of grey pixels around a band, where it is free and not kept: anti-aliasing."""
    ring = _four_neighbours(band) & (img == FREE) & ~keep
    levels = np.asarray(GREY_LEVELS, dtype=np.uint8)
    img[ring] = levels[rng.integers(0, len(levels), size=int(ring.sum()))]


def _mouth_imperfections(
    img: npt.NDArray[np.uint8],
    frame: Frame,
    layout: Layout,
    keep: npt.NDArray[np.bool_],
    rng: np.random.Generator,
) -> None:
    """Stubs (1-3 px, into the room) and one-pixel notches on the walls beside the jambs."""
    near = np.zeros(img.shape, dtype=bool)
    for jamb in (layout.corridor[0], layout.corridor[3]):
        near |= disc_mask(frame, float(jamb[0]), float(jamb[1]), MOUTH_REACH_M)
    wall = img < FREE
    steps = ((0, 1), (0, -1), (1, 0), (-1, 0))
    for _ in range(int(rng.integers(MOUTH_STUBS[0], MOUTH_STUBS[1] + 1))):
        edge = np.argwhere(_four_neighbours(wall) & ~wall & near & ~keep)
        if not len(edge):
            break
        r, c = edge[int(rng.integers(len(edge)))]
        # grow away from the wall neighbour, into free space
        for dr, dc in steps:
            rr, cc = r - dr, c - dc
            if 0 <= rr < img.shape[0] and 0 <= cc < img.shape[1] and wall[rr, cc]:
                break
        for k in range(int(rng.integers(1, 4))):
            rr, cc = r + k * dr, c + k * dc
            if not (0 <= rr < img.shape[0] and 0 <= cc < img.shape[1]) or keep[rr, cc]:
                break
            img[rr, cc] = WALL
        wall = img < FREE
    cut_notches(img, rng, int(rng.integers(MOUTH_NOTCHES[0], MOUTH_NOTCHES[1] + 1)), near)


def paint(layout: Layout, rng: np.random.Generator) -> tuple[npt.NDArray[np.uint8], Frame]:
    """The heightmap of a (centred) layout, with the course maps' imperfections."""
    frame = frame_for(layout.wall_segments(), layout.resolution)
    x, y, _ = layout.start
    g1, e1, e2, g2 = layout.corridor
    keep = mask_of_polygon(frame, layout.corridor) | disc_mask(frame, x, y, START_KEEP_M)
    keep |= mask_of_polygon(frame, _mouth_zone(layout.corridor, MOUTH_ZONE_M))
    beyond = _unit(e1 - g1) * BEYOND_END_KEEP_M
    inside = mask_of_polygon(frame, layout.room, grow=OUTSIDE_GROW_M) | mask_of_polygon(
        frame, np.array([g1, e1 + beyond, e2 + beyond, g2]), grow=OUTSIDE_GROW_M
    )
    style = RasterStyle(
        resolution=layout.resolution,
        jagged=float(rng.choice([0.0, rng.uniform(0.01, 0.08)])),
        notches=int(rng.integers(0, 12)),
        stubs=int(rng.integers(0, 10)),
        stray_pixels=int(rng.integers(0, 40)),
        stray_pieces=int(rng.integers(0, 6)),
    )
    polygons = [p for p, _ in layout.bands] + [p for _, p in layout.clutter]
    img, frame = rasterize(
        np.zeros((0, 4)), polygons, rng, style, inside=inside, keep_free=keep, frame=frame
    )
    for poly, grey in layout.bands:
        if grey:
            _grey_edges(img, mask_of_polygon(frame, poly), keep, rng)
    _mouth_imperfections(img, frame, layout, keep, rng)
    return img, frame


# --- the document --------------------------------------------------------------------------


def _pt(p: FloatArray) -> list[float]:
    return [round_to(p[0], 4), round_to(p[1], 4)]


def _compass(v: FloatArray) -> str:
    k = round(math.atan2(float(v[1]), float(v[0])) / (math.pi / 2)) % 4
    return ("east", "north", "west", "south")[k]


def _describe(layout: Layout, seed: int) -> str:
    sides = np.linalg.norm(np.roll(layout.room, -1, axis=0) - layout.room, axis=1)
    g1, e1, _, _ = layout.corridor
    where = {"": "away from the corners", "first": "flush with a side wall",
             "second": "flush with a side wall"}[layout.flush]  # fmt: skip
    blocks = sum(kind == "block" for kind, _ in layout.clutter)
    cabinets = len(layout.clutter) - blocks
    depth = float(np.linalg.norm(layout.finish.mean(axis=0) - 0.5 * (g1 + layout.corridor[3])))
    return (
        f"Course-style escape room (seed {seed}) drawn at {layout.resolution} m/px: a "
        f"{sides[0]:.2f} x {sides[1]:.2f} m room, a {layout.width:.2f} m exit {where} in its "
        f"{_compass(e1 - g1)} wall, {blocks} small block(s) and {cabinets} cabinet(s); the "
        f"finish line is {depth:.2f} m into the corridor."
    )


def draw_course_room(rng: np.random.Generator, seed: int) -> dict[str, Any]:
    """A course-style escape-room document: its picture (``image``, a uint8 array, written
    as PNG beside the YAML by ``write_map``) and its sidecar fields, centred on the origin."""
    layout = draw_layout(rng)
    g1, e1, e2, g2 = (_pt(p) for p in layout.corridor)
    x, y, yaw = layout.start
    doc: dict[str, Any] = {
        "name": f"escape-room-course-seed{seed}",
        "description": _describe(layout, seed),
        "mission": "escape_room",
        "start": {"x": round_to(x, 3), "y": round_to(y, 3), "yaw": round_to(yaw, 4)},
        "annotations": {
            "corridor": [g1, e1, e2, g2],
            "rooms": [
                {"name": "room", "polygon": [_pt(p) for p in layout.room], "doors": [[g1, g2]]}
            ],
            "finish_line": [_pt(p) for p in layout.finish],
        },
    }
    doc, dx, dy = centre_on_origin(doc, layout.wall_segments())
    img, frame = paint(layout.shifted(dx, dy), rng)
    return {
        "name": doc["name"],
        "description": doc["description"],
        "mission": "escape_room",
        "image": img,
        "resolution": frame.resolution,
        "start": doc["start"],
        "annotations": doc["annotations"],
    }
