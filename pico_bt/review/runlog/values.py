"""JSON copies of blackboard values for the run log, made cheaply tick after tick.

A value becomes plain JSON data (``to_jsonable``): numbers, strings, lists, dicts, dataclasses
and pydantic models field by field, numpy arrays as lists (small) or digests (large), anything
else as a bounded repr. ``Copier`` copies again only what may have changed: a key still
holding the same deeply frozen object is skipped, and a new copy reuses the copies of the
parts met again; ``changed_entries`` turns a changed JSON object into the entries that differ;
``json_text`` is the compact JSON text of a record.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import operator
import re
import zlib
from collections.abc import Callable
from itertools import compress
from typing import TYPE_CHECKING, Any

import numpy as np
from pydantic import BaseModel

from pico_bt.core import keys
from pico_bt.core.frozen import is_frozen_array

if TYPE_CHECKING:
    pass


# The IO section holds these (or they are derived from what it holds): not in the diffs.
SKIPPED_KEYS = frozenset(
    {
        keys.TIME,
        keys.LASER,
        keys.LASER_AGE,
        keys.POINTS,
        keys.ODOMETRY,
        keys.EFFORT,
        keys.COMMAND_SENT,
    }
)


# Blackboard values are copied into the log as JSON; bigger things are summarised by a
# digest (still diffed exactly: a change changes the digest).
MAX_INLINE_ITEMS = 64  # array elements, list items or dict entries stored as they are


MAX_DEPTH = 6  # nesting of dataclasses/lists copied; deeper is a repr


MAX_TEXT = 2000  # characters of a string or repr kept


_isfinite = math.isfinite


def json_float(x: float) -> float | str:
    return x if math.isfinite(x) else ("nan" if math.isnan(x) else ("inf" if x > 0 else "-inf"))


_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")  # CPython's default repr names the object's address


def stable_repr(value: Any) -> str:
    """``repr(value)`` without memory addresses (``<X object at 0x7f...>`` -> ``<X object>``),
    cut to ``MAX_TEXT``: two runs of one seed log the same bytes."""
    return _ADDRESS.sub("", repr(value))[:MAX_TEXT]


_OBJECT_REPR = object.__repr__


_DEFAULT_REPRS: dict[type, str] = {}  # a type with object's repr -> its ``stable_repr``


def _digest(data: bytes) -> str:
    return f"{zlib.crc32(data):08x}"


def to_jsonable(value: Any, depth: int = 0) -> Any:
    """A JSON-able copy of a blackboard value (non-finite floats as ``"nan"``/``"inf"``).

    Dataclasses and pydantic models become dicts with their type under ``"__type__"``,
    enums ``"Type.NAME"``, numpy arrays lists (or, past ``MAX_INLINE_ITEMS``, their shape,
    dtype and a digest), anything else its ``repr``.
    """
    return Copier().copy(value, depth)[0]


# How ``to_jsonable`` treats a value: decided by its type alone, in the order it tests them.
_ATOM, _STR, _FLOAT, _ENUM, _NPSCALAR, _ARRAY, _SEQ, _DICT, _OBJ, _REPR = range(10)


_KINDS: dict[type, int] = {
    type(None): _ATOM, bool: _ATOM, int: _ATOM, str: _STR, float: _FLOAT,
    list: _SEQ, tuple: _SEQ, dict: _DICT,
}  # fmt: skip


def _kind(t: type) -> int:
    kind = _KINDS.get(t)
    if kind is None:
        if issubclass(t, bool | int):
            kind = _ATOM
        elif issubclass(t, str):
            kind = _STR
        elif issubclass(t, float):
            kind = _FLOAT
        elif issubclass(t, enum.Enum):
            kind = _ENUM
        elif issubclass(t, np.generic):
            kind = _NPSCALAR
        elif issubclass(t, np.ndarray):
            kind = _ARRAY
        elif issubclass(t, list | tuple):
            kind = _SEQ
        elif issubclass(t, dict):
            kind = _DICT
        elif dataclasses.is_dataclass(t) or issubclass(t, BaseModel):
            kind = _OBJ
        else:
            kind = _REPR
        _KINDS[t] = kind
    return kind


def copied_by_type(t: type) -> bool:
    """Whether every value of type ``t`` copies the same (``Copier``): an object logged by
    ``object``'s own repr, its copy its type's stable repr."""
    kind = _KINDS.get(t)
    if kind is None:
        kind = _kind(t)
    return kind == _REPR and t.__repr__ is _OBJECT_REPR


_Fields = tuple[bool, tuple[str, ...], Callable[[Any], tuple[Any, ...]]]


_FIELDS: dict[type, _Fields] = {}  # dataclass or model type -> frozen, field names, getter


def frozen_fields(t: type) -> tuple[tuple[str, ...], Callable[[Any], tuple[Any, ...]]] | None:
    """A frozen dataclass or frozen pydantic model type's field names and their getter (the
    order of its copy's entries after ``__type__``); None for any other type."""
    kind = _KINDS.get(t)
    if kind is None:
        kind = _kind(t)
    if kind != _OBJ:
        return None
    frozen, names, getter = _fields_of(t)
    return (names, getter) if frozen else None


