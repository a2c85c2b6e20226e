"""What ticking the tree costs without the leaves' own work: py_trees' per-node machinery.

    python bench/bench_tree_overhead.py RUN.pblog [--rounds 3]

Replays a run log's inputs through its tree (``pico-bt replay --check``'s machinery) twice
per round and times ``tick_tree`` alone (CPU seconds, ``time.process_time``), not the IO
layer around it:

* **real**: the tree as it ran;
* **bare**: every leaf's ``update`` answers the status the log recorded for it at that tick,
  with ``initialise`` and ``terminate`` doing nothing, every decorator of the house's own
  (the mission guard, the safety layer) passes its child's status through (or, where the log
  shows it overruled its child, returns RUNNING without ticking it, as it did). The same
  nodes are ticked in the same order with the same statuses (checked on every tick: the
  bare replay's visited nodes and statuses must be the logged ones), so what is left is the
  composites', decorators' and leaves' py_trees machinery: generators, status bookkeeping,
  ``stop`` / ``terminate`` walks, the visitor hooks of ``tick_tree``.

Prints ms per tick of both, nodes ticked per tick, and the machinery's cost per ticked
node.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import py_trees
from py_trees.common import Status

from pico_bt.behaviours import default_registry
from pico_bt.review import replay
from pico_bt.review.runlog import read_run_log
from pico_bt.review.runlog.header import _preorder
from pico_bt.runtime import runner

HOUSE_DECORATORS = ("WallRepulsion", "MissionGuard")


def _nodes(root: py_trees.behaviour.Behaviour) -> list[py_trees.behaviour.Behaviour]:
    """The tree's nodes in the run log's order (preorder)."""
    return [node for _, node in _preorder(root)]


def _bare(root: py_trees.behaviour.Behaviour, current: list[Any]) -> None:
    """Stub the leaves and the house's decorators of the tree at ``root`` (module text)."""
    nodes = _nodes(root)
    index = {id(n): i for i, n in enumerate(nodes)}

    def logged(i: int) -> Status:
        status: Status = current[0].statuses[i]
        return status

    for node in nodes:
        i = index[id(node)]
        if isinstance(node, py_trees.decorators.Decorator):
            if type(node).__name__ not in HOUSE_DECORATORS:
                continue
            child = index[id(node.decorated)]

            def tick(
                self: Any = node, i: int = i, child: int = child
            ) -> Iterator[py_trees.behaviour.Behaviour]:
                if child in current[1]:  # the log shows the child ticked: pass through
                    yield from py_trees.decorators.Decorator.tick(self)
                    return
                self.status = Status.RUNNING  # overruled the child, as logged
                yield self

            node.tick = tick  # type: ignore[method-assign]
            node.update = lambda i=i: logged(i)  # type: ignore[method-assign]
            node.initialise = lambda: None  # type: ignore[method-assign]
            node.terminate = lambda new_status: None  # type: ignore[method-assign]
        elif not node.children:
            node.update = lambda i=i: logged(i)  # type: ignore[method-assign]
            node.initialise = lambda: None  # type: ignore[method-assign]
            node.terminate = lambda new_status: None  # type: ignore[method-assign]


def replay_timed(log_path: Path, bare: bool) -> tuple[float, int, int, int]:
    """(CPU s in ``tick_tree``, ticks, nodes ticked, ticks whose path differed from the log)."""
    log = read_run_log(log_path)
    current: list[Any] = [None, frozenset()]
    spent = [0.0, 0]
    tick_tree = runner.tick_tree

    def timed(tree: py_trees.trees.BehaviourTree) -> int:
        t0 = time.process_time()
        n = tick_tree(tree)
        spent[0] += time.process_time() - t0
        spent[1] += n
        return n

    load = replay.ReplayIO.load

    def loading(self: replay.ReplayIO, rec: Any) -> None:
        current[0] = rec
        current[1] = frozenset(rec.ticked)
        load(self, rec)

    load_tree = replay.load_tree

    def loading_tree(*a: Any, **k: Any) -> Any:
        loaded = load_tree(*a, **k)
        if bare:
            _bare(loaded.root, current)
        return loaded

    differed = [0]

    def compare(logged: Any, got: Any) -> None:
        if logged.ticked != got.ticked or logged.statuses != got.statuses:
            differed[0] += 1

    runner.tick_tree = timed  # type: ignore[assignment]
    replay.ReplayIO.load = loading  # type: ignore[method-assign]
    replay.load_tree = loading_tree  # type: ignore[assignment]
    try:
        report = replay.replay_inputs(
            log, default_registry(), stop_at_divergence=False, on_tick=compare
        )
    finally:
        runner.tick_tree = tick_tree
        replay.ReplayIO.load = load  # type: ignore[method-assign]
        replay.load_tree = load_tree
    return spent[0], report.ticks_replayed, spent[1], differed[0]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log", type=Path)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    real: list[float] = []
    bare: list[float] = []
    for _ in range(args.rounds):
        cpu, ticks, visited, differed = replay_timed(args.log, bare=False)
        real.append(1e3 * cpu / ticks)
        cpu_b, ticks_b, visited_b, differed_b = replay_timed(args.log, bare=True)
        bare.append(1e3 * cpu_b / ticks_b)
        assert ticks_b == ticks and visited_b == visited, "the bare tree took another path"
    print(f"{args.log}: {ticks} ticks, {visited / ticks:.1f} nodes ticked per tick")
    print(f"  ticks whose path differed from the log: real {differed}, bare {differed_b}")
    r, b = statistics.median(real), statistics.median(bare)
    print(f"  tick_tree, real tree : {r:6.3f} ms/tick CPU (median of {args.rounds})")
    print(f"  tick_tree, bare tree : {b:6.3f} ms/tick CPU ({100 * b / r:.0f} % of real): "
          f"{1e3 * b / (visited / ticks):.1f} us per ticked node")  # fmt: skip


if __name__ == "__main__":
    main()
