"""The room routine that gathers while moving, on ray-cast scans of the small hospital:
``GatherFeatures`` (every scan from a known pose), ``TurnToView`` (only as far as the view
needs), ``PlanRoute`` to the ``view_point``, ``AddRoomToWorldModel`` on what was gathered,
and backing out the way PICO came in (``IsAtEntranceFacingIn``, ``PassThroughDoor``
``backward``)."""

from __future__ import annotations

import math

import numpy as np
import py_trees
import pytest
from py_trees.common import Status

from pico_bt.behaviours.exploration import AddRoomToWorldModel
from pico_bt.behaviours.navigation import PassThroughDoor, PlanRoute, RouteGoal
from pico_bt.behaviours.room_view import GatherFeatures, IsAtEntranceFacingIn, TurnToView
from pico_bt.control.planning import Route
from pico_bt.core import keys
from pico_bt.core.io import Command
from pico_bt.mapping.rooms import AveragedFeatures, Rectangle
from pico_bt.mapping.world_model import Door, Room, WorldModel, move_to, new_world_model
from pico_bt.mapping.world_model import Pose2D as ModelPose
from tests.behaviours.hospital_helpers import (
    LOST,
    LocalisedBoard,
    hospital_model,
    run,
    small_hospital,
)

# Room B of the small hospital (x 4..7, y -3.7..-0.7), entered from the hallway through its
# north wall at x 5.1..5.9; a door in its south wall (x 5.1..5.9) leads to room C.
B = Rectangle.from_limits(np.array([5.5, -0.7]), -math.pi / 2, 0.0, 3.0, -1.5, 1.5)
INSIDE_FACING_IN = (5.5, -1.1, -math.pi / 2)
INSIDE_FACING_OUT = (5.5, -1.1, math.pi / 2)


def entered_b(pose: tuple[float, float, float]) -> WorldModel:
    model = new_world_model(ModelPose(x=5.5, y=0.0))
    model = model.model_copy(
        update={
            "doors": (Door(id=0, p1=(5.1, -0.7), p2=(5.9, -0.7), rooms=(0,), normal=(0.0, 1.0)),),
            "rooms": (Room(id=0, name="hallway", kind="hallway", doors=(0,), explored=True),),
        }
    )
    return move_to(model, ModelPose(x=pose[0], y=pose[1], yaw=pose[2]))


def board_in_b(pose: tuple[float, float, float]) -> LocalisedBoard:
    board = LocalisedBoard(odom_pose=pose, walls=small_hospital())
    board.set(keys.WORLD_MODEL, entered_b(pose))
    board.set(keys.DOOR_STACK, [])
    board.set(keys.ROOM_ESTIMATE, B)
    return board


def c_doors(features: AveragedFeatures) -> list[object]:
    return [d for d in features.doors if np.allclose(d.centre, (5.5, -3.7), atol=0.05)]


# --- GatherFeatures -------------------------------------------------------------------------


def test_gather_counts_a_door_once_seen_in_three_scans_from_known_poses_while_moving() -> None:
    board = board_in_b((5.5, -1.0, -math.pi / 2))
    board.set_sent(Command(0.2, 0.0, 0.0))  # driving into the room
    node = GatherFeatures("Gather")
    ticks = run(node, board, 2, move=False)
    assert all(t.status == Status.RUNNING for t in ticks)
    assert all(t.command.is_stop for t in ticks)  # it commands nothing
    assert not c_doors(board.get(keys.FEATURES))  # seen twice: not counted yet
    board.odom_pose = (5.5, -1.4, -math.pi / 2)  # further in: a scan from another pose
    run(node, board, 1, move=False)
    f: AveragedFeatures = board.get(keys.FEATURES)
    [door] = c_doors(f)  # in the world frame, the same door from both poses
    assert door.width == pytest.approx(0.8, abs=0.05) and door.count == 3
    views = board.get(keys.ROOM_VIEWS)
    assert views.shape == (3, 3) and views[-1] == pytest.approx([5.5, -1.4, -math.pi / 2])
    assert f.scans == 3 and len(f.lines) > 0


def test_gather_skips_the_scans_of_a_lost_pose() -> None:
    board = board_in_b(INSIDE_FACING_IN)
    board.quality = LOST
    run(GatherFeatures("Gather"), board, 5, move=False)
    assert board.get(keys.ROOM_VIEWS).shape == (0, 3)
    assert board.get(keys.FEATURES) is None


# --- TurnToView -----------------------------------------------------------------------------


def test_turn_to_view_does_not_turn_when_the_room_is_already_in_view() -> None:
    board = board_in_b(INSIDE_FACING_IN)
    board.set(keys.ROOM_VIEWS, np.array([INSIDE_FACING_IN] * 3))
    [tick] = run(TurnToView("Look"), board, 1, move=True)
    assert tick.status == Status.SUCCESS and tick.command.is_stop
    assert "room in view" in tick.feedback


