"""One run of a sweep inside a long-lived worker process (local or a Dask worker).

The coordinator ships the tree's files (and a file map's files) as bytes with every job, so a
worker on another machine needs pico-bt installed at the same version and nothing else: it
writes them once into a cache folder named by their hash, runs the mission through the
session layer (``pico_bt.session.run.run_mission``) into a scratch folder, and sends back the
table row and, for a run that is kept (a failure, or all with ``--keep all``), the files it
wrote; a local worker, on the sweep folder's own disk, moves them there instead
(``SweepInputs.local_out``). The behaviours, the missions and the IO come in as a ``Toolkit`` of importable
functions the CLI names, so every worker builds the same ones.

py_trees' blackboard is process-global: a process runs one job at a time (a lock, should a
Dask worker have several threads) and clears the blackboard before each.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import socket
import tempfile
import threading
import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import yaml

from pico_bt.core.faults import FaultSet
from pico_bt.sweeps.spec import Job

MAP_FILE_KEYS = ("image", "emc_json", "ros_map")  # keys of a map file that name another file
RUNS = "runs"  # DIR/runs/RUN_ID: a kept run's files
SCRATCH = ".scratch"  # DIR/.scratch: local workers' runs while they go (removed at the end)
KEEP_CHOICES = ("failures", "all", "none")
_LOCK = threading.Lock()


@dataclass(frozen=True)
class Toolkit:
    """What a run needs from the composition root, as importable module-level functions."""

    registry: Callable[[], Any]  # the behaviours a tree may name
    missions: Callable[[], Any]  # the installed missions
    make_io: Callable[..., Any]  # (world, profile, seed[, faults]) -> IO


@dataclass(frozen=True)
class Bundle:
    """Files by path relative to a root, and which one is the entry (the tree or the map)."""

    entry: str
    files: Mapping[str, bytes] = field(default_factory=dict)

    @property
    def digest(self) -> str:
        h = hashlib.sha256(self.entry.encode())
        for name in sorted(self.files):
            h.update(name.encode() + b"\0" + hashlib.sha256(self.files[name]).digest())
        return h.hexdigest()

    @staticmethod
    def of(entry: Path, others: list[Path]) -> Bundle:
        """``entry`` and ``others`` relative to the folder that holds them all."""
        paths = list(dict.fromkeys([entry.resolve(), *(p.resolve() for p in others)]))
        root = Path(os.path.commonpath([str(p.parent) for p in paths]))
        files = {str(p.relative_to(root)): p.read_bytes() for p in paths}
        return Bundle(str(entry.resolve().relative_to(root)), files)


def file_sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def map_files(path: Path) -> list[Path]:
    """A map file and the files it names (image, EMC JSON, a ROS map and its image)."""
    others: list[Path] = []
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError, UnicodeDecodeError):
        doc = None
    if isinstance(doc, dict):
        for key in MAP_FILE_KEYS:
            named = path.parent / str(doc.get(key, ""))
            if isinstance(doc.get(key), str) and named.is_file():
                others.extend(map_files(named) if key == "ros_map" else [named])
    return [path, *others]


def map_bundle(path: Path) -> Bundle:
    files = map_files(path)
    return Bundle.of(files[0], files[1:])


@dataclass(frozen=True)
class SweepInputs:
    """What every job of a sweep shares: the tree, the file maps, what to keep."""

    tree: Bundle
    tree_label: str  # the tree as the sweep was given it (the row's ``tree``)
    maps: Mapping[str, Bundle]  # file maps by their path as given
    keep: str = "failures"
    toolkit: Toolkit | None = None
    bounds: bool = True  # compute each map's lower bound (seconds per map: cached per process)
    # the sweep folder, when the workers share this machine's disk (local workers): a run
    # writes into DIR/.scratch and a kept one is moved to DIR/runs/RUN_ID, its files never
    # read back nor sent; None (a Dask cluster): they come back with the row as bytes
    local_out: str | None = None
    # each map family's expected cost (``order.family_costs``): the coordinator's, to hand the
    # runs out longest first; not sent with the jobs (``engine.job_inputs``)
    costs: Mapping[str, float] = field(default_factory=dict)


@cache
def _cache_root() -> Path:
    return Path(tempfile.mkdtemp(prefix="pico-bt-sweep-"))


def materialise(bundle: Bundle) -> Path:
    """The bundle's entry file, written (once per process) under the cache folder."""
    folder = _cache_root() / bundle.digest[:16]
    if not (folder / ".complete").exists():
        for name, data in bundle.files.items():
            target = folder / name
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(data)
        (folder / ".complete").write_text("", encoding="utf-8")
    return folder / bundle.entry


