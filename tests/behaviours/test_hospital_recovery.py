"""Recoveries in the low-state trees, read from the failure reason: a missed door is
re-scanned, a lost pose re-localised, a blocked leg re-planned; all of it bounded.

The real tree files run with scripted stand-ins whose failures are given per attempt.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from py_trees.common import Status

from pico_bt.behaviours.base import PicoBehaviour
from pico_bt.core import keys
from pico_bt.trees.loader import load_tree
from tests.behaviours.helpers import tick_n
from tests.behaviours.hospital_helpers import LocalisedBoard, hospital_model
from tests.behaviours.test_hospital_world import _stub, scripted_registry

TREES = Path(__file__).resolve().parents[2] / "trees" / "hospital"
calls: list[str] = []


def scripted(
    name: str, outcomes: list[keys.FailureReason | None], fields: tuple[str, ...] = ()
) -> type:
    """A stand-in that fails with the given reasons, attempt by attempt (None: succeeds)."""
    attempts = iter(outcomes)

    def act(self: PicoBehaviour) -> Status:
        reason = next(attempts, None)
        calls.append(f"{name}:{'ok' if reason is None else reason.value}")
        if reason is None:
            return Status.SUCCESS
        self.bb.set(keys.FAILURE, reason)
        return Status.FAILURE

    return _stub(name, act, fields)


def recorder(name: str, fields: tuple[str, ...] = ()) -> type:
    return _stub(name, lambda self: calls.append(name), fields)


def run_tree(file: str, **overrides: type) -> list[Any]:
    calls.clear()
    board = LocalisedBoard(odom_pose=(2.5, 0.0, 0.0))
    board.set(keys.WORLD_MODEL, hospital_model())
    board.set(keys.DOOR_STACK, [0])
    loaded = load_tree(TREES / file, scripted_registry(**overrides))
    return tick_n(loaded.root, board, 50, move=False)


PASS_FIELDS = ("door", "stop", "after_m", "max_speed")
FOLLOW_FIELDS = ("stop", "reach_m", "reach_yaw_rad")


def test_a_missed_door_is_rescanned_then_passed() -> None:
    ticks = run_tree(
        "go_inside_room.yaml",
        PassThroughDoor=scripted(
            "PassThroughDoor", [keys.FailureReason.DOOR_MISSED, None], PASS_FIELDS
        ),
        RescanDoor=recorder("RescanDoor", ("door", "scans", "search_m")),
    )
    assert ticks[-1].status == Status.SUCCESS
    assert calls == ["PassThroughDoor:door_missed", "RescanDoor", "PassThroughDoor:ok"]


def test_a_lost_pose_is_relocalised_then_the_leg_replanned() -> None:
    ticks = run_tree(
        "go_to_next_room.yaml",
        FollowRoute=scripted("FollowRoute", [keys.FailureReason.POSE_LOST, None], FOLLOW_FIELDS),
        Relocalise=recorder("Relocalise", ("timeout_s",)),
        PlanRoute=recorder("PlanRoute", ("to", "before_m", "parking_approach_m", "max_speed")),
    )
    assert ticks[-1].status == Status.SUCCESS
    assert calls == [
        "PlanRoute",
        "FollowRoute:pose_lost",
        "Relocalise",
        "PlanRoute",
        "FollowRoute:ok",
    ]


def test_a_blocked_leg_is_replanned_but_not_forever() -> None:
    blocked = [keys.FailureReason.SETPOINT_BLOCKED] * 10
    ticks = run_tree(
        "go_to_next_room.yaml",
        FollowRoute=scripted("FollowRoute", blocked, FOLLOW_FIELDS),
        PlanRoute=recorder("PlanRoute", ("to", "before_m", "parking_approach_m", "max_speed")),
    )
    assert ticks[-1].status == Status.FAILURE  # three attempts, then the reason goes up
    assert calls.count("FollowRoute:setpoint_blocked") == 3 and calls.count("PlanRoute") == 3


def test_an_unknown_failure_is_not_recovered_by_a_recovery_for_another_reason() -> None:
    ticks = run_tree(
        "go_inside_room.yaml",
        PassThroughDoor=scripted("PassThroughDoor", [keys.FailureReason.NO_ROUTE] * 5, PASS_FIELDS),
        RescanDoor=recorder("RescanDoor", ("door", "scans", "search_m")),
        Relocalise=recorder("Relocalise", ("timeout_s",)),
    )
    assert ticks[-1].status == Status.FAILURE
    assert "RescanDoor" not in calls and "Relocalise" not in calls
