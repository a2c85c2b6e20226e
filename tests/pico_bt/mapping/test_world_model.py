"""The semantic world model: door matching, new rooms, corner assignment, queries; and the
hospital maps checked through it (the room tree of their annotations)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from pico_bt.mapping.world_model import (
    HALLWAY_ID,
    CornerSighting,
    DoorSighting,
    Pose2D,
    WorldModel,
    add_corner_sightings,
    add_door_sightings,
    all_explored,
    approach_point,
    current_room,
    deepest_rooms,
    door_graph,
    is_door_unexplored,
    mark_explored,
    match_door,
    move_to,
    nearest_unexplored_door,
    new_world_model,
    observe,
    route,
    to_global,
)
from pico_bt.worlds.maps import WorldMap, load_map, point_in_polygon, polygon_segments
from tests.paths import PROJECT

MAPS = PROJECT / "maps"
HOSPITALS = sorted(MAPS.glob("hospital*.yaml"))


def local(pose: Pose2D, xy: tuple[float, float]) -> tuple[float, float]:
    """A global point in the robot frame at ``pose`` (to build sightings from ground truth)."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    dx, dy = xy[0] - pose.x, xy[1] - pose.y
    return (c * dx + s * dy, -s * dx + c * dy)


def door_sighting(
    pose: Pose2D, p1: tuple[float, float], p2: tuple[float, float], spread: float = 0.0
) -> DoorSighting:
    return DoorSighting(local(pose, p1), local(pose, p2), spread)


def hallway_with_door() -> WorldModel:
    """PICO in the hallway at the origin, turned; one door (2.6-3.4, 0.7) north of it."""
    start = Pose2D(x=2.0, y=0.0, yaw=0.4)
    m = new_world_model(start)
    return add_door_sightings(m, [door_sighting(start, (2.6, 0.7), (3.4, 0.7))])


# --- placing detections -----------------------------------------------------------------


def test_to_global_rotates_and_translates() -> None:
    g = to_global(Pose2D(x=1.0, y=2.0, yaw=math.pi / 2), np.array([[1.0, 0.0], [0.0, 1.0]]))
    np.testing.assert_allclose(g, [[1.0, 3.0], [0.0, 2.0]], atol=1e-12)


def test_a_new_door_joins_the_room_pico_is_in_with_global_end_points() -> None:
    m = hallway_with_door()
    assert len(m.doors) == 1
    d = m.doors[0]
    np.testing.assert_allclose([d.p1, d.p2], [(2.6, 0.7), (3.4, 0.7)], atol=1e-9)
    assert d.rooms == (HALLWAY_ID,)
    assert m.room(HALLWAY_ID).doors == (d.id,)
    # the normal points into the hallway, where PICO saw it from
    np.testing.assert_allclose(d.normal, (0.0, -1.0), atol=1e-9)
    np.testing.assert_allclose(approach_point(d, HALLWAY_ID, 0.5), (3.0, 0.2), atol=1e-9)


@pytest.mark.parametrize(
    ("shift", "spread", "same"),
    [
        (0.049, 0.0, True),  # just inside the 0.05 m margin
        (0.051, 0.0, False),  # just outside: a new door
        (0.065, 0.02, True),  # the detection's spread widens the margin
        (0.075, 0.02, False),
    ],
)
def test_door_matching_on_both_sides_of_the_margin(shift: float, spread: float, same: bool) -> None:
    m = hallway_with_door()
    pose = m.pose
    seen = add_door_sightings(
        m, [door_sighting(pose, (2.6 + shift, 0.7), (3.4 + shift, 0.7), spread)]
    )
    assert len(seen.doors) == (1 if same else 2)
    found = match_door(m, (2.6 + shift, 0.7), (3.4 + shift, 0.7), spread)
    assert (found is not None) == same


