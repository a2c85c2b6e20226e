"""Map files (``specs/map-format.md``): vector maps, EMC heightmap sidecars, EMC 2019 JSON.

All three load into one ``WorldMap``: wall segments as an ``(N, 4)`` array
``[x1, y1, x2, y2]`` in metres (world frame), objects, the start pose and the scoring
annotations. The file models are pydantic with ``extra="forbid"``; every refusal of the
format is an ``InputError`` naming the file, the line and the key path.

Heightmaps become segments by tracing the boundary between wall and free pixels and
merging collinear runs of pixel edges, so a straight wall of n pixels is one segment.
"""

from __future__ import annotations

import math
from collections.abc import Collection
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from pico_bt.core.confine import allowed_roots, confinement_message, is_confined
from pico_bt.core.io import ROBOT_RADIUS, FloatArray
from pico_bt.core.limits import MAX_COORD_M, MAX_JSON_BYTES, load_json, read_text_bounded
from pico_bt.core.problems import InputError, Problem
from pico_bt.core.yaml_source import LineIndex, load_yaml, pydantic_problems
from pico_bt.worlds.images import boundary_edges, read_image
from pico_bt.worlds.map_checks import polyline_problems, start_problems, wall_problems
from pico_bt.worlds.ros_maps import is_ros_map, read_ros_map

EMC_RESOLUTION = 0.025  # m per pixel of an EMC heightmap
FREE_PIXEL = 255  # EMC heightmaps: 255 is free space, anything darker is wall
ROS_FREE_PIXEL = 254  # what ROS map_saver writes for free cells

# m: a coordinate of a map (walls, objects, annotations, the start), finite and bounded
# (``pico_bt.core.limits.MAX_COORD_M``: 1e300 would overflow the pictures and the ray casts)
Coordinate = Annotated[float, Field(ge=-MAX_COORD_M, le=MAX_COORD_M)]
# rad: a heading; any finite angle means the same as its remainder, but 1e300 is a typo
Heading = Annotated[float, Field(ge=-100.0, le=100.0)]
# m/px: the coarsest raster resolution (a pixel wider than the robot hides doorways)
MAX_RESOLUTION_M = 1.0

Point = tuple[Coordinate, Coordinate]
Segment = tuple[Point, Point]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


class Pose(_Strict):
    x: Coordinate
    y: Coordinate
    yaw: Heading = 0.0


class Circle(_Strict):
    center: Point
    radius: Annotated[float, Field(gt=0.0, le=MAX_COORD_M)]


class Motion(_Strict):
    """An object that moves, as the course simulator's moving objects do: once PICO comes
    within ``trigger_radius`` of it, it moves (translating, m/s) until its centre is at
    ``to``; it waits while PICO is within ``safety_radius`` of it and in its way; with
    ``repeat`` it goes back and forth for ever."""

    to: Point = Field(description="where the object's centre goes, world frame (m)")
    speed: Annotated[float, Field(gt=0.0, le=5.0, description="m/s")] = 0.3
    trigger_radius: Annotated[float, Field(ge=0.0, description="m from the object")] = 1.5
    safety_radius: Annotated[float, Field(ge=0.0, description="m of clearance to PICO")] = 0.5
    repeat: bool = False


class MapObject(_Strict):
    name: str
    polygon: Annotated[list[Point], Field(min_length=3)] | None = None
    circle: Circle | None = None
    appears: Literal["always", "after_parking"] = "always"
    moves: Motion | None = None  # optional: the object moves (``Motion``)

    @model_validator(mode="after")
    def _one_shape(self) -> MapObject:
        if (self.polygon is None) == (self.circle is None):
            raise ValueError("an object needs exactly one of 'polygon' or 'circle'")
        if self.moves is not None and self.appears != "always":
            raise ValueError("a moving object must appear 'always'")
        return self


class RoomAnnotation(_Strict):
    name: str
    polygon: Annotated[list[Point], Field(min_length=3)]
    doors: list[Segment] = []


class Annotations(_Strict):
    corridor: Annotated[list[Point], Field(min_length=3)] | None = None
    rooms: list[RoomAnnotation] = []
    parking_wall: Segment | None = None
    object_room: str | None = None
    finish_line: Segment | None = None


