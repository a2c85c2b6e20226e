"""Localisation behaviours: Localise, TrackRoom, IsPoseGood, Relocalise.

The scans are ray cast from a *true* pose while the odometry reports a drifting one, so the
tests see the laser correct the odometry.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from pico_bt.behaviours.localise import (
    IsPoseGood,
    Localise,
    PoseQuality,
    PoseStatus,
    Relocalise,
    TimedLines,
    TrackRoom,
    scan_lines_for,
)
from pico_bt.core import keys
from pico_bt.core.io import Command, OdometryData
from pico_bt.mapping.localisation import compose
from pico_bt.mapping.world_model import HALLWAY_ID, WorldModel
from pico_bt.worlds.maps import point_segment_distance
from tests.behaviours.helpers import Board, scan_at, tick_n
from tests.behaviours.hospital_helpers import (
    GOOD,
    LOST,
    LocalisedBoard,
    hospital_model,
    small_hospital,
)

WALLS = small_hospital()


def feed(board: Board, true: tuple[float, float, float], odom: tuple[float, float, float]) -> None:
    """The IO layer's snapshot: a scan from the true pose, the (drifting) odometry."""
    board.client.set(keys.TIME, board.time)
    board.client.set(keys.ODOMETRY, OdometryData(*odom, board.time))
    board.client.set(keys.POINTS, scan_at(true, WALLS, board.time))


START = np.array([1.0, 0.0, 0.0])  # where PICO starts: the origin of the global frame
WALLS_GLOBAL = WALLS - np.array([1.0, 0.0, 1.0, 0.0])  # the walls in that frame


def drive(
    node: Localise,
    board: Board,
    path: list[tuple[float, float, float]],
    drift: float = 0.0,
    paused: set[int] | None = None,
) -> list[np.ndarray]:
    """Tick ``node`` along ``path`` (true poses in the map, no turns); the odometry starts at
    zero and over-reads x by ``drift`` per m. Returns the pose errors in the global frame."""
    out = []
    for k, p in enumerate(path):
        true = np.array(p) - START
        odom = true * np.array([1.0 + drift, 1.0, 1.0])
        feed(board, tuple(np.array(p)), tuple(odom))
        if paused is None or k not in paused:
            node.tick_once()
            out.append(np.array(node.state.pose) - true)
        board.time += 0.1
    return out


def straight(
    x0: float, x1: float, y: float = 0.0, step: float = 0.05
) -> list[tuple[float, float, float]]:
    n = int(round(abs(x1 - x0) / step))
    return [(x0 + (x1 - x0) * k / n, y, 0.0) for k in range(n + 1)]


