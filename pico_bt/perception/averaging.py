"""Feature averaging over stationary scans: keep what is seen in most of them.

The team's rule (``specs/mission.md``, "Their building blocks"): stand still, take 10 scans,
keep a corner or exit only if it was seen in at least 5 of them within a distance threshold,
and store the average. A false feature of one scan (a burst of lost beams that looks like an
opening, a stray return) rarely repeats; a real one is seen every time.

Method: sightings are associated with tracks scan by scan, by global nearest neighbour with
a gate (Bar-Shalom & Fortmann, *Tracking and Data Association*, 1988, the simplest form):
within one scan the closest (sighting, track) pairs within ``match_distance`` are joined
first, each track taking at most one sighting per scan; the rest start new tracks. A
track's position is the mean of its sightings. Tracks seen in at least ``min_fraction`` of
the scans are kept, with their mean and spread (the RMS distance of the sightings from the
mean, m). Corners match corners of the same kind; doors match by both jambs, in either
order (a door seen from the other side, or in scans taken before and after a turn, has its
jambs the other way round).

The scans must share a frame: the robot frame for a robot that stands still, or a common
frame after ``pico_bt.perception.features.to_frame``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TypeVar

import numpy as np

from pico_bt.core.io import FloatArray
from pico_bt.perception.features import Corner, CornerKind, Door, ScanFeatures

# Float slack when turning a fraction of the scans into a count (0.3 * 10 is 3.0000000000000004).
_COUNT_EPS = 1e-9

__all__ = [
    "AveragedCorner",
    "AveragedDoor",
    "AveragedFeatures",
    "AveragingParams",
    "average_features",
]


@dataclass(frozen=True)
class AveragingParams:
    # the team stood still for 10 scans (the number a caller should collect)
    scans: int = 10
    # a feature must be seen in at least this fraction of the scans (the team's 5 of 10)
    min_fraction: float = 0.5
    # m, sightings this close are the same feature: ten times the scatter of a stationary
    # robot's features at 3 m, and under half the 0.5 m narrowest door.
    match_distance: float = 0.1


@dataclass(frozen=True, eq=False)
class AveragedCorner:
    xy: FloatArray  # (2,), m, mean of the sightings
    spread: float  # m, RMS distance of the sightings from ``xy``
    kind: CornerKind
    angle: float  # rad, mean angle between the walls
    seen: int  # scans it was seen in
    scans: int  # scans averaged
    sightings: tuple[Corner, ...]


@dataclass(frozen=True, eq=False)
class AveragedDoor:
    first: FloatArray  # (2,), m, mean of the first jambs (in the first sighting's order)
    second: FloatArray  # (2,), m
    centre: FloatArray  # (2,), m
    width: float  # m, |second - first|
    normal: FloatArray  # (2,), unit, mean normal
    spread: float  # m, the larger RMS scatter of the two jambs
    width_spread: float  # m, standard deviation of the sighted widths
    seen: int
    scans: int
    sightings: tuple[Door, ...]  # as sighted (their jambs may be the other way round)


@dataclass(frozen=True, eq=False)
class AveragedFeatures:
    corners: tuple[AveragedCorner, ...]
    doors: tuple[AveragedDoor, ...]
    scans: int


@dataclass
class _Track:
    """Sightings of one feature; ``points`` are (k, 2) stacked positions (jambs for doors)."""

    features: list[Corner | Door] = field(default_factory=list)
    points: list[FloatArray] = field(default_factory=list)

    def mean(self) -> FloatArray:
        return np.asarray(np.mean(self.points, axis=0))


def _corner_distance(track: _Track, c: Corner) -> tuple[float, FloatArray]:
    first = track.features[0]
    assert isinstance(first, Corner)
    if first.kind is not c.kind:
        return math.inf, c.xy[None, :]
    return float(np.hypot(*(track.mean()[0] - c.xy))), c.xy[None, :]


def _door_distance(track: _Track, d: Door) -> tuple[float, FloatArray]:
    """The larger jamb distance to the track's mean jambs, in the better order."""
    m = track.mean()
    same = np.vstack([d.first, d.second])
    swapped = same[::-1]
    ds = float(np.max(np.hypot(*(same - m).T)))
    dw = float(np.max(np.hypot(*(swapped - m).T)))
    return (ds, same) if ds <= dw else (dw, swapped)


