"""Rotating a map document about the world origin: wider map families from any generator.

``rotate_document`` turns a map document of ``specs/map-format.md`` (plain data, as a
generator returns it: a vector map, or a heightmap sidecar whose ``image`` is its picture as
a ``uint8`` array) by an angle about the world origin: the walls, the start pose, the
objects (and where a moving object goes), every annotation, and the picture.

How widths are kept: the picture is resampled by exact inverse mapping and point sampling.
Each pixel of the new picture takes the grey level of the source pixel that holds its
centre rotated back (nearest neighbour; no interpolation, so no new grey levels and no
half-covered pixel turned into wall): a pixel is wall when its centre lies in the rotated
wall region, so each edge of a wall or a corridor moves by at most half a pixel's diagonal
(0.71 px) and on average not at all. Point sampling alone can drop a pixel where a
one-pixel wall steps sideways (opening the wall to a flood of free space), so at thin
walls and diagonal steps the links between the centres of 8-adjacent wall pixels are drawn
too (``_draw_wall_links``): they lie
in the rotated wall, so the bound holds, and an 8-connected wall (closed to a 4-connected
flood, as the rules test) stays closed. ``parse_rotation`` reads ``DEG`` or ``random`` (an
angle drawn from the seed by ``angle_for_seed``, from a stream of its own, so the map itself
is the unrotated map of that seed).

Pure numpy; no mission named.
"""

from __future__ import annotations

import copy
import math
from typing import Any, Literal

import numpy as np

from pico_bt.worlds.raster import FREE, Frame

RANDOM: Literal["random"] = "random"
ROTATION_STREAM = 0x5E7A  # the seed's stream for a random angle, apart from the generator's
Rotation = float | Literal["random"]  # degrees counter-clockwise, or drawn from the seed
COORD_DECIMALS = 9  # nm: shared and collinear edges stay so for the rules (0.1 mm did not)


def parse_rotation(text: str) -> Rotation:
    """``DEG`` (a finite number of degrees, counter-clockwise) or ``random``;
    ``ValueError`` with a message saying what would be right otherwise."""
    word = text.strip()
    if word.lower() == RANDOM:
        return RANDOM
    try:
        value = float(word)
    except ValueError:
        raise ValueError(
            f"'{text}' is not an angle: give degrees (e.g. 30, -12.5) or 'random'"
        ) from None
    if not math.isfinite(value):
        raise ValueError(f"'{text}' is not a finite angle in degrees")
    return value


def rotation_text(rotation: Rotation) -> str:
    """The canonical text of a rotation (``random`` or the degrees, ``%g``)."""
    return RANDOM if rotation == RANDOM else f"{float(rotation):g}"


def angle_for_seed(seed: int) -> float:
    """The random rotation of ``seed``: degrees in [0, 360), the same for the same seed."""
    rng = np.random.default_rng([seed, ROTATION_STREAM])
    return float(rng.uniform(0.0, 360.0))


def resolve_rotation(rotation: Rotation, seed: int) -> float:
    """Degrees for ``rotation`` (``random`` drawn from ``seed``)."""
    return angle_for_seed(seed) if rotation == RANDOM else float(rotation)


def rotate_points(points: Any, angle: float) -> Any:
    """A point, or nested lists of points, rotated by ``angle`` (rad) about the origin, as
    lists of floats rounded to 0.1 mm (the shape of the input is kept)."""
    arr = np.asarray(points, dtype=float)
    c, s = math.cos(angle), math.sin(angle)
    x, y = arr[..., 0], arr[..., 1]
    out = np.stack([x * c - y * s, x * s + y * c], axis=-1)
    return np.round(out, COORD_DECIMALS).tolist()


