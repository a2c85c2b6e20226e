"""``export --mcap``: a run as an MCAP file for Foxglove, with Foxglove's message schemas.

Written with the ``mcap`` package (pure Python, zstd chunks) in JSON encoding against the
JSON Schemas of ``foxglove_schemas``; why not ``foxglove-sdk``: its protobuf encoding stores a
scan's ranges as float64 (no smaller after zstd than the JSON below), its writer is a
process-wide logging context, and reading the file back would need a protobuf decoder too;
JSON is what any MCAP reader and a person with ``mcap cat`` can read.

Topics (frames as in ``series``):

=================  =========================  ==============================================
``/scan``          foxglove.LaserScan         every new scan, in ``base_link`` (localised) or
                                              ``base_link_odom`` when the run localises not
``/pose/true``     foxglove.PoseInFrame       the simulator's true pose, ``map`` (sim only)
``/pose/odometry`` foxglove.PoseInFrame       every new odometry message, ``odom``
``/pose/localised`` foxglove.PoseInFrame      the tree's ``/pose`` when it changed, ``start``
``/tf``            foxglove.FrameTransforms   map->start and map->odom (at the start pose),
                                              start->base_link, odom->base_link_odom,
                                              map->base_link_true
``/map``           foxglove.SceneUpdate       the map's walls and objects, once
``/command``       pico_bt.Command            the command sent, every tick
``/tree/nodes``    pico_bt.TreeNodes          the node table, once
``/tree/status``   pico_bt.TreeStatus         every node's status, every tick
``/speech``        foxglove.Log               what PICO said
``/events``        foxglove.Log               contacts, phases, safety take-overs
=================  =========================  ==============================================

Message times (log and publish time) are the IO clock's, in ns. A scan's ranges are written
with three decimals in a fixed width (``1.234``: reads back as the very float the run log
holds, ``mm / 1000``) when they are whole millimetres, else as ``repr`` floats. Scans go to
the file first, in chunks of their own (they compress better alone), then everything else;
MCAP's chunk index gives readers every topic in time order.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from mcap.writer import CompressionType, Writer

from pico_bt.core.io import LaserData
from pico_bt.export import foxglove_schemas as fs
from pico_bt.export.series import Pose, RunSeries

CHUNK_BYTES = 4 << 20  # zstd chunks of 4 MB: a few hundred scans share a window
MM_PER_M = 1000.0
MAX_MM = 10**9  # mm: longer "whole millimetre" readings are written as plain floats
NS_PER_S = 1_000_000_000
WALL_THICKNESS = 0.05  # m, lines of the map in Foxglove's 3D panel
WALL_COLOUR = {"r": 0.15, "g": 0.15, "b": 0.15, "a": 1.0}
OBJECT_COLOUR = {"r": 0.6, "g": 0.25, "b": 0.8, "a": 1.0}
ENCODING = "json"
SCHEMA_ENCODING = "jsonschema"


@dataclass
class McapStats:
    """What was written: messages per topic and the file's size."""

    messages: dict[str, int] = field(default_factory=dict)
    bytes: int = 0


def ns(t: float) -> int:
    return int(round(t * NS_PER_S))


def stamp(t: float) -> dict[str, int]:
    n = ns(t)
    return {"sec": n // NS_PER_S, "nsec": n % NS_PER_S}


def quaternion(yaw: float) -> dict[str, float]:
    return {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2.0), "w": math.cos(yaw / 2.0)}


def pose_json(p: Pose) -> dict[str, Any]:
    return {"position": {"x": p[0], "y": p[1], "z": 0.0}, "orientation": quaternion(p[2])}


def transform(t: float, parent: str, child: str, p: Pose) -> dict[str, Any]:
    return {
        "timestamp": stamp(t),
        "parent_frame_id": parent,
        "child_frame_id": child,
        "translation": {"x": p[0], "y": p[1], "z": 0.0},
        "rotation": quaternion(p[2]),
    }


# The frequent small messages as text templates (``%r`` of a float is its JSON form, as
# ``json.dumps`` writes it): five times faster than building and encoding a dict each.
_STAMP = '{"sec":%d,"nsec":%d}'
_POSE = '{"position":{"x":%r,"y":%r,"z":0.0},"orientation":{"x":0.0,"y":0.0,"z":%r,"w":%r}}'
_POSE_IN_FRAME = '{"timestamp":%s,"frame_id":"%s","pose":%s}'
_TRANSFORM = (
    '{"timestamp":%s,"parent_frame_id":"%s","child_frame_id":"%s",'
    '"translation":{"x":%r,"y":%r,"z":0.0},"rotation":{"x":0.0,"y":0.0,"z":%r,"w":%r}}'
)
_COMMAND = '{"timestamp":%s,"vx":%r,"vy":%r,"va":%r,"blind_reverse":%s}'
_STATUS = '{"timestamp":%s,"tick":%d,"statuses":"%s","ticked":[%s]}'


