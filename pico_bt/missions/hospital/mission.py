"""The hospital challenge as a mission plug-in (``specs/mission.md``, challenge 2).

* files: ``--world-model FILE`` is checked before anything runs (bad input is exit 2,
  nothing written) and given to the tree as ``/world_model_file``; the tree writes
  ``OUT/world_model.json`` (``/world_model_out``), and the run writes the final model there;
* phase 2 alone starts *after parking*: the objects that appear after parking are already
  in place (``world_for_run``), as when the challenge's second program started;
* the localised trajectory (``/pose``, start = origin) for the picture;
* the summary fields ``rooms_found``, ``rooms_total``, ``parked``, ``object_found``,
  ``object_distance_m`` from ground truth (``pico_bt.missions.hospital.scoring``); success
  is every room found and parked (unless phase 2 runs alone) and the object found.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from pico_bt.core import keys
from pico_bt.mapping.persistence import load_world_model, save_world_model
from pico_bt.mapping.world_model import WorldModel, with_walls
from pico_bt.missions.base import (
    FileInput,
    FileOutput,
    Mission,
    PoseTrack,
    RunFiles,
    RunResult,
    Score,
)
from pico_bt.missions.hospital.scoring import HospitalScore, room_names, score_hospital
from pico_bt.worlds.generation import checked_map
from pico_bt.worlds.maps import WorldMap

WORLD_MODEL_NAME = "world_model.json"
WORLD_MODEL_OPTION = "world_model"
# progress shares: exploring takes about 60 % of a run, returning and parking 20 %
PROGRESS_EXPLORED, PROGRESS_PARKED = 0.6, 0.8


def phase_two_world(world: WorldMap) -> WorldMap:
    """``world`` as phase 2 finds it: the after-parking objects already placed."""
    objects = tuple(
        o.model_copy(update={"appears": "always"}) if o.appears == "after_parking" else o
        for o in world.objects
    )
    return dataclasses.replace(world, objects=objects)


def final_world_model(board: Mapping[str, Any]) -> WorldModel | None:
    model = board.get(keys.WORLD_MODEL)
    return model if isinstance(model, WorldModel) else None


def hospital_fields(
    world: WorldMap, model: WorldModel | None, trajectory: Any, speech: Any
) -> dict[str, Any]:
    """The hospital's summary fields."""
    traj = np.asarray(trajectory if trajectory is not None else np.zeros((0, 4)), dtype=float)
    score: HospitalScore = score_hospital(world, model, traj, list(speech or []))
    return {
        "rooms_found": score.rooms_found,
        "room_names": room_names(world, model),
        "rooms_total": score.rooms_total,
        "parked": score.parked,
        "object_found": score.object_found,
        "object_distance_m": None
        if score.object_distance_m is None
        else round(float(score.object_distance_m), 3),
    }


def succeeded(fields: Mapping[str, Any], *, phase_two_alone: bool) -> bool:
    """The hospital's own success: every room found and parked (phase 1, unless phase 2 runs
    alone from a saved world model) and the object found."""
    phase_one = phase_two_alone or (
        fields["rooms_found"] == fields["rooms_total"] and bool(fields["parked"])
    )
    return phase_one and bool(fields["object_found"])


def shortfall(fields: Mapping[str, Any], *, phase_two_alone: bool) -> str | None:
    """What the run missed of the hospital's success rule, in words (None: nothing)."""
    missed = []
    if not phase_two_alone:
        if fields["rooms_found"] != fields["rooms_total"]:
            missed.append(f"{fields['rooms_found']} of {fields['rooms_total']} rooms found")
        if not fields["parked"]:
            missed.append("not parked against the parking wall")
    if not fields["object_found"]:
        missed.append("the object not found")
    return "; ".join(missed) or None


