"""The default hospital tree and its copy with the team's 2018 room routine stay the same
tree but for the room routine and the exit: ``trees/hospital_2018.yaml`` and
``trees/hospital/2018/{explore,return,go_to_start}.yaml`` are the default files with their
includes pointing at the 2018 ``explore_room.yaml`` and ``exit_to_previous_room.yaml`` (and
the default's corridor, which stops once every wall is seen, at the fixed-stop corridor), and
the default's drive back alone looking along the hallway from beside the start, only when the
corridor drives, watching the walls there, left some unseen (i13b, i13: a door beside the
start never counted; the 2018 tree keeps its runs)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from pico_bt.behaviours import default_registry
from pico_bt.trees.loader import load_tree

TREES = Path(__file__).resolve().parents[3] / "trees"
COPIES = {
    "hospital_2018.yaml": "hospital.yaml",
    "hospital/2018/explore.yaml": "hospital/explore.yaml",
    "hospital/2018/return.yaml": "hospital/return.yaml",
    "hospital/2018/go_to_start.yaml": "hospital/go_to_start.yaml",
}


# the default tree's include stem -> the 2018 tree's in its place
# (the default's exploration is the same explore.yaml, watched beside: explore_watched.yaml)
SAME_PLACE = {"explore_corridor_seen": "explore_corridor", "explore_watched": "explore"}
# the default tree's steps the 2018 tree does not take
DEFAULT_ONLY = {"Beside the start seen, or look along the hallway"}
# ... and the parameters its steps set that the 2018 tree's do not (the walls beside the start
# watched for that look; the walls read where they are seen, the pose drifted)
DEFAULT_ONLY_PARAMS = {"watch_beside_start", "walls_as_seen"}


# the default tree's hand-over to the grid (issue 9), which the 2018 tree does not make: the
# grid's mapping node, and the selectors whose door-stack branch is the 2018 tree's step
HANDOVER_ONLY = {"Map what the laser sees once on the grid"}
HANDOVER_CHOICES = {
    "Explore by the door stack, or hand over to the grid",
    "Return the way it explored",
    "Search the way it explored",
}


# the door stack's end check: where walls beside the start were left to the drive back, it
# drives back counting them (go_to_start.yaml, as the return does) and checks again
END_CHECK = "Every wall seen in a room, or count the doors beside the start first"


# the door-stack branch's steps the 2018 tree takes too (its own end check of the walls
# against the rooms, IsEverySeenWallInARoom, and the "not on the grid" condition it does not)
SHARED_STEP_TYPES = {"AreAllRoomsExplored"}


def _door_stack_steps(node: dict[str, Any]) -> list[Any]:
    """The door stack's steps of a hand-over choice: its door-stack branch's include and the
    end checks the 2018 tree shares."""
    branch = next(c for c in node["children"] if c.get("name") == "By the door stack")
    return [c for c in branch["children"] if "include" in c or c.get("type") in SHARED_STEP_TYPES]


def _normalised(node: Any) -> Any:
    """The tree without its description, includes named by their file stem."""
    if isinstance(node, dict):
        return {
            k: (SAME_PLACE.get(Path(v).stem, Path(v).stem) if k == "include" else _normalised(v))
            for k, v in node.items()
            if k != "description" and k not in DEFAULT_ONLY_PARAMS
        }
    if isinstance(node, list):
        steps = [
            w
            for v in node
            for w in (
                _door_stack_steps(v)
                if isinstance(v, dict) and v.get("name") in HANDOVER_CHOICES
                else [v]
            )
        ]
        return [
            _normalised(v)
            for v in steps
            if not (isinstance(v, dict) and v.get("name") in DEFAULT_ONLY | HANDOVER_ONLY)
        ]
    return node


@pytest.mark.parametrize(("copy", "original"), sorted(COPIES.items()))
def test_the_2018_copies_differ_only_in_their_includes(copy: str, original: str) -> None:
    a = yaml.safe_load((TREES / copy).read_text())
    b = yaml.safe_load((TREES / original).read_text())
    assert _normalised(a) == _normalised(b)


def test_the_2018_tree_runs_the_2018_room_routine_and_the_default_the_new_one() -> None:
    def types(path: Path) -> set[str]:
        tree = load_tree(path, default_registry())
        skip = {id(d) for n in tree.root.iterate() if n.name in DEFAULT_ONLY for d in n.iterate()}
        return {type(n).__name__ for n in tree.root.iterate() if id(n) not in skip}

    old, new = types(TREES / "hospital_2018.yaml"), types(TREES / "hospital.yaml")
    assert {"AverageFeatures", "TurnInPlace"} <= old
    assert not {"GatherFeatures", "IsAtEntranceFacingIn"} & old
    assert {"GatherFeatures", "TurnToView", "IsAtEntranceFacingIn"} <= new
    assert "AverageFeatures" not in new  # but for the look beside the start:
    root = load_tree(TREES / "hospital.yaml", default_registry()).root
    look = [n for n in root.iterate() if n.name in DEFAULT_ONLY]
    # the return's drive back (and its second go after standing: return.yaml's watch), and
    # the same drive before the door stack's end check hands over (the doors beside the start
    # are counted on the drive back: issue 9, i13)
    assert len(look) == 3
    check = next(n for n in root.iterate() if n.name == END_CHECK)
    assert sum(1 for n in check.iterate() if n.name in DEFAULT_ONLY) == 1
    for one in look:
        look_types = {type(n).__name__ for n in one.iterate()}
        assert {"IsBesideStartSeen", "AverageFeatures", "AddHallwayDoors"} <= look_types


def test_only_the_default_corridor_stops_once_every_wall_is_seen() -> None:
    # the wall coverage counts only points whose neighbours agree, so the real laser's mixed
    # returns in a grazing doorway no longer look like wall (tests/e2e/test_real_laser.py)
    def corridor_params(path: Path) -> set[tuple[str, bool, bool, bool]]:
        tree = load_tree(path, default_registry())
        return {
            (n.params.toward.value, n.params.stop_when_seen, n.params.watch_beside_start)
            + (n.params.walls_as_seen,)
            for n in tree.root.iterate()
            if type(n).__name__ == "ExploreCorridor"
        }

    old = {("end", False, False, False), ("start", False, False, False)}
    assert corridor_params(TREES / "hospital_2018.yaml") == old
    # both drives of the default watch the walls beside the start (IsBesideStartSeen)
    new = {("end", True, True, True), ("start", False, True, True)}
    assert corridor_params(TREES / "hospital.yaml") == new
    option = TREES / "hospital" / "explore_corridor_seen.yaml"
    assert corridor_params(option) == {("end", True, True, True)}
