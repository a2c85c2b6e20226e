"""Stepping through a run log in the terminal (``pico-bt replay LOG``).

``Stepper`` shows one tick — the tree with its nodes' statuses (drawn like
``py_trees.display.unicode_tree``, from the log; compact by default: only the nodes ticked
this tick or changed since the previous one, with their ancestors, so a 370-node tree takes
a few dozen lines; ``tree`` toggles the whole tree), the blackboard changes, inputs, events,
the true and odometry poses and the command sent — and moves through the run on commands
read from any line stream, so a test scripts it with a list of strings. The commands are
in ``HELP``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from typing import Any, TextIO

from py_trees.common import Status

from pico_bt.review.runlog import NodeInfo, RunLog, TickRecord

STATUS_MARK: dict[Status, str] = {
    Status.SUCCESS: "✓",
    Status.FAILURE: "✕",
    Status.RUNNING: "*",
    Status.INVALID: "-",
}
COMPOSITE_MARK = {"Sequence": ("{-}", "[-]"), "Selector": ("{o}", "[o]")}
PARALLEL_MARK = "/_/"
DECORATOR_MARK = "-^-"
LEAF_MARK = "-->"
INDENT = "    "
VALUE_WIDTH = 110  # characters of a blackboard value shown on one line
FEEDBACK_WIDTH = 90  # characters of a feedback message shown in the tree
PROMPT = "replay> "

HELP = """\
  n [K], Enter   next tick (K ticks)
  p [K]          previous tick (K ticks)
  g N, N         go to tick N (g -1: the last)
  s NODE         run to the next status change of NODE (name, path, a unique part of one,
                 or #i for node index i)
  k KEY          run to the next change of blackboard key KEY
  f TEXT         run to the next tick with TEXT in a feedback message
  bb             the whole blackboard at this tick
  tree           toggle the whole tree / only the nodes ticked or changed (the default)
  nodes          the node table
  h, ?           this help
  q              quit (also the end of the input)"""


def node_mark(node: NodeInfo) -> str:
    """The py_trees unicode-tree symbol of a node."""
    if node.kind == "composite":
        if node.type in COMPOSITE_MARK:
            with_memory, without = COMPOSITE_MARK[node.type]
            return with_memory if node.memory else without
        if node.type == "Parallel":
            return PARALLEL_MARK
        return "[?]"
    if node.kind == "decorator":
        return DECORATOR_MARK
    return LEAF_MARK


def _number(x: float) -> str:
    if not math.isfinite(x):
        return str(x)
    if x == int(x) and abs(x) < 1e9:
        return str(int(x))
    return f"{x:.4g}"


def format_value(value: Any, width: int = VALUE_WIDTH) -> str:
    """A blackboard value's JSON copy as one short line: ``Type(a=1, b=[1, 2])``."""
    text = _format(value)
    return text if len(text) <= width else text[: width - 1] + "…"


def _format(v: Any) -> str:
    if isinstance(v, float):
        return _number(v)
    if isinstance(v, str):
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(_format(x) for x in v) + "]"
    if isinstance(v, dict):
        if "__repr__" in v:
            return str(v["__repr__"])
        if "__ndarray__" in v:
            return f"array{tuple(v['__ndarray__'])} {v.get('dtype', '')} #{v.get('digest', '')}"
        if "__len__" in v and "head" in v:
            return f"[{', '.join(_format(x) for x in v['head'])}, … ({v['__len__']} items)]"
        name = v.get("__type__")
        items = ", ".join(f"{k}={_format(x)}" for k, x in v.items() if k != "__type__")
        return f"{name}({items})" if name else "{" + items + "}"
    return repr(v)


def _yaw(a: float) -> str:
    """Degrees in (-180, 180]."""
    d = math.degrees(math.atan2(math.sin(a), math.cos(a)))
    return f"{d:+.1f}°"


def odometry_in_world(
    start: tuple[float, float, float] | None, x: float, y: float, a: float
) -> tuple[float, float, float]:
    """Odometry starts at (0, 0, 0) at the start pose: compose it with the start."""
    if start is None:
        return x, y, a
    sx, sy, syaw = start
    c, s = math.cos(syaw), math.sin(syaw)
    return sx + c * x - s * y, sy + s * x + c * y, syaw + a


class Stepper:
    """Steps through a ``RunLog`` on commands; writes every view to ``out``."""

    def __init__(
        self, log: RunLog, out: TextIO, *, width: int = VALUE_WIDTH, full_tree: bool = False
    ) -> None:
        self.log = log
        self.out = out
        self.width = width
        self.full_tree = full_tree
        self.pos = 0
        self.children: dict[int | None, list[int]] = {}
        for n in log.nodes:
            self.children.setdefault(n.parent, []).append(n.index)
        self.commands: dict[str, Callable[[str], None]] = {
            "n": self._next,
            "next": self._next,
            "p": self._prev,
            "prev": self._prev,
            "g": self._goto,
            "goto": self._goto,
            "s": self._status,
            "status": self._status,
            "k": self._key,
            "key": self._key,
            "f": self._find,
            "find": self._find,
            "bb": self._board,
            "tree": self._toggle_tree,
            "nodes": self._nodes,
            "h": self._help,
            "help": self._help,
            "?": self._help,
        }

    # --- driving -----------------------------------------------------------------------

    def run(self, lines: Iterable[str], *, prompt: bool = False) -> None:
        """Show the current tick, then execute each line until ``q`` or the end."""
        self.show()
        for line in lines:
            if prompt:
                self.out.write(PROMPT)
            if not self.execute(line):
                break

    def execute(self, line: str) -> bool:
        """Run one command; False when it is ``q``."""
        text = line.strip()
        word, _, arg = text.partition(" ")
        arg = arg.strip()
        if word in ("q", "quit", "exit"):
            return False
        if not word:
            self._next("")
            return True
        if word.lstrip("-").isdigit():
            self._goto(word)
            return True
        action = self.commands.get(word)
        if action is None:
            self.say(f"unknown command {word!r}; h for help")
        else:
            action(arg)
        return True

    def say(self, text: str) -> None:
        self.out.write(text + "\n")

    def show(self, pos: int | None = None) -> None:
        self.out.write(self.view(self.pos if pos is None else pos))

    def move(self, pos: int) -> None:
        if not self.log.ticks:
            self.say("the log has no ticks")
            return
        self.pos = max(0, min(len(self.log.ticks) - 1, pos))
        self.show()

    # --- commands ----------------------------------------------------------------------

    def _count(self, arg: str) -> int | None:
        if not arg:
            return 1
        try:
            return int(arg)
        except ValueError:
            self.say(f"not a number: {arg!r}")
            return None

    def _next(self, arg: str) -> None:
        k = self._count(arg)
        if k is not None:
            if self.pos + k >= len(self.log.ticks):
                self.say("(the last tick)")
            self.move(self.pos + k)

    def _prev(self, arg: str) -> None:
        k = self._count(arg)
        if k is not None:
            if self.pos - k < 0:
                self.say("(the first tick)")
            self.move(self.pos - k)

    def _goto(self, arg: str) -> None:
        try:
            tick = int(arg)
        except ValueError:
            self.say(f"go to which tick? {arg!r} is not a number")
            return
        ticks = self.log.ticks
        if not ticks:
            self.say("the log has no ticks")
            return
        if tick < 0:
            tick = ticks[-1].tick + 1 + tick
        try:
            self.move(self.log.position(tick))
        except KeyError:
            self.say(f"no tick {tick}: the log holds ticks {ticks[0].tick}..{ticks[-1].tick}")

    def find_node(self, ref: str) -> NodeInfo | None:
        """A node by ``#index``, exact path, exact name, or a unique part of one."""
        nodes = self.log.nodes
        if ref.startswith("#") and ref[1:].isdigit() and int(ref[1:]) < len(nodes):
            return nodes[int(ref[1:])]
        for test in (
            lambda n: n.path == ref,
            lambda n: n.name == ref,
            lambda n: n.name.lower() == ref.lower(),
        ):
            hits = [n for n in nodes if test(n)]
            if len(hits) == 1:
                return hits[0]
            if len(hits) > 1:
                break
        hits = [n for n in nodes if ref.lower() in n.path.lower()]
        if len(hits) == 1:
            return hits[0]
        if not hits:
            self.say(f"no node matches {ref!r} (nodes: list them)")
        else:
            self.say(f"{ref!r} matches {len(hits)} nodes; say which by #index:")
            for n in hits[:20]:
                self.say(f"  #{n.index} {n.path}")
        return None

    def _status(self, arg: str) -> None:
        if not arg:
            self.say("s NODE: run to the next status change of NODE")
            return
        node = self.find_node(arg)
        if node is None:
            return
        ticks = self.log.ticks
        now = ticks[self.pos].statuses[node.index]
        for pos in range(self.pos + 1, len(ticks)):
            new = ticks[pos].statuses[node.index]
            if new != now:
                self.say(f"{node.name}: {now.name} -> {new.name}")
                self.move(pos)
                return
        self.say(f"{node.name} stays {now.name} to the end of the log")

    def _key(self, arg: str) -> None:
        if not arg:
            self.say("k KEY: run to the next change of blackboard key KEY")
            return
        key = arg if arg.startswith("/") else "/" + arg
        ticks = self.log.ticks
        for pos in range(self.pos + 1, len(ticks)):
            rec = ticks[pos]
            if key in rec.blackboard or key in rec.removed:
                self.move(pos)
                return
        known = sorted({k for r in ticks for k in r.blackboard})
        if key not in known:
            self.say(f"no key {key} changes in this log (keys: {', '.join(known)})")
        else:
            self.say(f"{key} does not change after tick {ticks[self.pos].tick}")

    def _find(self, arg: str) -> None:
        if not arg:
            self.say("f TEXT: run to the next tick with TEXT in a feedback message")
            return
        needle = arg.lower()
        ticks = self.log.ticks
        for pos in range(self.pos + 1, len(ticks)):
            for i, text in enumerate(ticks[pos].feedback):
                if needle in text.lower():
                    self.say(f"found in {self.log.nodes[i].name}: {text}")
                    self.move(pos)
                    return
        self.say(f"{arg!r} is in no feedback message after tick {ticks[self.pos].tick}")

    def _board(self, _: str) -> None:
        board = self.log.blackboard_at(self.pos)
        self.say(f"blackboard after tick {self.log.ticks[self.pos].tick}:")
        for key in sorted(board):
            self.say(f"  {key} = {format_value(board[key], self.width)}")

    def _toggle_tree(self, _: str) -> None:
        self.full_tree = not self.full_tree
        self.say("tree: " + ("every node" if self.full_tree else "ticked or changed nodes only"))
        self.show()

    def _nodes(self, _: str) -> None:
        for n in self.log.nodes:
            self.say(f"  #{n.index:<3} {n.kind:<10} {n.type:<24} {n.path}")

    def _help(self, _: str) -> None:
        self.say(HELP)

    # --- the view ----------------------------------------------------------------------

    def shown_nodes(self, rec: TickRecord, before: TickRecord | None) -> set[int] | None:
        """The nodes the compact tree shows: ticked this tick, or whose status or feedback
        changed since ``before``, and their ancestors (None: all of them)."""
        if self.full_tree:
            return None
        keep = set(rec.ticked) | set(rec.ended)
        if before is None:
            keep |= {i for i, st in enumerate(rec.statuses) if st != Status.INVALID}
        else:
            keep |= {
                i
                for i in range(len(rec.statuses))
                if rec.statuses[i] != before.statuses[i] or rec.feedback[i] != before.feedback[i]
            }
        for i in list(keep):
            parent = self.log.nodes[i].parent
            while parent is not None and parent not in keep:
                keep.add(parent)
                parent = self.log.nodes[parent].parent
        return keep

    def tree_lines(self, rec: TickRecord, shown: set[int] | None = None) -> list[str]:
        """The tree, one node a line: ``[ticked status]`` or ``(status kept)``; only the
        nodes in ``shown`` when given, with a count of the ones left out."""
        ticked = set(rec.ticked)
        lines: list[str] = []

        def walk(i: int, depth: int) -> None:
            if shown is not None and i not in shown:
                return
            node = self.log.nodes[i]
            mark = STATUS_MARK[rec.statuses[i]]
            state = f"[{mark}]" if i in ticked else f"({mark})"
            ended = rec.ended.get(i)
            if ended is not None:
                state += f"→{STATUS_MARK[ended]}"
            feedback = rec.feedback[i]
            if len(feedback) > FEEDBACK_WIDTH:
                feedback = feedback[: FEEDBACK_WIDTH - 1] + "…"
            text = f"{INDENT * depth}{node_mark(node)} {node.name} {state}"
            lines.append(f"{text} -- {feedback}" if feedback else text)
            for c in self.children.get(i, []):
                walk(c, depth + 1)

        for r in self.children.get(None, []):
            walk(r, 0)
        hidden = len(self.log.nodes) - (len(shown) if shown is not None else len(self.log.nodes))
        if hidden:
            lines.append(f"({hidden} nodes not ticked and unchanged are not shown; 'tree': all)")
        return lines

    def view(self, pos: int) -> str:
        """The whole view of the tick at list position ``pos``."""
        log = self.log
        if not log.ticks:
            return "the log has no ticks\n"
        rec = log.ticks[pos]
        last = log.ticks[-1].tick
        board = log.blackboard_at(pos)
        phase = board.get("/phase") or "-"
        out = [
            f"── tick {rec.tick} of {log.ticks[0].tick}..{last} · t = {rec.time:.2f} s · "
            f"phase: {phase} ──"
        ]
        if rec.pose is not None:
            x, y, a = rec.pose
            out.append(f"pose     true x={x:+.3f} y={y:+.3f} yaw={_yaw(a)}")
        odom = log.last_odometry(pos)
        if odom is not None:
            x, y, a = odometry_in_world(log.header.start, odom.x, odom.y, odom.a)
            out.append(f"         odometry x={x:+.3f} y={y:+.3f} yaw={_yaw(a)}")
        c = rec.command
        rev = "  (blind reverse)" if c.blind_reverse else ""
        out.append(f"command  vx={c.vx:+.3f} vy={c.vy:+.3f} m/s  va={c.va:+.3f} rad/s{rev}")
        new = [
            name
            for name, msg in (
                ("scan", rec.laser),
                ("odometry", rec.odometry),
                ("effort", rec.effort),
            )
            if msg is not None
        ]
        out.append(f"inputs   new: {', '.join(new) if new else 'none'}")
        for ev in rec.events:
            out.append(f"event    {self._event(ev)}")
        out.append("tree     [x] ticked this tick, (x) not ticked; ✓ success ✕ failure * running")
        before = log.ticks[pos - 1] if pos > 0 else None
        out.extend("  " + line for line in self.tree_lines(rec, self.shown_nodes(rec, before)))
        if rec.blackboard or rec.removed:
            out.append("blackboard changes")
            for key in sorted(rec.blackboard):
                out.append(f"  {key} = {format_value(rec.blackboard[key], self.width)}")
            for key in rec.removed:
                out.append(f"  {key} removed")
        else:
            out.append("blackboard unchanged")
        return "\n".join(out) + "\n"

    def _event(self, ev: dict[str, Any]) -> str:
        kind = ev.get("kind")
        if kind == "safety":
            node = self.log.nodes[int(ev["node"])].name
            state = "took over" if ev.get("active") else "released"
            message = f": {ev['message']}" if ev.get("message") else ""
            return f"safety {node} {state}{message}"
        if kind == "phase":
            return f"phase -> {ev.get('phase')}"
        if kind == "speech":
            return f'said "{ev.get("text")}"'
        if kind == "contact":
            where = "parking wall" if ev.get("parking") else ev.get("label")
            return f"contact with {where} at ({ev.get('x', 0.0):.2f}, {ev.get('y', 0.0):.2f})"
        return str(ev)
