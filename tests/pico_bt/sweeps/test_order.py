"""The order a sweep hands out its runs in (``pico_bt.sweeps.order``): the longest expected
first, by map family, never by a seed's own map; key order within a family."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

from pico_bt.cli.sweep import _toolkit
from pico_bt.sweeps import order
from pico_bt.sweeps.engine import job_inputs, prepare_sweep, run_sweep
from pico_bt.sweeps.order import dispatch_order, family_of
from pico_bt.sweeps.spec import SweepSpec, parse_fault_sets, parse_maps, parse_seeds
from tests.paths import PROJECT

TREE = str(PROJECT / "trees" / "escape_room.yaml")
FILE_MAP = str(PROJECT / "maps" / "escape_room.yaml")
# the course style's rooms have two to three times the default's walls (52-79 m against 22-28 m)
MIXED = f"generated:escape_room,{FILE_MAP},generated:escape_room:course"


def _spec(maps: str, seeds: str = "0-2", faults: list[str] | None = None) -> SweepSpec:
    toolkit = _toolkit()
    styles = {m.name: m.map_styles for m in toolkit.missions() if m.map_styles}
    return SweepSpec(
        TREE, parse_maps(maps, styles), parse_seeds(seeds), ("realistic",), parse_fault_sets(faults)
    )


def test_a_sweep_of_one_family_keeps_its_order_and_generates_no_map(monkeypatch: Any) -> None:
    def no_map(*args: object, **kwargs: object) -> None:
        raise AssertionError("a map was generated to order a sweep of one family")

    monkeypatch.setattr("pico_bt.missions.generated.generate_map", no_map)
    spec = _spec("generated:escape_room", faults=["none", "bump"])
    inputs = prepare_sweep(spec, _toolkit(), "failures", bounds=False)
    assert inputs.costs == {}
    assert dispatch_order(spec.jobs(), inputs.costs) == spec.jobs()


def test_the_longest_family_goes_out_first_in_key_order_within() -> None:
    spec = _spec(MIXED, faults=["none", "bump"])
    inputs = prepare_sweep(spec, _toolkit(), "failures", bounds=False)
    course, default = "generated:escape_room:course", "generated:escape_room:default"
    assert set(inputs.costs) == {course, default, FILE_MAP}
    assert inputs.costs[course] > 1.5 * max(inputs.costs[default], inputs.costs[FILE_MAP])
    jobs = spec.jobs()
    handed = dispatch_order(jobs, inputs.costs)
    assert sorted(handed, key=jobs.index) == jobs  # every job once
    families = [family_of(j) for j in handed]
    assert families[: len(handed) // 3] == [course] * (len(handed) // 3)  # 3 seeds x 2 faults
    ranks = [-inputs.costs[f] for f in families]
    assert ranks == sorted(ranks)  # never a longer family after a shorter one
    for family in set(families):  # and within a family the key order
        mine = [j for j in handed if family_of(j) == family]
        assert mine == [j for j in jobs if family_of(j) == family]
    # what the jobs carry: not the costs
    assert all(job_inputs(j, inputs).costs == {} for j in jobs)


def test_the_order_is_the_family_s_whatever_the_seeds() -> None:
    """A family's expectation comes from its reference members, not from the swept seeds:
    sweeping other seeds gives the same costs."""
    a = prepare_sweep(_spec(MIXED, "0-2"), _toolkit(), "failures", bounds=False).costs
    b = prepare_sweep(_spec(MIXED, "700,9000"), _toolkit(), "failures", bounds=False).costs
    assert a == b
    assert order.REFERENCE_SEEDS == (0, 1, 2)


class _Recording:
    """An executor that runs nothing: it records the order the jobs were handed out in and
    returns no rows."""

    workers = 1
    local = False

    def __init__(self) -> None:
        self.items: list[Any] = []

    def imap(self, fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[Any]:
        self.items = list(items)
        return iter(())

    def close(self) -> None:
        pass


def test_run_sweep_hands_the_jobs_out_in_that_order(tmp_path: Path) -> None:
    spec = _spec(MIXED, "0-1")
    inputs = prepare_sweep(spec, _toolkit(), "failures", bounds=False)
    executor = _Recording()
    run_sweep(spec, inputs, executor, tmp_path / "out")
    handed = [job for job, _ in executor.items]
    assert handed == dispatch_order(spec.jobs(), inputs.costs) != spec.jobs()
    assert family_of(handed[0]) == "generated:escape_room:course"