def test_a_matched_door_is_refined_as_a_running_mean_in_either_end_order() -> None:
    m = hallway_with_door()
    m2 = add_door_sightings(m, [door_sighting(m.pose, (3.44, 0.7), (2.64, 0.7))])  # ends swapped
    d = m2.doors[0]
    assert d.seen == 2
    np.testing.assert_allclose([d.p1, d.p2], [(2.62, 0.7), (3.42, 0.7)], atol=1e-9)


def test_functions_are_pure_the_input_model_is_unchanged() -> None:
    m = hallway_with_door()
    before = m.model_dump()
    add_door_sightings(m, [door_sighting(m.pose, (5.0, 0.7), (5.8, 0.7))])
    move_to(m, Pose2D(x=3.0, y=1.5))
    mark_explored(m, HALLWAY_ID)
    assert m.model_dump() == before


# --- rooms from passing doors -----------------------------------------------------------


def test_passing_a_new_door_creates_a_room_and_passing_back_returns() -> None:
    m = hallway_with_door()
    m = move_to(m, Pose2D(x=3.0, y=0.3))
    assert m.current_room == HALLWAY_ID  # in front of the door, not through it
    m = move_to(m, Pose2D(x=3.0, y=1.2, yaw=1.5))
    room = current_room(m)
    assert room.kind == "room" and room.name == "A"
    assert (room.parent, room.depth, room.entrance) == (HALLWAY_ID, 1, m.doors[0].id)
    assert m.doors[0].rooms == (HALLWAY_ID, room.id)
    m = move_to(m, Pose2D(x=3.0, y=0.0))
    assert m.current_room == HALLWAY_ID
    m = move_to(m, Pose2D(x=3.1, y=1.5))
    assert m.current_room == room.id and len(m.rooms) == 2  # no second room for the same door


def test_walking_past_a_door_beside_its_span_does_not_enter() -> None:
    m = hallway_with_door()
    m = move_to(m, Pose2D(x=2.5, y=0.0))
    m = move_to(m, Pose2D(x=2.5, y=1.2))  # through the wall left of the door (teleport)
    assert m.current_room == HALLWAY_ID


def nested_model() -> WorldModel:
    """Hallway -> A (door a) -> B (door b, nested); C (door c) off the hallway, unexplored."""
    m = new_world_model(Pose2D(x=1.0, y=0.0))
    m = add_door_sightings(
        m,
        [
            door_sighting(m.pose, (2.6, 0.7), (3.4, 0.7)),
            door_sighting(m.pose, (6.0, -0.7), (6.8, -0.7)),
        ],
    )
    m = move_to(m, Pose2D(x=3.0, y=0.0))
    m = move_to(m, Pose2D(x=3.0, y=2.0))  # into A
    m = add_door_sightings(m, [door_sighting(m.pose, (4.5, 2.6), (4.5, 3.4))])  # A's inner door
    m = move_to(m, Pose2D(x=5.0, y=3.0))  # into B
    return m


def test_nested_room_has_depth_two_and_the_route_passes_its_parent() -> None:
    m = nested_model()
    b = current_room(m)
    assert (b.name, b.depth) == ("B", 2)
    a = m.room(b.parent or 0)
    assert a.name == "A" and a.parent == HALLWAY_ID
    assert [d.id for d in route(m, HALLWAY_ID, b.id)] == [a.entrance, b.entrance]
    assert [d.id for d in route(m, b.id, HALLWAY_ID)] == [b.entrance, a.entrance]
    assert route(m, b.id, b.id) == []
    assert door_graph(m) == {
        HALLWAY_ID: {a.id: a.entrance},
        a.id: {HALLWAY_ID: a.entrance, b.id: b.entrance},
        b.id: {a.id: b.entrance},
    }
    with pytest.raises(KeyError):
        route(m, HALLWAY_ID, 99)


def test_route_to_a_room_behind_an_unpassed_door_is_unknown() -> None:
    m = hallway_with_door()
    m = move_to(m, Pose2D(x=3.0, y=1.5))
    m = move_to(m, Pose2D(x=3.0, y=0.0))
    lone = m.model_copy(
        update={"rooms": (*m.rooms, m.room(1).model_copy(update={"id": 7, "doors": ()}))}
    )
    with pytest.raises(ValueError, match="no known route"):
        route(lone, HALLWAY_ID, 7)


