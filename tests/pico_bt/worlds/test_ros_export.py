"""``pico-bt map export MAP --ros DIR``: any map as a ROS map_server map, read back as pico-bt
reads map_server maps (and as map_server would: thresholds, origin at the lower-left)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from pico_bt.cli import EXIT_BAD_INPUT, EXIT_OK, main
from pico_bt.worlds.maps import load_map, point_segment_distance
from pico_bt.worlds.ros_maps import EXPORT_RESOLUTION, write_ros_map
from tests.paths import PROJECT

MAPS = sorted((PROJECT / "maps").glob("*.yaml"))


def samples(walls: np.ndarray, step: float = 0.05) -> np.ndarray:
    out = []
    for x1, y1, x2, y2 in walls:
        n = max(2, int(np.hypot(x2 - x1, y2 - y1) / step))
        t = np.linspace(0.0, 1.0, n)[:, None]
        out.append(np.hstack([x1 + t * (x2 - x1), y1 + t * (y2 - y1)]))
    return np.vstack(out)


@pytest.mark.parametrize("path", MAPS, ids=lambda p: p.name)
def test_every_bundled_map_round_trips_through_map_server_format(
    path: Path, tmp_path: Path
) -> None:
    world = load_map(path)
    written = write_ros_map(world, tmp_path)
    assert [p.suffix for p in written] == [".yaml", ".pgm", ".yaml"]
    doc = yaml.safe_load(written[0].read_text())
    assert doc["resolution"] == EXPORT_RESOLUTION and doc["mode"] == "trinary"
    back = load_map(written[2])
    assert back.mission == world.mission and back.start == world.start
    assert back.annotations == world.annotations
    assert [o.name for o in back.objects] == [
        o.name for o in world.objects if o.appears != "always"
    ]
    # every point of every wall lies within a pixel of a traced wall boundary
    near = [point_segment_distance(p, back.walls).min() for p in samples(world.walls)]
    assert max(near) <= EXPORT_RESOLUTION * 1.5


def test_the_cli_writes_the_files_and_refuses_bad_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "ros"
    assert (
        main(["map", "export", str(PROJECT / "maps" / "escape_room.yaml"), "--ros", str(out)])
        == EXIT_OK
    )
    assert sorted(p.name for p in out.iterdir()) == [
        "escape-room-default.pgm",
        "escape-room-default.pico.yaml",
        "escape-room-default.yaml",
    ]
    capsys.readouterr()
    (tmp_path / "file").write_text("x")
    code = main(
        [
            "map",
            "export",
            str(PROJECT / "maps" / "escape_room.yaml"),
            "--ros",
            str(tmp_path / "file"),
        ]
    )
    assert code == EXIT_BAD_INPUT and "is a file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as info:
        main(
            [
                "map",
                "export",
                str(PROJECT / "maps" / "escape_room.yaml"),
                "--ros",
                str(out),
                "--resolution",
                "0",
            ]
        )
    assert info.value.code == EXIT_BAD_INPUT
