"""A narrow exit seen past a small block standing before it (course seed 10890, realistic: a
0.55 m exit flush with the room's west wall, a 0.15 m block 1 m in front of it and 0.6 m to
the side). From the room's far side the block hides the beams through the gap's near half,
those that would reach deepest; the rest meet the corridor's (flush) wall within 0.4 m. The
gap was judged a recess against the depth its whole width would show at that incidence,
refused on two such sightings as it was driven to, and passed over, seen deep face on, to
the time limit."""

from __future__ import annotations

import math

import numpy as np

from pico_bt.behaviours.escape import (
    ExitParamsModel,
    Sighting,
    _depth_params,
    _exit_params,
    sightings,
)
from pico_bt.core.geometry import to_parent
from pico_bt.perception.openings import (
    DepthVerdict,
    depth_verdict,
    opening_depth,
    seen_width,
)
from tests.behaviours.helpers import scan_at, segments

# The run's room (map frame, m): the exit in the south wall between the west wall's line and
# x = EAST_JAMB, its corridor running south, the block a square before it.
WEST, EAST, SOUTH, NORTH = -2.1, 2.1, -0.728, 4.4
EAST_JAMB = -1.548
CORRIDOR_END = -4.45
BLOCK = (-1.3, 0.075, -1.15, 0.25)  # x0, y0, x1, y1
# where the robot stood (tick 70 of the run), facing the gap 31 deg off its normal
FAR_SIDE = (0.29, 2.78, math.radians(-63.0))


def block() -> list[tuple[float, float]]:
    x0, y0, x1, y1 = BLOCK
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]


def room(back: float | None = None, with_block: bool = True) -> np.ndarray:
    """The room; behind the gap the corridor, or (``back``) a wall that far behind it."""
    end = CORRIDOR_END if back is None else SOUTH - back
    lines = [
        [(EAST_JAMB, end), (EAST_JAMB, SOUTH), (EAST, SOUTH), (EAST, NORTH), (WEST, NORTH)],
        [(WEST, NORTH), (WEST, end)],
    ]
    if back is not None:
        lines.append([(WEST, end), (EAST_JAMB, end)])
    if with_block:
        lines.append(block())
    return segments(*lines)


GAP = (np.array([EAST_JAMB, SOUTH]), np.array([WEST, SOUTH]))  # map frame


def gap_in_robot_frame(pose: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    rot = np.array([[c, s], [-s, c]])
    return tuple(rot @ (p - np.asarray(pose[:2])) for p in GAP)  # type: ignore[return-value]


def incidence(pose: tuple[float, float, float]) -> float:
    centre = (GAP[0] + GAP[1]) / 2
    to = centre - np.asarray(pose[:2])
    return math.acos(float(-to[1]) / float(np.hypot(*to)))  # the gap's normal: -y


def test_the_block_hides_the_deep_half_of_the_gap() -> None:
    first, second = gap_in_robot_frame(FAR_SIDE)
    width = float(np.hypot(*(second - first)))
    clear = scan_at(FAR_SIDE, room(with_block=False))
    assert seen_width(clear, first, second) == width  # nothing before it: all of it
    hidden = scan_at(FAR_SIDE, room())
    seen = seen_width(hidden, first, second)
    assert 0.1 < seen < 0.5 * width
    depth, theta = opening_depth(hidden, first, second), incidence(FAR_SIDE)
    # the whole width would show 0.9 m at 31 deg, what the block leaves 0.2 m: 0.25 m is seen
    assert depth_verdict(depth, width, theta) is DepthVerdict.SHALLOW  # the old judgment
    assert depth_verdict(depth, seen, theta) is DepthVerdict.UNKNOWN


def the_gap_as_seen(walls: np.ndarray) -> Sighting:
    """The sighting of the exit's gap from the room's far side (other gaps, beside the
    block, are seen too)."""
    centre = (GAP[0] + GAP[1]) / 2
    p = ExitParamsModel()
    found = sightings(scan_at(FAR_SIDE, walls), _exit_params(p), _depth_params(p))
    [s] = [s for s in found if np.hypot(*(to_parent(FAR_SIDE, s.exit.centre) - centre)) < 0.05]
    return s


def test_a_gap_seen_past_the_block_is_no_recess() -> None:
    """Before: SHALLOW, and IsExitVisible passed it over as a recess."""
    s = the_gap_as_seen(room())
    assert s.verdict is DepthVerdict.UNKNOWN
    assert s.depth < 0.6 * s.exit.width / math.tan(s.exit.incidence)


def test_a_recess_seen_past_the_block_is_still_a_recess() -> None:
    """What the block leaves in view is judged: a back wall 0.1 m behind shows there."""
    assert the_gap_as_seen(room(back=0.1)).verdict is DepthVerdict.SHALLOW
