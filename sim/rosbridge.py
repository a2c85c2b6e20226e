"""The rosbridge v2 protocol as the simulator's server speaks it: parsing and refusing.

A client sends JSON objects with an ``op``; the server answers what it cannot accept with a
``status`` message (``{"op": "status", "level": "error", "msg": ..., "id": ...}``), as
``rosbridge_server`` does, and goes on serving. Accepted here: ``advertise``,
``unadvertise``, ``publish``, ``subscribe``, ``unsubscribe`` (services, actions, parameters,
fragments and compressed client frames are refused by name); a subscriber may ask for
``compression: cbor`` (binary frames, as rosbridge sends them).

Protocol reference: the rosbridge v2 protocol specification (``ROSBRIDGE_PROTOCOL.md`` of
``RobotWebTools/rosbridge_suite``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from pico_bt.core.rosmsg import plain_type

MAX_MESSAGE_BYTES = 256 * 1024  # B: a command or a sentence is < 1 kB; refuse anything far past
# B: frames past this close the connection (websockets' close code 1009) before they are read
HARD_MAX_FRAME_BYTES = 4 * MAX_MESSAGE_BYTES
SUPPORTED_OPS = ("advertise", "unadvertise", "publish", "subscribe", "unsubscribe")
COMPRESSIONS = ("none", "cbor")  # png: measured not to pay off (bench/bench_compression.py)
FLOAT32_LE_TAG = 85  # RFC 8746 typed array: float32, little endian (LaserScan.ranges)


class ProtocolError(ValueError):
    """A message the server refuses; ``id`` is the request's id to echo, if it had one."""

    def __init__(self, message: str, id: str | None = None) -> None:
        super().__init__(message)
        self.id = id


@dataclass(frozen=True)
class Request:
    """One parsed client message."""

    op: str
    topic: str
    id: str | None
    type: str | None = None
    msg: dict[str, Any] | None = None
    compression: str = "none"


def status(message: str, level: str = "error", id: str | None = None) -> str:
    doc: dict[str, Any] = {"op": "status", "level": level, "msg": message}
    if id is not None:
        doc["id"] = id
    return json.dumps(doc)


def parse_request(frame: str | bytes) -> Request:
    """A client frame as a ``Request``; ``ProtocolError`` saying what is wrong otherwise."""
    if isinstance(frame, bytes):
        raise ProtocolError("binary frames (BSON, CBOR) are not accepted; send JSON text")
    if len(frame.encode("utf-8")) > MAX_MESSAGE_BYTES:
        raise ProtocolError(
            f"message of {len(frame)} characters refused (limit {MAX_MESSAGE_BYTES} B)"
        )
    try:
        doc = json.loads(frame)
    except ValueError as exc:
        raise ProtocolError(f"not JSON: {exc}") from None
    if not isinstance(doc, dict):
        raise ProtocolError("a rosbridge message is a JSON object with an 'op'")
    raw_id = doc.get("id")
    rid = raw_id if isinstance(raw_id, str) else None
    op = doc.get("op")
    if not isinstance(op, str):
        raise ProtocolError("the message has no 'op'", rid)
    if op not in SUPPORTED_OPS:
        raise ProtocolError(
            f"op '{op}' is not served by the simulator (it serves {', '.join(SUPPORTED_OPS)})", rid
        )
    topic = doc.get("topic")
    if not isinstance(topic, str) or not topic.startswith("/"):
        raise ProtocolError(f"{op} needs an absolute 'topic' name like '/scan'", rid)
    type_ = doc.get("type")
    if type_ is not None and not isinstance(type_, str):
        raise ProtocolError(f"{op} {topic}: 'type' must be a message type name", rid)
    if op == "advertise" and type_ is None:
        raise ProtocolError(f"advertise {topic} needs a 'type'", rid)
    msg = None
    if op == "publish":
        msg = doc.get("msg")
        if not isinstance(msg, dict):
            raise ProtocolError(f"publish {topic} needs a 'msg' object", rid)
    compression = doc.get("compression", "none")
    if op == "subscribe" and compression not in COMPRESSIONS:
        raise ProtocolError(
            f"subscribe {topic}: compression {compression!r} is not served "
            f"(served: {', '.join(COMPRESSIONS)})",
            rid,
        )
    return Request(op, topic, rid, type_, msg, compression)


def publish_cbor(topic: str, msg: dict[str, Any]) -> bytes:
    """A ``publish`` frame as rosbridge's ``compression: cbor`` sends it: the whole message in
    CBOR, a LaserScan's ranges as a ``float32[]`` typed array (as ROS holds them)."""
    import cbor2

    ranges = msg.get("ranges")
    if isinstance(ranges, np.ndarray):
        msg = {**msg, "ranges": cbor2.CBORTag(FLOAT32_LE_TAG, ranges.astype("<f4").tobytes())}
    return bytes(cbor2.dumps({"op": "publish", "topic": topic, "msg": msg}))


def publish(topic: str, msg: dict[str, Any]) -> str:
    """A ``publish`` frame; a LaserScan's ranges are written by ``ranges_json``."""
    ranges = msg.get("ranges")
    if isinstance(ranges, np.ndarray):
        rest = json.dumps({k: v for k, v in msg.items() if k != "ranges"})
        body = f'{rest[:-1]}, "ranges": [{ranges_json(ranges)}]}}'
    else:
        body = json.dumps(msg)
    return f'{{"op": "publish", "topic": {json.dumps(topic)}, "msg": {body}}}'


class _MillimetreText:
    """The JSON text of every whole-millimetre range up to the largest seen (what ``repr``
    gives, so the client parses the same doubles), built once: writing a scan becomes a
    join of table entries instead of a float-to-text conversion per beam (10x faster)."""

    def __init__(self) -> None:
        self.text: list[str] = []

    def upto(self, k: int) -> list[str]:
        if k >= len(self.text):
            self.text += [repr(i / MM_PER_M) for i in range(len(self.text), k + 1)]
        return self.text


_MM = _MillimetreText()
MM_PER_M = 1000.0
MAX_TABLE_MM = 100_000  # 100 m: past any indoor laser's range_max


def ranges_json(ranges: np.ndarray) -> str:
    """The comma-separated JSON numbers of ``ranges`` (``null`` for a non-finite one)."""
    r = np.asarray(ranges, dtype=np.float64)
    if r.size and np.isfinite(r).all():
        q = np.rint(r * MM_PER_M)
        if q.min() >= 0 and q.max() <= MAX_TABLE_MM and np.array_equal(q / MM_PER_M, r):
            table = _MM.upto(int(q.max()))
            return ",".join([table[k] for k in q.astype(np.int64).tolist()])
    return ",".join("null" if not math.isfinite(v) else repr(v) for v in r.tolist())


def same_type(a: str, b: str) -> bool:
    """Message type names equal up to ROS 2's ``/msg/`` (``pkg/msg/Name`` == ``pkg/Name``)."""
    return plain_type(a) == plain_type(b)
