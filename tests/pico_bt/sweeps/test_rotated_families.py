"""Sweeps over rotated generated families: ``generated:MISSION[:STYLE]@DEG|@random``."""

from __future__ import annotations

import pytest

from pico_bt.core.problems import InputError
from pico_bt.sweeps.engine import reproduce_command
from pico_bt.sweeps.spec import SweepSpec, parse_fault_sets, parse_maps, parse_seeds

STYLES = {"escape_room": ("default", "course"), "hospital": ("default", "course")}


def test_rotated_families_are_read_and_the_plain_ones_kept() -> None:
    maps = parse_maps(
        "generated:escape_room:course@random,generated:hospital@30,generated:escape_room:course,"
        "generated:escape_room@-12.50",
        STYLES,
    )
    assert [m.family for m in maps] == [
        "generated:escape_room:course@random",
        "generated:hospital:default@30",
        "generated:escape_room:course",
        "generated:escape_room:default@-12.5",
    ]
    assert [m.rotate for m in maps] == ["random", "30", None, "-12.5"]
    assert all(m.generated for m in maps)
    assert maps[1].mission == "hospital" and maps[1].style == "default"


def test_a_bad_rotation_is_reported_with_the_others() -> None:
    with pytest.raises(InputError) as err:
        parse_maps("generated:escape_room@abc,generated:pirouette@30", STYLES)
    text = str(err.value)
    assert "after '@'" in text and "'abc' is not an angle" in text
    assert "no generator for mission 'pirouette'" in text


def test_a_rotated_row_names_its_family_and_reproduces_with_the_rotation() -> None:
    spec = SweepSpec(
        "trees/escape_room.yaml",
        parse_maps("generated:escape_room:course@random,generated:escape_room:course", STYLES),
        parse_seeds("7"),
        ("realistic",),
        parse_fault_sets(None),
    )
    turned, plain = spec.jobs()
    assert turned.map == "generated:escape_room:course@random/7"
    assert turned.run_id != plain.run_id
    cmd = reproduce_command(turned, "trees/escape_room.yaml")
    assert cmd.startswith(
        "pico-bt map generate --mission escape_room --style course --seed 7 -o map.yaml "
        "--rotate random && pico-bt run trees/escape_room.yaml --map map.yaml --seed 7"
    )
    assert "--rotate" not in reproduce_command(plain, "trees/escape_room.yaml")
