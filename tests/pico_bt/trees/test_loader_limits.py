"""Tree files a user (or an attacker) could hand the loader: too deep, too big through their
includes, or naming files outside the folders the user named; each refusal names the file,
the line and the limit, fast, and builds nothing."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from pico_bt.behaviours import default_registry
from pico_bt.core.problems import InputError, Problem
from pico_bt.trees.loader import MAX_TREE_DEPTH, MAX_TREE_NODES, load_tree
from pico_bt.trees.registry import Registry
from tests.paths import PROJECT

FAST_S = 2.0


@pytest.fixture(scope="module")
def registry() -> Registry:
    return default_registry()


def refusal(path: Path, registry: Registry) -> list[Problem]:
    t0 = time.perf_counter()
    with pytest.raises(InputError) as info:
        load_tree(path, registry)
    assert time.perf_counter() - t0 < FAST_S
    return info.value.problems


def nested_decorators(n: int) -> str:
    text = "description: Deep.\nroot:\n"
    for i in range(n):
        text += "  " * (i + 1) + "type: Inverter\n" + "  " * (i + 1) + "child:\n"
    return text + "  " * (n + 1) + "type: Stop\n"


def test_hundreds_of_nested_decorators_are_refused_not_a_recursion_error(
    tmp_path: Path, registry: Registry
) -> None:
    path = tmp_path / "deep.yaml"
    path.write_text(nested_decorators(600))
    problems = refusal(path, registry)
    assert problems[0].file == str(path) and problems[0].line is not None
    assert "levels deep" in problems[0].message  # the YAML nesting limit comes first


def test_a_tree_nested_deeper_than_the_limit_through_includes(
    tmp_path: Path, registry: Registry
) -> None:
    # each file is shallow, the chain of includes is not
    depth = 40
    for i in range(depth):
        nxt = (
            f"  child: {{include: f{i + 1}.yaml}}\n" if i + 1 < depth else "  child: {type: Stop}\n"
        )
        (tmp_path / f"f{i}.yaml").write_text(
            f"description: Level {i}.\nroot:\n  type: Inverter\n{nxt}"
        )
    problems = refusal(tmp_path / "f0.yaml", registry)
    assert any(f"{MAX_TREE_DEPTH}" in p.message and "deep" in p.message for p in problems)
    assert all(p.line is not None for p in problems)


def test_an_include_bomb_is_refused_by_its_node_count(tmp_path: Path, registry: Registry) -> None:
    # four files, each including the next 30 times: 27000 leaves from 110 lines
    (tmp_path / "d.yaml").write_text("description: Leaf.\nroot: {type: Stop}\n")
    for name, inner in (("c", "d"), ("b", "c"), ("a", "b")):
        kids = "".join(f"    - {{include: {inner}.yaml}}\n" for _ in range(30))
        (tmp_path / f"{name}.yaml").write_text(
            f"description: Many.\nroot:\n  type: Sequence\n  children:\n{kids}"
        )
    problems = refusal(tmp_path / "a.yaml", registry)
    assert [p.file for p in problems] == [str(tmp_path / "a.yaml")]
    assert f"{MAX_TREE_NODES:,}" in problems[0].message and problems[0].line == 2


def test_an_include_outside_the_named_folders_is_refused(
    tmp_path: Path, registry: Registry
) -> None:
    outside = tmp_path / "secret.yaml"
    outside.write_text("description: Not yours.\nroot: {type: Stop}\n")
    tree = tmp_path / "project" / "t.yaml"
    tree.parent.mkdir()
    tree.write_text(
        "description: Escape the folder.\nroot:\n  type: Sequence\n  children:\n"
        "    - include: ../secret.yaml\n    - include: /etc/passwd\n"
    )
    problems = refusal(tree, registry)
    assert [(p.line, p.where.split("/")[-1]) for p in problems] == [(5, "secret"), (6, "passwd")]
    assert all("outside the folders this file may name" in p.message for p in problems)


def test_a_map_outside_the_named_folders_is_refused(tmp_path: Path, registry: Registry) -> None:
    tree = tmp_path / "t.yaml"
    tree.write_text("description: Far map.\nmap: ../../../etc/hosts\nroot: {type: Stop}\n")
    problems = refusal(tree, registry)
    assert problems[0].line == 2 and problems[0].where == "map"
    assert "outside the folders" in problems[0].message


def test_a_project_tree_may_name_its_projects_maps(tmp_path: Path, registry: Registry) -> None:
    (tmp_path / "trees").mkdir()
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "m.yaml").write_text("name: m\n")
    tree = tmp_path / "trees" / "t.yaml"
    tree.write_text("description: Project map.\nmap: ../maps/m.yaml\nroot: {type: Stop}\n")
    loaded = load_tree(tree, registry)
    assert loaded.map_path == (tmp_path / "maps" / "m.yaml").resolve()


def test_the_bundled_trees_are_well_within_the_limits(registry: Registry) -> None:
    loaded = load_tree(PROJECT / "trees" / "hospital.yaml", registry)

    def depth(node: object) -> int:
        return 1 + max((depth(c) for c in node.children), default=0)  # type: ignore[attr-defined]

    assert depth(loaded.root) * 2 <= MAX_TREE_DEPTH
    # 8x: the default tree holds the door stack and, since its hand-over to the grid
    # (issue 9), the grid's exploration, return and search too, and the drive back before the
    # hand-over (724 nodes)
    assert len(loaded.sources) * 8 <= MAX_TREE_NODES


def test_a_tree_says_which_inputs_it_needs(tmp_path: Path, registry: Registry) -> None:
    loaded = load_tree(PROJECT / "trees" / "hospital_search.yaml", registry)
    assert loaded.inputs == ("world_model",) and loaded.inputs_line == 9
    bad = tmp_path / "t.yaml"
    bad.write_text("description: Bad input name.\ninputs: [World-Model]\nroot: {type: Stop}\n")
    problems = refusal(bad, registry)
    assert problems[0].line == 2 and problems[0].where.startswith("inputs")