def rotate_image(image: np.ndarray, resolution: float, angle: float) -> np.ndarray:
    """An EMC heightmap (image centre = origin, image-up = +x, image-left = +y) rotated by
    ``angle`` (rad, counter-clockwise in the world) about the world origin; the new picture
    is as large as the rotated one needs and free (255) outside the old one. Nearest-neighbour
    point sampling of the exact inverse map (see the module's note on widths)."""
    src = np.asarray(image, dtype=np.uint8)
    if src.ndim != 2:
        raise ValueError(f"a heightmap is a 2-D grey picture, not an array of shape {src.shape}")
    h, w = src.shape
    c, s = math.cos(angle), math.sin(angle)
    half_x, half_y = h * resolution / 2, w * resolution / 2
    corners = np.array([[sx * half_x, sy * half_y] for sx in (-1, 1) for sy in (-1, 1)])
    ext_x = np.abs(corners[:, 0] * c - corners[:, 1] * s).max()
    ext_y = np.abs(corners[:, 0] * s + corners[:, 1] * c).max()
    out = Frame(
        h=int(math.ceil(2 * ext_x / resolution - 1e-9)),
        w=int(math.ceil(2 * ext_y / resolution - 1e-9)),
        resolution=resolution,
    )
    x, y = out.centres()
    # the source point of each new pixel centre: rotated back by -angle
    sx = x * c + y * s
    sy = -x * s + y * c
    rows = np.floor(h / 2 - sx / resolution).astype(np.int64)
    cols = np.floor(w / 2 - sy / resolution).astype(np.int64)
    inside = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
    result = np.full((out.h, out.w), FREE, dtype=np.uint8)
    result[inside] = src[rows[inside], cols[inside]]
    _draw_wall_links(result, src, out, c, s)
    return result


LINK_STEPS = 5  # points along each link between adjacent wall pixel centres (every 1/4 px)


def _draw_wall_links(result: np.ndarray, src: np.ndarray, out: Frame, c: float, s: float) -> None:
    """Mark, in ``result``, the rotated centre of every thin source wall pixel (one pixel
    across a row or a column) and the pixels on the rotated link between the centres of two
    8-adjacent wall pixels where one is thin or they meet only at a corner (the darker grey
    of the two): a wall that is 8-connected (closed to a 4-connected flood of free
    space, as the rules test), however thin or jagged, stays so; point sampling alone drops
    pixels where a one-pixel wall steps sideways. The links lie inside the rotated wall (or
    through a corner two pixels share), so a pixel they mark has its centre within half a
    pixel's diagonal of the wall, as with point sampling."""
    h, w = src.shape
    res = out.resolution
    wall = src < FREE
    free = np.pad(~wall, 1, constant_values=True)
    # one pixel thick across a row or a column: point sampling may drop it
    thin = wall & ((free[1:-1, :-2] & free[1:-1, 2:]) | (free[:-2, 1:-1] & free[2:, 1:-1]))
    r0, c0, r1, c1, grey = [], [], [], [], []
    for dr, dc in ((0, 0), (0, 1), (1, 0), (1, 1), (1, -1)):
        lo, hi = max(0, -dc), w - max(0, dc)  # the columns cc with cc + dc inside
        a = wall[: h - dr, lo:hi] & wall[dr:, lo + dc : hi + dc]
        if dr and dc:  # a diagonal step: the wall's only link there when both sides are free
            beside = free[1:h, lo + 1 + dc : hi + 1 + dc]  # (r, c + dc)
            below = free[2 : h + 1, lo + 1 : hi + 1]  # (r + 1, c)
            step = beside & below
            a &= step | thin[: h - dr, lo:hi] | thin[dr:, lo + dc : hi + dc]
        else:
            a &= thin[: h - dr, lo:hi] | thin[dr:, lo + dc : hi + dc]
        rr, cc = np.nonzero(a)
        cc = cc + lo
        r0.append(rr)
        c0.append(cc)
        r1.append(rr + dr)
        c1.append(cc + dc)
        grey.append(np.minimum(src[rr, cc], src[rr + dr, cc + dc]))
    ra, ca = np.concatenate(r0), np.concatenate(c0)
    rb, cb = np.concatenate(r1), np.concatenate(c1)
    g = np.concatenate(grey)
    t = np.linspace(0.0, 1.0, LINK_STEPS)[None, :]
    rows = ra[:, None] + (rb - ra)[:, None] * t  # source pixel-centre coordinates
    cols = ca[:, None] + (cb - ca)[:, None] * t
    x = (h / 2 - rows - 0.5) * res  # world, source frame
    y = (w / 2 - cols - 0.5) * res
    nx, ny = x * c - y * s, x * s + y * c  # rotated
    orow = np.floor(out.h / 2 - nx / res).astype(np.int64).ravel()
    ocol = np.floor(out.w / 2 - ny / res).astype(np.int64).ravel()
    gg = np.broadcast_to(g[:, None], rows.shape).ravel()
    ok = (orow >= 0) & (orow < out.h) & (ocol >= 0) & (ocol < out.w)
    np.minimum.at(result, (orow[ok], ocol[ok]), gg[ok])