# A mission's name: missions are plug-ins (``pico_bt.missions``); a loader given the
# installed names (``missions=``) refuses an unknown one with the closest name.
Mission = Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")]


class _MapHeader(_Strict):
    name: Annotated[str, Field(min_length=1)]
    description: Annotated[str, Field(min_length=1)]
    mission: Mission
    objects: list[MapObject] = []
    annotations: Annotations | None = None


class VectorMapFile(_MapHeader):
    start: Pose
    walls: list[Annotated[list[Point], Field(min_length=2)]]


class RasterMapFile(_MapHeader):
    image: str
    resolution: Annotated[float, Field(gt=0.0, le=MAX_RESOLUTION_M)] = EMC_RESOLUTION
    origin: Literal["emc"] = "emc"
    start: Pose = Pose(x=0.0, y=0.0, yaw=0.0)


class EmcJsonMapFile(_MapHeader):
    emc_json: str
    start: Pose = Pose(x=0.0, y=0.0, yaw=0.0)


class RosSidecarFile(_MapHeader):
    ros_map: str
    start: Pose = Pose(x=0.0, y=0.0, yaw=0.0)


class EmcPoint(BaseModel):
    """One point of an EMC 2019 JSON map (other keys are kept by the format, ignored here)."""

    model_config = ConfigDict(extra="allow", allow_inf_nan=False)

    x: Coordinate
    y: Coordinate


class EmcJson(BaseModel):
    """The EMC 2019 framework's JSON map: points, walls as index pairs, cabinets as boxes."""

    model_config = ConfigDict(extra="allow", allow_inf_nan=False)

    points: list[EmcPoint]
    walls: list[tuple[int, int]] = []
    cabinets: list[list[tuple[int, int]]] = []


@dataclass(frozen=True, eq=False)
class WorldMap:
    """A loaded map, whatever its file format."""

    name: str
    description: str
    mission: str | None  # None: a bare EMC JSON map, which names no mission of its own
    start: Pose
    walls: FloatArray  # (N, 4): x1, y1, x2, y2 in m
    objects: tuple[MapObject, ...] = ()
    annotations: Annotations = field(default_factory=Annotations)
    source: str = ""

    def object_segments(self, *, include_after_parking: bool = True) -> FloatArray:
        """Polygon objects as closed segment loops, ``(M, 4)``."""
        segs = [
            s
            for o in self.objects
            if o.polygon is not None and (include_after_parking or o.appears == "always")
            for s in polygon_segments(o.polygon)
        ]
        return np.asarray(segs, dtype=float).reshape(-1, 4)

    def object_circles(self, *, include_after_parking: bool = True) -> FloatArray:
        """Circle objects as ``(K, 3)``: cx, cy, r."""
        rows = [
            (o.circle.center[0], o.circle.center[1], o.circle.radius)
            for o in self.objects
            if o.circle is not None and (include_after_parking or o.appears == "always")
        ]
        return np.asarray(rows, dtype=float).reshape(-1, 3)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """xmin, ymin, xmax, ymax of the walls, m."""
        w = self.walls
        xs = np.concatenate([w[:, 0], w[:, 2]])
        ys = np.concatenate([w[:, 1], w[:, 3]])
        return float(xs.min()), float(ys.min()), float(xs.max()), float(ys.max())


def without_rooms(world: WorldMap, names: Collection[str]) -> WorldMap:
    """``world`` whose annotations no longer count the rooms ``names`` (rooms a fault closed
    off before the robot could reach them are not held against it when scoring)."""
    from dataclasses import replace

    kept = [r for r in world.annotations.rooms if r.name not in set(names)]
    return replace(world, annotations=world.annotations.model_copy(update={"rooms": kept}))


def polygon_segments(poly: list[Point] | FloatArray) -> FloatArray:
    """A closed polygon's edges as ``(n, 4)`` segments."""
    p = np.asarray(poly, dtype=float)
    q = np.roll(p, -1, axis=0)
    return np.hstack([p, q])


def polyline_segments(line: list[Point]) -> FloatArray:
    p = np.asarray(line, dtype=float)
    return np.hstack([p[:-1], p[1:]])


