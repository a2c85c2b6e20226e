"""py-trees leaves and decorators for PICO, and the registry that names them for YAML trees.

Installed as ``pico_bt.behaviours``. One behaviour per class, named in the design's words
(conditions as questions, actions as imperatives), the YAML ``type:`` being the class name;
the wall-repulsion safety decorator the loader puts over every tree file (``safety``).
Behaviours read the sensor snapshot the IO layer writes and call the pure functions of the
engine; they never touch the simulator. May import ``pico_bt.core``, ``perception``,
``mapping``, ``worlds``, ``control`` and ``trees`` (the registry); the engine imports them
only at the composition root (the CLI).
"""

from __future__ import annotations

from pico_bt.trees.registry import Registry

SAFETY_DECORATOR = "WallRepulsion"


def behaviour_classes() -> list[type]:
    """Every behaviour class a tree may name (the YAML ``type:`` is the class name)."""
    from .corridor import FollowCorridor
    from .escape import DriveToExit, GiveUpExit, IsExitKnown, IsExitVisible
    from .exploration import (
        AddRoomToWorldModel,
        AverageFeatures,
        MeasureHallway,
        MeasureRoom,
        RescanDoor,
    )
    from .frontiers import FollowPath, IsExplored, MapOccupancy, PlanToFrontier
    from .grid_moves import BackOffOnGrid, ForgiveFrontiers, PlanPathTo
    from .hallway_doors import AddHallwayDoors, IsBesideStartSeen
    from .hallway_drive import ExploreCorridor
    from .handover import (
        GiveUpFrontier,
        HandOverToGrid,
        IsEverySeenWallInARoom,
        IsHandedOverToGrid,
        MapOccupancyOnceHandedOver,
        WatchDoorStack,
        WatchStanding,
    )
    from .localise import IsPoseGood, Localise, Relocalise, TrackRoom
    from .mission import MissionGuard, Say, SetPhase, Stop
    from .motion import BackOff, DriveTowardFurthestPoint, TurnBy
    from .navigation import FollowRoute, PassThroughDoor, PlanRoute, TurnInPlace
    from .parking import ApproachWall, ReverseUntilContact
    from .recovery import HasFailedBecause
    from .room_view import GatherFeatures, IsAtEntranceFacingIn, TurnToView
    from .rooms_from_grid import SegmentRooms
    from .safety import WallRepulsion
    from .search import (
        ConfirmObject,
        FindObject,
        PlanDoorStackToRoom,
        PlanObjectSearch,
        PlanPathToObject,
        StandNextToObject,
    )
    from .world import (
        AreAllRoomsExplored,
        DropNextDoor,
        IsDoorStackEmpty,
        IsEveryRoomOneRoom,
        IsInHallway,
        IsInRoomOfNextDoor,
        LoadWorldModel,
        PushRoomDoors,
        RevisitRoomLast,
        SaveWorldModel,
        StartWorldModel,
    )

    return [
        WallRepulsion,
        MissionGuard,
        SetPhase,
        Say,
        Stop,
        TurnBy,
        DriveTowardFurthestPoint,
        BackOff,
        IsExitVisible,
        IsExitKnown,
        DriveToExit,
        FollowCorridor,
        GiveUpExit,
        # the hospital: localisation and the world model
        Localise,
        TrackRoom,
        IsPoseGood,
        Relocalise,
        StartWorldModel,
        SaveWorldModel,
        LoadWorldModel,
        IsInHallway,
        IsDoorStackEmpty,
        IsInRoomOfNextDoor,
        PushRoomDoors,
        DropNextDoor,
        RevisitRoomLast,
        AreAllRoomsExplored,
        IsEveryRoomOneRoom,
        HasFailedBecause,
        # exploring on the occupancy grid (frontiers), its paths and recoveries
        MapOccupancy,
        IsExplored,
        PlanToFrontier,
        FollowPath,
        PlanPathTo,
        BackOffOnGrid,
        ForgiveFrontiers,
        SegmentRooms,
        # the door stack handing over to the grid (the default tree)
        IsEverySeenWallInARoom,
        HandOverToGrid,
        IsHandedOverToGrid,
        MapOccupancyOnceHandedOver,
        WatchDoorStack,
        WatchStanding,
        GiveUpFrontier,
        # exploration, navigation, parking, search
        AverageFeatures,
        GatherFeatures,
        TurnToView,
        IsAtEntranceFacingIn,
        MeasureHallway,
        ExploreCorridor,
        AddHallwayDoors,
        IsBesideStartSeen,
        MeasureRoom,
        AddRoomToWorldModel,
        RescanDoor,
        PlanRoute,
        FollowRoute,
        PassThroughDoor,
        TurnInPlace,
        ApproachWall,
        ReverseUntilContact,
        PlanObjectSearch,
        PlanDoorStackToRoom,
        FindObject,
        StandNextToObject,
        PlanPathToObject,
        ConfirmObject,
    ]


def default_registry() -> Registry:
    """py_trees' composites and decorators plus every pico-bt behaviour, with the safety
    decorator the loader puts over each subtree."""
    registry = Registry.with_builtins()
    for cls in behaviour_classes():
        registry.register(cls)
    registry.safety_decorator = SAFETY_DECORATOR
    return registry
