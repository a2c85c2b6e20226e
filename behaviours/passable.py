"""Commands the velocity filter lets through: a move's own choice among what it may ask for,
made before the IO layer's filter (``pico_bt.control.velocity_filter``) would stop it.

Between walls closer than the filter's reach (the jambs of a 0.5 m exit, a side wall that
runs on into a corridor flush with it) the filter refuses any sideways motion and every
direction whose swept band holds a jamb's corner; a move that asks for such a direction
stands until its stall detection fails it. ``passable_command`` takes the first of a move's
fallbacks the filter passes, ``passable_turned`` the least turn of the command that it
passes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence

from pico_bt.control.velocity_filter import filter_command
from pico_bt.core.io import Command
from pico_bt.core.scan import ScanPoints

# The velocity filter passing at least this share of a command's translation lets it through.
PASSABLE_SHARE = 0.5


# rad: where the filter refuses a command and its fallbacks, its translation is turned by
# this much at a time, up to PASSABLE_TURN_MAX, for a direction it passes: off the axis of a
# 0.5 m exit flush with a side wall, the free jamb's corner lies in the swept band of the
# drive toward the centre line and the flush wall beside the disc closes every sideways
# slide; 10-15 degrees further toward the centre line clears the corner (course room 2205)
PASSABLE_TURN_STEP = math.radians(5.0)
PASSABLE_TURN_MAX = math.radians(30.0)


def turned(cmd: Command, angle: float) -> Command:
    """``cmd`` with its translation turned by ``angle`` (rad, > 0 to the left), the speed
    and the rotation kept."""
    c, s = math.cos(angle), math.sin(angle)
    return Command(c * cmd.vx - s * cmd.vy, s * cmd.vx + c * cmd.vy, cmd.va, cmd.blind_reverse)


def _turns(toward: float) -> Iterator[float]:
    """The turns ``passable_command`` tries, the least first; at equal turns first to the
    side of ``toward`` (> 0: left)."""
    side = math.copysign(1.0, toward)
    steps = round(PASSABLE_TURN_MAX / PASSABLE_TURN_STEP)
    for k in range(1, steps + 1):
        yield side * k * PASSABLE_TURN_STEP
        yield -side * k * PASSABLE_TURN_STEP


def passable_command(
    cmd: Command,
    points: ScanPoints,
    fallbacks: Sequence[Command],
    turn_toward: float | None = None,
) -> Command:
    """``cmd`` when the velocity filter (``pico_bt.control.velocity_filter``, which the IO
    layer applies after the tick) would pass at least ``PASSABLE_SHARE`` of its translation
    on this scan; else the first of ``fallbacks`` it would pass so; else, with
    ``turn_toward``, ``passable_turned``'s turn of ``cmd``; else ``cmd`` (the filter then
    stops what it must). Between walls closer than the safety distance the filter refuses
    any sideways motion, and a straight drive that steers still moves."""
    for c in (cmd, *fallbacks):
        if passes_filter(c, c, points):
            return c
    if turn_toward is not None:
        return passable_turned(cmd, points, turn_toward) or cmd
    return cmd


def passes_filter(asked: Command, c: Command, points: ScanPoints) -> bool:
    """Whether ``c`` keeps ``PASSABLE_SHARE`` of ``asked``'s speed through the filter."""
    want = math.hypot(asked.vx, asked.vy)
    if want < 1e-6:
        return True
    got = filter_command(c, points)
    return math.hypot(got.vx, got.vy) >= PASSABLE_SHARE * want


def passable_turned(
    cmd: Command,
    points: ScanPoints,
    toward: float,
    clear: Callable[[Command], Command] | None = None,
) -> Command | None:
    """``cmd`` turned by the least multiple of ``PASSABLE_TURN_STEP`` up to
    ``PASSABLE_TURN_MAX`` (at equal turns first to the side of ``toward``, > 0 left) that
    the velocity filter would pass at least ``PASSABLE_SHARE`` of, after ``clear`` (a move's
    own rule for what it remembers, e.g. ``clear_of_remembered``; the cleared command is
    returned); None if no turn passes."""
    for angle in _turns(toward):
        c = turned(cmd, angle)
        if clear is not None:
            c = clear(c)
        if passes_filter(cmd, c, points):
            return c
    return None
