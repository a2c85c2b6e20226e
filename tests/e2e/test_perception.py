"""Perception against simulator ground truth: corners and doors of the four hospital maps.

At fixed poses in every room and along the hallway of ``maps/hospital*.yaml``, under both
simulator profiles, PICO stands still for 10 scans (``SimIO``, 0.1 s apart); each scan goes
through ``features.extract_features`` and the ten through ``averaging.average_features``.
Detections are moved to the world frame with the *true* pose (this tests perception, not
localisation) and matched to the map's ground truth by nearest neighbour within
``MATCH_DISTANCE``.

Ground truth (``map_truth``, ``visible_truth``):

* **corners**: the vertices of the annotated room polygons and of the corridor polygon,
  except door jambs. A vertex is a corner *from a pose* only if the walls meeting there
  turn as seen from that side: the wall arms leaving the vertex (from ``world.walls``) cut
  the plane into sectors, and the sector the robot stands in must not be straight (a room
  corner on the hallway wall is a plain wall seen from the hallway). It is *visible* when
  it also lies in the laser's field of view (-2..+2 rad), within ``VISIBLE_RANGE`` and in
  clear line of sight (a ray cast with ``sim.laser.cast_rays`` against the walls reaches at
  least its distance less ``LOS_SLACK``);
* **doors**: the annotated door segments (their endpoints are the jambs), visible when both
  jambs are, and the line of sight to the door's centre is at most ``MAX_DOOR_INCIDENCE``
  off the door's normal.

A detection is *false* when it matches no true feature at all (visible or not: a corner
seen outside the visibility rules is still a real corner); a visible true feature that no
detection matches is a *miss*. Targets (issue 3): after averaging under ``emc2018``, median
corner error <= 3 cm and median door-endpoint error <= 5 cm over all poses of all maps; no
false doors after averaging under either profile. Run with ``-s`` to see the figures.

Known misses (not failures): doors whose far jamb sits at the edge of the field of view, so
no wall beyond it is seen to rejoin (hospital_small, hallway 3 along and B offset); corners
at the far end of a hallway seen at grazing incidence; a corner on a 0.1 m wall stub
(hospital_chain, (4.0, 3.65)). ``test_jamb_beside_a_short_wall_stub`` guards a detection
bug found here (the door's jamb beside that stub was placed 10 cm off) and since fixed.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np
import pytest

from pico_bt.core.io import PICO_ANGLE_MAX, PICO_ANGLE_MIN, FloatArray
from pico_bt.core.scan import scan_to_points
from pico_bt.perception.averaging import AveragedFeatures, average_features
from pico_bt.perception.features import ScanFeatures, extract_features, to_frame
from pico_bt.sim.laser import cast_rays
from pico_bt.sim.simio import SimIO
from pico_bt.worlds.maps import WorldMap, load_map, point_in_polygon, point_segment_distance

PROJECT = Path(__file__).resolve().parents[2]
MAPS = ("hospital", "hospital_small", "hospital_large", "hospital_chain")
PROFILES = ("emc2018", "realistic")

SCANS = 10  # stationary scans per pose (the team's 10)
SCAN_PERIOD = 0.1  # s, between reads: one 10 Hz laser message
MATCH_DISTANCE = 0.25  # m, a detection this close to a true feature is that feature
VISIBLE_RANGE = 5.0  # m, features farther away are not expected to be found
LOS_SLACK = 0.05  # m, the ray to a feature may stop this much short of it (it hits there)
MAX_DOOR_INCIDENCE = math.radians(60.0)  # doors seen at up to 60 degrees (the issue)
MIN_CORNER_TURN = math.radians(45.0)  # a vertex whose walls turn less is no corner
JAMB_DISTANCE = 0.01  # m, a polygon vertex this close to a door endpoint is a jamb
WALL_CLEARANCE = 0.4  # m, every test pose is this far from any wall
MIN_OFFSET = 0.4  # m, a room's offset pose is this far from its centre
ON_WALL = 1e-6  # m, a vertex this close to a wall segment lies on it
SEED = 3

# targets (issue 3)
MAX_MEDIAN_CORNER_ERROR = 0.03  # m, after averaging, emc2018
MAX_MEDIAN_DOOR_ERROR = 0.05  # m, door endpoints, after averaging, emc2018
MAX_JAMB_ERROR = 0.05  # m, one door's jambs (the door-endpoint target, per door)

Pose = tuple[float, float, float]


# --- ground truth -------------------------------------------------------------------------


@dataclass(frozen=True)
class TrueDoor:
    room: str
    jambs: FloatArray  # (2, 2), m, world frame

    @property
    def centre(self) -> FloatArray:
        return np.asarray(self.jambs.mean(axis=0))


@dataclass(frozen=True)
class MapTruth:
    """All candidate features of a map: polygon vertices (not jambs) and annotated doors."""

    vertices: FloatArray  # (n, 2), m
    doors: tuple[TrueDoor, ...]
    jambs: FloatArray  # (m, 2), m, the door endpoints


@dataclass(frozen=True)
class Truth:
    """The true features as seen from one pose: ``corners`` and ``doors`` are every real
    feature (for the false-feature count); the ``visible_*`` index them (for misses)."""

    corners: FloatArray  # (n, 2)
    doors: tuple[TrueDoor, ...]
    visible_corners: tuple[int, ...]
    visible_doors: tuple[int, ...]
    jambs: FloatArray


def map_truth(world: WorldMap) -> MapTruth:
    ann = world.annotations
    doors = tuple(
        TrueDoor(room.name, np.asarray(d, dtype=float)) for room in ann.rooms for d in room.doors
    )
    # a door between two rooms is annotated in both: keep it once
    unique: list[TrueDoor] = []
    for d in doors:
        if not any(_same_segment(d.jambs, u.jambs) for u in unique):
            unique.append(d)
    jambs = np.vstack([d.jambs for d in unique]) if unique else np.zeros((0, 2))
    polys = [room.polygon for room in ann.rooms] + ([ann.corridor] if ann.corridor else [])
    verts: list[FloatArray] = []
    for poly in polys:
        for v in np.asarray(poly, dtype=float):
            if len(jambs) and np.min(np.hypot(*(jambs - v).T)) <= JAMB_DISTANCE:
                continue
            if not any(np.hypot(*(v - u)) <= JAMB_DISTANCE for u in verts):
                verts.append(v)
    return MapTruth(np.asarray(verts).reshape(-1, 2), tuple(unique), jambs)


def _same_segment(a: FloatArray, b: FloatArray) -> bool:
    return bool(np.allclose(a, b, atol=1e-6) or np.allclose(a, b[::-1], atol=1e-6))


def wall_arms(walls: FloatArray, v: FloatArray) -> FloatArray:
    """Directions (rad) of the wall pieces leaving vertex ``v``: one per segment ending there,
    two per segment running through it."""
    arms: list[float] = []
    for x1, y1, x2, y2 in walls:
        a, b = np.array([x1, y1]), np.array([x2, y2])
        if point_segment_distance(v, np.array([[x1, y1, x2, y2]]))[0] > ON_WALL:
            continue
        for end in (a, b):
            if np.hypot(*(end - v)) > ON_WALL:
                arms.append(math.atan2(end[1] - v[1], end[0] - v[0]))
    return np.sort(np.asarray(arms))


def corner_sector(walls: FloatArray, v: FloatArray, p: FloatArray) -> float | None:
    """The angle (rad) of the free sector at vertex ``v`` between the wall arms on either side
    of the direction to ``p``; None if ``v`` has no wall arm."""
    arms = wall_arms(walls, v)
    if len(arms) == 0:
        return None
    if len(arms) == 1:
        return 2.0 * math.pi
    to_p = math.atan2(p[1] - v[1], p[0] - v[0])
    # the first arm counter-clockwise of to_p and the last one clockwise of it
    ccw = (arms - to_p) % (2.0 * math.pi)
    cw = (to_p - arms) % (2.0 * math.pi)
    return float(ccw.min() + cw.min())


def _in_view(world: WorldMap, pose: Pose, xy: FloatArray) -> bool:
    """In the laser's field of view and range, with a clear line of sight."""
    x, y, yaw = pose
    d = float(np.hypot(xy[0] - x, xy[1] - y))
    if d > VISIBLE_RANGE or d < 1e-9:
        return False
    world_bearing = math.atan2(xy[1] - y, xy[0] - x)
    bearing = math.remainder(world_bearing - yaw, 2.0 * math.pi)
    if not PICO_ANGLE_MIN <= bearing <= PICO_ANGLE_MAX:
        return False
    hit = float(cast_rays(np.array([x, y]), np.array([world_bearing]), world.walls)[0])
    return hit >= d - LOS_SLACK


