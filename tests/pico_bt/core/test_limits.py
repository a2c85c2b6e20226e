"""Input limits (pico_bt.core.limits, yaml_source): hostile YAML and JSON are refused fast,
with the file, the line and the limit, before anything expands them."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import pytest

from pico_bt.core.limits import (
    MAX_JSON_DEPTH,
    MAX_NUMBER_DIGITS,
    MAX_YAML_BYTES,
    MAX_YAML_DEPTH,
    MAX_YAML_NODES,
    load_json,
    read_text_bounded,
)
from pico_bt.core.problems import InputError, Problem
from pico_bt.core.yaml_source import load_yaml, parse_yaml

FAST_S = 1.0  # every refusal here takes milliseconds; a second means something expanded


def billion_laughs(levels: int = 9, width: int = 9) -> str:
    text = "a0: &a0 [" + ", ".join(["lol"] * width) + "]\n"
    for i in range(1, levels):
        text += f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]\n"
    return text


def refused(text: str, file: str = "f.yaml") -> Problem:
    t0 = time.perf_counter()
    with pytest.raises(InputError) as info:
        parse_yaml(text, file)
    assert time.perf_counter() - t0 < FAST_S
    assert len(info.value.problems) >= 1
    p = info.value.problems[0]
    assert p.file == file
    return p


def test_an_alias_bomb_is_refused_at_its_line_in_milliseconds() -> None:
    p = refused(billion_laughs())
    assert f"{MAX_YAML_NODES:,} YAML nodes" in p.message and "aliases expanded" in p.message
    assert p.line is not None and 3 <= p.line <= 9  # the level whose expansion crosses it


def test_a_few_aliases_are_fine() -> None:
    data, _ = parse_yaml("p: &p {speed: 1}\na: *p\nb: *p\n", "f.yaml")
    assert data == {"p": {"speed": 1}, "a": {"speed": 1}, "b": {"speed": 1}}


def test_deep_nesting_is_refused_before_the_composer_recurses() -> None:
    # 100,000 levels crashed libyaml's composer (a segfault) before the limit existed
    p = refused("[" * 100_000 + "]" * 100_000)
    assert f"{MAX_YAML_DEPTH} levels" in p.message and p.line == 1
    block = "".join("  " * i + "a:\n" for i in range(3000))
    p = refused(block)
    assert p.line == MAX_YAML_DEPTH + 1


def test_nesting_at_the_limit_loads() -> None:
    data, _ = parse_yaml("[" * MAX_YAML_DEPTH + "]" * MAX_YAML_DEPTH, "f.yaml")
    for _ in range(MAX_YAML_DEPTH - 1):
        data = data[0]
    assert data == []


def test_too_many_nodes_in_a_plain_file() -> None:
    text = "root:\n  children:\n" + "".join(f"    - {{type: X{i}}}\n" for i in range(30_000))
    p = refused(text)
    assert "YAML nodes" in p.message and p.line is not None and p.line < 30_000


def test_a_duplicate_key_is_refused_with_both_lines() -> None:
    p = refused("description: one\nroot: {}\ndescription: two\n")
    assert p.line == 3 and p.where == "description"
    assert "duplicate key 'description' (first at line 1)" in p.message


def test_a_duplicate_key_deep_down_names_its_path() -> None:
    p = refused("root:\n  type: Sequence\n  children:\n    - {type: A, type: B}\n")
    assert p.where == "root.children[0].type" and p.line == 4


def test_a_huge_number_is_refused() -> None:
    p = refused("x: " + "9" * 6000 + "\n")
    assert "6,000 digits" in p.message and str(MAX_NUMBER_DIGITS) in p.message


def test_a_file_over_the_size_limit_is_refused_unread(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text("#" * (MAX_YAML_BYTES + 1))
    with pytest.raises(InputError, match="more than the limit of 1,048,576 bytes"):
        load_yaml(path)


def test_a_folder_or_a_pipe_is_not_read(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="not a regular file"):
        load_yaml(tmp_path)
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)  # reading it would block for ever
    with pytest.raises(InputError, match="not a regular file"):
        load_yaml(fifo)


def test_not_utf8_names_the_line(tmp_path: Path) -> None:
    path = tmp_path / "latin.yaml"
    path.write_bytes(b"a: 1\nb: caf\xe9\n")
    with pytest.raises(InputError) as info:
        read_text_bounded(path, 100)
    assert info.value.problems[0].line == 2 and "not UTF-8" in info.value.problems[0].message


@pytest.mark.parametrize(
    ("text", "words", "line"),
    [
        ("[" * 100_000 + "]" * 100_000, f"more than the limit of {MAX_JSON_DEPTH}", 1),
        ('{"a":\n [1, ' + "7" * 5000 + "]}", "a number of 5000 digits", 2),
        ('{"x": NaN}', "NaN is not a JSON number", None),
        ('{"x": -Infinity}', "-Infinity is not a JSON number", None),
        ('{"x": 1', "not valid JSON", 1),
    ],
)
def test_json_limits(text: str, words: str, line: int | None) -> None:
    t0 = time.perf_counter()
    with pytest.raises(InputError) as info:
        load_json(text, "w.json")
    assert time.perf_counter() - t0 < FAST_S
    p = info.value.problems[0]
    assert p.file == "w.json" and words in p.message and p.line == line


def test_json_strings_do_not_count_as_nesting_or_numbers() -> None:
    text = json.dumps({"a": "[" * 500 + "9" * 100, "b": [[1.5e-7]]})
    assert load_json(text, "w.json")["b"] == [[1.5e-7]]
