"""Small hand-made worlds for the simulator tests."""

from __future__ import annotations

import numpy as np

from pico_bt.worlds.maps import Annotations, MapObject, Pose, WorldMap, polygon_segments

ROOM_W = 4.0  # m, x extent of the box room
ROOM_H = 3.0  # m, y extent


def box_map(
    start: tuple[float, float, float] = (1.0, 1.5, 0.0),
    objects: tuple[MapObject, ...] = (),
    annotations: Annotations | None = None,
    width: float = ROOM_W,
    height: float = ROOM_H,
) -> WorldMap:
    """A closed rectangular room [0, width] x [0, height]."""
    walls = polygon_segments([(0.0, 0.0), (width, 0.0), (width, height), (0.0, height)])
    return WorldMap(
        name="box",
        description="A closed rectangular room for simulator tests.",
        mission="escape_room",
        start=Pose(x=start[0], y=start[1], yaw=start[2]),
        walls=walls,
        objects=objects,
        annotations=annotations or Annotations(),
    )


def open_map(walls: list[tuple[float, float, float, float]], start=(0.0, 0.0, 0.0)) -> WorldMap:
    """A world of free-standing segments."""
    return WorldMap(
        name="open",
        description="Free-standing segments for simulator tests.",
        mission="escape_room",
        start=Pose(x=start[0], y=start[1], yaw=start[2]),
        walls=np.asarray(walls, dtype=float).reshape(-1, 4),
    )


def box_distances(
    x: float, y: float, world_angles: np.ndarray, width: float = ROOM_W, height: float = ROOM_H
) -> np.ndarray:
    """Exact distance from (x, y) inside the box to its boundary along each world angle."""
    c, s = np.cos(world_angles), np.sin(world_angles)
    with np.errstate(divide="ignore"):
        tx = np.where(c > 0, (width - x) / c, np.where(c < 0, -x / c, np.inf))
        ty = np.where(s > 0, (height - y) / s, np.where(s < 0, -y / s, np.inf))
    return np.minimum(tx, ty)
