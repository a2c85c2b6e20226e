"""Pictures of trees: Graphviz SVG, one glance telling the node kinds apart.

Shapes follow the BehaviorTree.CPP / Groot conventions: composites are boxes marked with
their symbol (Sequence ``→``, Selector ``?``, Parallel ``⇉``), decorators hexagons,
conditions ellipses, actions rounded boxes. The safety decorators the tree loader puts over
every file's root are blue double octagons badged ``SAFETY``. Every node shows its name
and its type, and a legend explains the shapes and colours.

For a picture of one tick of a run, ``statuses`` (node, node id, its string, or the node
path of ``LoadedTree.sources`` -> ``py_trees.common.Status`` or its name) fills the nodes
(SUCCESS green, FAILURE red, RUNNING amber, INVALID grey; white: not given) and ``ticked``
(the same kinds of reference) draws the ticked nodes and the edges between them bold.

The kind of a node comes from the loader's source map when given (pass the ``LoadedTree``
itself, or ``sources=``), else from the class attribute ``KIND`` of pico-bt behaviours, else
from py_trees' classes (``Composite``, ``Decorator``; any other behaviour is an action).
"""

from __future__ import annotations

import html
from collections.abc import Collection, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from uuid import UUID

import graphviz
import py_trees
from py_trees.behaviour import Behaviour
from py_trees.common import Status

from pico_bt.trees.registry import NODE_KINDS
from pico_bt.trees.shapes import SAFETY_PREFIX, LoadedTree, NodeSource

NodeRef = Behaviour | UUID | str  # what ``statuses`` keys and ``ticked`` items may be

STATUS_COLOURS: dict[Status, str] = {
    Status.SUCCESS: "#8fd694",
    Status.FAILURE: "#f28b82",
    Status.RUNNING: "#ffcc5c",
    Status.INVALID: "#d0d0d0",
}
NO_STATUS_FILL = "#ffffff"
SAFETY_COLOUR = "#1f5fbf"  # border and mark of the safety decorators
SAFETY_FILL = "#dde9fb"  # their fill when no status is drawn
SAFETY_BADGE = "SAFETY"  # text, not a shield emoji: the usual Graphviz fonts have no glyph for it
COMPOSITE_SYMBOLS = {"Sequence": "→", "Selector": "?", "Parallel": "⇉"}
DIM_EDGE = "#9a9a9a"  # edges off the ticked path, when a ticked path is drawn
TICKED_PENWIDTH = "3"
FORMATS = ("svg", "png", "pdf")


@dataclass(frozen=True)
class _Look:
    kind: str
    type_name: str
    is_safety: bool


def _look(node: Behaviour, source: NodeSource | None) -> _Look:
    if source is not None:
        return _Look(source.kind, source.type_name, source.is_safety)
    kind = getattr(type(node), "KIND", None)
    if kind not in NODE_KINDS:
        if isinstance(node, py_trees.composites.Composite):
            kind = "composite"
        elif isinstance(node, py_trees.decorators.Decorator):
            kind = "decorator"
        else:
            kind = "action"
    is_safety = kind == "decorator" and node.name.startswith(SAFETY_PREFIX)
    return _Look(str(kind), type(node).__name__, is_safety)


def _symbol(look: _Look, node: Behaviour) -> str:
    if look.kind != "composite":
        return ""
    if look.type_name in COMPOSITE_SYMBOLS:
        return COMPOSITE_SYMBOLS[look.type_name]
    for cls, name in (
        (py_trees.composites.Sequence, "Sequence"),
        (py_trees.composites.Selector, "Selector"),
        (py_trees.composites.Parallel, "Parallel"),
    ):
        if isinstance(node, cls):
            return COMPOSITE_SYMBOLS[name]
    return ""