def door_incidence(door: TrueDoor, pose: Pose) -> float:
    """Angle (rad) between the door's normal and the line of sight to its centre."""
    along = door.jambs[1] - door.jambs[0]
    normal = np.array([-along[1], along[0]]) / np.hypot(*along)
    sight = door.centre - np.array(pose[:2])
    return math.acos(min(1.0, abs(float(sight @ normal)) / float(np.hypot(*sight))))


def visible_truth(world: WorldMap, pose: Pose, truth: MapTruth | None = None) -> Truth:
    """The true corners and doors from ``pose`` (x, y, yaw; world frame), and which of them
    the laser should see (module docstring)."""
    mt = truth if truth is not None else map_truth(world)
    p = np.array(pose[:2])
    corners: list[FloatArray] = []
    visible_c: list[int] = []
    for v in mt.vertices:
        sector = corner_sector(world.walls, v, p)
        if sector is None or abs(sector - math.pi) < MIN_CORNER_TURN:
            continue
        if _in_view(world, pose, v):
            visible_c.append(len(corners))
        corners.append(v)
    visible_d = [
        k
        for k, d in enumerate(mt.doors)
        if all(_in_view(world, pose, j) for j in d.jambs)
        and door_incidence(d, pose) <= MAX_DOOR_INCIDENCE
    ]
    return Truth(
        np.asarray(corners).reshape(-1, 2), mt.doors, tuple(visible_c), tuple(visible_d), mt.jambs
    )


