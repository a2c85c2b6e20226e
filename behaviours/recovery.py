"""Recovery questions: why did the last branch fail? (failure reasons are data).

Recovery branches read ``/failure`` (``pico_bt.core.keys.FailureReason``), never the feedback
text, as Nav2's error codes do: ``HasFailedBecause`` is the guard of a recovery, e.g.
``Sequence[HasFailedBecause(setpoint_blocked), re-plan]``.
"""

from __future__ import annotations

from typing import Any

from py_trees.common import Access, Status
from pydantic import Field

from pico_bt.core import keys

from .base import BehaviourParams, PicoBehaviour


class HasFailedBecause(PicoBehaviour):
    """Did the last failure happen for one of these reasons?

    Blackboard: ``/failure`` (FailureReason, r).
    """

    KIND = "condition"

    class Params(BehaviourParams):
        reasons: list[keys.FailureReason] = Field(min_length=1)

    def __init__(self, name: str, params: Any = None) -> None:
        super().__init__(name, params)
        self.bb.register_key(keys.FAILURE, access=Access.READ)

    def update(self) -> Status:
        reason = self._read(keys.FAILURE, keys.FailureReason.NONE)
        if reason in self.params.reasons:
            self.feedback_message = f"failed because {reason.value}"
            return Status.SUCCESS
        value = reason.value if isinstance(reason, keys.FailureReason) else str(reason)
        self.feedback_message = (
            f"failed because {value}, not {'/'.join(r.value for r in self.params.reasons)}"
        )
        return Status.FAILURE