# --- corners ----------------------------------------------------------------------------


def test_corner_goes_to_the_room_pico_is_in_and_repeats_are_averaged() -> None:
    m = nested_model()  # in B
    m = add_corner_sightings(m, [CornerSighting(local(m.pose, (7.0, 4.0)), 0.01)])
    m = add_corner_sightings(m, [CornerSighting(local(m.pose, (7.04, 4.0)), 0.01)])  # same
    m = add_corner_sightings(m, [CornerSighting(local(m.pose, (7.0, 2.0)), 0.0)])  # another
    corners = current_room(m).corners
    assert len(corners) == 2
    assert corners[0].seen == 2 and corners[0].x == pytest.approx(7.02)
    assert all(len(r.corners) == 0 for r in m.rooms if r.id != m.current_room)


@pytest.mark.parametrize(("offset", "is_jamb"), [(0.049, True), (0.051, False)])
def test_a_corner_within_a_door_span_is_a_jamb_not_a_corner(offset: float, is_jamb: bool) -> None:
    m = hallway_with_door()
    # beside the door's end point, inside the hallway, offset from the span
    m = add_corner_sightings(m, [CornerSighting(local(m.pose, (2.6, 0.7 - offset)))])
    assert len(m.room(HALLWAY_ID).corners) == (0 if is_jamb else 1)


def test_features_seen_through_a_door_belong_to_the_room_behind_it() -> None:
    m = hallway_with_door()
    through = CornerSighting(local(m.pose, (4.5, 2.5)))  # beyond the door, sight line crosses it
    assert add_corner_sightings(m, [through]) == m  # room behind not known yet: ignored
    m = move_to(move_to(m, Pose2D(x=3.0, y=0.2)), Pose2D(x=3.0, y=1.5))  # into A, discovering it
    assert current_room(m).name == "A"
    m = move_to(m, Pose2D(x=3.0, y=-0.2))  # back in the hallway
    m = add_corner_sightings(m, [CornerSighting(local(m.pose, (3.2, 2.5)))])
    assert len(m.room(1).corners) == 1 and len(m.room(HALLWAY_ID).corners) == 0
    # a door seen through A's entrance is A's door
    m = add_door_sightings(m, [door_sighting(m.pose, (2.7, 3.7), (3.5, 3.7))])
    assert m.doors[-1].rooms == (1,)
    np.testing.assert_allclose(m.doors[-1].normal, (0.0, -1.0), atol=1e-9)


def test_observe_places_doors_before_corners() -> None:
    pose = Pose2D(x=2.0, y=0.0)
    m = observe(
        new_world_model(pose),
        doors=[door_sighting(pose, (2.6, 0.7), (3.4, 0.7))],
        corners=[CornerSighting(local(pose, (2.6, 0.7))), CornerSighting(local(pose, (0.0, 0.7)))],
    )
    assert len(m.doors) == 1 and len(m.room(HALLWAY_ID).corners) == 1


# --- queries ----------------------------------------------------------------------------


def test_nearest_unexplored_door_is_depth_first_then_none() -> None:
    m = nested_model()  # in B (unexplored), A unexplored, C's door unpassed
    # B's entrance leads back to A: A is unexplored, so it is still a door to visit
    assert nearest_unexplored_door(m) == m.door(current_room(m).entrance or 0)
    m = mark_explored(m, m.current_room)
    m = mark_explored(m, 1)  # A
    m = mark_explored(m, HALLWAY_ID)
    nxt = nearest_unexplored_door(m)
    assert nxt is not None and nxt.rooms == (HALLWAY_ID,)  # C's door, two doors away
    assert not is_door_unexplored(m, m.door(current_room(m).entrance or 0))
    assert not all_explored(m)
    m = move_to(
        move_to(move_to(m, Pose2D(x=3.0, y=2.0)), Pose2D(x=3.0, y=0.0)), Pose2D(x=6.4, y=0.0)
    )
    m = move_to(m, Pose2D(x=6.4, y=-1.5))  # into C
    assert current_room(m).name == "C"
    m = mark_explored(m, m.current_room)
    assert nearest_unexplored_door(m) is None and all_explored(m)


