"""Tree files: structure built, parameters checked, every problem reported with its place."""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import Any, ClassVar

import py_trees
import pytest
from py_trees.behaviour import Behaviour
from py_trees.common import ParallelPolicy, Status
from pydantic import BaseModel, ConfigDict, Field

from pico_bt.core.problems import InputError, Problem
from pico_bt.trees.loader import load_tree, validate_tree
from pico_bt.trees.registry import Registry
from pico_bt.trees.shapes import LoadedTree

TREES = Path(__file__).parent / "data" / "trees"


# --- stub behaviours, following behaviours/base.py -------------------------------------


class _Forbid(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class DriveForward(Behaviour):
    """Drive straight ahead (stub)."""

    KIND: ClassVar[str] = "action"

    class Params(_Forbid):
        speed_mps: float = Field(default=0.2, gt=0.0, le=0.5)

    def __init__(self, name: str, params: BaseModel | None = None) -> None:
        super().__init__(name=name)
        self.params = params

    def update(self) -> Status:
        return Status.SUCCESS


class IsExitVisible(Behaviour):
    """Is the exit in view? (stub)"""

    KIND: ClassVar[str] = "condition"
    Params: ClassVar[type[BaseModel]] = _Forbid

    def __init__(self, name: str, params: BaseModel | None = None) -> None:
        super().__init__(name=name)

    def update(self) -> Status:
        return Status.FAILURE


class WallGuard(py_trees.decorators.Decorator):
    """Keep away from walls (stub safety decorator)."""

    KIND: ClassVar[str] = "decorator"

    class Params(_Forbid):
        distance_m: float = Field(default=0.2, gt=0.0)

    def __init__(self, name: str, child: Behaviour, params: BaseModel | None = None) -> None:
        super().__init__(name=name, child=child)
        self.params = params

    def update(self) -> Status:
        return self.decorated.status


def make_registry(*, safety: bool = True) -> Registry:
    reg = Registry.with_builtins()
    for cls in (DriveForward, IsExitVisible, WallGuard):
        reg.register(cls)
    if safety:
        reg.safety_decorator = "WallGuard"
    return reg


@pytest.fixture
def registry() -> Registry:
    return make_registry()


def shape(node: Behaviour) -> tuple[str, str, list[Any]]:
    return (type(node).__name__, node.name, [shape(c) for c in node.children])


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
    return path


MISSIONS = ("escape_room", "hospital")  # the installed missions' names, as the CLI passes them


def problems_of(
    path: Path, registry: Registry
) -> list[tuple[str, int | None, str, str, str | None]]:
    """(file name, line, node path, message, suggestion) of every problem, in order."""
    with pytest.raises(InputError) as info:
        load_tree(path, registry, missions=MISSIONS)
    assert validate_tree(path, registry, missions=MISSIONS) == info.value.problems
    return [
        (Path(p.file).name, p.line, p.where, p.message, p.suggestion) for p in info.value.problems
    ]


# --- a good tree ---------------------------------------------------------------------

SEARCH: tuple[str, str, list[Any]] = (
    "Parallel",
    "Search",
    [("Inverter", "Inverter", [("IsExitVisible", "NotYet", [])]), ("DriveForward", "Creep", [])],
)


def _renamed(subtree: tuple[str, str, list[Any]], name: str) -> tuple[str, str, list[Any]]:
    return (subtree[0], name, subtree[2])


def test_builds_the_tree_with_a_safety_decorator_over_every_file_root(registry: Registry) -> None:
    tree = load_tree(TREES / "escape.yaml", registry)
    assert shape(tree.root) == (
        "WallGuard",
        "Safety: escape",
        [
            (
                "Sequence",
                "Escape",
                [
                    (
                        "Selector",
                        "FindOrSearch",
                        [
                            ("IsExitVisible", "IsExitVisible", []),
                            ("WallGuard", "Safety: FindExit", [_renamed(SEARCH, "FindExit")]),
                        ],
                    ),
                    ("Retry", "Retry", [("DriveForward", "DriveForward", [])]),
                    ("WallGuard", "Safety: find_exit", [SEARCH]),
                ],
            )
        ],
    )


def test_parameters_reach_the_nodes(registry: Registry) -> None:
    tree = load_tree(TREES / "escape.yaml", registry)
    escape = tree.node_at("root/Escape")
    find = tree.node_at("root/Escape/children[0]/FindOrSearch")
    retry = tree.node_at("root/Escape/children[1]/Retry")
    drive = tree.node_at("root/Escape/children[1]/Retry/child/DriveForward")
    search = tree.node_at("root/Escape/children[2]/find_exit/root/Search")
    creep = tree.node_at("root/Escape/children[2]/find_exit/root/Search/children[1]/Creep")
    assert isinstance(escape, py_trees.composites.Sequence) and escape.memory is True  # default
    assert isinstance(find, py_trees.composites.Selector) and find.memory is True  # given
    assert isinstance(retry, py_trees.decorators.Retry) and retry.num_failures == 3
    assert isinstance(drive, DriveForward) and drive.params == DriveForward.Params(speed_mps=0.3)
    assert isinstance(creep, DriveForward) and creep.params == DriveForward.Params(speed_mps=0.1)
    assert isinstance(search, py_trees.composites.Parallel)
    assert isinstance(search.policy, ParallelPolicy.SuccessOnOne)
    guards = [n for n in tree.root.iterate() if isinstance(n, WallGuard)]
    assert len(guards) == 3
    assert all(g.params == WallGuard.Params(distance_m=0.15) for g in guards)  # the top file's
    assert tree.safety == WallGuard.Params(distance_m=0.15)


def test_header_and_files(registry: Registry) -> None:
    tree = load_tree(TREES / "escape.yaml", registry)
    assert tree.description.startswith("Escape the room, looking for the exit twice")
    assert (tree.mission, tree.map_path, tree.time_limit_s, tree.tick_hz) == (
        "escape_room",
        None,
        300.0,
        10.0,
    )
    assert [f.path for f in tree.files] == [
        TREES / "escape.yaml",
        TREES / "subtrees" / "find_exit.yaml",
    ]  # the subtree is included twice but read once
    sub = tree.files[1]
    assert (sub.description, sub.mission, sub.tick_hz) == (
        "Creep ahead until the exit comes into view (test fixture).",
        None,
        5.0,  # kept, but the tree ticks at the top file's rate
    )
    assert validate_tree(TREES / "escape.yaml", registry) == []


def test_source_map_names_file_line_and_a_unique_path(registry: Registry) -> None:
    tree = load_tree(TREES / "escape.yaml", registry)
    nodes = list(tree.root.iterate())
    assert set(tree.sources) == {n.id for n in nodes}
    assert len(tree.nodes) == len(nodes) == 16  # unique paths, even for the subtree used twice
    rows = {
        s.path: (s.file.name, s.line, s.type_name, s.kind, s.is_safety)
        for s in tree.sources.values()
    }
    assert rows["safety"] == ("escape.yaml", 6, "WallGuard", "decorator", True)
    assert rows["root/Escape"] == ("escape.yaml", 6, "Sequence", "composite", False)
    assert rows["root/Escape/children[1]/Retry/child/DriveForward"] == (
        "escape.yaml",
        19,
        "DriveForward",
        "action",
        False,
    )
    inc = "root/Escape/children[0]/FindOrSearch/children[1]/FindExit"
    assert rows[f"{inc}/safety"] == ("find_exit.yaml", 3, "WallGuard", "decorator", True)
    assert rows[f"{inc}/root/FindExit/children[0]/Inverter/child/NotYet"] == (
        "find_exit.yaml",
        9,
        "IsExitVisible",
        "condition",
        False,
    )
    creep = tree.node_at(f"{inc}/root/FindExit/children[1]/Creep")
    assert creep is not None and creep.name == "Creep"
    source = tree.source(creep)
    assert source is not None and source.line == 10


def test_without_a_safety_decorator_nothing_is_wrapped(tmp_path: Path) -> None:
    write(tmp_path, "sub.yaml", "description: Look.\nroot: {type: IsExitVisible}\n")
    path = write(
        tmp_path,
        "t.yaml",
        """
        description: No safety layer.
        root:
          type: Sequence
          children:
            - include: sub.yaml
              name: Look
            - include: sub.yaml
        """,
    )
    tree = load_tree(path, make_registry(safety=False))
    assert shape(tree.root) == (
        "Sequence",
        "Sequence",
        [("IsExitVisible", "Look", []), ("IsExitVisible", "IsExitVisible", [])],
    )
    assert tree.safety is None
    assert [s.path for s in tree.sources.values()] == [
        "root/Sequence",
        "root/Sequence/children[0]/Look/root/Look",
        "root/Sequence/children[1]/sub/root/IsExitVisible",
    ]


def test_defaults_and_map_relative_to_the_file(tmp_path: Path, registry: Registry) -> None:
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "room.yaml").write_text("description: a map\n")
    path = write(
        tmp_path,
        "trees/t.yaml",
        """
        description: Try twice.
        map: ../maps/room.yaml
        root:
          type: Selector
          children:
            - type: Parallel
              children: [{type: IsExitVisible}]
        """,
    )
    tree = load_tree(path, registry)
    assert tree.map_path == (tmp_path / "maps" / "room.yaml").resolve()
    assert (tree.mission, tree.time_limit_s, tree.tick_hz) == (None, None, None)
    assert shape(tree.root) == (
        "WallGuard",
        "Safety: t",
        [
            (
                "Selector",
                "Selector",
                [("Parallel", "Parallel", [("IsExitVisible", "IsExitVisible", [])])],
            )
        ],
    )
    selector = tree.root.children[0]
    assert isinstance(selector, py_trees.composites.Selector) and selector.memory is False
    parallel = selector.children[0]
    assert isinstance(parallel, py_trees.composites.Parallel)
    assert isinstance(parallel.policy, ParallelPolicy.SuccessOnAll)
    assert tree.safety == WallGuard.Params(distance_m=0.2)