def _label(name: str, type_name: str, symbol: str, *, safety: bool = False) -> str:
    mark = f'<FONT POINT-SIZE="16">{html.escape(symbol)}</FONT> ' if symbol else ""
    badge = (
        f'<FONT POINT-SIZE="8" COLOR="{SAFETY_COLOUR}"><B>{SAFETY_BADGE}</B></FONT><BR/>'
        if safety
        else ""
    )
    return (
        f"<{badge}{mark}<B>{html.escape(name)}</B><BR/>"
        f'<FONT POINT-SIZE="9" COLOR="#555555">{html.escape(type_name)}</FONT>>'
    )


def _shape(look: _Look) -> dict[str, str]:
    if look.is_safety:
        return {
            "shape": "octagon",
            "peripheries": "2",
            "color": SAFETY_COLOUR,
            "penwidth": "2",
            "style": "filled",
        }
    if look.kind == "composite":
        return {"shape": "box", "style": "filled"}
    if look.kind == "decorator":
        return {"shape": "hexagon", "style": "filled"}
    if look.kind == "condition":
        return {"shape": "ellipse", "style": "filled"}
    return {"shape": "box", "style": "rounded,filled"}


def _walk(root: Behaviour) -> Iterator[tuple[Behaviour | None, Behaviour]]:
    """(parent, node) pairs, depth first, children in order."""
    stack: list[tuple[Behaviour | None, Behaviour]] = [(None, root)]
    while stack:
        parent, node = stack.pop()
        yield parent, node
        stack.extend((node, c) for c in reversed(node.children))


class _Refs:
    """Turns the references callers give (node, id, id string, node path) into node ids."""

    def __init__(self, root: Behaviour, sources: Mapping[UUID, NodeSource]) -> None:
        self.ids = {n.id for _, n in _walk(root)}
        self.paths = {s.path: i for i, s in sources.items()}

    def __call__(self, ref: NodeRef) -> UUID:
        if isinstance(ref, Behaviour):
            uid: UUID | None = ref.id
        elif isinstance(ref, UUID):
            uid = ref
        else:
            uid = self.paths.get(ref)
            if uid is None:
                try:
                    uid = UUID(ref)
                except ValueError:
                    uid = None
        if uid is None or uid not in self.ids:
            raise ValueError(f"not a node of this tree: {ref!r}")
        return uid


def _status(value: Status | str) -> Status:
    return value if isinstance(value, Status) else Status(str(value).upper())


def tree_to_dot(
    root: Behaviour | LoadedTree,
    *,
    statuses: Mapping[Any, Status | str] | None = None,
    ticked: Collection[Any] | None = None,
    title: str | None = None,
    sources: Mapping[UUID, NodeSource] | None = None,
) -> graphviz.Digraph:
    """The tree as a ``graphviz.Digraph`` (see the module docstring for the arguments)."""
    if isinstance(root, LoadedTree):
        sources = root.sources if sources is None else sources
        root = root.root
    sources = sources or {}
    refs = _Refs(root, sources)
    status_of = {refs(k): _status(v) for k, v in (statuses or {}).items()}
    ticked_ids = {refs(r) for r in ticked} if ticked is not None else None

    graph = graphviz.Digraph("tree")
    graph.attr(rankdir="TB", ordering="out", nodesep="0.25", ranksep="0.45")
    graph.attr("node", fontname="Helvetica", fontsize="11", margin="0.12,0.05")
    graph.attr("edge", arrowhead="none")
    if title:
        graph.attr(label=title, labelloc="t", fontname="Helvetica", fontsize="16")

    dot_id: dict[UUID, str] = {}
    for parent, node in _walk(root):
        look = _look(node, sources.get(node.id))
        attrs = _shape(look)
        if node.id in status_of:
            attrs["fillcolor"] = STATUS_COLOURS[status_of[node.id]]
        else:
            attrs["fillcolor"] = SAFETY_FILL if look.is_safety else NO_STATUS_FILL
        if ticked_ids is not None and node.id in ticked_ids:
            attrs["penwidth"] = TICKED_PENWIDTH
        ident = dot_id[node.id] = f"n{len(dot_id)}"
        source = sources.get(node.id)
        tooltip = f"{look.kind} {look.type_name}" + (f" — {source.path}" if source else "")
        label = _label(node.name, look.type_name, _symbol(look, node), safety=look.is_safety)
        graph.node(ident, label=label, tooltip=tooltip, **attrs)
        if parent is not None:
            edge: dict[str, str] = {}
            if ticked_ids is not None:
                if node.id in ticked_ids and parent.id in ticked_ids:
                    edge = {"penwidth": TICKED_PENWIDTH}
                else:
                    edge = {"color": DIM_EDGE}
            graph.edge(dot_id[parent.id], ident, **edge)

    _legend(graph, with_status=bool(status_of), with_ticked=ticked_ids is not None)
    return graph


