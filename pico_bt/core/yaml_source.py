"""YAML files read with the line of every key and item, for error messages.

``load_yaml`` returns the plain data (what ``yaml.safe_load`` gives) and a ``LineIndex``
mapping each key path (``("walls", 2, 0)``) to its 1-based line in the file.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pico_bt.core.problems import InputError, Problem

KeyPath = tuple[str | int, ...]

# libyaml's C parser when PyYAML was built with it (about 10x faster), else the pure one
_LOADER: type[yaml.SafeLoader] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@dataclass(frozen=True)
class LineIndex:
    """1-based line numbers of the nodes of one YAML document, by key path."""

    file: str
    lines: dict[KeyPath, int] = field(default_factory=dict)

    def line(self, path: KeyPath) -> int | None:
        """The line of ``path``, or of its nearest ancestor that has one."""
        p = tuple(path)
        while p:
            if p in self.lines:
                return self.lines[p]
            p = p[:-1]
        return self.lines.get((), None)

    def problem(
        self, path: KeyPath, message: str, where: str | None = None, suggestion: str | None = None
    ) -> Problem:
        return Problem(
            file=self.file,
            line=self.line(path),
            where=where if where is not None else format_path(path),
            message=message,
            suggestion=suggestion,
        )


def format_path(path: KeyPath) -> str:
    """``("walls", 2, 0)`` -> ``walls[2][0]``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def _index(node: yaml.Node, path: KeyPath, lines: dict[KeyPath, int]) -> None:
    lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else str(key_node)
            child = (*path, key)
            lines[child] = key_node.start_mark.line + 1
            _index(value_node, child, lines)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _index(item, (*path, i), lines)


def parse_yaml(text: str, file: str) -> tuple[Any, LineIndex]:
    """Parse YAML text; a syntax error becomes an ``InputError`` with its line."""
    try:
        node = yaml.compose(text, Loader=_LOADER)
        data = yaml.load(text, Loader=_LOADER)  # noqa: S506 (a safe loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        raise InputError(
            [Problem(file, line, "", f"not valid YAML: {exc.problem or exc}")]
        ) from None
    except yaml.YAMLError as exc:
        raise InputError([Problem(file, None, "", f"not valid YAML: {exc}")]) from None
    lines: dict[KeyPath, int] = {}
    if node is not None:
        _index(node, (), lines)
    return data, LineIndex(file=file, lines=lines)


def load_yaml(path: str | Path) -> tuple[Any, LineIndex]:
    """Read and parse a YAML (or JSON) file; unreadable files raise ``InputError``."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError([Problem(str(p), None, "", "file not found")]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError([Problem(str(p), None, "", f"cannot read the file: {exc}")]) from None
    if p.suffix.lower() == ".json":
        return parse_json(text, str(p))
    return parse_yaml(text, str(p))


def parse_json(text: str, file: str) -> tuple[Any, LineIndex]:
    """Parse JSON (which may hold tabs that YAML refuses); lines come from the YAML composer
    when it can read the text, else the problems carry no line."""
    import json

    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError([Problem(file, exc.lineno, "", f"not valid JSON: {exc.msg}")]) from None
    try:
        _, index = parse_yaml(text, file)
    except InputError:
        index = LineIndex(file=file)
    return data, index


def pydantic_problems(exc: Any, index: LineIndex, prefix: KeyPath = ()) -> list[Problem]:
    """Turn a ``pydantic.ValidationError`` into problems with lines."""
    problems = []
    for err in exc.errors():
        path = (*prefix, *err["loc"])
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key"
        elif err["type"] == "missing":
            msg = "required key is missing"
        problems.append(index.problem(path, msg))
    return problems
