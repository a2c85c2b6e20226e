"""The node types a tree file may name: ``type:`` -> how to build it and what it accepts.

A ``Registry`` maps a type name to a ``NodeType``: its kind (composite, decorator, action,
condition), a factory, the pydantic model of its YAML parameters and a one-line doc.
``Registry.with_builtins()`` holds the py_trees composites and the py_trees decorators that
make sense in a mission tree; behaviour classes are added with ``register(cls)``
(BehaviorTree.CPP's ``BehaviorTreeFactory::registerNodeType``), following
``behaviours/base.py``: the class name is the type name, ``cls.KIND`` the kind and
``cls.Params`` the parameter model.

Factories are called with keywords, by kind:

* composite: ``factory(name=..., params=..., children=[...])``
* decorator: ``factory(name=..., child=..., params=...)``
* action / condition: ``factory(name=..., params=...)``

py_trees' ``Timer`` and ``Timeout`` are left out on purpose: they read the wall clock, and
nothing in pico-bt may (``conventions.md``, "Time and randomness are injected").

``safety_decorator`` names the registered decorator the tree loader puts over the root of
every tree file, so that trees never wire the safety layer by hand.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Annotated, Any, Literal, get_args

import py_trees
from py_trees.behaviour import Behaviour
from pydantic import AfterValidator, BaseModel, ConfigDict, Field

from pico_bt.core.problems import closest_name

NodeKind = Literal["composite", "decorator", "action", "condition"]
NODE_KINDS: tuple[str, ...] = get_args(NodeKind)
BEHAVIOUR_KINDS = ("action", "condition", "decorator")  # what a behaviour class may declare


class UnknownNodeType(KeyError):
    """A type name that is not registered; ``suggestion`` is the closest registered name."""

    def __init__(self, name: str, suggestion: str | None) -> None:
        self.name = name
        self.suggestion = suggestion
        hint = f" (did you mean '{suggestion}'?)" if suggestion else ""
        super().__init__(f"unknown node type '{name}'{hint}")

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0])


@dataclass(frozen=True)
class NodeType:
    """One buildable node type."""

    name: str
    kind: NodeKind
    factory: Callable[..., Behaviour]
    params: type[BaseModel]
    doc: str = ""

    def build(
        self, name: str, params: BaseModel | None = None, children: Sequence[Behaviour] = ()
    ) -> Behaviour:
        """Build one node; ``children`` must match the kind (a list, one child, none)."""
        p = params if params is not None else self.params()
        if self.kind == "composite":
            return self.factory(name=name, params=p, children=list(children))
        if self.kind == "decorator":
            if len(children) != 1:
                raise ValueError(f"decorator {self.name} takes exactly one child")
            return self.factory(name=name, child=children[0], params=p)
        if children:
            raise ValueError(f"{self.kind} {self.name} is a leaf: it takes no children")
        return self.factory(name=name, params=p)

    @property
    def param_names(self) -> list[str]:
        return list(self.params.model_fields)


class Registry:
    """Node types by name, with "did you mean" on unknown names."""

    def __init__(self) -> None:
        self._types: dict[str, NodeType] = {}
        self._safety: str | None = None

    @classmethod
    def with_builtins(cls) -> Registry:
        """A registry holding the py_trees composites and decorators (no behaviours)."""
        reg = cls()
        for node_type in builtin_types():
            reg.add(node_type)
        return reg

    # --- adding ---------------------------------------------------------------------

    def add(self, node_type: NodeType) -> NodeType:
        """Register a ready-made ``NodeType``; a name already taken is refused."""
        if node_type.kind not in NODE_KINDS:
            raise ValueError(f"node type {node_type.name}: kind must be one of {NODE_KINDS}")
        if node_type.name in self._types:
            raise ValueError(f"node type '{node_type.name}' is already registered")
        self._types[node_type.name] = node_type
        return node_type

    def register(self, cls: type[Behaviour]) -> type[Behaviour]:
        """Register a behaviour class (``KIND``, ``Params``); usable as a class decorator."""
        if not (inspect.isclass(cls) and issubclass(cls, Behaviour)):
            raise TypeError(f"{cls!r} is not a py_trees behaviour class")
        kind = getattr(cls, "KIND", None)
        if kind not in BEHAVIOUR_KINDS:
            raise ValueError(f"{cls.__name__}.KIND must be one of {BEHAVIOUR_KINDS}, not {kind!r}")
        params = getattr(cls, "Params", None)
        if not (inspect.isclass(params) and issubclass(params, BaseModel)):
            raise TypeError(f"{cls.__name__}.Params must be a pydantic model")
        if params.model_config.get("extra") != "forbid":
            raise ValueError(f"{cls.__name__}.Params must refuse unknown keys (extra='forbid')")
        self.add(
            NodeType(name=cls.__name__, kind=kind, factory=cls, params=params, doc=_first_line(cls))
        )
        return cls

    # --- looking up -----------------------------------------------------------------

    def get(self, name: str) -> NodeType:
        """The type called ``name``; ``UnknownNodeType`` (with a suggestion) otherwise."""
        try:
            return self._types[name]
        except KeyError:
            raise UnknownNodeType(name, self.suggest(name)) from None

    def lookup(self, name: str) -> NodeType | None:
        return self._types.get(name)

    def suggest(self, name: str) -> str | None:
        """The registered name closest to ``name``, or None."""
        return closest_name(name, self._types)

    def names(self, kind: NodeKind | None = None) -> list[str]:
        """Registered names (of one kind), sorted."""
        return sorted(n for n, t in self._types.items() if kind is None or t.kind == kind)

    def __contains__(self, name: object) -> bool:
        return name in self._types

    def __iter__(self) -> Iterator[NodeType]:
        return iter(self._types.values())

    def __len__(self) -> int:
        return len(self._types)

    # --- the safety layer -----------------------------------------------------------

    @property
    def safety_decorator(self) -> str | None:
        """The decorator type put over every tree file's root, or None for no wrapping."""
        return self._safety

    @safety_decorator.setter
    def safety_decorator(self, name: str | None) -> None:
        kind = self.get(name).kind if name is not None else "decorator"
        if kind != "decorator":
            article = "an" if kind == "action" else "a"
            raise ValueError(f"safety decorator '{name}' is {article} {kind}, not a decorator")
        self._safety = name

    @property
    def safety_type(self) -> NodeType | None:
        return None if self._safety is None else self._types[self._safety]


