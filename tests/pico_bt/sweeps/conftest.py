"""One small sweep shared by the sweep tests (it takes a few seconds on two workers)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from pico_bt.cli import main
from tests.paths import PROJECT

TREE = str(PROJECT / "trees" / "escape_room.yaml")
MAPS = f"{PROJECT / 'maps' / 'escape_room.yaml'},generated:escape_room"
BLIND = "laser_outage:duration=60s:every=1s"  # canonical form: as the table writes it
ARGS = [
    "--maps", MAPS, "--seeds", "0-1", "--faults", "none", "--faults", BLIND, "--no-bounds",
    "--quiet",
]  # fmt: skip


@pytest.fixture(scope="session")
def swept(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The escape tree on the bundled map and two generated ones, seeds 0-1, without faults and
    blind for a minute from about 2 s: 8 runs, the 4 blind ones fail (stopped, no collision)."""
    out = tmp_path_factory.mktemp("sweep") / "a"
    assert main(["sweep", TREE, *ARGS, "--workers", "2", "--out", str(out)]) == 1  # some failed
    return out


def small_sweep() -> tuple[Any, Any]:
    """The ``swept`` fixture's sweep as a spec and its prepared inputs (to run it in-process)."""
    from pico_bt.cli.sweep import _toolkit
    from pico_bt.sweeps.engine import prepare_sweep
    from pico_bt.sweeps.spec import SweepSpec, parse_fault_sets, parse_maps, parse_seeds

    toolkit = _toolkit()
    styles = {m.name: m.map_styles for m in toolkit.missions() if m.map_styles}
    spec = SweepSpec(
        TREE,
        parse_maps(MAPS, styles),
        parse_seeds("0-1"),
        ("realistic",),
        parse_fault_sets(["none", BLIND]),
    )
    return spec, prepare_sweep(spec, toolkit, "failures", bounds=False)
