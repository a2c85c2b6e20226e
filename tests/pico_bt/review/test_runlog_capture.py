"""The run log's visitor: the visiting order is that of first visits, a node met again keeps
its place and takes its last status and feedback; nodes outside the logged tree are not seen."""

from __future__ import annotations

import py_trees
from py_trees.common import Status

from pico_bt.review.runlog.writer import _Capture


def test_order_of_first_visits_and_last_status() -> None:
    a, b, c = (py_trees.behaviours.Running(name=n) for n in "abc")
    stranger = py_trees.behaviours.Success(name="not logged")
    capture = _Capture({id(a): 0, id(b): 1, id(c): 2})
    capture.initialise()
    b.status, b.feedback_message = Status.RUNNING, "first"
    capture.run(b)
    capture.run(stranger)
    a.status = Status.SUCCESS
    capture.run(a)
    b.status, b.feedback_message = Status.FAILURE, "again"
    capture.run(b)
    assert capture.order == [1, 0]
    assert tuple(capture.seen) == (1, 0)
    assert capture.seen[1] == (Status.FAILURE, "again")
    assert capture.seen[0] == (Status.SUCCESS, a.feedback_message)
    capture.initialise()  # a new tick
    capture.run(c)
    assert capture.order == [2]