def test_nearest_unexplored_door_prefers_the_shorter_drive() -> None:
    pose = Pose2D(x=4.0, y=0.0)
    m = new_world_model(pose)
    m = add_door_sightings(
        m,
        [
            door_sighting(pose, (0.6, 0.7), (1.4, 0.7)),
            door_sighting(pose, (5.0, -0.7), (5.8, -0.7)),
        ],
    )
    nxt = nearest_unexplored_door(m)
    assert nxt is not None and nxt.p1 == pytest.approx((5.0, -0.7))


def test_deepest_rooms_returns_all_tied() -> None:
    m = nested_model()  # B at depth 2
    assert [r.name for r in deepest_rooms(m)] == ["B"]
    # back to the hallway, then into C and through a door of C into D: also depth 2
    m = move_to(
        move_to(move_to(m, Pose2D(x=3.0, y=2.0)), Pose2D(x=3.0, y=0.0)), Pose2D(x=6.4, y=0.0)
    )
    m = move_to(m, Pose2D(x=6.4, y=-1.5))
    m = add_door_sightings(m, [door_sighting(m.pose, (7.5, -2.0), (7.5, -2.8))])
    m = move_to(m, Pose2D(x=8.0, y=-2.4))
    assert sorted(r.name for r in deepest_rooms(m)) == ["B", "D"]
    assert new_world_model().rooms == tuple(deepest_rooms(new_world_model()))


# --- the hospital maps, through the world model -----------------------------------------


def _on_polygon(p: np.ndarray, poly: list[tuple[float, float]]) -> bool:
    segs = polygon_segments(poly)
    a, d = segs[:, 0:2], segs[:, 2:4] - segs[:, 0:2]
    t = np.clip(np.einsum("ij,ij->i", p - a, d) / np.einsum("ij,ij->i", d, d), 0, 1)
    return bool(np.min(np.hypot(*(a + d * t[:, None] - p).T)) < 1e-6)


def explore_annotations(wm: WorldMap) -> WorldModel:
    """Explore the annotated hospital depth first through the world-model API (ground truth
    sightings), as the mission would: doors seen from inside each space, passed to enter."""
    ann = wm.annotations
    assert ann.corridor is not None
    polys: dict[str, list[tuple[float, float]]] = {"hallway": ann.corridor}
    doors_of: dict[str, list[tuple[tuple[float, float], tuple[float, float]]]] = {"hallway": []}
    for r in ann.rooms:
        polys[r.name] = r.polygon
        doors_of[r.name] = list(r.doors)
        for d in r.doors:
            if _on_polygon((np.asarray(d[0]) + np.asarray(d[1])) / 2, ann.corridor):
                doors_of["hallway"].append(d)
    m = new_world_model(Pose2D(x=wm.start.x, y=wm.start.y, yaw=wm.start.yaw))
    names = {HALLWAY_ID: "hallway"}

    def space_of(p: np.ndarray) -> str:
        return next(n for n, poly in polys.items() if point_in_polygon(p, poly))

    def visit(m: WorldModel) -> WorldModel:
        here = names[m.current_room]
        m = add_door_sightings(m, [door_sighting(m.pose, d[0], d[1]) for d in doors_of[here]])
        for door_id in current_room(m).doors:
            door = m.door(door_id)
            if len(door.rooms) == 2:
                continue
            front = approach_point(door, m.current_room, 0.3)
            behind = approach_point(door, m.current_room, -0.3)
            came_from = m.current_room
            m = move_to(m, Pose2D(x=float(front[0]), y=float(front[1])))
            m = move_to(m, Pose2D(x=float(behind[0]), y=float(behind[1])))
            assert m.current_room != came_from, f"door {door_id} was not passed"
            names[m.current_room] = space_of(behind)
            m = mark_explored(visit(m), m.current_room)
            m = move_to(m, Pose2D(x=float(behind[0]), y=float(behind[1])))
            m = move_to(m, Pose2D(x=float(front[0]), y=float(front[1])))
            assert m.current_room == came_from
        return m

    m = mark_explored(visit(m), HALLWAY_ID)
    named = tuple(x.model_copy(update={"name": names[x.id]}) for x in m.rooms)
    return m.model_copy(update={"rooms": named})  # names from the map, for the assertions