def _rotate_object(obj: dict[str, Any], angle: float) -> dict[str, Any]:
    out = dict(obj)
    if "polygon" in out and out["polygon"] is not None:
        out["polygon"] = rotate_points(out["polygon"], angle)
    if isinstance(out.get("circle"), dict):
        out["circle"] = {**out["circle"], "center": rotate_points(out["circle"]["center"], angle)}
    if isinstance(out.get("moves"), dict) and "to" in out["moves"]:
        out["moves"] = {**out["moves"], "to": rotate_points(out["moves"]["to"], angle)}
    return out


_ANNOTATION_POINTS = ("corridor", "parking_wall", "finish_line")


def _rotate_annotations(ann: dict[str, Any], angle: float) -> dict[str, Any]:
    out = dict(ann)
    for key in _ANNOTATION_POINTS:
        if out.get(key) is not None:
            out[key] = rotate_points(out[key], angle)
    rooms = []
    for room in out.get("rooms") or []:
        r = dict(room)
        r["polygon"] = rotate_points(r["polygon"], angle)
        r["doors"] = [rotate_points(d, angle) for d in r.get("doors") or []]
        rooms.append(r)
    if "rooms" in out:
        out["rooms"] = rooms
    return out


def wrap_angle(a: float) -> float:
    """``a`` (rad) in [-pi, pi)."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def rotate_document(doc: dict[str, Any], degrees: float) -> dict[str, Any]:
    """A copy of the map document ``doc`` rotated by ``degrees`` counter-clockwise about the
    world origin; its ``name`` gains ``-rotDEG`` and its ``description`` says the angle.

    A heightmap sidecar must carry its picture in memory (``image``: a ``uint8`` array, as
    generators return it); a document naming a picture file, an EMC JSON or a ROS map is
    refused with ``ValueError`` (load and redraw it first). Only the EMC origin is known.
    """
    if not math.isfinite(degrees):
        raise ValueError(f"the rotation must be a finite angle, not {degrees}")
    for key in ("emc_json", "ros_map"):
        if key in doc:
            raise ValueError(f"cannot rotate a map that names '{key}' (a file): only its data")
    if "image" in doc and not isinstance(doc["image"], np.ndarray):
        raise ValueError("cannot rotate a heightmap whose picture is a file; load it first")
    if doc.get("origin", "emc") != "emc":
        raise ValueError(f"cannot rotate a heightmap with origin {doc.get('origin')!r}")
    angle = math.radians(degrees)
    out = {k: copy.deepcopy(v) for k, v in doc.items() if k != "image"}
    if "image" in doc:
        res = float(doc.get("resolution", 0.025))
        out["image"] = rotate_image(doc["image"], res, angle)
    start = doc.get("start", {"x": 0.0, "y": 0.0, "yaw": 0.0})
    sx, sy = rotate_points([start["x"], start["y"]], angle)
    yaw = wrap_angle(float(start.get("yaw", 0.0)) + angle)
    out["start"] = {"x": sx, "y": sy, "yaw": round(yaw, COORD_DECIMALS)}
    if "walls" in doc:
        out["walls"] = [rotate_points(line, angle) for line in doc["walls"]]
    if doc.get("objects"):
        out["objects"] = [_rotate_object(o, angle) for o in doc["objects"]]
    if isinstance(doc.get("annotations"), dict):
        out["annotations"] = _rotate_annotations(doc["annotations"], angle)
    shown = f"{degrees:g}"
    out["name"] = f"{doc['name']}-rot{shown.replace('.', 'p').replace('-', 'm')}"
    out["description"] = (
        f"{str(doc['description']).rstrip('.')}; rotated {degrees:.1f} deg counter-clockwise "
        "about the origin."
    )
    # keep the key order of the input (start first where it was)
    return {k: out[k] for k in [*doc.keys(), *[k for k in out if k not in doc]]}