class Hospital(Mission):
    """Explore the hallway and its rooms, park backwards, then find the object."""

    name: ClassVar[str] = "hospital"
    description: ClassVar[str] = (
        "EMC 2018 hospital: explore every room, park backwards, find the object that appears"
    )
    default_tree: ClassVar[str | None] = "hospital"
    time_limit_s: ClassVar[float] = 600.0
    summary_fields: ClassVar[tuple[str, ...]] = (
        "rooms_found",
        "room_names",
        "rooms_total",
        "parked",
        "object_found",
        "object_distance_m",
    )
    inputs: ClassVar[tuple[FileInput, ...]] = (
        FileInput(
            WORLD_MODEL_OPTION, keys.WORLD_MODEL_FILE, "saved world model JSON (phase 2 alone)"
        ),
    )
    outputs: ClassVar[tuple[FileOutput, ...]] = (
        FileOutput(keys.WORLD_MODEL_OUT, WORLD_MODEL_NAME),
    )
    tracks: ClassVar[tuple[PoseTrack, ...]] = (
        PoseTrack(keys.POSE, "estimated (localised)", (40, 60, 200)),
    )
    # default: the 2018 rules (``generator``); course: the course's later hospitals, vector
    # or raster, with loops, bays, L/T hallways, cabinets and unmapped clutter (``course``)
    map_styles: ClassVar[tuple[str, ...]] = ("default", "course")

    def check_inputs(self, files: RunFiles) -> None:
        super().check_inputs(files)
        path = files.given(WORLD_MODEL_OPTION)
        if path is not None:
            load_world_model(path)  # InputError naming the file

    def world_for_run(self, world: WorldMap, files: RunFiles) -> WorldMap:
        return phase_two_world(world) if files.given(WORLD_MODEL_OPTION) else world

    def score(self, result: RunResult) -> Score:
        if result.truth is None:  # a robot: its rooms, parking and object are not known
            return Score(dict.fromkeys(self.summary_fields), result.tree_succeeded)
        fields = hospital_fields(
            result.world,
            final_world_model(result.blackboard),
            getattr(result.truth, "trajectory", None),
            result.speech,
        )
        alone = result.files.given(WORLD_MODEL_OPTION) is not None
        ok = (
            result.tree_succeeded
            and result.collisions == 0
            and succeeded(fields, phase_two_alone=alone)
        )
        return Score(fields, ok, None if ok else shortfall(fields, phase_two_alone=alone))

    def progress(self, blackboard: Mapping[str, Any]) -> tuple[float | None, str]:
        """Exploration by rooms explored of the rooms known (the robot does not know how many
        there are), then the return and parking, then the search."""
        phase = blackboard.get(keys.PHASE) or ""
        model = final_world_model(blackboard)
        rooms = [r for r in model.rooms if r.kind == "room"] if model is not None else []
        explored = sum(r.explored for r in rooms)
        if phase == "explore hospital":
            share = explored / len(rooms) if rooms else 0.0
            return PROGRESS_EXPLORED * share, f"{explored}/{len(rooms)} known rooms explored"
        if phase == "return to init":
            return PROGRESS_EXPLORED, f"{explored} rooms explored; returning to park"
        if phase == "go to room":
            return PROGRESS_PARKED, "searching for the object"
        return None, ""

    def check_map(self, world: WorldMap) -> list[str]:
        """A hospital is scored by its annotated rooms, its parking wall and its object."""
        ann = world.annotations
        missing = []
        if not ann.rooms:
            missing.append("it has no 'annotations: rooms:' (the rooms to find)")
        if ann.parking_wall is None:
            missing.append("it has no 'annotations: parking_wall:' (the wall to park against)")
        if not any(o.appears == "after_parking" for o in world.objects):
            missing.append("it has no object with 'appears: after_parking' (the object to find)")
        return missing

    def finish(self, files: RunFiles, board: Mapping[str, Any]) -> None:
        """Write the final world model (with the mapped walls) to ``OUT/world_model.json``."""
        model = final_world_model(board)
        if model is not None:
            save_world_model(
                with_walls(model, board.get(keys.MAP_WALLS)), files.out / WORLD_MODEL_NAME
            )

    def generate_map(self, seed: int, style: str) -> dict[str, Any]:
        from pico_bt.missions.hospital.generator import draw_hospital

        if style not in self.map_styles:
            raise ValueError(f"unknown style '{style}'; valid: {', '.join(self.map_styles)}")
        if style == "course":
            return self._course_map(seed)
        doc = draw_hospital(np.random.default_rng(seed), seed)
        return checked_map(doc, self.check_generated(doc), f"hospital seed {seed}")

    def _course_map(self, seed: int) -> dict[str, Any]:
        """A course-style hospital; its rules are checked on the vector drawing and, when it
        is drawn as a heightmap, again on the picture (what the simulator sees)."""
        from pico_bt.missions.hospital.course import draw_course_hospital
        from pico_bt.missions.hospital.course_rules import check_course_hospital

        vector, raster = draw_course_hospital(np.random.default_rng(seed), seed)
        what = f"hospital (course) seed {seed}"
        checked_map(vector, check_course_hospital(vector), what)
        if raster is None:
            return vector
        return checked_map(raster, check_course_hospital(raster), what)

    def check_generated(self, doc: dict[str, Any]) -> list[str]:
        from pico_bt.missions.hospital.course_rules import check_course_hospital
        from pico_bt.missions.hospital.map_rules import check_hospital

        if str(doc.get("name", "")).startswith("hospital-course-"):
            return check_course_hospital(doc)
        return check_hospital(doc)

    def summarize_map(self, doc: dict[str, Any]) -> str:
        from pico_bt.missions.hospital.map_rules import summarize_hospital

        return summarize_hospital(doc)

    def lower_bound_m(self, world: WorldMap) -> float | None:
        from pico_bt.missions.hospital.bound import hospital_tour_lower_bound

        return hospital_tour_lower_bound(world)[0]


MISSION = Hospital()
