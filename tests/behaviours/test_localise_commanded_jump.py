"""An odometry jump no faster than the base: found against the commanded motion.

A 0.1 m jump against 0.05 m of motion in a tick leaves a step of 0.05 m backwards, which
the base could drive; only the commands sent (and the velocity it had) tell it is no motion
(a generated hospital under odometry_jump, seed 3, drove on 0.1 m off and mapped walls there).
"""

from __future__ import annotations

import numpy as np
import pytest

from pico_bt.core.io import Command, OdometryData
from pico_bt.mapping.odometry_jumps import commanded_jump
from tests.behaviours.test_hospital_localise import map_through_jump

FORWARD = np.array([0.5, 0.0, 0.0])  # m/s, m/s, rad/s
STOP = np.zeros(3)


def _odom(x: float, y: float, a: float, t: float) -> OdometryData:
    return OdometryData(x, y, a, t)


@pytest.mark.parametrize(
    ("step", "velocities"),
    [
        ((0.05, 0.0, 0.0), [FORWARD]),  # driving as commanded
        ((0.02, 0.0, 0.0), [STOP, FORWARD]),  # accelerating from rest
        ((0.0, 0.0, 0.0), [FORWARD, FORWARD]),  # stalled against a wall
        ((0.04, 0.0, 0.0), [FORWARD, STOP]),  # stopping
        ((0.035, 0.035, 0.0), [FORWARD, np.array([0.0, 0.5, 0.0])]),  # turning the corner
        ((0.0, 0.0, 0.12), [np.array([0.0, 0.0, 1.2])]),  # turning on the spot
    ],
)
def test_motion_the_commands_explain_is_no_jump(
    step: tuple[float, float, float], velocities: list[np.ndarray]
) -> None:
    assert commanded_jump(_odom(0, 0, 0, 1.0), _odom(*step, 1.1), velocities) is None


@pytest.mark.parametrize(
    "step",
    [(-0.05, 0.0, 0.0), (0.05, 0.1, 0.0), (-0.02, -0.07, 0.0), (0.05, 0.0, -0.06)],
)
def test_a_step_no_command_explains_is_a_jump(step: tuple[float, float, float]) -> None:
    """0.05 m of motion forward plus a jump of 0.1 m (or 0.06 rad): all within what the base
    can drive in 0.1 s, none what it was told to."""
    jump = commanded_jump(_odom(0, 0, 0, 1.0), _odom(*step, 1.1), [FORWARD, FORWARD])
    assert jump is not None and (np.hypot(jump[0], jump[1]) > 0.03 or jump[2] > 0.03)


@pytest.mark.parametrize("at", [18, 26, 30])  # where the mapping is due soon after the jump
def test_a_jump_against_the_motion_maps_nothing_where_the_jumped_pose_would(at: int) -> None:
    """Mapping as it goes at 0.5 m/s, the odometry jumps 0.1 m back (and 0.05 rad): the step
    is within the base's speed, but not the commanded motion. The scans are not mapped with
    the jumped pose and the next scan puts the pose back (before: the pose stayed 0.1 m off
    and the walls mapped there kept it so)."""
    errors, off = map_through_jump(np.array([-0.1, 0.0, 0.05]), at, Command(0.5, 0.0, 0.0))
    assert max(errors[at + 10 :]) < 0.03, errors[at:]
    assert max(off) < 0.04, max(off)
