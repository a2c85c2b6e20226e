"""The house: the layout of ``pico_bt`` and the direction of its imports, checked on the code.

Each engine subpackage may import only the packages below it (``README.md``, "The house";
``../shared/conventions.md``); the behaviours and the simulator stand beside the engine and
import only what their docstrings allow; nothing in the engine outside ``missions/`` names a
mission; every package folder is in the wheel.
"""

from __future__ import annotations

import ast
import re
import tomllib
from pathlib import Path

import pytest

from tests.paths import PROJECT

# What each package may import (beside itself): the house drawn in the README.
ALLOWED: dict[str, set[str]] = {
    "core": set(),
    "perception": {"core"},
    "mapping": {"core"},
    "worlds": {"core"},
    "control": {"core", "mapping", "worlds"},
    "trees": {"core", "worlds"},
    "missions": {"core", "perception", "mapping", "worlds", "control"},
    # the IO layer remembers where something moved into space its scans saw free (perception)
    "runtime": {"core", "perception", "control", "trees"},
    "robots": {"core"},
    "behaviours": {"core", "perception", "mapping", "worlds", "control", "trees"},
    "review": {"core", "worlds", "trees", "runtime", "missions"},
    "session": {
        "core", "perception", "mapping", "worlds", "control", "trees", "missions", "runtime",
        "review",
    },
    "sweeps": {
        "core", "perception", "mapping", "worlds", "control", "trees", "missions", "runtime",
        "review", "session",
    },
    "sim": {"core", "worlds"},
    # recordings read what a robot recorded and run perception and localisation on it
    "recordings": {"core", "perception", "mapping"},
    # export reads the run log (review) and writes it for Foxglove and ROS tools
    "export": {"core", "review"},
}  # fmt: skip
ROOTS = {
    "pico_bt": PROJECT / "pico_bt",
    "behaviours": PROJECT / "behaviours",
    "sim": PROJECT / "sim",
}
MAX_MODULE_LINES = 700  # "a file that needs a table of contents is two files"
MISSION_WORDS = re.compile(r"hospital|escape[ _-]?room", re.IGNORECASE)


def _package_of(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if parts[0] == "pico_bt" and len(parts) > 1 else None


def _modules() -> list[tuple[str, Path]]:
    """(package, file) of every engine, behaviour and simulator module."""
    out = []
    for root, folder in ROOTS.items():
        for f in sorted(folder.rglob("*.py")):
            rel = f.relative_to(folder)
            pkg = root if root != "pico_bt" else (rel.parts[0] if len(rel.parts) > 1 else "")
            out.append((pkg, f))
    return out


def _imports(path: Path, package: str) -> set[str]:
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
    return {p for m in found if (p := _package_of(m)) is not None and p != package}


@pytest.mark.parametrize(
    ("package", "path"),
    [(p, f) for p, f in _modules() if p in ALLOWED],
    ids=lambda v: str(v.relative_to(PROJECT)) if isinstance(v, Path) else v,
)
def test_imports_point_down_the_house(package: str, path: Path) -> None:
    upward = _imports(path, package) - ALLOWED[package]
    assert not upward, f"{path.relative_to(PROJECT)} ({package}) imports {sorted(upward)}"


def test_every_engine_package_is_in_the_house_and_says_what_it_may_import() -> None:
    folders = sorted(p.parent.name for p in (PROJECT / "pico_bt").glob("*/__init__.py"))
    assert set(folders) - {"cli"} == set(ALLOWED) - {"behaviours", "sim"}
    for name in [*folders, "behaviours", "sim"]:
        init = (PROJECT / "pico_bt" / name if name in folders else PROJECT / name) / "__init__.py"
        doc = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8"))) or ""
        assert len(doc.split()) >= 20, f"{init}: say in a paragraph what the package is"
        assert re.search(r"may import|imports only|it may import", doc, re.IGNORECASE), (
            f"{init}: say what the package may import"
        )


def test_no_engine_module_outside_missions_names_a_mission() -> None:
    offenders = []
    for f in sorted((PROJECT / "pico_bt").rglob("*")):
        if f.is_dir() or "missions" in f.relative_to(PROJECT / "pico_bt").parts:
            continue
        if f.suffix not in (".py", ".js", ".html", ".css"):
            continue
        for i, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
            if MISSION_WORDS.search(line):
                offenders.append(f"{f.relative_to(PROJECT)}:{i}: {line.strip()}")
    assert not offenders, "\n".join(offenders)


def test_no_module_needs_a_table_of_contents() -> None:
    long = [
        f"{f.relative_to(PROJECT)}: {n} lines"
        for _, f in _modules()
        if (n := len(f.read_text(encoding="utf-8").splitlines())) > MAX_MODULE_LINES
    ]
    assert not long, long


def test_every_package_folder_is_in_the_wheel() -> None:
    config = tomllib.loads((PROJECT / "pyproject.toml").read_text(encoding="utf-8"))
    setuptools = config["tool"]["setuptools"]
    listed = set(setuptools["packages"])
    mapped = setuptools["package-dir"]
    found = set()
    for root, folder in (
        ("pico_bt", PROJECT / "pico_bt"),
        *((k, PROJECT / v) for k, v in mapped.items()),
    ):
        for init in folder.rglob("__init__.py"):
            rel = init.parent.relative_to(folder)
            found.add(".".join([root, *rel.parts]))
    found |= {k for k in mapped}  # data folders without __init__
    assert listed == found
