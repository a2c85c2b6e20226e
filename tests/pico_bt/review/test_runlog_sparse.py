"""The recorder reads again only the nodes whose status or feedback can have changed in a tick
(``TickRecorder._touched``): its records are the ones reading every node gives, on the
bundled missions and on small trees that stop nodes through decorators and composites."""

from __future__ import annotations

from pathlib import Path

import py_trees
import pytest
from py_trees.common import Status

from pico_bt.review.runlog import RunLogWriter, TickRecorder, read_run_log
from pico_bt.runtime.runner import MissionRunner
from pico_bt.trees.loader import load_tree
from tests.paths import PROJECT


def _same(a: TickRecorder, b: TickRecorder, tick: int, time: float) -> None:
    from pico_bt.core.io import Command

    ra = a.record(tick=tick, time=time, laser=None, odometry=None, effort=None, command=Command())
    rb = b.record(tick=tick, time=time, laser=None, odometry=None, effort=None, command=Command())
    assert ra.changed_nodes is not None and rb.changed_nodes is None
    for name in ("ticked", "statuses", "feedback", "ended", "blackboard", "removed", "events"):
        assert getattr(ra, name) == getattr(rb, name), (tick, name)


@pytest.mark.parametrize(
    ("tree", "seconds"),
    [("escape_room.yaml", 60.0), ("hospital.yaml", 45.0), ("hospital_grid.yaml", 30.0)],
)
def test_reading_the_touched_nodes_gives_the_records_of_reading_all(
    tree: str, seconds: float
) -> None:
    from pico_bt.behaviours import default_registry
    from pico_bt.sim.simio import SimIO
    from pico_bt.worlds.maps import load_map

    py_trees.blackboard.Blackboard.clear()
    try:
        loaded = load_tree(PROJECT / "trees" / tree, default_registry())
        assert loaded.map_path is not None
        io = SimIO(load_map(loaded.map_path), profile="realistic", seed=1)
        runner = MissionRunner(loaded.root, io, time_limit_s=seconds, seed=1)
        sparse = TickRecorder(loaded.root, sources=loaded.sources)
        full = TickRecorder(loaded.root, sources=loaded.sources, full_read=True)
        sparse.attach(runner.tree)
        full.attach(runner.tree)
        runner.add_observer(lambda info: _same(sparse, full, info.tick, info.time))
        runner.run()
        assert runner.ticks > 100
    finally:
        py_trees.blackboard.Blackboard.clear()


class _Leaf(py_trees.behaviour.Behaviour):
    """RUNNING for ``runs`` ticks, then SUCCESS; says so in its feedback, and in ``terminate``
    (which py_trees calls from ``stop`` even on an INVALID node under a decorator)."""

    def __init__(self, name: str, runs: int) -> None:
        super().__init__(name)
        self.runs, self.count, self.stops = runs, 0, 0

    def update(self) -> Status:
        self.count += 1
        self.feedback_message = f"tick {self.count}"
        return Status.RUNNING if self.count <= self.runs else Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        self.stops += 1
        self.feedback_message = f"stop {self.stops}: to {new_status.value} after {self.count}"


class _Script(py_trees.behaviour.Behaviour):
    """Returns the statuses of ``script`` (S, F, R) tick by tick, round and round."""

    CODES = {"S": Status.SUCCESS, "F": Status.FAILURE, "R": Status.RUNNING}

    def __init__(self, name: str, script: str) -> None:
        super().__init__(name)
        self.script, self.count = script, 0

    def update(self) -> Status:
        self.count += 1
        return self.CODES[self.script[(self.count - 1) % len(self.script)]]


class _Overrule(py_trees.decorators.Decorator):
    """RUNNING without ticking its child on every other tick (as a safety layer that takes
    over): its child may be INVALID while it is not."""

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour) -> None:
        super().__init__(name=name, child=child)
        self.count = 0

    def tick(self):  # type: ignore[no-untyped-def]
        self.count += 1
        if self.count % 2:
            if self.status != Status.RUNNING:
                self.initialise()
            self.feedback_message = "overruling"
            self.status = Status.RUNNING
            yield self
            return
        yield from super().tick()

    def update(self) -> Status:
        return self.decorated.status