def test_the_first_scan_starts_the_wall_map() -> None:
    board = Board(odom_pose=None)
    node = Localise("Localise")
    feed(board, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    node.tick_once()
    walls = board.get(keys.MAP_WALLS)
    assert node.status == Status.RUNNING and len(walls) >= 3
    assert board.get(keys.POSE_QUALITY).status is PoseStatus.ODOMETRY  # nothing matched yet
    assert isinstance(board.get(keys.SCAN_LINES), TimedLines)


def test_mapping_as_it_goes_keeps_a_drifting_odometry_honest() -> None:
    board = Board(odom_pose=None)
    node = Localise("Localise")
    errors = drive(node, board, straight(1.0, 6.5), drift=0.05)  # 5 % over-read
    final = errors[-1]
    # along a corridor only the door jambs and the walls ahead fix x: the map and the pose
    # stay together within a few centimetres where odometry alone is 0.275 m off
    assert abs(final[0]) < 0.3 * 0.05 * 5.5, final
    assert abs(final[1]) < 0.01 and abs(final[2]) < 0.01
    assert board.get(keys.POSE_QUALITY).status in (PoseStatus.OK, PoseStatus.PARTIAL)
    assert node.state.corrections >= 10


def test_known_walls_correct_the_odometry_and_nothing_is_mapped() -> None:
    board = Board(odom_pose=None)
    board.set(keys.MAP_WALLS, WALLS_GLOBAL)
    board.set(keys.MAPPING, False)
    node = Localise("Localise", Localise.Params(mapping=True))
    errors = drive(node, board, straight(1.0, 6.5), drift=0.08)
    assert np.hypot(*errors[-1][:2]) < 0.03
    assert len(board.get(keys.MAP_WALLS)) == len(WALLS)


def test_a_pause_loses_nothing_the_next_tick_applies_the_whole_odometry_delta() -> None:
    board = Board(odom_pose=None)
    board.set(keys.MAP_WALLS, WALLS_GLOBAL)
    board.set(keys.MAPPING, False)
    node = Localise("Localise")
    path = straight(1.0, 3.0)
    errors = drive(node, board, path, paused=set(range(10, 30)))  # not ticked for 2 s
    assert len(errors) == len(path) - 20
    assert np.hypot(*errors[10][:2]) < 0.02  # the first tick after the pause
    assert np.hypot(*errors[-1][:2]) < 0.02


def test_scans_of_another_place_are_rejected_and_the_pose_is_lost_after_a_while() -> None:
    board = Board(odom_pose=None)
    board.set(keys.MAP_WALLS, WALLS + np.array([30.0, 30.0, 30.0, 30.0]))  # the map is elsewhere
    board.set(keys.MAPPING, False)
    node = Localise("Localise", Localise.Params(lost_after_m=1.0))
    drive(node, board, straight(1.0, 1.8))
    assert board.get(keys.POSE_QUALITY).status is PoseStatus.ODOMETRY  # 0.8 m: not lost yet
    drive(node, board, straight(1.85, 2.5))
    q: PoseQuality = board.get(keys.POSE_QUALITY)
    assert q.status is PoseStatus.LOST and q.rejections > 0


@pytest.mark.parametrize("jump", [(0.0, 0.1, 0.05), (0.08, -0.06, -0.05), (0.0, 0.0, 0.1)])
def test_after_an_odometry_jump_the_next_agreeing_scan_puts_the_pose_back(
    jump: tuple[float, float, float],
) -> None:
    """The odometry jumps (its frame shifts by ``jump``) on the way: the first match is
    rejected as implausible for the odometry's tight uncertainty, the gate is widened, and the
    next scan, which agrees, is accepted; without that the pose stayed ``jump`` off."""
    board = Board(odom_pose=None)
    board.set(keys.MAP_WALLS, WALLS_GLOBAL)
    board.set(keys.MAPPING, False)
    node = Localise("Localise")
    errors = []
    for k, p in enumerate(straight(1.0, 4.0)):
        true = np.array(p) - START
        odom = compose(np.array(jump), true) if k >= 20 else true
        feed(board, p, tuple(odom))
        node.tick_once()
        errors.append(float(np.hypot(*(np.array(node.state.pose) - true)[:2])))
        board.time += 0.1
    assert max(errors[:20]) < 0.02
    assert max(errors[30:]) < 0.02, errors[20:30]  # back within 10 scans (0.5 m)
    assert board.get(keys.POSE_QUALITY).status in (PoseStatus.OK, PoseStatus.PARTIAL)


@pytest.mark.parametrize("at", [20, 23, 26])  # just after a fix, between, just before the next
def test_a_jump_while_mapping_maps_nothing_where_the_jumped_pose_would(at: int) -> None:
    """Mapping as it goes, the odometry jumps by more than the base can move in a tick: the
    scans are not mapped with the jumped pose (which then agreed with its own walls and kept
    the pose off by the jump), the next scan is matched and the pose comes back."""
    errors, off = map_through_jump(np.array([0.06, 0.08, 0.05]), at)
    assert max(errors[at + 10 :]) < 0.03, errors[at:]
    assert max(off) < 0.04, max(off)


def map_through_jump(
    jump: np.ndarray, at: int, sent: Command | None = None
) -> tuple[list[float], list[float]]:
    """Localise mapping as it goes along ``straight(1.0, 5.0)``, the odometry jumping by
    ``jump`` from scan ``at`` on (``sent``: the command the IO reports sent each tick): the
    pose's error per scan, and how far each mapped wall's end lies from the true walls."""
    board = Board(odom_pose=None)
    node = Localise("Localise")
    errors = []
    for k, p in enumerate(straight(1.0, 5.0)):
        true = np.array(p) - START
        odom = compose(jump, true) if k >= at else true
        if sent is not None:
            board.set_sent(sent)
        feed(board, p, tuple(odom))
        node.tick_once()
        errors.append(float(np.hypot(*(np.array(node.state.pose) - true)[:2])))
        board.time += 0.1
    walls = board.get(keys.MAP_WALLS)
    ends = np.vstack([walls[:, 0:2], walls[:, 2:4]])
    return errors, [float(point_segment_distance(e, WALLS_GLOBAL).min()) for e in ends]


def test_a_single_stray_match_does_not_move_the_pose() -> None:
    """One scan of another place (a match that converges elsewhere) only widens the gate: the
    scans after it agree with the pose again and the pose never follows the stray one."""
    board = Board(odom_pose=None)
    board.set(keys.MAP_WALLS, WALLS_GLOBAL)
    board.set(keys.MAPPING, False)
    node = Localise("Localise")
    errors = []
    for k, p in enumerate(straight(1.0, 3.0)):
        true = np.array(p) - START
        seen = (p[0] + 0.15, p[1] + 0.1, p[2]) if k in (8, 12) else p  # two stray scans
        feed(board, seen, tuple(true))
        node.tick_once()
        errors.append(float(np.hypot(*(np.array(node.state.pose) - true)[:2])))
        board.time += 0.1
    assert max(errors) < 0.03, errors


def test_a_reset_request_picks_the_candidate_that_matches() -> None:
    board = Board(odom_pose=None)
    board.set(keys.MAP_WALLS, WALLS)  # the map's frame: PICO starts elsewhere
    board.set(keys.MAPPING, False)
    board.set(keys.POSE_RESET, [(5.0, 0.3, 1.0), (2.2, 0.1, 0.05), (0.0, 0.0, 0.0)])
    node = Localise("Localise")
    feed(board, (2.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    node.tick_once()
    assert np.allclose(node.state.pose, (2.0, 0.0, 0.0), atol=0.02)
    assert board.get(keys.POSE_RESET) is None and board.get(keys.POSE_QUALITY).resets == 1


def test_scan_lines_are_fitted_once_and_shared() -> None:
    board = Board()
    points = scan_at((1.0, 0.0, 0.0), WALLS)
    published = TimedLines(points)
    lines = scan_lines_for(points, published)
    assert scan_lines_for(points, published) is lines  # cached
    other = scan_at((1.5, 0.0, 0.0), WALLS)
    assert scan_lines_for(other, published) is not lines  # another scan: fitted afresh
    del board


# --- TrackRoom --------------------------------------------------------------------------------


def test_track_room_moves_pico_through_a_door_into_the_room_behind() -> None:
    board = LocalisedBoard(odom_pose=(2.5, 0.3, math.pi / 2))
    board.set(keys.WORLD_MODEL, hospital_model())
    node = TrackRoom("Track")
    tick_n(node, board, 1, move=False)
    assert board.get(keys.WORLD_MODEL).current_room == HALLWAY_ID
    board.odom_pose = (2.5, 1.1, math.pi / 2)
    [tick] = tick_n(node, board, 1, move=False)
    model: WorldModel = board.get(keys.WORLD_MODEL)
    assert model.current_room == 1 and tick.feedback == "in room A"
    assert tick.status == Status.RUNNING


def test_track_room_waits_for_a_world_model() -> None:
    [tick] = tick_n(TrackRoom("Track"), LocalisedBoard(), 1)
    assert tick.status == Status.RUNNING and "no world model" in tick.feedback


# --- IsPoseGood, Relocalise --------------------------------------------------------------------


@pytest.mark.parametrize(
    ("quality", "expected"),
    [(GOOD, Status.SUCCESS), (LOST, Status.FAILURE), (None, Status.FAILURE)],
)
def test_is_pose_good(quality: PoseQuality | None, expected: Status) -> None:
    board = Board()
    board.set(keys.POSE_QUALITY, quality)
    [tick] = tick_n(IsPoseGood("Pose good?"), board, 1)
    assert tick.status == expected


def test_relocalise_asks_for_candidates_and_succeeds_on_a_good_reset() -> None:
    board = LocalisedBoard(odom_pose=(2.0, 0.0, 0.0), quality=LOST)
    node = Relocalise("Relocalise")
    [tick] = tick_n(node, board, 1)
    assert tick.status == Status.RUNNING and tick.command.is_stop
    candidates = board.get(keys.POSE_RESET)
    assert len(candidates) == 27 and (2.0, 0.0, 0.0) in candidates
    board.quality = PoseQuality(PoseStatus.OK, 0.01, 0.01, 0.0, 2, 9, resets=1)
    [tick] = tick_n(node, board, 1)
    assert tick.status == Status.SUCCESS


def test_relocalise_fails_with_pose_lost_when_nothing_matches_in_time() -> None:
    board = LocalisedBoard(quality=LOST)
    ticks = tick_n(Relocalise("Relocalise", Relocalise.Params(timeout_s=1.0)), board, 30)
    assert ticks[-1].status == Status.FAILURE and 1.0 < ticks[-1].time <= 1.2
    assert board.get(keys.FAILURE) is keys.FailureReason.POSE_LOST
