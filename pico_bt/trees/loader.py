"""Tree files: YAML behaviour trees, validated as a whole, built into py_trees.

The format
----------

.. code-block:: yaml

    description: Leave the room through its exit corridor.  # required: one sentence of intent
    mission: NAME                  # optional: an installed mission (pico_bt.missions)
    map: ../maps/room.yaml         # optional default map, relative to this file
    time_limit_s: 300              # optional mission time limit, s (0 < t <= 3600)
    tick_hz: 10                    # optional tick rate, Hz (1..100)
    inputs: [world_model]          # optional: mission inputs the tree needs (--world-model)
    safety: {distance_m: 0.15}     # optional parameters of the safety decorator
    root:                          # required: the top node
      type: Sequence               # a registered type name (``pico_bt.trees.registry``)
      name: Escape                 # optional, defaults to the type name
      memory: true                 # the type's parameters, inline, checked by its Params model
      children:                    # composites only: a non-empty list of nodes
        - type: IsExitVisible
        - include: subtrees/find_exit.yaml   # a whole file as one node, relative to this file
          name: FindExit                     # optional: renames the included root
      # child: {type: ...}         # decorators only: exactly one node

A node is either ``{type: ..., name: ..., <parameters>, children|child: ...}`` or
``{include: FILE, name: ...}``. The keys ``type``, ``name``, ``children``, ``child`` and
``include`` are reserved; every other key of a typed node is a parameter. An included file
has the same schema (``description`` and ``root`` required); its ``mission``, ``map``,
``time_limit_s``, ``tick_hz`` and ``safety`` are checked and kept in ``LoadedTree.files`` but
do not affect the including tree, so each subtree file can also be run on its own.

The safety layer
----------------

(A file whose root is a decorator declaring ``ABOVE_SAFETY = True``, the mission guard,
gets the safety decorator under its root, over the root's child: the referee keeps
counting time while the safety layer overrules the mission.)

When the registry names a ``safety_decorator``, the loader puts it over the root of every
file, the top file and each inclusion: ``Safety: <stem>`` over the top root,
``Safety: <include name or stem>`` over each included one, all built with the parameters
under the top file's ``safety:``. Trees never wire it by hand, and naming it as a ``type:``
is refused.

Errors
------

Nothing is built until everything has been checked: all problems of all files come back
together in one ``InputError``, each with its file, line and node path
(``root/Escape/children[1]/FindExit``: the YAML location, then the node's name), and for an
unknown type or parameter the closest valid name. A file included twice is read and
checked once; an include cycle is refused and named.

``LoadedTree.sources`` maps every built node (by its ``id``) to where it came from: file,
line, a node path unique in the whole tree (included nodes are prefixed by the path of
their include), its type name and kind. Renders and run logs use it.
"""

from __future__ import annotations

import os
from collections.abc import Collection
from pathlib import Path
from typing import Any
from uuid import UUID

from py_trees.behaviour import Behaviour
from py_trees.decorators import Decorator
from pydantic import BaseModel, ValidationError

from pico_bt.core.confine import allowed_roots, confinement_message, is_confined
from pico_bt.core.problems import InputError, Problem, closest_name
from pico_bt.core.yaml_source import KeyPath, LineIndex, format_path, load_yaml
from pico_bt.trees.registry import NodeType, Registry
from pico_bt.trees.shapes import (
    FILE_MESSAGES,
    RESERVED_KEYS,
    SAFETY_PATH,
    SAFETY_PREFIX,
    FileSpec,
    IncludeNodeModel,
    IncludeSpec,
    LoadedTree,
    NodeSource,
    Spec,
    TreeFile,
    TreeFileModel,
    TypedNodeModel,
    TypedSpec,
    choices,
    kind_phrase,
    type_word,
)

# behaviour nodes from the root to the deepest leaf, safety layers and includes counted:
# 2.5x the deepest bundled tree (26); py_trees ticks, renders and the loader recurse per level.
MAX_TREE_DEPTH = 64
# behaviour nodes in the built tree (each inclusion of a file counts its nodes again): ~14x
# the largest bundled tree (the default one: 724 nodes since it holds the grid's files for
# its hand-over and runs the drive back before it; an include bomb still stops at once).
MAX_TREE_NODES = 10000
# files read for one tree (the top file and every distinct include).
MAX_TREE_FILES = 200


