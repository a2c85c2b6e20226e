"""Map files (``specs/map-format.md``): vector maps, EMC heightmap sidecars, EMC 2019 JSON.

All three load into one ``WorldMap``: wall segments as an ``(N, 4)`` array
``[x1, y1, x2, y2]`` in metres (world frame), objects, the start pose and the scoring
annotations. The file models are pydantic with ``extra="forbid"``; every refusal of the
format is an ``InputError`` naming the file, the line and the key path.

Heightmaps become segments by tracing the boundary between wall and free pixels and
merging collinear runs of pixel edges, so a straight wall of n pixels is one segment.
"""

from __future__ import annotations

import json
import math
from collections.abc import Collection
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from pico_bt.core.io import ROBOT_RADIUS, FloatArray
from pico_bt.core.problems import InputError, Problem
from pico_bt.core.yaml_source import LineIndex, load_yaml, pydantic_problems

EMC_RESOLUTION = 0.025  # m per pixel of an EMC heightmap
FREE_PIXEL = 255  # EMC heightmaps: 255 is free space, anything darker is wall

Point = tuple[float, float]
Segment = tuple[Point, Point]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


class Pose(_Strict):
    x: float
    y: float
    yaw: float = 0.0


class Circle(_Strict):
    center: Point
    radius: Annotated[float, Field(gt=0.0)]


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
    resolution: Annotated[float, Field(gt=0.0)] = EMC_RESOLUTION
    origin: Literal["emc"] = "emc"
    start: Pose = Pose(x=0.0, y=0.0, yaw=0.0)


class EmcJsonMapFile(_MapHeader):
    emc_json: str
    start: Pose = Pose(x=0.0, y=0.0, yaw=0.0)


class EmcJson(BaseModel):
    """The EMC 2019 framework's JSON map: points, walls as index pairs, cabinets as boxes."""

    model_config = ConfigDict(extra="allow", allow_inf_nan=False)

    points: list[dict[str, float]]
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
    segs: list[tuple[float, float, float, float]] = []

    def x_of_row_edge(r: int) -> float:  # edge above row r
        return (h / 2 - r) * resolution

    def y_of_col_edge(c: int) -> float:  # edge left of column c
        return (w / 2 - c) * resolution

    # horizontal edges (between rows r-1 and r), runs along columns
    diff_rows = wall[1:, :] != wall[:-1, :]  # (h-1, w): edge above row r = i+1
    for i in np.flatnonzero(diff_rows.any(axis=1)):
        for c0, c1 in _runs(diff_rows[i]):
            x = x_of_row_edge(int(i) + 1)
            segs.append((x, y_of_col_edge(c0), x, y_of_col_edge(c1)))
    # vertical edges (between cols c-1 and c), runs along rows
    diff_cols = wall[:, 1:] != wall[:, :-1]  # (h, w-1): edge left of col j+1
    for j in np.flatnonzero(diff_cols.any(axis=0)):
        for r0, r1 in _runs(diff_cols[:, j]):
            y = y_of_col_edge(int(j) + 1)
            segs.append((x_of_row_edge(r0), y, x_of_row_edge(r1), y))
    return np.asarray(segs, dtype=float).reshape(-1, 4)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Half-open index runs [start, stop) where ``mask`` is True."""
    m = np.concatenate([[False], mask.astype(bool), [False]])
    d = np.diff(m.astype(np.int8))
    starts = np.flatnonzero(d == 1)
    stops = np.flatnonzero(d == -1)
    return list(zip(starts.tolist(), stops.tolist(), strict=True))


def _read_heightmap(path: Path, file: str, index: LineIndex) -> np.ndarray:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as im:
            gray = np.asarray(im.convert("L"))
    except FileNotFoundError:
        raise InputError([index.problem(("image",), f"image not found: {path}")]) from None
    except (UnidentifiedImageError, OSError, ValueError) as exc:
        raise InputError(
            [index.problem(("image",), f"image is not a readable grayscale picture: {exc}")]
        ) from None
    return gray < FREE_PIXEL


# --- loading ----------------------------------------------------------------------------


def _emc_json_segments(data: Any, file: str) -> FloatArray:
    try:
        doc = EmcJson.model_validate(data)
    except ValidationError as exc:
        raise InputError(
            [Problem(file, None, ".".join(map(str, e["loc"])), e["msg"]) for e in exc.errors()]
        ) from None
    pts = np.asarray([[p["x"], p["y"]] for p in doc.points], dtype=float)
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
    problems = []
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


def load_map(path: str | Path, *, missions: Collection[str] | None = None) -> WorldMap:
    """Load any supported map file into a ``WorldMap``; refusals raise ``InputError``.

    ``missions``: the installed missions' names; when given, a map naming another is refused.
    """
    p = Path(path)
    data, index = load_yaml(p)
    file = str(p)
    if not isinstance(data, dict):
        raise InputError([Problem(file, 1, "", "a map file must be a mapping of keys")])
    if "points" in data and "name" not in data:  # a bare EMC 2019 JSON map
        walls = _emc_json_segments(data, file)
        m = WorldMap(
            name=p.stem,
            description=f"EMC 2019 JSON map {p.name}",
            mission=None,
            start=_emc_json_start(data),
            walls=walls,
            source=file,
        )
        problems = _check_start(m, index)
        if problems:
            raise InputError(problems)
        return m

    model: type[_MapHeader]
    if "image" in data:
        model = RasterMapFile
    elif "emc_json" in data:
        model = EmcJsonMapFile
    else:
        model = VectorMapFile
    try:
        doc = model.model_validate(data)
    except ValidationError as exc:
        raise InputError(pydantic_problems(exc, index)) from None
    unknown = _check_mission(doc.mission, missions, index)
    if unknown:
        raise InputError(unknown)

    if isinstance(doc, VectorMapFile):
        walls = (
            np.vstack([polyline_segments(w) for w in doc.walls]) if doc.walls else np.zeros((0, 4))
        )
    elif isinstance(doc, RasterMapFile):
        wall_px = _read_heightmap(p.parent / doc.image, file, index)
        walls = heightmap_segments(wall_px, doc.resolution)
    else:
        assert isinstance(doc, EmcJsonMapFile)
        jpath = p.parent / doc.emc_json
        try:
            jdata = json.loads(jpath.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise InputError([index.problem(("emc_json",), f"file not found: {jpath}")]) from None
        except (OSError, ValueError) as exc:
            raise InputError(
                [index.problem(("emc_json",), f"not a readable JSON map: {exc}")]
            ) from None
        walls = _emc_json_segments(jdata, str(jpath))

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
    problems = _check_start(m, index) + _check_annotations(doc.annotations, index)
    if problems:
        raise InputError(problems)
    return m
