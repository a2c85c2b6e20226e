"""Detection on the real PICO laser's scans (the simulator's ``hokuyo`` profile): 1081 beams over
+-135 degrees, sparse returns at grazing incidence, mixed returns at depth jumps, self-returns
and no-return readings at range_max, on top of the realistic errors.

The scene is issue 11's real scan: PICO in a small room, the wall straight ahead at 0.37 m,
an 0.8 m opening to the front right 1.0-1.6 m away, a corridor beyond it and the room's wall
running on past the opening, seen at a grazing angle. On that scan the detection of the time
reported a door across the grazing wall and one from the opening's near jamb to the corridor's
far wall. Every door found here must be the opening.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pico_bt.core.scan import scan_to_points
from pico_bt.perception.features import extract_features
from pico_bt.sim import SimIO, get_profile
from tests.sim.worlds import open_map

WALLS = [
    (0.37, -0.9, 0.37, 1.2),  # the wall straight ahead at 0.37 m
    (0.37, 1.2, -1.5, 1.2),
    (-1.5, 1.2, -1.5, -3.0),
    (0.37, -1.7, 0.37, -3.0),  # the wall going on past the opening: grazing from the start
    (0.37, -3.0, -1.5, -3.0),
    (0.37, -0.9, 2.5, -0.9),  # the corridor beyond the opening
    (0.37, -1.7, 2.5, -1.7),
    (2.5, -0.9, 2.5, -1.7),
]
OPENING = np.array([[0.37, -1.7], [0.37, -0.9]])  # world frame, m
JAMB_TOLERANCE = 0.15  # m: a door whose jambs both lie this close to the opening's is it
HOKUYO = get_profile("hokuyo")
# the real effects at their worst: returns thin out from 60 degrees, few are left at grazing,
# most beams next to a depth jump are mixed
HARSH = dataclasses.replace(
    HOKUYO,
    name="harsh",
    laser_grazing_onset_rad=math.radians(60.0),
    laser_grazing_loss_max=0.95,
    laser_mixed_prob=0.6,
)
POSES = [
    (x, y, math.radians(yaw))
    for x, y in ((0.0, 0.0), (0.0, -0.3), (-0.3, -0.2), (-0.5, 0.3), (-0.2, -0.6))
    for yaw in (0.0, -30.0, -60.0, 30.0)
]
SEEDS = range(3)


def robot_frame(pose: tuple[float, float, float], xy: np.ndarray) -> np.ndarray:
    c, s = math.cos(-pose[2]), math.sin(-pose[2])
    d = xy - np.array(pose[:2])
    return np.column_stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]])


def is_the_opening(pose, first: np.ndarray, second: np.ndarray) -> bool:
    want = robot_frame(pose, OPENING)
    got = np.vstack([first, second])
    straight = np.hypot(*(got - want).T).max()
    crossed = np.hypot(*(got[::-1] - want).T).max()
    return min(straight, crossed) <= JAMB_TOLERANCE


@pytest.mark.parametrize("profile", [HOKUYO, HARSH], ids=lambda p: p.name)
def test_no_door_across_a_grazing_wall_or_from_a_jamb_to_the_far_wall(profile) -> None:
    false, found, scans = [], 0, 0
    for pose in POSES:
        for seed in SEEDS:
            sio = SimIO(open_map(WALLS, start=pose), profile, seed=seed)
            scan = sio.read_laser_data()
            assert scan is not None and len(scan.ranges) == 1081
            scans += 1
            for d in extract_features(scan_to_points(scan)).doors:
                if is_the_opening(pose, d.first, d.second):
                    found += 1
                else:
                    false.append((pose, seed, d.first.round(2), d.second.round(2)))
    assert not false, f"{len(false)} false doors in {scans} scans: {false[:3]}"
    assert found >= scans // 2  # and the opening is seen from most of the poses


def test_the_scene_has_the_effects_it_is_about() -> None:
    """The scans above do carry sparse grazing returns, mixed returns and self-returns."""
    pose = (0.0, 0.0, 0.0)
    sio = SimIO(open_map(WALLS, start=pose), HARSH, seed=0)
    scan = sio.read_laser_data()
    assert scan is not None
    true = sio.true_ranges()
    a = scan.angles
    hx, hy = true * np.cos(a), true * np.sin(a)
    grazing = (np.abs(hx - 0.37) < 1e-6) & (hy < -2.2)  # the wall past the opening, beyond 80 deg
    lost = grazing & (scan.ranges == scan.range_max)
    assert grazing.sum() >= 8 and lost.sum() >= 0.3 * grazing.sum()  # ~2 in 3 lost at 80 deg
    mixed = 0
    for seed in range(5):  # one jump in view here (the near jamb): mixed or not, by chance
        sc = SimIO(open_map(WALLS, start=pose), HARSH, seed=seed).read_laser_data()
        assert sc is not None
        jump = np.flatnonzero(np.abs(np.diff(true)) > 0.3)
        beside = np.union1d(jump, jump + 1)
        mixed += int((np.abs(sc.ranges[beside] - true[beside]) > 0.1).sum())
    assert mixed >= 3  # mixed returns at the jamb
    assert (scan.ranges[np.abs(a) > HARSH.laser_self_return_from_rad] < 0.15).all()