class _Loader:
    """One load: walks every file, collects every problem, then builds."""

    def __init__(self, registry: Registry, missions: Collection[str] | None = None) -> None:
        self.registry = registry
        self.missions = missions  # the installed missions' names; None: any name
        self.problems: list[Problem] = []
        self.files: dict[Path, FileSpec | None] = {}  # by resolved path, in reading order
        self.stack: list[tuple[Path, Path]] = []  # (resolved, shown) of the files being read
        self.shown: list[str] = []  # the files as named in problems, in reading order
        self.sources: dict[UUID, NodeSource] = {}
        self.nodes: dict[str, Behaviour] = {}
        self.safety_params: BaseModel | None = None
        self.roots: tuple[Path, ...] = ()  # where paths in the files may point (core.confine)
        self.depth = 0  # node nesting while reading, includes followed
        self.stats: dict[int, tuple[int, int]] = {}  # id(FileSpec) -> (depth, nodes) built

    # --- reading -------------------------------------------------------------------

    def read_file(self, shown: Path, *, top: bool = False) -> FileSpec | None:
        resolved = shown.resolve()
        if top:
            self.roots = allowed_roots(shown)
        if resolved in self.files:
            return self.files[resolved]
        if len(self.files) >= MAX_TREE_FILES:
            self.problems.append(
                Problem(str(shown), None, "", f"more than {MAX_TREE_FILES} files in one tree")
            )
            return None
        self.files[resolved] = None  # placeholder keeps the reading order
        self.shown.append(str(shown))
        self.stack.append((resolved, shown))
        try:
            spec = self._read_file(shown, top=top)
        finally:
            self.stack.pop()
        self.files[resolved] = spec
        if spec is not None:
            self._check_size(spec)
        return spec

    def _spec_stats(self, spec: Spec) -> tuple[int, int]:
        """(depth, nodes) of what ``spec`` builds; included files from ``self.stats``."""
        if isinstance(spec, IncludeSpec):
            depth, nodes = self.stats.get(id(spec.target), (0, 0))
            return depth, nodes
        below = [self._spec_stats(c) for c in spec.children]
        return 1 + max((d for d, _ in below), default=0), 1 + sum(n for _, n in below)

    def _check_size(self, spec: FileSpec) -> None:
        """Record the depth and size this file builds (a safety layer over its root) and
        refuse it when over the limits and none of its includes already was."""
        if spec.root is None:
            self.stats[id(spec)] = (0, 0)
            return
        depth, nodes = self._spec_stats(spec.root)
        depth, nodes = depth + 1, nodes + 1
        self.stats[id(spec)] = (depth, nodes)
        if any(p.message.startswith("the tree under this file") for p in self.problems):
            return  # an included file is over the limit: said there
        where = str(spec.info.path)
        if depth > MAX_TREE_DEPTH:
            self.problems.append(
                Problem(
                    where,
                    spec.root_line,
                    "root",
                    f"the tree under this file is {depth} nodes deep (includes followed), more "
                    f"than the limit of {MAX_TREE_DEPTH}",
                )
            )
        elif nodes > MAX_TREE_NODES:
            self.problems.append(
                Problem(
                    where,
                    spec.root_line,
                    "root",
                    f"the tree under this file has {nodes:,} nodes (each include counted), more "
                    f"than the limit of {MAX_TREE_NODES:,}",
                )
            )

    def _read_file(self, shown: Path, *, top: bool) -> FileSpec | None:
        try:
            data, index = load_yaml(shown)
        except InputError as exc:
            self.problems.extend(exc.problems)
            return None
        if not isinstance(data, dict):
            self.problems.append(
                index.problem(
                    (),
                    f"a tree file is a mapping with 'description:' and 'root:', not "
                    f"{type_word(data)}",
                    where="",
                )
            )
            return None
        header: TreeFileModel | None = None
        try:
            header = TreeFileModel.model_validate(data)
        except ValidationError as exc:
            for err in exc.errors():
                loc = tuple(err["loc"])
                if loc and loc[0] in ("safety", "root") and err["type"] != "missing":
                    continue  # checked below, with better messages
                msg = FILE_MESSAGES.get((str(loc[0]) if loc else "", err["type"]))
                if msg is None:
                    msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"]
                    hint = None
                    if err["type"] == "extra_forbidden":
                        hint = closest_name(str(loc[0]), TreeFileModel.model_fields)
                    self.problems.append(index.problem(loc, msg, suggestion=hint))
                else:
                    self.problems.append(index.problem(loc, msg))

        name = data.get("mission")  # checked even when other header keys are wrong
        if isinstance(name, str) and self.missions is not None and name not in self.missions:
            self.problems.append(
                index.problem(
                    ("mission",),
                    f"unknown mission '{name}'; installed: "
                    f"{', '.join(sorted(self.missions)) or 'none'}",
                    suggestion=closest_name(name, list(self.missions)),
                )
            )
        map_path = self._map_path(data.get("map"), shown, index)
        safety_raw = data.get("safety")
        if "safety" in data or top:  # the top file's defaults must be valid too
            self._check_safety(safety_raw if "safety" in data else {}, index, top=top)

        root = None
        root_line = index.line(("root",))
        if "root" in data:
            root = self.node(data["root"], ("root",), "root", "", shown, index)
        info = TreeFile(
            path=shown,
            description=header.description if header else str(data.get("description", "")),
            mission=header.mission if header else None,
            map_path=map_path,
            time_limit_s=header.time_limit_s if header else None,
            tick_hz=header.tick_hz if header else None,
            safety=dict(safety_raw) if isinstance(safety_raw, dict) else {},
            inputs=tuple(header.inputs or ()) if header else (),
            inputs_line=index.line(("inputs",)) if "inputs" in data else None,
        )
        return FileSpec(info=info, root=root, root_line=root_line)

    def _map_path(self, value: Any, shown: Path, index: LineIndex) -> Path | None:
        if not isinstance(value, str) or not value.strip():
            return None  # absent, or refused by the header model
        path = (shown.parent / value).resolve()
        if not is_confined(path, self.roots):
            self.problems.append(
                index.problem(("map",), confinement_message(value, path, self.roots))
            )
            return None
        if not path.is_file():
            self.problems.append(index.problem(("map",), f"map file not found: {value} ({path})"))
        return path

    def _check_safety(self, raw: Any, index: LineIndex, *, top: bool) -> None:
        safety = self.registry.safety_type
        if safety is None:
            if raw:
                self.problems.append(
                    index.problem(
                        ("safety",), "'safety:' is given but no safety decorator is registered"
                    )
                )
            return
        if not isinstance(raw, dict):
            self.problems.append(
                index.problem(
                    ("safety",), f"'safety:' must be a mapping of {safety.name} parameters"
                )
            )
            return
        params = self.params(safety, raw, ("safety",), "safety", index)
        if top:
            self.safety_params = params

    def params(
        self, node_type: NodeType, raw: dict[str, Any], kp: KeyPath, where: str, index: LineIndex
    ) -> BaseModel | None:
        """The node's parameters, validated by its type's Params model."""
        try:
            return node_type.params.model_validate(raw)
        except ValidationError as exc:
            valid = node_type.param_names
            for err in exc.errors():
                loc = tuple(err["loc"])
                pname = format_path(loc) if loc else ""
                hint = None
                if err["type"] == "extra_forbidden":
                    known = f"its parameters: {', '.join(valid)}" if valid else "it has none"
                    msg = f"unknown parameter '{pname}' for {node_type.name} ({known})"
                    hint = closest_name(str(loc[0]), valid)
                elif err["type"] == "missing":
                    msg = f"{node_type.name} needs parameter '{pname}'"
                else:
                    msg = (
                        f"bad parameter '{pname}' for {node_type.name}: {err['msg']} "
                        f"(got {err['input']!r})"
                    )
                    fld = node_type.params.model_fields.get(str(loc[0])) if loc else None
                    if fld is not None and isinstance(err["input"], str):
                        hint = closest_name(err["input"], choices(fld.annotation))
                self.problems.append(index.problem((*kp, *loc), msg, where=where, suggestion=hint))
            return None

    def node(
        self, raw: Any, kp: KeyPath, key: str, parent: str, shown: Path, index: LineIndex
    ) -> Spec | None:
        """Check one node and everything under it; its spec, or None when it is wrong."""
        loc = f"{parent}/{key}" if parent else key
        if self.depth >= MAX_TREE_DEPTH:
            self.problems.append(
                index.problem(
                    kp,
                    f"nodes nested more than {MAX_TREE_DEPTH} deep (includes followed), the limit",
                    where=loc,
                )
            )
            return None
        self.depth += 1
        try:
            return self._node(raw, kp, key, loc, shown, index)
        finally:
            self.depth -= 1

    def _node(
        self, raw: Any, kp: KeyPath, key: str, loc: str, shown: Path, index: LineIndex
    ) -> Spec | None:
        if not isinstance(raw, dict):
            self.problems.append(
                index.problem(
                    kp,
                    f"a node is a mapping with 'type:' or 'include:', not {type_word(raw)}",
                    where=loc,
                )
            )
            return None
        if "include" in raw:
            return self._include(raw, kp, key, loc, shown, index)
        if "type" not in raw:
            self.problems.append(
                index.problem(
                    kp, "a node needs 'type:' (a registered type) or 'include:' (a file)", where=loc
                )
            )
            self._walk_under(raw, kp, f"{loc}/?", shown, index)
            return None

        reserved = {k: v for k, v in raw.items() if k in RESERVED_KEYS}
        params_raw = {str(k): v for k, v in raw.items() if k not in RESERVED_KEYS}
        type_name = raw["type"]
        name = raw.get("name") if isinstance(raw.get("name"), str) else None
        path = f"{loc}/{name or type_name}"
        ok = True
        try:
            TypedNodeModel.model_validate(reserved)
        except ValidationError as exc:
            ok = False
            for err in exc.errors():
                what = format_path(tuple(err["loc"]))
                self.problems.append(
                    index.problem((*kp, *err["loc"]), f"'{what}': {err['msg']}", where=path)
                )
        if not isinstance(type_name, str):
            self._walk_under(raw, kp, path, shown, index)
            return None

        node_type = self.registry.lookup(type_name)
        if node_type is None:
            self.problems.append(
                index.problem(
                    (*kp, "type"),
                    f"unknown node type '{type_name}'",
                    where=path,
                    suggestion=self.registry.suggest(type_name),
                )
            )
            self._walk_under(raw, kp, path, shown, index)
            return None
        if type_name == self.registry.safety_decorator:
            ok = False
            self.problems.append(
                index.problem(
                    (*kp, "type"),
                    f"{type_name} is the safety decorator: the loader puts it over every file's "
                    "root, trees do not use it",
                    where=path,
                )
            )

        params = self.params(node_type, params_raw, kp, path, index)
        children = self._structure(node_type, raw, kp, path, shown, index)
        if not ok or params is None or children is None:
            return None
        return TypedSpec(
            type=node_type,
            name=name or type_name,
            params=params,
            children=children,
            key=key,
            file=shown,
            line=index.line(kp),
        )

    def _structure(
        self,
        node_type: NodeType,
        raw: dict[str, Any],
        kp: KeyPath,
        path: str,
        shown: Path,
        index: LineIndex,
    ) -> list[Spec] | None:
        """The children, checked against the kind: a list, exactly one, or none."""
        kind, tname = node_type.kind, node_type.name
        ok = True

        def refuse(at: KeyPath, message: str) -> None:
            nonlocal ok
            ok = False
            self.problems.append(index.problem(at, message, where=path))

        specs: list[Spec | None] = []
        if kind == "composite":
            if "child" in raw:
                refuse(
                    (*kp, "child"), f"{tname} is a composite: it takes 'children:', not 'child:'"
                )
                specs.append(self.node(raw["child"], (*kp, "child"), "child", path, shown, index))
            children = raw.get("children")
            if children is None and "child" not in raw:
                refuse(kp, f"composite {tname} needs 'children:', a list of nodes")
            elif isinstance(children, list):
                if not children:
                    refuse((*kp, "children"), f"composite {tname} needs at least one child")
                for i, c in enumerate(children):
                    specs.append(
                        self.node(c, (*kp, "children", i), f"children[{i}]", path, shown, index)
                    )
            else:
                ok = False  # reported by the node shape model
        elif kind == "decorator":
            if "children" in raw:
                refuse(
                    (*kp, "children"),
                    f"{tname} is a decorator: it takes one 'child:', not 'children:'",
                )
                self._walk_children(raw["children"], kp, path, shown, index)
            if raw.get("child") is None:
                if "children" not in raw:
                    refuse(kp, f"decorator {tname} needs 'child:', one node")
            else:
                specs.append(self.node(raw["child"], (*kp, "child"), "child", path, shown, index))
        else:
            for key in ("children", "child"):
                if key in raw:
                    refuse((*kp, key), f"{tname} is {kind_phrase(kind)}: a leaf takes no '{key}:'")
            self._walk_under(raw, kp, path, shown, index)
        if not ok or any(s is None for s in specs):
            return None
        return [s for s in specs if s is not None]

    def _walk_under(
        self, raw: dict[str, Any], kp: KeyPath, path: str, shown: Path, index: LineIndex
    ) -> None:
        """Check what hangs under a node that cannot be built, for its own problems."""
        if "children" in raw:
            self._walk_children(raw["children"], kp, path, shown, index)
        if raw.get("child") is not None:
            self.node(raw["child"], (*kp, "child"), "child", path, shown, index)

    def _walk_children(
        self, children: Any, kp: KeyPath, path: str, shown: Path, index: LineIndex
    ) -> None:
        if isinstance(children, list):
            for i, c in enumerate(children):
                self.node(c, (*kp, "children", i), f"children[{i}]", path, shown, index)

    def _include(
        self,
        raw: dict[str, Any],
        kp: KeyPath,
        key: str,
        loc: str,
        shown: Path,
        index: LineIndex,
    ) -> Spec | None:
        try:
            model = IncludeNodeModel.model_validate(raw)
        except ValidationError as exc:
            for err in exc.errors():
                what = format_path(tuple(err["loc"]))
                msg = (
                    f"unknown key '{what}' on an include node (it takes only 'include:' and "
                    "'name:')"
                    if err["type"] == "extra_forbidden"
                    else f"'{what}': {err['msg']}"
                )
                self.problems.append(index.problem((*kp, *err["loc"]), msg, where=loc))
            return None
        target = Path(os.path.normpath(shown.parent / model.include))
        path = f"{loc}/{model.name or target.stem}"
        resolved = target.resolve()
        cycle_at = next((i for i, (r, _) in enumerate(self.stack) if r == resolved), None)
        if cycle_at is not None:
            base = self.stack[0][1].parent
            chain = [s for _, s in self.stack[cycle_at:]] + [target]
            names = " -> ".join(os.path.relpath(p, base) for p in chain)
            self.problems.append(
                index.problem((*kp, "include"), f"circular include: {names}", where=path)
            )
            return None
        if not is_confined(target, self.roots):
            self.problems.append(
                index.problem(
                    (*kp, "include"),
                    confinement_message(model.include, target, self.roots),
                    where=path,
                )
            )
            return None
        if not target.is_file():
            self.problems.append(
                index.problem(
                    (*kp, "include"),
                    f"included file not found: {model.include} (looked for {target})",
                    where=path,
                )
            )
            return None
        spec = self.read_file(target)
        if spec is None:
            return None
        return IncludeSpec(
            target=spec, name=model.name, key=key, file=shown, line=index.line((*kp, "include"))
        )

    # --- building ------------------------------------------------------------------

    def build_file(
        self, spec: FileSpec, at: str, subtree: str, rename: str | None
    ) -> Behaviour | None:
        """Build one file's tree (under node path ``at``) and put the safety decorator over it."""
        assert spec.root is not None  # a file without root is a problem, and nothing is built
        root = self.build(spec.root, at, rename)
        safety = self.registry.safety_type
        if root is None or safety is None:
            return root
        path = f"{at}/{SAFETY_PATH}" if at else SAFETY_PATH
        source = NodeSource(
            spec.info.path, spec.root_line, path, safety.name, "decorator", is_safety=True
        )
        if getattr(root, "ABOVE_SAFETY", False) and isinstance(root, Decorator):
            # A referee (the mission guard) must keep counting while the safety layer
            # overrules the mission, so the layer goes under it, over its child.
            inner = self._make(
                safety, f"{SAFETY_PREFIX}{subtree}", self.safety_params, [root.decorated], source
            )
            if inner is not None:
                root.decorated = inner
                root.children = [inner]
                inner.parent = root
            return root
        return self._make(safety, f"{SAFETY_PREFIX}{subtree}", self.safety_params, [root], source)

    def build(self, spec: Spec, parent: str, rename: str | None = None) -> Behaviour | None:
        if isinstance(spec, IncludeSpec):
            name = spec.name or spec.target.info.path.stem
            return self.build_file(spec.target, f"{parent}/{spec.key}/{name}", name, spec.name)
        name = rename or spec.name
        path = f"{parent}/{spec.key}/{name}" if parent else f"{spec.key}/{name}"
        children = [self.build(c, path) for c in spec.children]
        if any(c is None for c in children):
            return None
        source = NodeSource(spec.file, spec.line, path, spec.type.name, spec.type.kind)
        return self._make(
            spec.type, name, spec.params, [c for c in children if c is not None], source
        )

    def _make(
        self,
        node_type: NodeType,
        name: str,
        params: BaseModel | None,
        children: list[Behaviour],
        source: NodeSource,
    ) -> Behaviour | None:
        try:
            node = node_type.build(name, params, children)
        except ValueError as exc:  # a constructor refusing its parameters
            self.problems.append(
                Problem(
                    str(source.file),
                    source.line,
                    source.path,
                    f"cannot build {node_type.name}: {exc}",
                )
            )
            return None
        self.sources[node.id] = source
        self.nodes[source.path] = node
        return node


