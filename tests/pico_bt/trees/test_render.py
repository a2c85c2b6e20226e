"""Tree pictures: kinds told apart, the safety layer marked, a tick's statuses coloured."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import py_trees
import pytest
from py_trees.common import Status

from pico_bt.trees.loader import load_tree
from pico_bt.trees.render import STATUS_COLOURS, render_tree, tree_to_dot_source
from pico_bt.trees.shapes import LoadedTree
from tests.pico_bt.trees.test_loader import DriveForward, IsExitVisible, WallGuard, make_registry

TREES = Path(__file__).parent / "data" / "trees"
SVG = "{http://www.w3.org/2000/svg}"


@pytest.fixture
def tree() -> LoadedTree:
    return load_tree(TREES / "escape.yaml", make_registry())


def node_line(src: str, name: str) -> str:
    """The one dot statement drawing the node called ``name``."""
    lines = [ln for ln in src.splitlines() if f"<B>{name}</B>" in ln]
    assert len(lines) == 1, lines
    return lines[0]


def dot_id(src: str, name: str) -> str:
    return node_line(src, name).split()[0]


def test_each_kind_has_its_shape_and_shows_name_and_type(tree: LoadedTree) -> None:
    src = tree_to_dot_source(tree)
    escape = node_line(src, "Escape")
    assert "→</FONT>" in escape and "Sequence</FONT>" in escape
    assert "shape=box style=filled" in escape
    assert "?</FONT>" in node_line(src, "FindOrSearch")
    assert "⇉</FONT>" in node_line(src, "Search")
    assert "shape=hexagon" in node_line(src, "Retry")
    condition = node_line(src, "IsExitVisible")
    assert "shape=ellipse" in condition and "IsExitVisible</FONT>" in condition
    action = node_line(src, "DriveForward")
    assert 'shape=box style="rounded,filled"' in action
    for name in ("Safety: escape", "Safety: FindExit", "Safety: find_exit"):
        safety = node_line(src, name)
        assert "<B>SAFETY</B>" in safety and "WallGuard</FONT>" in safety
        assert "shape=octagon" in safety and "peripheries=2" in safety
        assert 'color="#1f5fbf"' in safety and 'fillcolor="#dde9fb"' in safety
    # no statuses: nothing coloured as a status, and no status rows in the legend
    assert not any(colour in src for colour in STATUS_COLOURS.values())
    assert "subgraph cluster_legend" in src and "label=Legend" in src
    assert "label=decorator" in src and '"safety decorator"' in src


def test_edges_follow_the_tree_in_order(tree: LoadedTree) -> None:
    src = tree_to_dot_source(tree)
    edges = re.findall(r"^\t(n\d+) -> (n\d+)$", src, flags=re.M)
    nodes = list(tree.root.iterate())
    assert len(edges) == len(nodes) - 1
    escape = dot_id(src, "Escape")
    children = [b for a, b in edges if a == escape]
    assert children == [
        dot_id(src, "FindOrSearch"),
        dot_id(src, "Retry"),
        dot_id(src, "Safety: find_exit"),
    ]
    assert "ordering=out" in src


def test_statuses_colour_nodes_and_the_ticked_path_is_bold(tree: LoadedTree) -> None:
    retry = tree.node_at("root/Escape/children[1]/Retry")
    drive = tree.node_at("root/Escape/children[1]/Retry/child/DriveForward")
    assert retry is not None and drive is not None
    statuses: dict[object, Status | str] = {
        tree.root: Status.RUNNING,
        "root/Escape": "running",  # a node path of the source map, a status name
        str(retry.id): Status.RUNNING,
        drive: Status.FAILURE,
        "root/Escape/children[0]/FindOrSearch": Status.SUCCESS,
        "root/Escape/children[2]/find_exit/safety": Status.INVALID,
    }
    ticked = [tree.root, "root/Escape", retry.id, drive]
    src = tree_to_dot_source(tree, statuses=statuses, ticked=ticked, title="tick 12")
    assert f'fillcolor="{STATUS_COLOURS[Status.RUNNING]}"' in node_line(src, "Safety: escape")
    assert f'fillcolor="{STATUS_COLOURS[Status.RUNNING]}"' in node_line(src, "Escape")
    assert f'fillcolor="{STATUS_COLOURS[Status.RUNNING]}"' in node_line(src, "Retry")
    assert f'fillcolor="{STATUS_COLOURS[Status.FAILURE]}"' in node_line(src, "DriveForward")
    assert f'fillcolor="{STATUS_COLOURS[Status.SUCCESS]}"' in node_line(src, "FindOrSearch")
    assert f'fillcolor="{STATUS_COLOURS[Status.INVALID]}"' in node_line(src, "Safety: find_exit")
    assert 'fillcolor="#ffffff"' in node_line(src, "IsExitVisible")  # no status given
    ids = [dot_id(src, n) for n in ("Safety: escape", "Escape", "Retry", "DriveForward")]
    bold = re.findall(r"^\t(n\d+) -> (n\d+) \[penwidth=3\]$", src, flags=re.M)
    assert bold == list(zip(ids, ids[1:], strict=False))
    dim = re.findall(r'^\t(n\d+) -> (n\d+) \[color="#9a9a9a"\]$', src, flags=re.M)
    assert len(dim) == len(list(tree.root.iterate())) - 1 - len(bold)
    assert "penwidth=3" in node_line(src, "Retry")
    assert "penwidth=3" not in node_line(src, "FindOrSearch")
    assert "label=SUCCESS" in src and "label=ticked" in src  # the legend grows
    assert 'label="tick 12"' in src


def test_references_to_other_nodes_are_refused(tree: LoadedTree) -> None:
    stranger = py_trees.behaviours.Success(name="stranger")
    with pytest.raises(ValueError, match="not a node of this tree"):
        tree_to_dot_source(tree, statuses={stranger: Status.SUCCESS})
    with pytest.raises(ValueError, match="not a node of this tree: 'root/Nowhere'"):
        tree_to_dot_source(tree, ticked=["root/Nowhere"])


def test_render_writes_an_svg_with_names_marks_and_colours(
    tree: LoadedTree, tmp_path: Path
) -> None:
    out = render_tree(
        tree,
        tmp_path / "pics" / "escape.svg",
        statuses={"root/Escape": Status.SUCCESS, "safety": Status.FAILURE},
        title="escape",
    )
    assert out == tmp_path / "pics" / "escape.svg"
    svg = ET.parse(out).getroot()
    assert svg.tag == f"{SVG}svg"
    texts = {t.text for t in svg.iter(f"{SVG}text")}
    for name in ("Safety: escape", "Escape", "FindOrSearch", "Creep", "NotYet", "Sequence"):
        assert name in texts
    assert "SAFETY" in texts and "escape" in texts and "Legend" in texts
    fills = {p.get("fill") for p in svg.iter() if p.get("fill")}
    assert {STATUS_COLOURS[Status.SUCCESS], STATUS_COLOURS[Status.FAILURE]} <= fills
    strokes = {p.get("stroke") for p in svg.iter() if p.get("stroke")}
    assert "#1f5fbf" in strokes  # the safety border


def test_kinds_without_a_source_map() -> None:
    root = py_trees.composites.Selector(
        name="Top",
        memory=False,
        children=[
            WallGuard(name="Safety: bare", child=IsExitVisible(name="Look")),
            py_trees.decorators.Inverter(name="Not", child=py_trees.behaviours.Success(name="S")),
            py_trees.composites.Parallel(
                name="Both",
                policy=py_trees.common.ParallelPolicy.SuccessOnAll(),
                children=[DriveForward(name="Go")],
            ),
        ],
    )
    src = tree_to_dot_source(root)
    assert "?</FONT>" in node_line(src, "Top") and "Selector</FONT>" in node_line(src, "Top")
    assert "shape=octagon" in node_line(src, "Safety: bare")  # by the loader's naming
    assert "shape=ellipse" in node_line(src, "Look")  # KIND
    assert "shape=hexagon" in node_line(src, "Not")
    assert "shape=ellipse" not in node_line(src, "S")  # a py_trees leaf is drawn as an action
    assert 'style="rounded,filled"' in node_line(src, "S")
    assert "⇉</FONT>" in node_line(src, "Both")
    assert 'style="rounded,filled"' in node_line(src, "Go")