def test_there_are_a_default_and_at_least_three_more_hospitals() -> None:
    names = [p.name for p in HOSPITALS]
    assert "hospital.yaml" in names and len(names) >= 4


@pytest.mark.parametrize("path", HOSPITALS, ids=lambda p: p.stem)
def test_hospital_room_tree_matches_its_annotations(path: Path) -> None:
    wm = load_map(path)
    ann = wm.annotations
    assert wm.mission == "hospital"
    assert 3 <= len(ann.rooms) <= 6
    m = explore_annotations(wm)
    assert all_explored(m) and nearest_unexplored_door(m) is None
    assert sorted(r.name for r in m.rooms if r.kind == "room") == sorted(r.name for r in ann.rooms)
    assert [r.name for r in deepest_rooms(m)] == [ann.object_room]
    assert max(r.depth for r in m.rooms) >= 2  # a nested room
    widths = [math.dist(*d) for r in ann.rooms for d in r.doors]
    assert all(0.5 - 1e-9 <= w <= 1.5 + 1e-9 for w in widths)
    # rooms on both sides of the hallway (across its long axis)
    corr = np.asarray(ann.corridor)
    axis = 1 if np.ptp(corr[:, 0]) >= np.ptp(corr[:, 1]) else 0
    offs = [np.mean(np.asarray(r.polygon)[:, axis]) - corr[:, axis].mean() for r in ann.rooms]
    assert min(offs) < 0 < max(offs)


@pytest.mark.parametrize("path", HOSPITALS, ids=lambda p: p.stem)
def test_hospital_start_parking_object_and_doors(path: Path) -> None:
    wm = load_map(path)
    ann = wm.annotations
    assert ann.parking_wall is not None and ann.corridor is not None
    start = np.array([wm.start.x, wm.start.y])
    pw = np.asarray(ann.parking_wall, dtype=float).reshape(1, 4)
    from pico_bt.worlds.maps import point_segment_distance

    assert point_segment_distance(start, pw)[0] <= 1.0
    assert point_in_polygon(start, ann.corridor)
    # the parking wall is a wall of the map
    assert (
        np.min(np.abs(wm.walls - pw).sum(axis=1)) < 1e-9
        or np.min(np.abs(wm.walls - pw[:, [2, 3, 0, 1]]).sum(axis=1)) < 1e-9
        or _collinear_with_a_wall(wm, pw[0])
    )
    # the object: hidden until parking, in the object room, clear of its doors
    (obj,) = [o for o in wm.objects if o.appears == "after_parking"]
    room = next(r for r in ann.rooms if r.name == ann.object_room)
    pts = np.asarray(obj.polygon if obj.polygon is not None else [obj.circle.center])  # type: ignore[union-attr]
    assert all(point_in_polygon(p, room.polygon) for p in pts)
    size = np.ptp(pts, axis=0).max() if obj.polygon is not None else 2 * obj.circle.radius  # type: ignore[union-attr]
    assert 0.2 <= size <= 0.5
    for d in room.doors:
        c = (np.asarray(d[0]) + np.asarray(d[1])) / 2
        assert np.min(np.hypot(*(pts - c).T)) > 0.8
    # doors are openings: no wall crosses a door's span
    for r in ann.rooms:
        for d in r.doors:
            a, b = np.asarray(d[0], float), np.asarray(d[1], float)
            inner = np.array([*(a + 0.02 * (b - a)), *(b - 0.02 * (b - a))])
            assert not _crosses_any(inner, wm.walls), f"door {d} of {r.name} is blocked"