def _first_line(obj: object) -> str:
    doc = inspect.getdoc(obj) or ""
    return doc.strip().splitlines()[0] if doc.strip() else ""


# --- the built-in types -------------------------------------------------------------


class _Params(BaseModel):
    """Built-in parameters: unknown keys refused, no type coercion ("yes" is not a bool)."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class NoParams(_Params):
    pass


class SequenceParams(_Params):
    memory: bool = Field(
        default=True,
        description="default true (unlike Selector): resume at the running child each tick "
        "(true) or restart from the first child (false)",
    )


class SelectorParams(_Params):
    memory: bool = Field(
        default=False,
        description="default false (unlike Sequence): re-check higher-priority children each "
        "tick (false) or resume at the running child (true)",
    )


class ParallelParams(_Params):
    policy: Literal["success_on_all", "success_on_one"] = "success_on_all"
    synchronise: bool = Field(
        default=True, description="success_on_all: stop ticking children that have succeeded"
    )


class RetryParams(_Params):
    num_failures: int = Field(ge=1, description="failures of the child allowed before FAILURE")


def _repeat_count(n: int) -> int:
    if n == -1 or n >= 1:
        return n
    raise ValueError("must be -1 (forever) or at least 1")


class RepeatParams(_Params):
    num_success: Annotated[int, AfterValidator(_repeat_count)] = Field(
        description="successes of the child before SUCCESS (-1: forever)"
    )


class OneShotParams(_Params):
    policy: Literal["on_completion", "on_successful_completion"] = Field(
        default="on_completion",
        description="latch the first SUCCESS or FAILURE, or only the first SUCCESS",
    )


def _sequence(name: str, params: SequenceParams, children: list[Behaviour]) -> Behaviour:
    return py_trees.composites.Sequence(name=name, memory=params.memory, children=children)


def _selector(name: str, params: SelectorParams, children: list[Behaviour]) -> Behaviour:
    return py_trees.composites.Selector(name=name, memory=params.memory, children=children)


def _parallel(name: str, params: ParallelParams, children: list[Behaviour]) -> Behaviour:
    policy: py_trees.common.ParallelPolicy.Base
    if params.policy == "success_on_all":
        policy = py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=params.synchronise)
    else:
        policy = py_trees.common.ParallelPolicy.SuccessOnOne()
    return py_trees.composites.Parallel(name=name, policy=policy, children=children)


def _retry(name: str, child: Behaviour, params: RetryParams) -> Behaviour:
    return py_trees.decorators.Retry(name=name, child=child, num_failures=params.num_failures)


def _repeat(name: str, child: Behaviour, params: RepeatParams) -> Behaviour:
    return py_trees.decorators.Repeat(name=name, child=child, num_success=params.num_success)


def _one_shot(name: str, child: Behaviour, params: OneShotParams) -> Behaviour:
    policy = (
        py_trees.common.OneShotPolicy.ON_COMPLETION
        if params.policy == "on_completion"
        else py_trees.common.OneShotPolicy.ON_SUCCESSFUL_COMPLETION
    )
    return py_trees.decorators.OneShot(name=name, child=child, policy=policy)


def _plain_decorator(cls: Callable[..., Behaviour]) -> Callable[..., Behaviour]:
    def build(name: str, child: Behaviour, params: BaseModel) -> Behaviour:
        return cls(name=name, child=child)

    return build


_PLAIN_DECORATORS: tuple[tuple[str, str], ...] = (
    ("Inverter", "SUCCESS <-> FAILURE; RUNNING stays RUNNING"),
    ("FailureIsSuccess", "FAILURE becomes SUCCESS"),
    ("SuccessIsFailure", "SUCCESS becomes FAILURE"),
    ("FailureIsRunning", "FAILURE becomes RUNNING (keep trying)"),
    ("RunningIsFailure", "RUNNING becomes FAILURE"),
    ("RunningIsSuccess", "RUNNING becomes SUCCESS"),
    ("SuccessIsRunning", "SUCCESS becomes RUNNING (keep going)"),
    ("PassThrough", "the child's status, unchanged"),
)


def builtin_types() -> list[NodeType]:
    """The py_trees composites and decorators a tree file may name."""
    types = [
        NodeType(
            "Sequence",
            "composite",
            _sequence,
            SequenceParams,
            "tick children in order until one does not succeed",
        ),
        NodeType(
            "Selector",
            "composite",
            _selector,
            SelectorParams,
            "tick children in priority order until one does not fail",
        ),
        NodeType(
            "Parallel",
            "composite",
            _parallel,
            ParallelParams,
            "tick all children every tick; the policy decides success",
        ),
        NodeType(
            "Retry",
            "decorator",
            _retry,
            RetryParams,
            "re-run the child after a failure, up to num_failures times",
        ),
        NodeType(
            "Repeat",
            "decorator",
            _repeat,
            RepeatParams,
            "re-run the child after a success until num_success successes",
        ),
        NodeType(
            "OneShot",
            "decorator",
            _one_shot,
            OneShotParams,
            "run the child once, then return its latched result",
        ),
    ]
    for name, doc in _PLAIN_DECORATORS:
        cls: Any = getattr(py_trees.decorators, name)
        types.append(NodeType(name, "decorator", _plain_decorator(cls), NoParams, doc))
    return types
