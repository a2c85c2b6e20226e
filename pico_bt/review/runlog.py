"""The run log: one file per run, streamed tick by tick, read back whole.

Written by ``RunLogWriter``, a runner observer (``MissionRunner.add_observer``) plus a
py_trees visitor (``BehaviourTree.add_visitor``) that sees every node as it is ticked, so a
child that its parent invalidates later in the same tick is still logged with what it did.
Nothing is recorded from inside behaviours. Read by ``read_run_log``.

The file
--------

``MAGIC`` (8 bytes), then one record per frame: ``<u32 text length><u32 blob length>
<u32 crc32 of both>``, the text chunk and the blob chunk. The text chunks are the successive
outputs of ONE zlib stream, the blob chunks of another (run-length strategy: it suits the
scans best and costs least), each flushed with ``Z_SYNC_FLUSH`` after every frame: a chunk
decompresses, given the ones before it, to exactly its frame's part, and the text stream
shares its window across ticks (node names, feedback texts and keys that repeat cost almost
nothing). Every record goes to the file in one unbuffered write as its tick ends, so a
crashed or killed run reads up to its last whole tick: the reader stops at the first short
or corrupt record and says so (``RunLog.truncated``).

A frame's text is ``<u8 kind>`` and a UTF-8 JSON object; its blob is binary (maybe empty).
Kinds: ``HEADER`` (first), ``TICK`` (one per tick), ``END`` (on a clean close).

The header (``LogHeader``): format and version, the tree file (as given and resolved, with
the SHA-256 of every file it includes), the map file, its walls, objects and start pose,
seed, profile, mission, tick rate, time limit, and the node table: per node its index
(preorder), name, type, kind, parent index, unique path (``pico_bt.trees.loader``), file
and line, whether it is a safety decorator, and its status before the first tick.

A tick (``TickRecord``; JSON keys in brackets, absent when empty):

* ``[k]`` tick number, ``[t]`` IO time (s);
* ``[v]`` the nodes ticked, in the order py_trees visited them;
* ``[s]``, ``[f]``: status and feedback message of every node as it was *during* the tick
  (a ticked node: at its visit; any other: at the end of the tick), stored as changes
  against the previous tick (``[[node, "S"|"F"|"R"|"I"], ...]``, ``[[node, text], ...]``);
  ``[e]``: ticked nodes whose status at the end of the tick differs from that (invalidated
  by a parent after their visit);
* ``[bb]``, ``[bbp]``, ``[bbx]``: blackboard keys changed and removed since the previous
  tick; the sensor keys the IO section holds are skipped (``SKIPPED_KEYS``). A changed key's
  JSON-able copy (``to_jsonable``) goes whole in ``bb``, or, when it is a JSON object with
  the same keys in the same order as the key's last copy, as a patch in ``bbp``: only the
  entries that differ (``{"/world_model": {"pose": {...}}}``: the copy is the last one
  updated with them). ``TickRecord.blackboard`` holds whole copies either way;
* ``[o]``, ``[ef]``: odometry ``[x, y, a, timestamp]`` and control effort
  ``[x, y, th, timestamp]``, present only on the ticks a NEW message arrived;
  ``[sc]``: the new scan's encoding, beam count and ``[range_min, range_max, angle_min,
  angle_max, angle_increment, timestamp]``, its ranges in the blob (``encode_ranges``);
* ``[c]`` the command sent ``[vx, vy, va, blind_reverse]``; ``[p]`` the true pose (simulator);
* ``[ev]`` events: ``speech``, ``contact``, ``safety`` (a safety decorator took over or
  released: it was ticked without ticking its child), ``phase`` (``/phase`` changed).

Sizes (``bench/bench_runlog.py``): scans quantised to whole millimetres are stored as
uint16 mm, delta-coded beam to beam, zig-zagged and byte-shuffled (the high bytes of small
deltas are all zero) before zlib: about 0.7-0.85 kB a scan; the text stream (zlib level 1)
adds about 0.25-0.35 kB a tick (about 1.2 kB a tick in all on the hospital, 7 MB for 10 min).
Floats go as JSON ``repr``, which reads back bit for bit, so input replay
(``pico_bt.review.replay``) feeds the tree exactly what it saw.

Cost (``bench/bench_runlog.py`` measures it on the escape room and the hospital): per tick
the recorder reads every node's status and feedback (a C-level pass over the tree), the
visitor's capture of the ticked ones, and the blackboard, copying again only what may have
changed: a key still holding the same deeply frozen object is skipped, and a new copy reuses
the copies of the parts met again (``_Copier``), so a new world model that differs from the
last in its pose costs a pose. Version 1 (whole copies only) is no longer read.
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import json
import math
import operator
import struct
import zlib
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from itertools import compress
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any
from uuid import UUID

import numpy as np
import numpy.typing as npt
import py_trees
from py_trees.behaviour import Behaviour
from py_trees.common import Status
from pydantic import BaseModel, ConfigDict, ValidationError

from pico_bt.core import keys
from pico_bt.core.io import Command, ControlEffort, LaserData, OdometryData
from pico_bt.core.problems import InputError, Problem

if TYPE_CHECKING:
    from pico_bt.runtime.runner import MissionRunner, TickInfo
    from pico_bt.trees.loader import LoadedTree, NodeSource
    from pico_bt.worlds.maps import WorldMap

FORMAT = "pico-bt/run-log"
VERSION = 2  # 2: blackboard patches (``bbp``)
MAGIC = b"PBLOG\x00\x01\n"
LOG_NAME = "run.pblog"  # what ``pico-bt run`` writes in its output folder

HEADER, TICK, END = 1, 2, 3
_RECORD = struct.Struct("<III")  # text chunk length, blob chunk length, crc32 of both
ZLIB_LEVEL = 1  # of the text stream (JSON): half the time of level 6, ~15 % bigger

STATUS_CODE: dict[Status, str] = {
    Status.SUCCESS: "S",
    Status.FAILURE: "F",
    Status.RUNNING: "R",
    Status.INVALID: "I",
}
CODE_STATUS: dict[str, Status] = {v: k for k, v in STATUS_CODE.items()}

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

SCAN_MM = "mm16d"  # uint16 millimetres, delta-coded, zig-zagged, byte-shuffled
SCAN_F32 = "f32"  # float32, byte-shuffled (exact when the ranges are float32 values)
SCAN_F64 = "f64"  # float64, byte-shuffled (always exact)
MM_PER_M = 1000.0


# --- JSON copies of blackboard values ---------------------------------------------------


_isfinite = math.isfinite


def _float(x: float) -> float | str:
    return x if math.isfinite(x) else ("nan" if math.isnan(x) else ("inf" if x > 0 else "-inf"))


def _digest(data: bytes) -> str:
    return f"{zlib.crc32(data):08x}"


def to_jsonable(value: Any, depth: int = 0) -> Any:
    """A JSON-able copy of a blackboard value (non-finite floats as ``"nan"``/``"inf"``).

    Dataclasses and pydantic models become dicts with their type under ``"__type__"``,
    enums ``"Type.NAME"``, numpy arrays lists (or, past ``MAX_INLINE_ITEMS``, their shape,
    dtype and a digest), anything else its ``repr``.
    """
    return _Copier().copy(value, depth)[0]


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


_Fields = tuple[bool, tuple[str, ...], Callable[[Any], tuple[Any, ...]]]
_FIELDS: dict[type, _Fields] = {}  # dataclass or model type -> frozen, field names, getter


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


class _Copier:
    """``to_jsonable`` that reuses the parts of an earlier copy of the same key.

    ``copy`` also says whether the value is *deeply frozen* (atoms, tuples, frozen dataclasses
    and frozen pydantic models of deeply frozen values): such a value cannot change without
    being replaced, so an object met again (same identity, same depth) reuses its copy without
    a look inside. A numpy array met again reuses its copy when its bytes are unchanged; a
    list, dict or non-frozen object of deeply frozen items, when it holds the same items.
    (Frozen models are taken at their word: a behaviour that mutated an array inside one in
    place would not be seen; none does.) ``new`` collects the entries for the next copy of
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
                return (value if _isfinite(value) else _float(value)), True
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
                check: tuple[Any, ...] = ("a", value.shape, value.dtype, value.tobytes())
                self.new[id(value)] = (value, depth, out, check)
            return out, False
        if depth >= MAX_DEPTH:
            return {"__repr__": repr(value)[:MAX_TEXT]}, False
        frozen = True
        inner = depth + 1
        if kind == _SEQ:
            items = []
            for v in value:
                tv = type(v)  # (the common atoms inline: the same as ``copy`` gives)
                if tv is float:
                    items.append(v if _isfinite(v) else _float(v))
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
                    out[name] = v if _isfinite(v) else _float(v)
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
        else:
            return {"__repr__": repr(value)[:MAX_TEXT]}, False
        if frozen:
            self.new[id(value)] = (value, depth, out, None)
        return out, frozen


