"""The run log's format: one file per run, streamed tick by tick, read back whole.

Written by ``RunLogWriter`` (``writer``), a runner observer (``MissionRunner.add_observer``) plus a
py_trees visitor (``BehaviourTree.add_visitor``) that sees every node as it is ticked, so a
child that its parent invalidates later in the same tick is still logged with what it did.
Nothing is recorded from inside behaviours. Read by ``read_run_log`` (``reader``). This module holds the constants, the scan encoding
and the records both sides share; ``values`` makes the JSON copies of blackboard values.

The file
--------

``MAGIC`` (8 bytes), then records: ``<u32 text length><u32 blob length><u32 crc32 of
both>``, the text chunk and the blob chunk. The text chunks are the successive outputs of
ONE zlib stream, the blob chunks of another (run-length strategy: it suits the scans best
and costs least), each flushed with ``Z_SYNC_FLUSH`` at the end of a record: a chunk
decompresses, given the ones before it, to exactly its record's frames, and the text stream
shares its window across ticks (node names, feedback texts and keys that repeat cost almost
nothing).

A record holds the frames since the last *sync point*: the header alone, then every
``FLUSH_TICKS`` ticks (1 s at 10 Hz), and whatever is left (with the END frame) when the
writer closes; each record goes to the file in one unbuffered write. What is guaranteed:

* a run that ends, fails or raises (the writer closes in a ``finally``) reads to its last tick;
* a run killed outright (SIGKILL, power loss, a hard crash of the interpreter) reads to its
  last sync point: it loses at most ``FLUSH_TICKS - 1`` ticks, never a part of one, and what
  it keeps is exactly what the full log would hold for those ticks;
* the reader stops at the first short or corrupt record and says so (``RunLog.truncated``).

Version 3 frames (a record's text holds one or more, each ending in a newline byte, which
compact JSON never contains): ``<u8 kind><decimal blob length><JSON object>\n``; the blob
chunk holds the frames' blobs one after another. Version 2 (read too): one frame a record,
``<u8 kind><JSON object>``, the blob the whole blob chunk. Kinds: ``HEADER`` (first),
``TICK`` (one per tick), ``END`` (on a clean close); a blob is binary (maybe empty).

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
adds about 0.25-0.35 kB a tick (about 1.2 kB a tick in all on the 10-minute mission, 7 MB for 10 min).
Floats go as JSON ``repr``, which reads back bit for bit, so input replay
(``pico_bt.review.replay``) feeds the tree exactly what it saw.

Cost (``bench/bench_runlog.py`` measures it on both bundled missions: the mission loop's CPU
time with and without the log, alternated in one process, and the recorder's parts): per
tick the recorder reads again the status and feedback of only the nodes the tick can have
changed: those ticked (the visitor saw them) and those whose ``stop`` ran since the last
record (each node's ``stop`` is wrapped, as an attribute of the node, to note it: py_trees
changes a node only in its tick or its ``stop``; about 20 of the largest tree's 400 nodes).
The blackboard is copied again only where it may have changed: a key still holding the same
deeply frozen object is skipped, a new object of a type logged by its name alone or a new
empty list where the last copy was one is no change, and a new copy reuses the copies of the
parts met again (``Copier``), so a new world model that differs from the last in its pose
costs a pose; a new frozen object replacing a deeply frozen one of its type has only its
fields that are other objects copied. The writer takes each tick as changes
(``recorder.TickRecorder.changes``: the nodes whose status or feedback differ from the last
record, compared in C), not as a whole ``TickRecord``. JSON text, scan encoding (all the record's scans in one numpy pass a beam
count, ``encode_scans``) and zlib run at the sync point, once a record. The log holds the
same bytes as reading every node and encoding each scan alone would give. Version 1 (whole
copies only) is no longer read.
"""

from __future__ import annotations

import dataclasses
import struct
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
import numpy.typing as npt
from py_trees.common import Status
from pydantic import BaseModel, ConfigDict, Field

from pico_bt.core.io import Command, ControlEffort, LaserData, OdometryData

if TYPE_CHECKING:
    pass


FORMAT = "pico-bt/run-log"


VERSION = 3  # 2: blackboard patches (``bbp``); 3: several frames a record (sync points)


