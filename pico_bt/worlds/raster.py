"""Drawing vector maps as EMC heightmap images, the way the course's maps are drawn.

The course's own maps are grayscale pictures at 0.025 m per pixel (``specs/map-format.md``,
"Raster maps"): walls one to a few pixels thick, edges jagged or anti-aliased, one-pixel
notches and stubs where a wall was drawn by hand, stray pixels and short wall pieces outside
the rooms. A map generator draws its layout as segments and filled polygons (blocks,
cabinets, triangles), then ``rasterize`` paints them in the EMC frame (image centre = world
origin, image-up = +x, image-left = +y) with a ``RasterStyle``'s imperfections, drawn from
the caller's seeded generator, and the map loads back through the heightmap path like any
course map. ``centre_on_origin`` shifts a map document so its walls are centred on the
origin (the image is then as small as it can be).

Pure numpy; 255 is free space, anything darker is wall (the loader's rule).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from pico_bt.core.io import FloatArray

FREE = 255  # the EMC heightmap's free space
WALL = 0  # a wall pixel as the course's maps draw them (any value below FREE is wall)
GREY_LEVELS = (64, 128, 192)  # anti-aliased edge pixels: darker than FREE, so wall to the loader
MARGIN_M = 0.5  # free border around the drawing, m (a stray pixel must not touch the edge)
UInt8Image = npt.NDArray[np.uint8]


@dataclass(frozen=True)
class RasterStyle:
    """How a map is drawn: resolution and the hand-drawn imperfections of course maps."""

    resolution: float = 0.025  # m per pixel (the EMC simulator's; 0.0125 also occurs)
    wall_px: tuple[int, int] = (1, 4)  # wall thickness, px, drawn per wall from this range
    antialias: float = 0.0  # share of walls drawn with grey edge pixels
    jagged: float = 0.0  # share of wall-edge pixels moved out by one pixel (bumps)
    notches: int = 0  # one-pixel notches cut into the free-facing side of walls >= 2 px
    stubs: int = 0  # one- to three-pixel stubs sticking out of walls into free space
    stray_pixels: int = 0  # isolated wall pixels in ``outside`` (outside the rooms)
    stray_pieces: int = 0  # short wall pieces (0.1-0.4 m) in ``outside``

    def __post_init__(self) -> None:
        if not (self.resolution > 0 and math.isfinite(self.resolution)):
            raise ValueError(f"resolution must be > 0 m/px, not {self.resolution}")
        lo, hi = self.wall_px
        if not 1 <= lo <= hi:
            raise ValueError(f"wall_px must be 1 <= lo <= hi, not {self.wall_px}")


@dataclass(frozen=True)
class Frame:
    """The EMC image frame: an (h, w) image whose centre is the world origin."""

    h: int
    w: int
    resolution: float

    def centres(self) -> tuple[FloatArray, FloatArray]:
        """World x and y of every pixel centre, each ``(h, w)``."""
        r = np.arange(self.h, dtype=float)[:, None]
        c = np.arange(self.w, dtype=float)[None, :]
        x = (self.h / 2 - r - 0.5) * self.resolution
        y = (self.w / 2 - c - 0.5) * self.resolution
        return np.broadcast_to(x, (self.h, self.w)), np.broadcast_to(y, (self.h, self.w))

    def pixel(self, x: float, y: float) -> tuple[int, int]:
        """The (row, col) of the pixel holding world point (x, y)."""
        return (
            int(math.floor(self.h / 2 - x / self.resolution)),
            int(math.floor(self.w / 2 - y / self.resolution)),
        )

    def window(self, xmin: float, ymin: float, xmax: float, ymax: float) -> tuple[slice, slice]:
        """Rows and columns covering the world box (clipped to the image)."""
        r0, c0 = self.pixel(xmax, ymax)
        r1, c1 = self.pixel(xmin, ymin)
        return (
            slice(max(r0 - 1, 0), min(r1 + 2, self.h)),
            slice(max(c0 - 1, 0), min(c1 + 2, self.w)),
        )


def frame_for(walls: FloatArray, resolution: float, margin: float = MARGIN_M) -> Frame:
    """The smallest EMC frame (centred on the origin) that holds ``walls`` plus ``margin``."""
    w = np.asarray(walls, dtype=float).reshape(-1, 4)
    reach_x = float(np.abs(w[:, [0, 2]]).max(initial=0.0)) + margin
    reach_y = float(np.abs(w[:, [1, 3]]).max(initial=0.0)) + margin
    return Frame(
        h=2 * math.ceil(reach_x / resolution), w=2 * math.ceil(reach_y / resolution),
        resolution=resolution,
    )  # fmt: skip


def _segment_distance(x: FloatArray, y: FloatArray, seg: FloatArray) -> FloatArray:
    ax, ay, bx, by = (float(v) for v in seg)
    dx, dy = bx - ax, by - ay
    L2 = dx * dx + dy * dy
    t = np.clip(((x - ax) * dx + (y - ay) * dy) / L2, 0.0, 1.0) if L2 > 0 else np.zeros_like(x)
    return np.asarray(np.hypot(x - (ax + t * dx), y - (ay + t * dy)))


def draw_segments(
    img: UInt8Image,
    frame: Frame,
    segments: FloatArray,
    rng: np.random.Generator,
    style: RasterStyle,
) -> None:
    """Paint each wall segment ``wall_px`` pixels thick (drawn per wall), some with grey edges."""
    xs, ys = frame.centres()
    res = frame.resolution
    for seg in np.asarray(segments, dtype=float).reshape(-1, 4):
        px = int(rng.integers(style.wall_px[0], style.wall_px[1] + 1))
        half = px * res / 2.0
        grey = bool(rng.random() < style.antialias)
        pad = half + 2 * res
        rows, cols = frame.window(
            min(seg[0], seg[2]) - pad, min(seg[1], seg[3]) - pad,
            max(seg[0], seg[2]) + pad, max(seg[1], seg[3]) + pad,
        )  # fmt: skip
        d = _segment_distance(xs[rows, cols], ys[rows, cols], seg)
        # a pixel whose centre is within half the thickness is wall: at least one pixel across
        core = d <= max(half, res * 0.5 + 1e-9)
        patch = img[rows, cols]
        patch[core] = WALL
        if grey:  # one ring of grey pixels beside the wall: anti-aliased edges
            ring = (~core) & (d <= max(half, res * 0.5) + res)
            level = np.asarray(GREY_LEVELS, dtype=np.uint8)[
                rng.integers(0, 3, size=int(ring.sum()))
            ]
            patch[ring] = np.minimum(patch[ring], level)


def fill_polygons(img: UInt8Image, frame: Frame, polygons: Sequence[FloatArray]) -> None:
    """Paint filled polygons (blocks, cabinets, triangles) as wall."""
    xs, ys = frame.centres()
    for poly in polygons:
        p = np.asarray(poly, dtype=float).reshape(-1, 2)
        rows, cols = frame.window(p[:, 0].min(), p[:, 1].min(), p[:, 0].max(), p[:, 1].max())
        x, y = xs[rows, cols], ys[rows, cols]
        inside = np.zeros(x.shape, dtype=bool)
        q = np.roll(p, -1, axis=0)
        for (x1, y1), (x2, y2) in zip(p, q, strict=True):  # even-odd crossing rule
            crosses = (y1 > y) != (y2 > y)
            with np.errstate(divide="ignore", invalid="ignore"):
                xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            inside ^= crosses & (x < xc)
        img[rows, cols][inside] = WALL


def _free_neighbours(wall: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    """Free pixels with a wall pixel among their four neighbours."""
    n = np.zeros_like(wall)
    n[1:, :] |= wall[:-1, :]
    n[:-1, :] |= wall[1:, :]
    n[:, 1:] |= wall[:, :-1]
    n[:, :-1] |= wall[:, 1:]
    return n & ~wall


def roughen(
    img: UInt8Image,
    rng: np.random.Generator,
    style: RasterStyle,
    keep_free: npt.NDArray[np.bool_] | None = None,
) -> None:
    """Jagged edges, notches and stubs on the walls, as a hand drawing has them.

    ``keep_free``: pixels that must stay free (e.g. the start pose's disc and the passages a
    generator promises); nothing is drawn there."""
    wall = img < FREE
    keep = keep_free if keep_free is not None else np.zeros_like(wall)
    edge = np.flatnonzero(_free_neighbours(wall) & ~keep)
    if style.jagged > 0 and edge.size:
        bumps = edge[rng.random(edge.size) < style.jagged]
        img.flat[bumps] = WALL
    for _ in range(style.stubs):
        if not edge.size:
            break
        r, c = np.unravel_index(int(rng.choice(edge)), img.shape)
        dr, dc = [(0, 1), (0, -1), (1, 0), (-1, 0)][int(rng.integers(0, 4))]
        for k in range(int(rng.integers(1, 4))):
            rr, cc = r + k * dr, c + k * dc
            if 0 <= rr < img.shape[0] and 0 <= cc < img.shape[1] and not keep[rr, cc]:
                img[rr, cc] = WALL
    if style.notches:
        cut_notches(img, rng, style.notches)


def cut_notches(
    img: UInt8Image,
    rng: np.random.Generator,
    count: int,
    where: npt.NDArray[np.bool_] | None = None,
) -> None:
    """Up to ``count`` one-pixel notches (``notch_candidates``), ``where`` allows, one at a
    time: two notches side by side can open a wall that each alone keeps shut, so every
    pick is checked again on the picture as it is by then."""
    wall = img < FREE
    pool = notch_candidates(wall)
    if where is not None:
        pool = pool[where.flat[pool]]
    if not pool.size:
        return
    h, w = wall.shape
    done = 0
    for k in rng.permutation(pool):
        r, c = divmod(int(k), w)
        r0, c0 = max(r - 2, 0), max(c - 2, 0)
        patch = wall[r0 : min(r + 3, h), c0 : min(c + 3, w)]
        here = (r - r0) * patch.shape[1] + (c - c0)
        if here not in notch_candidates(patch):
            continue
        img[r, c] = FREE
        wall[r, c] = False
        done += 1
        if done >= count:
            break


def _simple(wall: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    """Wall pixels whose removal keeps the walls' topology: Yokoi's 8-connectivity number
    (Yokoi, Toriwaki & Fukumura, "An analysis of topological properties of digitized binary
    pictures using local features", CGIP 4, 1975) is 1, so the wall pixels around each stay
    one 8-connected piece and no free space is joined through it."""
    p = np.pad(wall, 1)
    h, w = wall.shape

    def nb(dr: int, dc: int) -> npt.NDArray[np.bool_]:
        return p[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]

    # the eight neighbours counter-clockwise from east: E, NE, N, NW, W, SW, S, SE
    ring = [~nb(0, 1), ~nb(-1, 1), ~nb(-1, 0), ~nb(-1, -1), ~nb(0, -1), ~nb(1, -1), ~nb(1, 0),
            ~nb(1, 1)]  # fmt: skip
    n8 = np.zeros(wall.shape, dtype=np.int64)
    for k in (0, 2, 4, 6):
        a, b, c = ring[k], ring[k + 1], ring[(k + 2) % 8]
        n8 += a.astype(np.int64) - (a & b & c).astype(np.int64)
    return wall & (n8 == 1)


def notch_candidates(wall: npt.NDArray[np.bool_]) -> npt.NDArray[np.intp]:
    """Flat indices of the wall pixels a one-pixel notch may remove: on a free edge, with
    two wall pixels behind it (away from the free side: the wall stays at least a pixel
    thick there), and topologically simple (``_simple``: at the step of a slanted one-pixel
    wall, the pixel behind can be the next run's, and removing it would open the wall)."""
    cand = np.zeros(wall.shape, dtype=bool)
    for dr, dc in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        free_side = np.roll(~wall, (dr, dc), axis=(0, 1))
        behind = np.roll(wall, (-dr, -dc), axis=(0, 1))
        behind2 = np.roll(wall, (-2 * dr, -2 * dc), axis=(0, 1))
        cand |= wall & free_side & behind & behind2
    return np.flatnonzero(cand & _simple(wall))


def scatter_outside(
    img: UInt8Image,
    frame: Frame,
    outside: npt.NDArray[np.bool_],
    rng: np.random.Generator,
    style: RasterStyle,
) -> None:
    """Stray pixels and short wall pieces where ``outside`` is True (outside the rooms)."""
    free_out = np.flatnonzero(outside & (img == FREE))
    if free_out.size == 0:
        return
    for k in rng.choice(free_out, size=min(style.stray_pixels, free_out.size), replace=False):
        img.flat[int(k)] = WALL
    for _ in range(style.stray_pieces):
        r, c = np.unravel_index(int(rng.choice(free_out)), img.shape)
        xs, ys = frame.centres()
        x0, y0 = float(xs[r, c]), float(ys[r, c])
        length = float(rng.uniform(0.1, 0.4))
        a = float(rng.uniform(0.0, math.pi))
        seg = np.array([[x0, y0, x0 + length * math.cos(a), y0 + length * math.sin(a)]])
        piece = np.full_like(img, FREE)
        draw_segments(piece, frame, seg, rng, RasterStyle(style.resolution, (1, 2)))
        img[(piece < FREE) & outside] = WALL


def rasterize(
    walls: FloatArray,
    polygons: Sequence[FloatArray],
    rng: np.random.Generator,
    style: RasterStyle,
    *,
    inside: npt.NDArray[np.bool_] | None = None,
    keep_free: npt.NDArray[np.bool_] | None = None,
    frame: Frame | None = None,
) -> tuple[UInt8Image, Frame]:
    """The heightmap image of ``walls`` (segments) and filled ``polygons`` in ``style``.

    ``inside``: pixels inside the building (stray pixels and pieces go elsewhere); default:
    nothing is scattered. ``keep_free``: pixels no imperfection may cover. Returns the image
    and its frame; the frame's centre is the world origin."""
    f = frame or frame_for(walls, style.resolution)
    img = np.full((f.h, f.w), FREE, dtype=np.uint8)
    draw_segments(img, f, walls, rng, style)
    fill_polygons(img, f, polygons)
    roughen(img, rng, style, keep_free)
    if inside is not None and (style.stray_pixels or style.stray_pieces):
        margin = int(math.ceil(MARGIN_M / f.resolution / 2))
        border = np.zeros_like(inside)
        border[margin:-margin, margin:-margin] = True
        scatter_outside(img, f, (~inside) & border, rng, style)
    return img, f


def mask_of_polygon(frame: Frame, polygon: FloatArray, grow: float = 0.0) -> npt.NDArray[np.bool_]:
    """Pixels whose centre lies inside ``polygon`` or within ``grow`` m of it."""
    img = np.full((frame.h, frame.w), FREE, dtype=np.uint8)
    fill_polygons(img, frame, [polygon])
    mask = img < FREE
    if grow > 0:
        xs, ys = frame.centres()
        p = np.asarray(polygon, dtype=float).reshape(-1, 2)
        for seg in np.hstack([p, np.roll(p, -1, axis=0)]):
            mask |= _segment_distance(xs, ys, seg) <= grow
    return mask


def disc_mask(frame: Frame, x: float, y: float, radius: float) -> npt.NDArray[np.bool_]:
    """Pixels whose centre is within ``radius`` m of (x, y)."""
    xs, ys = frame.centres()
    return np.asarray(np.hypot(xs - x, ys - y) <= radius)


# --- map documents --------------------------------------------------------------------------


def _shift(v: Any, dx: float, dy: float, key: str = "") -> Any:
    """Every point of a map document shifted by (dx, dy); other values as they are."""
    if isinstance(v, dict):
        if key in ("start",) and "x" in v:
            return {**v, "x": round(v["x"] + dx, 4), "y": round(v["y"] + dy, 4)}
        if key == "circle":
            return {**v, "center": _shift(v["center"], dx, dy, "center")}
        return {k: _shift(x, dx, dy, k) for k, x in v.items()}
    if isinstance(v, list):
        if len(v) == 2 and all(isinstance(a, int | float) for a in v):
            return [round(v[0] + dx, 4), round(v[1] + dy, 4)]
        return [_shift(x, dx, dy, key) for x in v]
    return v


POINT_KEYS = ("walls", "objects", "annotations", "start")  # what ``centre_on_origin`` moves


def centre_on_origin(doc: dict[str, Any], walls: FloatArray) -> tuple[dict[str, Any], float, float]:
    """``doc`` shifted so the box around ``walls`` is centred on the origin, and the shift.

    Moves the walls, objects, annotations and start (keys ``POINT_KEYS``); the names and
    descriptions stay. Returns (new document, dx, dy)."""
    w = np.asarray(walls, dtype=float).reshape(-1, 4)
    xs, ys = w[:, [0, 2]], w[:, [1, 3]]
    dx = -round(float(xs.min() + xs.max()) / 2.0, 3)
    dy = -round(float(ys.min() + ys.max()) / 2.0, 3)
    out = {k: (_shift(v, dx, dy, k) if k in POINT_KEYS else v) for k, v in doc.items()}
    return out, dx, dy
