"""An L's corner is more hallway through the cut across the main arm's end, however clutter
leaning into the corner split that cut.

Generated course hospital 9714 (default tree, emc2018; ended ``rooms_unseen``, "8.6 m^2 too
long for one room"): the cut across the main arm's end, into the L's corner and its second
arm, was split by a slanted line in the corner into 0.4 and 0.63 m, each under
``ARM_CUT_SHARE`` of the arm's 1.35 m: the corner and the second arm were counted as one
room, too long for one. The opening between two regions along a cut's line is the cuts
joining them on that line together.
"""

from __future__ import annotations

from pico_bt.mapping.regions import _more_hallway, _opening
from pico_bt.mapping.wall_cuts import Cut

# 9714's boxes and cuts in the building's frame (m): the main arm's piece, the corner and
# second arm beyond the cut across its end (x 9.1), the cut's two pieces either side of the
# clutter, the upper one traced twice (from its two ends)
MAIN = (-0.4, 8.95, -0.95, 0.4)
CORNER_AND_ARM = (9.16, 10.47, -0.97, 4.89)
UPPER, LOWER = Cut((9.1, 0.29), (9.1, -0.11)), Cut((9.1, -0.38), (9.1, -1.0))
JOINS = [(1, 2, UPPER), (2, 1, Cut((9.1, -0.11), (9.1, 0.29))), (1, 2, LOWER)]


def test_the_opening_is_the_pieces_together_each_once() -> None:
    assert abs(_opening(1, 2, UPPER, JOINS, 0.05) - 1.02) < 1e-9
    other = [*JOINS, (1, 3, Cut((9.1, -2.0), (9.1, -3.0)))]  # a cut on the line to another
    assert abs(_opening(2, 1, LOWER, other, 0.05) - 1.02) < 1e-9
    off_line = [*JOINS, (1, 2, Cut((9.6, 0.29), (9.6, -1.0)))]  # 0.5 m off it
    assert abs(_opening(1, 2, UPPER, off_line, 0.05) - 1.02) < 1e-9


def test_the_corner_past_a_split_cut_is_more_hallway() -> None:
    assert not _more_hallway(MAIN, CORNER_AND_ARM, UPPER, 0.0)  # each piece alone: a room
    assert not _more_hallway(MAIN, CORNER_AND_ARM, LOWER, 0.0)
    opening = _opening(1, 2, UPPER, JOINS, 0.05)
    assert _more_hallway(MAIN, CORNER_AND_ARM, UPPER, 0.0, opening=opening)
