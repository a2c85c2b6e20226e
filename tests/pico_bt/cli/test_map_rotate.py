"""``pico-bt map generate --rotate DEG|random``: rotated maps, checked, and bad angles."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from PIL import Image

from pico_bt.cli import EXIT_BAD_INPUT, EXIT_OK, main
from pico_bt.worlds.maps import load_map
from pico_bt.worlds.rotation import angle_for_seed


def _run(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as exc:  # argparse refusing an option
        return int(exc.code or 0)


def test_a_rotated_course_room_is_written_checked_and_says_its_angle(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plain, turned = tmp_path / "plain.yaml", tmp_path / "turned.yaml"
    gen = ["map", "generate", "--mission", "escape_room", "--style", "course", "--seed", "5"]
    assert _run([*gen, "-o", str(plain)]) == EXIT_OK
    assert _run([*gen, "--rotate", "random", "-o", str(turned)]) == EXIT_OK
    out = capsys.readouterr().out
    deg = angle_for_seed(5)
    assert f"rotated {deg:.1f} deg" in out
    doc = yaml.safe_load(turned.read_text())
    assert f"rotated {deg:.1f} deg" in doc["description"] and doc["name"].endswith(
        "-rot" + f"{deg:g}".replace(".", "p")
    )
    a = np.asarray(Image.open(tmp_path / "plain.png"))
    b = np.asarray(Image.open(tmp_path / "turned.png"))
    assert a.shape != b.shape  # the picture was turned, not copied
    world = load_map(turned)
    assert world.mission == "escape_room" and world.annotations.finish_line is not None


def test_a_rotated_hospital_names_its_angle_in_the_summary(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "h.yaml"
    argv = ["map", "generate", "--mission", "hospital", "--seed", "2", "--rotate", "-30"]
    assert _run([*argv, "-o", str(out)]) == EXIT_OK
    assert "rotated -30.0 deg" in capsys.readouterr().out
    assert load_map(out).start.yaw == pytest.approx(yaml.safe_load(out.read_text())["start"]["yaw"])


@pytest.mark.parametrize("value", ["abc", "nan", "inf", "30deg"])
def test_a_bad_angle_exits_2_and_writes_nothing(
    value: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "x.yaml"
    argv = ["map", "generate", "--mission", "escape_room", "--rotate", value, "-o", str(out)]
    assert _run(argv) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "--rotate" in err and value in err
    assert list(tmp_path.iterdir()) == []


def test_a_rotated_map_the_rules_refuse_exits_2_and_writes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """The rotated map goes through the mission's rules again; a refusal is reported."""
    import pico_bt.missions.generated as generated

    real = generated.check_generated

    def refuse_rotated(doc: dict[str, Any], missions: Any = None) -> list[str]:
        if "-rot" in str(doc.get("name")):
            return ["the exit is 0.47 m wide, below 0.5 m"]
        return real(doc, missions)

    monkeypatch.setattr(generated, "check_generated", refuse_rotated)
    out = tmp_path / "x.yaml"
    argv = ["map", "generate", "--mission", "escape_room", "--rotate", "12", "-o", str(out)]
    assert _run(argv) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "rotated 12 deg" in err and "0.47 m wide" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