def _preorder(node: Behaviour) -> list[Behaviour]:
    out = [node]
    for child in node.children:
        out.extend(_preorder(child))
    return out


def _in_order(problems: list[Problem], files: list[str]) -> list[Problem]:
    """Each problem once, grouped by file (in reading order), by line within a file."""
    unique = list(dict.fromkeys(problems))
    order = list(dict.fromkeys([*files, *(p.file for p in unique)]))
    return sorted(unique, key=lambda p: (order.index(p.file), p.line or 0))


def load_tree(
    path: str | Path, registry: Registry, *, missions: Collection[str] | None = None
) -> LoadedTree:
    """Read, check and build a tree file and everything it includes.

    ``missions``: the installed missions' names; when given, a file naming another is refused.
    Raises ``InputError`` with every problem of every file when anything is wrong.
    """
    top = Path(path)
    loader = _Loader(registry, missions)
    spec = loader.read_file(top, top=True)
    if spec is None or loader.problems:
        raise InputError(_in_order(loader.problems, loader.shown))
    root = loader.build_file(spec, "", top.stem, None)
    if root is None or loader.problems:
        raise InputError(_in_order(loader.problems, loader.shown))
    info = spec.info
    order = [n.id for n in _preorder(root)]
    return LoadedTree(
        root=root,
        path=top,
        description=info.description,
        mission=info.mission,
        map_path=info.map_path,
        time_limit_s=info.time_limit_s,
        tick_hz=info.tick_hz,
        safety=loader.safety_params,
        files=tuple(f.info for f in loader.files.values() if f is not None),
        sources={i: loader.sources[i] for i in order},
        nodes={loader.sources[i].path: loader.nodes[loader.sources[i].path] for i in order},
        inputs=info.inputs,
        inputs_line=info.inputs_line,
    )


def validate_tree(
    path: str | Path, registry: Registry, *, missions: Collection[str] | None = None
) -> list[Problem]:
    """Every problem of a tree file and its includes (empty when it loads)."""
    try:
        load_tree(path, registry, missions=missions)
    except InputError as exc:
        return exc.problems
    return []
