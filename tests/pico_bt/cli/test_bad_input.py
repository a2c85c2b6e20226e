"""Every bad input of issue 10 through the command line: exit 2, a message naming the file and
the place, in well under 5 s, and nothing written (no output folder, no input changed)."""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import pytest
from PIL import Image

from pico_bt.cli import EXIT_BAD_INPUT, EXIT_FAILED, main
from pico_bt.core.limits import MAX_TICK_HZ
from pico_bt.session.run import summary_json
from tests.paths import PROJECT
from tests.pico_bt.core.test_limits import billion_laughs

LIMIT_S = 5.0  # "in under 5 s" (issue 10): each case here takes well under one

BOX = """\
name: box
description: A closed 4 x 3 m room with an exit.
mission: escape_room
start: {x: 1.0, y: 1.5, yaw: 0.0}
walls:
  - [[0.0, 0.0], [4.0, 0.0], [4.0, 1.0], [6.0, 1.0]]
  - [[6.0, 2.0], [4.0, 2.0], [4.0, 3.0], [0.0, 3.0], [0.0, 0.0]]
annotations:
  finish_line: [[5.5, 1.0], [5.5, 2.0]]
"""

TREE = """\
description: Escape.
mission: escape_room
root:
  type: Sequence
  children:
    - {type: Say, text: hello}
"""


def snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def bad(argv: list[str], folder: Path, capsys: pytest.CaptureFixture[str], *names: str) -> str:
    """Run ``pico-bt ARGV``: exit 2, fast, every one of ``names`` in the message, and
    ``folder`` (holding the inputs and where outputs would go) exactly as it was."""
    before = snapshot(folder)
    t0 = time.perf_counter()
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse refusing an option
        code = int(exc.code or 0)
    elapsed = time.perf_counter() - t0
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT, err
    assert elapsed < LIMIT_S, f"{elapsed:.1f} s"
    for name in names:
        assert name in err, (name, err)
    assert snapshot(folder) == before, "something was written"
    assert "Traceback" not in err
    return err


@pytest.fixture
def files(tmp_path: Path) -> Path:
    (tmp_path / "box.yaml").write_text(BOX)
    (tmp_path / "tree.yaml").write_text(TREE)
    return tmp_path


def run_argv(
    files: Path, *extra: str, tree: str = "tree.yaml", map_: str = "box.yaml"
) -> list[str]:
    return [
        "run",
        str(files / tree),
        "--map",
        str(files / map_),
        "--out",
        str(files / "out"),
        "--quiet",
        *extra,
    ]


# --- hangs and tracebacks -------------------------------------------------------------------