@cache
def code_version() -> str:
    """``VERSION+src.HASH``: the package version and a hash of every module's source, by
    module name (the same for an editable checkout and an installed wheel)."""
    from importlib.metadata import PackageNotFoundError, version
    from importlib.util import find_spec

    try:
        ver = version("pico-bt")
    except PackageNotFoundError:
        ver = "unknown"
    digests: dict[str, str] = {}
    # the folders of the three installed packages, found without importing the two that this
    # package may not use (only their source is read, to hash it)
    for prefix, name in (
        ("pico_bt", "pico_bt"),
        ("behaviours", "pico_bt.behaviours"),
        ("sim", "pico_bt.sim"),
    ):
        spec = find_spec(name)
        assert spec is not None and spec.origin is not None
        folder = Path(spec.origin).parent
        for f in sorted(folder.rglob("*.py")):
            rel = f.relative_to(folder)
            if prefix == "pico_bt" and rel.parts[0] in ("behaviours", "sim", "data"):
                continue  # an installed wheel nests them: counted under their own names
            digests[f"{prefix}/{rel.as_posix()}"] = hashlib.sha256(f.read_bytes()).hexdigest()
    h = hashlib.sha256("".join(f"{k}:{v}\n" for k, v in sorted(digests.items())).encode())
    return f"{ver}+src.{h.hexdigest()[:12]}"


def _map_for(job: Job, inputs: SweepInputs, scratch: Path, toolkit: Toolkit) -> Path:
    if not job.source.generated:
        return materialise(inputs.maps[str(job.source.path)])
    from pico_bt.missions.generated import generate_map
    from pico_bt.worlds.generation import write_map
    from pico_bt.worlds.rotation import parse_rotation

    assert job.source.mission is not None and job.source.style is not None
    rotate = None if job.source.rotate is None else parse_rotation(job.source.rotate)
    doc = generate_map(
        job.source.mission, job.seed, job.source.style, toolkit.missions(), rotate=rotate
    )
    return write_map(doc, scratch / "map.yaml")


_BOUNDS: dict[str, float | None] = {}  # map file digest -> lower bound (m), this process


def _bound_fields(map_path: Path, row: dict[str, Any], toolkit: Toolkit) -> dict[str, Any]:
    """``lower_bound_m`` of the map (the mission's) and ``bound_ratio``: the mission time over
    the time the bound takes at PICO's top speed."""
    from pico_bt.core.io import MAX_TRANSLATION
    from pico_bt.worlds.maps import load_map

    digest = file_sha256(map_path.read_bytes())
    if digest not in _BOUNDS:
        world = load_map(map_path)
        mission = toolkit.missions().get(str(row["mission"]))
        _BOUNDS[digest] = mission.lower_bound_m(world)
    bound = _BOUNDS[digest]
    if bound is None or bound <= 0.0:
        return {"lower_bound_m": None, "bound_ratio": None}
    ratio = float(row["sim_time_s"]) / (bound / MAX_TRANSLATION)
    return {"lower_bound_m": round(bound, 3), "bound_ratio": round(ratio, 3)}


