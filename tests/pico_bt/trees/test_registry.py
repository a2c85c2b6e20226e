"""The node-type registry: built-ins, behaviour classes, lookups with suggestions."""

from __future__ import annotations

from typing import ClassVar

import py_trees
import pytest
from py_trees.common import OneShotPolicy, ParallelPolicy, Status
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from pico_bt.trees.registry import NodeType, Registry, UnknownNodeType


class _Forbid(BaseModel):
    model_config = ConfigDict(extra="forbid")


class DriveForward(py_trees.behaviour.Behaviour):
    """Drive straight ahead (stub).

    More text that is not the doc line.
    """

    KIND: ClassVar[str] = "action"

    class Params(_Forbid):
        speed_mps: float = Field(default=0.2, gt=0.0)

    def __init__(self, name: str, params: BaseModel | None = None) -> None:
        super().__init__(name=name)
        self.params = params

    def update(self) -> Status:
        return Status.SUCCESS


class Guard(py_trees.decorators.Decorator):
    """Keep the child away from walls (stub)."""

    KIND: ClassVar[str] = "decorator"
    Params: ClassVar[type[BaseModel]] = _Forbid

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour, params: BaseModel) -> None:
        super().__init__(name=name, child=child)

    def update(self) -> Status:
        return self.decorated.status


def _leaf() -> py_trees.behaviour.Behaviour:
    return py_trees.behaviours.Success(name="leaf")


def test_builtins_are_the_composites_and_clock_free_decorators() -> None:
    reg = Registry.with_builtins()
    assert reg.names("composite") == ["Parallel", "Selector", "Sequence"]
    assert reg.names("decorator") == [
        "FailureIsRunning",
        "FailureIsSuccess",
        "Inverter",
        "OneShot",
        "PassThrough",
        "Repeat",
        "Retry",
        "RunningIsFailure",
        "RunningIsSuccess",
        "SuccessIsFailure",
        "SuccessIsRunning",
    ]
    assert "Timer" not in reg and "Timeout" not in reg  # they read the wall clock
    assert reg.names("action") == [] and reg.names("condition") == []
    assert reg.safety_decorator is None


def test_builtin_composites_take_their_parameters() -> None:
    reg = Registry.with_builtins()
    seq = reg.get("Sequence").build("S", None, [_leaf()])
    sel = reg.get("Selector").build("F", None, [_leaf()])
    assert isinstance(seq, py_trees.composites.Sequence) and seq.memory is True
    assert isinstance(sel, py_trees.composites.Selector) and sel.memory is False
    par_type = reg.get("Parallel")
    all_ = par_type.build("P", par_type.params.model_validate({}), [_leaf()])
    one = par_type.build(
        "P", par_type.params.model_validate({"policy": "success_on_one"}), [_leaf()]
    )
    assert isinstance(all_, py_trees.composites.Parallel)
    assert isinstance(all_.policy, ParallelPolicy.SuccessOnAll) and all_.policy.synchronise
    assert isinstance(one, py_trees.composites.Parallel)
    assert isinstance(one.policy, ParallelPolicy.SuccessOnOne)


def test_builtin_decorator_parameters_are_validated() -> None:
    reg = Registry.with_builtins()
    retry = reg.get("Retry")
    node = retry.build("R", retry.params.model_validate({"num_failures": 3}), [_leaf()])
    assert isinstance(node, py_trees.decorators.Retry) and node.num_failures == 3
    with pytest.raises(ValidationError, match="greater than or equal to 1"):
        retry.params.model_validate({"num_failures": 0})
    repeat = reg.get("Repeat").params
    assert repeat.model_validate({"num_success": -1}).model_dump() == {"num_success": -1}
    with pytest.raises(ValidationError, match=r"-1 \(forever\) or at least 1"):
        repeat.model_validate({"num_success": 0})
    with pytest.raises(ValidationError, match="valid boolean"):  # strict: "yes" is not a bool
        reg.get("Sequence").params.model_validate({"memory": "yes"})
    one_shot = reg.get("OneShot")
    latched = one_shot.build("O", None, [_leaf()])
    assert isinstance(latched, py_trees.decorators.OneShot)
    assert latched.policy == OneShotPolicy.ON_COMPLETION
    with pytest.raises(ValidationError, match="Extra inputs are not permitted"):
        reg.get("Inverter").params.model_validate({"num_failures": 1})


def test_register_takes_name_kind_params_and_doc_from_the_class() -> None:
    reg = Registry.with_builtins()
    assert reg.register(DriveForward) is DriveForward
    t = reg.get("DriveForward")
    assert (t.name, t.kind, t.params, t.factory) == (
        "DriveForward",
        "action",
        DriveForward.Params,
        DriveForward,
    )
    assert t.doc == "Drive straight ahead (stub)."
    assert t.param_names == ["speed_mps"]
    node = t.build("Go", DriveForward.Params(speed_mps=0.4))
    assert isinstance(node, DriveForward) and node.name == "Go"
    assert node.params == DriveForward.Params(speed_mps=0.4)


def test_register_refuses_duplicates_and_malformed_classes() -> None:
    reg = Registry.with_builtins()
    reg.register(DriveForward)
    with pytest.raises(ValueError, match="'DriveForward' is already registered"):
        reg.register(DriveForward)
    with pytest.raises(ValueError, match="'Sequence' is already registered"):
        reg.add(NodeType("Sequence", "composite", DriveForward, _Forbid))

    class NoKind(DriveForward):
        KIND = "thing"

    class Lax(DriveForward):
        class Params(BaseModel):
            speed_mps: float = 0.2

    with pytest.raises(ValueError, match="NoKind.KIND must be one of"):
        reg.register(NoKind)
    with pytest.raises(ValueError, match=r"Lax.Params must refuse unknown keys"):
        reg.register(Lax)
    with pytest.raises(TypeError, match="is not a py_trees behaviour class"):
        reg.register(int)  # type: ignore[arg-type]


def test_unknown_names_suggest_the_closest() -> None:
    reg = Registry.with_builtins()
    reg.register(DriveForward)
    with pytest.raises(UnknownNodeType) as info:
        reg.get("DriveFoward")
    assert info.value.suggestion == "DriveForward"
    assert str(info.value) == "unknown node type 'DriveFoward' (did you mean 'DriveForward'?)"
    assert reg.suggest("sequence") == "Sequence"
    assert reg.suggest("Xyzzy") is None
    assert reg.lookup("Xyzzy") is None


def test_safety_decorator_must_be_a_registered_decorator() -> None:
    reg = Registry.with_builtins()
    reg.register(DriveForward)
    reg.register(Guard)
    with pytest.raises(UnknownNodeType, match="did you mean 'Guard'"):
        reg.safety_decorator = "Gaurd"
    with pytest.raises(ValueError, match="'DriveForward' is an action, not a decorator"):
        reg.safety_decorator = "DriveForward"
    assert reg.safety_decorator is None
    reg.safety_decorator = "Guard"
    assert reg.safety_decorator == "Guard"
    assert reg.safety_type is reg.get("Guard")
    reg.safety_decorator = None
    assert reg.safety_type is None


def test_build_refuses_children_that_do_not_fit_the_kind() -> None:
    reg = Registry.with_builtins()
    reg.register(DriveForward)
    with pytest.raises(ValueError, match="takes exactly one child"):
        reg.get("Inverter").build("I", None, [_leaf(), _leaf()])
    with pytest.raises(ValueError, match="is a leaf"):
        reg.get("DriveForward").build("D", None, [_leaf()])
