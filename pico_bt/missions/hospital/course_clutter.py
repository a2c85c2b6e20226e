"""Clutter in course-style hospitals: cabinets along room walls and unmapped obstacles.

Cabinets (0.4-0.6 m deep boxes) stand against room walls away from the doors; obstacles
the annotations do not know (free-standing lines, slanted walls leaning off a wall,
triangles, arcs) stand in rooms and, leaning off a side wall, in the hallway. Each leaves
``PASSAGE_M`` to everything else (a slanted wall touches its own wall at one end only), and
none stands in the strip in front of a doorway or near the start. Metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pico_bt.missions.hospital.course_layout import Layout, Space, _m
from pico_bt.missions.hospital.generator import _edge_points
from pico_bt.worlds.layout_checks import dist_to_segs, loop_segs, round_to

PASSAGE_M = 0.6  # every obstacle leaves at least this between it and anything else
CABINET_DEPTH_M = (0.4, 0.6)
CABINET_WIDTH_M = (0.4, 1.0)
CABINETS_PER_ROOM = (0, 2)
OBSTACLES_PER_ROOM = (0, 2)
HALLWAY_OBSTACLES = (0, 2)
LINE_LENGTH_M = (0.5, 1.2)
SLANT_LENGTH_M = (0.5, 1.1)
TRIANGLE_SIDE_M = (0.3, 0.6)
ARC_RADIUS_M = (0.3, 0.7)
ARC_SPAN_RAD = (math.radians(60), math.radians(160))
ARC_PIECES = 8
DOOR_FRONT_M = 1.0  # nothing stands in this strip in front of (and behind) a door
START_FREE_M = 1.5  # no obstacle this close to the start


def _seg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.array([[a[0], a[1], b[0], b[1]]], dtype=float)


def _door_strips(lay: Layout) -> list[np.ndarray]:
    """For each opening: its span (m) as a segment, for the keep-clear strips."""
    return [np.asarray(_edge_points(o.edge), dtype=float) for o in lay.openings]


def _near_door(pts: np.ndarray, doors: list[np.ndarray], reach: float) -> bool:
    """Whether any point is within ``DOOR_FRONT_M + reach`` of an opening's span."""
    for d in doors:
        if float(dist_to_segs(pts, d.reshape(1, 4)).min()) < DOOR_FRONT_M + reach:
            return True
    return False


def _cabinets(
    rng: np.random.Generator, lay: Layout, doors: list[np.ndarray]
) -> tuple[list[np.ndarray], list[list[list[float]]]]:
    """Cabinets against room walls: (outlines as closed polygons, open polylines from wall
    to wall for the vector map)."""
    boxes: list[np.ndarray] = []
    lines: list[list[list[float]]] = []
    for s in lay.spaces:
        if s.kind != "room":
            continue
        for _ in range(int(rng.integers(CABINETS_PER_ROOM[0], CABINETS_PER_ROOM[1] + 1))):
            for _ in range(20):
                side = "NSEW"[int(rng.integers(4))]
                w = round_to(rng.uniform(*CABINET_WIDTH_M), 2)
                d = round_to(rng.uniform(*CABINET_DEPTH_M), 2)
                x0, y0, x1, y1 = _m(s.x0), _m(s.y0), _m(s.x1), _m(s.y1)
                if side in "NS":
                    u = round_to(rng.uniform(x0, x1 - w), 2)
                    yw = y1 if side == "N" else y0
                    yi = yw - d if side == "N" else yw + d
                    poly = np.array([[u, yw], [u, yi], [u + w, yi], [u + w, yw]])
                else:
                    u = round_to(rng.uniform(y0, y1 - w), 2)
                    xw = x1 if side == "E" else x0
                    xi = xw - d if side == "E" else xw + d
                    poly = np.array([[xw, u], [xi, u], [xi, u + w], [xw, u + w]])
                if _near_door(poly, doors, 0.0):
                    continue
                # a box flush into a corner, or 0.6 m from it and from every other box
                corner_gap = float(
                    min(
                        abs(poly[:, 0].min() - x0), abs(x1 - poly[:, 0].max()),
                        abs(poly[:, 1].min() - y0), abs(y1 - poly[:, 1].max()),
                    )
                )  # fmt: skip
                if (
                    1e-6 < corner_gap < PASSAGE_M
                    and side in "NS"
                    and (
                        abs(poly[:, 0].min() - x0) < PASSAGE_M
                        or abs(x1 - poly[:, 0].max()) < PASSAGE_M
                    )
                ):
                    continue
                if (
                    1e-6 < corner_gap < PASSAGE_M
                    and side in "EW"
                    and (
                        abs(poly[:, 1].min() - y0) < PASSAGE_M
                        or abs(y1 - poly[:, 1].max()) < PASSAGE_M
                    )
                ):
                    continue
                if any(float(dist_to_segs(poly, loop_segs(b)).min()) < PASSAGE_M for b in boxes):
                    continue
                boxes.append(poly)
                lines.append(poly.tolist())
                break
    return boxes, lines


