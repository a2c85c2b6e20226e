"""A gap drawn across the front of a narrower one behind it is not the exit: the narrower one
is (course seed 1879, rotated: a cabinet's front face beside a 0.67 m exit, extrapolated to
the side wall, made a 1.55 m "gap" 0.4 m before the wall, whose centre led off the exit's
axis into its jamb again and again)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours import escape
from pico_bt.behaviours.escape import EXIT_KEY, DriveToExit, IsExitVisible, Sighting
from pico_bt.behaviours.exit_memory import ExitEstimate, nested_in
from pico_bt.core.scan import ScanPoints
from pico_bt.perception.exits import Exit, ScanDirection
from pico_bt.perception.openings import DepthVerdict
from tests.behaviours.helpers import Board, tick_n

WALL_X = 3.0  # m: the wall holding the exit, square to the robot's x axis (robot at origin)
FRONT_X = WALL_X - 0.4  # m: the cabinet's front face, 0.4 m before it
OUTER = ((FRONT_X, 0.9), (FRONT_X, -0.65))  # the 1.55 m "gap" across the front (left, right)
INNER = ((WALL_X, 0.45), (WALL_X, -0.22))  # the 0.67 m exit behind it


def gap(ends: tuple[tuple[float, float], tuple[float, float]]) -> Exit:
    first, second = np.array(ends[0]), np.array(ends[1])
    centre = 0.5 * (first + second)
    return Exit(
        first=first,
        second=second,
        centre=centre,
        width=float(np.hypot(*(second - first))),
        normal=np.array([1.0, 0.0]),
        incidence=abs(math.atan2(float(centre[1]), float(centre[0]))),
        direction=ScanDirection.RIGHT_TO_LEFT,
        lines=(0, 1),
        rejoin_residual=0.0,
        angle_difference=0.0,
        gap_beams=50,
        far_beams=50,
        invalid_beams=0,
    )


def estimate(ends: tuple[tuple[float, float], tuple[float, float]]) -> ExitEstimate:
    ex = gap(ends)
    return ExitEstimate(ex.first, ex.second, ex.centre, ex.normal, ex.width, 0.0)


def test_a_narrower_gap_behind_a_gap_and_within_it_is_nested_in_it() -> None:
    assert nested_in(estimate(OUTER), estimate(INNER))
    assert not nested_in(estimate(INNER), estimate(OUTER))


@pytest.mark.parametrize(
    "inner",
    [
        ((FRONT_X + 0.05, 0.45), (FRONT_X + 0.05, -0.22)),  # on the line: the same gap seen again
        ((WALL_X + 1.5, 0.45), (WALL_X + 1.5, -0.22)),  # far beyond: no cabinet is that deep
        ((WALL_X, 1.6), (WALL_X, 0.93)),  # beside the span, not within it
        ((WALL_X, 0.8), (WALL_X, -0.6)),  # 1.4 m: as wide, near enough, not narrower
    ],
)
def test_what_is_not_nested(inner: tuple[tuple[float, float], tuple[float, float]]) -> None:
    assert not nested_in(estimate(OUTER), estimate(inner))


def two_sightings(monkeypatch: pytest.MonkeyPatch) -> None:
    seen = [
        Sighting(gap(OUTER), 1.5, DepthVerdict.DEEP),  # nearer: chosen before
        Sighting(gap(INNER), 9.0, DepthVerdict.DEEP),
    ]
    monkeypatch.setattr(escape, "sightings", lambda *args, **kw: seen)


def test_is_exit_visible_takes_the_nested_gap_not_the_one_across_its_front(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    two_sightings(monkeypatch)
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    board.set_points(ScanPoints.empty(1000))
    [tick] = tick_n(IsExitVisible("Exit in view?"), board, 1)
    assert tick.status == Status.SUCCESS
    assert tick.feedback.startswith("exit 0.67 m wide")
    assert board.get(EXIT_KEY).width == pytest.approx(0.67)


def test_drive_to_exit_turns_to_the_nested_gap_once_it_is_seen(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    two_sightings(monkeypatch)
    board = Board(odom_pose=(0.0, 0.0, 0.0))
    board.set_points(ScanPoints.empty(1000))
    board.set(EXIT_KEY, estimate(OUTER))
    tick_n(DriveToExit("Drive", DriveToExit.Params(detour=False)), board, 1)
    current = board.get(EXIT_KEY)
    assert current.width == pytest.approx(0.67)
    assert current.centre[0] == pytest.approx(WALL_X)