def point_segment_distance(p: FloatArray, segs: FloatArray) -> FloatArray:
    """Distance from point ``p`` (2,) to each segment of ``segs`` (N, 4), m."""
    a = segs[:, 0:2]
    d = segs[:, 2:4] - a
    len2 = np.einsum("ij,ij->i", d, d)
    t = np.where(len2 > 0, np.einsum("ij,ij->i", p - a, d) / np.where(len2 > 0, len2, 1), 0.0)
    t = np.clip(t, 0.0, 1.0)
    closest = a + d * t[:, None]
    return np.asarray(np.hypot(*(closest - p).T))


def point_in_polygon(p: Point | FloatArray, poly: list[Point] | FloatArray) -> bool:
    """Even-odd rule."""
    x, y = float(p[0]), float(p[1])
    v = np.asarray(poly, dtype=float)
    inside = False
    n = len(v)
    for i in range(n):
        x1, y1 = v[i]
        x2, y2 = v[(i + 1) % n]
        if (y1 > y) != (y2 > y):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            if xc > x:
                inside = not inside
    return inside


# --- heightmaps -------------------------------------------------------------------------


def heightmap_segments(wall: np.ndarray, resolution: float) -> FloatArray:
    """Wall/free pixel boundaries of a boolean wall image as merged segments, EMC frame.

    Pixel (row r, col c) has its centre at x = (H/2 - r - 0.5) * res, y = (W/2 - c - 0.5) * res
    (image centre = origin, image-up = +x, image-left = +y).
    """
    h, w = wall.shape
    e = boundary_edges(wall)  # c1, r1, c2, r2 in pixel-edge units
    return np.column_stack(
        [
            (h / 2 - e[:, 1]) * resolution,
            (w / 2 - e[:, 0]) * resolution,
            (h / 2 - e[:, 3]) * resolution,
            (w / 2 - e[:, 2]) * resolution,
        ]
    ).reshape(-1, 4)


def _read_heightmap(
    path: Path, value: str, index: LineIndex, roots: tuple[Path, ...]
) -> np.ndarray:
    """The grey levels of an EMC heightmap named by ``image:`` (255 free, darker wall)."""
    if not is_confined(path, roots):
        raise InputError([index.problem(("image",), confinement_message(value, path, roots))])
    gray, _ = read_image(path, index, "image")
    return gray


def _no_free_space(wall: np.ndarray, index: LineIndex, key: str) -> list[Problem]:
    if bool(wall.all()):
        return [
            index.problem(
                (key,), "the image has no free pixel: every cell is wall (or unknown), no room"
            )
        ]
    return []


# --- loading ----------------------------------------------------------------------------


def _emc_json_segments(data: Any, file: str, index: LineIndex | None = None) -> FloatArray:
    try:
        doc = EmcJson.model_validate(data)
    except ValidationError as exc:
        if index is not None:
            raise InputError(pydantic_problems(exc, index)) from None
        raise InputError(
            [Problem(file, None, ".".join(map(str, e["loc"])), e["msg"]) for e in exc.errors()]
        ) from None
    pts = np.asarray([[p.x, p.y] for p in doc.points], dtype=float).reshape(-1, 2)
    pairs = list(doc.walls) + [pair for cab in doc.cabinets for pair in cab]
    problems = []
    for k, (i, j) in enumerate(pairs):
        if not (0 <= i < len(pts) and 0 <= j < len(pts)):
            problems.append(Problem(file, None, f"walls[{k}]", f"index out of range: [{i}, {j}]"))
    if problems:
        raise InputError(problems)
    if not pairs:
        return np.zeros((0, 4))
    idx = np.asarray(pairs, dtype=int)
    return np.hstack([pts[idx[:, 0]], pts[idx[:, 1]]])


def _emc_json_start(data: Any) -> Pose:
    """The robot's start in a bare EMC 2019 JSON map: the centre of the file's own ``start``
    box when it has one (its origin can be a wall corner, as in the course's finalmap.json),
    else the origin; facing +x either way."""
    try:
        pts = data["points"]
        box = {i for pair in data["start"][0] for i in pair}
        xs = [float(pts[i]["x"]) for i in box]
        ys = [float(pts[i]["y"]) for i in box]
    except (KeyError, IndexError, TypeError, ValueError):
        return Pose(x=0.0, y=0.0, yaw=0.0)
    return Pose(x=sum(xs) / len(xs), y=sum(ys) / len(ys), yaw=0.0)