# --- scans ----------------------------------------------------------------------------


def _shuffle(raw: bytes, width: int) -> bytes:
    """Byte-plane shuffle: all first bytes, then all second bytes, ..."""
    return np.frombuffer(raw, dtype=np.uint8).reshape(-1, width).T.tobytes()


def _unshuffle(data: bytes, width: int) -> bytes:
    return np.frombuffer(data, dtype=np.uint8).reshape(width, -1).T.tobytes()


_U2, _I2 = np.dtype("<u2"), np.dtype("<i2")


def encode_ranges(ranges: npt.NDArray[np.float64]) -> tuple[str, bytes]:
    """The ranges as bytes, losslessly: ``(encoding, data)``.

    Whole millimetres (``mm / 1000`` gives back the very same floats, all in
    ``0..65.535`` m) go as uint16 mm, delta-coded beam to beam; otherwise float32 when that
    is exact, else float64.
    """
    r = np.ascontiguousarray(ranges, dtype=np.float64)
    n = len(r)
    if n == 0:
        return SCAN_MM, b""
    mm = r * MM_PER_M
    np.rint(mm, out=mm)
    # (NaN and inf fail the range test: min/max of them compare false)
    if mm.min() >= 0.0 and mm.max() <= 65535.0:
        m16 = mm.astype(_U2)
        # bit for bit (so -0.0 is not taken for 0.0)
        if np.divide(m16, MM_PER_M).tobytes() == r.tobytes():
            d = m16.view(_I2)
            delta = np.empty(n, dtype=_I2)
            delta[0] = d[0]
            np.subtract(d[1:], d[:-1], out=delta[1:])  # wraps mod 2^16
            zig = (delta << 1) ^ (delta >> 15)  # zig-zag: small magnitudes, small numbers
            return SCAN_MM, zig.view(np.uint8).reshape(n, 2).T.tobytes()
    f32 = r.astype(np.float32)
    if np.array_equal(f32.astype(np.float64), r, equal_nan=True):
        return SCAN_F32, _shuffle(f32.astype("<f4").tobytes(), 4)
    return SCAN_F64, _shuffle(r.astype("<f8").tobytes(), 8)


