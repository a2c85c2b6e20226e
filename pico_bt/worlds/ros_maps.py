"""ROS ``map_server`` maps (``specs/map-format.md``, "ROS map_server maps"): read and write.

A map_server map is a YAML file beside an image (PGM or PNG), as the course's simulator
(since 2023), Stage, Gazebo and every ROS navigation stack use them. The YAML holds
``image``, ``resolution`` (m/px), ``origin: [x, y, yaw]`` (the pose of the image's lower-left
pixel corner in the world: image-right = +x, image-up = +y), ``negate``, ``occupied_thresh``,
``free_thresh`` and optionally ``mode`` (``trinary`` default, ``scale``, ``raw``).

A pixel's occupancy follows Nav2's ``map_io`` (and ROS 1's map_server): with ``shade`` the
pixel's grey level over 255, ``p = 1 - shade`` (``p = shade`` when ``negate``); in
``trinary`` and ``scale`` mode ``p > occupied_thresh`` is occupied, ``p < free_thresh`` free,
anything between unknown (``scale`` would give it a cost; a transparent pixel is unknown);
in ``raw`` mode the grey value itself is the occupancy in percent (0..100; above 100
unknown), compared with the same thresholds. pico-bt's simulator knows only wall and free:
unknown is wall (the robot must not drive into what the map does not know), so free cells
(typically 254, not 255) are free and everything else is wall.

``write_ros_map`` draws any ``WorldMap`` in this format (walls and the objects that are
always there as occupied 0, everything else free 254, at ``resolution``), readable back by
``read_ros_map`` and by map_server.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from pico_bt.core.confine import confinement_message, is_confined
from pico_bt.core.io import FloatArray
from pico_bt.core.limits import MAX_COORD_M
from pico_bt.core.problems import InputError
from pico_bt.core.yaml_source import LineIndex, pydantic_problems
from pico_bt.worlds.images import boundary_edges, read_image

# map_server's defaults (ROS wiki map_server, Nav2 map_io): the thresholds of a map_saver map
DEFAULT_OCCUPIED_THRESH = 0.65
DEFAULT_FREE_THRESH = 0.196
# the grey values map_saver writes: occupied, free (254, not 255), unknown
OCCUPIED_VALUE, FREE_VALUE, UNKNOWN_VALUE = 0, 254, 205
# m/px: the resolution an exported map has unless asked: the EMC simulator's, fine enough that
# a wall moves at most 12.5 mm (half a pixel), within the parking contact tolerance
EXPORT_RESOLUTION = 0.025
# m: free margin around the walls in an exported image
EXPORT_MARGIN_M = 1.0
# px: the drawn thickness of a wall in an exported image: one pixel keeps the wall within half
# a pixel of where it was (a diagonal line of pixels still blocks rays and the robot)
EXPORT_WALL_PX = 1
# m/px: the coarsest resolution accepted (a pixel wider than the robot hides doorways)
MAX_RESOLUTION = 1.0

Coordinate = Annotated[float, Field(ge=-MAX_COORD_M, le=MAX_COORD_M, allow_inf_nan=False)]


class RosMapFile(BaseModel):
    """A map_server YAML file (every key map_server reads; others are refused)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)

    image: Annotated[str, Field(min_length=1)]
    resolution: Annotated[float, Field(gt=0.0, le=MAX_RESOLUTION)]
    origin: tuple[Coordinate, Coordinate, Annotated[float, Field(ge=-100.0, le=100.0)]]
    negate: Literal[0, 1, True, False] = 0
    occupied_thresh: Annotated[float, Field(ge=0.0, le=1.0)] = DEFAULT_OCCUPIED_THRESH
    free_thresh: Annotated[float, Field(ge=0.0, le=1.0)] = DEFAULT_FREE_THRESH
    mode: Literal["trinary", "scale", "raw"] = "trinary"


def is_ros_map(data: dict[str, Any]) -> bool:
    """A bare map_server YAML: an image with a numeric ``origin`` and no pico-bt ``name``."""
    return "image" in data and isinstance(data.get("origin"), list) and "name" not in data


def occupancy_walls(gray: np.ndarray, alpha: np.ndarray | None, spec: RosMapFile) -> np.ndarray:
    """Which pixels are walls (occupied or unknown) under map_server's rules."""
    g = gray.astype(np.float64)
    if spec.mode == "raw":
        percent = g  # the grey value is the occupancy in percent
        known = percent <= 100.0
        p = percent / 100.0
    else:
        shade = g / 255.0
        p = shade if spec.negate else 1.0 - shade
        known = np.ones(g.shape, dtype=bool)
        if alpha is not None:
            known &= alpha == 255
    free = known & (p < spec.free_thresh)
    return np.asarray(~free)


def read_ros_map(
    path: Path, data: dict[str, Any], index: LineIndex, roots: tuple[Path, ...], key: str
) -> tuple[FloatArray, np.ndarray, RosMapFile]:
    """The wall segments (world frame), the wall image and the model of a map_server YAML.

    ``key``: where problems point in the file that named it (``image`` in the map_server
    YAML, or the sidecar's ``ros_map``)."""
    try:
        spec = RosMapFile.model_validate(data)
    except ValidationError as exc:
        raise InputError(pydantic_problems(exc, index)) from None
    if spec.free_thresh > spec.occupied_thresh:
        raise InputError(
            [
                index.problem(
                    ("free_thresh",),
                    f"free_thresh {spec.free_thresh} is above occupied_thresh "
                    f"{spec.occupied_thresh}",
                )
            ]
        )
    image = (path.parent / spec.image).resolve()
    if not is_confined(image, roots):
        raise InputError([index.problem(("image",), confinement_message(spec.image, image, roots))])
    gray, alpha = read_image(image, index, "image")
    wall = occupancy_walls(gray, alpha, spec)
    return ros_segments(wall, spec.resolution, spec.origin), wall, spec


