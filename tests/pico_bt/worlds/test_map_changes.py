"""Map-model pieces the faults need: moving objects in map files, rooms left out of scoring."""

from __future__ import annotations

from pathlib import Path

import pytest

from pico_bt.core.problems import InputError
from pico_bt.worlds.maps import load_map, without_rooms
from tests.paths import PROJECT

MOVING = """\
name: moving
description: A room with a cart that moves when PICO comes near.
mission: escape_room
start: {x: 1.0, y: 1.0, yaw: 0.0}
walls:
  - [[0, 0], [4, 0], [4, 3], [0, 3], [0, 0]]
objects:
  - name: cart
    polygon: [[2.8, 0.3], [3.2, 0.3], [3.2, 0.7], [2.8, 0.7]]
    moves: {to: [3.0, 2.5], speed: 0.4, trigger_radius: 1.2, safety_radius: 0.3, repeat: true}
"""


def test_a_map_declares_a_moving_object(tmp_path: Path) -> None:
    path = tmp_path / "moving.yaml"
    path.write_text(MOVING)
    world = load_map(path)
    (cart,) = world.objects
    assert cart.moves is not None and cart.moves.to == (3.0, 2.5) and cart.moves.repeat
    assert cart.moves.speed == 0.4 and cart.moves.trigger_radius == 1.2


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ("speed: 0.4", "speed: -1"),
        ("repeat: true", "repeat: true, wobble: 2"),
    ],
)  # the message names the file, the line and the key: objects[0].moves.speed / .wobble
def test_bad_moves_are_refused_with_the_place(tmp_path: Path, change: str, message: str) -> None:
    path = tmp_path / "moving.yaml"
    path.write_text(MOVING.replace(change, message))
    with pytest.raises(InputError) as err:
        load_map(path)
    text = str(err.value)
    assert "moving.yaml:10: objects[0].moves." in text
    assert ("greater than 0" in text) or ("wobble: unknown key" in text)


def test_old_maps_still_load() -> None:
    for path in sorted((PROJECT / "maps").glob("*.yaml")):
        load_map(path)


def test_without_rooms_drops_only_those_rooms_from_the_annotations() -> None:
    world = load_map(PROJECT / "maps" / "hospital.yaml")
    names = [r.name for r in world.annotations.rooms]
    fewer = without_rooms(world, [names[0]])
    assert [r.name for r in fewer.annotations.rooms] == names[1:]
    assert fewer.annotations.object_room == world.annotations.object_room
    assert fewer.walls is world.walls and [r.name for r in world.annotations.rooms] == names
