"""YAML files read with the line of every key and item, for error messages.

``load_yaml`` returns the plain data (what ``yaml.safe_load`` gives) and a ``LineIndex``
mapping each key path (``("walls", 2, 0)``) to its 1-based line in the file.

Limits come first (``pico_bt.core.limits``): the file's size before it is read, then the
parser's event stream (depth, nodes with aliases expanded, alias count, scalar length) before
anything is composed, so a "billion laughs" or a 100,000-level document is refused in
milliseconds with its line and the limit. A key given twice in one mapping is refused too
(YAML would keep the last silently).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pico_bt.core.limits import (
    MAX_NUMBER_DIGITS,
    MAX_SCALAR_CHARS,
    MAX_YAML_ALIASES,
    MAX_YAML_BYTES,
    MAX_YAML_DEPTH,
    MAX_YAML_NODES,
    load_json,
    read_text_bounded,
)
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


_NUMBER = re.compile(r"[-+]?[0-9_.]+([eE][-+]?[0-9]+)?")  # a plain scalar YAML reads as a number


def _check_events(text: str, file: str) -> None:
    """Refuse, from the parser's event stream (before anything is composed or built), a
    document deeper than ``MAX_YAML_DEPTH``, with more than ``MAX_YAML_NODES`` nodes once its
    aliases are expanded, with more than ``MAX_YAML_ALIASES`` aliases or a scalar longer than
    ``MAX_SCALAR_CHARS``. Each refusal names the line and the limit."""
    total = 0  # nodes so far, aliases expanded
    depth = 0
    aliases = 0
    sizes: dict[str, tuple[int, int]] = {}  # anchor -> (expanded nodes, levels below it)
    open_: list[tuple[str | None, int, int]] = []  # (anchor, total at start, deepest below)

    def fail(event: Any, message: str) -> None:
        raise InputError([Problem(file, event.start_mark.line + 1, "", message)])

    def grow(event: Any, nodes: int, levels: int) -> None:
        nonlocal total
        total += nodes
        if total > MAX_YAML_NODES:
            fail(event, f"more than {MAX_YAML_NODES:,} YAML nodes (aliases expanded): too big")
        if depth + levels > MAX_YAML_DEPTH:
            fail(event, f"nested more than {MAX_YAML_DEPTH} levels deep (the limit)")
        if open_:
            a, t0, deepest = open_[-1]
            open_[-1] = (a, t0, max(deepest, levels + 1))

    for event in yaml.parse(text, Loader=_LOADER):
        if isinstance(event, yaml.ScalarEvent):
            if len(event.value) > MAX_SCALAR_CHARS:
                fail(
                    event,
                    f"a value of {len(event.value):,} characters, more than the limit "
                    f"of {MAX_SCALAR_CHARS:,}",
                )
            if not event.style and _NUMBER.fullmatch(event.value):
                digits = sum(ch.isdigit() for ch in event.value)
                if digits > MAX_NUMBER_DIGITS:
                    fail(
                        event,
                        f"a number of {digits:,} digits, more than the limit of "
                        f"{MAX_NUMBER_DIGITS}",
                    )
            grow(event, 1, 0)
            if event.anchor:
                sizes[event.anchor] = (1, 0)
        elif isinstance(event, yaml.AliasEvent):
            aliases += 1
            if aliases > MAX_YAML_ALIASES:
                fail(event, f"more than {MAX_YAML_ALIASES} aliases (*name): refused")
            nodes, levels = sizes.get(event.anchor or "", (1, 0))
            grow(event, nodes, levels)
        elif isinstance(event, yaml.CollectionStartEvent):
            grow(event, 1, 0)
            depth += 1
            open_.append((event.anchor, total - 1, 0))
        elif isinstance(event, yaml.CollectionEndEvent):
            depth -= 1
            anchor, t0, deepest = open_.pop()
            if open_:
                a, t1, d1 = open_[-1]
                open_[-1] = (a, t1, max(d1, deepest + 1))
            if anchor:
                sizes[anchor] = (total - t0, deepest)


def _index(
    node: yaml.Node, path: KeyPath, lines: dict[KeyPath, int], problems: list[Problem], file: str
) -> None:
    lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        seen: dict[str, int] = {}
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else str(key_node)
            line = key_node.start_mark.line + 1
            if isinstance(key_node, yaml.ScalarNode) and key != "<<":
                if key in seen:
                    problems.append(
                        Problem(
                            file,
                            line,
                            format_path((*path, key)),
                            f"duplicate key '{key}' (first at line {seen[key]}): YAML would keep "
                            "the last one silently; keep one",
                        )
                    )
                else:
                    seen[key] = line
            child = (*path, key)
            lines[child] = line
            _index(value_node, child, lines, problems, file)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _index(item, (*path, i), lines, problems, file)


def parse_yaml(text: str, file: str) -> tuple[Any, LineIndex]:
    """Parse YAML text within the limits (``pico_bt.core.limits``); a syntax error, a
    duplicate key or a refused size becomes an ``InputError`` with its line."""
    try:
        _check_events(text, file)
        loader = _LOADER(text)
        try:
            node = loader.get_single_node()
            data = loader.construct_document(node) if node is not None else None
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        raise InputError(
            [Problem(file, line, "", f"not valid YAML: {exc.problem or exc}")]
        ) from None
    except yaml.YAMLError as exc:
        raise InputError([Problem(file, None, "", f"not valid YAML: {exc}")]) from None
    except (ValueError, OverflowError, TypeError) as exc:  # a constructor refusing a value
        raise InputError([Problem(file, None, "", f"not valid YAML: {exc}")]) from None
    lines: dict[KeyPath, int] = {}
    problems: list[Problem] = []
    if node is not None:
        _index(node, (), lines, problems, file)
    if problems:
        raise InputError(problems)
    return data, LineIndex(file=file, lines=lines)


def load_yaml(path: str | Path) -> tuple[Any, LineIndex]:
    """Read and parse a YAML (or JSON) file of at most ``MAX_YAML_BYTES``; unreadable,
    oversized or malformed files raise ``InputError``."""
    p = Path(path)
    text = read_text_bounded(p, MAX_YAML_BYTES)
    if p.suffix.lower() == ".json":
        return parse_json(text, str(p))
    return parse_yaml(text, str(p))


def parse_json(text: str, file: str) -> tuple[Any, LineIndex]:
    """Parse JSON (which may hold tabs that YAML refuses) within the JSON limits; lines come
    from the YAML composer when it can read the text, else the problems carry no line."""
    data = load_json(text, file)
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
