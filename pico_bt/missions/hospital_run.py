"""What a hospital ``pico-bt run`` adds to a run (``specs/cli.md``), used by ``mission_run``.

* the world-model files: ``--world-model FILE`` is checked before anything runs (bad input
  is exit 2, nothing written) and given to the tree as ``/world_model_file``; the tree writes
  ``OUT/world_model.json`` (``/world_model_out``), and the run writes the final model there;
* phase 2 alone starts *after parking*: the objects that appear after parking are already
  in place (``phase_two_world``), as when the challenge's second program started;
* the localised trajectory (``/pose``, start = origin) for the picture;
* the summary fields ``rooms_found``, ``rooms_total``, ``parked``, ``object_found``,
  ``object_distance_m`` from ground truth (``pico_bt.missions.scoring.score_hospital``).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
import py_trees
from py_trees.common import Access

from pico_bt.core import keys
from pico_bt.mapping.persistence import load_world_model, save_world_model
from pico_bt.mapping.world_model import WorldModel, with_walls
from pico_bt.missions.scoring import HospitalScore, score_hospital
from pico_bt.worlds.maps import WorldMap

WORLD_MODEL_NAME = "world_model.json"


def check_world_model_file(path: Path | None) -> None:
    """Refuse a bad ``--world-model`` file before the run (``InputError``)."""
    if path is not None:
        load_world_model(path)


def phase_two_world(world: WorldMap) -> WorldMap:
    """``world`` as phase 2 finds it: the after-parking objects already placed."""
    objects = tuple(
        o.model_copy(update={"appears": "always"}) if o.appears == "after_parking" else o
        for o in world.objects
    )
    return dataclasses.replace(world, objects=objects)


def seed_blackboard(out: Path, world_model_file: Path | None) -> None:
    """Tell the tree where to read (``--world-model``) and write the world model."""
    client = py_trees.blackboard.Client(name="Hospital run")
    for key in (keys.WORLD_MODEL_FILE, keys.WORLD_MODEL_OUT):
        client.register_key(key, access=Access.WRITE)
    client.set(keys.WORLD_MODEL_FILE, str(world_model_file) if world_model_file else None)
    client.set(keys.WORLD_MODEL_OUT, str(out / WORLD_MODEL_NAME))


def _storage(key: str) -> Any:
    return py_trees.blackboard.Blackboard.storage.get(key)


def localised_pose(world: WorldMap) -> tuple[float, float, float] | None:
    """The tree's localised pose (``/pose``) in the map's frame, or None."""
    pose = _storage(keys.POSE)
    if pose is None:
        return None
    s = world.start
    c, sn = math.cos(s.yaw), math.sin(s.yaw)
    return (s.x + c * pose.x - sn * pose.y, s.y + sn * pose.x + c * pose.y, s.yaw + pose.yaw)


def final_world_model() -> WorldModel | None:
    model = _storage(keys.WORLD_MODEL)
    return model if isinstance(model, WorldModel) else None


def write_world_model(out: Path) -> Path | None:
    """Write the final world model (with the mapped walls) to ``OUT/world_model.json``."""
    model = final_world_model()
    if model is None:
        return None
    return save_world_model(with_walls(model, _storage(keys.MAP_WALLS)), out / WORLD_MODEL_NAME)


def hospital_fields(world: WorldMap, truth: Any, speech: Any) -> dict[str, Any]:
    """The hospital's summary fields."""
    traj = np.asarray(getattr(truth, "trajectory", np.zeros((0, 4))), dtype=float)
    lines = list(getattr(speech, "lines", []) or [])
    score: HospitalScore = score_hospital(world, final_world_model(), traj, lines)
    return {
        "rooms_found": score.rooms_found,
        "rooms_total": score.rooms_total,
        "parked": score.parked,
        "object_found": score.object_found,
        "object_distance_m": None
        if score.object_distance_m is None
        else round(float(score.object_distance_m), 3),
    }


def succeeded(fields: dict[str, Any], *, phase_two_alone: bool) -> bool:
    """The hospital's own success: every room found and parked (phase 1, unless phase 2 runs
    alone from a saved world model) and the object found."""
    phase_one = phase_two_alone or (
        fields["rooms_found"] == fields["rooms_total"] and bool(fields["parked"])
    )
    return phase_one and bool(fields["object_found"])