def test_turn_to_view_turns_only_as_far_as_the_field_of_view_needs() -> None:
    # facing out of the room, having seen nothing of it: it turns until the three walls to
    # search (not the entrance wall) have been seen in three scans, well short of a half
    # turn, and what was gathered puts the door to C in the world model
    board = board_in_b(INSIDE_FACING_OUT)
    look = py_trees.composites.Parallel(
        "Gather while looking",
        policy=py_trees.common.ParallelPolicy.SuccessOnOne(),
        children=[GatherFeatures("Gather"), TurnToView("Look")],
    )
    ticks = run(look, board, 80, move=True)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    assert board.odom_pose is not None
    turned = abs(math.remainder(board.odom_pose[2] - INSIDE_FACING_OUT[2], 2 * math.pi))
    assert 0.5 < turned < math.pi - 0.5
    assert len(ticks) < 40  # the 2018 routine: 10 scans, a half turn, 10 scans
    [tick] = run(AddRoomToWorldModel("Add"), board, 1, move=False)
    assert tick.status == Status.SUCCESS and "1 new door" in tick.feedback


def test_turn_to_view_fails_without_a_measured_room() -> None:
    board = board_in_b(INSIDE_FACING_IN)
    board.set(keys.ROOM_ESTIMATE, None)
    [tick] = run(TurnToView("Look"), board, 1, move=False)
    assert tick.status == Status.FAILURE
    assert board.get(keys.FAILURE) is keys.FailureReason.ROOM_NOT_MEASURED


# --- PlanRoute to the view point --------------------------------------------------------------


def test_the_view_point_is_here_when_what_is_left_is_in_view_from_here() -> None:
    board = board_in_b(INSIDE_FACING_IN)
    plan = PlanRoute("Plan", PlanRoute.Params(to=RouteGoal.VIEW_POINT))
    [tick] = run(plan, board, 1, move=False)
    assert tick.status == Status.SUCCESS
    route: Route = board.get(keys.ROUTE)
    assert route.waypoints[0] == pytest.approx(INSIDE_FACING_IN[0:2])
    assert route.final_yaw is None  # TurnToView turns as far as needed there


def test_the_view_point_of_a_long_room_lies_deeper_in() -> None:
    # the same room but 5 m deep and 2.5 m wide: the far ends of the side walls are too
    # oblique from the door; what the scans on the way saw need not be seen again
    long_b = Rectangle.from_limits(np.array([5.5, -0.7]), -math.pi / 2, 0.0, 5.0, -1.25, 1.25)
    board = board_in_b(INSIDE_FACING_IN)
    board.set(keys.ROOM_ESTIMATE, long_b)
    board.set(keys.ROOM_VIEWS, np.array([INSIDE_FACING_IN] * 3))
    run(PlanRoute("Plan", PlanRoute.Params(to=RouteGoal.VIEW_POINT)), board, 1, move=False)
    route: Route = board.get(keys.ROUTE)
    x, y = route.waypoints[0]
    assert x == pytest.approx(5.5, abs=0.15) and -3.7 < y < -1.4


# --- backing out the way PICO came in -----------------------------------------------------------


@pytest.mark.parametrize(
    ("pose", "answer"),
    [
        ((5.5, -4.1, -math.pi / 2), Status.SUCCESS),  # just inside C's entrance, facing in
        ((5.53, -4.1, -math.pi / 2 + 0.3), Status.SUCCESS),
        ((5.5, -4.1, math.pi / 2), Status.FAILURE),  # facing out: drive out as before
        ((5.6, -4.1, -math.pi / 2), Status.FAILURE),  # 0.1 m off the door's centre line
        ((5.5, -5.2, -math.pi / 2), Status.FAILURE),  # deep in the room
    ],
)
def test_is_at_entrance_facing_in(pose: tuple[float, float, float], answer: Status) -> None:
    board = LocalisedBoard(odom_pose=pose, walls=small_hospital())
    board.set(keys.WORLD_MODEL, hospital_model(current_room=3, pose=pose))
    [tick] = run(IsAtEntranceFacingIn("At the entrance?"), board, 1, move=False)
    assert tick.status == answer, tick.feedback


def test_is_at_entrance_facing_in_fails_in_the_hallway() -> None:
    board = LocalisedBoard(odom_pose=(2.5, 0.0, 0.0), walls=small_hospital())
    board.set(keys.WORLD_MODEL, hospital_model())
    [tick] = run(IsAtEntranceFacingIn("At the entrance?"), board, 1, move=False)
    assert tick.status == Status.FAILURE


def test_backing_out_through_the_entrance_without_turning_round() -> None:
    # from just inside C, facing in: reverse through C's entrance into B, still facing C
    board = LocalisedBoard(odom_pose=(5.5, -4.1, -math.pi / 2), walls=small_hospital())
    board.set(keys.WORLD_MODEL, hospital_model(current_room=3))
    board.set(keys.DOOR_STACK, [])
    node = PassThroughDoor("Back out", PassThroughDoor.Params(door="entrance", backward=True))
    ticks = run(node, board, 100)
    assert ticks[-1].status == Status.SUCCESS, ticks[-1].feedback
    assert board.odom_pose is not None
    x, y, yaw = board.odom_pose
    assert y == pytest.approx(-3.3, abs=0.05) and x == pytest.approx(5.5, abs=0.03)
    assert all(abs(math.remainder(t.pose[2] + math.pi / 2, 2 * math.pi)) < 0.05 for t in ticks)
    moving = [t.command for t in ticks if t.command.vx or t.command.vy]
    assert moving and all(c.blind_reverse and c.vx < 0 for c in moving)
