"""pico_bt.perception.openings: the depth seen through a gap, and the free way ahead."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.perception.openings import (
    DepthParams,
    DepthVerdict,
    depth_verdict,
    free_ahead,
    free_along,
    opening_depth,
    walls_beside,
)
from tests.scans import scan_of_walls

GAP = (np.array([2.0, -0.4]), np.array([2.0, 0.4]))  # a 0.8 m gap 2 m ahead, square on


def wall_with_gap(behind: float | None) -> list:
    """A wall across the front at x = 2 with the gap; behind it a back wall ``behind`` m
    further (a recess), or a corridor 4 m long (None)."""
    walls = [((2.0, -3.0), (2.0, -0.4)), ((2.0, 0.4), (2.0, 3.0))]
    if behind is None:
        walls += [((2.0, -0.4), (6.0, -0.4)), ((2.0, 0.4), (6.0, 0.4))]
    else:
        x = 2.0 + behind
        walls += [((2.0, -0.4), (x, -0.4)), ((2.0, 0.4), (x, 0.4)), ((x, -0.4), (x, 0.4))]
    return walls


def test_a_corridor_is_deep_and_a_recess_is_as_deep_as_it_is() -> None:
    deep = opening_depth(scan_of_walls(*wall_with_gap(None)), *GAP)
    assert deep > 4.0  # down the corridor and out of it (nothing within range beyond)
    recess = opening_depth(scan_of_walls(*wall_with_gap(0.4)), *GAP)
    assert recess == pytest.approx(0.4, abs=0.02)


def test_depth_needs_beams_through_the_gap() -> None:
    assert (
        opening_depth(
            scan_of_walls(*wall_with_gap(None)), np.array([2.0, 0.4]), np.array([2.0, 0.4001])
        )
        == 0.0
    )


@pytest.mark.parametrize(
    ("depth", "incidence", "verdict"),
    [
        (1.01, 0.0, DepthVerdict.DEEP),
        (0.99, 0.0, DepthVerdict.UNKNOWN),  # 0.6 of the 1 m a corridor would show: not less
        (0.59, 0.0, DepthVerdict.SHALLOW),
        (0.3, math.radians(70), DepthVerdict.UNKNOWN),  # 0.8 / tan 70 = 0.29: as a corridor shows
        (0.15, math.radians(70), DepthVerdict.SHALLOW),
    ],
)
def test_depth_verdict_both_sides_of_its_thresholds(
    depth: float, incidence: float, verdict: DepthVerdict
) -> None:
    assert depth_verdict(depth, 0.8, incidence, DepthParams()) is verdict


def test_free_ahead_stops_the_disc_at_what_enters_its_band() -> None:
    points = scan_of_walls(((1.0, 0.1), (1.0, 0.5)))  # a wall piece ahead-left
    assert free_ahead(points, 0.0, 0.2) == pytest.approx(1.0 - math.sqrt(0.2**2 - 0.1**2), abs=0.01)
    assert free_ahead(points, -0.5, 0.2) == 10.0  # nothing that way


def test_free_along_a_line_off_the_robot() -> None:
    points = scan_of_walls(*wall_with_gap(0.4))
    assert free_along(points, np.array([0.0, 0.0]), np.array([1.0, 0.0]), 0.1) == pytest.approx(
        2.4, abs=0.02
    )
    assert free_along(points, np.array([0.0, 1.0]), np.array([1.0, 0.0]), 0.1) == pytest.approx(
        2.0, abs=0.02
    )


def test_walls_beside_a_corridor_and_none_in_the_open() -> None:
    """From 0.5 m before a 0.8 m gap (where the drive to an exit stops)."""
    corridor = scan_of_walls(
        ((0.5, -3.0), (0.5, -0.4)),
        ((0.5, 0.4), (0.5, 3.0)),
        ((0.5, -0.4), (4.5, -0.4)),
        ((0.5, 0.4), (4.5, 0.4)),
    )
    left, right = walls_beside(corridor, np.array([0.5, 0.0]), np.array([1.0, 0.0]), 0.4, 1.5, 0.2)
    assert left > 20 and right > 20
    open_room = scan_of_walls(((0.5, -3.0), (0.5, -0.4)), ((0.5, 0.4), (0.5, 3.0)))
    assert walls_beside(open_room, np.array([0.5, 0.0]), np.array([1.0, 0.0]), 0.4, 1.5, 0.2) == (
        0,
        0,
    )


def test_walls_beside_leave_out_a_block_at_a_jamb_when_asked() -> None:
    """A gap between a 0.16 m block (its near face on the gap's line) and a wall that runs
    on: the block's far side lies 0.16 m behind the line, so looking from 0.3 m on finds no
    wall on its side."""
    h = 0.08
    block = [(0.5 + h + dx, 0.4 + dy) for dx, dy in ((-h, -h), (h, -h), (h, h), (-h, h), (-h, -h))]
    scene = scan_of_walls(*zip(block[:-1], block[1:], strict=True), ((0.5, -0.4), (4.5, -0.4)))
    origin, u = np.array([0.5, 0.0]), np.array([1.0, 0.0])
    left, right = walls_beside(scene, origin, u, 0.4, 1.5, 0.3)
    assert left >= 5 and right > 20  # from BEHIND_LINE on, the block counts as a wall
    left, right = walls_beside(scene, origin, u, 0.4, 1.5, 0.3, start=0.3)
    assert left == 0 and right > 20
