"""Writing the run log: the node table, the per-tick recorder and the streaming writer.

``RunLogWriter`` is a runner observer plus a py_trees visitor (``TickRecorder``) that sees
every node as it is ticked; each tick's frame is kept as it ends and, at every sync point
(``FLUSH_TICKS`` ticks, and the close), the frames since the last one are encoded (JSON,
scans) and compressed together and go to the file in one unbuffered write, so a killed run
reads up to its last sync point (``format`` describes the file and what is guaranteed).
"""

from __future__ import annotations

import math
import operator
import zlib
from collections.abc import Callable, Mapping, Sequence
from itertools import compress
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any
from uuid import UUID

import numpy as np
import numpy.typing as npt
import py_trees
from py_trees.behaviour import Behaviour
from py_trees.common import Status

from pico_bt.core import keys
from pico_bt.core.io import Command, ControlEffort, LaserData, OdometryData

if TYPE_CHECKING:
    from pico_bt.runtime.runner import MissionRunner, TickInfo
    from pico_bt.trees.shapes import NodeSource
from pico_bt.review.runlog.format import (
    END,
    FLUSH_TICKS,
    FORMAT,
    HEADER,
    MAGIC,
    RECORD,
    STATUS_CODE,
    TICK,
    VERSION,
    ZLIB_LEVEL,
    TickRecord,
    encode_scans,
)
from pico_bt.review.runlog.header import _preorder, node_table
from pico_bt.review.runlog.values import (
    SKIPPED_KEYS,
    Copier,
    _still,
    changed_entries,
    copied_by_type,
    json_text,
)


def _command_json(c: Command) -> list[Any]:
    return [c.vx, c.vy, c.va, bool(c.blind_reverse)]


class _Capture(py_trees.visitors.VisitorBase):
    """Status and feedback of each node at its visit, and the visiting order.

    ``index`` maps ``id(node)`` to the node's place in preorder (the recorder holds the
    nodes, so their ids stay theirs). ``seen`` keeps its keys in the order of their first
    visit (a dict keeps insertion order; a node visited again keeps its place and takes its
    last status): that is the visiting order, without a list kept beside it."""

    def __init__(self, index: Mapping[int, int]) -> None:
        super().__init__(full=False)
        self.index = index
        self.seen: dict[int, tuple[Status, str]] = {}

    @property
    def order(self) -> list[int]:
        """The nodes visited in the tick, in the order of their first visit."""
        return list(self.seen)

    def initialise(self) -> None:
        self.seen = {}

    def run(self, behaviour: Behaviour) -> None:
        i = self.index.get(id(behaviour))
        if i is not None:
            self.seen[i] = (behaviour.status, behaviour.feedback_message)


_STATUS_OF = operator.attrgetter("status")


def _watch_stops(nodes: Sequence[Behaviour], stopped: set[int]) -> None:
    """Make each node's ``stop`` note the node's preorder index in ``stopped`` first (an
    attribute of the node wrapping the ``stop`` it had, so recorders chain; the tree, its
    behaviours and py_trees are not changed): what a tick can have changed besides the nodes
    it ticked."""
    for i, node in enumerate(nodes):
        stop = node.stop

        def noted(*args: Any, _i: int = i, _stop: Any = stop, **kwargs: Any) -> None:
            stopped.add(_i)
            _stop(*args, **kwargs)

        node.stop = noted  # type: ignore[method-assign]


_FEEDBACK_OF = operator.attrgetter("feedback_message")