def test_a_loaded_tree_ticks(registry: Registry) -> None:
    tree: LoadedTree = load_tree(TREES / "escape.yaml", registry)
    bt = py_trees.trees.BehaviourTree(tree.root)
    bt.setup()
    bt.tick()
    # IsExitVisible fails, so the Selector runs the search (the inverted NotYet and Creep both
    # succeed); then Retry's DriveForward succeeds, then the second search: all in one tick.
    assert tree.root.status == Status.SUCCESS


# --- problems, by content ------------------------------------------------------------


def test_unknown_type_and_parameter_suggest_the_closest(tmp_path: Path, registry: Registry) -> None:
    path = write(
        tmp_path,
        "t.yaml",
        """
        description: Typos.
        root:
          type: Sequence
          memroy: false
          children:
            - type: DriveFoward
            - type: DriveForward
              sped_mps: 0.1
        """,
    )
    assert problems_of(path, registry) == [
        (
            "t.yaml",
            4,
            "root/Sequence",
            "unknown parameter 'memroy' for Sequence (its parameters: memory)",
            "memory",
        ),
        (
            "t.yaml",
            6,
            "root/Sequence/children[0]/DriveFoward",
            "unknown node type 'DriveFoward'",
            "DriveForward",
        ),
        (
            "t.yaml",
            8,
            "root/Sequence/children[1]/DriveForward",
            "unknown parameter 'sped_mps' for DriveForward (its parameters: speed_mps)",
            "speed_mps",
        ),
    ]