def decode_ranges(encoding: str, data: bytes, n: int) -> npt.NDArray[np.float64]:
    """Inverse of ``encode_ranges``."""
    if encoding == SCAN_MM:
        zig = np.frombuffer(_unshuffle(data, 2), dtype="<u2").astype(np.uint16)
        delta = (zig >> 1).view(np.int16) ^ -(zig & 1).view(np.int16)
        mm = np.cumsum(delta.view(np.uint16), dtype=np.uint16)  # mod 2^16, as encoded
        out = mm.astype(np.float64) / MM_PER_M
    elif encoding == SCAN_F32:
        out = np.frombuffer(_unshuffle(data, 4), dtype="<f4").astype(np.float64)
    elif encoding == SCAN_F64:
        out = np.frombuffer(_unshuffle(data, 8), dtype="<f8").astype(np.float64)
    else:
        raise ValueError(f"unknown scan encoding {encoding!r}")
    if len(out) != n:
        raise ValueError(f"scan has {len(out)} beams, header says {n}")
    return out


def scan_bytes_per_beam(encoding: str) -> int:
    return {SCAN_MM: 2, SCAN_F32: 4, SCAN_F64: 8}[encoding]


# --- the node table -------------------------------------------------------------------


@dataclass(frozen=True)
class NodeInfo:
    """One node of the logged tree (``index`` is its place in preorder)."""

    index: int
    name: str
    type: str
    kind: str
    parent: int | None
    path: str
    is_safety: bool = False
    file: str | None = None
    line: int | None = None
    memory: bool | None = None  # composites: Sequence/Selector with memory

    def as_json(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def _preorder(root: Behaviour) -> list[tuple[Behaviour | None, Behaviour]]:
    out: list[tuple[Behaviour | None, Behaviour]] = []
    stack: list[tuple[Behaviour | None, Behaviour]] = [(None, root)]
    while stack:
        parent, node = stack.pop()
        out.append((parent, node))
        stack.extend((node, c) for c in reversed(node.children))
    return out


def _kind_of(node: Behaviour) -> str:
    kind = getattr(type(node), "KIND", None)
    if isinstance(kind, str):
        return kind
    if isinstance(node, py_trees.composites.Composite):
        return "composite"
    if isinstance(node, py_trees.decorators.Decorator):
        return "decorator"
    return "action"


def node_table(root: Behaviour, sources: Mapping[UUID, NodeSource] | None = None) -> list[NodeInfo]:
    """The tree's nodes in preorder; paths, types and kinds from the loader when given,
    else made up from the names (``root/Name/children[i]/Child``)."""
    sources = sources or {}
    pairs = _preorder(root)
    index = {node.id: i for i, (_, node) in enumerate(pairs)}
    made_up: dict[UUID, str] = {}
    table: list[NodeInfo] = []
    for i, (parent, node) in enumerate(pairs):
        src = sources.get(node.id)
        if src is not None:
            path, type_name, kind, safety = src.path, src.type_name, str(src.kind), src.is_safety
            file, line = str(src.file), src.line
        else:
            if parent is None:
                path = f"root/{node.name}"
            else:
                k = parent.children.index(node)
                path = f"{made_up[parent.id]}/children[{k}]/{node.name}"
            type_name, kind, file, line = type(node).__name__, _kind_of(node), None, None
            safety = kind == "decorator" and node.name.startswith("Safety: ")
        made_up[node.id] = path
        memory = getattr(node, "memory", None)
        table.append(
            NodeInfo(
                index=i,
                name=node.name,
                type=type_name,
                kind=kind,
                parent=None if parent is None else index[parent.id],
                path=path,
                is_safety=safety,
                file=file,
                line=line,
                memory=memory if isinstance(memory, bool) else None,
            )
        )
    return table


# --- records ----------------------------------------------------------------------------


@dataclass
class TickRecord:
    """One tick as logged, with every node's status and feedback in full."""

    tick: int
    time: float
    ticked: tuple[int, ...]  # node indices in visiting order
    statuses: tuple[Status, ...]  # per node, during the tick
    feedback: tuple[str, ...]  # per node, during the tick
    ended: dict[int, Status] = field(default_factory=dict)  # ticked, then changed this tick
    blackboard: dict[str, Any] = field(default_factory=dict)  # changed keys: JSON-able copies
    removed: tuple[str, ...] = ()  # blackboard keys gone since the last tick
    laser: LaserData | None = None  # only when new this tick
    odometry: OdometryData | None = None  # only when new this tick
    effort: ControlEffort | None = None  # only when new this tick
    command: Command = field(default_factory=Command)  # what was sent to the base
    pose: tuple[float, float, float] | None = None  # true pose (simulator)
    events: tuple[dict[str, Any], ...] = ()

    def status_of(self, node: int) -> Status:
        return self.statuses[node]


class _HeaderModel(BaseModel):
    """The header's required fields (others are kept in ``LogHeader.raw``)."""

    model_config = ConfigDict(extra="allow")

    format: str
    version: int
    tree: str
    nodes: list[dict[str, Any]]
    initial_statuses: str
    initial_feedback: list[str]


@dataclass
class LogHeader:
    """The first record: what ran, where, and the node table."""

    raw: dict[str, Any]
    nodes: tuple[NodeInfo, ...]
    initial_statuses: tuple[Status, ...]
    initial_feedback: tuple[str, ...]

    @property
    def version(self) -> int:
        return int(self.raw["version"])

    @property
    def tree(self) -> str:
        return str(self.raw["tree"])

    @property
    def tree_resolved(self) -> str | None:
        v = self.raw.get("tree_resolved")
        return str(v) if v else None

    @property
    def seed(self) -> int:
        return int(self.raw.get("seed", 0))

    @property
    def tick_hz(self) -> float | None:
        v = self.raw.get("tick_hz")
        return float(v) if v is not None else None

    @property
    def time_limit_s(self) -> float | None:
        v = self.raw.get("time_limit_s")
        return float(v) if v is not None else None

    @property
    def walls(self) -> npt.NDArray[np.float64]:
        return np.asarray(self.raw.get("walls", []), dtype=float).reshape(-1, 4)

    @property
    def start(self) -> tuple[float, float, float] | None:
        s = self.raw.get("start")
        return (float(s[0]), float(s[1]), float(s[2])) if s else None

    def node_index(self) -> dict[str, int]:
        return {n.path: n.index for n in self.nodes}


@dataclass
class RunLog:
    """A run log as read back: header, ticks in order, and how the file ended."""

    path: Path
    header: LogHeader
    ticks: list[TickRecord]
    end: dict[str, Any] | None  # the END record (None: the run did not close the log)
    truncated: bool  # the file ends in a partial or corrupt record

    @property
    def nodes(self) -> tuple[NodeInfo, ...]:
        return self.header.nodes

    def position(self, tick: int) -> int:
        """The list position of tick number ``tick`` (ticks are numbered from 0 on)."""
        if self.ticks and 0 <= tick - self.ticks[0].tick < len(self.ticks):
            pos = tick - self.ticks[0].tick
            if self.ticks[pos].tick == tick:
                return pos
        for i, rec in enumerate(self.ticks):
            if rec.tick == tick:
                return i
        raise KeyError(tick)

    def blackboard_at(self, pos: int) -> dict[str, Any]:
        """The blackboard (JSON copies, sensor keys skipped) after the tick at ``pos``."""
        board: dict[str, Any] = dict(self.header.raw.get("initial_blackboard", {}))
        for rec in self.ticks[: pos + 1]:
            board.update(rec.blackboard)
            for k in rec.removed:
                board.pop(k, None)
        return board

    def last_laser(self, pos: int) -> LaserData | None:
        """The newest scan at the tick at ``pos`` (kept from earlier ticks)."""
        for rec in reversed(self.ticks[: pos + 1]):
            if rec.laser is not None:
                return rec.laser
        return None

    def last_odometry(self, pos: int) -> OdometryData | None:
        for rec in reversed(self.ticks[: pos + 1]):
            if rec.odometry is not None:
                return rec.odometry
        return None


# --- writing ----------------------------------------------------------------------------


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

    def _json_text(doc: Any) -> str:
        return "".join(_encode(doc, 0))

else:  # pragma: no cover - CPython has the C encoder

    def _json_text(doc: Any) -> str:
        return json.dumps(doc, separators=(",", ":"))


def _patch(last: Any, copy: Any) -> dict[str, Any] | None:
    """The entries of ``copy`` that differ from ``last`` when both are JSON objects with the
    same keys in the same order and not all of them differ (None: write ``copy`` whole)."""
    if type(last) is not dict or type(copy) is not dict or len(last) != len(copy):
        return None
    patch: dict[str, Any] = {}
    for (k0, v0), (k1, v1) in zip(last.items(), copy.items(), strict=True):
        if k0 != k1:
            return None
        if v0 is not v1 and v0 != v1:
            patch[k1] = v1
    return patch if len(patch) < len(copy) else None


def _command_json(c: Command) -> list[Any]:
    return [c.vx, c.vy, c.va, bool(c.blind_reverse)]


def _file_digest(path: Path) -> str | None:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return None


def run_header(
    *,
    tree: str | Path,
    loaded: LoadedTree | None = None,
    world: WorldMap | None = None,
    map_path: str | Path | None = None,
    seed: int = 0,
    profile: str = "",
    mission: str | None = None,
    tick_hz: float | None = None,
    time_limit_s: float | None = None,
) -> dict[str, Any]:
    """The header fields of a run (the writer adds the node table and initial state)."""
    tree_path = Path(tree)
    out: dict[str, Any] = {
        "tree": str(tree),
        "tree_resolved": str(tree_path.resolve()),
        "map": str(map_path) if map_path is not None else None,
        "seed": int(seed),
        "profile": profile,
        "mission": mission,
        "tick_hz": tick_hz,
        "time_limit_s": time_limit_s,
    }
    if loaded is not None:
        out["description"] = loaded.description
        out["files"] = [
            {"path": str(f.path), "sha256": _file_digest(Path(f.path))} for f in loaded.files
        ]
    if world is not None:
        out["map_name"] = world.name
        out["walls"] = np.asarray(world.walls, dtype=float).reshape(-1, 4).tolist()
        out["object_segments"] = world.object_segments().tolist()
        out["object_circles"] = world.object_circles().tolist()
        out["start"] = [world.start.x, world.start.y, world.start.yaw]
    return out


class _Capture(py_trees.visitors.VisitorBase):
    """Status and feedback of each node at its visit, and the visiting order.

    ``index`` maps ``id(node)`` to the node's place in preorder (the recorder holds the
    nodes, so their ids stay theirs)."""

    def __init__(self, index: Mapping[int, int]) -> None:
        super().__init__(full=False)
        self.index = index
        self.order: list[int] = []
        self.seen: dict[int, tuple[Status, str]] = {}

    def initialise(self) -> None:
        self.order = []
        self.seen = {}

    def run(self, behaviour: Behaviour) -> None:
        i = self.index.get(id(behaviour))
        if i is None:
            return
        seen = self.seen
        if i not in seen:
            self.order.append(i)
        seen[i] = (behaviour.status, behaviour.feedback_message)


_STATUS_OF = operator.attrgetter("status")
_FEEDBACK_OF = operator.attrgetter("feedback_message")


class TickRecorder:
    """Builds a ``TickRecord`` after every tick of a tree: its visitor sees each node as it
    is ticked; ``record`` reads the rest (the tree now, the blackboard, the IO accessors).

    ``pose``: the simulator's true pose now; ``speech``: the IO's spoken lines so far
    (``(time, text)``); ``contacts``: its contact events so far (objects with ``time``,
    ``x``, ``y``, ``label``, ``parking``). Each is read after every tick and only what is
    new is kept.
    """

    def __init__(
        self,
        root: Behaviour,
        *,
        sources: Mapping[UUID, NodeSource] | None = None,
        pose: Callable[[], Sequence[float]] | None = None,
        speech: Callable[[], Sequence[tuple[float, str]]] | None = None,
        contacts: Callable[[], Sequence[Any]] | None = None,
    ) -> None:
        self.root = root
        self.table = node_table(root, sources)
        self.nodes = [node for _, node in _preorder(root)]
        self.index = {node.id: i for i, node in enumerate(self.nodes)}
        self.child_of_safety = {
            n.index: self.index[self.nodes[n.index].children[0].id]
            for n in self.table
            if n.is_safety and self.nodes[n.index].children
        }
        self.capture = _Capture({id(node): i for i, node in enumerate(self.nodes)})
        self.pose = pose
        self.speech = speech
        self.contacts = contacts
        self._speech_seen = 0
        self._contacts_seen = 0
        # per blackboard key: [the object last copied, whether it is deeply frozen, its JSON
        # copy as last seen, the memo of that copy (``_Copier``)]
        self._board: dict[str, list[Any]] = {}
        self._safety_nodes = frozenset(self.child_of_safety)
        self._safety_active: set[int] = set()  # the safety decorators on at the last tick
        self._last_odom: OdometryData | None = None
        self._last_effort: ControlEffort | None = None
        self.initial_statuses = tuple(n.status for n in self.nodes)
        self.initial_feedback = tuple(n.feedback_message for n in self.nodes)
        self.initial_blackboard = self.board_changes()[0]

    def attach(self, tree: py_trees.trees.BehaviourTree) -> None:
        tree.add_visitor(self.capture)

    def from_info(self, info: TickInfo) -> TickRecord:
        """The record of the tick ``info`` describes (call it right after the tick)."""
        snap = info.snapshot
        odom = snap.odometry if snap.odometry is not self._last_odom else None
        effort = snap.effort if snap.effort is not self._last_effort else None
        self._last_odom, self._last_effort = snap.odometry, snap.effort
        return self.record(
            tick=info.tick,
            time=info.time,
            laser=snap.laser if snap.new_laser else None,
            odometry=odom,
            effort=effort,
            command=info.command,
        )

    def record(
        self,
        *,
        tick: int,
        time: float,
        laser: LaserData | None,
        odometry: OdometryData | None,
        effort: ControlEffort | None,
        command: Command,
    ) -> TickRecord:
        """The record of the tick just ended, from the visitor's capture and the tree now."""
        seen = self.capture.seen
        # every node as it is now, then the ticked ones as they were at their visit
        statuses: list[Status] = list(map(_STATUS_OF, self.nodes))
        feedback: list[str] = list(map(_FEEDBACK_OF, self.nodes))
        ended: dict[int, Status] = {}
        for i, (status, message) in seen.items():
            if statuses[i] is not status:
                ended[i] = statuses[i]
                statuses[i] = status
            feedback[i] = message
        changed, removed = self.board_changes()
        events: list[dict[str, Any]] = []
        if keys.PHASE in changed:
            events.append({"kind": "phase", "phase": changed[keys.PHASE]})
        # a safety decorator is on when ticked, RUNNING, without ticking its child: only those
        # ticked or on at the last tick can change
        candidates = self._safety_nodes & seen.keys()
        if self._safety_active:
            candidates |= self._safety_active
        for i in sorted(candidates):
            on = i in seen and self.child_of_safety[i] not in seen and seen[i][0] == Status.RUNNING
            if on != (i in self._safety_active):
                if on:
                    self._safety_active.add(i)
                else:
                    self._safety_active.discard(i)
                message = seen[i][1] if on else ""
                events.append({"kind": "safety", "node": i, "active": on, "message": message})
        if self.speech is not None:
            lines = self.speech()
            for t, text in lines[self._speech_seen :]:
                events.append({"kind": "speech", "time": float(t), "text": str(text)})
            self._speech_seen = len(lines)
        if self.contacts is not None:
            contacts = self.contacts()
            for c in contacts[self._contacts_seen :]:
                events.append(
                    {
                        "kind": "contact",
                        "time": float(getattr(c, "time", time)),
                        "x": float(getattr(c, "x", math.nan)),
                        "y": float(getattr(c, "y", math.nan)),
                        "label": str(getattr(c, "label", "")),
                        "parking": bool(getattr(c, "parking", False)),
                    }
                )
            self._contacts_seen = len(contacts)
        pose = None
        if self.pose is not None:
            p = self.pose()
            pose = (float(p[0]), float(p[1]), float(p[2]))
        return TickRecord(
            tick=tick,
            time=float(time),
            ticked=tuple(self.capture.order),
            statuses=tuple(statuses),
            feedback=tuple(feedback),
            ended=ended,
            blackboard=changed,
            removed=removed,
            laser=laser,
            odometry=odometry,
            effort=effort,
            command=command,
            pose=pose,
            events=tuple(events),
        )

    def board_changes(self) -> tuple[dict[str, Any], tuple[str, ...]]:
        """Blackboard keys changed (JSON copies) and removed since the last call.

        A key still holding the same deeply frozen object is not looked at; any other is
        copied again, reusing the unchanged parts of its last copy (``_Copier``), and
        compared with it (``==``, as before: a value replaced by an equal one of another
        type, 1 by 1.0 or 0.0 by -0.0, is no change)."""
        storage = py_trees.blackboard.Blackboard.storage
        board = self._board
        changed: dict[str, Any] = {}
        present = 0
        for key, value in storage.items():
            state = board.get(key)
            if state is None:
                if key in SKIPPED_KEYS:
                    continue
                copier = _Copier()
                copy, is_frozen = copier.copy(value, 0)
                board[key] = [value, is_frozen, copy, copier.new]
                changed[key] = copy
                present += 1
                continue
            present += 1
            if state[0] is value:
                if state[1]:
                    continue
                # the same array, list, dict or object: unchanged if its memo entry holds
                hit = state[3].get(id(value))
                if (
                    hit is not None
                    and hit[0] is value
                    and hit[1] == 0
                    and hit[3] is not None
                    and _still(hit[3], value)
                ):
                    continue
            copier = _Copier(state[3])
            copy, is_frozen = copier.copy(value, 0)
            state[0], state[1] = value, is_frozen
            last = state[2]
            if last is copy:  # the whole copy reused: unchanged, and so is its memo
                continue
            state[3] = copier.new
            if last != copy:
                state[2] = copy
                changed[key] = copy
        removed: tuple[str, ...] = ()
        if present != len(board):
            removed = tuple(k for k in board if k not in storage)
            for k in removed:
                del board[k]
        return changed, removed


class RunLogWriter:
    """Streams a run log: attach it to a runner, close it when the run ends.

    ``sources``, ``pose``, ``speech``, ``contacts``: as for ``TickRecorder``; ``header``:
    the run's fields (``run_header``). ``keep=True`` also keeps the records written in
    ``records`` (tests).
    """

    def __init__(
        self,
        path: str | Path,
        root: Behaviour,
        *,
        sources: Mapping[UUID, NodeSource] | None = None,
        header: Mapping[str, Any] | None = None,
        pose: Callable[[], Sequence[float]] | None = None,
        speech: Callable[[], Sequence[tuple[float, str]]] | None = None,
        contacts: Callable[[], Sequence[Any]] | None = None,
        keep: bool = False,
        level: int = ZLIB_LEVEL,
    ) -> None:
        self.path = Path(path)
        self.recorder = TickRecorder(
            root, sources=sources, pose=pose, speech=speech, contacts=contacts
        )
        self.keep = keep
        self.records: list[TickRecord] = []
        rec = self.recorder
        self._statuses = rec.initial_statuses
        self._feedback = rec.initial_feedback
        self._written: dict[str, Any] = dict(rec.initial_blackboard)  # the reader's blackboard
        self._zt = zlib.compressobj(level)
        self._zb = zlib.compressobj(level, zlib.DEFLATED, 15, 9, zlib.Z_RLE)
        self._closed = False
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # unbuffered: each record is one write(2), in the file when the tick ends
        self._file: IO[bytes] = open(self.path, "wb", buffering=0)  # noqa: SIM115
        self._file.write(MAGIC)
        head = {
            "format": FORMAT,
            "version": VERSION,
            "tree": "",
            **dict(header or {}),
            "nodes": [n.as_json() for n in rec.table],
            "initial_statuses": "".join(STATUS_CODE[s] for s in rec.initial_statuses),
            "initial_feedback": list(rec.initial_feedback),
            "initial_blackboard": rec.initial_blackboard,
        }
        self._frame(HEADER, head)

    # -- wiring ------------------------------------------------------------------------

    @classmethod
    def attached(cls, path: str | Path, runner: MissionRunner, **kwargs: Any) -> RunLogWriter:
        """A writer for ``runner``'s tree, added as its visitor and observer."""
        writer = cls(path, runner.tree.root, **kwargs)
        writer.attach(runner)
        return writer

    def attach(self, runner: MissionRunner) -> None:
        self.recorder.attach(runner.tree)
        runner.add_observer(self)

    def __call__(self, info: TickInfo) -> None:
        """The runner observer: log the tick that just ended."""
        self.write_tick(self.recorder.from_info(info))

    # -- encoding -----------------------------------------------------------------------

    def write_tick(self, rec: TickRecord) -> None:
        """Append one tick (diffs against the last one written) and flush it to the file."""
        doc: dict[str, Any] = {"k": rec.tick, "t": rec.time}
        if rec.ticked:
            doc["v"] = rec.ticked
        statuses, feedback = rec.statuses, rec.feedback
        n = len(statuses)
        if len(self._statuses) != n or len(feedback) != n or len(self._feedback) != n:
            raise ValueError(f"tick {rec.tick}: statuses or feedback of the wrong length")
        if statuses != self._statuses:  # (the loops run in C: a tree has hundreds of nodes)
            changed = compress(range(n), map(operator.is_not, statuses, self._statuses))
            doc["s"] = [[i, STATUS_CODE[statuses[i]]] for i in changed]
        if feedback != self._feedback:
            changed = compress(range(n), map(operator.ne, feedback, self._feedback))
            doc["f"] = [[i, feedback[i]] for i in changed]
        self._statuses, self._feedback = statuses, feedback
        if rec.ended:
            doc["e"] = [[i, STATUS_CODE[st]] for i, st in sorted(rec.ended.items())]
        if rec.blackboard:
            written = self._written
            whole: dict[str, Any] = {}
            patches: dict[str, dict[str, Any]] = {}
            for key, copy in rec.blackboard.items():
                patch = _patch(written.get(key), copy)
                if patch is None:
                    whole[key] = copy
                elif patch:
                    patches[key] = patch
                written[key] = copy
            if whole:
                doc["bb"] = whole
            if patches:
                doc["bbp"] = patches
        if rec.removed:
            doc["bbx"] = rec.removed
            for key in rec.removed:
                self._written.pop(key, None)
        if rec.odometry is not None:
            o = rec.odometry
            doc["o"] = [o.x, o.y, o.a, o.timestamp]
        if rec.effort is not None:
            e = rec.effort
            doc["ef"] = [e.x, e.y, e.th, e.timestamp]
        blob = b""
        if rec.laser is not None:
            las = rec.laser
            enc, blob = encode_ranges(las.ranges)
            doc["sc"] = {
                "enc": enc,
                "n": len(las.ranges),
                "m": [
                    las.range_min,
                    las.range_max,
                    las.angle_min,
                    las.angle_max,
                    las.angle_increment,
                    las.timestamp,
                ],
            }
        doc["c"] = _command_json(rec.command)
        if rec.pose is not None:
            doc["p"] = rec.pose
        if rec.events:
            doc["ev"] = rec.events
        self._frame(TICK, doc, blob)
        if self.keep:
            self.records.append(rec)

    def _frame(self, kind: int, doc: Mapping[str, Any], blob: bytes = b"") -> None:
        if self._closed:
            raise ValueError(f"run log {self.path} is closed")
        text = bytes((kind,)) + _json_text(doc).encode()
        tchunk = self._zt.compress(text) + self._zt.flush(zlib.Z_SYNC_FLUSH)
        bchunk = self._zb.compress(blob) + self._zb.flush(zlib.Z_SYNC_FLUSH) if blob else b""
        crc = zlib.crc32(bchunk, zlib.crc32(tchunk))
        self._file.write(_RECORD.pack(len(tchunk), len(bchunk), crc) + tchunk + bchunk)

    def close(self, end: Mapping[str, Any] | None = None) -> None:
        """Close the log; with ``end`` (e.g. the result) after an END record saying the run
        ended cleanly. Without it the log reads as a run that stopped (``RunLog.end`` None).
        Idempotent."""
        if self._closed:
            return
        try:
            if end is not None:
                self._frame(END, dict(end))
        finally:
            self._closed = True
            self._file.close()

    def __enter__(self) -> RunLogWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# --- reading ----------------------------------------------------------------------------


def _problem(path: Path, message: str) -> InputError:
    return InputError([Problem(str(path), None, "", message)])


def _frames(data: bytes) -> tuple[list[tuple[int, dict[str, Any], bytes]], bool]:
    """The whole frames in ``data`` (after the magic), and whether the file was cut short."""
    zt, zb = zlib.decompressobj(), zlib.decompressobj()
    frames: list[tuple[int, dict[str, Any], bytes]] = []
    pos = len(MAGIC)
    while pos < len(data):
        if pos + _RECORD.size > len(data):
            return frames, True
        tlen, blen, crc = _RECORD.unpack_from(data, pos)
        start = pos + _RECORD.size
        tchunk = data[start : start + tlen]
        bchunk = data[start + tlen : start + tlen + blen]
        if (
            len(tchunk) < tlen
            or len(bchunk) < blen
            or zlib.crc32(bchunk, zlib.crc32(tchunk)) != crc
        ):
            return frames, True
        pos = start + tlen + blen
        try:
            text = zt.decompress(tchunk)
            blob = zb.decompress(bchunk) if bchunk else b""
            doc = json.loads(text[1:])
        except (zlib.error, ValueError):
            return frames, True
        frames.append((text[0], doc, blob))
    return frames, False


def _header(path: Path, doc: dict[str, Any]) -> LogHeader:
    if doc.get("format") != FORMAT:
        raise _problem(path, f"not a pico-bt run log (format {doc.get('format')!r})")
    if doc.get("version") != VERSION:
        raise _problem(
            path, f"run log version {doc.get('version')} is not supported (this reads {VERSION})"
        )
    try:
        model = _HeaderModel.model_validate(doc)
    except ValidationError as exc:
        raise InputError(
            [
                Problem(str(path), None, f"header.{'.'.join(map(str, e['loc']))}", e["msg"])
                for e in exc.errors()
            ]
        ) from exc
    nodes = tuple(NodeInfo(**n) for n in model.nodes)
    return LogHeader(
        raw=doc,
        nodes=nodes,
        initial_statuses=tuple(CODE_STATUS[c] for c in model.initial_statuses),
        initial_feedback=tuple(model.initial_feedback),
    )


class _Damaged(Exception):
    """A record that does not fit the ones before it."""


def _tick(
    doc: dict[str, Any],
    blob: bytes,
    prev_s: list[Status],
    prev_f: list[str],
    board: dict[str, Any],
) -> TickRecord:
    """A tick from its frame, given the statuses, feedback and blackboard before it (which it
    updates)."""
    for i, code in doc.get("s", ()):
        prev_s[i] = CODE_STATUS[code]
    for i, text in doc.get("f", ()):
        prev_f[i] = text
    changed: dict[str, Any] = dict(doc.get("bb", {}))
    for key, patch in doc.get("bbp", {}).items():
        last = board.get(key)
        if not isinstance(last, dict):
            raise _Damaged(f"a patch of {key!r}, which holds no JSON object")
        changed[key] = {**last, **patch}
    removed = tuple(doc.get("bbx", ()))
    board.update(changed)
    for key in removed:
        board.pop(key, None)
    laser = None
    if "sc" in doc:
        sc = doc["sc"]
        rmin, rmax, amin, amax, ainc, ts = sc["m"]
        laser = LaserData(rmin, rmax, amin, amax, ainc, decode_ranges(sc["enc"], blob, sc["n"]), ts)
    odom = OdometryData(*doc["o"]) if "o" in doc else None
    effort = ControlEffort(*doc["ef"]) if "ef" in doc else None
    c = doc.get("c", [0.0, 0.0, 0.0, False])
    pose = doc.get("p")
    return TickRecord(
        tick=int(doc["k"]),
        time=float(doc["t"]),
        ticked=tuple(doc.get("v", ())),
        statuses=tuple(prev_s),
        feedback=tuple(prev_f),
        ended={int(i): CODE_STATUS[code] for i, code in doc.get("e", ())},
        blackboard=changed,
        removed=removed,
        laser=laser,
        odometry=odom,
        effort=effort,
        command=Command(float(c[0]), float(c[1]), float(c[2]), bool(c[3])),
        pose=(float(pose[0]), float(pose[1]), float(pose[2])) if pose else None,
        events=tuple(doc.get("ev", ())),
    )


def read_run_log(path: str | Path) -> RunLog:
    """Read a run log; a log cut short reads up to its last whole tick.

    Raises ``InputError`` when the file is missing, is not a run log, or has no header.
    """
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise _problem(p, f"cannot read the run log: {exc.strerror or exc}") from exc
    if not data.startswith(MAGIC):
        raise _problem(p, "not a pico-bt run log (bad magic bytes)")
    frames, truncated = _frames(data)
    if not frames or frames[0][0] != HEADER:
        raise _problem(
            p,
            "the run log has no readable header (the run died before writing it, or the file is damaged)",
        )
    header = _header(p, frames[0][1])
    prev_s = list(header.initial_statuses)
    prev_f = list(header.initial_feedback)
    board = dict(header.raw.get("initial_blackboard", {}))
    ticks: list[TickRecord] = []
    end: dict[str, Any] | None = None
    for kind, doc, blob in frames[1:]:
        if kind == TICK:
            try:
                ticks.append(_tick(doc, blob, prev_s, prev_f, board))
            except _Damaged:
                truncated = True  # a whole record that does not fit the ones before
                break
        elif kind == END:
            end = doc
    return RunLog(path=p, header=header, ticks=ticks, end=end, truncated=truncated)


def iter_status_changes(log: RunLog) -> Iterable[tuple[int, int, Status, Status]]:
    """``(position, node, before, after)`` for every change of a node's during-tick status."""
    prev = list(log.header.initial_statuses)
    for pos, rec in enumerate(log.ticks):
        for i, st in enumerate(rec.statuses):
            if st != prev[i]:
                yield pos, i, prev[i], st
        prev = list(rec.statuses)
