"""pico_bt.sweeps.spec: what a sweep runs, from the command line's words."""

from __future__ import annotations

from pathlib import Path

import pytest

from pico_bt.core.problems import InputError
from pico_bt.sweeps.spec import SweepSpec, parse_fault_sets, parse_maps, parse_seeds
from tests.paths import PROJECT

STYLES = {"escape_room": ("default",), "hospital": ("default", "course")}


def test_seeds_are_ranges_and_singles_in_order_once() -> None:
    assert parse_seeds("0-3") == (0, 1, 2, 3)
    assert parse_seeds("5, 1-2,5") == (5, 1, 2)
    for bad in ("3-1", "a", "1-", "-2", ""):
        with pytest.raises(InputError):
            parse_seeds(bad)


def test_maps_are_files_globs_and_generated_families(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(PROJECT)
    maps = parse_maps(
        "maps/hospital.yaml,maps/escape_room_*.yaml,generated:hospital:course", STYLES
    )
    assert maps[0].path == "maps/hospital.yaml" and maps[0].family == "maps/hospital.yaml"
    globbed = [m for m in maps if m.family == "maps/escape_room_*.yaml"]
    assert [Path(m.path or "").name for m in globbed] == [
        "escape_room_behind.yaml",
        "escape_room_crooked.yaml",
        "escape_room_narrow.yaml",
    ]
    assert maps[-1].generated and maps[-1].mission == "hospital" and maps[-1].style == "course"
    assert parse_maps("generated:escape_room", STYLES)[0].family == "generated:escape_room:default"


def test_bad_maps_are_all_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(PROJECT)
    with pytest.raises(InputError) as err:
        parse_maps("nope.yaml,maps/zz*.yaml,generated:pirouette,generated:hospital:fancy", STYLES)
    text = str(err.value)
    assert "map file not found" in text and "matches no map file" in text
    assert "no generator for mission 'pirouette'" in text and "no map style 'fancy'" in text


def test_jobs_cross_maps_seeds_profiles_and_fault_sets(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(PROJECT)
    spec = SweepSpec(
        "trees/escape_room.yaml",
        parse_maps("maps/escape_room.yaml,generated:escape_room", STYLES),
        parse_seeds("0-2"),
        ("realistic", "emc2018"),
        parse_fault_sets(["none", "laser_outage:2s,wheel_slip"]),
    )
    jobs = spec.jobs()
    assert len(jobs) == 2 * 3 * 2 * 2
    assert len({j.key for j in jobs}) == len(jobs) and len({j.run_id for j in jobs}) == len(jobs)
    gen = [j for j in jobs if j.source.generated]
    assert {j.map for j in gen} == {f"generated:escape_room:default/{s}" for s in range(3)}
    assert {j.faults for j in jobs} == {"none", "laser_outage,wheel_slip"}
    assert jobs[0].run_id.startswith("escape_room-s0-realistic-")


def test_fault_sets_report_every_problem() -> None:
    with pytest.raises(InputError) as err:
        parse_fault_sets(["laser_outage:2x", "bum"])
    assert len(err.value.problems) == 2