def _check_start(m: WorldMap, index: LineIndex) -> list[Problem]:
    problems: list[Problem] = []
    s = np.array([m.start.x, m.start.y])
    segs = np.vstack([m.walls, m.object_segments(include_after_parking=False)])
    if len(segs):
        d = point_segment_distance(s, segs)
        k = int(np.argmin(d))
        if d[k] < ROBOT_RADIUS:
            problems.append(
                index.problem(
                    ("start",),
                    f"start pose is {d[k]:.3f} m from a wall or object, closer than the robot "
                    f"radius {ROBOT_RADIUS} m (segment {np.round(segs[k], 3).tolist()}); "
                    "move the start into free space",
                )
            )
    for i, o in enumerate(m.objects):
        if o.appears != "always":
            continue
        inside = False
        if o.polygon is not None:
            inside = point_in_polygon(s, o.polygon)
        elif o.circle is not None:
            cx, cy = o.circle.center
            inside = math.hypot(s[0] - cx, s[1] - cy) < o.circle.radius + ROBOT_RADIUS
        if inside:
            problems.append(
                index.problem(("objects", i), f"start pose is inside object '{o.name}'")
            )
    if not problems and len(m.walls):  # clear of walls: is it inside them?
        problems += start_problems(m.start.x, m.start.y, segs, index)
    return problems


def _check_annotations(ann: Annotations | None, index: LineIndex) -> list[Problem]:
    if ann is None or ann.object_room is None:
        return []
    names = [r.name for r in ann.rooms]
    if ann.object_room in names:
        return []
    from pico_bt.core.problems import closest_name

    return [
        index.problem(
            ("annotations", "object_room"),
            f"object_room names room '{ann.object_room}', which is not among the rooms {names}",
            suggestion=closest_name(ann.object_room, names),
        )
    ]


def _check_mission(name: str, missions: Collection[str] | None, index: LineIndex) -> list[Problem]:
    if missions is None or name in missions:
        return []
    from pico_bt.core.problems import closest_name

    return [
        index.problem(
            ("mission",),
            f"unknown mission '{name}'; installed: {', '.join(sorted(missions)) or 'none'}",
            suggestion=closest_name(name, list(missions)),
        )
    ]