def _fields_of(t: type) -> _Fields:
    got = _FIELDS.get(t)
    if got is None:
        if dataclasses.is_dataclass(t):
            params = t.__dataclass_params__  # type: ignore[attr-defined]
            frozen, names = bool(params.frozen), tuple(f.name for f in dataclasses.fields(t))
        else:  # a pydantic model
            model: type[BaseModel] = t
            frozen, names = bool(model.model_config.get("frozen", False)), tuple(model.model_fields)
        getter: Callable[[Any], tuple[Any, ...]]
        if len(names) > 1:
            getter = operator.attrgetter(*names)
        else:

            def getter(v: Any, _names: tuple[str, ...] = names) -> tuple[Any, ...]:
                return tuple(getattr(v, n) for n in _names)

        got = _FIELDS[t] = (frozen, names, getter)
    return got


# A memo entry: the object (held, so that its id stays its own), the depth it was copied at,
# its copy, and how to tell that the copy still holds: None for a deeply frozen object; for a
# numpy array ("a", shape, dtype, bytes); for a list, a dict with str keys or a non-frozen
# dataclass/model of deeply frozen items ("s" items | "d" keys values | "o" getter values),
# by the identity of the items.
_Memo = dict[int, tuple[Any, int, Any, Any]]


def _still(check: tuple[Any, ...], value: Any) -> bool:
    """Whether a memo entry's copy still holds for ``value`` (the object it was made of)."""
    code = check[0]
    if code == "a":
        return bool(
            value.shape == check[1] and value.dtype == check[2] and value.tobytes() == check[3]
        )
    if code == "s":
        return len(value) == len(check[1]) and all(map(operator.is_, value, check[1]))
    if code == "d":
        return (
            len(value) == len(check[1])
            and all(map(operator.is_, value, check[1]))
            and all(map(operator.is_, value.values(), check[2]))
        )
    return all(map(operator.is_, check[1](value), check[2]))


