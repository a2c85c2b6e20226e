"""``bench/bench_exploration.py`` gives a tick's seconds to the leaf that moves PICO, not to a
leaf RUNNING beside it all along (the door stack's watch, in a Parallel with the door stack
and ticked after it, took 84 % of the default family's exploration)."""

from __future__ import annotations

import importlib.util
from types import SimpleNamespace

from tests.paths import PROJECT


def _bench() -> object:
    spec = importlib.util.spec_from_file_location(
        "bench_exploration", PROJECT / "bench" / "bench_exploration.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_watch_beside_the_door_stack_is_no_moving_leaf() -> None:
    def node(index: int, parent: int | None, type_: str, safety: bool = False) -> SimpleNamespace:
        return SimpleNamespace(index=index, parent=parent, type=type_, is_safety=safety)

    nodes = [
        node(0, None, "Parallel"),
        node(1, 0, "WatchDoorStack"),
        node(2, 0, "Sequence"),
        node(3, 2, "FollowRoute"),
        node(4, 2, "PassThroughDoor"),
        node(5, 0, "MapOccupancyOnceHandedOver"),
        node(6, 0, "GatherFeatures"),
    ]
    assert _bench().moving_leaves(nodes) == {3, 4}  # type: ignore[attr-defined]
