"""Features of one scan: corners and doors, with the evidence behind each.

After the team's detection design (``specs/mission.md``, "Their building blocks"), on the
wall lines of ``pico_bt.perception.lines`` (split-and-merge, Pavlidis & Horowitz 1974; Nguyen et
al. 2005):

* **Corners**: where the points leave a fitted wall line and follow another one, two lines
  of one breakpoint cluster meet at an angle of at least ``min_corner_angle``. The corner is
  the crossing of the two total-least-squares lines (not the last scan point, which lies up
  to a beam spacing short of it), kept if both lines end within ``max_corner_gap`` of it.
  It is *concave* when the points come back closer (the second wall turns toward the robot:
  a room corner seen from inside) and *convex* when they go on farther (the wall turns away:
  the jamb of an opening seen from the room it leads out of, the outer corner of a pillar).
  The crossing of two fitted lines does not depend on the order in which they are followed,
  so the right-to-left and left-to-right searches give the same corners: they are found once.
* **Doors**: ``exits.detect_exits`` run right to left and left to right (each follows a
  wall line until the points leave it and come back *farther*, and takes the first and second
  door points where the deviation starts and where the points rejoin the extrapolated line).
  Results of the two searches that coincide (centres within ``coincide_distance``) are
  averaged; a door found in one direction only (an opening flush with a side wall is seen
  only from the other wall) is kept with that one sighting.

Every feature carries its evidence: the indices of its lines in ``ScanFeatures.lines`` and
their RMS residuals, and for doors the per-direction ``Exit`` results themselves.

Everything is in the robot frame (x forward, y left), metres and radians.
``to_frame`` moves a scan's features into another frame (e.g. odometry, to combine the
scans taken before and after a turn).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field, replace

import numpy as np

from pico_bt.core.io import FloatArray
from pico_bt.core.scan import ScanPoints
from pico_bt.perception.exits import Exit, ExitParams, ScanDirection, detect_exits, line_crossing
from pico_bt.perception.lines import LineSegment, ScanLines, segment_scan

__all__ = [
    "Corner",
    "CornerKind",
    "Door",
    "FeatureParams",
    "ScanFeatures",
    "average_exits",
    "detect_corners",
    "detect_doors",
    "extract_features",
    "to_frame",
]


@dataclass(frozen=True)
class FeatureParams:
    """Corners and doors of one scan."""

    exits: ExitParams = field(default_factory=ExitParams)
    # rad, two walls meeting at this angle or more make a corner: room corners are about 90
    # degrees, a slightly crooked wall bends by a few.
    min_corner_angle: float = math.radians(45.0)
    # m, both lines must end this close to their crossing (two beam spacings at 5 m, 60 deg):
    # farther, something hides the corner.
    max_corner_gap: float = 0.1
    # m, door centres of the two search directions this close are the same door (about twice
    # the jamb error at 3 m).
    coincide_distance: float = 0.1


class CornerKind(enum.Enum):
    CONCAVE = "concave"  # the second wall comes back toward the robot (a room corner)
    CONVEX = "convex"  # the second wall turns away from the robot (a jamb, a pillar)


@dataclass(frozen=True, eq=False)
class Corner:
    """Two wall lines of one cluster meeting at an angle, robot frame."""

    xy: FloatArray  # (2,), m: the crossing of the two lines
    kind: CornerKind
    angle: float  # rad, between the two walls' directions (90 deg for a square corner)
    lines: tuple[int, int]  # indices into ScanFeatures.lines, in beam order
    residuals: tuple[float, float]  # m, RMS residuals of the two lines
    gaps: tuple[float, float]  # m, from each line's end to the crossing


@dataclass(frozen=True, eq=False)
class Door:
    """A door (exit) 0.5-1.5 m wide, robot frame; jambs in beam order (right, then left)."""

    first: FloatArray  # (2,), m, right jamb (lower beam index)
    second: FloatArray  # (2,), m, left jamb
    centre: FloatArray  # (2,), m
    width: float  # m, |second - first|
    normal: FloatArray  # (2,), unit, away from the robot, out through the door
    incidence: float  # rad, between the normal and the line of sight to the centre
    directions: tuple[ScanDirection, ...]  # the searches that found it
    sightings: tuple[Exit, ...]  # their results (the evidence), in ``directions`` order
    disagreement: float  # m, largest jamb distance between the searches (0 for one)

    @property
    def lines(self) -> tuple[int, ...]:
        """Indices into ScanFeatures.lines of the wall lines behind the door (sorted, unique)."""
        return tuple(sorted({i for ex in self.sightings for i in ex.lines}))


@dataclass(frozen=True, eq=False)
class ScanFeatures:
    """The features of one scan and the lines they were found on."""

    corners: tuple[Corner, ...]
    doors: tuple[Door, ...]
    lines: tuple[LineSegment, ...]
    timestamp: float = 0.0


# --- corners ------------------------------------------------------------------------------


def detect_corners(
    lines: tuple[LineSegment, ...], params: FeatureParams = FeatureParams()
) -> tuple[Corner, ...]:
    """Corners between consecutive wall lines of one cluster (module docstring)."""
    found: list[Corner] = []
    for i in range(len(lines) - 1):
        a, b = lines[i], lines[i + 1]
        if a.cluster != b.cluster:
            continue  # a jump between them: an occlusion, not a corner
        angle = math.acos(min(1.0, abs(float(a.direction @ b.direction))))
        if angle < params.min_corner_angle:
            continue
        xy = line_crossing(a, b)
        if xy is None:
            continue
        gaps = (float(np.hypot(*(a.end - xy))), float(np.hypot(*(b.start - xy))))
        if max(gaps) > params.max_corner_gap:
            continue
        # concave when the second wall's far end lies in front of the first wall's line
        concave = float(a.signed_distance(b.end[None, :])[0]) < 0.0
        found.append(
            Corner(
                xy=xy,
                kind=CornerKind.CONCAVE if concave else CornerKind.CONVEX,
                angle=angle,
                lines=(i, i + 1),
                residuals=(a.rms, b.rms),
                gaps=gaps,
            )
        )
    return tuple(found)


# --- doors --------------------------------------------------------------------------------


def _jambs_in_beam_order(ex: Exit) -> tuple[FloatArray, FloatArray]:
    """(right jamb, left jamb): a left-to-right search meets the left jamb first."""
    if ex.direction is ScanDirection.RIGHT_TO_LEFT:
        return ex.first, ex.second
    return ex.second, ex.first


def average_exits(exits: tuple[Exit, ...]) -> Door:
    """One door from coincident exits of the searches (their jambs and normals averaged)."""
    jambs = [_jambs_in_beam_order(ex) for ex in exits]
    first = np.mean([j[0] for j in jambs], axis=0)
    second = np.mean([j[1] for j in jambs], axis=0)
    normal = np.sum([ex.normal for ex in exits], axis=0)
    normal = normal / np.hypot(*normal)
    centre = 0.5 * (first + second)
    dist = float(np.hypot(*centre))
    incidence = math.acos(min(1.0, float(centre @ normal) / dist)) if dist > 0 else 0.0
    disagreement = 0.0
    for a in jambs:
        for b in jambs:
            d = max(float(np.hypot(*(a[0] - b[0]))), float(np.hypot(*(a[1] - b[1]))))
            disagreement = max(disagreement, d)
    return Door(
        first=first,
        second=second,
        centre=centre,
        width=float(np.hypot(*(second - first))),
        normal=normal,
        incidence=incidence,
        directions=tuple(ex.direction for ex in exits),
        sightings=exits,
        disagreement=disagreement,
    )


def detect_doors(
    points: ScanPoints, lines: ScanLines, params: FeatureParams = FeatureParams()
) -> tuple[Door, ...]:
    """Doors found searching right to left and left to right, coincident ones averaged."""
    r2l = detect_exits(points, params.exits, lines, ScanDirection.RIGHT_TO_LEFT)
    l2r = list(detect_exits(points, params.exits, lines, ScanDirection.LEFT_TO_RIGHT))
    doors: list[Door] = []
    for ex in r2l:
        best, best_d = -1, params.coincide_distance
        for k, other in enumerate(l2r):
            d = float(np.hypot(*(ex.centre - other.centre)))
            if d <= best_d:
                best, best_d = k, d
        if best >= 0:
            doors.append(average_exits((ex, l2r.pop(best))))
        else:
            doors.append(average_exits((ex,)))
    doors.extend(average_exits((ex,)) for ex in l2r)
    doors.sort(key=lambda d: math.atan2(float(d.centre[1]), float(d.centre[0])))
    return tuple(doors)


# --- one scan -----------------------------------------------------------------------------


def extract_features(
    points: ScanPoints,
    params: FeatureParams = FeatureParams(),
    lines: ScanLines | None = None,
) -> ScanFeatures:
    """Lines, corners and doors (both search directions) of one scan."""
    sl = lines if lines is not None else segment_scan(points, params.exits.lines)
    return ScanFeatures(
        corners=detect_corners(sl.lines, params),
        doors=detect_doors(points, sl, params),
        lines=sl.lines,
        timestamp=points.timestamp,
    )


def to_frame(features: ScanFeatures, pose: tuple[float, float, float]) -> ScanFeatures:
    """The corners and doors moved into the frame in which the robot stands at ``pose``
    (x, y in m, yaw in rad). The lines and per-direction evidence stay in the robot frame."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s], [s, c]])
    shift = np.array([x, y])

    def point(p: FloatArray) -> FloatArray:
        return np.asarray(rot @ p + shift)

    corners = tuple(replace(k, xy=point(k.xy)) for k in features.corners)
    doors = tuple(
        replace(
            d,
            first=point(d.first),
            second=point(d.second),
            centre=point(d.centre),
            normal=np.asarray(rot @ d.normal),
        )
        for d in features.doors
    )
    return replace(features, corners=corners, doors=doors)