class Copier:
    """``to_jsonable`` that reuses the parts of an earlier copy of the same key.

    ``copy`` also says whether the value is *deeply frozen* (atoms, tuples, frozen dataclasses
    and frozen pydantic models of deeply frozen values, numeric arrays read-only all the way
    down (``pico_bt.core.frozen.is_frozen_array``), and objects logged by ``object``'s own
    repr, whose copy is their type's name): such a value cannot change without
    being replaced, so an object met again (same identity, same depth) reuses its copy without
    a look inside. A numpy array met again reuses its copy when its bytes are unchanged; a
    list, dict or non-frozen object of deeply frozen items, when it holds the same items.
    (Frozen models and read-only arrays are taken at their word: a behaviour that turned an
    array's write flag back on, or set a frozen model's field through ``object.__setattr__``,
    would not be seen; none does.) ``new`` collects the entries for the next copy of
    the key; ``old`` holds those of the last.
    """

    __slots__ = ("new", "old")

    def __init__(self, old: _Memo | None = None) -> None:
        self.old: _Memo = old if old is not None else {}
        self.new: _Memo = {}

    def copy(self, value: Any, depth: int) -> tuple[Any, bool]:
        t = type(value)
        kind = _KINDS.get(t)
        if kind is None:
            kind = _kind(t)
        if kind <= _NPSCALAR:  # atoms
            if kind == _ATOM:
                return value, True
            if kind == _FLOAT:
                return (value if _isfinite(value) else json_float(value)), True
            if kind == _STR:
                return (value if t is str and len(value) <= MAX_TEXT else value[:MAX_TEXT]), True
            if kind == _ENUM:
                return f"{t.__name__}.{value.name}", True
            return self.copy(value.item(), depth)[0], True
        hit = self.old.get(id(value))
        if hit is not None and hit[0] is value and hit[1] == depth:
            if hit[3] is None:
                self.new[id(value)] = hit
                return hit[2], True
            if _still(hit[3], value):
                self.new[id(value)] = hit
                return hit[2], False
        out: Any
        if kind == _ARRAY:
            if value.size <= MAX_INLINE_ITEMS:
                out = self.copy(value.tolist(), depth)[0]
            else:
                out = {
                    "__ndarray__": list(value.shape),
                    "dtype": str(value.dtype),
                    "digest": _digest(np.ascontiguousarray(value).tobytes()),
                }
            if not value.dtype.hasobject:  # (the bytes of an object array are pointers)
                if is_frozen_array(value):  # read-only all the way down: cannot change
                    self.new[id(value)] = (value, depth, out, None)
                    return out, True
                check: tuple[Any, ...] = ("a", value.shape, value.dtype, value.tobytes())
                self.new[id(value)] = (value, depth, out, check)
            return out, False
        if depth >= MAX_DEPTH:
            return {"__repr__": stable_repr(value)}, False
        frozen = True
        inner = depth + 1
        if kind == _SEQ:
            items = []
            for v in value:
                tv = type(v)  # (the common atoms inline: the same as ``copy`` gives)
                if tv is float:
                    items.append(v if _isfinite(v) else json_float(v))
                elif tv is int or (tv is str and len(v) <= MAX_TEXT) or v is None or tv is bool:
                    items.append(v)
                else:
                    c, f = self.copy(v, inner)
                    items.append(c)
                    frozen = frozen and f
            if len(items) <= MAX_INLINE_ITEMS:
                out = items
            else:
                whole = json.dumps(items, separators=(",", ":"))
                out = {"__len__": len(items), "head": items[:8], "digest": _digest(whole.encode())}
            if frozen and not isinstance(value, tuple):
                self.new[id(value)] = (value, depth, out, ("s", tuple(value)))
                return out, False
        elif kind == _DICT:
            entries = list(value.items())
            out = {}
            for k, v in entries[:MAX_INLINE_ITEMS]:
                c, f = self.copy(v, inner)
                out[str(k)] = c
                frozen = frozen and f
            if len(entries) > MAX_INLINE_ITEMS:
                rest = []
                for k, v in entries:
                    c, f = self.copy(v, inner)
                    rest.append([str(k), c])
                    frozen = frozen and f
                out["__len__"] = len(entries)
                out["__digest__"] = _digest(json.dumps(rest).encode())
            if frozen and all(type(k) is str for k in value):
                check = ("d", tuple(value), tuple(value.values()))
                self.new[id(value)] = (value, depth, out, check)
            return out, False
        elif kind == _OBJ:
            frozen_type, names, getter = _fields_of(t)
            out = {"__type__": t.__name__}
            for name, v in zip(names, getter(value), strict=True):
                tv = type(v)
                if tv is float:
                    out[name] = v if _isfinite(v) else json_float(v)
                elif tv is int or (tv is str and len(v) <= MAX_TEXT) or v is None or tv is bool:
                    out[name] = v
                else:
                    c, f = self.copy(v, inner)
                    out[name] = c
                    frozen = frozen and f
            if frozen and not frozen_type:
                self.new[id(value)] = (value, depth, out, ("o", getter, getter(value)))
                return out, False
            frozen = frozen and frozen_type
        elif t.__repr__ is _OBJECT_REPR:
            # object's own repr: the same text for every object of the type (the address
            # aside), so made once a type; the copy cannot change: deeply frozen for the log
            text = _DEFAULT_REPRS.get(t)
            if text is None:
                text = _DEFAULT_REPRS[t] = stable_repr(value)
            return {"__repr__": text}, True
        else:
            return {"__repr__": stable_repr(value)}, False
        if frozen:
            self.new[id(value)] = (value, depth, out, None)
        return out, frozen


def _json_default(o: Any) -> Any:
    raise TypeError(f"Object of type {type(o).__name__} is not JSON serializable")


# ``json.dumps(doc, separators=(",", ":"))`` without making an encoder per call (the C one,
# made once; no check for cycles: a record is a tree)
_c_encoder = getattr(json.encoder, "c_make_encoder", None)


if _c_encoder is not None:
    _encode = _c_encoder(
        None,
        _json_default,
        json.encoder.encode_basestring_ascii,
        None,
        ":",
        ",",
        False,
        False,
        True,
    )

    def json_text(doc: Any) -> str:
        return "".join(_encode(doc, 0))

else:  # pragma: no cover - CPython has the C encoder

    def json_text(doc: Any) -> str:
        return json.dumps(doc, separators=(",", ":"))


def changed_entries(last: Any, copy: Any) -> dict[str, Any] | None:
    """The entries of ``copy`` that differ from ``last`` when both are JSON objects with the
    same keys in the same order and not all of them differ (None: write ``copy`` whole).

    An entry differs when its value is not the same object and not equal (the comparisons
    run in C, over every entry)."""
    if type(last) is not dict or type(copy) is not dict or len(last) != len(copy):
        return None
    if list(last) != list(copy):
        return None
    old, new = last.values(), copy.values()
    differ = map(operator.and_, map(operator.is_not, old, new), map(operator.ne, old, new))
    patch = dict(compress(copy.items(), differ))
    return patch if len(patch) < len(copy) else None
