"""The per-fault-set table a sweep of several fault sets prints."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from pico_bt.cli import main
from pico_bt.sweeps.by_fault import MAX_FAILED, fault_lines, format_fault_table
from tests.pico_bt.sweeps.conftest import ARGS, BLIND, TREE


def row(faults: str, seed: int, ok: bool, **more: Any) -> dict[str, Any]:
    return {
        "map": "generated:m:default/" + str(seed),
        "family": "generated:m:default",
        "seed": seed,
        "profile": "realistic",
        "faults": faults,
        "success": ok,
        "collisions": 0,
        "min_clearance_m": 0.2,
        **more,
    }


def test_each_fault_set_gets_its_line_in_the_given_order() -> None:
    rows = [
        row("none", 1, True, min_clearance_m=0.15),
        row("none", 2, True),
        row("bump", 2, False, collisions=2, min_clearance_m=0.0, fault_events=2),
        row("bump", 1, True, fault_events=0),
        row("bump", 3, False),
    ]
    lines = fault_lines(rows, ["bump", "none", "wheel_slip"])
    assert [x.faults for x in lines] == ["bump", "none", "wheel_slip"]
    bump, none, slip = lines
    assert (bump.runs, bump.succeeded, bump.collided, bump.min_clearance_m) == (3, 1, 1, 0.0)
    assert (bump.evented, none.evented) == (1, 0)  # no field (a run without faults): none
    assert bump.failed == ("2", "3")  # seed order; one map family and profile: seeds alone
    assert (none.runs, none.succeeded, none.collided, none.min_clearance_m) == (2, 2, 0, 0.15)
    assert (slip.runs, slip.failed, slip.min_clearance_m) == (0, (), None)  # none finished yet
    text = format_fault_table(lines).splitlines()
    assert text[0].split()[:3] == ["faults", "runs", "success"] and "events" in text[0]
    assert text[1].split()[:3] == ["bump", "3", "33.3%"] and text[1].endswith("  2 3")
    assert "0.000 m" in text[1] and "0.150 m" in text[2] and text[2].endswith("  -")
    assert text[3].split()[:3] == ["wheel_slip", "0", "-"]


def test_failed_runs_name_their_map_and_profile_when_the_sweep_has_several() -> None:
    rows = [
        row("none", 1, False),
        {
            **row("none", 1, False),
            "map": "maps/a.yaml",
            "family": "maps/a.yaml",
            "profile": "emc2018",
        },
    ]
    (line,) = fault_lines(rows, ["none"])
    assert set(line.failed) == {"generated:m:default@1/realistic", "maps/a.yaml@1/emc2018"}


def test_a_long_list_of_failures_is_cut_and_counted() -> None:
    rows = [row("none", s, False) for s in range(MAX_FAILED + 3)]
    text = format_fault_table(fault_lines(rows, ["none"]))
    assert text.endswith(f" {MAX_FAILED - 1} (+3 more)")


def test_the_command_prints_it_for_a_sweep_of_several_fault_sets(
    swept: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The shared sweep run again (every run from before): 4 runs each, the blind ones failed."""
    capsys.readouterr()
    assert main(["sweep", TREE, *ARGS, "--workers", "1", "--out", str(swept)]) == 1
    out = capsys.readouterr().out.splitlines()
    i = next(k for k, line in enumerate(out) if line.startswith("faults "))
    none, blind = out[i + 1].split(), out[i + 2].split()
    assert none[:3] == ["none", "4", "100.0%"] and none[-1] == "-"
    assert blind[:3] == [BLIND, "4", "0.0%"] and len(blind) > 8  # the failed runs named
    assert (none[4], blind[4]) == ("0", "4")  # runs with fault events: the outage in each


def test_a_sweep_of_one_fault_set_prints_no_table(
    swept: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import shutil

    folder = tmp_path / "copy"
    shutil.copytree(swept, folder)
    i = ARGS.index(BLIND)
    args = ARGS[: i - 1] + ARGS[i + 1 :]
    capsys.readouterr()
    assert main(["sweep", TREE, *args, "--workers", "1", "--out", str(folder)]) == 0
    assert not any(line.startswith("faults ") for line in capsys.readouterr().out.splitlines())