F = TypeVar("F", Corner, Door)


def _associate(
    scans: Sequence[Sequence[F]],
    distance: Callable[[_Track, F], tuple[float, FloatArray]],
    params: AveragingParams,
) -> list[_Track]:
    """Global-nearest-neighbour association of the sightings of all scans into tracks.

    ``distance(track, sighting)`` is the gate distance and the sighting's points aligned
    with the track's (the jambs of a door in the track's order).
    """
    tracks: list[_Track] = []
    for sightings in scans:
        pairs: list[tuple[float, int, int, FloatArray]] = []
        for si, f in enumerate(sightings):
            for ti, t in enumerate(tracks):
                d, pts = distance(t, f)
                if d <= params.match_distance:
                    pairs.append((d, si, ti, pts))
        pairs.sort(key=lambda p: p[0])
        used_s: set[int] = set()
        used_t: set[int] = set()
        for _, si, ti, pts in pairs:
            if si in used_s or ti in used_t:
                continue
            used_s.add(si)
            used_t.add(ti)
            tracks[ti].features.append(sightings[si])
            tracks[ti].points.append(pts)
        for si, f in enumerate(sightings):
            if si not in used_s:
                pts = f.xy[None, :] if isinstance(f, Corner) else np.vstack([f.first, f.second])
                tracks.append(_Track([f], [pts]))
    return tracks


def _rms_spread(points: FloatArray, mean: FloatArray) -> float:
    """RMS distance of ``points`` (k, 2) from ``mean`` (2,), m."""
    return float(np.sqrt(np.mean(np.sum((points - mean) ** 2, axis=1))))


def _averaged_corner(t: _Track, n_scans: int) -> AveragedCorner:
    corners = tuple(f for f in t.features if isinstance(f, Corner))
    pts = np.vstack(t.points)
    xy = pts.mean(axis=0)
    return AveragedCorner(
        xy=xy,
        spread=_rms_spread(pts, xy),
        kind=corners[0].kind,
        angle=float(np.mean([c.angle for c in corners])),
        seen=len(corners),
        scans=n_scans,
        sightings=corners,
    )


def _averaged_door(t: _Track, n_scans: int) -> AveragedDoor:
    doors = tuple(f for f in t.features if isinstance(f, Door))
    jambs = np.stack(t.points)  # (k, 2 jambs, 2)
    first, second = jambs[:, 0].mean(axis=0), jambs[:, 1].mean(axis=0)
    ref = doors[0].normal
    normal = np.sum([d.normal if float(d.normal @ ref) >= 0 else -d.normal for d in doors], axis=0)
    normal = normal / np.hypot(*normal)
    widths = np.hypot(*(jambs[:, 1] - jambs[:, 0]).T)
    return AveragedDoor(
        first=first,
        second=second,
        centre=0.5 * (first + second),
        width=float(np.hypot(*(second - first))),
        normal=normal,
        spread=max(_rms_spread(jambs[:, 0], first), _rms_spread(jambs[:, 1], second)),
        width_spread=float(np.std(widths)),
        seen=len(doors),
        scans=n_scans,
        sightings=doors,
    )


def average_features(
    scans: Sequence[ScanFeatures], params: AveragingParams = AveragingParams()
) -> AveragedFeatures:
    """The corners and doors seen in at least ``min_fraction`` of ``scans``, averaged."""
    n = len(scans)
    if n == 0:
        return AveragedFeatures((), (), 0)
    need = max(1, math.ceil(params.min_fraction * n - _COUNT_EPS))  # 5 of 10, 3 of 5, 1 of 1
    corner_tracks = _associate([s.corners for s in scans], _corner_distance, params)
    door_tracks = _associate([s.doors for s in scans], _door_distance, params)
    corners = tuple(_averaged_corner(t, n) for t in corner_tracks if len(t.features) >= need)
    doors = tuple(_averaged_door(t, n) for t in door_tracks if len(t.features) >= need)
    return AveragedFeatures(corners, doors, n)