READ_VERSIONS = (2, 3)  # what the reader reads


FLUSH_TICKS = 10  # ticks between sync points: what a killed run may lose (< 1 s at 10 Hz)


MAGIC = b"PBLOG\x00\x01\n"


LOG_NAME = "run.pblog"  # what ``pico-bt run`` writes in its output folder


HEADER, TICK, END = 1, 2, 3


RECORD = struct.Struct("<III")  # text chunk length, blob chunk length, crc32 of both


ZLIB_LEVEL = 1  # of the text stream (JSON): half the time of level 6, ~15 % bigger


STATUS_CODE: dict[Status, str] = {
    Status.SUCCESS: "S",
    Status.FAILURE: "F",
    Status.RUNNING: "R",
    Status.INVALID: "I",
}


CODE_STATUS: dict[str, Status] = {v: k for k, v in STATUS_CODE.items()}


SCAN_MM = "mm16d"  # uint16 millimetres, delta-coded, zig-zagged, byte-shuffled


SCAN_F32 = "f32"  # float32, byte-shuffled (exact when the ranges are float32 values)


SCAN_F64 = "f64"  # float64, byte-shuffled (always exact)


MM_PER_M = 1000.0


def shuffle(raw: bytes, width: int) -> bytes:
    """Byte-plane shuffle: all first bytes, then all second bytes, ..."""
    return np.frombuffer(raw, dtype=np.uint8).reshape(-1, width).T.tobytes()


def unshuffle(data: bytes, width: int) -> bytes:
    return np.frombuffer(data, dtype=np.uint8).reshape(width, -1).T.tobytes()


U2, I2 = np.dtype("<u2"), np.dtype("<i2")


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
        m16 = mm.astype(U2)
        # bit for bit (so -0.0 is not taken for 0.0)
        if np.divide(m16, MM_PER_M).tobytes() == r.tobytes():
            d = m16.view(I2)
            delta = np.empty(n, dtype=I2)
            delta[0] = d[0]
            np.subtract(d[1:], d[:-1], out=delta[1:])  # wraps mod 2^16
            zig = (delta << 1) ^ (delta >> 15)  # zig-zag: small magnitudes, small numbers
            return SCAN_MM, zig.view(np.uint8).reshape(n, 2).T.tobytes()
    f32 = r.astype(np.float32)
    if np.array_equal(f32.astype(np.float64), r, equal_nan=True):
        return SCAN_F32, shuffle(f32.astype("<f4").tobytes(), 4)
    return SCAN_F64, shuffle(r.astype("<f8").tobytes(), 8)


def encode_scans(scans: Sequence[npt.NDArray[np.float64]]) -> list[tuple[str, bytes]]:
    """``[encode_ranges(r) for r in scans]``, the same bytes, in one pass a beam count.

    A sync point encodes its ticks' scans together: numpy's per-call cost, most of a
    1000-beam scan's encoding one at a time, is paid once for all of them. A scan that is
    not whole millimetres in range goes through ``encode_ranges`` alone."""
    out: list[tuple[str, bytes] | None] = [None] * len(scans)
    by_beams: dict[int, list[int]] = {}
    for i, r in enumerate(scans):
        by_beams.setdefault(len(r), []).append(i)
    for n, idx in by_beams.items():
        if n == 0:
            for i in idx:
                out[i] = (SCAN_MM, b"")
            continue
        r = np.array([scans[i] for i in idx], dtype=np.float64).reshape(len(idx), n)
        mm = r * MM_PER_M
        np.rint(mm, out=mm)
        # (a row with NaN or inf fails the range test, as in ``encode_ranges``)
        rows = np.flatnonzero((mm.min(axis=1) >= 0.0) & (mm.max(axis=1) <= 65535.0))
        if rows.size:
            every = rows.size == len(idx)  # (the usual case: no rows picked out, no copies)
            m16 = (mm if every else mm[rows]).astype(U2)
            # bit for bit, row by row (so -0.0 is not taken for 0.0)
            back = np.divide(m16, MM_PER_M).view(np.uint64)
            exact = (back == (r if every else r[rows]).view(np.uint64)).all(axis=1)
            if not exact.all():
                rows, m16 = rows[exact], m16[exact]
        if rows.size:
            d = m16.view(I2)
            delta = np.empty_like(d)
            delta[:, 0] = d[:, 0]
            np.subtract(d[:, 1:], d[:, :-1], out=delta[:, 1:])  # wraps mod 2^16
            zig = (delta << 1) ^ (delta >> 15)
            # per row: all low bytes, then all high bytes (``encode_ranges``' byte shuffle)
            data = zig.view(np.uint8).reshape(len(rows), n, 2).transpose(0, 2, 1).tobytes()
            width = 2 * n
            for j, row in enumerate(rows.tolist()):
                out[idx[row]] = (SCAN_MM, data[j * width : (j + 1) * width])
        for i in idx:
            if out[i] is None:
                out[i] = encode_ranges(scans[i])
    return [o for o in out if o is not None]


