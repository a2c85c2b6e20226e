"""Property-based fuzzing of every reader of user files (Hypothesis): tree files, map files,
world models and run logs, random and mutated from real ones. Whatever the bytes, a reader
returns what it read or raises ``InputError`` naming the file; never another exception, never
a hang (each example runs under an alarm), and a map that loads can be drawn.

CI runs this with a fixed budget: derandomized (the same examples every run, no example
database), ``max_examples`` per property chosen so the module takes well under a minute.
"""

from __future__ import annotations

import contextlib
import json
import shutil
import signal
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pico_bt.behaviours import default_registry
from pico_bt.cli import EXIT_BAD_INPUT, EXIT_OK, main
from pico_bt.core.problems import InputError
from pico_bt.mapping.persistence import load_world_model, world_model_document
from pico_bt.review.runlog import LOG_NAME, read_run_log
from pico_bt.trees.loader import load_tree
from pico_bt.worlds.maps import load_map
from tests.paths import PROJECT

HANG_S = 5.0  # s: one example taking this long is a hang (they take milliseconds)
BUDGET = settings(
    derandomize=True,
    database=None,
    deadline=None,
    max_examples=120,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
SMALL_BUDGET = settings(BUDGET, max_examples=40)

# bits of YAML and JSON syntax that mutations splice in: anchors, aliases, flow brackets,
# tags, huge and odd numbers, keys
TOKENS = [
    "&a ", "*a", "[", "]", "{", "}", ": ", "- ", "\n  ", "\n", "!!binary ", "!!python/object ",
    "1e309", "-1e300", "nan", ".inf", "~", "'", '"', "<<: *a\n", "9" * 60, "\t", "\x00",
    "type: Inverter\n", "include: ../../../etc/passwd\n", "children: []", "child: {}", "%YAML 1.1\n",
    "---\n", "...\n", "? ", "|\n", ">-\n", "@", "`", ",", "#",
]  # fmt: skip


@contextlib.contextmanager
def no_hang() -> Iterator[None]:
    def alarm(signum: int, frame: Any) -> None:
        raise TimeoutError(f"an example took more than {HANG_S} s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, HANG_S)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


@st.composite
def mutated(draw: st.DrawFn, text: str) -> str:
    """``text`` with a few random edits: a character changed, a slice deleted or repeated,
    a token inserted."""
    out = text
    for _ in range(draw(st.integers(1, 4))):
        if not out:
            out = draw(st.sampled_from(TOKENS))
            continue
        i = draw(st.integers(0, len(out) - 1))
        j = min(len(out), i + draw(st.integers(0, 40)))
        op = draw(st.sampled_from(["char", "delete", "repeat", "token"]))
        if op == "char":
            out = out[:i] + draw(st.characters(codec="utf-8")) + out[i + 1 :]
        elif op == "delete":
            out = out[:i] + out[j:]
        elif op == "repeat":
            out = out[:j] + out[i:j] * draw(st.integers(1, 30)) + out[j:]
        else:
            out = out[:i] + draw(st.sampled_from(TOKENS)) + out[i:]
    return out


json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(10**20), 10**20)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=20),
    lambda inner: (
        st.lists(inner, max_size=5) | st.dictionaries(st.text(max_size=10), inner, max_size=5)
    ),
    max_leaves=30,
)

TREE_KEYS = ["type", "name", "children", "child", "include", "memory", "policy", "description",
             "root", "mission", "map", "time_limit_s", "tick_hz", "inputs", "safety", "text"]  # fmt: skip
NODE_TYPES = ["Sequence", "Selector", "Parallel", "Inverter", "Stop", "Say", "MissionGuard", "Nope"]
tree_docs = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-5, 5)
    | st.sampled_from(NODE_TYPES)
    | st.text(max_size=8),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.sampled_from(TREE_KEYS), inner, max_size=5)
    ),
    max_leaves=25,
)


@pytest.fixture(scope="module")
def registry() -> Any:
    return default_registry()


