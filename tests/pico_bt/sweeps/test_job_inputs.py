"""What a sweep sends with each job: the tree and that job's own map, not every file map."""

from __future__ import annotations

import pickle
from pathlib import Path

from pico_bt.cli.sweep import _toolkit
from pico_bt.sweeps.engine import job_inputs, prepare_sweep
from pico_bt.sweeps.spec import SweepSpec, parse_fault_sets, parse_maps, parse_seeds
from tests.paths import PROJECT

TREE = str(PROJECT / "trees" / "escape_room.yaml")
FILE_MAPS = sorted(str(p) for p in (PROJECT / "maps").glob("escape_room*.yaml"))


def test_a_job_carries_its_own_map_only() -> None:
    toolkit = _toolkit()
    styles = {m.name: m.map_styles for m in toolkit.missions() if m.map_styles}
    spec = SweepSpec(
        TREE,
        parse_maps(",".join([*FILE_MAPS, "generated:escape_room"]), styles),
        parse_seeds("0"),
        ("realistic",),
        parse_fault_sets(None),
    )
    inputs = prepare_sweep(spec, toolkit, "failures", bounds=False)
    assert len(FILE_MAPS) >= 3 and len(inputs.maps) == len(FILE_MAPS)
    jobs = spec.jobs()
    for job in jobs:
        sent = job_inputs(job, inputs)
        if job.source.generated:
            assert sent.maps == {}
        else:
            assert dict(sent.maps) == {str(job.source.path): inputs.maps[str(job.source.path)]}
        assert sent.tree == inputs.tree and sent.keep == inputs.keep
        assert sent.toolkit == inputs.toolkit and sent.local_out == inputs.local_out
    # and what goes down the pipe: one map's files with a file-map job, not all of them
    alone = pickle.dumps(job_inputs(jobs[0], inputs))
    assert len(alone) < len(pickle.dumps(inputs))
    assert Path(str(jobs[0].source.path)).name in {Path(m).name for m in FILE_MAPS}