def decode_ranges(encoding: str, data: bytes, n: int) -> npt.NDArray[np.float64]:
    """Inverse of ``encode_ranges``."""
    if encoding == SCAN_MM:
        zig = np.frombuffer(unshuffle(data, 2), dtype="<u2").astype(np.uint16)
        delta = (zig >> 1).view(np.int16) ^ -(zig & 1).view(np.int16)
        mm = np.cumsum(delta.view(np.uint16), dtype=np.uint16)  # mod 2^16, as encoded
        out = mm.astype(np.float64) / MM_PER_M
    elif encoding == SCAN_F32:
        out = np.frombuffer(unshuffle(data, 4), dtype="<f4").astype(np.float64)
    elif encoding == SCAN_F64:
        out = np.frombuffer(unshuffle(data, 8), dtype="<f8").astype(np.float64)
    else:
        raise ValueError(f"unknown scan encoding {encoding!r}")
    if len(out) != n:
        raise ValueError(f"scan has {len(out)} beams, header says {n}")
    return out


def scan_bytes_per_beam(encoding: str) -> int:
    return {SCAN_MM: 2, SCAN_F32: 4, SCAN_F64: 8}[encoding]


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
    # the nodes whose status or feedback may differ from the record of the tick before
    # (``TickRecorder`` knows; a writer then compares only these); None: any node may
    changed_nodes: tuple[int, ...] | None = field(default=None, compare=False)

    def status_of(self, node: int) -> Status:
        return self.statuses[node]


class NodeModel(BaseModel):
    """One row of the header's node table, as ``NodeInfo`` takes it."""

    model_config = ConfigDict(extra="forbid", strict=True)

    index: int
    name: str
    type: str
    kind: str
    parent: int | None
    path: str
    is_safety: bool = False
    file: str | None = None
    line: int | None = None
    memory: bool | None = None


Finite = Annotated[float, Field(allow_inf_nan=False)]


class PoseTrackModel(BaseModel):
    """A mission's pose track (``Mission.tracks``): a blackboard key holding a pose in the
    start frame, drawn composed with the start pose (the map frame)."""

    model_config = ConfigDict(extra="forbid")

    key: str
    label: str
    colour: tuple[int, int, int]


class RoomLabel(BaseModel):
    """An annotated room of the map: its name and floor polygon (for the viewer)."""

    model_config = ConfigDict(extra="forbid")

    name: str
    polygon: list[tuple[Finite, Finite]]


class HeaderModel(BaseModel):
    """The header's fields that readers use, typed (others are kept in ``LogHeader.raw``)."""

    model_config = ConfigDict(extra="allow")

    format: str
    version: int
    tree: str
    nodes: list[NodeModel]
    initial_statuses: str
    initial_feedback: list[str]
    initial_blackboard: dict[str, Any] = {}
    files: list[dict[str, Any]] = []
    mission: str | None = None
    seed: int = 0
    tick_hz: Finite | None = None
    time_limit_s: Finite | None = None
    walls: list[tuple[Finite, Finite, Finite, Finite]] = []
    object_segments: list[tuple[Finite, Finite, Finite, Finite]] = []
    object_circles: list[tuple[Finite, Finite, Finite]] = []
    start: tuple[Finite, Finite, Finite] | None = None
    tracks: list[PoseTrackModel] = []
    rooms: list[RoomLabel] = []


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
