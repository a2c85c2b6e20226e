"""What a sweep runs: maps (files, globs, generated families), seeds, profiles, fault sets.

``--maps`` takes comma-separated items: a map file, a glob (``maps/*.yaml``) or a
generated family ``generated:MISSION[:STYLE][@DEG|@random]`` (``pico_bt.missions.generated``):
one map per seed, drawn from that seed, so ``--seeds 0-99`` is a hundred different maps;
``@DEG`` turns each about the origin by DEG degrees, ``@random`` by an angle drawn from its seed
(``pico_bt.worlds.rotation``). Every file map
runs with every seed. ``--seeds`` takes ``A-B`` (inclusive) and single seeds, comma-separated.
``--faults`` may be given several times: each is one fault set (faults composed with commas,
``pico_bt.core.faults``), and every run is repeated under each; without it a sweep runs
without faults. A run is identified by (map, seed, profile, faults): its ``key``.
"""

from __future__ import annotations

import glob
import hashlib
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from pico_bt.core.faults import FaultSet
from pico_bt.core.problems import InputError, Problem
from pico_bt.worlds.rotation import parse_rotation, rotation_text

GENERATED = "generated:"
_SEEDS = re.compile(r"^\s*(\d+)\s*(?:-\s*(\d+)\s*)?$")
MAX_SEEDS = 1_000_000  # a typo like 0-99999999 is refused rather than queued


@dataclass(frozen=True)
class MapSource:
    """One map of a sweep: a file, or a generated family's member for one seed."""

    family: str  # the --maps item it came from (a path, a glob or generated:MISSION:STYLE[@R])
    path: str | None = None  # a file map, as given (relative to where the sweep started)
    mission: str | None = None  # a generated family's mission ...
    style: str | None = None  # ... and style
    rotate: str | None = None  # ... and its rotation: degrees or "random" (``@DEG|random``)

    @property
    def generated(self) -> bool:
        return self.path is None


@dataclass(frozen=True)
class Job:
    """One run of a sweep."""

    map: str  # a file's path, or generated:MISSION:STYLE/SEED
    family: str
    seed: int
    profile: str
    faults: str  # FaultSet text, "none" without faults
    source: MapSource

    @property
    def key(self) -> tuple[str, int, str, str]:
        return (self.map, self.seed, self.profile, self.faults)

    @property
    def run_id(self) -> str:
        """A folder name: readable, and unique through a short hash of the key."""
        if self.source.path is not None:
            stem = Path(self.source.path).stem
        else:
            stem = self.map.removeprefix(GENERATED).replace(":", "-").replace("/", "-")
        faults = "" if self.faults == "none" else "-" + re.sub(r"[^A-Za-z0-9]+", "_", self.faults)
        digest = hashlib.sha256(repr(self.key).encode()).hexdigest()[:8]
        name = f"{stem}-s{self.seed}-{self.profile}{faults}"[:80]
        return f"{re.sub(r'[^A-Za-z0-9_.-]+', '_', name)}-{digest}"


@dataclass(frozen=True)
class SweepSpec:
    """A whole sweep, as the command line gave it."""

    tree: str
    maps: tuple[MapSource, ...]
    seeds: tuple[int, ...]
    profiles: tuple[str, ...]
    fault_sets: tuple[FaultSet, ...]

    def jobs(self) -> list[Job]:
        """Every run, in key order (maps as given, then seeds, profiles, faults)."""
        out = []
        for source in self.maps:
            for seed in self.seeds:
                name = f"{source.family}/{seed}" if source.generated else str(source.path)
                for profile in self.profiles:
                    for faults in self.fault_sets:
                        out.append(Job(name, source.family, seed, profile, str(faults), source))
        return out


def parse_seeds(text: str, where: str = "--seeds") -> tuple[int, ...]:
    """``0-99`` or ``3,5,10-12``: the seeds in order, each once."""
    seeds: list[int] = []
    for part in text.split(","):
        m = _SEEDS.match(part)
        if m is None:
            raise InputError(
                [Problem(where, None, "", f"'{part}' is not a seed or a range A-B (e.g. 0-99)")]
            )
        a = int(m.group(1))
        b = int(m.group(2)) if m.group(2) is not None else a
        if b < a:
            raise InputError([Problem(where, None, "", f"'{part}': the range runs backwards")])
        if b - a + 1 + len(seeds) > MAX_SEEDS:
            raise InputError([Problem(where, None, "", f"more than {MAX_SEEDS} seeds")])
        seeds.extend(range(a, b + 1))
    return tuple(dict.fromkeys(seeds))


def parse_maps(
    text: str, generating: dict[str, tuple[str, ...]], where: str = "--maps"
) -> tuple[MapSource, ...]:
    """The maps of ``--maps``; ``generating``: mission -> its map styles (for families)."""
    problems: list[Problem] = []
    out: list[MapSource] = []
    for item in (i.strip() for i in text.split(",")):
        if not item:
            continue
        if item.startswith(GENERATED):
            body, at, turn = item.removeprefix(GENERATED).partition("@")
            mission, _, style = body.partition(":")
            style = style or "default"
            rotate = None
            if at:
                try:
                    rotate = rotation_text(parse_rotation(turn))
                except ValueError as exc:
                    problems.append(Problem(where, None, item, f"after '@': {exc}"))
                    continue
            if mission not in generating:
                problems.append(
                    Problem(
                        where,
                        None,
                        item,
                        f"no generator for mission '{mission}'; generated families: "
                        + ", ".join(f"{GENERATED}{m}" for m in generating),
                    )
                )
            elif style not in generating[mission]:
                problems.append(
                    Problem(
                        where,
                        None,
                        item,
                        f"mission '{mission}' has no map style '{style}'; styles: "
                        + ", ".join(generating[mission]),
                    )
                )
            else:
                family = f"{GENERATED}{mission}:{style}" + (f"@{rotate}" if rotate else "")
                out.append(MapSource(family, mission=mission, style=style, rotate=rotate))
            continue
        if glob.has_magic(item):
            found = sorted(glob.glob(item, recursive=True))
            files = [f for f in found if Path(f).is_file() and not f.endswith(".schema.json")]
            if not files:
                problems.append(Problem(where, None, item, "the pattern matches no map file"))
            out.extend(MapSource(item, path=f) for f in files)
            continue
        if not Path(item).is_file():
            problems.append(Problem(item, None, "", "map file not found"))
            continue
        out.append(MapSource(item, path=item))
    if problems:
        raise InputError(problems)
    if not out:
        raise InputError([Problem(where, None, "", "no maps given")])
    return tuple(dict.fromkeys(out))


def parse_fault_sets(texts: Sequence[str] | None) -> tuple[FaultSet, ...]:
    """One ``FaultSet`` per ``--faults`` (``none`` for a run without faults); all problems."""
    if not texts:
        return (FaultSet(),)
    problems: list[Problem] = []
    out: list[FaultSet] = []
    for text in texts:
        try:
            fs = FaultSet.parse(text)
        except InputError as exc:
            problems.extend(exc.problems)
            continue
        if fs not in out:
            out.append(fs)
    if problems:
        raise InputError(problems)
    return tuple(out)