def stamp_text(t: float) -> str:
    return _STAMP % divmod(ns(t), NS_PER_S)


def pose_in_frame_text(t: float, frame: str, p: Pose) -> str:
    """A foxglove.PoseInFrame (``frame`` a plain name: no JSON escaping needed)."""
    h = float(p[2]) / 2.0
    pose = _POSE % (float(p[0]), float(p[1]), math.sin(h), math.cos(h))
    return _POSE_IN_FRAME % (stamp_text(t), frame, pose)


def transform_text(t: float, parent: str, child: str, p: Pose) -> str:
    h = float(p[2]) / 2.0
    return _TRANSFORM % (
        stamp_text(t),
        parent,
        child,
        float(p[0]),
        float(p[1]),
        math.sin(h),
        math.cos(h),
    )


def ranges_json(ranges: np.ndarray) -> str:
    """The JSON array of a scan's ranges (module docstring)."""
    r = np.asarray(ranges, dtype=np.float64)
    mm = np.round(r * MM_PER_M)
    if (
        len(r)
        and np.all(np.isfinite(r))
        and np.all(mm >= 0)
        and np.all(mm < MAX_MM)
        and np.array_equal(mm / MM_PER_M, r)
    ):
        return _fixed_width_mm(mm.astype(np.int64))
    return json.dumps([float(v) if math.isfinite(v) else None for v in r.tolist()])


