"""Writing the run log: the streaming writer.

``RunLogWriter`` is a runner observer plus a py_trees visitor (``recorder.TickRecorder``)
that sees every node as it is ticked; each tick's frame is kept as it ends and, at every
sync point (``FLUSH_TICKS`` ticks, and the close), the frames since the last one are encoded
(JSON, scans) and compressed together and go to the file in one unbuffered write, so a
killed run reads up to its last sync point (``format`` describes the file and what is
guaranteed).
"""

from __future__ import annotations

import operator
import zlib
from collections.abc import Callable, Mapping, Sequence
from itertools import compress
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any
from uuid import UUID

import numpy as np
import numpy.typing as npt
from py_trees.behaviour import Behaviour
from py_trees.common import Status

from pico_bt.core.io import Command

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
from pico_bt.review.runlog.recorder import TickChanges, TickRecorder, _Capture
from pico_bt.review.runlog.values import changed_entries, json_text

__all__ = ["RunLogWriter", "TickChanges", "TickRecorder", "_Capture"]


def _command_json(c: Command) -> list[Any]:
    return [c.vx, c.vy, c.va, bool(c.blind_reverse)]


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
        # every node's status and feedback as last written (what the reader holds)
        self._last_s: list[Status] = list(rec.initial_statuses)
        self._last_f: list[str] = list(rec.initial_feedback)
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
        """The runner observer: log the tick that just ended.

        In step with its recorder (every tick it recorded written here, ``keep`` off), only
        the nodes whose status or feedback changed are read out (``TickRecorder.changes``):
        no ``TickRecord`` with every node's status a tick; the same frames either way."""
        if self.keep or not self._in_step:
            self._write_tick(self.recorder.from_info(info), self._in_step)
            self._in_step = True
            return
        rec = self.recorder
        ch = rec.changes_from_info(info)
        doc: dict[str, Any] = {"k": ch.tick, "t": ch.time}
        if ch.ticked:
            doc["v"] = ch.ticked
        if ch.statuses:
            during_s, last_s = rec._during_s, self._last_s
            doc["s"] = [[i, STATUS_CODE[during_s[i]]] for i in ch.statuses]
            for i in ch.statuses:
                last_s[i] = during_s[i]
        if ch.feedback:
            during_f, last_f = rec._during_f, self._last_f
            doc["f"] = [[i, during_f[i]] for i in ch.feedback]
            for i in ch.feedback:
                last_f[i] = during_f[i]
        if ch.ended:
            doc["e"] = [[i, STATUS_CODE[st]] for i, st in sorted(ch.ended.items())]
        self._rest(doc, ch)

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
        if len(self._last_s) != n or len(feedback) != n or len(self._last_f) != n:
            raise ValueError(f"tick {rec.tick}: statuses or feedback of the wrong length")
        last_s, last_f = self._last_s, self._last_f
        maybe = rec.changed_nodes if in_step else None
        if maybe is not None:  # only the nodes the recorder says may differ
            doc_s = [[i, STATUS_CODE[statuses[i]]] for i in maybe if statuses[i] is not last_s[i]]
            if doc_s:
                doc["s"] = doc_s
            doc_f = [[i, feedback[i]] for i in maybe if feedback[i] != last_f[i]]
            if doc_f:
                doc["f"] = doc_f
        else:  # (the loops run in C: a tree has hundreds of nodes)
            changed = list(compress(range(n), map(operator.is_not, statuses, last_s)))
            if changed:
                doc["s"] = [[i, STATUS_CODE[statuses[i]]] for i in changed]
            changed = list(compress(range(n), map(operator.ne, feedback, last_f)))
            if changed:
                doc["f"] = [[i, feedback[i]] for i in changed]
        self._last_s, self._last_f = list(statuses), list(feedback)
        if rec.ended:
            doc["e"] = [[i, STATUS_CODE[st]] for i, st in sorted(rec.ended.items())]
        self._rest(doc, rec)
        if self.keep:
            self.records.append(rec)

    def _rest(self, doc: dict[str, Any], rec: TickRecord | TickChanges) -> None:
        """The rest of a tick's frame after its nodes: blackboard, IO, command, pose and
        events; then the frame is kept for the next sync point (``flush_every`` ticks)."""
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