def load_map(
    path: str | Path,
    *,
    missions: Collection[str] | None = None,
    roots: tuple[Path, ...] | None = None,
) -> WorldMap:
    """Load any supported map file into a ``WorldMap``, checked as a whole (walls, start,
    annotations); refusals raise ``InputError``.

    ``missions``: the installed missions' names; when given, a map naming another is refused.
    ``roots``: the folders the files the map names may lie in (``pico_bt.core.confine``;
    default: the ones of ``path`` itself, as when the user names the map).
    """
    p = Path(path)
    roots = roots if roots is not None else allowed_roots(p)
    data, index = load_yaml(p)
    file = str(p)
    if not isinstance(data, dict):
        raise InputError([Problem(file, 1, "", "a map file must be a mapping of keys")])
    if "points" in data and "name" not in data:  # a bare EMC 2019 JSON map
        walls = _emc_json_segments(data, file, index)
        m = WorldMap(
            name=p.stem,
            description=f"EMC 2019 JSON map {p.name}",
            mission=None,
            start=_emc_json_start(data),
            walls=walls,
            source=file,
        )
        _refuse_any(wall_problems(walls, index, "walls") or _check_start(m, index))
        return m
    if is_ros_map(data):  # a bare ROS map_server map: no mission, start at the origin
        walls, wall_px, _ = read_ros_map(p, data, index, roots, "image")
        _refuse_any(_no_free_space(wall_px, index, "image"))
        m = WorldMap(
            name=p.stem,
            description=f"ROS map_server map {p.name}",
            mission=None,
            start=Pose(x=0.0, y=0.0, yaw=0.0),
            walls=walls,
            source=file,
        )
        _refuse_any(wall_problems(walls, index, "image") or _check_start(m, index))
        return m

    model: type[_MapHeader]
    if "image" in data:
        model = RasterMapFile
    elif "emc_json" in data:
        model = EmcJsonMapFile
    elif "ros_map" in data:
        model = RosSidecarFile
    else:
        model = VectorMapFile
    try:
        doc = model.model_validate(data)
    except ValidationError as exc:
        raise InputError(pydantic_problems(exc, index)) from None
    _refuse_any(_check_mission(doc.mission, missions, index))

    key = "walls"
    if isinstance(doc, VectorMapFile):
        _refuse_any(polyline_problems(doc.walls, index))
        walls = (
            np.vstack([polyline_segments(w) for w in doc.walls]) if doc.walls else np.zeros((0, 4))
        )
    elif isinstance(doc, RasterMapFile):
        key = "image"
        gray = _read_heightmap((p.parent / doc.image).resolve(), doc.image, index, roots)
        wall_px = gray < FREE_PIXEL
        problems = _no_free_space(wall_px, index, key)
        if problems and bool((gray == ROS_FREE_PIXEL).any()):
            problems = [
                index.problem(
                    (key,),
                    f"{problems[0].message}. Its free cells look like a ROS map_server image's "
                    f"({ROS_FREE_PIXEL}, where an EMC heightmap has {FREE_PIXEL}): name its "
                    "map_server YAML with 'ros_map:' instead of 'image:'",
                )
            ]
        _refuse_any(problems)
        walls = heightmap_segments(wall_px, doc.resolution)
    elif isinstance(doc, RosSidecarFile):
        key = "ros_map"
        walls = _sidecar_ros_map(p, doc.ros_map, index, roots)
    else:
        assert isinstance(doc, EmcJsonMapFile)
        key = "emc_json"
        walls = _sidecar_emc_json(p, doc.emc_json, index, roots)

    m = WorldMap(
        name=doc.name,
        description=doc.description,
        mission=doc.mission,
        start=doc.start,
        walls=walls,
        objects=tuple(doc.objects),
        annotations=doc.annotations or Annotations(),
        source=file,
    )
    _refuse_any(wall_problems(walls, index, key))
    _refuse_any(_check_start(m, index) + _check_annotations(doc.annotations, index))
    return m


def _refuse_any(problems: list[Problem]) -> None:
    if problems:
        raise InputError(problems)


def _named_file(p: Path, value: str, index: LineIndex, key: str, roots: tuple[Path, ...]) -> Path:
    target = (p.parent / value).resolve()
    if not is_confined(target, roots):
        raise InputError([index.problem((key,), confinement_message(value, target, roots))])
    if not target.is_file():
        raise InputError([index.problem((key,), f"file not found: {target}")])
    return target


def _sidecar_emc_json(p: Path, value: str, index: LineIndex, roots: tuple[Path, ...]) -> FloatArray:
    jpath = _named_file(p, value, index, "emc_json", roots)
    try:
        jdata = load_json(read_text_bounded(jpath, MAX_JSON_BYTES, "JSON map"), str(jpath))
    except InputError as exc:
        raise InputError(
            [index.problem(("emc_json",), f"not a readable JSON map: {exc}")]
        ) from None
    if not isinstance(jdata, dict):
        raise InputError([index.problem(("emc_json",), "a JSON map is an object with 'points'")])
    return _emc_json_segments(jdata, str(jpath))


def _sidecar_ros_map(p: Path, value: str, index: LineIndex, roots: tuple[Path, ...]) -> FloatArray:
    rpath = _named_file(p, value, index, "ros_map", roots)
    rdata, rindex = load_yaml(rpath)
    if not isinstance(rdata, dict) or not is_ros_map(rdata):
        raise InputError(
            [
                index.problem(
                    ("ros_map",),
                    f"{value} is not a map_server YAML (image, resolution, origin: [x, y, yaw])",
                )
            ]
        )
    walls, wall_px, _ = read_ros_map(rpath, rdata, rindex, roots, "image")
    _refuse_any(_no_free_space(wall_px, rindex, "image"))
    return walls