# --- test poses ---------------------------------------------------------------------------


def _clear(world: WorldMap, xy: FloatArray) -> bool:
    return bool(point_segment_distance(xy, world.walls).min() >= WALL_CLEARANCE)


def _facing(xy: FloatArray, target: FloatArray) -> float:
    return math.atan2(target[1] - xy[1], target[0] - xy[0])


def perception_poses(world: WorldMap, seed: int = SEED) -> list[tuple[str, Pose]]:
    """Named poses: in each room its centre facing each of its doors, and a seeded offset
    (``MIN_OFFSET`` or more from the centre) facing one of them to within 0.3 rad; on the
    hallway's axis at five points, facing along it and across it (both ways, alternating).
    All at least ``WALL_CLEARANCE`` from any wall."""
    rng = np.random.default_rng(seed)
    ann = world.annotations
    poses: list[tuple[str, Pose]] = []
    for room in ann.rooms:
        poly = np.asarray(room.polygon, dtype=float)
        centre = poly.mean(axis=0)
        doors = [np.asarray(d, dtype=float).mean(axis=0) for d in room.doors]
        assert _clear(world, centre), f"{world.name}: room {room.name}'s centre is near a wall"
        for k, door in enumerate(doors):
            poses.append((f"{room.name} centre, door {k}", (*centre, _facing(centre, door))))
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        for _ in range(1000):
            xy = rng.uniform(lo, hi)
            if (
                point_in_polygon(xy, poly)
                and _clear(world, xy)
                and np.hypot(*(xy - centre)) >= MIN_OFFSET
            ):
                break
        else:
            raise AssertionError(f"{world.name}: no clear offset pose in room {room.name}")
        yaw = _facing(xy, doors[int(rng.integers(len(doors)))]) + rng.uniform(-0.3, 0.3)
        poses.append((f"{room.name} offset", (float(xy[0]), float(xy[1]), yaw)))
    if ann.corridor is not None:
        corr = np.asarray(ann.corridor, dtype=float)
        lo, hi = corr.min(axis=0), corr.max(axis=0)
        axis = int(np.argmax(hi - lo))  # the hallway runs along x or y
        mid = 0.5 * (lo + hi)
        along = 0.0 if axis == 0 else 0.5 * math.pi
        ends = (lo[axis] + 1.0, hi[axis] - 1.0)
        for k, s in enumerate(np.linspace(*ends, 5)):
            xy = mid.copy()
            xy[axis] = s
            assert _clear(world, xy), f"{world.name}: hallway point {xy} is near a wall"
            flip = math.pi * (k % 2)
            poses.append((f"hallway {k} along", (*xy, along + flip)))
            poses.append((f"hallway {k} across", (*xy, along + 0.5 * math.pi + flip)))
    return [(n, (float(x), float(y), float(a))) for n, (x, y, a) in poses]


# --- scanning and matching ----------------------------------------------------------------