def test_bad_parameter_values(tmp_path: Path, registry: Registry) -> None:
    path = write(
        tmp_path,
        "t.yaml",
        """
        description: Bad values.
        root:
          type: Parallel
          policy: success_on_al
          children:
            - type: DriveForward
              speed_mps: 0.9
            - type: Selector
              memory: "yes"
              children:
                - type: Retry
                  child: {type: IsExitVisible}
                - type: Inverter
                  invert: true
                  child: {type: IsExitVisible}
        """,
    )
    assert problems_of(path, registry) == [
        (
            "t.yaml",
            4,
            "root/Parallel",
            "bad parameter 'policy' for Parallel: Input should be 'success_on_all' or "
            "'success_on_one' (got 'success_on_al')",
            "success_on_all",
        ),
        (
            "t.yaml",
            7,
            "root/Parallel/children[0]/DriveForward",
            "bad parameter 'speed_mps' for DriveForward: Input should be less than or equal "
            "to 0.5 (got 0.9)",
            None,
        ),
        (
            "t.yaml",
            9,
            "root/Parallel/children[1]/Selector",
            "bad parameter 'memory' for Selector: Input should be a valid boolean (got 'yes')",
            None,
        ),
        (
            "t.yaml",
            11,
            "root/Parallel/children[1]/Selector/children[0]/Retry",
            "Retry needs parameter 'num_failures'",
            None,
        ),
        (
            "t.yaml",
            14,
            "root/Parallel/children[1]/Selector/children[1]/Inverter",
            "unknown parameter 'invert' for Inverter (it has none)",
            None,
        ),
    ]


def test_missing_description_in_an_included_file(tmp_path: Path, registry: Registry) -> None:
    write(tmp_path, "sub.yaml", "root: {type: IsExitVisible}\n")
    path = write(
        tmp_path,
        "t.yaml",
        """
        description: Uses a subtree.
        root:
          include: sub.yaml
        """,
    )
    assert problems_of(path, registry) == [
        (
            "sub.yaml",
            1,
            "description",
            "required key is missing: every tree file opens with 'description:', one sentence "
            "of intent",
            None,
        )
    ]