def _collinear_with_a_wall(wm: WorldMap, seg: np.ndarray) -> bool:
    from pico_bt.worlds.maps import point_segment_distance

    return bool(
        point_segment_distance(seg[0:2], wm.walls).min() < 1e-9
        and point_segment_distance(seg[2:4], wm.walls).min() < 1e-9
        and point_segment_distance((seg[0:2] + seg[2:4]) / 2, wm.walls).min() < 1e-9
    )


def _crosses_any(seg: np.ndarray, walls: np.ndarray) -> bool:
    p, r = seg[0:2], seg[2:4] - seg[0:2]
    q, s = walls[:, 0:2], walls[:, 2:4] - walls[:, 0:2]
    den = r[0] * s[:, 1] - r[1] * s[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((q[:, 0] - p[0]) * s[:, 1] - (q[:, 1] - p[1]) * s[:, 0]) / den
        u = ((q[:, 0] - p[0]) * r[1] - (q[:, 1] - p[1]) * r[0]) / den
    return bool(np.any((np.abs(den) > 1e-12) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)))


GRID = 0.02  # m, raster for the reachability check
ROBOT_RADIUS = 0.2  # m
WALL_CLEARANCE = 0.15  # m, the team's minimum distance to walls


@pytest.mark.parametrize("path", HOSPITALS, ids=lambda p: p.stem)
def test_every_room_is_reachable_by_the_robot(path: Path) -> None:
    """A 0.4 m robot keeping 0.15 m from walls reaches every room (narrow doors: as much
    clearance as they allow); the object, once placed, does not cut its room off."""
    wm = load_map(path)
    ann = wm.annotations
    narrowest = min(math.dist(*d) for r in ann.rooms for d in r.doors)
    clearance = min(WALL_CLEARANCE, (narrowest - 2 * ROBOT_RADIUS) / 2 - 2 * GRID)
    if path.name == "hospital.yaml":
        assert clearance == WALL_CLEARANCE  # the default hospital allows the full margin
    x0, y0, x1, y1 = wm.bounds
    nx, ny = int((x1 - x0) / GRID) + 3, int((y1 - y0) / GRID) + 3
    wall = np.zeros((nx, ny), dtype=bool)
    segs = np.vstack([wm.walls, wm.object_segments()])
    for s in segs:
        n = int(math.hypot(s[2] - s[0], s[3] - s[1]) / (GRID / 4)) + 2
        t = np.linspace(0, 1, n)
        ix = ((s[0] + t * (s[2] - s[0]) - x0) / GRID + 1).round().astype(int)
        iy = ((s[1] + t * (s[3] - s[1]) - y0) / GRID + 1).round().astype(int)
        wall[ix, iy] = True
    free = ndimage.distance_transform_edt(~wall) * GRID > ROBOT_RADIUS + clearance + GRID
    labels, _ = ndimage.label(free)

    def cell(p: tuple[float, float] | np.ndarray) -> tuple[int, int]:
        return round((p[0] - x0) / GRID + 1), round((p[1] - y0) / GRID + 1)

    home = labels[cell((wm.start.x, wm.start.y))]
    assert home > 0, "the start itself lacks clearance"
    for r in ann.rooms:
        xs = np.arange(x0, x1, GRID)
        mask = np.zeros_like(free)
        poly = np.asarray(r.polygon)
        for x in xs[(xs > poly[:, 0].min()) & (xs < poly[:, 0].max())]:
            for y in np.arange(poly[:, 1].min(), poly[:, 1].max(), GRID * 5):
                if point_in_polygon((x, y), r.polygon):
                    mask[cell((x, y))] = True
        assert np.any(mask & (labels == home)), f"room {r.name} of {path.name} is unreachable"
