"""The run's progress display: a bar that fits the terminal and shows the mission's progress
(ending at 100 % on success), plain sparse lines without a terminal."""

from __future__ import annotations

import io
import re
from dataclasses import dataclass
from typing import Any

import pytest

from pico_bt.core import keys
from pico_bt.mapping.world_model import Pose2D, new_world_model
from pico_bt.missions.escape_room.mission import EscapeRoom
from pico_bt.missions.hospital.mission import Hospital
from pico_bt.session.progress import PROGRESS_EVERY_SIM_S, Progress

ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@dataclass
class Tip:
    name: str = "Drive to the end counting doors"
    feedback_message: str = "driving the corridor: 3 door(s) counted, 2.5 m to the end " * 3


@dataclass
class Tree:
    def tip(self) -> Tip:
        return Tip()


@dataclass
class Info:
    time: float
    tick: int
    tree: Tree


def ticks(progress: Progress, n: int, dt: float = 1.0) -> None:
    for k in range(n):
        progress(Info(time=k * dt, tick=k, tree=Tree()))  # type: ignore[arg-type]


def test_without_a_terminal_one_plain_line_per_ten_sim_seconds() -> None:
    out = io.StringIO()
    p = Progress(True, 600.0, lambda board: (0.25, "1/4 known rooms explored"), stream=out)
    ticks(p, 31)
    p.close(success=True)
    lines = out.getvalue().splitlines()
    assert len(lines) == 31 // int(PROGRESS_EVERY_SIM_S) + 1 + 1  # t = 0, 10, 20, 30 and the end
    assert lines[0].startswith("[ 25%] t=   0.0 s") and "1/4 known rooms explored" in lines[0]
    assert lines[-1] == "[100%] the tree succeeded"
    assert "\x1b" not in out.getvalue()


@pytest.mark.parametrize("columns", [60, 80, 200])
def test_on_a_terminal_the_bar_fits_its_width(
    monkeypatch: pytest.MonkeyPatch, columns: int
) -> None:
    monkeypatch.setenv("COLUMNS", str(columns))
    out = Terminal()
    p = Progress(True, 600.0, lambda board: (0.5, "phase 2/3"), stream=out)
    p.last_wall = -1e9
    ticks(p, 1)
    p.close(success=True)
    text = ANSI.sub("", out.getvalue()).replace("\r", "\n")
    drawn = [line for line in text.splitlines() if line.strip()]
    assert drawn and all(len(line) <= columns for line in drawn), (columns, drawn)
    assert "50%" in text and "100%" in text.splitlines()[-1] + drawn[-1]
    assert "…" in text  # the long feedback was cut to fit


def test_the_bar_never_moves_back_when_the_mission_estimate_falls() -> None:
    out = io.StringIO()
    shares = iter([(0.3, "1/2 known rooms explored"), (0.2, "1/3 known rooms explored")])
    p = Progress(True, 600.0, lambda board: next(shares), stream=out)
    ticks(p, 11)  # t = 0 and t = 10
    first, second = out.getvalue().splitlines()
    assert first.startswith("[ 30%]") and second.startswith("[ 30%]")
    assert "1/3 known rooms explored" in second  # the words still say the current count


def test_a_mission_that_cannot_tell_shows_no_percentage() -> None:
    out = io.StringIO()
    p = Progress(True, 600.0, stream=out)
    ticks(p, 1)
    assert out.getvalue().startswith("[--] ")


def test_disabled_shows_nothing() -> None:
    out = Terminal()
    p = Progress(False, 600.0, stream=out)
    ticks(p, 50)
    p.close(success=True)
    assert out.getvalue() == ""


def test_the_missions_say_how_far_they_are() -> None:
    esc = EscapeRoom()
    assert esc.progress({}) == (None, "")
    assert esc.progress({keys.PHASE: "find exit"}) == (0.0, "phase 1/3")
    assert esc.progress({keys.PHASE: "follow corridor"})[0] == pytest.approx(2 / 3)
    hosp = Hospital()
    model = new_world_model(Pose2D())
    fraction, words = hosp.progress({keys.PHASE: "explore hospital", keys.WORLD_MODEL: model})
    assert fraction == 0.0 and words == "0/0 known rooms explored"
    assert hosp.progress({keys.PHASE: "go to room"})[0] == pytest.approx(0.8)
    board: dict[str, Any] = {keys.PHASE: "return to init"}
    assert 0.0 < (hosp.progress(board)[0] or 0.0) < 0.8