def test_missing_root_and_bad_header(tmp_path: Path, registry: Registry) -> None:
    path = write(
        tmp_path,
        "t.yaml",
        """
        description: "   "
        mission: escape
        tick_rate: 10
        time_limit_s: -5
        safety: {distance: 0.1}
        """,
    )
    assert problems_of(path, registry) == [
        ("t.yaml", 1, "description", "Value error, must not be blank", None),
        (
            "t.yaml",
            1,
            "root",
            "required key is missing: a tree file needs 'root:', its top node",
            None,
        ),
        (
            "t.yaml",
            2,
            "mission",
            "unknown mission 'escape'; installed: escape_room, hospital",
            "escape_room",
        ),
        ("t.yaml", 3, "tick_rate", "unknown key", "tick_hz"),
        ("t.yaml", 4, "time_limit_s", "Input should be greater than 0", None),
        (
            "t.yaml",
            5,
            "safety",
            "unknown parameter 'distance' for WallGuard (its parameters: distance_m)",
            "distance_m",
        ),
    ]


def test_children_that_do_not_fit_the_kind(tmp_path: Path, registry: Registry) -> None:
    path = write(
        tmp_path,
        "t.yaml",
        """
        description: Wrong shapes.
        root:
          type: Sequence
          children:
            - type: DriveForward
              children: [{type: IsExitVisible}]
            - type: Inverter
            - type: Selector
              child: {type: IsExitVisible}
            - type: Selector
              children: []
            - type: Retry
              num_failures: 2
              children: [{type: IsExitVisible}]
            - name: Nameless
            - 42
        """,
    )
    assert problems_of(path, registry) == [
        (
            "t.yaml",
            6,
            "root/Sequence/children[0]/DriveForward",
            "DriveForward is an action: a leaf takes no 'children:'",
            None,
        ),
        (
            "t.yaml",
            7,
            "root/Sequence/children[1]/Inverter",
            "decorator Inverter needs 'child:', one node",
            None,
        ),
        (
            "t.yaml",
            9,
            "root/Sequence/children[2]/Selector",
            "Selector is a composite: it takes 'children:', not 'child:'",
            None,
        ),
        (
            "t.yaml",
            11,
            "root/Sequence/children[3]/Selector",
            "composite Selector needs at least one child",
            None,
        ),
        (
            "t.yaml",
            14,
            "root/Sequence/children[4]/Retry",
            "Retry is a decorator: it takes one 'child:', not 'children:'",
            None,
        ),
        (
            "t.yaml",
            15,
            "root/Sequence/children[5]",
            "a node needs 'type:' (a registered type) or 'include:' (a file)",
            None,
        ),
        (
            "t.yaml",
            16,
            "root/Sequence/children[6]",
            "a node is a mapping with 'type:' or 'include:', not a number",
            None,
        ),
    ]


def test_broken_includes(tmp_path: Path, registry: Registry) -> None:
    path = write(
        tmp_path,
        "t.yaml",
        """
        description: Broken includes.
        root:
          type: Sequence
          children:
            - include: subtrees/nowhere.yaml
            - include: t.yaml
              name: Again
            - include: subtrees/ok.yaml
              memory: true
        """,
    )
    write(tmp_path, "subtrees/ok.yaml", "description: Fine.\nroot: {type: IsExitVisible}\n")
    assert problems_of(path, registry) == [
        (
            "t.yaml",
            5,
            "root/Sequence/children[0]/nowhere",
            f"included file not found: subtrees/nowhere.yaml (looked for "
            f"{tmp_path / 'subtrees' / 'nowhere.yaml'})",
            None,
        ),
        (
            "t.yaml",
            6,
            "root/Sequence/children[1]/Again",
            "circular include: t.yaml -> t.yaml",
            None,
        ),
        (
            "t.yaml",
            9,
            "root/Sequence/children[2]",
            "unknown key 'memory' on an include node (it takes only 'include:' and 'name:')",
            None,
        ),
    ]