def run_job(job: Job, inputs: SweepInputs) -> dict[str, Any]:
    """Run ``job``; ``{"row": ..., "files": {name: bytes}, "kept": bool}``: a kept run's files
    as bytes, or none when they were moved to the sweep's folder (``SweepInputs.local_out``)."""
    import py_trees

    from pico_bt.session.run import RunOptions, run_mission

    toolkit = inputs.toolkit
    assert toolkit is not None
    with _LOCK:
        t0, c0 = time.perf_counter(), time.thread_time()  # the job runs in this thread
        if inputs.local_out is not None:  # on the disk its kept folder goes to: moved, not copied
            (Path(inputs.local_out) / SCRATCH).mkdir(parents=True, exist_ok=True)
            scratch = Path(tempfile.mkdtemp(prefix="run-", dir=Path(inputs.local_out) / SCRATCH))
        else:
            scratch = Path(tempfile.mkdtemp(prefix="run-", dir=_cache_root()))
        out = scratch / "out"
        row: dict[str, Any] = {}
        error = None
        try:
            map_path = _map_for(job, inputs, scratch, toolkit)
            options = RunOptions(
                tree=materialise(inputs.tree),
                map=map_path,
                seed=job.seed,
                profile=job.profile,
                out=out,
                log=inputs.keep != "none",
                progress=False,
                faults=FaultSet.parse(job.faults),
            )
            row = dict(
                run_mission(options, toolkit.registry(), toolkit.make_io, toolkit.missions())
            )
            if inputs.bounds:
                row.update(_bound_fields(map_path, row, toolkit))
        except Exception:  # a bug in a run must not end the sweep: it is a row of its own
            error = traceback.format_exc()
            row = {"success": False, "result": "error: " + error.strip().splitlines()[-1]}
        finally:  # run_mission starts on an empty blackboard; this frees the run's keys
            py_trees.blackboard.Blackboard.clear()
        keep = inputs.keep == "all" or (inputs.keep == "failures" and not row.get("success"))
        kept: list[Path] = []
        if keep and out.is_dir():
            kept = [f for f in sorted(out.iterdir()) if f.is_file()]
        if keep and job.source.generated:  # the generated map (a raster one has its picture)
            kept += sorted(scratch.glob("map.*"))
        files: dict[str, bytes] = {}
        if (kept or error is not None) and inputs.local_out is not None:
            _move_kept(kept, error, Path(inputs.local_out) / RUNS / job.run_id, scratch)
        elif kept or error is not None:
            files = {f.name: f.read_bytes() for f in kept}
            if error is not None:
                files["error.txt"] = error.encode()
        shutil.rmtree(scratch, ignore_errors=True)
        row.update(
            {
                "map": job.map,
                "family": job.family,
                "seed": job.seed,
                "profile": job.profile,
                "faults": job.faults,
                "tree": inputs.tree_label,
                "error": error is not None,
                "code_version": code_version(),
                "worker": f"{socket.gethostname()}:{os.getpid()}",
                "job_wall_s": round(time.perf_counter() - t0, 3),
                # its CPU: job_wall_s - job_cpu_s is what it waited (for a core, mostly)
                "job_cpu_s": round(time.thread_time() - c0, 3),
            }
        )
        return {"row": row, "files": files, "kept": bool(kept) or error is not None}


def _move_kept(files: list[Path], error: str | None, folder: Path, scratch: Path) -> None:
    """A kept run's files into ``folder`` (replacing a folder an interrupted sweep left): moved
    within one disk, then the folder renamed into place whole."""
    ready = scratch / "kept"
    ready.mkdir()
    for f in files:
        f.replace(ready / f.name)
    if error is not None:
        (ready / "error.txt").write_text(error, encoding="utf-8")
    folder.parent.mkdir(parents=True, exist_ok=True)
    if folder.exists():
        shutil.rmtree(folder)
    ready.replace(folder)
