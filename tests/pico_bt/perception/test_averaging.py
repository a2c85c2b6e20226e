"""Averaging corners and doors over stationary scans."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pytest

from pico_bt.perception.averaging import AveragingParams, average_features
from pico_bt.perception.exits import ScanDirection
from pico_bt.perception.features import (
    Corner,
    CornerKind,
    Door,
    ScanFeatures,
    extract_features,
    to_frame,
)
from tests.pico_bt.perception.scenes import closed_room, points_of
from tests.pico_bt.perception.test_features import (
    HALLWAY_DOORS,
    ROOM_A_CORNERS,
    door_error,
    hospital,
)


def _corner(x: float, y: float, kind: CornerKind = CornerKind.CONCAVE) -> Corner:
    return Corner(
        xy=np.array([x, y]),
        kind=kind,
        angle=math.pi / 2,
        lines=(0, 1),
        residuals=(0.005, 0.005),
        gaps=(0.0, 0.0),
    )


def _door(first: tuple[float, float], second: tuple[float, float]) -> Door:
    f, s = np.asarray(first, float), np.asarray(second, float)
    return Door(
        first=f,
        second=s,
        centre=0.5 * (f + s),
        width=float(np.hypot(*(s - f))),
        normal=np.array([1.0, 0.0]),
        incidence=0.0,
        directions=(ScanDirection.RIGHT_TO_LEFT,),
        sightings=(),
        disagreement=0.0,
    )


def _scan(corners: Sequence[Corner] = (), doors: Sequence[Door] = ()) -> ScanFeatures:
    return ScanFeatures(tuple(corners), tuple(doors), ())


# --- the rule -----------------------------------------------------------------------------


@pytest.mark.parametrize(("seen", "kept"), [(4, False), (5, True), (10, True)])
def test_kept_only_if_seen_in_half_the_scans(seen: int, kept: bool) -> None:
    scans = [_scan([_corner(2.0, 1.0)] if k < seen else []) for k in range(10)]
    avg = average_features(scans)
    assert avg.scans == 10
    assert (len(avg.corners) == 1) is kept
    if kept:
        assert avg.corners[0].seen == seen and avg.corners[0].scans == 10


def test_average_and_spread() -> None:
    rng = np.random.default_rng(1)
    offsets = rng.normal(0.0, 0.01, (10, 2))
    scans = [_scan([_corner(2.0 + dx, 1.0 + dy)]) for dx, dy in offsets]
    (c,) = average_features(scans).corners
    np.testing.assert_allclose(c.xy, np.array([2.0, 1.0]) + offsets.mean(axis=0))
    expected = math.sqrt(np.mean(np.sum((offsets - offsets.mean(axis=0)) ** 2, axis=1)))
    assert c.spread == pytest.approx(expected)
    assert len(c.sightings) == 10


@pytest.mark.parametrize(("apart", "tracks"), [(0.05, 1), (0.2, 2)])
def test_match_distance(apart: float, tracks: int) -> None:
    # one corner seen alternately at two places `apart` metres apart
    scans = [_scan([_corner(2.0 + (apart if k % 2 else 0.0), 1.0)]) for k in range(10)]
    avg = average_features(scans)
    assert len(avg.corners) == tracks
    assert sum(c.seen for c in avg.corners) == 10


def test_two_features_in_one_scan_stay_apart() -> None:
    scans = [_scan([_corner(2.0, 1.0), _corner(2.05, 1.0)]) for _ in range(10)]
    avg = average_features(scans)
    assert len(avg.corners) == 2
    assert all(c.seen == 10 and c.spread == pytest.approx(0.0) for c in avg.corners)


def test_corner_kinds_do_not_mix() -> None:
    scans = [
        _scan([_corner(2.0, 1.0, CornerKind.CONCAVE if k % 2 else CornerKind.CONVEX)])
        for k in range(10)
    ]
    kinds = sorted(c.kind.value for c in average_features(scans).corners)
    assert kinds == ["concave", "convex"]


def test_doors_match_with_their_jambs_either_way_round() -> None:
    scans = [
        _scan(doors=[_door((3.0, -0.4), (3.0, 0.4)) if k % 2 else _door((3.0, 0.41), (3.0, -0.39))])
        for k in range(10)
    ]
    (d,) = average_features(scans).doors
    assert d.seen == 10
    # in the order of the first sighting
    np.testing.assert_allclose(d.first, (3.0, 0.405))
    np.testing.assert_allclose(d.second, (3.0, -0.395))
    assert d.width == pytest.approx(0.8)
    assert d.spread == pytest.approx(0.005)
    np.testing.assert_allclose(d.normal, (1.0, 0.0))


def test_fraction_and_count_are_parameters() -> None:
    scans = [_scan([_corner(2.0, 1.0)] if k < 3 else []) for k in range(5)]
    assert len(average_features(scans).corners) == 1  # 3 of 5
    assert average_features(scans, AveragingParams(min_fraction=0.7)).corners == ()
    assert AveragingParams().scans == 10


def test_no_scans() -> None:
    avg = average_features([])
    assert avg.corners == () and avg.doors == () and avg.scans == 0


# --- on simulated scans -------------------------------------------------------------------


def test_ten_stationary_scans_in_a_room() -> None:
    pose = (3.0, 2.2, -math.pi / 2 + 0.4)  # in room A, its door and two corners in view
    scans = [
        to_frame(
            extract_features(points_of(hospital(), pose, seed=k, dropout=0.01, spurious=5)), pose
        )
        for k in range(10)
    ]
    avg = average_features(scans)
    assert len(avg.doors) == 1
    (door,) = avg.doors
    assert door.seen == 10
    assert door_error(door, HALLWAY_DOORS["A"]) < 0.02
    assert door.spread < 0.01
    assert len(avg.corners) >= 2
    # the south-east corner is well inside the view: seen every time; the north-east one is
    # at the edge of the view (its north wall a few beams long), seen in most scans
    assert max(c.seen for c in avg.corners) == 10
    for c in avg.corners:
        assert min(math.dist(tuple(c.xy), p) for p in ROOM_A_CORNERS) < 0.02
        assert c.spread < 0.01


def test_a_door_faked_by_lost_beams_in_a_few_scans_is_rejected() -> None:
    """A burst of 50 invalid beams (0.6 m of wall at 3 m) looks like an opening in 3 scans."""
    world = closed_room()
    pose = (3.0, 3.0, 0.0)
    scans = []
    for k in range(10):
        blank = (475, 525) if k in (2, 5, 7) else None
        pts = points_of(world, pose, seed=k, dropout=0.01, spurious=3, blank=blank)
        scans.append(extract_features(pts))
    assert sum(len(s.doors) for s in scans) == 3  # each faked scan shows the false door
    avg = average_features(scans)
    assert avg.doors == ()
    assert len(avg.corners) == 2  # the two corners of the east wall
