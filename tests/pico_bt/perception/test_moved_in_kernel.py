"""The compiled pass of ``moving_view.moved_in`` (``kernels.moved_in_pass``) answers as the
numpy form it replaced (``moved_in_numpy``), bit for bit: on every call 25 s of the default
hospital under the moving_object fault gave it (recorded; a box crossing, so some calls find
something moved in), and on scenes of a box stepping in seen from poses a little off, with
beams lost at random."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pico_bt.cli import main
from pico_bt.core.scan import ScanPoints
from pico_bt.perception import moving_view
from pico_bt.perception.moving_view import moved_in, moved_in_numpy
from tests.behaviours.helpers import scan_at
from tests.behaviours.hospital_helpers import small_hospital
from tests.behaviours.test_find_object_moving import box_at
from tests.paths import PROJECT

Pose = tuple[float, float, float]
Call = tuple[ScanPoints, Pose, ScanPoints, Pose]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> list[Call]:
    """The inputs of every ``moved_in`` call in 25 s of the default hospital under the
    moving_object fault (seed 3: the box is found moving in from 18.6 s)."""
    calls: list[Call] = []
    original = moving_view.moved_in

    def record(before: Any, before_pose: Any, after: Any, after_pose: Any) -> Any:
        calls.append((before, before_pose, after, after_pose))
        return original(before, before_pose, after, after_pose)

    out: Path = tmp_path_factory.mktemp("run")
    moving_view.moved_in = record  # type: ignore[assignment]
    try:
        tree = str(PROJECT / "trees" / "hospital.yaml")
        args = ["run", tree, "--quiet", "--no-log", "--faults", "moving_object", "--seed", "3"]
        main([*args, "--time-limit", "25", "--out", str(out)])
    finally:
        moving_view.moved_in = original  # type: ignore[assignment]
    return calls


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def test_every_recorded_call_is_answered_as_numpy_did(recorded: list[Call]) -> None:
    found = 0
    for call in recorded:
        want = moved_in_numpy(*call)
        assert _same(moved_in(*call), want)
        found += bool(want.any())
    assert len(recorded) > 300
    assert found >= 20  # the box moving in: calls that find something (the runs of beams)


def _lose(points: ScanPoints, rng: np.random.Generator, share: float) -> ScanPoints:
    """``points`` with a random ``share`` of its beams lost (singly and in short runs; the
    positions are the points', near enough the beams' for a scan with few lost)."""
    keep = rng.random(len(points)) >= share
    # short runs lost anywhere, and some among the beams ahead (where the box is: runs of
    # beams that moved in broken, or not, by the gap)
    runs = [*rng.integers(0, len(points), size=3), *rng.integers(430, 570, size=3)]
    for r in runs:
        keep[r : r + int(rng.integers(1, 5))] = False
    return _subset(points, keep)


def _subset(points: ScanPoints, keep: np.ndarray) -> ScanPoints:
    return ScanPoints(
        xy=points.xy[keep],
        ranges=points.ranges[keep],
        angles=points.angles[keep],
        index=points.index[keep],
        n_beams=points.n_beams,
        angle_min=points.angle_min,
        angle_increment=points.angle_increment,
        timestamp=points.timestamp,
    )


def test_scenes_of_a_box_stepping_in_are_answered_as_numpy_did() -> None:
    walls = small_hospital()
    rng = np.random.default_rng(13)
    found = split = 0
    for case in range(120):
        x, y = rng.uniform(4.3, 6.7), rng.uniform(-3.4, -1.0)
        heading = rng.uniform(-math.pi, math.pi)
        before_pose: Pose = (x, y, heading)
        after_pose: Pose = (
            x + rng.normal(0, 0.1),
            y + rng.normal(0, 0.1),
            heading + rng.normal(0, 0.05),
        )
        bx = after_pose[0] + 1.0 * math.cos(heading) + rng.normal(0, 0.2)
        by = after_pose[1] + 1.0 * math.sin(heading) + rng.normal(0, 0.2)
        box = box_at(bx, by, side=float(rng.uniform(0.2, 0.6)))
        before = scan_at(before_pose, walls)
        after = scan_at(after_pose, np.vstack([walls, box]))
        if case % 2:
            before, after = _lose(before, rng, 0.05), _lose(after, rng, 0.05)
        # the odometry's error: the pose the memory is given is off from the true one
        given: Pose = (after_pose[0] + rng.normal(0, 0.02), after_pose[1], after_pose[2])
        want = moved_in_numpy(before, before_pose, after, given)
        assert _same(moved_in(before, before_pose, after, given), want)
        found += bool(want.any())
        if want.any():  # the run found, broken by two or three beams lost in its middle
            middle = int(np.flatnonzero(want).mean())
            keep = np.ones(len(after), dtype=bool)
            keep[middle : middle + 2 + case % 2] = False
            broken = _subset(after, keep)
            want = moved_in_numpy(before, before_pose, broken, given)
            assert _same(moved_in(before, before_pose, broken, given), want)
            split += (
                int(want.sum()) < int(moved_in_numpy(before, before_pose, after, given).sum()) - 3
            )
    assert found >= 30
    assert split >= 5  # some runs broken (the beams beside a lost one are not judged)


def test_scans_too_small_for_the_pass_are_left_to_numpy() -> None:
    walls = small_hospital()
    pose: Pose = (5.5, -1.1, -math.pi / 2)
    a = scan_at(pose, walls)
    empty = ScanPoints.empty(a.n_beams)
    assert _same(moved_in(a, pose, empty, pose), moved_in_numpy(a, pose, empty, pose))
    assert _same(moved_in(empty, pose, a, pose), moved_in_numpy(empty, pose, a, pose))
