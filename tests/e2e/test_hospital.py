"""End to end: the hospital mission through ``pico-bt run``'s machinery (``run_mission``).

Each run must explore every room, park against the parking wall, find the object, touch
nothing, and finish within the 10 minutes of the challenge, judged from the simulator's
ground truth (``pico_bt.missions.hospital.scoring.score_hospital``). The default map runs under both profiles
and phase 2 runs alone from the world model phase 1 saved; the other bundled layouts and 30
generated hospitals (fixed seeds) are the long sweep (``-m slow``; CI runs it).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from pico_bt.behaviours import default_registry
from pico_bt.missions.generated import generate_map
from pico_bt.session.run import RunOptions, run_mission
from pico_bt.sim.simio import SimIO
from pico_bt.worlds.generation import write_map

PROJECT = Path(__file__).resolve().parents[2]
TREE = PROJECT / "trees" / "hospital.yaml"
SEARCH_TREE = PROJECT / "trees" / "hospital_search.yaml"
TIME_LIMIT_S = 600.0
GENERATED_SEEDS = list(range(30))


def make_io(world: Any, profile: str, seed: int) -> SimIO:
    return SimIO(world, profile=profile, seed=seed)


def run(
    out: Path,
    *,
    tree: Path = TREE,
    map_path: Path | None = None,
    profile: str = "realistic",
    seed: int = 0,
    world_model: Path | None = None,
) -> dict[str, Any]:
    options = RunOptions(
        tree=tree,
        map=map_path,
        seed=seed,
        profile=profile,
        out=out,
        inputs={"world_model": world_model},
        log=False,
        progress=False,
    )
    summary = run_mission(options, default_registry(), make_io)
    assert json.loads((out / "summary.json").read_text()) == summary
    return summary


def assert_whole_mission(s: dict[str, Any]) -> None:
    where = f"{s['map']} ({s['profile']}): {s['result']}"
    assert s["success"], where
    assert s["rooms_found"] == s["rooms_total"], where
    assert s["parked"] and s["object_found"], where
    assert s["collisions"] == 0, where
    assert s["sim_time_s"] < TIME_LIMIT_S, where
    assert 0.15 <= s["object_distance_m"] <= 0.3, where


@pytest.mark.parametrize("profile", ["realistic", "emc2018"])
def test_the_default_hospital_end_to_end(tmp_path: Path, profile: str) -> None:
    s = run(tmp_path, profile=profile)
    assert_whole_mission(s)
    assert s["mission"] == "hospital" and s["rooms_total"] == 5
    assert s["min_clearance_m"] > 0.15  # the default map's doors are 0.8 m and wider
    assert (tmp_path / "world_model.json").is_file() and (tmp_path / "trajectory.png").is_file()


def test_phase_two_alone_from_the_saved_world_model(tmp_path: Path) -> None:
    phase1 = run(tmp_path / "phase1")
    assert phase1["success"]
    s = run(
        tmp_path / "phase2", tree=SEARCH_TREE, world_model=tmp_path / "phase1" / "world_model.json"
    )
    assert s["success"], s["result"]
    assert s["object_found"] and not s["parked"] and s["collisions"] == 0
    assert s["sim_time_s"] < 60.0  # straight to the deepest room


@pytest.mark.slow
@pytest.mark.parametrize("layout", ["hospital_small", "hospital_chain", "hospital_large"])
def test_the_bundled_hospital_layouts(tmp_path: Path, layout: str) -> None:
    assert_whole_mission(run(tmp_path, map_path=PROJECT / "maps" / f"{layout}.yaml"))


@pytest.mark.slow
@pytest.mark.parametrize("seed", GENERATED_SEEDS)
def test_generated_hospitals_under_the_realistic_profile(tmp_path: Path, seed: int) -> None:
    map_path = write_map(generate_map("hospital", seed), tmp_path / f"hospital-{seed}.yaml")
    assert_whole_mission(run(tmp_path / "run", map_path=map_path, seed=seed))


@pytest.mark.parametrize("seed", [72, 8002])
def test_a_door_beside_the_start_is_explored(tmp_path: Path, seed: int) -> None:
    """Generated hospitals whose room A door spans from just behind to just beside the start
    (seed 72: 0.75..1.85 m, the start at 0.90; seed 8002: 0.80..1.85, the start at 0.97),
    the object's room B behind A: the corridor drive set off with the near jamb in the
    laser's unseen rear, and the drive back passed it still turning from the last room's
    door, so A and B were never entered (4 of 6 and 1 of 3 rooms found). Now the drive back
    turns around beside the start and looks along the hallway (go_to_start.yaml)."""
    doc = generate_map("hospital", seed)
    a_door = doc["annotations"]["rooms"][0]["doors"][0]
    assert a_door[0][0] < doc["start"]["x"] < a_door[1][0]  # the door the start is beside
    map_path = write_map(doc, tmp_path / f"hospital-{seed}.yaml")
    assert_whole_mission(run(tmp_path / "run", map_path=map_path, seed=seed))


def test_the_last_door_is_counted_with_the_pose_drifted_down_a_long_hallway(tmp_path: Path) -> None:
    """Generated hospital 8011: an 18.35 m hallway, room F's door 0.85..2.05 m before its end
    wall. 15 m down, the localised pose had drifted 0.15 m and a degree from the hallway
    measured at the start, so the side walls and the door were seen beyond their lines'
    tolerances: the door was never counted, the drive stopped at its farthest stop with 5 m
    of wall unseen, and the tree claimed 5 of 6 rooms a success. Now the drives read the walls
    where each scan sees them (``walls_as_seen``)."""
    seed = 8011
    doc = generate_map("hospital", seed)
    f_door = doc["annotations"]["rooms"][5]["doors"][0]
    end = max(max(w[0][0], w[1][0]) for w in doc["walls"])
    assert 0.5 < end - f_door[1][0] < 1.0  # the far jamb 0.85 m before the end wall
    map_path = write_map(doc, tmp_path / f"hospital-{seed}.yaml")
    assert_whole_mission(run(tmp_path / "run", map_path=map_path, seed=seed))


def test_the_viewer_draws_the_localised_estimate_on_the_truth(tmp_path: Path) -> None:
    """Issue 10: the viewer drew ``/pose`` in the start frame (0.6 m behind the truth on this
    map). The mission's pose track, recorded in the run log's header, is now composed with
    the start pose; the run log of a seed is the same bytes every time."""
    import numpy as np
    import py_trees

    from pico_bt.review.html_viewer import viewer_data
    from pico_bt.review.runlog import LOG_NAME, read_run_log

    logs = []
    for k in range(2):
        py_trees.blackboard.Blackboard.clear()  # as a new process starts (the CLI runs one)
        options = RunOptions(tree=TREE, seed=0, out=tmp_path / "run", progress=False)
        summary = run_mission(options, default_registry(), make_io)
        logs.append((tmp_path / "run" / LOG_NAME).read_bytes())
        assert summary["success"], summary["result"]
        if k == 0:
            names = summary["room_names"]
    assert logs[0] == logs[1]  # no memory addresses, nothing of the wall clock
    # the robot names rooms in the order it finds them; the summary gives the map's names
    assert sorted(names.values()) == ["A", "B", "C", "D", "E"]
    assert list(names) == ["A", "B", "C", "D", "E"] and names != {n: n for n in names}

    doc, blob = viewer_data(read_run_log(tmp_path / "run" / LOG_NAME))
    dtypes = {"f32": "<f4", "f64": "<f8"}

    def array(name: str) -> np.ndarray:
        kind, offset, count = doc["bin"][name]
        return np.frombuffer(blob, dtype=dtypes[kind], count=count, offset=offset).reshape(-1, 3)

    est, true = array("est"), array("pose")
    gap = np.hypot(*(est[:, :2] - true[:, :2]).T)
    assert doc["meta"]["estimate"].endswith("/pose")
    assert float(np.nanmedian(gap)) < 0.05 and float(np.nanmax(gap)) < 0.1
    assert [r["name"] for r in doc["rooms"]] == ["A", "B", "C", "D", "E"]
