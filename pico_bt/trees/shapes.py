"""The shapes of a tree file and of a loaded tree (``pico_bt.trees.loader`` reads them).

What a load gives back (``LoadedTree`` with a ``NodeSource`` for every built node and a
``TreeFile`` header per file), the pydantic models of a file's header and of its two node
forms, the parsed but not yet built tree (``TypedSpec``, ``IncludeSpec``, ``FileSpec``) and
the words the loader's messages use.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, get_args, get_origin
from uuid import UUID

from py_trees.behaviour import Behaviour
from pydantic import AfterValidator, BaseModel, ConfigDict, Field

from pico_bt.core.limits import MAX_TICK_HZ, MAX_TIME_LIMIT_S, MIN_TICK_HZ
from pico_bt.trees.registry import NodeKind, NodeType
from pico_bt.worlds.maps import Mission

RESERVED_KEYS = ("type", "name", "children", "child", "include")


SAFETY_PREFIX = "Safety: "  # name prefix of the safety decorators the loader inserts


SAFETY_PATH = "safety"  # last segment of a safety decorator's node path


@dataclass(frozen=True)
class NodeSource:
    """Where one built node came from."""

    file: Path
    line: int | None
    path: str  # unique in the tree, e.g. root/Escape/children[1]/FindExit/root/Search
    type_name: str
    kind: NodeKind
    is_safety: bool = False  # a safety decorator put there by the loader


@dataclass(frozen=True)
class TreeFile:
    """The header of one file of a tree (the top file or an included one)."""

    path: Path
    description: str
    mission: Mission | None = None
    map_path: Path | None = None  # resolved
    time_limit_s: float | None = None
    tick_hz: float | None = None
    safety: dict[str, Any] = field(default_factory=dict)  # as written
    inputs: tuple[str, ...] = ()  # the mission inputs the file needs (run option names)
    inputs_line: int | None = None


@dataclass
class LoadedTree:
    """A built tree with its top file's settings and where every node came from."""

    root: Behaviour
    path: Path
    description: str
    mission: Mission | None
    map_path: Path | None
    time_limit_s: float | None
    tick_hz: float | None
    safety: BaseModel | None  # the safety decorator's parameters; None without one
    files: tuple[TreeFile, ...]  # the top file first, then each included file once
    sources: dict[UUID, NodeSource]
    nodes: dict[str, Behaviour]  # by unique node path
    inputs: tuple[str, ...] = ()  # the mission inputs the top file needs (``inputs:``)
    inputs_line: int | None = None  # the line of ``inputs:`` in the top file

    def source(self, node: Behaviour | UUID) -> NodeSource | None:
        return self.sources.get(node.id if isinstance(node, Behaviour) else node)

    def node_at(self, path: str) -> Behaviour | None:
        return self.nodes.get(path)


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


def _not_blank(text: str) -> str:
    if not text.strip():
        raise ValueError("must not be blank")
    return text


Text = Annotated[str, AfterValidator(_not_blank)]


class TreeFileModel(_Strict):
    description: Text
    mission: Mission | None = None
    map: Text | None = None
    time_limit_s: (
        Annotated[
            float,
            Field(
                gt=0.0,
                le=MAX_TIME_LIMIT_S,
                allow_inf_nan=False,
                description="the mission's time limit, s (default: the mission's own); the "
                "mission guard and the runner both use it, write it once here",
            ),
        ]
        | None
    ) = None
    tick_hz: (
        Annotated[
            float,
            Field(
                ge=MIN_TICK_HZ,
                le=MAX_TICK_HZ,
                allow_inf_nan=False,
                description="tick rate, Hz (default 10)",
            ),
        ]
        | None
    ) = None
    safety: dict[str, Any] | None = None
    inputs: (
        Annotated[
            list[Annotated[str, Field(pattern=r"^[a-z][a-z0-9_]*$")]],
            Field(
                description="the mission inputs this tree needs, by run option (world_model "
                "for --world-model FILE); a run without one is refused"
            ),
        ]
        | None
    ) = None
    root: Any  # a node, checked by the node walk


class TypedNodeModel(_Strict):
    type: str
    name: Text | None = None
    children: list[Any] | None = None
    child: Any = None


class IncludeNodeModel(_Strict):
    include: Text
    name: Text | None = None


FILE_MESSAGES = {
    ("description", "missing"): "required key is missing: every tree file opens with "
    "'description:', one sentence of intent",
    ("root", "missing"): "required key is missing: a tree file needs 'root:', its top node",
}


@dataclass
class TypedSpec:
    type: NodeType
    name: str
    params: BaseModel
    children: list[Spec]
    key: str  # location under the parent: "root", "children[2]", "child"
    file: Path
    line: int | None


@dataclass
class IncludeSpec:
    target: FileSpec
    name: str | None
    key: str
    file: Path
    line: int | None


Spec = TypedSpec | IncludeSpec


@dataclass
class FileSpec:
    info: TreeFile
    root: Spec | None
    root_line: int | None


def kind_phrase(kind: str) -> str:
    return f"an {kind}" if kind[0] in "aeiou" else f"a {kind}"


_TYPE_WORDS = {
    bool: "true/false",
    int: "a number",
    float: "a number",
    str: "a string",
    list: "a list",
}


def type_word(value: Any) -> str:
    if value is None:
        return "nothing"
    return _TYPE_WORDS.get(type(value), f"a {type(value).__name__}")


def choices(annotation: Any) -> list[str]:
    """The allowed values of a Literal or Enum annotation (through Optional), for hints."""
    if get_origin(annotation) is Literal:
        return [str(a) for a in get_args(annotation)]
    if isinstance(annotation, type) and issubclass(annotation, enum.Enum):
        return [str(m.value) for m in annotation] + [m.name for m in annotation]
    out: list[str] = []
    for arg in get_args(annotation):
        out.extend(choices(arg))
    return out
