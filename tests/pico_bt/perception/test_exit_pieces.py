"""A flush exit whose near jamb ends a short piece of the wall cut off by a notch or a jagged
stretch (``pico_bt.perception.exits._carried_jamb``): course escape rooms 1930 and 2107."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.core.io import FloatArray
from pico_bt.perception.exits import ExitParams, ScanDirection, detect_exits
from pico_bt.perception.lines import segment_scan
from tests.pico_bt.perception.scenes import points_of, polyline, to_robot

# the room: 3 x 4 m, x 0..3, y 0..4; the exit in its north wall (y = 4) from x = 2.1 to the
# east wall (x = 3), which runs on north as the corridor's side wall (a flush exit)
NEAR, FAR, NORTH = 2.1, 3.0, 4.0


def flush_room(last_stretch: FloatArray) -> FloatArray:
    """The room's walls with the north wall's ``last_stretch`` (a polyline from the wall's
    long piece to the near jamb at (NEAR, NORTH)) and the corridor's far wall."""
    west = polyline((NEAR, NORTH + 3.0), *last_stretch[::-1].tolist())
    room = polyline(
        tuple(last_stretch[0]), (0.0, NORTH), (0.0, 0.0), (FAR, 0.0), (FAR, NORTH + 3.0)
    )
    return np.vstack([room, west])


def notched(piece: float, notch: float = 0.06, depth: float = 0.1) -> FloatArray:
    """A notch ``notch`` m wide, ``depth`` deep (behind the wall), ``piece`` m before the
    jamb: a piece of the wall of its own between the notch and the jamb (2107)."""
    x0 = NEAR - piece
    return np.array(
        [
            (x0 - notch, NORTH),
            (x0 - notch, NORTH + depth),
            (x0, NORTH + depth),
            (x0, NORTH),
            (NEAR, NORTH),
        ]
    )


def jagged(length: float = 0.2, step: float = 0.05) -> FloatArray:
    """The wall's last ``length`` m before the jamb drawn in steps ``step`` m in front of
    and behind the wall (a wall drawn in 2-3 pixel steps: 1930)."""
    xs = np.linspace(NEAR - length, NEAR, 5)
    pts = [(NEAR - length - 0.05, NORTH)]
    for k, (a, b) in enumerate(zip(xs[:-1], xs[1:], strict=True)):
        y = NORTH + (-step if k % 2 == 0 else 0.6 * step)
        pts += [(float(a), y), (float(b), y)]
    pts.append((NEAR, NORTH))
    return np.array(pts)


POSES = [(1.0, 1.5), (1.5, 2.0), (0.6, 2.5), (2.0, 1.2)]


# the escape room's exits carry the jamb on (``behaviours.escape._exit_params``); the room
# features' doors do not (the default)
CARRY = ExitParams(carry_jamb=True)


def _found(
    world: FloatArray, x: float, y: float, seed: int, params: ExitParams = CARRY
) -> list[tuple[FloatArray, float]]:
    centre = ((NEAR + FAR) / 2, NORTH)
    yaw = math.atan2(centre[1] - y, centre[0] - x)
    pose = (x, y, yaw)
    pts = points_of(world, pose, seed=seed, dropout=0.01)
    lines = segment_scan(pts)
    near, far = to_robot((NEAR, NORTH), pose), to_robot((FAR, NORTH), pose)
    out = []
    for direction in ScanDirection:
        for ex in detect_exits(pts, params, lines=lines, direction=direction):
            ends = sorted([ex.first, ex.second], key=lambda p: float(np.hypot(*(p - near))))
            err = max(float(np.hypot(*(ends[0] - near))), float(np.hypot(*(ends[1] - far))))
            out.append((ex.centre, err))
    return out


@pytest.mark.parametrize(
    "stretch",
    [notched(0.22), notched(0.3, notch=0.1), notched(0.15, depth=0.3), jagged()],
    ids=["notch-0.22", "wide-notch-0.3", "deep-notch-0.15", "jagged-0.2"],
)
def test_the_near_jamb_carries_on_over_a_piece_of_the_wall(stretch: FloatArray) -> None:
    """The wall's line ends at the notch (or where the jagged stretch begins); the piece
    after it, on the same line, would read as the wall going on inside the gap: the jamb is
    carried on to the piece's far end and the gap measured from there."""
    world = flush_room(stretch)
    for k, (x, y) in enumerate(POSES):
        for seed in range(3):
            found = _found(world, x, y, 10 * k + seed)
            assert found, (x, y, seed)
            assert min(err for _, err in found) < 0.05, (x, y, seed, found)


def test_a_wall_going_on_past_a_notch_is_no_exit() -> None:
    """A notch in a closed wall with nothing after it for a door's width: the piece carries
    the jamb to the room's corner, and no gap is left."""
    stretch = notched(0.5, notch=0.06)
    world = np.vstack(
        [
            polyline(tuple(stretch[0]), (0.0, NORTH), (0.0, 0.0), (FAR, 0.0), (FAR, NORTH)),
            polyline(*stretch.tolist(), (FAR, NORTH)),
        ]
    )
    for k, (x, y) in enumerate(POSES):
        for seed in range(3):
            assert _found(world, x, y, 10 * k + seed) == [], (x, y, seed)


def test_the_room_features_doors_do_not_carry_the_jamb() -> None:
    """Off by default: the doors the room features count measure the gap from the wall line's
    own end only (carrying the jamb there made false doors across the chain map's rooms,
    tests/e2e/test_perception.py): the jagged flush exit is measured from no pose."""
    world = flush_room(jagged())
    assert not ExitParams().carry_jamb
    for k, (x, y) in enumerate(POSES):
        found = _found(world, x, y, 10 * k, ExitParams())
        assert min((err for _, err in found), default=1.0) >= 0.05, (x, y, found)
