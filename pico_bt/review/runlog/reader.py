"""Reading a run log back whole (``read_run_log``), up to its last whole tick.

A short or corrupt record ends the reading and marks the log ``truncated``; a file that is
not a run log, or of another version, is refused with an ``InputError`` naming it.
"""

from __future__ import annotations

import json
import zlib
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from py_trees.common import Status
from pydantic import ValidationError

from pico_bt.core.io import Command, ControlEffort, LaserData, OdometryData
from pico_bt.core.limits import MAX_FRAME_BYTES, MAX_RUN_LOG_BYTES, read_bytes_bounded
from pico_bt.core.problems import InputError, Problem

if TYPE_CHECKING:
    pass
from pico_bt.review.runlog.format import (
    CODE_STATUS,
    END,
    FORMAT,
    HEADER,
    MAGIC,
    READ_VERSIONS,
    RECORD,
    TICK,
    HeaderModel,
    LogHeader,
    NodeInfo,
    RunLog,
    TickRecord,
    decode_ranges,
)


def _problem(path: Path, message: str) -> InputError:
    return InputError([Problem(str(path), None, "", message)])


def _inflate(z: Any, chunk: bytes, path: Path) -> bytes:
    """``chunk`` decompressed, refusing more than ``MAX_FRAME_BYTES`` (a zlib bomb)."""
    out = z.decompress(chunk, MAX_FRAME_BYTES)
    if z.unconsumed_tail:
        raise _problem(
            path, f"a record decompresses to more than {MAX_FRAME_BYTES:,} bytes: not a run log"
        )
    return bytes(out)


def _frames(
    data: bytes, path: Path = Path("run.pblog")
) -> tuple[list[tuple[int, dict[str, Any], bytes]], bool]:
    """The whole frames in ``data`` (after the magic), and whether the file was cut short."""
    zt, zb = zlib.decompressobj(), zlib.decompressobj()
    frames: list[tuple[int, dict[str, Any], bytes]] = []
    pos = len(MAGIC)
    while pos < len(data):
        if pos + RECORD.size > len(data):
            return frames, True
        tlen, blen, crc = RECORD.unpack_from(data, pos)
        start = pos + RECORD.size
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
            text = _inflate(zt, tchunk, path)
            blob = _inflate(zb, bchunk, path) if bchunk else b""
            record = _record_frames(text, blob)
        except (zlib.error, ValueError, RecursionError):
            return frames, True
        for kind, doc, frame_blob in record:
            if not isinstance(doc, dict):
                if not frames:  # the header frame: it must be a JSON object
                    raise _problem(path, "the run log's header is not a JSON object")
                return frames, True  # a frame that is not a tick: the log is damaged from here
            frames.append((kind, doc, frame_blob))
    return frames, False


def _record_frames(text: bytes, blob: bytes) -> list[tuple[int, Any, bytes]]:
    """The frames of one record: several, each ending in a newline (version 3), or one
    (version 2). ``ValueError`` when they do not parse or do not account for the blob."""
    if not text:
        raise ValueError("an empty record")
    if not text.endswith(b"\n"):  # version 2: one frame, the whole blob
        return [(text[0], json.loads(text[1:]), blob)]
    out: list[tuple[int, Any, bytes]] = []
    used = 0
    for line in text[:-1].split(b"\n"):
        brace = line.find(b"{", 1)
        if len(line) < 3 or brace < 0 or not line[1:brace].isdigit():
            raise ValueError("a frame without its kind, blob length and JSON object")
        end = used + int(line[1:brace])
        if end > len(blob):
            raise ValueError("a frame's blob beyond its record's")
        out.append((line[0], json.loads(line[brace:]), blob[used:end]))
        used = end
    if used != len(blob):
        raise ValueError("blob bytes no frame accounts for")
    return out


def _header(path: Path, doc: dict[str, Any]) -> LogHeader:
    if doc.get("format") != FORMAT:
        raise _problem(path, f"not a pico-bt run log (format {doc.get('format')!r})")
    if doc.get("version") not in READ_VERSIONS:
        versions = " and ".join(map(str, READ_VERSIONS))
        raise _problem(
            path, f"run log version {doc.get('version')} is not supported (this reads {versions})"
        )
    try:
        model = HeaderModel.model_validate(doc)
    except ValidationError as exc:
        raise InputError(
            [
                Problem(str(path), None, f"header.{'.'.join(map(str, e['loc']))}", e["msg"])
                for e in exc.errors()[:10]
            ]
        ) from None
    nodes = tuple(NodeInfo(**n.model_dump()) for n in model.nodes)
    problems = []
    n = len(nodes)
    if any(node.index != i for i, node in enumerate(nodes)):
        problems.append("header.nodes: the node indices are not 0, 1, 2, ... in order")
    if any(node.parent is not None and not 0 <= node.parent < node.index for node in nodes):
        problems.append("header.nodes: a node's parent is not an earlier node")
    if len(model.initial_statuses) != n or any(
        c not in CODE_STATUS for c in model.initial_statuses
    ):
        problems.append(f"header.initial_statuses: not {n} status codes (S, F, R, I)")
    if len(model.initial_feedback) != n:
        problems.append(f"header.initial_feedback: not {n} messages")
    if problems:
        raise InputError([Problem(str(path), None, *p.split(": ", 1)) for p in problems])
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
    n = len(prev_s)
    for i, code in doc.get("s", ()):
        if not 0 <= i < n:
            raise _Damaged(f"a status of node {i}, which does not exist")
        prev_s[i] = CODE_STATUS[code]
    for i, text in doc.get("f", ()):
        if not 0 <= i < n or not isinstance(text, str):
            raise _Damaged(f"a feedback message of node {i}")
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
    data = read_bytes_bounded(p, MAX_RUN_LOG_BYTES, "run log")
    if not data.startswith(MAGIC):
        raise _problem(p, "not a pico-bt run log (bad magic bytes)")
    frames, truncated = _frames(data, p)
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
            except (_Damaged, KeyError, IndexError, TypeError, ValueError, AttributeError):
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
