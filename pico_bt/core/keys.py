"""The blackboard contract: the keys the IO layer and the behaviours share.

All keys are absolute. The IO layer (``pico_bt.runtime.sensing``) writes the sensor snapshot
before each tick and reads ``COMMAND`` after it; behaviours read the snapshot and write
``COMMAND`` (one writer per tick: the running leaf, or the safety decorator overruling it).

| key | type | unit | written by |
|---|---|---|---|
| ``/time`` | float | s (IO clock) | IO layer |
| ``/laser`` | LaserData or None | | IO layer (last scan, kept when none is new) |
| ``/laser_age`` | float | s since the scan's timestamp | IO layer |
| ``/points`` | ScanPoints | robot frame, m | IO layer (valid beams of ``/laser``) |
| ``/odometry`` | OdometryData or None | m, rad | IO layer |
| ``/effort`` | ControlEffort or None | | IO layer |
| ``/command_sent`` | Command | m/s, rad/s | IO layer (what went to the base last tick) |
| ``/command`` | Command | m/s, rad/s | behaviours (reset to STOP before each tick) |
| ``/speech`` | list[str] | | behaviours append; the IO layer speaks and clears |
| ``/failure`` | FailureReason | | behaviours (why a branch failed) |
| ``/phase`` | str | | behaviours (mission phase, for progress and the log) |
| ``/time_limit`` | float | s, the run's time limit | runner (read by the mission guard) |
| ``/still_since`` | float | s (IO clock): when the base last moved the referee's distance | the mission guard (read by the watches of standing) |
| ``/safety_active`` | bool | | the safety decorator (it overruled the tree this tick) |
| ``/passage`` | Passage or None | m beyond the footprint, s | moves passing a narrow opening (the clearance the safety decorator keeps until then; None: its own) |
| ``/safety_yield`` | float | s (IO clock) | the safety decorators: every layer gives way to the tree until then |

Localisation, the semantic world model and the object search add (``behaviours/localise.py``, ``world.py``, ``exploration.py``,
``navigation.py``, ``parking.py``, ``search.py``):

| key | type | unit | written by |
|---|---|---|---|
| ``/pose`` | drive.Pose2D | global frame (start = origin), m, rad | Localise |
| ``/pose_quality`` | localise.PoseQuality | | Localise |
| ``/pose_reset`` | list of (x, y, yaw) or None | global, m, rad | LoadWorldModel, Relocalise |
| ``/scan_lines`` | localise.TimedLines | robot frame | Localise (each new scan; fitted on first use) |
| ``/map_walls`` | (N, 4) float array | global, m | Localise (mapping), LoadWorldModel |
| ``/mapping`` | bool | | StartWorldModel, LoadWorldModel |
| ``/world_model`` | world_model.WorldModel | global | TrackRoom and the world-model leaves |
| ``/world_model_file`` | str or None | path | the runner (``--world-model``: phase 2 input) |
| ``/world_model_out`` | str or None | path | the runner (``OUT/world_model.json``) |
| ``/door_stack`` | list[int] | door ids, top = last | exploration / search leaves |
| ``/unreachable_doors`` | list[int] | door ids | DropNextDoor |
| ``/hallway`` | rooms.Rectangle | global | MeasureHallway, ExploreCorridor |
| ``/beside_start`` | wall_coverage_start.BesideStart | the hallway's frame at the start | ExploreCorridor (``watch_beside_start``) |
| ``/room_estimate`` | rooms.Rectangle | global | MeasureRoom, AddRoomToWorldModel |
| ``/features`` | rooms.AveragedFeatures | global | AverageFeatures, GatherFeatures |
| ``/room_views`` | (N, 3) float array | global x, y, yaw of the scans gathered | GatherFeatures |
| ``/route`` | planning.Route | global | PlanRoute |
| ``/search_rooms`` | list[int] | room ids still to search | PlanObjectSearch, PlanDoorStackToRoom |
| ``/object`` | object_search.ObjectEstimate | global | FindObject, StandNextToObject |
| ``/occupancy`` | frontiers.OccupancyMap | global grid | MapOccupancy, LoadWorldModel |
| ``/known_occupancy`` | frontiers.OccupancyMap or None | the grid phase 1 saved | LoadWorldModel |
| ``/frontier_plan`` | frontiers.FrontierPlan or None | global | IsExplored, PlanToFrontier |
| ``/given_up`` | list of (x, y) | global, m | PlanToFrontier (frontiers given up) |
| ``/search_room`` | int or None | room id being searched | PlanPathTo |
| ``/grid_handover`` | FailureReason or None | why the door stack stopped (None: it explores) | HandOverToGrid |
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

TIME = "/time"
LASER = "/laser"
LASER_AGE = "/laser_age"
POINTS = "/points"
ODOMETRY = "/odometry"
EFFORT = "/effort"
COMMAND_SENT = "/command_sent"
COMMAND = "/command"
SPEECH = "/speech"
FAILURE = "/failure"
PHASE = "/phase"
TIME_LIMIT = "/time_limit"
# s (IO clock): when the odometry last moved the mission guard's min_progress_m (its referee's
# own measure of standing, published for the tree-level watches that act before it)
STILL_SINCE = "/still_since"
SAFETY_ACTIVE = "/safety_active"
PASSAGE = "/passage"
SAFETY_YIELD = "/safety_yield"
# (N, 3): where something moved into space the laser saw free lately: x, y (odometry frame,
# m), when (s); written by the IO layer (``pico_bt.perception.moving_view.MovedInMemory``)
MOVED_IN = "/moved_in"

# --- localisation, the semantic world model, exploration and the object search ---
POSE = "/pose"
POSE_QUALITY = "/pose_quality"
POSE_RESET = "/pose_reset"
SCAN_LINES = "/scan_lines"
MAP_WALLS = "/map_walls"
MAPPING = "/mapping"
WORLD_MODEL = "/world_model"
WORLD_MODEL_FILE = "/world_model_file"
WORLD_MODEL_OUT = "/world_model_out"
DOOR_STACK = "/door_stack"
UNREACHABLE_DOORS = "/unreachable_doors"
# rooms entered but not explored whose entrance went back on the door stack (once each)
ROOMS_REVISITED = "/rooms_revisited"
HALLWAY = "/hallway"
BESIDE_START = "/beside_start"
ROOM_ESTIMATE = "/room_estimate"
FEATURES = "/features"
# poses (N, 3) of the scans gathered in the room so far (the room routine that gathers moving)
ROOM_VIEWS = "/room_views"
ROUTE = "/route"
SEARCH_ROOMS = "/search_rooms"
OBJECT = "/object"
# (x, y) m: centres of the object candidates given up (not seen again from next to them)
GIVEN_UP_OBJECTS = "/given_up_objects"
# the occupancy grid (everything the laser saw, clutter included) and the exploration of it
OCCUPANCY = "/occupancy"
KNOWN_OCCUPANCY = "/known_occupancy"
FRONTIER_PLAN = "/frontier_plan"
GIVEN_UP = "/given_up"
SEARCH_ROOM = "/search_room"
# (x, y) m: a point of the floor the grid shows that no room of the segmentation holds (the
# largest piece), where the exploration goes to look again before it gives up
UNCLAIMED_FLOOR = "/unclaimed_floor"
# the door stack's exploration handed over to the grid's (the reason it stopped), or None
GRID_HANDOVER = "/grid_handover"


@dataclass(frozen=True)
class Passage:
    """A move passing a narrow opening (``/passage``): the safety decorator keeps only
    ``clearance_m`` beyond the footprint until IO time ``until_s``; the move renews it every
    tick, so it lapses by itself a moment after the move ends, whatever ends it."""

    clearance_m: float
    until_s: float


class FailureReason(enum.Enum):
    """Why a branch failed; recovery branches read this, never the feedback text."""

    NONE = "none"
    TIME_LIMIT = "time_limit"
    NO_PROGRESS = "no_progress"
    EXIT_NOT_FOUND = "exit_not_found"
    EXIT_LOST = "exit_lost"
    CORRIDOR_LOST = "corridor_lost"
    SETPOINT_BLOCKED = "setpoint_blocked"
    NO_SENSOR_DATA = "no_sensor_data"
    DOOR_MISSED = "door_missed"
    POSE_LOST = "pose_lost"
    NO_ROUTE = "no_route"
    OBJECT_NOT_FOUND = "object_not_found"
    # exploring rooms and searching them (the world-model leaves)
    HALLWAY_NOT_FOUND = "hallway_not_found"
    ROOM_NOT_MEASURED = "room_not_measured"
    NO_WORLD_MODEL = "no_world_model"
    WALL_NOT_FOUND = "wall_not_found"
    PARKING_FAILED = "parking_failed"
    # giving up a way that is not one (recovery leaves read these)
    NOT_AN_EXIT = "not_an_exit"  # the gap leads nowhere: a recess beside a cabinet or a block
    DEAD_END = "dead_end"  # the way ahead is closed: a wall across it, or it ended too soon
    # the occupancy-grid exploration (frontiers) and its paths
    PATH_BLOCKED = "path_blocked"
    FRONTIER_UNREACHABLE = "frontier_unreachable"
    ROOMS_UNSEEN = "rooms_unseen"
    # the corridor drive's net: a stretch of the hallway's walls neither seen nor a door
    WALLS_UNSEEN = "walls_unseen"
    # a tree-level watch: the base stood (moved less than the referee's distance) for the
    # watch's window, whatever its moves reported (behaviours.mission.StandingClock)
    STANDING = "standing"