@pytest.fixture(scope="module")
def project(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A copy of the bundled trees and maps, so mutated files sit where the real ones do."""
    root = tmp_path_factory.mktemp("project")
    shutil.copytree(PROJECT / "trees", root / "trees")
    shutil.copytree(PROJECT / "maps", root / "maps")
    return root


def only_input_errors(read: Any, path: Path) -> Any:
    """``read(path)``: its result, or None when it raised an ``InputError`` naming ``path``."""
    with no_hang():
        try:
            return read(path)
        except InputError as exc:
            assert exc.problems, "an InputError without a problem"
            assert any(
                str(path) in p.file or p.file.endswith(path.name) for p in exc.problems
            ) or all(p.file for p in exc.problems), [str(p) for p in exc.problems]
            return None


# --- trees ----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["escape_room.yaml", "hospital.yaml", "hospital/go_to_start.yaml"])
@BUDGET
@given(data=st.data())
def test_mutated_bundled_trees(
    name: str, data: st.DataObject, project: Path, registry: Any
) -> None:
    text = (PROJECT / "trees" / name).read_text(encoding="utf-8")
    path = project / "trees" / f"fuzz-{name.replace('/', '-')}"
    path.write_text(data.draw(mutated(text)), encoding="utf-8", errors="surrogatepass")
    only_input_errors(lambda p: load_tree(p, registry), path)


@BUDGET
@given(doc=tree_docs)
def test_random_tree_documents(doc: Any, project: Path, registry: Any) -> None:
    path = project / "trees" / "fuzz-random.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    only_input_errors(lambda p: load_tree(p, registry), path)


# --- maps -----------------------------------------------------------------------------------


def load_and_draw(path: Path, out: Path) -> Any:
    from pico_bt.worlds.pictures import draw_map

    world = load_map(path)
    draw_map(world, out)  # a map that loads can be drawn (the crash of issue 10)
    return world


@pytest.mark.parametrize("name", ["escape_room.yaml", "hospital.yaml"])
@BUDGET
@given(data=st.data())
def test_mutated_bundled_maps(name: str, data: st.DataObject, project: Path) -> None:
    text = (PROJECT / "maps" / name).read_text(encoding="utf-8")
    path = project / "maps" / f"fuzz-{name}"
    path.write_text(data.draw(mutated(text)), encoding="utf-8", errors="surrogatepass")
    only_input_errors(lambda p: load_and_draw(p, project / "fuzz.png"), path)


coordinates = st.floats(allow_nan=True, allow_infinity=True) | st.integers(-(10**30), 10**30)


@BUDGET
@given(
    walls=st.lists(
        st.lists(st.tuples(coordinates, coordinates), min_size=0, max_size=4), max_size=4
    ),
    start=st.tuples(coordinates, coordinates, coordinates),
)
def test_random_vector_maps(walls: Any, start: Any, project: Path) -> None:
    doc = {
        "name": "f",
        "description": "fuzz",
        "mission": "escape_room",
        "start": {"x": start[0], "y": start[1], "yaw": start[2]},
        "walls": [[list(p) for p in w] for w in walls],
    }
    path = project / "maps" / "fuzz-vector.yaml"
    path.write_text(yaml.safe_dump(doc))
    only_input_errors(lambda p: load_and_draw(p, project / "fuzz.png"), path)


@SMALL_BUDGET
@given(doc=json_values)
def test_random_emc_json_maps(doc: Any, project: Path) -> None:
    path = project / "maps" / "fuzz.json"
    body = {"points": doc} if not isinstance(doc, dict) else {"points": [], **doc}
    path.write_text(json.dumps(body))
    only_input_errors(load_map, path)


# --- world models ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def world_model_text() -> str:
    from tests.pico_bt.mapping.test_persistence import explored_model

    return json.dumps(world_model_document(explored_model()), indent=1)


@BUDGET
@given(data=st.data())
def test_mutated_world_models(
    data: st.DataObject, world_model_text: str, tmp_path_factory: pytest.TempPathFactory
) -> None:
    path = tmp_path_factory.getbasetemp() / "fuzz-wm.json"
    path.write_text(data.draw(mutated(world_model_text)), encoding="utf-8", errors="surrogatepass")
    only_input_errors(load_world_model, path)


@SMALL_BUDGET
@given(inner=json_values)
def test_random_world_models(inner: Any, tmp_path_factory: pytest.TempPathFactory) -> None:
    path = tmp_path_factory.getbasetemp() / "fuzz-wm2.json"
    path.write_text(
        json.dumps({"schema": "pico-bt/world-model", "version": 1, "world_model": inner})
    )
    only_input_errors(load_world_model, path)


# --- run logs -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def run_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A short real run log (the escape room, 3 s of sim time)."""
    from pico_bt.session.run import RunOptions, run_mission
    from pico_bt.sim.simio import SimIO

    out = tmp_path_factory.mktemp("log")
    options = RunOptions(
        tree=PROJECT / "trees" / "escape_room.yaml", out=out, time_limit_s=3.0, progress=False
    )
    run_mission(options, default_registry(), lambda w, p, s: SimIO(w, profile=p, seed=s))
    return out / LOG_NAME


def use_log(path: Path) -> Any:
    """Read a log and use it as replay's stepper and the viewer do."""
    import io

    from pico_bt.review.html_viewer import viewer_data
    from pico_bt.review.stepper import Stepper

    log = read_run_log(path)
    if log.ticks:
        Stepper(log, io.StringIO()).show(len(log.ticks) - 1)
        viewer_data(log)
    return log


@BUDGET
@given(
    flips=st.lists(st.tuples(st.integers(0, 10**7), st.integers(0, 255)), min_size=1, max_size=8),
    cut=st.integers(0, 10**7),
)
def test_damaged_run_logs(
    flips: Any, cut: int, run_log: Path, tmp_path_factory: pytest.TempPathFactory
) -> None:
    data = bytearray(run_log.read_bytes())
    for at, value in flips:
        data[at % len(data)] = value
    data = data[: max(8, cut % (len(data) + 1))]
    path = tmp_path_factory.getbasetemp() / "fuzz.pblog"
    path.write_bytes(bytes(data))
    only_input_errors(use_log, path)


def frames_of(data: bytes) -> list[bytes]:
    from pico_bt.review.runlog.reader import _frames

    frames, _ = _frames(data)
    return [bytes([kind]) + json.dumps(doc).encode() for kind, doc, _ in frames]


def replace_at(doc: Any, path: list[int], value: Any) -> Any:
    """``doc`` with the node reached by walking ``path`` (indices taken modulo) replaced."""
    if not path or not isinstance(doc, dict | list) or not doc:
        return value
    if isinstance(doc, dict):
        key = sorted(doc)[path[0] % len(doc)]
        return {**doc, key: replace_at(doc[key], path[1:], value)}
    i = path[0] % len(doc)
    return [*doc[:i], replace_at(doc[i], path[1:], value), *doc[i + 1 :]]


@BUDGET
@given(
    which=st.integers(0, 10**6), where=st.lists(st.integers(0, 100), max_size=4), value=json_values
)
def test_crc_valid_run_logs_with_wrong_content(
    which: int,
    where: list[int],
    value: Any,
    run_log: Path,
    tmp_path_factory: pytest.TempPathFactory,
) -> None:
    """Records that pass the CRC but hold the wrong JSON (as a hand-edited or hostile log)."""
    from tests.pico_bt.review.test_runlog import frame_log

    texts = frames_of(run_log.read_bytes())
    k = which % min(len(texts), 6)  # the header or one of the first ticks
    kind, doc = texts[k][:1], json.loads(texts[k][1:])
    texts[k] = kind + json.dumps(replace_at(doc, where, value)).encode()
    path = frame_log(tmp_path_factory.getbasetemp() / "fuzz-crc.pblog", *texts[:12])
    only_input_errors(use_log, path)


# --- through the command line ---------------------------------------------------------------


@SMALL_BUDGET
@given(data=st.data())
def test_validate_on_mutated_files(
    data: st.DataObject, project: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    name = data.draw(
        st.sampled_from(
            ["trees/escape_room.yaml", "maps/hospital.yaml", "trees/hospital/park.yaml"]
        )
    )
    path = project / "cli-fuzz.yaml"
    path.write_text(data.draw(mutated((PROJECT / name).read_text())), errors="surrogatepass")
    with no_hang():
        code = main(["validate", str(path)])
    err = capsys.readouterr().err
    assert code in (EXIT_OK, EXIT_BAD_INPUT), err
    assert "Traceback" not in err
    if code == EXIT_BAD_INPUT:
        assert str(path) in err
