"""Running a sweep: check every input, skip what finished, dispatch, keep, write the table.

``prepare_sweep`` loads the tree and every file map once and checks the generated families
before anything runs (bad input: ``InputError``, nothing written), and tells how long each map
family's runs are expected to take (``order``: they are handed out longest first).
``run_sweep`` records the sweep in ``DIR/sweep.json`` (a folder holds one tree at one version:
a re-run with changed tree files is refused), journals each finished run (``table.Journal``), writes the files of
kept runs to ``DIR/runs/RUN_ID/`` (local workers move them there themselves) and the table at
the end; on Ctrl-C it stops the workers and writes the table of what finished, so the same
command resumes.
"""

from __future__ import annotations

import json
import shlex
import shutil
import subprocess
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from pico_bt.core.files import atomic_write_text
from pico_bt.core.problems import InputError, Problem
from pico_bt.sweeps.executors import Executor
from pico_bt.sweeps.order import dispatch_order, family_costs, wall_length
from pico_bt.sweeps.spec import Job, SweepSpec
from pico_bt.sweeps.table import Journal, load_writer, write_table
from pico_bt.sweeps.worker import (
    RUNS,
    SCRATCH,
    Bundle,
    SweepInputs,
    Toolkit,
    code_version,
    file_sha256,
    map_bundle,
    map_files,
    run_job,
)

SWEEP_FILE = "sweep.json"


@dataclass
class SweepOutcome:
    total: int  # runs in the sweep
    skipped: int  # finished before (resumed)
    done: int  # finished now
    failed: int  # of this sweep's finished runs
    interrupted: bool = False
    rows: list[dict[str, Any]] = field(default_factory=list)  # the table: every row in the folder
    finished: int = 0  # of this sweep's runs (rows of other seeds run into the folder before not)


def prepare_sweep(spec: SweepSpec, toolkit: Toolkit, keep: str, bounds: bool) -> SweepInputs:
    """Load the tree and every file map once (all problems at once); the shared inputs."""
    from pico_bt.trees.loader import load_tree
    from pico_bt.worlds.maps import load_map

    missions = toolkit.missions()
    problems: list[Problem] = []
    tree = Path(spec.tree)
    try:
        loaded = load_tree(tree, toolkit.registry(), missions=missions.names())
    except InputError as exc:
        raise InputError(exc.problems) from None
    maps: dict[str, Bundle] = {}
    walls: dict[str, float] = {}  # a file map's walls: its expected cost
    for source in spec.maps:
        if source.path is None:
            if loaded.mission and source.mission != loaded.mission:
                problems.append(
                    Problem(source.family, None, "", f"tree {tree} runs '{loaded.mission}'")
                )
            continue
        try:
            world = load_map(source.path, missions=missions.names())
        except InputError as exc:
            problems.extend(exc.problems)
            continue
        if loaded.mission and world.mission and world.mission != loaded.mission:
            problems.append(
                Problem(
                    source.path,
                    None,
                    "mission",
                    f"map is for '{world.mission}' but tree {tree} runs '{loaded.mission}'",
                )
            )
        maps[source.path] = map_bundle(Path(source.path))
        walls[source.path] = wall_length(world)
    if problems:
        raise InputError(problems)
    files = [f.path for f in loaded.files]
    # the maps the tree files name must be there too (the loader checks them)
    named = [
        m
        for f in loaded.files
        if f.map_path is not None and Path(f.map_path).is_file()
        for m in map_files(Path(f.map_path))
    ]
    bundle = Bundle.of(files[0], list(files[1:]) + named)
    code_version()  # hashed here once: local workers forked after this inherit it
    costs = family_costs(spec.maps, walls, missions)
    return SweepInputs(
        bundle, spec.tree, maps, keep=keep, toolkit=toolkit, bounds=bounds, costs=costs
    )


def job_inputs(job: Job, inputs: SweepInputs) -> SweepInputs:
    """What one job is sent with: the shared inputs with its own map's files only (a task
    carrying every file map would make a sweep over N file maps send N maps with each of
    its runs)."""
    if job.source.generated:
        return replace(inputs, maps={}, costs={})
    path = str(job.source.path)
    return replace(inputs, maps={path: inputs.maps[path]}, costs={})


def _run_job(item: tuple[Job, SweepInputs]) -> dict[str, Any]:
    job, inputs = item
    return run_job(job, inputs)


def tree_hashes(inputs: SweepInputs) -> tuple[str, dict[str, str]]:
    """The tree's combined hash and each file's (relative to the tree's folder)."""
    files = {name: file_sha256(data)[:16] for name, data in sorted(inputs.tree.files.items())}
    return inputs.tree.digest[:16], files