def stationary_scans(
    world: WorldMap, profile: str, pose: Pose, seed: int, n: int = SCANS
) -> tuple[list[ScanFeatures], Pose]:
    """Features (robot frame) of ``n`` scans of a robot standing at ``pose``; the true pose."""
    io = SimIO(world, profile=profile, seed=seed, start=pose)
    feats: list[ScanFeatures] = []
    while len(feats) < n:
        scan = io.read_laser_data()
        if scan is not None:
            feats.append(extract_features(scan_to_points(scan)))
        io.sleep(SCAN_PERIOD)
    return feats, io.truth.pose


@dataclass
class Tally:
    """Errors and counts over many poses (one stage: single scans or averaged)."""

    corner_errors: list[float] = field(default_factory=list)
    door_errors: list[float] = field(default_factory=list)  # per jamb
    corners: int = 0  # detections
    doors: int = 0
    false_corners: int = 0
    false_doors: int = 0
    visible_corners: int = 0
    visible_doors: int = 0
    missed_corners: int = 0
    missed_doors: int = 0
    evaluations: int = 0  # scans (or averaged sets) counted
    false_door_sites: list[str] = field(default_factory=list)

    def add(self, other: Tally) -> None:
        for f in fields(self):
            setattr(self, f.name, getattr(self, f.name) + getattr(other, f.name))


def _greedy(cost: FloatArray) -> list[tuple[int, int]]:
    """One-to-one (detection, truth) pairs within ``MATCH_DISTANCE``, closest first."""
    pairs = []
    if cost.size:
        order = np.argsort(cost, axis=None)
        used_d: set[int] = set()
        used_t: set[int] = set()
        for flat in order:
            i, j = np.unravel_index(flat, cost.shape)
            if cost[i, j] > MATCH_DISTANCE:
                break
            if i in used_d or j in used_t:
                continue
            used_d.add(int(i))
            used_t.add(int(j))
            pairs.append((int(i), int(j)))
    return pairs


def _door_cost(first: FloatArray, second: FloatArray, door: TrueDoor) -> tuple[float, FloatArray]:
    """Larger jamb distance in the better order, and both jamb distances (m)."""
    a, b = door.jambs
    same = np.array([np.hypot(*(first - a)), np.hypot(*(second - b))])
    swap = np.array([np.hypot(*(first - b)), np.hypot(*(second - a))])
    return (float(same.max()), same) if same.max() <= swap.max() else (float(swap.max()), swap)


def score(
    corners: list[FloatArray], doors: list[tuple[FloatArray, FloatArray]], truth: Truth, site: str
) -> Tally:
    """Match world-frame detections to ``truth``."""
    t = Tally(evaluations=1, corners=len(corners), doors=len(doors))
    t.visible_corners = len(truth.visible_corners)
    t.visible_doors = len(truth.visible_doors)
    cc = np.array([[float(np.hypot(*(c - v))) for v in truth.corners] for c in corners]).reshape(
        len(corners), len(truth.corners)
    )
    pairs = _greedy(cc)
    t.corner_errors = [float(cc[i, j]) for i, j in pairs]
    t.false_corners = len(corners) - len(pairs)
    t.missed_corners = len(set(truth.visible_corners) - {j for _, j in pairs})
    dc = np.full((len(doors), len(truth.doors)), np.inf)
    jamb_err: dict[tuple[int, int], FloatArray] = {}
    for i, (f, s) in enumerate(doors):
        for j, d in enumerate(truth.doors):
            dc[i, j], jamb_err[i, j] = _door_cost(f, s, d)
    pairs = _greedy(dc)
    for i, j in pairs:
        t.door_errors += jamb_err[i, j].tolist()
    matched = {i for i, _ in pairs}
    t.false_doors = len(doors) - len(pairs)
    t.false_door_sites = [
        f"{site}: door {np.round(doors[i][0], 3).tolist()}-{np.round(doors[i][1], 3).tolist()}"
        for i in range(len(doors))
        if i not in matched
    ]
    t.missed_doors = len(set(truth.visible_doors) - {j for _, j in pairs})
    return t


def score_scan(f: ScanFeatures, pose: Pose, truth: Truth, site: str) -> Tally:
    w = to_frame(f, pose)
    return score([c.xy for c in w.corners], [(d.first, d.second) for d in w.doors], truth, site)


def score_averaged(a: AveragedFeatures, pose: Pose, truth: Truth, site: str) -> Tally:
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    rot = np.array([[c, -s], [s, c]])
    shift = np.array([x, y])

    def w(p: FloatArray) -> FloatArray:
        return np.asarray(rot @ p + shift)

    return score(
        [w(k.xy) for k in a.corners], [(w(d.first), w(d.second)) for d in a.doors], truth, site
    )


