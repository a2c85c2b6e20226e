"""Recording a tick: what the run log's writer reads from the tree, the blackboard and the IO.

``TickRecorder`` sees every node as it is ticked (a py_trees visitor, ``_Capture``), then reads
what the tick changed: the nodes it ticked or stopped, the blackboard keys whose values may
have changed (``values.Copier``), the IO's new messages; ``changes`` gives them as changes
against the tick before (``TickChanges``, what ``writer.RunLogWriter`` writes), ``record``
as a whole ``TickRecord`` (input replay compares those).
"""

from __future__ import annotations

import math
import operator
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from itertools import compress
from typing import TYPE_CHECKING, Any
from uuid import UUID

import py_trees
from py_trees.behaviour import Behaviour
from py_trees.common import Status

from pico_bt.core import keys
from pico_bt.core.io import Command, ControlEffort, LaserData, OdometryData

if TYPE_CHECKING:
    from pico_bt.runtime.runner import TickInfo
    from pico_bt.trees.shapes import NodeSource
from pico_bt.review.runlog.format import TickRecord
from pico_bt.review.runlog.header import _preorder, node_table
from pico_bt.review.runlog.values import (
    MAX_TEXT,
    SKIPPED_KEYS,
    Copier,
    _isfinite,
    _still,
    copied_by_type,
    frozen_fields,
    json_float,
)


@dataclass(slots=True)
class TickChanges:
    """One tick as changes against the tick before, as ``TickRecorder.changes`` gives it:
    what a ``TickRecord`` holds, but for statuses and feedback the nodes whose status, and
    those whose feedback, differ from the last record's (the recorder's ``_during_s`` and
    ``_during_f`` hold them all), so a writer does not copy every node's every tick."""

    tick: int
    time: float
    ticked: tuple[int, ...]
    statuses: list[int]  # nodes whose status during the tick differs from the last record's
    feedback: list[int]  # nodes whose feedback differs
    ended: dict[int, Status]
    blackboard: dict[str, Any]
    removed: tuple[str, ...]
    laser: LaserData | None
    odometry: OdometryData | None
    effort: ControlEffort | None
    command: Command
    pose: tuple[float, float, float] | None
    events: tuple[dict[str, Any], ...]
    changed_nodes: tuple[int, ...] | None


class _Capture(py_trees.visitors.VisitorBase):
    """Status and feedback of each node at its visit, and the visiting order.

    ``index`` maps ``id(node)`` to the node's place in preorder (the recorder holds the
    nodes, so their ids stay theirs). ``seen`` keeps its keys in the order of their first
    visit (a dict keeps insertion order; a node visited again keeps its place and takes its
    last status): that is the visiting order, without a list kept beside it."""

    def __init__(self, index: Mapping[int, int]) -> None:
        super().__init__(full=False)
        self.index = index
        self.seen: dict[int, tuple[Status, str]] = {}

    @property
    def order(self) -> list[int]:
        """The nodes visited in the tick, in the order of their first visit."""
        return list(self.seen)

    def initialise(self) -> None:
        self.seen = {}

    def run(self, behaviour: Behaviour) -> None:
        i = self.index.get(id(behaviour))
        if i is not None:
            self.seen[i] = (behaviour.status, behaviour.feedback_message)


_STATUS_OF = operator.attrgetter("status")


def _drain(it: Any) -> None:
    """Run an iterator to its end, keeping nothing (in C)."""
    deque(it, maxlen=0)


def _watch_stops(nodes: Sequence[Behaviour], stopped: set[int]) -> None:
    """Make each node's ``stop`` note the node's preorder index in ``stopped`` first (an
    attribute of the node wrapping the ``stop`` it had, so recorders chain; the tree, its
    behaviours and py_trees are not changed): what a tick can have changed besides the nodes
    it ticked."""
    for i, node in enumerate(nodes):
        stop = node.stop

        def noted(*args: Any, _i: int = i, _stop: Any = stop, **kwargs: Any) -> None:
            stopped.add(_i)
            _stop(*args, **kwargs)

        node.stop = noted  # type: ignore[method-assign]


_FEEDBACK_OF = operator.attrgetter("feedback_message")


