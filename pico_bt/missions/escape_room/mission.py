"""The escape room challenge as a mission plug-in (``specs/mission.md``, challenge 1).

It adds ``escaped`` to the summary: the whole robot is past the finish line at the end.
Success is the tree's success with the robot escaped and no collision.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np

from pico_bt.core import keys
from pico_bt.missions.base import Mission, RunResult, Score
from pico_bt.missions.escape_room.scoring import past_finish_line
from pico_bt.worlds.generation import checked_map
from pico_bt.worlds.maps import WorldMap

PHASES = ("find exit", "drive to exit", "follow corridor")  # as the bundled tree names them


class EscapeRoom(Mission):
    """Leave a room of unknown size through its one exit corridor, past the finish line."""

    name: ClassVar[str] = "escape_room"
    description: ClassVar[str] = (
        "EMC 2018 escape room: leave the room through its exit corridor, past the finish line"
    )
    default_tree: ClassVar[str | None] = "escape_room"
    time_limit_s: ClassVar[float] = 300.0
    summary_fields: ClassVar[tuple[str, ...]] = ("escaped",)
    map_styles: ClassVar[tuple[str, ...]] = ("default",)

    def score(self, result: RunResult) -> Score:
        if result.truth is None:  # a robot: nobody knows where it is
            return Score({"escaped": None}, result.tree_succeeded)
        x, y, _ = result.truth.pose
        escaped = past_finish_line(result.world, x, y)
        note = (
            "(but the robot is not past the finish line)"
            if result.tree_succeeded and not escaped
            else None
        )
        return Score(
            {"escaped": escaped},
            result.tree_succeeded and escaped and result.collisions == 0,
            note,
        )

    def progress(self, blackboard: Mapping[str, Any]) -> tuple[float | None, str]:
        """The tree's phases in order: find the exit, drive to it, follow the corridor."""
        phase = blackboard.get(keys.PHASE) or ""
        if phase not in PHASES:
            return None, ""
        i = PHASES.index(phase)
        return i / len(PHASES), f"phase {i + 1}/{len(PHASES)}"

    def check_map(self, world: WorldMap) -> list[str]:
        """An escape room is scored at its finish line."""
        if world.annotations.finish_line is None:
            return ["it has no 'annotations: finish_line:' (the line the robot must pass)"]
        return []

    def generate_map(self, seed: int, style: str) -> dict[str, Any]:
        from pico_bt.missions.escape_room.generator import draw_escape_room

        if style not in self.map_styles:
            raise ValueError(f"unknown style '{style}'; valid: {', '.join(self.map_styles)}")
        doc = draw_escape_room(np.random.default_rng(seed), seed)
        return checked_map(doc, self.check_generated(doc), f"escape_room seed {seed}")

    def check_generated(self, doc: dict[str, Any]) -> list[str]:
        from pico_bt.missions.escape_room.generator import check_escape_room

        return check_escape_room(doc)

    def summarize_map(self, doc: dict[str, Any]) -> str:
        from pico_bt.missions.escape_room.generator import summarize_escape_room

        return summarize_escape_room(doc)

    def lower_bound_m(self, world: WorldMap) -> float | None:
        from pico_bt.missions.escape_room.bound import escape_lower_bound

        return escape_lower_bound(world)[0]


MISSION = EscapeRoom()