def _fixed_width_mm(mm: np.ndarray) -> str:
    """``[  1.234, 12.345,...]``: every number in the same width (JSON allows the spaces),
    built as one byte array instead of a string per beam."""
    metres = mm // 1000
    width = max(1, len(str(int(metres.max()))))
    digits = np.empty((len(mm), width + 5), dtype=np.uint8)
    digits[:, width] = ord(".")
    frac = mm % 1000
    for k, div in enumerate((100, 10, 1)):
        digits[:, width + 1 + k] = ord("0") + (frac // div) % 10
    digits[:, width + 4] = ord(",")
    for k in range(width):  # integer part, right-aligned, leading spaces
        place = 10 ** (width - 1 - k)
        d = (metres // place) % 10
        digits[:, k] = np.where(metres >= place, ord("0") + d, ord(" "))
    digits[:, width - 1] = ord("0") + metres % 10  # units always written (0.123)
    body = digits.tobytes()[:-1].decode("ascii")
    return "[" + body + "]"


def scan_json(scan: LaserData, frame: str) -> bytes:
    end = scan.angle_min + scan.angle_increment * (len(scan.ranges) - 1)
    head = json.dumps(
        {
            "timestamp": stamp(scan.timestamp),
            "frame_id": frame,
            "pose": pose_json((0.0, 0.0, 0.0)),
            "start_angle": scan.angle_min,
            "end_angle": end,
            "intensities": [],
        },
        separators=(",", ":"),
    )
    return (head[:-1] + ',"ranges":' + ranges_json(scan.ranges) + "}").encode()


class _Out:
    def __init__(self, writer: Writer, stats: McapStats) -> None:
        self.writer = writer
        self.stats = stats
        self.schemas: dict[str, int] = {}
        self.channels: dict[str, int] = {}

    def channel(self, topic: str, schema: dict[str, Any]) -> int:
        if topic not in self.channels:
            name = schema["title"]
            if name not in self.schemas:
                self.schemas[name] = self.writer.register_schema(
                    name=name, encoding=SCHEMA_ENCODING, data=fs.schema_bytes(schema)
                )
            self.channels[topic] = self.writer.register_channel(
                topic=topic, message_encoding=ENCODING, schema_id=self.schemas[name]
            )
            self.stats.messages[topic] = 0
        return self.channels[topic]

    def write(
        self, topic: str, schema: dict[str, Any], t: float, body: bytes | dict[str, Any]
    ) -> None:
        cid = self.channel(topic, schema)
        data = body if isinstance(body, bytes) else json.dumps(body, separators=(",", ":")).encode()
        n = ns(t)
        self.writer.add_message(channel_id=cid, log_time=n, data=data, publish_time=n)
        self.stats.messages[topic] += 1


def _walls_scene(series: RunSeries, t: float, objects: list[list[float]]) -> dict[str, Any]:
    def lines(segs: list[Any], colour: dict[str, float]) -> dict[str, Any]:
        pts = [{"x": float(s[k]), "y": float(s[k + 1]), "z": 0.0} for s in segs for k in (0, 2)]
        return {
            "type": fs.LINE_TYPES["LINE_LIST"],
            "pose": pose_json((0.0, 0.0, 0.0)),
            "thickness": WALL_THICKNESS,
            "scale_invariant": False,
            "points": pts,
            "color": colour,
            "colors": [],
            "indices": [],
        }

    entities: list[tuple[str, list[Any], dict[str, float]]] = [
        ("walls", list(series.walls), WALL_COLOUR),
        ("objects", list(objects), OBJECT_COLOUR),
    ]
    return {
        "deletions": [],
        "entities": [
            {
                "timestamp": stamp(t),
                "frame_id": "map",
                "id": name,
                "lifetime": {"sec": 0, "nsec": 0},
                "frame_locked": True,
                "lines": [lines(segs, colour)] if segs else [],
            }
            for name, segs, colour in entities
            if segs
        ],
    }


def write_mcap(
    series: RunSeries, path: Path, objects: list[list[float]] | None = None
) -> McapStats:
    """Write ``series`` to ``path`` (atomically: a ``.part`` file renamed at the end)."""
    stats = McapStats()
    t0 = min([s.timestamp for s in series.scans[:1]] + [t for t, *_ in series.statuses[:1]] + [0.0])
    tmp = path.with_name(path.name + ".part")
    with tmp.open("wb") as f:
        writer = Writer(f, chunk_size=CHUNK_BYTES, compression=CompressionType.ZSTD)
        writer.start(profile="", library="pico-bt")
        out = _Out(writer, stats)
        out.write("/map", fs.SCENE_UPDATE, t0, _walls_scene(series, t0, objects or []))
        out.write("/tree/nodes", fs.TREE_NODES, t0, {"nodes": series.nodes})
        static = [
            transform(t0, "map", "start", series.start),
            transform(t0, "map", "odom", series.start),
        ]
        out.write("/tf", fs.FRAME_TRANSFORMS, t0, {"transforms": static})
        _write_series(out, series)
        writer.finish()
    tmp.replace(path)
    stats.bytes = path.stat().st_size
    return stats


def _write_series(out: _Out, series: RunSeries) -> None:
    scan_frame = "base_link" if series.localised else "base_link_odom"
    # every message in time order: (time, order, (topic, schema, body)); the transforms of
    # one time go in one FrameTransforms message
    items: list[tuple[float, int, Any]] = []
    tf: dict[float, list[str]] = {}

    def pose_msg(topic: str, t: float, frame: str, child: str, p: Pose, order: int) -> None:
        items.append(
            (t, order, (topic, fs.POSE_IN_FRAME, pose_in_frame_text(t, frame, p).encode()))
        )
        tf.setdefault(t, []).append(transform_text(t, frame, child, p))

    for s in series.scans:
        items.append((s.timestamp, 0, ("/scan", fs.LASER_SCAN, scan_json(s, scan_frame))))
    for o in series.odometry:
        pose_msg("/pose/odometry", o.timestamp, "odom", "base_link_odom", (o.x, o.y, o.a), 1)
    for t, p in series.truth:
        pose_msg("/pose/true", t, "map", "base_link_true", p, 2)
    for t, p in series.localised:
        pose_msg("/pose/localised", t, "start", "base_link", p, 3)
    for t, transforms in tf.items():
        body = ('{"transforms":[' + ",".join(transforms) + "]}").encode()
        items.append((t, 4, ("/tf", fs.FRAME_TRANSFORMS, body)))
    for t, c in series.commands:
        text = _COMMAND % (
            stamp_text(t),
            float(c.vx),
            float(c.vy),
            float(c.va),
            "true" if c.blind_reverse else "false",
        )
        items.append((t, 5, ("/command", fs.COMMAND, text.encode())))
    for t, tick, codes, ticked in series.statuses:
        text = _STATUS % (stamp_text(t), tick, codes, ",".join(map(str, ticked)))
        items.append((t, 6, ("/tree/status", fs.TREE_STATUS, text.encode())))
    for t, text in series.speech:
        items.append((t, 7, ("/speech", fs.LOG, _log(t, "INFO", text, "speech"))))
    for t, ev in series.events:
        kind = str(ev.get("kind", "event"))
        level = "WARNING" if kind == "contact" and not ev.get("parking") else "INFO"
        msg = json.dumps({k: v for k, v in ev.items() if k != "kind"}, separators=(",", ":"))
        items.append((t, 8, ("/events", fs.LOG, _log(t, level, msg, kind))))
    # scans first (module docstring), then by time; the position breaks ties
    keyed = [(order != 0, t, order, k) for k, (t, order, _) in enumerate(items)]
    keyed.sort()
    for _, t, _, k in keyed:
        topic, schema, body = items[k][2]
        out.write(topic, schema, t, body)


def _log(t: float, level: str, message: str, name: str) -> dict[str, Any]:
    return {
        "timestamp": stamp(t),
        "level": fs.LOG_LEVELS[level],
        "message": message,
        "name": name,
        "file": "",
        "line": 0,
    }