@dataclass
class Result:
    """Single-scan and averaged tallies of one (map, profile)."""

    single: Tally = field(default_factory=Tally)
    averaged: Tally = field(default_factory=Tally)


def evaluate(map_name: str, profile: str, every: int = 1) -> Result:
    """Every ``every``-th test pose of ``map_name`` under ``profile``."""
    world = load_map(PROJECT / "maps" / f"{map_name}.yaml")
    mt = map_truth(world)
    res = Result()
    for k, (name, pose) in enumerate(perception_poses(world)[::every]):
        feats, true_pose = stationary_scans(world, profile, pose, seed=SEED + k)
        truth = visible_truth(world, true_pose, mt)
        site = f"{map_name} {profile} {name} {np.round(true_pose, 3).tolist()}"
        for f in feats:
            res.single.add(score_scan(f, true_pose, truth, site + " (single scan)"))
        res.averaged.add(score_averaged(average_features(feats), true_pose, truth, site))
    return res


def median(v: list[float]) -> float:
    return float(np.median(v)) if v else math.nan


def p95(v: list[float]) -> float:
    return float(np.percentile(v, 95)) if v else math.nan


def rate(n: int, d: int) -> float:
    return n / d if d else math.nan


def summary_lines(label: str, t: Tally) -> Iterator[str]:
    n = max(t.evaluations, 1)
    yield (
        f"{label}: corners median {100 * median(t.corner_errors):.2f} cm "
        f"p95 {100 * p95(t.corner_errors):.2f} cm (n={len(t.corner_errors)}); "
        f"door jambs median {100 * median(t.door_errors):.2f} cm "
        f"p95 {100 * p95(t.door_errors):.2f} cm (n={len(t.door_errors)})"
    )
    yield (
        f"{label}: false corners {t.false_corners} ({t.false_corners / n:.2f}/eval), "
        f"false doors {t.false_doors} ({t.false_doors / n:.2f}/eval) over {t.evaluations} evals; "
        f"missed corners {t.missed_corners}/{t.visible_corners} "
        f"({100 * rate(t.missed_corners, t.visible_corners):.1f}%), "
        f"missed doors {t.missed_doors}/{t.visible_doors} "
        f"({100 * rate(t.missed_doors, t.visible_doors):.1f}%)"
    )


# --- tests --------------------------------------------------------------------------------


def test_ground_truth_of_the_default_hospital() -> None:
    """Spot checks of ``visible_truth`` on maps/hospital.yaml."""
    world = load_map(PROJECT / "maps" / "hospital.yaml")
    mt = map_truth(world)
    assert len(mt.doors) == 5  # A, B, C, D and D-E (annotated in D and E, kept once)
    assert len(mt.vertices) == 18  # 5 rooms x 4 + the corridor's 4, less 6 shared by two rooms
    # in room A's centre facing its door (south): its two south corners, not the hallway's
    t = visible_truth(world, (3.0, 2.2, -0.5 * math.pi), mt)
    vis = {tuple(np.round(t.corners[k], 2)) for k in t.visible_corners}
    assert {(1.5, 0.7), (4.5, 0.7)} <= vis
    assert (1.5, 3.7) not in vis  # behind the robot
    assert [mt.doors[k].room for k in t.visible_doors] == ["A"]
    # in the hallway: room A's corner (1.5, 0.7) is a straight wall from there
    t = visible_truth(world, (3.0, 0.0, 0.0), mt)
    assert not any(np.allclose(c, (1.5, 0.7)) for c in t.corners)
    assert any(np.allclose(c, (11.0, 0.7)) for c in t.corners)


def test_scoring_counts_false_and_missed_features() -> None:
    """``score`` on hand-made detections: a matched corner and door, a phantom of each."""
    world = load_map(PROJECT / "maps" / "hospital.yaml")
    truth = visible_truth(world, (3.0, 2.2, -0.5 * math.pi))
    corners = [np.array([1.51, 0.7]), np.array([3.0, 3.0])]  # (4.5, 0.7) missed
    doors = [
        (np.array([3.3, 0.72]), np.array([2.5, 0.7])),  # room A's door, jambs swapped
        (np.array([2.0, 3.7]), np.array([2.8, 3.7])),  # a phantom in the north wall
    ]
    t = score(corners, doors, truth, "spot check")
    assert t.false_corners == 1 and t.false_doors == 1
    assert t.missed_corners == len(truth.visible_corners) - 1 and t.missed_doors == 0
    assert np.allclose(t.corner_errors, [0.01]) and np.allclose(sorted(t.door_errors), [0, 0.02])
    assert t.false_door_sites == ["spot check: door [2.0, 3.7]-[2.8, 3.7]"]