def _legend(graph: graphviz.Digraph, *, with_status: bool, with_ticked: bool) -> None:
    """A boxed key of the shapes (and colours, and the ticked mark, when drawn), in rows."""
    shapes: list[tuple[str, _Look]] = [
        ("→ Sequence", _Look("composite", "Sequence", False)),
        ("? Selector", _Look("composite", "Selector", False)),
        ("⇉ Parallel", _Look("composite", "Parallel", False)),
        ("decorator", _Look("decorator", "", False)),
        ("safety decorator", _Look("decorator", "", True)),
        ("condition", _Look("condition", "", False)),
        ("action", _Look("action", "", False)),
    ]
    rows: list[list[tuple[str, dict[str, str]]]] = [[], []]
    for i, (text, look) in enumerate(shapes):
        attrs = _shape(look)
        attrs["fillcolor"] = SAFETY_FILL if look.is_safety else NO_STATUS_FILL
        rows[0 if i < 4 else 1].append((text, attrs))
    if with_ticked:
        rows[1].append(
            ("ticked", {"shape": "box", "style": "rounded", "penwidth": TICKED_PENWIDTH})
        )
    if with_status:
        rows.append(
            [
                (status.name, {"shape": "box", "style": "filled", "fillcolor": colour})
                for status, colour in STATUS_COLOURS.items()
            ]
        )
    with graph.subgraph(name="cluster_legend") as legend:
        legend.attr(label="Legend", fontname="Helvetica", fontsize="11", color="#bbbbbb")
        legend.attr("node", fontsize="9", width="0", height="0")
        firsts: list[str] = []
        for r, row in enumerate(rows):
            with legend.subgraph(name=f"legend_row{r}") as line:
                line.attr(rank="same")
                names = [f"legend{r}_{i}" for i in range(len(row))]
                for ident, (text, attrs) in zip(names, row, strict=True):
                    line.node(ident, label=text, **attrs)
                for a, b in zip(names, names[1:], strict=False):
                    line.edge(a, b, style="invis")
            firsts.append(names[0])
        for a, b in zip(firsts, firsts[1:], strict=False):
            legend.edge(a, b, style="invis")


def tree_to_dot_source(
    root: Behaviour | LoadedTree,
    *,
    statuses: Mapping[Any, Status | str] | None = None,
    ticked: Collection[Any] | None = None,
    title: str | None = None,
    sources: Mapping[UUID, NodeSource] | None = None,
) -> str:
    """The dot text of the picture ``render_tree`` draws."""
    graph = tree_to_dot(root, statuses=statuses, ticked=ticked, title=title, sources=sources)
    return str(graph.source)


def render_tree(
    root: Behaviour | LoadedTree,
    out_path: str | Path,
    *,
    statuses: Mapping[Any, Status | str] | None = None,
    ticked: Collection[Any] | None = None,
    title: str | None = None,
    sources: Mapping[UUID, NodeSource] | None = None,
) -> Path:
    """Draw the tree to ``out_path`` (SVG; ``.png`` and ``.pdf`` by suffix) and return it."""
    out = Path(out_path)
    fmt = out.suffix.lstrip(".").lower()
    fmt = fmt if fmt in FORMATS else "svg"
    graph = tree_to_dot(root, statuses=statuses, ticked=ticked, title=title, sources=sources)
    data = graph.pipe(format=fmt, quiet=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(data)
    return out