def test_alias_bombs_in_a_tree_and_a_map(files: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bomb_tree = files / "bomb_tree.yaml"
    bomb_tree.write_text(billion_laughs() + "description: x\nroot: {type: Stop}\n")
    bomb_map = files / "bomb_map.yaml"
    bomb_map.write_text(billion_laughs() + BOX)
    for argv in (
        ["validate", str(bomb_tree)],
        ["render", str(bomb_tree), "-o", str(files / "t.svg")],
        run_argv(files, tree="bomb_tree.yaml"),
    ):
        bad(argv, files, capsys, f"{bomb_tree}:", "YAML nodes")
    for argv in (
        ["validate", str(bomb_map)],
        ["map", "show", str(bomb_map), "-o", str(files / "m.png")],
        run_argv(files, map_="bomb_map.yaml"),
    ):
        bad(argv, files, capsys, f"{bomb_map}:", "YAML nodes")


def test_a_huge_tree_is_refused_by_its_size(
    files: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    big = files / "big.yaml"
    big.write_text(
        "description: x\nroot:\n  type: Sequence\n  children:\n"
        + "".join("    - {type: Stop}\n" for _ in range(300_000))
    )
    bad(["validate", str(big)], files, capsys, str(big), "more than the limit of 1,048,576 bytes")
    keys = files / "keys.yaml"
    keys.write_text(
        "description: x\nroot:\n  type: Stop\n" + "".join(f"  k{i}: 1\n" for i in range(30_000))
    )
    bad(["validate", str(keys)], files, capsys, f"{keys}:", "YAML nodes")


def test_deeply_nested_decorators(files: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from tests.pico_bt.trees.test_loader_limits import nested_decorators

    deep = files / "deep.yaml"
    deep.write_text(nested_decorators(600))
    bad(["validate", str(deep)], files, capsys, f"{deep}:", "levels deep")
    bad(run_argv(files, tree="deep.yaml"), files, capsys, f"{deep}:")


@pytest.mark.parametrize(
    ("old", "new", "words"),
    [
        ("[6.0, 1.0]", "[1e12, 1.0]", "box.yaml:6: walls[0][3][0]"),
        ("[6.0, 1.0]", "[1e300, 1.0]", "box.yaml:6: walls[0][3][0]"),
        ("x: 1.0, y: 1.5", "x: 1e300, y: 1.5", "box.yaml:4: start.x"),
        ("[6.0, 1.0]", "[6.0, 1.0], [6.0, 1.0]", "zero-length wall"),
        ("x: 1.0, y: 1.5", "x: -5.0, y: 1.5", "outside the building"),
        ("name: box\n", "name: box\nname: twice\n", "box.yaml:2: name: duplicate key 'name'"),
    ],
)
def test_bad_vector_maps(
    files: Path, capsys: pytest.CaptureFixture[str], old: str, new: str, words: str
) -> None:
    (files / "box.yaml").write_text(BOX.replace(old, new))
    for argv in (
        ["validate", str(files / "box.yaml")],
        run_argv(files),
        ["map", "show", str(files / "box.yaml"), "-o", str(files / "m.png")],
    ):
        bad(argv, files, capsys, words)


def test_a_map_without_walls(files: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (files / "box.yaml").write_text(BOX.split("walls:")[0] + "walls: []\n")
    for argv in (
        ["validate", str(files / "box.yaml")],
        run_argv(files),
        ["map", "show", str(files / "box.yaml"), "-o", str(files / "m.png")],
    ):
        bad(argv, files, capsys, "box.yaml:5: walls: the map has no wall at all")


def test_hostile_rasters(files: Path, capsys: pytest.CaptureFixture[str]) -> None:
    Image.new("1", (20000, 20000), 1).save(files / "bomb.png", optimize=True)
    (files / "bomb.yaml").write_text(
        "name: b\ndescription: d\nmission: escape_room\nimage: bomb.png\n"
    )
    bad(["validate", str(files / "bomb.yaml")], files, capsys, "bomb.yaml:4: image:")
    bad(run_argv(files, map_="bomb.yaml"), files, capsys, "bomb.yaml:4: image:")
    Image.new("L", (10, 10), 255).save(files / "r.png")
    (files / "res.yaml").write_text(
        "name: r\ndescription: d\nmission: escape_room\nimage: r.png\nresolution: 1e300\n"
    )
    bad(
        ["map", "show", str(files / "res.yaml"), "-o", str(files / "m.png")],
        files,
        capsys,
        "res.yaml:5: resolution:",
    )
    (files / "pw.yaml").write_text(
        "name: p\ndescription: d\nmission: escape_room\nimage: /etc/passwd\n"
    )
    bad(
        ["validate", str(files / "pw.yaml")],
        files,
        capsys,
        "pw.yaml:4: image:",
        "outside the folders",
    )


def test_an_emc_json_point_without_x(files: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (files / "m.json").write_text(
        json.dumps({"points": [{"y": 0}, {"x": 1, "y": 1}], "walls": [[0, 1]]})
    )
    bad(["validate", str(files / "m.json")], files, capsys, "m.json:1: points[0].x: required key")


def test_a_map_server_pgm_through_an_image_sidecar(
    files: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from tests.pico_bt.worlds.test_map_checks import room_pgm

    room_pgm(files / "room.pgm")
    (files / "s.yaml").write_text(
        "name: s\ndescription: d\nmission: escape_room\nimage: room.pgm\n"
    )
    bad(["validate", str(files / "s.yaml")], files, capsys, "s.yaml:4: image:", "ros_map:")


def test_an_include_outside_the_project(files: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (files / "inc.yaml").write_text(
        TREE.replace("{type: Say, text: hello}", "{include: ../../../../etc/hostname}")
    )
    bad(["validate", str(files / "inc.yaml")], files, capsys, "inc.yaml:6:", "outside the folders")


WORLD_MODEL = PROJECT / "tests" / "pico_bt" / "mapping"  # (where the persistence tests live)


def saved_world_model(files: Path) -> dict:
    from pico_bt.mapping.persistence import world_model_document
    from tests.pico_bt.mapping.test_persistence import explored_model

    return world_model_document(explored_model())


@pytest.mark.parametrize("case", ["deep", "digits", "far", "cycle", "version"])
def test_hostile_world_models(files: Path, capsys: pytest.CaptureFixture[str], case: str) -> None:
    doc = saved_world_model(files)
    text = json.dumps(doc)
    if case == "deep":
        text = '{"world_model": ' + "[" * 100_000 + "]" * 100_000 + "}"
    elif case == "digits":
        text = text.replace('"version": 1', '"version": ' + "7" * 5000)
    elif case == "far":
        doc["world_model"]["walls"] = [[-1e308, 0.0, 1e308, 0.0]]
        text = json.dumps(doc)
    elif case == "cycle":
        (room,) = (r for r in doc["world_model"]["rooms"] if r["kind"] == "room")
        room["parent"] = room["id"]
        text = json.dumps(doc)
    else:
        doc["version"] = True
        text = json.dumps(doc)
    wm = files / "wm.json"
    wm.write_text(text)
    argv = [
        "run",
        "hospital_search",
        "--world-model",
        str(wm),
        "--out",
        str(files / "out"),
        "--quiet",
    ]
    bad(argv, files, capsys, str(wm))


def test_the_search_tree_without_its_world_model(
    files: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = [
        "run",
        str(PROJECT / "trees" / "hospital_search.yaml"),
        "--out",
        str(files / "out"),
        "--quiet",
    ]
    bad(argv, files, capsys, "hospital_search.yaml:9: inputs: this tree needs --world-model FILE")


@pytest.mark.parametrize(
    "option",
    [
        ["--tick-hz", "-1"], ["--tick-hz", "nan"], ["--tick-hz", "inf"], ["--tick-hz", "1e9"],
        ["--tick-hz", "1e-9"], ["--tick-hz", "0"], ["--seed", "-1"], ["--seed", "1.5"],
        ["--time-limit", "0"], ["--time-limit", "nan"], ["--time-limit", "inf"],
        ["--time-limit", "-5"], ["--time-limit", "1e9"],
    ],
)  # fmt: skip
def test_run_options_are_range_checked(
    files: Path, capsys: pytest.CaptureFixture[str], option: list[str]
) -> None:
    bad(run_argv(files, *option), files, capsys, f"argument {option[0]}")


def test_out_naming_a_file(files: Path, capsys: pytest.CaptureFixture[str]) -> None:
    argv = run_argv(files)
    argv[argv.index("--out") + 1] = str(files / "box.yaml")
    bad(argv, files, capsys, "argument --out", "is a file, not a folder")


def test_a_run_log_whose_header_is_a_list(files: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from tests.pico_bt.review.test_runlog import frame_log

    path = frame_log(files / "list.pblog", b"\x01[1, 2]")
    for argv in (
        ["replay", str(path), "--tick", "0"],
        ["replay", str(path), "--check"],
        ["render", str(files / "tree.yaml"), "--log", str(path), "-o", str(files / "t.svg")],
    ):
        bad(argv, files, capsys, str(path), "header is not a JSON object")


def test_render_without_graphviz(
    files: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    real = shutil.which
    monkeypatch.setattr(
        shutil, "which", lambda name, *a, **k: None if name == "dot" else real(name, *a, **k)
    )
    bad(
        ["render", str(files / "tree.yaml"), "-o", str(files / "t.svg")],
        files,
        capsys,
        "Graphviz's 'dot' program is not installed",
    )


# --- accepted though wrong ------------------------------------------------------------------


def test_maps_their_mission_cannot_score(files: Path, capsys: pytest.CaptureFixture[str]) -> None:
    unscored = BOX.split("annotations:")[0]
    (files / "box.yaml").write_text(unscored)
    why = "mission 'escape_room' cannot score this map: it has no 'annotations: finish_line:'"
    bad(["validate", str(files / "box.yaml")], files, capsys, why)
    bad(run_argv(files), files, capsys, why, "--unscored")
    hospital = (PROJECT / "maps" / "hospital.yaml").read_text().split("annotations:")[0]
    (files / "h.yaml").write_text(hospital)
    err = bad(["validate", str(files / "h.yaml")], files, capsys, "'annotations: rooms:'")
    assert "parking_wall" in err
    assert main(["validate", "--unscored", str(files / "box.yaml"), str(files / "h.yaml")]) == 0


def test_an_unscored_run_says_so(files: Path) -> None:
    (files / "box.yaml").write_text(BOX.split("annotations:")[0])
    code = main(run_argv(files, "--unscored", "--no-log"))
    summary = json.loads((files / "out" / "summary.json").read_text())
    assert summary["scored"] is False and "unscored" in summary["result"]
    assert code == (0 if summary["success"] else EXIT_FAILED)


# --- what a run writes ----------------------------------------------------------------------


def test_force_no_log_leaves_no_old_run_log(files: Path) -> None:
    esc = str(PROJECT / "trees" / "escape_room.yaml")
    out = files / "out"
    main(
        [
            "run",
            esc,
            "--map",
            str(files / "box.yaml"),
            "--out",
            str(out),
            "--quiet",
            "--time-limit",
            "5",
        ]
    )
    assert (out / "run.pblog").is_file()
    main(
        [
            "run",
            esc,
            "--map",
            str(files / "box.yaml"),
            "--out",
            str(out),
            "--quiet",
            "--force",
            "--no-log",
            "--time-limit",
            "5",
        ]
    )
    assert not (out / "run.pblog").exists() and (out / "summary.json").is_file()


def test_a_tree_success_that_fails_the_mission_never_says_success(
    files: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(run_argv(files, "--no-log"))  # the tree says hello and succeeds at once
    printed = capsys.readouterr().out
    summary = json.loads((files / "out" / "summary.json").read_text())
    assert code == EXIT_FAILED and summary["success"] is False
    assert summary["end"] == "mission_failed" and "succeeded" not in summary["result"]
    assert summary["failure"] == "mission_failed"
    assert "the mission failed" in summary["result"] and "past the finish line" in summary["result"]
    assert printed.startswith("FAILED:") and "succeeded" not in printed
    assert (files / "out" / "trajectory.png").is_file()


def test_summary_json_is_valid_json_with_nulls() -> None:
    text = summary_json({"min_clearance_m": float("inf"), "x": [float("nan"), 1.0]})
    assert json.loads(text) == {"min_clearance_m": None, "x": [None, 1.0]}
    assert "Infinity" not in text and "NaN" not in text


def test_the_tick_rate_limit_is_the_trees_too(
    files: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (files / "fast.yaml").write_text(
        TREE.replace("mission:", f"tick_hz: {MAX_TICK_HZ * 10}\nmission:")
    )
    bad(["validate", str(files / "fast.yaml")], files, capsys, "fast.yaml:2: tick_hz:")
