"""py-trees leaves and decorators for PICO, and the registry that names them for YAML trees."""

from __future__ import annotations

from pico_bt.registry import Registry

SAFETY_DECORATOR = "WallRepulsion"


def behaviour_classes() -> list[type]:
    """Every behaviour class a tree may name (the YAML ``type:`` is the class name)."""
    from behaviours.escape import DriveToExit, FollowCorridor, IsExitVisible
    from behaviours.mission import MissionGuard, Say, SetPhase, Stop
    from behaviours.motion import DriveTowardFurthestPoint, TurnBy
    from behaviours.safety import WallRepulsion

    return [
        WallRepulsion,
        MissionGuard,
        SetPhase,
        Say,
        Stop,
        TurnBy,
        DriveTowardFurthestPoint,
        IsExitVisible,
        DriveToExit,
        FollowCorridor,
    ]


def default_registry() -> Registry:
    """py_trees' composites and decorators plus every pico-bt behaviour, with the safety
    decorator the loader puts over each subtree."""
    registry = Registry.with_builtins()
    for cls in behaviour_classes():
        registry.register(cls)
    registry.safety_decorator = SAFETY_DECORATOR
    return registry