def test_poses_are_clear_and_cover_every_room() -> None:
    for name in MAPS:
        world = load_map(PROJECT / "maps" / f"{name}.yaml")
        poses = perception_poses(world)
        rooms = {r.name for r in world.annotations.rooms}
        assert {n.split()[0] for n, _ in poses} == rooms | {"hallway"}
        for _, (x, y, _) in poses:
            assert point_segment_distance(np.array([x, y]), world.walls).min() >= WALL_CLEARANCE
        assert poses == perception_poses(world)  # seeded: the same every time


@pytest.fixture(scope="module")
def results() -> dict[tuple[str, str], Result]:
    return {(m, p): evaluate(m, p) for m in MAPS for p in PROFILES}


def totals(results: dict[tuple[str, str], Result], profile: str) -> Result:
    total = Result()
    for m in MAPS:
        total.single.add(results[m, profile].single)
        total.averaged.add(results[m, profile].averaged)
    return total


def report(results: dict[tuple[str, str], Result]) -> Iterator[str]:
    """The figures, per profile and map, single scans and averaged (printed with -s)."""
    for profile in PROFILES:
        per = [(m, results[m, profile]) for m in MAPS] + [("all maps", totals(results, profile))]
        for m, r in per:
            for stage, t in (("single", r.single), ("averaged", r.averaged)):
                yield from summary_lines(f"{profile:9s} {m:14s} {stage:8s}", t)


def test_perception_against_ground_truth(results: dict[tuple[str, str], Result]) -> None:
    """Issue 3: after averaging under emc2018, median corner error <= 3 cm and median
    door-endpoint error <= 5 cm over all poses of all maps."""
    print()
    for line in report(results):
        print(line)
    emc = totals(results, "emc2018").averaged
    assert emc.corner_errors and emc.door_errors
    corner, door = median(emc.corner_errors), median(emc.door_errors)
    assert corner <= MAX_MEDIAN_CORNER_ERROR, f"median corner error {corner:.4f} m"
    assert door <= MAX_MEDIAN_DOOR_ERROR, f"median door-endpoint error {door:.4f} m"


@pytest.mark.parametrize("profile", PROFILES)
def test_no_false_doors_after_averaging(
    profile: str, results: dict[tuple[str, str], Result]
) -> None:
    sites = [s for m in MAPS for s in results[m, profile].averaged.false_door_sites]
    assert not sites, "\n".join(sites)


@pytest.mark.parametrize("profile", PROFILES)
def test_jamb_beside_a_short_wall_stub(profile: str) -> None:
    """Regression (a detection bug found here, fixed in detect_exits' rejoin search): hospital_chain's door A-B (x 3.0..3.9 at y = 3.65)
    has a 0.1 m wall stub (x 3.9..4.0) between its east jamb and the corner with room A's
    east wall (x = 4). The stub's points rejoin the extrapolated wall line at x = 3.9, the
    second door point by the issue's rule; the stub is too short for a wall line
    (``LineParams.min_length`` 0.1 m, ``min_points`` 6), so the exit search takes the
    crossing of the x = 4 wall with the extrapolated line instead: a jamb at (4.0, 3.65),
    10 cm off, and a door 1.0 m wide rather than 0.9 m. Every test pose that sees this door
    (A centre, B centre x2, B offset) shows it, under both profiles."""
    world = load_map(PROJECT / "maps" / "hospital_chain.yaml")
    pose = dict(perception_poses(world))["A centre, door 1"]
    feats, true_pose = stationary_scans(world, profile, pose, seed=SEED)
    door = TrueDoor("A", np.array([[3.0, 3.65], [3.9, 3.65]]))
    x, y, yaw = true_pose
    rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    found = [
        _door_cost(rot @ d.first + (x, y), rot @ d.second + (x, y), door)
        for d in average_features(feats).doors
    ]
    near = [errs for cost, errs in found if cost <= MATCH_DISTANCE]
    assert near, "door A-B not detected"
    errs = near[0]
    assert errs.max() <= MAX_JAMB_ERROR, f"jamb errors {np.round(errs, 3).tolist()} m"