def ros_segments(
    wall: np.ndarray, resolution: float, origin: tuple[float, float, float]
) -> FloatArray:
    """Wall/free boundaries of a map_server image as world segments.

    Edge coordinates (col c, row r from the top) map to x = c * res, y = (H - r) * res in the
    map frame, then rotate by the origin's yaw and shift to its x, y."""
    h = wall.shape[0]
    edges = boundary_edges(wall)  # (N, 4): c1, r1, c2, r2 in pixel-edge units
    x = edges[:, [0, 2]] * resolution
    y = (h - edges[:, [1, 3]]) * resolution
    ox, oy, yaw = origin
    c, s = math.cos(yaw), math.sin(yaw)
    wx, wy = ox + c * x - s * y, oy + s * x + c * y
    return np.column_stack([wx[:, 0], wy[:, 0], wx[:, 1], wy[:, 1]])


def world_to_pixels(xy: FloatArray, xmin: float, ymax: float, resolution: float) -> FloatArray:
    """World points to image coordinates (x right, y down) of an exported map."""
    return np.column_stack([(xy[:, 0] - xmin) / resolution, (ymax - xy[:, 1]) / resolution])


def write_ros_map(world: Any, folder: Path, resolution: float = EXPORT_RESOLUTION) -> list[Path]:
    """Write ``world`` as ``NAME.yaml`` + ``NAME.pgm`` (map_server) in ``folder``, plus a
    pico-bt sidecar ``NAME.pico.yaml`` (mission, start, the after-parking objects and the
    annotations) when the map names a mission. Returns the files written (atomically)."""
    import yaml
    from PIL import Image, ImageDraw

    from pico_bt.core.files import atomic_path, atomic_write_text

    segs = np.vstack([world.walls, world.object_segments(include_after_parking=False)])
    xmin, ymin, xmax, ymax = world.bounds
    # half a pixel off the margin: walls on round coordinates run through pixel centres, so
    # the traced boundaries lie half a pixel either side of them
    xmin, ymin = xmin - EXPORT_MARGIN_M - resolution / 2, ymin - EXPORT_MARGIN_M - resolution / 2
    xmax, ymax = xmax + EXPORT_MARGIN_M, ymax + EXPORT_MARGIN_M
    w = int(math.ceil((xmax - xmin) / resolution))
    h = int(math.ceil((ymax - ymin) / resolution))
    ymax = ymin + h * resolution  # the image's top edge, so the origin is its lower-left
    img = Image.new("L", (w, h), FREE_VALUE)
    draw = ImageDraw.Draw(img)
    width = EXPORT_WALL_PX
    for x1, y1, x2, y2 in segs:
        a, b = world_to_pixels(np.array([[x1, y1], [x2, y2]]), xmin, ymax, resolution)
        draw.line([tuple(a), tuple(b)], fill=OCCUPIED_VALUE, width=width)
    for cx, cy, r in world.object_circles(include_after_parking=False):
        (px, py), pr = (
            world_to_pixels(np.array([[cx, cy]]), xmin, ymax, resolution)[0],
            r / resolution,
        )
        draw.ellipse([px - pr, py - pr, px + pr, py + pr], fill=OCCUPIED_VALUE)
    name = world.name or "map"
    folder.mkdir(parents=True, exist_ok=True)
    pgm, ros_yaml = folder / f"{name}.pgm", folder / f"{name}.yaml"
    with atomic_path(pgm, suffix=".pgm") as tmp:
        img.save(tmp, format="PPM")  # Pillow writes a grey image as binary PGM (P5)
    doc = {
        "image": pgm.name,
        "resolution": resolution,
        "origin": [round(xmin, 6), round(ymin, 6), 0.0],
        "negate": 0,
        "occupied_thresh": DEFAULT_OCCUPIED_THRESH,
        "free_thresh": DEFAULT_FREE_THRESH,
        "mode": "trinary",
    }
    atomic_write_text(ros_yaml, yaml.safe_dump(doc, sort_keys=False))
    written = [ros_yaml, pgm]
    if world.mission is not None:
        sidecar: dict[str, Any] = {
            "name": name,
            "description": world.description,
            "mission": world.mission,
            "ros_map": ros_yaml.name,
            "start": world.start.model_dump(),
        }
        later = [o.model_dump(exclude_none=True) for o in world.objects if o.appears != "always"]
        if later:
            sidecar["objects"] = later
        ann = world.annotations.model_dump(exclude_none=True, exclude_defaults=True)
        if ann:
            sidecar["annotations"] = ann
        side = folder / f"{name}.pico.yaml"
        text = "# a pico-bt map: the mission's fields over the map_server map beside it\n"
        atomic_write_text(side, text + yaml.safe_dump(_plain(sidecar), sort_keys=False))
        written.append(side)
    return written


def _plain(value: Any) -> Any:
    """Tuples to lists, so ``yaml.safe_dump`` writes plain YAML."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value