def test_circular_include_across_files_names_the_cycle(tmp_path: Path, registry: Registry) -> None:
    path = write(
        tmp_path,
        "main.yaml",
        """
        description: Top.
        root: {include: a/one.yaml}
        """,
    )
    write(
        tmp_path,
        "a/one.yaml",
        """
        description: One.
        root:
          type: Sequence
          children:
            - type: IsExitVisible
            - include: ../b/two.yaml
        """,
    )
    write(
        tmp_path,
        "b/two.yaml",
        """
        description: Two.
        root:
          type: Selector
          children:
            - include: ../a/one.yaml
        """,
    )
    assert problems_of(path, registry) == [
        (
            "two.yaml",
            5,
            "root/Selector/children[0]/one",
            "circular include: a/one.yaml -> b/two.yaml -> a/one.yaml",
            None,
        )
    ]


def test_yaml_syntax_error_with_its_line_and_the_other_files_still_checked(
    tmp_path: Path, registry: Registry
) -> None:
    write(
        tmp_path,
        "sub.yaml",
        """
        description: Broken YAML.
        root:
          type: Sequence
          children: [{type: IsExitVisible}
        """,
    )
    path = write(
        tmp_path,
        "t.yaml",
        """
        description: Top.
        root:
          type: Sequence
          children:
            - include: sub.yaml
            - type: Sequense
              children: [{type: IsExitVisible}]
        """,
    )
    found = problems_of(path, registry)
    assert found[0] == (
        "t.yaml",
        6,
        "root/Sequence/children[1]/Sequense",
        "unknown node type 'Sequense'",
        "Sequence",
    )
    assert found[1][:3] == ("sub.yaml", 5, "")
    msg = found[1][3]  # libyaml says "did not find expected", the pure parser "expected"
    assert msg.startswith("not valid YAML:") and "expected ',' or ']'" in msg
    assert len(found) == 2


def test_several_problems_in_several_files_are_reported_together(
    tmp_path: Path, registry: Registry
) -> None:
    write(
        tmp_path,
        "subtrees/find.yaml",
        """
        description: Find the exit.
        root:
          type: Selector
          children:
            - type: IsExitVisble
            - type: DriveForward
              speed_mps: -1
        """,
    )
    path = write(
        tmp_path,
        "escape.yaml",
        """
        description: Escape.
        tick_hz: 0
        root:
          type: Sequence
          name: Escape
          children:
            - include: subtrees/find.yaml
              name: FindExit
            - include: subtrees/find.yaml
            - type: WallGuard
              child: {type: DriveForward}
        """,
    )
    with pytest.raises(InputError) as info:
        load_tree(path, registry)
    sub = tmp_path / "subtrees" / "find.yaml"
    assert info.value.problems == [
        Problem(str(path), 2, "tick_hz", "Input should be greater than or equal to 1"),
        Problem(
            str(path),
            10,
            "root/Escape/children[2]/WallGuard",
            "WallGuard is the safety decorator: the loader puts it over every file's root, "
            "trees do not use it",
        ),
        # the subtree is included twice, but its problems are reported once
        Problem(
            str(sub),
            5,
            "root/Selector/children[0]/IsExitVisble",
            "unknown node type 'IsExitVisble'",
            "IsExitVisible",
        ),
        Problem(
            str(sub),
            7,
            "root/Selector/children[1]/DriveForward",
            "bad parameter 'speed_mps' for DriveForward: Input should be greater than 0 (got -1)",
        ),
    ]
    assert str(info.value).splitlines()[2] == (
        f"{sub}:5: root/Selector/children[0]/IsExitVisble: unknown node type 'IsExitVisble' "
        "(did you mean 'IsExitVisible'?)"
    )


def test_missing_top_file_and_empty_file(tmp_path: Path, registry: Registry) -> None:
    assert problems_of(tmp_path / "nope.yaml", registry) == [
        ("nope.yaml", None, "", "file not found", None)
    ]
    empty = write(tmp_path, "empty.yaml", "# nothing\n")
    assert problems_of(empty, registry) == [
        (
            "empty.yaml",
            None,
            "",
            "a tree file is a mapping with 'description:' and 'root:', not nothing",
            None,
        )
    ]


def test_missing_map_and_safety_without_a_safety_decorator(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        "t.yaml",
        """
        description: A map that is not there.
        map: maps/none.yaml
        safety: {distance_m: 0.1}
        root: {type: IsExitVisible}
        """,
    )
    assert problems_of(path, make_registry(safety=False)) == [
        (
            "t.yaml",
            2,
            "map",
            f"map file not found: maps/none.yaml ({(tmp_path / 'maps' / 'none.yaml').resolve()})",
            None,
        ),
        (
            "t.yaml",
            3,
            "safety",
            "'safety:' is given but no safety decorator is registered",
            None,
        ),
    ]