class TickRecorder:
    """Builds a ``TickRecord`` after every tick of a tree: its visitor sees each node as it
    is ticked; ``record`` reads the rest (the tree now, the blackboard, the IO accessors).

    ``pose``: the simulator's true pose now (None: a robot, no truth); ``speech``: the IO's spoken lines so far
    (``(time, text)``); ``contacts``: its contact events so far (objects with ``time``,
    ``x``, ``y``, ``label``, ``parking``). Each is read after every tick and only what is
    new is kept.
    """

    def __init__(
        self,
        root: Behaviour,
        *,
        sources: Mapping[UUID, NodeSource] | None = None,
        pose: Callable[[], Sequence[float] | None] | None = None,
        speech: Callable[[], Sequence[tuple[float, str]]] | None = None,
        contacts: Callable[[], Sequence[Any]] | None = None,
        full_read: bool = False,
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
        # copy as last seen, the memo of that copy (``Copier``)]
        self._board: dict[str, list[Any]] = {}
        self._safety_nodes = frozenset(self.child_of_safety)
        self._safety_active: set[int] = set()  # the safety decorators on at the last tick
        self._last_odom: OdometryData | None = None
        self._last_effort: ControlEffort | None = None
        self.initial_statuses = tuple(n.status for n in self.nodes)
        self.initial_feedback = tuple(n.feedback_message for n in self.nodes)
        self.initial_blackboard = self.board_changes()[0]
        # every node's status and feedback at the end of the last tick, and the nodes ticked
        # in it (``record``: which nodes to read again)
        self._end_statuses: list[Status] = list(self.initial_statuses)
        self._end_feedback: list[str] = list(self.initial_feedback)
        self._last_seen: frozenset[int] = frozenset()
        # the nodes whose ``stop`` ran since the last record (``_watch_stops``)
        self._stopped: set[int] = set()
        self.full_read = full_read
        if not full_read:
            _watch_stops(self.nodes, self._stopped)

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
        touched = self._touched(seen)
        if touched is None:
            statuses: list[Status] = list(map(_STATUS_OF, self.nodes))
            feedback: list[str] = list(map(_FEEDBACK_OF, self.nodes))
            self._end_statuses, self._end_feedback = list(statuses), list(feedback)
            changed_nodes = None
        else:
            end_statuses, end_feedback, nodes = self._end_statuses, self._end_feedback, self.nodes
            order = list(touched)
            now = [nodes[i] for i in order]
            now_statuses = list(map(_STATUS_OF, now))
            for i, st, message in zip(order, now_statuses, map(_FEEDBACK_OF, now), strict=True):
                end_statuses[i] = st
                end_feedback[i] = message
            statuses, feedback = list(end_statuses), list(end_feedback)
            # (a node ticked last tick but not now may have been logged as at its visit)
            changed_nodes = tuple(sorted(touched.union(self._last_seen)))
        self._last_seen = frozenset(seen)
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
        p = self.pose() if self.pose is not None else None
        if p is not None:
            pose = (float(p[0]), float(p[1]), float(p[2]))
        return TickRecord(
            tick=tick,
            time=float(time),
            ticked=tuple(seen),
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
            changed_nodes=changed_nodes,
        )

    def _touched(self, seen: Mapping[int, Any]) -> set[int] | None:
        """The nodes whose status or feedback may have changed in the tick just ended (None:
        read them all, ``full_read``).

        py_trees changes a node's status and feedback only in its tick (then the visitor saw
        it) or in its ``stop`` (a composite stopping its children, a decorator its child, a
        node itself as it ends, the runner the root): the ticked nodes and those whose
        ``stop`` ran since the last record (``_watch_stops``), whatever they were before;
        every other node keeps what it had (``tests/pico_bt/review/test_runlog_sparse.py``
        checks this against reading every node, on the bundled missions)."""
        if self.full_read:
            return None
        touched = self._stopped.union(seen)
        self._stopped.clear()
        return touched

    def board_changes(self) -> tuple[dict[str, Any], tuple[str, ...]]:
        """Blackboard keys changed (JSON copies) and removed since the last call.

        A key still holding the same deeply frozen object is not looked at; any other is
        copied again, reusing the unchanged parts of its last copy (``Copier``), and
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
                copier = Copier()
                copy, is_frozen = copier.copy(value, 0)
                board[key] = [value, is_frozen, copy, copier.new]
                changed[key] = copy
                present += 1
                continue
            present += 1
            last_value = state[0]
            if last_value is value:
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
            elif type(value) is type(last_value):
                # two kinds of value a key gets anew every tick, copied the same as the last:
                # a new object of a type logged by its name alone (the localiser's lines)...
                if state[1] and copied_by_type(type(value)):
                    state[0] = value
                    continue
                # ... and a new empty list (the speech queue), as ``Copier`` would note it
                if type(value) is list and not value and state[2] == []:
                    state[0], state[1] = value, False
                    state[3] = {id(value): (value, 0, state[2], ("s", ()))}
                    continue
            copier = Copier(state[3])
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
    ``records`` (tests). ``flush_every``: ticks between sync points (``FLUSH_TICKS``; 1
    writes every tick as it ends, as version 2 did).
    """

    def __init__(
        self,
        path: str | Path,
        root: Behaviour,
        *,
        sources: Mapping[UUID, NodeSource] | None = None,
        header: Mapping[str, Any] | None = None,
        pose: Callable[[], Sequence[float] | None] | None = None,
        speech: Callable[[], Sequence[tuple[float, str]]] | None = None,
        contacts: Callable[[], Sequence[Any]] | None = None,
        keep: bool = False,
        level: int = ZLIB_LEVEL,
        flush_every: int = FLUSH_TICKS,
    ) -> None:
        if flush_every < 1:
            raise ValueError(f"flush_every must be >= 1 tick, not {flush_every}")
        self.path = Path(path)
        self.flush_every = flush_every
        # the frames since the last sync point (kind, document, blob), not yet on file
        self._pending: list[tuple[int, Any, bytes, npt.NDArray[np.float64] | None]] = []
        self._pending_ticks = 0
        self.recorder = TickRecorder(
            root, sources=sources, pose=pose, speech=speech, contacts=contacts
        )
        self.keep = keep
        self.records: list[TickRecord] = []
        rec = self.recorder
        self._statuses = rec.initial_statuses
        self._feedback = rec.initial_feedback
        self._written: dict[str, Any] = dict(rec.initial_blackboard)  # the reader's blackboard
        self._in_step = True  # the last tick written (none yet) is the recorder's last one
        self._zt = zlib.compressobj(level)
        self._zb = zlib.compressobj(level, zlib.DEFLATED, 15, 9, zlib.Z_RLE)
        self._closed = False
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # unbuffered: each record (the frames since the last sync point) is one write(2)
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
        self.sync()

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
        self._write_tick(self.recorder.from_info(info), self._in_step)
        self._in_step = True

    # -- encoding -----------------------------------------------------------------------

    def write_tick(self, rec: TickRecord) -> None:
        """Append one tick (diffs against the last one written); every ``flush_every``
        ticks, a sync point writes the ticks since the last one to the file."""
        self._write_tick(rec, False)
        self._in_step = False  # the next record's ``changed_nodes`` are not against this one

    def _write_tick(self, rec: TickRecord, in_step: bool) -> None:
        """``write_tick``; ``in_step``: the last tick written is the one before ``rec`` in
        the recorder's eyes, so its ``changed_nodes`` say which nodes to compare."""
        doc: dict[str, Any] = {"k": rec.tick, "t": rec.time}
        if rec.ticked:
            doc["v"] = rec.ticked
        statuses, feedback = rec.statuses, rec.feedback
        n = len(statuses)
        if len(self._statuses) != n or len(feedback) != n or len(self._feedback) != n:
            raise ValueError(f"tick {rec.tick}: statuses or feedback of the wrong length")
        last_s, last_f = self._statuses, self._feedback
        maybe = rec.changed_nodes if in_step else None
        if maybe is not None:  # only the nodes the recorder says may differ
            doc_s = [[i, STATUS_CODE[statuses[i]]] for i in maybe if statuses[i] is not last_s[i]]
            if doc_s:
                doc["s"] = doc_s
            doc_f = [[i, feedback[i]] for i in maybe if feedback[i] != last_f[i]]
            if doc_f:
                doc["f"] = doc_f
        else:
            if statuses != last_s:  # (the loops run in C: a tree has hundreds of nodes)
                changed = compress(range(n), map(operator.is_not, statuses, last_s))
                doc["s"] = [[i, STATUS_CODE[statuses[i]]] for i in changed]
            if feedback != last_f:
                changed = compress(range(n), map(operator.ne, feedback, last_f))
                doc["f"] = [[i, feedback[i]] for i in changed]
        self._statuses, self._feedback = statuses, feedback
        if rec.ended:
            doc["e"] = [[i, STATUS_CODE[st]] for i, st in sorted(rec.ended.items())]
        if rec.blackboard:
            written = self._written
            whole: dict[str, Any] = {}
            patches: dict[str, dict[str, Any]] = {}
            for key, copy in rec.blackboard.items():
                patch = changed_entries(written.get(key), copy)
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
        ranges = None
        if rec.laser is not None:
            las = rec.laser
            # encoded at the sync point, with the other ticks' scans (``encode_scans``); a
            # copy, so what the record holds cannot change before then
            ranges = np.array(las.ranges, dtype=np.float64)
            doc["sc"] = {
                "enc": "",  # the encoding, set at the sync point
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
        self._frame(TICK, doc, ranges=ranges)
        if self.keep:
            self.records.append(rec)
        self._pending_ticks += 1
        if self._pending_ticks >= self.flush_every:
            self.sync()

    def _frame(
        self,
        kind: int,
        doc: Mapping[str, Any],
        blob: bytes = b"",
        *,
        ranges: npt.NDArray[np.float64] | None = None,
    ) -> None:
        """Keep one frame for the record the next sync point writes. Its document is
        encoded there (the records' parts are fresh or never-mutated copies), all the
        frames since the last sync point in a row: JSON and zlib run warm, once a record.
        ``ranges``: a scan, encoded there too (its blob; ``doc["sc"]["enc"]`` says how)."""
        if self._closed:
            raise ValueError(f"run log {self.path} is closed")
        self._pending.append((kind, doc, blob, ranges))

    def sync(self) -> None:
        """A sync point: the frames since the last one go to the file as one record (one
        write), both zlib streams flushed, so the file reads whole up to here."""
        if not self._pending or self._closed:
            return
        pending, self._pending, self._pending_ticks = self._pending, [], 0
        scans = [r for _, _, _, r in pending if r is not None]
        blobs: list[bytes] = []
        if scans:
            encoded = iter(encode_scans(scans))
            for _, doc, blob, r in pending:
                if r is not None:
                    enc, blob = next(encoded)
                    doc["sc"]["enc"] = enc
                blobs.append(blob)
        else:
            blobs = [b for _, _, b, _ in pending]
        text = b"".join(
            [
                b"%c%d%s\n" % (kind, len(blob), json_text(doc).encode())
                for (kind, doc, _, _), blob in zip(pending, blobs, strict=True)
            ]
        )
        tchunk = self._zt.compress(text) + self._zt.flush(zlib.Z_SYNC_FLUSH)
        blob = b"".join(blobs)
        bchunk = self._zb.compress(blob) + self._zb.flush(zlib.Z_SYNC_FLUSH) if blob else b""
        crc = zlib.crc32(bchunk, zlib.crc32(tchunk))
        self._file.write(RECORD.pack(len(tchunk), len(bchunk), crc) + tchunk + bchunk)

    def close(self, end: Mapping[str, Any] | None = None) -> None:
        """Close the log; with ``end`` (e.g. the result) after an END record saying the run
        ended cleanly. Without it the log reads as a run that stopped (``RunLog.end`` None).
        Idempotent."""
        if self._closed:
            return
        try:
            if end is not None:
                self._frame(END, dict(end))
            self.sync()
        finally:
            self._closed = True
            self._file.close()

    def __enter__(self) -> RunLogWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
