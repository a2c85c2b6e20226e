"""The compiled rear memory and closest point (``control.compiled``) answer as the numpy forms
they replaced, bit for bit: on the inputs a run of the default hospital gave them (recorded),
on random ones, and where a bearing lies on the limit (there the kernel declines and numpy
answers, as before)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pico_bt.behaviours.safety import GUARDED_HALF_ANGLE, closest_supported
from pico_bt.cli import main
from pico_bt.control import compiled
from pico_bt.runtime import sensing
from pico_bt.runtime.sensing import REAR_KEEP_M, REAR_KEEP_S, REAR_REACH_M
from tests.paths import PROJECT

FOV = 2.0


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> dict[str, list[Any]]:
    """The inputs of every call in 25 s of the default hospital run (seed 0)."""
    calls: dict[str, list[Any]] = {"remember": [], "rear": [], "closest": []}
    remember, rear_local = compiled.remember, compiled.rear_local
    closest = compiled.closest_supported

    def record_remember(old: Any, pose: Any, c: Any, s: Any, now: float, *rest: Any) -> Any:
        calls["remember"].append((old.copy(), pose, now, rest[2], rest[3].copy()))
        return remember(old, pose, c, s, now, *rest)

    def record_rear(rear: Any, pose: Any, c: Any, s: Any, reach: float, fov: float) -> Any:
        calls["rear"].append((rear.copy(), pose, fov))
        return rear_local(rear, pose, c, s, reach, fov)

    def record_closest(xy: Any, supported: Any, guard: float) -> Any:
        calls["closest"].append((xy.copy(), supported.copy(), guard))
        return closest(xy, supported, guard)

    out: Path = tmp_path_factory.mktemp("run")
    compiled.remember, compiled.rear_local = record_remember, record_rear  # type: ignore[assignment]
    compiled.closest_supported = record_closest  # type: ignore[assignment]
    try:
        tree = str(PROJECT / "trees" / "hospital.yaml")
        main(["run", tree, "--quiet", "--no-log", "--time-limit", "25", "--out", str(out)])
    finally:
        compiled.remember, compiled.rear_local = remember, rear_local  # type: ignore[assignment]
        compiled.closest_supported = closest  # type: ignore[assignment]
    return calls


def _cs(pose: tuple[float, float, float]) -> tuple[Any, Any]:
    return np.cos(pose[2]), np.sin(pose[2])


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def _check_remember(old: np.ndarray, pose: Any, now: float, fov: float, xy: np.ndarray) -> bool:
    """The kernel's memory is numpy's; False when it declined (a bearing on the edge)."""
    c, s = _cs(pose)
    got = compiled.remember(old, pose, c, s, now, REAR_KEEP_M, REAR_KEEP_S, fov, xy)
    if got is None:
        return False
    assert _same(got, sensing.remembered(old, pose, now, fov, xy))
    return True


def _check_rear(rear: np.ndarray, pose: Any, fov: float) -> bool:
    c, s = _cs(pose)
    got = compiled.rear_local(rear, pose, c, s, REAR_REACH_M, fov)
    if got is None:
        return False
    assert _same(got, sensing.rear_in_view(rear, pose, fov))
    return True


def test_recorded_rear_memory_is_numpys(recorded: dict[str, list[Any]]) -> None:
    assert len(recorded["remember"]) > 200 and len(recorded["rear"]) > 50
    assert max(len(c[0]) for c in recorded["remember"]) > 100  # a memory of some size
    # (declined: a point remembered from the scan's last beam, at the field's edge, and looked
    # at again from the same pose; numpy answers those calls)
    sure = [_check_remember(*c) for c in recorded["remember"]]
    assert sum(sure) >= 0.9 * len(sure)
    sure = [_check_rear(*c) for c in recorded["rear"]]
    assert sum(sure) >= 0.9 * len(sure)


def _random_memory(rng: np.random.Generator, n: int, now: float) -> np.ndarray:
    rear = np.empty((n, 3))
    rear[:, 0:2] = rng.uniform(-1.5, 1.5, (n, 2))
    rear[: n // 5, 0:2] = np.round(rear[: n // 5, 0:2], 1)  # ties and exact zeros
    rear[:, 2] = now - rng.uniform(0.0, 40.0, n)
    return rear


@pytest.mark.parametrize("seed", range(4))
def test_random_rear_memory_is_numpys(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(200):
        now = float(rng.uniform(0.0, 100.0))
        old = _random_memory(rng, int(rng.integers(0, 300)), now)
        xy = rng.uniform(-3.0, 3.0, (int(rng.integers(0, 600)), 2))
        pose = (float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(-4, 4)))
        fov = float(rng.choice([FOV, 1.0, 2.3]))
        assert _check_remember(old, pose, now, fov, xy)
        assert _check_rear(old, pose, fov)


def test_a_bearing_on_the_edge_is_left_to_numpy() -> None:
    """A remembered point at the field's edge (its bearing ``fov`` to the last bits): the kernel
    declines and the bridge's memory is numpy's."""
    pose = (0.3, -0.2, 0.7)
    local = np.array([[0.5 * math.cos(FOV), 0.5 * math.sin(FOV)], [-0.4, -0.1]])
    c, s = math.cos(pose[2]), math.sin(pose[2])
    world = np.column_stack(
        [pose[0] + c * local[:, 0] - s * local[:, 1], pose[1] + s * local[:, 0] + c * local[:, 1]]
    )
    old = np.column_stack([world, [1.0, 1.0]])
    xy = np.array([[0.5, 0.1], [2.0, 0.0]])
    assert not _check_remember(old, pose, 2.0, FOV, xy)
    assert not _check_rear(old, pose, FOV)

    class IO:
        def now(self) -> float:
            return 2.0

    bridge = sensing.SensorBridge(IO())  # type: ignore[arg-type]
    bridge.points = bridge.points.__class__(xy, np.hypot(xy[:, 0], xy[:, 1]), np.zeros(2),
                                            np.arange(2), 2)  # fmt: skip
    bridge._rear = old
    odom = sensing.OdometryData(*pose, 2.0)
    bridge._remember(odom, 2.0)
    assert _same(bridge._rear, sensing.remembered(old, pose, 2.0, FOV, xy))
    bridge._rear, bridge.odometry = old, odom
    assert _same(bridge.rear_points(), sensing.rear_in_view(old, pose, FOV))


def _check_closest(xy: np.ndarray, supported: np.ndarray, guard: float) -> bool:
    got = compiled.closest_supported(xy, supported, guard)
    want = closest_supported(xy, supported) if guard == GUARDED_HALF_ANGLE else None
    if got is None:
        return False
    if want is None:  # another guard: the numpy form with it
        kept = xy[supported]
        ranges = np.hypot(kept[:, 0], kept[:, 1])
        ahead = np.flatnonzero(np.abs(np.arctan2(kept[:, 1], kept[:, 0])) <= guard)
        i = int(ahead[np.argmin(ranges[ahead])]) if len(ahead) else -1
        want = (kept, ranges, int(np.argmin(ranges)), i)
    assert _same(got[0], want[0]) and _same(got[1], want[1])
    assert got[2:] == want[2:]
    return True


def test_recorded_closest_supported_point_is_numpys(recorded: dict[str, list[Any]]) -> None:
    assert len(recorded["closest"]) > 200
    assert all(_check_closest(*c) for c in recorded["closest"])


@pytest.mark.parametrize("seed", range(4))
def test_random_closest_supported_point_is_numpys(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    declined = 0
    for _ in range(300):
        n = int(rng.integers(0, 900))
        xy = rng.uniform(-3.0, 3.0, (n, 2))
        xy[: n // 4] = np.round(xy[: n // 4], 1)  # ties (the first of equal ranges) and zeros
        supported = rng.random(n) < float(rng.choice([0.0, 0.5, 1.0]))
        guard = float(rng.choice([GUARDED_HALF_ANGLE, 1.0, 3.0]))
        if not _check_closest(xy, supported, guard):
            assert not supported.any()  # nothing to find
            declined += 1
    assert declined < 300


def test_a_bearing_on_the_sector_edge_is_left_to_numpy() -> None:
    xy = np.array([[math.cos(GUARDED_HALF_ANGLE), math.sin(GUARDED_HALF_ANGLE)], [0.5, 0.5]])
    assert compiled.closest_supported(xy, np.ones(2, dtype=bool), GUARDED_HALF_ANGLE) is None
