"""A room PICO entered but could not explore is come back to once, after the other doors,
and named at the mission's end if it is still unexplored (never silently dropped).

Generated hospital 5617 under moving_object: entering A the box stood in view, A was not
measured (five tries in half a second), the door stack went on without it, and the mission
ended as a success of the tree with 3 of 5 rooms (A and the room behind it never seen).
"""

from __future__ import annotations

from py_trees.common import Status

from pico_bt.behaviours.base import PicoBehaviour
from pico_bt.behaviours.world import (
    AreAllRoomsExplored,
    IsInRoomOfNextDoor,
    RevisitRoomLast,
    rooms_given_up,
)
from pico_bt.core import keys
from pico_bt.mapping.world_model import WorldModel
from tests.behaviours.helpers import Board, tick_n
from tests.behaviours.hospital_helpers import hospital_model
from tests.behaviours.test_hospital_world import (
    ENTERED_BY,
    _key,
    _stub,
    log,
    run_visits,
    scripted_registry,
)


def _unexplored(model: WorldModel, room_id: int) -> WorldModel:
    rooms = tuple(
        r.model_copy(update={"explored": False}) if r.id == room_id else r for r in model.rooms
    )
    return model.model_copy(update={"rooms": rooms})


# --- the leaves, on a scripted blackboard ---------------------------------------------------


def test_revisit_puts_the_entrance_at_the_bottom_of_the_stack_once() -> None:
    board = Board()
    board.set(keys.WORLD_MODEL, _unexplored(hospital_model(current_room=1), 1))  # in A (door 0)
    board.set(keys.DOOR_STACK, [2, 1])
    [tick] = tick_n(RevisitRoomLast("Again"), board, 1)
    assert tick.status == Status.SUCCESS
    assert board.get(keys.DOOR_STACK) == [0, 2, 1]  # A's entrance visited after the others
    assert board.get(keys.ROOMS_REVISITED) == [1]
    board.set(keys.DOOR_STACK, [])
    [tick] = tick_n(RevisitRoomLast("Again"), board, 1)  # A given up a second time
    assert tick.status == Status.FAILURE and "second time" in tick.feedback
    assert board.get(keys.DOOR_STACK) == []


def test_revisit_needs_an_unexplored_room() -> None:
    for model in (hospital_model(current_room=0), hospital_model(current_room=1)):
        board = Board()
        board.set(keys.WORLD_MODEL, model)  # the hallway; A explored
        board.set(keys.DOOR_STACK, [2])
        [tick] = tick_n(RevisitRoomLast("Again"), board, 1)
        assert tick.status == Status.FAILURE and board.get(keys.DOOR_STACK) == [2]


def test_a_door_back_into_a_room_given_up_opens_from_the_room_it_was_entered_from() -> None:
    model = _unexplored(hospital_model(), 1)  # A (behind door 0, off the hallway) given up
    for here, expected in ((0, Status.SUCCESS), (1, Status.FAILURE)):
        board = Board()
        board.set(keys.WORLD_MODEL, model.model_copy(update={"current_room": here}))
        board.set(keys.DOOR_STACK, [0])
        [tick] = tick_n(IsInRoomOfNextDoor("Here?"), board, 1)
        assert tick.status == expected, tick.feedback
    # an explored room's entrance still opens from either side (as before)
    board = Board()
    board.set(keys.WORLD_MODEL, hospital_model(current_room=1))
    board.set(keys.DOOR_STACK, [0])
    [tick] = tick_n(IsInRoomOfNextDoor("Here?"), board, 1)
    assert tick.status == Status.SUCCESS


def test_all_rooms_explored_names_the_rooms_given_up() -> None:
    board = Board()
    board.set(keys.WORLD_MODEL, hospital_model())
    [tick] = tick_n(AreAllRoomsExplored("All?"), board, 1)
    assert tick.status == Status.SUCCESS
    board.set(keys.WORLD_MODEL, _unexplored(hospital_model(), 3))
    [tick] = tick_n(AreAllRoomsExplored("All?"), board, 1)
    assert tick.status == Status.FAILURE and "C" in tick.feedback
    assert board.get(keys.FAILURE) == keys.FailureReason.ROOMS_UNSEEN


# --- through the real explore.yaml (moves scripted) ------------------------------------------


def _measure_fails_in(room: str, times: int) -> type:
    """MeasureRoom failing (ROOM_NOT_MEASURED) on its first ``times`` visits of ``room``
    (the explore tree retries a measure five times each visit)."""
    tries = {"n": 0}

    def measure(self: PicoBehaviour) -> Status:
        model: WorldModel = self._read(keys.WORLD_MODEL)
        entrance = model.room(model.current_room).entrance
        if entrance is not None and ENTERED_BY[_key(model.door(entrance))] == room:
            tries["n"] += 1
            if tries["n"] <= 5 * times:
                self.bb.set(keys.FAILURE, keys.FailureReason.ROOM_NOT_MEASURED)
                return Status.FAILURE
        return Status.SUCCESS

    return _stub("MeasureRoom", measure)


def test_a_room_not_measured_is_come_back_to_after_the_other_doors() -> None:
    board, ticks = run_visits(scripted_registry(MeasureRoom=_measure_fails_in("P3", 1)))
    assert ticks[-1].status == Status.SUCCESS
    assert log[0] == "into P3" and log[1] != "into P6"  # given up for now, nest unseen yet
    again = [i for i, entry in enumerate(log) if entry == "into P3"]
    assert len(again) == 2 and log.index("into P1") < again[1]  # after the other doors
    assert "into P6" in log[again[1] :]  # its nest explored on the second visit
    final: WorldModel = board.get(keys.WORLD_MODEL)
    assert all(r.explored for r in final.rooms) and len(final.rooms) == 7
    assert board.get(keys.DOOR_STACK) == []


def test_a_room_given_up_twice_is_left_unexplored_and_named() -> None:
    board, ticks = run_visits(scripted_registry(MeasureRoom=_measure_fails_in("P3", 2)))
    assert log.count("into P3") == 2 and "into P6" not in log
    final: WorldModel = board.get(keys.WORLD_MODEL)
    [p3] = [r.name for r in final.rooms if r.kind == "room" and not r.explored]
    assert rooms_given_up(final) == [p3]
    [tick] = tick_n(AreAllRoomsExplored("All?"), board, 1)
    assert tick.status == Status.FAILURE and p3 in tick.feedback
