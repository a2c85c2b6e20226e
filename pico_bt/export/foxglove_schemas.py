"""Foxglove's message schemas as JSON Schemas, for MCAP channels with JSON encoding.

The field names, types and enums are those of Foxglove's schema reference
(docs.foxglove.dev, "Message schemas": ``foxglove.LaserScan``, ``foxglove.PoseInFrame``,
``foxglove.FrameTransforms``, ``foxglove.SceneUpdate``, ``foxglove.Log``); a time is
``{"sec", "nsec"}``, as Foxglove reads it in JSON. Only the fields this export writes are
listed as required; the rest of each schema is left out (Foxglove names the type by the
schema's name and reads the fields it knows).
"""

from __future__ import annotations

import json
from typing import Any

TIME: dict[str, Any] = {
    "type": "object",
    "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}},
}
VECTOR3 = {
    "type": "object",
    "properties": {k: {"type": "number"} for k in ("x", "y", "z")},
}
QUATERNION = {
    "type": "object",
    "properties": {k: {"type": "number"} for k in ("x", "y", "z", "w")},
}
POSE = {"type": "object", "properties": {"position": VECTOR3, "orientation": QUATERNION}}
COLOR = {"type": "object", "properties": {k: {"type": "number"} for k in ("r", "g", "b", "a")}}
NUMBERS = {"type": "array", "items": {"type": "number"}}


def _schema(name: str, description: str, properties: dict[str, Any]) -> dict[str, Any]:
    return {
        "title": name,
        "description": description,
        "type": "object",
        "properties": properties,
    }


LASER_SCAN = _schema(
    "foxglove.LaserScan",
    "A single scan from a planar laser range-finder",
    {
        "timestamp": TIME,
        "frame_id": {"type": "string"},
        "pose": POSE,
        "start_angle": {"type": "number"},
        "end_angle": {"type": "number"},
        "ranges": NUMBERS,
        "intensities": NUMBERS,
    },
)
POSE_IN_FRAME = _schema(
    "foxglove.PoseInFrame",
    "A timestamped pose for an object or reference frame in 3D space",
    {"timestamp": TIME, "frame_id": {"type": "string"}, "pose": POSE},
)
FRAME_TRANSFORM = _schema(
    "foxglove.FrameTransform",
    "A transform between two reference frames in 3D space",
    {
        "timestamp": TIME,
        "parent_frame_id": {"type": "string"},
        "child_frame_id": {"type": "string"},
        "translation": VECTOR3,
        "rotation": QUATERNION,
    },
)
FRAME_TRANSFORMS = _schema(
    "foxglove.FrameTransforms",
    "An array of FrameTransform messages",
    {"transforms": {"type": "array", "items": FRAME_TRANSFORM}},
)
LINE_TYPES = {"LINE_STRIP": 0, "LINE_LOOP": 1, "LINE_LIST": 2}
LINE_PRIMITIVE = {
    "title": "foxglove.LinePrimitive",
    "type": "object",
    "properties": {
        "type": {"type": "integer", "enum": list(LINE_TYPES.values())},
        "pose": POSE,
        "thickness": {"type": "number"},
        "scale_invariant": {"type": "boolean"},
        "points": {"type": "array", "items": VECTOR3},
        "color": COLOR,
        "colors": {"type": "array", "items": COLOR},
        "indices": {"type": "array", "items": {"type": "integer"}},
    },
}
SCENE_UPDATE = _schema(
    "foxglove.SceneUpdate",
    "An update to the entities displayed in a 3D scene",
    {
        "deletions": {"type": "array", "items": {"type": "object"}},
        "entities": {
            "type": "array",
            "items": {
                "title": "foxglove.SceneEntity",
                "type": "object",
                "properties": {
                    "timestamp": TIME,
                    "frame_id": {"type": "string"},
                    "id": {"type": "string"},
                    "lifetime": {
                        "type": "object",
                        "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}},
                    },
                    "frame_locked": {"type": "boolean"},
                    "lines": {"type": "array", "items": LINE_PRIMITIVE},
                },
            },
        },
    },
)
LOG_LEVELS = {"UNKNOWN": 0, "DEBUG": 1, "INFO": 2, "WARNING": 3, "ERROR": 4, "FATAL": 5}
LOG = _schema(
    "foxglove.Log",
    "A log message",
    {
        "timestamp": TIME,
        "level": {"type": "integer", "enum": list(LOG_LEVELS.values())},
        "message": {"type": "string"},
        "name": {"type": "string"},
        "file": {"type": "string"},
        "line": {"type": "integer"},
    },
)
# pico-bt's own JSON messages (no Foxglove schema fits): the command and the tree.
COMMAND = _schema(
    "pico_bt.Command",
    "The base velocity reference sent after a tick: m/s, m/s, rad/s in the robot frame",
    {
        "timestamp": TIME,
        "vx": {"type": "number"},
        "vy": {"type": "number"},
        "va": {"type": "number"},
        "blind_reverse": {"type": "boolean"},
    },
)
TREE_NODES = _schema(
    "pico_bt.TreeNodes",
    "The tree's nodes in preorder: index, unique path and type",
    {"nodes": {"type": "array", "items": {"type": "object"}}},
)
TREE_STATUS = _schema(
    "pico_bt.TreeStatus",
    "Every node's status during one tick, one letter per node in preorder "
    "(S success, F failure, R running, I invalid), and the nodes ticked, in order",
    {
        "timestamp": TIME,
        "tick": {"type": "integer"},
        "statuses": {"type": "string"},
        "ticked": {"type": "array", "items": {"type": "integer"}},
    },
)


def schema_bytes(schema: dict[str, Any]) -> bytes:
    return json.dumps(schema, separators=(",", ":")).encode()
