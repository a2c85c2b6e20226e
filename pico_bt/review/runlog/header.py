"""The run log's header fields: the tree's node table (``node_table``) and what ran, where
(``run_header``); ``writer`` puts them in the first record.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any
from uuid import UUID

import numpy as np
import py_trees
from py_trees.behaviour import Behaviour

from pico_bt.review.runlog.format import NodeInfo

if TYPE_CHECKING:
    from pico_bt.trees.shapes import LoadedTree, NodeSource
    from pico_bt.worlds.maps import WorldMap


def _preorder(root: Behaviour) -> list[tuple[Behaviour | None, Behaviour]]:
    out: list[tuple[Behaviour | None, Behaviour]] = []
    stack: list[tuple[Behaviour | None, Behaviour]] = [(None, root)]
    while stack:
        parent, node = stack.pop()
        out.append((parent, node))
        stack.extend((node, c) for c in reversed(node.children))
    return out


def _kind_of(node: Behaviour) -> str:
    kind = getattr(type(node), "KIND", None)
    if isinstance(kind, str):
        return kind
    if isinstance(node, py_trees.composites.Composite):
        return "composite"
    if isinstance(node, py_trees.decorators.Decorator):
        return "decorator"
    return "action"


def node_table(root: Behaviour, sources: Mapping[UUID, NodeSource] | None = None) -> list[NodeInfo]:
    """The tree's nodes in preorder; paths, types and kinds from the loader when given,
    else made up from the names (``root/Name/children[i]/Child``)."""
    sources = sources or {}
    pairs = _preorder(root)
    index = {node.id: i for i, (_, node) in enumerate(pairs)}
    made_up: dict[UUID, str] = {}
    table: list[NodeInfo] = []
    for i, (parent, node) in enumerate(pairs):
        src = sources.get(node.id)
        if src is not None:
            path, type_name, kind, safety = src.path, src.type_name, str(src.kind), src.is_safety
            file, line = str(src.file), src.line
        else:
            if parent is None:
                path = f"root/{node.name}"
            else:
                k = parent.children.index(node)
                path = f"{made_up[parent.id]}/children[{k}]/{node.name}"
            type_name, kind, file, line = type(node).__name__, _kind_of(node), None, None
            safety = kind == "decorator" and node.name.startswith("Safety: ")
        made_up[node.id] = path
        memory = getattr(node, "memory", None)
        table.append(
            NodeInfo(
                index=i,
                name=node.name,
                type=type_name,
                kind=kind,
                parent=None if parent is None else index[parent.id],
                path=path,
                is_safety=safety,
                file=file,
                line=line,
                memory=memory if isinstance(memory, bool) else None,
            )
        )
    return table


def _file_digest(path: Path) -> str | None:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return None


def run_header(
    *,
    tree: str | Path,
    loaded: LoadedTree | None = None,
    world: WorldMap | None = None,
    map_path: str | Path | None = None,
    seed: int = 0,
    profile: str = "",
    mission: str | None = None,
    tick_hz: float | None = None,
    time_limit_s: float | None = None,
    tracks: Sequence[Any] = (),
) -> dict[str, Any]:
    """The header fields of a run (the writer adds the node table and initial state).

    ``tracks``: the mission's pose tracks (``PoseTrack``: key, label, colour), so a viewer
    draws them in the map frame without knowing the mission; the map's annotated rooms go
    in ``rooms`` (names and polygons)."""
    tree_path = Path(tree)
    out: dict[str, Any] = {
        "tree": str(tree),
        "tree_resolved": str(tree_path.resolve()),
        "map": str(map_path) if map_path is not None else None,
        "seed": int(seed),
        "profile": profile,
        "mission": mission,
        "tick_hz": tick_hz,
        "time_limit_s": time_limit_s,
    }
    if loaded is not None:
        out["description"] = loaded.description
        out["files"] = [
            {"path": str(f.path), "sha256": _file_digest(Path(f.path))} for f in loaded.files
        ]
    if world is not None:
        out["map_name"] = world.name
        out["walls"] = np.asarray(world.walls, dtype=float).reshape(-1, 4).tolist()
        out["object_segments"] = world.object_segments().tolist()
        out["object_circles"] = world.object_circles().tolist()
        out["start"] = [world.start.x, world.start.y, world.start.yaw]
        out["rooms"] = [
            {"name": r.name, "polygon": [list(p) for p in r.polygon]}
            for r in world.annotations.rooms
        ]
    out["tracks"] = [{"key": t.key, "label": t.label, "colour": list(t.colour)} for t in tracks]
    return out
