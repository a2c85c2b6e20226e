"""Navigation behaviours: PlanRoute, FollowRoute, PassThroughDoor, TurnInPlace; and the
safety decorator pausing a low state and resuming it where it was."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.navigation import (
    FollowRoute,
    PassThroughDoor,
    PlanRoute,
    RouteGoal,
    TurnInPlace,
    live_jambs,
)
from pico_bt.behaviours.safety import WallRepulsion
from pico_bt.control.planning import Route
from pico_bt.core import keys
from pico_bt.mapping.rooms import Rectangle
from pico_bt.mapping.world_model import Door
from tests.behaviours.helpers import scan_at, segments
from tests.behaviours.hospital_helpers import (
    LOST,
    LocalisedBoard,
    hospital_model,
    run,
    small_hospital,
)

WALLS = small_hospital()
BOX = segments([(-5.0, -5.0), (15.0, -5.0), (15.0, 5.0), (-5.0, 5.0), (-5.0, -5.0)])  # open space


def board_at(
    pose: tuple[float, float, float], walls: np.ndarray = WALLS, **kw: object
) -> LocalisedBoard:
    board = LocalisedBoard(odom_pose=pose, walls=walls)
    board.set(keys.WORLD_MODEL, kw.pop("model", hospital_model()))
    board.set(keys.DOOR_STACK, kw.pop("stack", []))
    for key, value in kw.items():
        board.set(key, value)
    return board


# --- PlanRoute --------------------------------------------------------------------------------


def test_plan_to_the_front_of_the_next_door_faces_it() -> None:
    board = board_at((6.0, 0.0, 0.0), stack=[1, 0])
    [tick] = run(PlanRoute("Plan", PlanRoute.Params(to=RouteGoal.FRONT_OF_NEXT_DOOR)), board, 1)
    assert tick.status == Status.SUCCESS
    route: Route = board.get(keys.ROUTE)
    assert route.waypoints[0] == pytest.approx((2.5, 0.3))  # 0.4 m before door A (the top, 0)
    assert route.final_yaw == pytest.approx(math.pi / 2)


def test_plan_to_a_door_of_another_room_fails_with_no_route() -> None:
    board = board_at(
        (6.0, 0.0, 0.0), stack=[2]
    )  # door 2 opens from B into C, PICO is in the hallway
    [tick] = run(PlanRoute("Plan", PlanRoute.Params(to=RouteGoal.FRONT_OF_NEXT_DOOR)), board, 1)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.NO_ROUTE


def test_plan_to_the_front_of_the_entrance_faces_out() -> None:
    board = board_at((5.5, -5.0, 0.0), model=hospital_model(current_room=3))
    [tick] = run(PlanRoute("Plan", PlanRoute.Params(to=RouteGoal.FRONT_OF_ENTRANCE)), board, 1)
    route: Route = board.get(keys.ROUTE)
    assert tick.status == Status.SUCCESS
    assert route.waypoints[0] == pytest.approx((5.5, -4.1)) and route.final_yaw == pytest.approx(
        math.pi / 2
    )


def test_plan_to_the_scan_point_and_the_centre_of_the_measured_room() -> None:
    rect = Rectangle.from_limits(np.array([5.5, -0.7]), -math.pi / 2, 0.0, 3.0, -1.5, 1.5)
    board = board_at(
        (5.5, -1.1, -math.pi / 2),
        model=hospital_model(current_room=2),
        **{keys.ROOM_ESTIMATE: rect},
    )
    run(PlanRoute("Plan", PlanRoute.Params(to=RouteGoal.ROOM_CENTRE)), board, 1)
    assert board.get(keys.ROUTE).waypoints[0] == pytest.approx((5.5, -2.2))
    run(PlanRoute("Plan", PlanRoute.Params(to=RouteGoal.SCAN_POINT)), board, 1)
    route: Route = board.get(keys.ROUTE)
    ((x, y),) = route.waypoints
    assert -2.2 <= y <= -1.1  # nearer the door than the centre
    assert abs(abs(route.final_yaw + math.pi / 2) - math.pi / 4) < 1e-9  # a diagonal, into the room


def test_plan_to_the_parking_approach_needs_the_hallway() -> None:
    board = board_at((6.0, 0.0, 0.0))
    [tick] = run(PlanRoute("Plan", PlanRoute.Params(to=RouteGoal.PARKING_APPROACH)), board, 1)
    assert tick.status == Status.FAILURE
    board.set(keys.HALLWAY, Rectangle.from_limits(np.zeros(2), 0.0, 0.0, 8.0, -0.7, 0.7))
    [tick] = run(
        PlanRoute("Plan", PlanRoute.Params(to=RouteGoal.PARKING_APPROACH, parking_approach_m=0.5)),
        board,
        1,
    )
    route: Route = board.get(keys.ROUTE)
    assert tick.status == Status.SUCCESS
    assert route.waypoints[0] == pytest.approx((0.5, 0.0)) and abs(
        route.final_yaw
    ) == pytest.approx(math.pi)


# --- FollowRoute ------------------------------------------------------------------------------


def test_follow_route_drives_through_its_waypoints_and_stops_at_the_end() -> None:
    board = board_at((1.0, 0.0, 0.0), walls=BOX)
    board.set(keys.ROUTE, Route(((3.0, 0.0), (3.0, 2.0)), math.pi, "test"))
    ticks = run(FollowRoute("Follow"), board, 200)
    assert ticks[-1].status == Status.SUCCESS
    x, y, a = board.odom_pose  # type: ignore[misc]
    assert math.hypot(x - 3.0, y - 2.0) <= 0.04 and abs(abs(a) - math.pi) <= 0.05
    assert ticks[-1].time < 12.0  # 4 m at up to 0.5 m/s, plus the turns
    xs = [t.pose[0] for t in ticks if t.pose is not None]
    assert max(xs) < 3.2  # no wide overshoot at the corner


def test_follow_route_hands_over_on_the_move_when_told_not_to_stop() -> None:
    board = board_at((1.0, 0.0, 0.0), walls=BOX)
    board.set(keys.ROUTE, Route(((3.0, 0.0),), 0.0, "test"))
    ticks = run(FollowRoute("Follow", FollowRoute.Params(stop=False)), board, 200)
    assert ticks[-1].status == Status.SUCCESS and "handing over" in ticks[-1].feedback
    assert math.hypot(ticks[-2].command.vx, ticks[-2].command.vy) > 0.1  # not braking to a stop


def test_follow_route_fails_blocked_when_it_stops_getting_closer() -> None:
    board = board_at((1.6, 0.0, 0.0), walls=BOX)
    board.set(keys.ROUTE, Route(((3.0, 0.0),), None, "test"))
    ticks = run(FollowRoute("Follow"), board, 100, move=False)  # commands, but never moves
    assert ticks[-1].status == Status.FAILURE and 3.0 < ticks[-1].time - ticks[0].time < 3.5
    assert board.get(keys.FAILURE) is keys.FailureReason.SETPOINT_BLOCKED


def test_follow_route_does_not_turn_round_for_a_goal_a_few_cm_behind() -> None:
    # a late pose or command carried PICO 6 cm past the end of its route: chasing the goal in
    # the unseen rear meant a half turn (and with the same lag, an overshoot and another)
    board = board_at((3.06, 0.0, 0.2), walls=BOX)
    board.set(keys.ROUTE, Route(((3.0, 0.0),), 0.0, "test"))
    ticks = run(FollowRoute("Follow"), board, 100)
    assert ticks[-1].status == Status.SUCCESS and "unseen rear" in ticks[-1].feedback
    assert max(abs(t.pose[2]) for t in ticks if t.pose is not None) <= 0.25  # no half turn
    assert abs(board.odom_pose[2]) <= 0.05  # type: ignore[index]
    assert len(ticks) < 15


def test_follow_route_still_drives_to_a_goal_behind_beyond_the_settle_radius() -> None:
    board = board_at((3.3, 0.0, 0.0), walls=BOX)
    board.set(keys.ROUTE, Route(((3.0, 0.0),), 0.0, "test"))
    ticks = run(FollowRoute("Follow"), board, 300)
    assert ticks[-1].status == Status.SUCCESS
    x, y, a = board.odom_pose  # type: ignore[misc]
    assert math.hypot(x - 3.0, y) <= 0.04 and abs(a) <= 0.05


def test_follow_route_fails_when_the_pose_is_lost() -> None:
    board = board_at((1.0, 0.0, 0.0), walls=BOX)
    board.quality = LOST
    board.set(keys.ROUTE, Route(((3.0, 0.0),), None, "test"))
    [tick] = run(FollowRoute("Follow"), board, 1)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.POSE_LOST


# --- PassThroughDoor --------------------------------------------------------------------------


def test_pass_through_the_next_door_pops_it() -> None:
    board = board_at((2.5, 0.3, math.pi / 2), stack=[1, 0])
    ticks = run(PassThroughDoor("Through"), board, 100)
    assert ticks[-1].status == Status.SUCCESS
    x, y, a = board.odom_pose  # type: ignore[misc]
    assert abs(x - 2.5) < 0.05 and abs(y - 1.1) < 0.05
    assert board.get(keys.DOOR_STACK) == [1]
    assert min(abs(t.pose[0] - 2.5) for t in ticks if t.pose) < 0.03


def test_the_retry_of_a_pass_stalled_behind_the_door_goes_on_not_back() -> None:
    # 11667: the pass stalled 0.2 m behind the next door, where the tracker already had PICO
    # in the room beyond; the retry went back out through it, popped it as passed, and that
    # room was left entered but never explored
    board = board_at((2.5, 0.9, math.pi / 2), stack=[1, 0])
    node = PassThroughDoor("Through")
    run(node, board, 1, move=False)  # set off from the hallway...
    board.set(keys.WORLD_MODEL, hospital_model(current_room=1, pose=(2.5, 0.9, math.pi / 2)))
    stalled = run(node, board, 400, move=False)  # ...and stuck behind the door, in A
    assert stalled[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.SETPOINT_BLOCKED
    ticks = run(node, board, 100)  # the retry
    assert ticks[-1].status == Status.SUCCESS
    x, y, a = board.odom_pose  # type: ignore[misc]
    assert abs(x - 2.5) < 0.05 and abs(y - 1.1) < 0.05  # on to 0.4 m behind the door, in A
    assert board.get(keys.DOOR_STACK) == [1]


def test_a_pass_out_of_the_room_it_entered_by_goes_back_through_it() -> None:
    # the route of a search starts in a room and leaves it by its entrance: out, not in
    model = hospital_model(current_room=1, pose=(2.5, 1.1, -math.pi / 2))
    board = board_at((2.5, 1.1, -math.pi / 2), stack=[0], model=model)
    ticks = run(PassThroughDoor("Through"), board, 100)
    assert ticks[-1].status == Status.SUCCESS
    assert board.odom_pose[1] == pytest.approx(0.3, abs=0.05)  # type: ignore[index]


def test_pass_through_centres_on_the_jambs_it_sees() -> None:
    model = hospital_model()
    off = model.door(0).model_copy(update={"p1": (2.22, 0.7), "p2": (3.02, 0.7)})  # 12 cm off
    model = model.model_copy(update={"doors": (off, *model.doors[1:])})
    board = board_at((2.62, 0.3, math.pi / 2), stack=[0], model=model)
    ticks = run(PassThroughDoor("Through"), board, 100)
    assert ticks[-1].status == Status.SUCCESS
    crossing = [t.pose for t in ticks if t.pose is not None and abs(t.pose[1] - 0.7) < 0.05]
    assert crossing and all(abs(p[0] - 2.5) < 0.05 for p in crossing)  # near the true centre
    seen: Door = board.get(keys.WORLD_MODEL).door(0)
    assert abs(seen.center[0] - 2.5) < 0.03  # the map's door moved with the jambs


def test_a_wall_in_the_doorway_fails_door_missed() -> None:
    closed = np.vstack([WALLS, segments([(2.1, 0.7), (2.9, 0.7)])])
    board = board_at((2.5, 0.3, math.pi / 2), walls=closed, stack=[0])
    ticks = run(PassThroughDoor("Through"), board, 100)
    assert ticks[-1].status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.DOOR_MISSED


def test_backing_out_through_the_entrance() -> None:
    board = board_at((5.5, -4.1, math.pi / 2), model=hospital_model(current_room=3))
    node = PassThroughDoor("Out", PassThroughDoor.Params(door="entrance"))
    ticks = run(node, board, 100)
    assert ticks[-1].status == Status.SUCCESS and board.odom_pose[1] == pytest.approx(
        -3.3, abs=0.05
    )  # type: ignore[index]


def test_live_jambs_sees_the_door_and_a_wall_inside_it() -> None:
    pts = scan_at((2.5, 0.2, math.pi / 2), WALLS)
    from pico_bt.core.geometry import to_parent

    xy = to_parent((2.5, 0.2, math.pi / 2), pts.xy)
    seen = live_jambs(xy, np.array([2.5, 0.7]), np.array([1.0, 0.0]), np.array([0.0, 1.0]), 0.8)
    assert seen is not None
    shift, width, blocked = seen
    assert abs(shift) < 0.02 and abs(width - 0.8) < 0.03 and not blocked


# --- TurnInPlace ------------------------------------------------------------------------------


@pytest.mark.parametrize("angle", [180.0, -90.0, 30.0])
def test_turn_in_place_by_the_localised_heading(angle: float) -> None:
    board = board_at((6.0, 0.0, 0.3), walls=BOX)
    ticks = run(TurnInPlace("Turn", TurnInPlace.Params(angle_deg=angle)), board, 100)
    assert ticks[-1].status == Status.SUCCESS
    turned = math.degrees(board.odom_pose[2] - 0.3)  # type: ignore[index]
    assert (turned - angle + 180) % 360 - 180 == pytest.approx(0.0, abs=3.0)
    assert ticks[-1].time < abs(angle) / 60 + 1.0  # 1.2 rad/s: no slow tail


# --- the safety layer pauses a low state and resumes it where it was ---------------------------


def test_safety_pauses_follow_route_and_it_resumes_where_it_was() -> None:
    board = board_at((0.0, 0.0, 0.0), walls=BOX)
    board.set(keys.ROUTE, Route(((2.0, 0.0), (2.0, 1.5), (0.5, 1.5)), None, "test"))
    follow = FollowRoute("Follow")
    guard = WallRepulsion("Safety", follow)

    # drive past the first waypoint
    run(
        guard,
        board,
        200,
        until=lambda t: follow.index == 1 and t.pose is not None and t.pose[1] > 0.5,
    )
    index = follow.index
    assert index == 1 and follow.status == Status.RUNNING
    # a wall appears 0.3 m to the right of the robot (heading +y): the safety layer takes over
    for _ in range(20):
        x = board.odom_pose[0]  # type: ignore[index]
        board.walls = np.vstack([BOX, segments([(x + 0.3, -2.0), (x + 0.3, 3.0)])])
        [tick] = run(guard, board, 1)
        assert guard.active and tick.status == Status.RUNNING
        assert tick.command.vx == 0.0 and tick.command.vy > 0.0  # side-driving away, left
        assert follow.status == Status.RUNNING and follow.index == index  # paused, not reset
    board.time += 2.0  # a long pause must not count as a stall
    # the wall goes away: the route goes on from the same waypoint to its end
    board.walls = BOX
    rest = run(guard, board, 300)
    assert rest[-1].status == Status.SUCCESS
    assert board.get(keys.FAILURE) is not keys.FailureReason.SETPOINT_BLOCKED
    x, y, _ = board.odom_pose  # type: ignore[misc]
    assert math.hypot(x - 0.5, y - 1.5) < 0.05