def _obstacle_shape(
    rng: np.random.Generator, kind: str, centre: np.ndarray
) -> tuple[np.ndarray, bool]:
    """(segments (K, 4) m, filled) of one obstacle of ``kind`` about ``centre``."""
    a = float(rng.uniform(0.0, math.pi))
    u = np.array([math.cos(a), math.sin(a)])
    if kind == "line":
        half = 0.5 * float(rng.uniform(*LINE_LENGTH_M))
        return _seg(centre - half * u, centre + half * u), False
    if kind == "triangle":
        side = float(rng.uniform(*TRIANGLE_SIDE_M))
        r = side / math.sqrt(3.0)
        pts = np.array(
            [centre + r * np.array([math.cos(a + k * 2 * math.pi / 3), math.sin(a + k * 2 * math.pi / 3)]) for k in range(3)]
        )  # fmt: skip
        return loop_segs(pts), True
    # an arc
    radius = float(rng.uniform(*ARC_RADIUS_M))
    span = float(rng.uniform(*ARC_SPAN_RAD))
    t = a + np.linspace(-span / 2, span / 2, ARC_PIECES + 1)
    pts = centre + radius * np.column_stack([np.cos(t), np.sin(t)]) - radius * u
    return np.hstack([pts[:-1], pts[1:]]), False


def _slanted(
    rng: np.random.Generator, space: Space, max_reach: float
) -> tuple[np.ndarray, np.ndarray]:
    """A slanted wall leaning off one of ``space``'s walls: (segment, anchor point)."""
    side = "NSEW"[int(rng.integers(4))]
    x0, y0, x1, y1 = _m(space.x0), _m(space.y0), _m(space.x1), _m(space.y1)
    lean = float(rng.uniform(math.radians(25), math.radians(65)))
    length = float(rng.uniform(*SLANT_LENGTH_M))
    reach = min(length * math.sin(lean), max_reach)
    length = reach / math.sin(lean)
    run = length * math.cos(lean) * (1 if rng.random() < 0.5 else -1)
    if side in "NS":
        x = float(rng.uniform(x0 + 0.3, x1 - 0.3))
        yw = y1 if side == "N" else y0
        inward = -1.0 if side == "N" else 1.0
        anchor = np.array([x, yw])
        tip = np.array([x + run, yw + inward * reach])
    else:
        y = float(rng.uniform(y0 + 0.3, y1 - 0.3))
        xw = x1 if side == "E" else x0
        inward = -1.0 if side == "E" else 1.0
        anchor = np.array([xw, y])
        tip = np.array([xw + inward * reach, y + run])
    return _seg(anchor, tip), anchor


@dataclass
class Clutter:
    cabinets: list[np.ndarray]  # closed outlines (m)
    cabinet_lines: list[list[list[float]]]  # open polylines from wall to wall
    obstacles: list[tuple[str, np.ndarray, bool]]  # (kind, segments, filled)


def _room_of(lay: Layout, p: np.ndarray) -> int | None:
    for k, s in enumerate(lay.spaces):
        if s.contains_m(p):
            return k
    return None


def clutter(rng: np.random.Generator, lay: Layout, start: np.ndarray, walls: np.ndarray) -> Clutter:
    """Cabinets and unmapped obstacles, each leaving ``PASSAGE_M`` to everything else."""
    doors = _door_strips(lay)
    boxes, box_lines = _cabinets(rng, lay, doors)
    solid = [walls] + [loop_segs(b) for b in boxes]
    placed: list[tuple[str, np.ndarray, bool]] = []

    def clear(segs: np.ndarray, skip_anchor: np.ndarray | None = None) -> bool:
        pts = np.vstack([segs[:, 0:2], segs[:, 2:4], 0.5 * (segs[:, 0:2] + segs[:, 2:4])])
        dense = np.vstack(
            [np.linspace(s[0:2], s[2:4], 8) for s in segs]
        )  # samples along every piece
        full = np.vstack([pts, dense])
        pts = full
        if skip_anchor is not None:  # a slanted wall touches its wall at the anchor only
            pts = full[np.hypot(*(full - skip_anchor).T) > PASSAGE_M + 0.05]
            # ... and nothing else near the anchor: the other pieces keep PASSAGE_M from it
            others = np.vstack(
                [np.zeros((0, 4))] + [o[1] for o in placed] + [loop_segs(b) for b in boxes]
            )
            if len(others) and float(dist_to_segs(full, others).min()) < PASSAGE_M:
                return False
        others = np.vstack(solid + [o[1] for o in placed])
        if len(pts) and float(dist_to_segs(pts, others).min()) < PASSAGE_M:
            return False
        if float(np.hypot(*(full - start).T).min()) < START_FREE_M:
            return False
        return not _near_door(full, doors, 0.0)

    for k, s in enumerate(lay.spaces):
        if s.kind == "arm":
            count = (
                int(rng.integers(HALLWAY_OBSTACLES[0], HALLWAY_OBSTACLES[1] + 1)) if k == 0 else 0
            )
            width = min(_m(s.x1 - s.x0), _m(s.y1 - s.y0))
            for _ in range(count):
                for _ in range(30):
                    seg, anchor = _slanted(rng, s, width - PASSAGE_M - 0.05)
                    if clear(seg, anchor):
                        placed.append(("slanted", seg, False))
                        break
            continue
        for _ in range(int(rng.integers(OBSTACLES_PER_ROOM[0], OBSTACLES_PER_ROOM[1] + 1))):
            kind = ["line", "slanted", "triangle", "arc"][int(rng.integers(4))]
            for _ in range(30):
                if kind == "slanted":
                    seg, anchor = _slanted(rng, s, 1.0)
                    ok = clear(seg, anchor)
                    filled = False
                else:
                    c = np.array(
                        [rng.uniform(_m(s.x0) + 0.7, _m(s.x1) - 0.7), rng.uniform(_m(s.y0) + 0.7, _m(s.y1) - 0.7)]
                    )  # fmt: skip
                    seg, filled = _obstacle_shape(rng, kind, c)
                    ok = all(s.contains_m(p, 0.3) for p in seg[:, 0:2]) and clear(seg)
                if ok:
                    placed.append((kind, np.round(seg, 3), filled))
                    break
    return Clutter(boxes, box_lines, placed)