class TickRecorder:
    """Builds a ``TickRecord`` after every tick of a tree: its visitor sees each node as it
    is ticked; ``record`` reads the rest (the tree now, the blackboard, the IO accessors).

    ``pose``: the simulator's true pose now (None: a robot, no truth); ``speech``: the IO's spoken lines so far
    (``(time, text)``); ``contacts``: its contact events so far (objects with ``time``,
    ``x``, ``y``, ``label``, ``parking``). Each is read after every tick and only what is
    new is kept.
    """

    def __init__(
        self,
        root: Behaviour,
        *,
        sources: Mapping[UUID, NodeSource] | None = None,
        pose: Callable[[], Sequence[float] | None] | None = None,
        speech: Callable[[], Sequence[tuple[float, str]]] | None = None,
        contacts: Callable[[], Sequence[Any]] | None = None,
        full_read: bool = False,
    ) -> None:
        self.root = root
        self.table = node_table(root, sources)
        self.nodes = [node for _, node in _preorder(root)]
        self.index = {node.id: i for i, node in enumerate(self.nodes)}
        self.child_of_safety = {
            n.index: self.index[self.nodes[n.index].children[0].id]
            for n in self.table
            if n.is_safety and self.nodes[n.index].children
        }
        self.capture = _Capture({id(node): i for i, node in enumerate(self.nodes)})
        self.pose = pose
        self.speech = speech
        self.contacts = contacts
        self._speech_seen = 0
        self._contacts_seen = 0
        # per blackboard key: [the object last copied, whether it is deeply frozen, its JSON
        # copy as last seen, the memo of that copy (``Copier``)]
        self._board: dict[str, list[Any]] = {}
        self._safety_nodes = frozenset(self.child_of_safety)
        self._safety_active: set[int] = set()  # the safety decorators on at the last tick
        self._last_odom: OdometryData | None = None
        self._last_effort: ControlEffort | None = None
        self.initial_statuses = tuple(n.status for n in self.nodes)
        self.initial_feedback = tuple(n.feedback_message for n in self.nodes)
        self.initial_blackboard = self.board_changes()[0]
        # every node's status and feedback at the end of the last tick, and the nodes ticked
        # in it (``record``: which nodes to read again)
        self._end_statuses: list[Status] = list(self.initial_statuses)
        self._end_feedback: list[str] = list(self.initial_feedback)
        self._last_seen: frozenset[int] = frozenset()
        # every node's status and feedback during the last tick (as its record holds them),
        # updated in place: what ``changes`` compares with
        self._during_s: list[Status] = list(self.initial_statuses)
        self._during_f: list[str] = list(self.initial_feedback)
        # the nodes whose ``stop`` ran since the last record (``_watch_stops``)
        self._stopped: set[int] = set()
        self.full_read = full_read
        if not full_read:
            _watch_stops(self.nodes, self._stopped)

    def attach(self, tree: py_trees.trees.BehaviourTree) -> None:
        tree.add_visitor(self.capture)

    def from_info(self, info: TickInfo) -> TickRecord:
        """The record of the tick ``info`` describes (call it right after the tick)."""
        return self.record(**self._inputs(info))

    def changes_from_info(self, info: TickInfo) -> TickChanges:
        """``changes`` of the tick ``info`` describes (call it right after the tick)."""
        return self.changes(**self._inputs(info))

    def _inputs(self, info: TickInfo) -> dict[str, Any]:
        snap = info.snapshot
        odom = snap.odometry if snap.odometry is not self._last_odom else None
        effort = snap.effort if snap.effort is not self._last_effort else None
        self._last_odom, self._last_effort = snap.odometry, snap.effort
        return {
            "tick": info.tick,
            "time": info.time,
            "laser": snap.laser if snap.new_laser else None,
            "odometry": odom,
            "effort": effort,
            "command": info.command,
        }

    def record(
        self,
        *,
        tick: int,
        time: float,
        laser: LaserData | None,
        odometry: OdometryData | None,
        effort: ControlEffort | None,
        command: Command,
    ) -> TickRecord:
        """The record of the tick just ended, from the visitor's capture and the tree now."""
        ch = self.changes(
            tick=tick, time=time, laser=laser, odometry=odometry, effort=effort, command=command
        )
        return TickRecord(
            tick=ch.tick,
            time=ch.time,
            ticked=ch.ticked,
            statuses=tuple(self._during_s),
            feedback=tuple(self._during_f),
            ended=ch.ended,
            blackboard=ch.blackboard,
            removed=ch.removed,
            laser=ch.laser,
            odometry=ch.odometry,
            effort=ch.effort,
            command=ch.command,
            pose=ch.pose,
            events=ch.events,
            changed_nodes=ch.changed_nodes,
        )

    def changes(
        self,
        *,
        tick: int,
        time: float,
        laser: LaserData | None,
        odometry: OdometryData | None,
        effort: ControlEffort | None,
        command: Command,
    ) -> TickChanges:
        """The tick just ended as changes against the one before (what ``record`` holds in
        full: its statuses and feedback are this recorder's ``_during_s``/``_during_f`` after
        the call), from the visitor's capture and the tree now."""
        seen = self.capture.seen
        end_s, end_f = self._end_statuses, self._end_feedback
        # every node's end of tick status and feedback: the ticked and stopped ones read again
        # (the loops in C: ``deque(maxlen=0)`` runs a map for its stores)
        touched = self._touched(seen)
        maybe: Sequence[int]
        nodes = self.nodes
        if touched is None:
            end_s[:] = map(_STATUS_OF, nodes)
            end_f[:] = map(_FEEDBACK_OF, nodes)
            maybe = range(len(nodes))
            changed_nodes = None
        else:
            order = list(touched)
            now = list(map(nodes.__getitem__, order))
            _drain(map(end_s.__setitem__, order, map(_STATUS_OF, now)))
            _drain(map(end_f.__setitem__, order, map(_FEEDBACK_OF, now)))
            # (a node ticked last tick but not now may have been logged as at its visit)
            changed_nodes = maybe = tuple(sorted(touched.union(self._last_seen)))
        self._last_seen = frozenset(seen)
        # during the tick: a ticked node as at its visit, any other as at the end
        during_s, during_f = end_s.copy(), end_f.copy()
        ended: dict[int, Status] = {}
        for i, (status, message) in seen.items():
            st = during_s[i]
            if st is not status:
                ended[i] = st
                during_s[i] = status
            during_f[i] = message
        last_s, last_f = self._during_s, self._during_f
        self._during_s, self._during_f = during_s, during_f
        # against the last record: only the nodes that may differ (every other node's status
        # and feedback are as they were), compared in C
        s_changes = list(
            compress(
                maybe,
                map(
                    operator.is_not,
                    map(during_s.__getitem__, maybe),
                    map(last_s.__getitem__, maybe),
                ),
            )
        )
        f_changes = list(
            compress(
                maybe,
                map(operator.ne, map(during_f.__getitem__, maybe), map(last_f.__getitem__, maybe)),
            )
        )
        changed, removed = self.board_changes()
        events: list[dict[str, Any]] = []
        if keys.PHASE in changed:
            events.append({"kind": "phase", "phase": changed[keys.PHASE]})
        # a safety decorator is on when ticked, RUNNING, without ticking its child: only those
        # ticked or on at the last tick can change
        candidates = self._safety_nodes & seen.keys()
        if self._safety_active:
            candidates |= self._safety_active
        for i in sorted(candidates):
            on = i in seen and self.child_of_safety[i] not in seen and seen[i][0] == Status.RUNNING
            if on != (i in self._safety_active):
                if on:
                    self._safety_active.add(i)
                else:
                    self._safety_active.discard(i)
                message = seen[i][1] if on else ""
                events.append({"kind": "safety", "node": i, "active": on, "message": message})
        if self.speech is not None:
            lines = self.speech()
            for t, text in lines[self._speech_seen :]:
                events.append({"kind": "speech", "time": float(t), "text": str(text)})
            self._speech_seen = len(lines)
        if self.contacts is not None:
            contacts = self.contacts()
            for c in contacts[self._contacts_seen :]:
                events.append(
                    {
                        "kind": "contact",
                        "time": float(getattr(c, "time", time)),
                        "x": float(getattr(c, "x", math.nan)),
                        "y": float(getattr(c, "y", math.nan)),
                        "label": str(getattr(c, "label", "")),
                        "parking": bool(getattr(c, "parking", False)),
                    }
                )
            self._contacts_seen = len(contacts)
        pose = None
        p = self.pose() if self.pose is not None else None
        if p is not None:
            pose = (float(p[0]), float(p[1]), float(p[2]))
        return TickChanges(
            tick=tick,
            time=float(time),
            ticked=tuple(seen),
            statuses=s_changes,
            feedback=f_changes,
            ended=ended,
            blackboard=changed,
            removed=removed,
            laser=laser,
            odometry=odometry,
            effort=effort,
            command=command,
            pose=pose,
            events=tuple(events),
            changed_nodes=changed_nodes,
        )

    def _touched(self, seen: Mapping[int, Any]) -> set[int] | None:
        """The nodes whose status or feedback may have changed in the tick just ended (None:
        read them all, ``full_read``).

        py_trees changes a node's status and feedback only in its tick (then the visitor saw
        it) or in its ``stop`` (a composite stopping its children, a decorator its child, a
        node itself as it ends, the runner the root): the ticked nodes and those whose
        ``stop`` ran since the last record (``_watch_stops``), whatever they were before;
        every other node keeps what it had (``tests/pico_bt/review/test_runlog_sparse.py``
        checks this against reading every node, on the bundled missions)."""
        if self.full_read:
            return None
        touched = self._stopped.union(seen)
        self._stopped.clear()
        return touched

    def board_changes(self) -> tuple[dict[str, Any], tuple[str, ...]]:
        """Blackboard keys changed (JSON copies) and removed since the last call.

        A key still holding the same deeply frozen object is not looked at; any other is
        copied again, reusing the unchanged parts of its last copy (``Copier``), and
        compared with it (``==``, as before: a value replaced by an equal one of another
        type, 1 by 1.0 or 0.0 by -0.0, is no change)."""
        storage = py_trees.blackboard.Blackboard.storage
        board = self._board
        changed: dict[str, Any] = {}
        present = 0
        for key, value in storage.items():
            state = board.get(key)
            if state is None:
                if key in SKIPPED_KEYS:
                    continue
                copier = Copier()
                copy, is_frozen = copier.copy(value, 0)
                board[key] = [value, is_frozen, copy, copier.new]
                changed[key] = copy
                present += 1
                continue
            present += 1
            last_value = state[0]
            if last_value is value:
                if state[1]:
                    continue
                # the same array, list, dict or object: unchanged if its memo entry holds
                hit = state[3].get(id(value))
                if (
                    hit is not None
                    and hit[0] is value
                    and hit[1] == 0
                    and hit[3] is not None
                    and _still(hit[3], value)
                ):
                    continue
            elif type(value) is type(last_value):
                # two kinds of value a key gets anew every tick, copied the same as the last:
                # a new object of a type logged by its name alone (the localiser's lines)...
                if state[1] and copied_by_type(type(value)):
                    state[0] = value
                    continue
                # ... and a new empty list (the speech queue), as ``Copier`` would note it
                if type(value) is list and not value and state[2] == []:
                    state[0], state[1] = value, False
                    state[3] = {id(value): (value, 0, state[2], ("s", ()))}
                    continue
                # ... and a new frozen object replacing a deeply frozen one of its type (a
                # world model whose pose moved): only the fields that are other objects
                # copied again, the rest are the last copy's (``_fields_changed``)
                if state[1]:
                    shape = frozen_fields(type(value))
                    if shape is not None:
                        self._fields_changed(key, state, value, shape, changed)
                        continue
            copier = Copier(state[3])
            copy, is_frozen = copier.copy(value, 0)
            state[0], state[1] = value, is_frozen
            last = state[2]
            if last is copy:  # the whole copy reused: unchanged, and so is its memo
                continue
            state[3] = copier.new
            if last != copy:
                state[2] = copy
                changed[key] = copy
        removed: tuple[str, ...] = ()
        if present != len(board):
            removed = tuple(k for k in board if k not in storage)
            for k in removed:
                del board[k]
        return changed, removed

    @staticmethod
    def _fields_changed(
        key: str,
        state: list[Any],
        value: Any,
        shape: tuple[tuple[str, ...], Callable[[Any], tuple[Any, ...]]],
        changed: dict[str, Any],
    ) -> None:
        """``board_changes`` for ``value``, a frozen object of the type of ``state``'s last
        value, which was deeply frozen: a field holding the same object as the last value's
        holds a deeply frozen one, whose copy is the last copy's entry; the others are copied
        (``Copier``, reusing the last copy's memo; a plain float, int, str, bool or None
        inline, as ``Copier.copy`` copies it: a command's or a pose's new numbers a tick). The same copy as copying it whole,
        compared with the last as ``==`` would be, entry by entry."""
        names, getter = shape
        new, old = getter(value), getter(state[0])
        state[0] = value
        moved = list(compress(range(len(names)), map(operator.is_not, new, old)))
        if not moved:
            return  # every field the same deeply frozen object: the same copy
        last = state[2]
        out = dict(last)
        copier = Copier(state[3])
        frozen, differs = True, False
        for j in moved:
            v = new[j]
            tv = type(v)  # (the common atoms inline: the same copy as ``Copier.copy`` gives)
            if tv is float:
                copy = v if _isfinite(v) else json_float(v)
            elif tv is int or (tv is str and len(v) <= MAX_TEXT) or v is None or tv is bool:
                copy = v
            else:
                copy, is_frozen = copier.copy(v, 1)
                frozen = frozen and is_frozen
            name = names[j]
            before = out[name]
            if copy is not before and copy != before:
                differs = True
            out[name] = copy
        state[1] = frozen
        # (the memo of the fields copied: the others, deeply frozen, are not looked up while
        # this path holds; a whole copy after it copies them anew, to the same copy)
        state[3] = copier.new
        if differs:
            state[2] = out
            changed[key] = out