def test_stops_through_decorators_and_priority_switches_are_read() -> None:
    # a selector whose first child (a scripted condition, inverted twice)
    # pre-empts running branches: a sequence of two leaves under a chain of decorators, and
    # a leaf under a decorator that overrules it (stopped while INVALID: its terminate talks)
    flip = _Script("flip", "FFFRRFRFRSFSFFR")
    guard = py_trees.decorators.Inverter("not", py_trees.decorators.Inverter("not not", flip))
    leaves = py_trees.composites.Sequence(
        "work", memory=True, children=[_Leaf("a", 2), _Leaf("b", 4)]
    )
    chain = py_trees.decorators.Repeat(
        "again", py_trees.decorators.Inverter("inv", leaves), num_success=-1
    )
    overruled = py_trees.decorators.Inverter(
        "outer", _Overrule("overrule", py_trees.decorators.Inverter("inner", _Leaf("c", 9)))
    )
    branch = py_trees.composites.Parallel(
        "both",
        policy=py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=False),
        children=[chain, overruled],
    )
    root = py_trees.composites.Selector("root", memory=False, children=[guard, branch])
    tree = py_trees.trees.BehaviourTree(root)
    sparse, full = TickRecorder(root), TickRecorder(root, full_read=True)
    sparse.attach(tree)
    full.attach(tree)
    for k in range(40):
        tree.tick()
        _same(sparse, full, k, 0.1 * k)
    root.stop(Status.INVALID)  # (what the runner does when a run is cut): nodes still read
    tree.tick()
    _same(sparse, full, 40, 4.0)


def test_a_logged_run_reads_back_each_nodes_status_as_read_in_full(tmp_path: Path) -> None:
    # the writer compares only the recorder's changed nodes: the log it writes reads back to
    # the records a recorder reading every node makes
    from pico_bt.behaviours import default_registry
    from pico_bt.sim.simio import SimIO
    from pico_bt.worlds.maps import load_map

    py_trees.blackboard.Blackboard.clear()
    try:
        tree = PROJECT / "trees" / "hospital.yaml"
        loaded = load_tree(tree, default_registry())
        assert loaded.map_path is not None
        io = SimIO(load_map(loaded.map_path), profile="realistic", seed=2)
        runner = MissionRunner(loaded.root, io, time_limit_s=30.0, seed=2)
        full = TickRecorder(loaded.root, sources=loaded.sources, full_read=True)
        full.attach(runner.tree)
        seen: list[tuple[tuple[Status, ...], tuple[str, ...], dict[int, Status]]] = []

        def observe(info: object) -> None:
            from pico_bt.core.io import Command

            r = full.record(
                tick=0, time=0.0, laser=None, odometry=None, effort=None, command=Command()
            )
            seen.append((r.statuses, r.feedback, r.ended))

        runner.add_observer(observe)
        writer = RunLogWriter.attached(
            tmp_path / "run.pblog", runner, sources=loaded.sources, header={"tree": str(tree)}
        )
        runner.run()
        writer.close({"result": "cut"})
    finally:
        py_trees.blackboard.Blackboard.clear()
    log = read_run_log(tmp_path / "run.pblog")
    assert len(log.ticks) == len(seen) > 100
    for rec, (statuses, feedback, ended) in zip(log.ticks, seen, strict=True):
        assert (rec.statuses, rec.feedback, rec.ended) == (statuses, feedback, ended), rec.tick


def test_objects_with_objects_own_repr_copy_as_their_stable_repr_made_once_a_type() -> None:
    from pico_bt.review.runlog.values import Copier, stable_repr

    class Plain:
        pass

    class Talks:
        def __init__(self) -> None:
            self.said = "hello"

        def __repr__(self) -> str:
            return f"Talks({self.said})"

    a, b = Plain(), Plain()
    copy, frozen = Copier().copy(a, 0)
    assert copy == {"__repr__": stable_repr(a)} == {"__repr__": stable_repr(b)}
    assert frozen  # (its copy cannot change: the same object is not looked at again)
    assert Copier().copy(b, 0) == (copy, True)
    t = Talks()
    assert Copier().copy(t, 0) == ({"__repr__": "Talks(hello)"}, False)
    t.said = "bye"  # a repr of its own is read every time
    assert Copier().copy(t, 0) == ({"__repr__": "Talks(bye)"}, False)