def git_commit() -> str | None:
    """The checkout's commit (with ``-dirty``), if pico-bt runs from a git checkout."""
    import pico_bt

    assert pico_bt.__file__ is not None
    folder = Path(pico_bt.__file__).parent
    try:
        out = subprocess.run(
            ["git", "describe", "--always", "--dirty", "--abbrev=12"],
            cwd=folder,
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


def reproduce_command(job: Job, tree: str) -> str:
    """The command that runs this job again alone."""
    faults = [] if job.faults == "none" else ["--faults", job.faults]
    run = ["pico-bt", "run", tree]
    if job.source.generated:
        gen = f"pico-bt map generate --mission {job.source.mission} --style {job.source.style} "
        gen += f"--seed {job.seed} -o map.yaml"
        if job.source.rotate is not None:
            gen += f" --rotate {shlex.quote(job.source.rotate)}"
        run += ["--map", "map.yaml"]
    else:
        gen = ""
        run += ["--map", str(job.source.path)]
    run += ["--seed", str(job.seed), "--profile", job.profile, *faults]
    line = " ".join(shlex.quote(w) for w in run)
    return f"{gen} && {line}" if gen else line


def _record(out: Path, spec: SweepSpec, inputs: SweepInputs, force: bool) -> dict[str, Any]:
    """The sweep's record, checked against the folder's (``InputError``: another version of
    the tree); written by ``_write_record``."""
    tree_hash, tree_files = tree_hashes(inputs)
    record = {
        "tree": spec.tree,
        "tree_sha256": tree_hash,
        "tree_files": tree_files,
        "code_version": code_version(),
    }
    path = out / SWEEP_FILE
    if path.exists() and not force:
        old = json.loads(path.read_text(encoding="utf-8"))
        if old.get("tree_sha256") != tree_hash:
            raise InputError(
                [
                    Problem(
                        str(out),
                        None,
                        "",
                        f"holds a sweep of another version of the tree ({old.get('tree')}, "
                        f"{old.get('tree_sha256')}); choose another --out or pass --force",
                    )
                ]
            )
    return record


def _write_record(out: Path, record: dict[str, Any]) -> None:
    """``DIR/sweep.json``, with the checkout's commit (``git describe``: 0.04 s, so asked once
    the runs are handed out, not before)."""
    record["git"] = git_commit()
    atomic_write_text(out / SWEEP_FILE, json.dumps(record, indent=2) + "\n")


def run_sweep(
    spec: SweepSpec,
    inputs: SweepInputs,
    executor: Executor,
    out: Path,
    *,
    force: bool = False,
    on_start: Callable[[int, int], None] | None = None,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> SweepOutcome:
    """Run every job of ``spec`` not yet in ``out``'s journal; the table is written at the end
    (also when interrupted). ``on_start(total, skipped)`` and ``on_row(row)`` drive a display."""
    out.mkdir(parents=True, exist_ok=True)
    record = _record(out, spec, inputs, force)
    journal = Journal(out)
    if force:
        journal.path.unlink(missing_ok=True)
        shutil.rmtree(out / RUNS, ignore_errors=True)
        journal = Journal(out)
    shutil.rmtree(out / SCRATCH, ignore_errors=True)  # what an interrupted sweep left running
    if executor.local:  # the workers write on this disk: kept runs are moved, not sent
        inputs = replace(inputs, local_out=str(out.resolve()))
    jobs = spec.jobs()
    todo = dispatch_order([j for j in jobs if j.key not in journal], inputs.costs)
    by_key = {j.key: j for j in todo}
    outcome = SweepOutcome(total=len(jobs), skipped=len(jobs) - len(todo), done=0, failed=0)
    if on_start is not None:
        on_start(len(jobs), outcome.skipped)
    try:
        results = executor.imap(_run_job, [(j, job_inputs(j, inputs)) for j in todo])
        _write_record(out, record)  # before any row is journalled
        if todo:
            load_writer()  # while the first runs go, not after the last
        for result in results:
            row = result["row"]
            job = by_key[(row["map"], row["seed"], row["profile"], row["faults"])]
            row.update(
                tree_sha256=record["tree_sha256"],
                tree_files=record["tree_files"],
                run_id=job.run_id,
                command=reproduce_command(job, spec.tree),
                kept=bool(result["kept"]),
            )
            if result["files"]:
                folder = out / RUNS / job.run_id
                folder.mkdir(parents=True, exist_ok=True)
                for name, data in result["files"].items():
                    (folder / name).write_bytes(data)
            journal.append(row)
            outcome.done += 1
            if on_row is not None:
                on_row(row)
    except KeyboardInterrupt:
        outcome.interrupted = True
        executor.close()
    except BaseException:
        executor.close()  # stopped before their scratch folder goes, not when collected
        raise
    finally:
        shutil.rmtree(out / SCRATCH, ignore_errors=True)  # the workers are done or stopped
        rows = list(journal.rows.values())
        if rows:
            write_table(out, rows)
        outcome.rows = rows
        keys = {j.key for j in jobs}
        own = [r for r in rows if (r["map"], r["seed"], r["profile"], r["faults"]) in keys]
        outcome.finished = len(own)
        outcome.failed = sum(1 for r in own if not r.get("success"))
    return outcome
