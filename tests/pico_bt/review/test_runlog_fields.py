"""A frozen value replaced by a new one of its type (a command, a pose quality, every tick):
the recorder copies only its fields that are other objects (``_fields_changed``), the plain
atoms among them (float, int, str, bool, None) inline, without a ``Copier.copy`` call each:
the log is the one whole copies write (same bytes), whatever the atoms are."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pico_bt.review.runlog import recorder as recorder_module
from pico_bt.review.runlog.values import MAX_TEXT, to_jsonable
from tests.pico_bt.review.test_runlog_changes import _Writes, write_scripted


@dataclasses.dataclass(frozen=True)
class _Atoms:
    a: Any
    b: Any


class _Text(str):
    """A str subclass: not inlined (``Copier.copy`` cuts it as a str all the same)."""


def _values() -> list[Any]:
    """A value a tick, each a new object: atoms that change, that stay equal (1 by 1.0, 0.0
    by -0.0, 1 by True), that are not finite, texts over ``MAX_TEXT`` (cut: the same cut text
    is no change), numpy scalars, a str subclass."""
    long = "a" * (MAX_TEXT + 1)
    return [
        _Atoms(1.0, "x"),
        _Atoms(1, "x"),  # equal
        _Atoms(math.nan, "x"),
        _Atoms(math.nan, None),
        _Atoms(-math.inf, True),
        _Atoms(0.0, True),
        _Atoms(-0.0, 1),  # equal
        _Atoms(2.5, long),
        _Atoms(2.5, long + "b"),  # the same cut text
        _Atoms(np.float64(2.5), False),
        _Atoms(np.float64(math.inf), np.bool_(True)),
        _Atoms(np.int64(3), _Text("t")),
        _Atoms(3, "t"),  # equal
        _Atoms(3, _Text("u" * (MAX_TEXT + 5))),
        _Atoms(True, None),
    ]


def _write(path: Path) -> tuple[bytes, list[Any]]:
    values = _values()
    log = write_scripted(path, lambda: _Writes(values), len(values))
    return path.read_bytes(), [t.blackboard.get("/model") for t in log.ticks]


def test_atoms_of_a_replaced_frozen_value_copy_as_the_whole_value_does(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    fields_bytes, logged = _write(tmp_path / "fields.pblog")
    monkeypatch.setattr(recorder_module, "frozen_fields", lambda t: None)  # whole copies only
    whole_bytes, _ = _write(tmp_path / "whole.pblog")
    assert fields_bytes == whole_bytes
    changes = [v is not None for v in logged]
    assert changes == [
        True, False, True, True, True, True, False, True, False, True, True, True, False,
        True, True,
    ]  # fmt: skip
    assert logged[2]["a"] == "nan" and logged[4]["a"] == "-inf" and logged[10]["a"] == "inf"
    assert logged[7]["b"] == "a" * MAX_TEXT
    assert logged[13]["b"] == "u" * MAX_TEXT
    # each logged change is the whole copy of its value
    for value, got in zip(_values(), logged, strict=True):
        if got is not None:
            assert got == to_jsonable(value)
