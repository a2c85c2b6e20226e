"""What the escape behaviours know of exit candidates: ``ExitEstimate``, one exit as seen
so far (odometry frame), and ``ExitMemory`` (``/exit_memory``), the candidates tried and
what befell them (``ExitRecord``), with the rule by which a given-up one is known again
where the odometry's drift has moved it (``ExitMemory.seen_again``)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from pico_bt.core import keys
from pico_bt.core.frozen import frozen_array
from pico_bt.core.io import FloatArray
from pico_bt.perception.openings import DepthVerdict

# m: two sightings of an exit this close (centres, odometry frame) are the same exit; wider
# than a sighting's error (a few cm) and the odometry drift over a run (~0.1 m), narrower
# than the 0.5 m an exit is wide.
SAME_EXIT_M = 0.4
# m: a re-detection whose width differs more than this from the estimate's is another gap
# beside it (the exit and the wall stub to a corner, seen as one wider gap where the far jamb
# hides), not the exit seen again: it neither moves the estimate nor votes on its depth.
# A sighting's width is good to a few cm face on, ~0.1 m obliquely.
SAME_WIDTH_M = 0.2


@dataclass(frozen=True, eq=False)
class ExitEstimate:
    """An exit in the odometry frame (m), with the time it was last seen (s); its arrays are
    read-only.

    ``depth`` (m) is the most its beams were seen to reach beyond its jambs, ``verdict``
    what that says (``DepthVerdict``: once DEEP it stays so), ``shallow`` the face-on
    sightings that found it a recess and ``open`` those that did not."""

    first: FloatArray
    second: FloatArray
    centre: FloatArray
    normal: FloatArray  # unit, out through the gap
    width: float
    seen_at: float
    sightings: int = 1
    depth: float = 0.0
    verdict: DepthVerdict = DepthVerdict.UNKNOWN
    shallow: int = 0
    open: int = 0
    weight: float = 0.0  # the sightings' summed weights (sighting_weight); 0: unweighted

    def __post_init__(self) -> None:
        # its arrays read-only (``frozen_array``: a copy unless read-only already), so the
        # estimate cannot change in place: a new sighting makes a new estimate, and the run
        # log skips one it has met before
        for name in ("first", "second", "centre", "normal"):
            object.__setattr__(self, name, frozen_array(getattr(self, name)))


# m: a sighting's weight is 1 / max(range, this)^2: its error grows with its range (the jambs'
# ends resolved to a beam step and the range noise, both times the range, and the odometry's
# drift since it was taken, which the near sightings taken last carry least), so the
# estimate is an inverse-variance mean dominated by what was seen nearest; nearer than this
# the gap fills the view and its jambs are seen at the field's edges, no better.
SIGHTING_RANGE_FLOOR = 0.5


def sighting_weight(centre: FloatArray) -> float:
    """The weight of a sighting whose centre lies at ``centre`` (robot frame, m)."""
    return 1.0 / max(float(np.hypot(*centre)), SIGHTING_RANGE_FLOOR) ** 2


# m/s: how fast a given-up exit may seem to move in the odometry frame while it is out of
# view: the odometry's heading errs with every turn (the realistic profile: rotation gain
# errors up to 3 %, the search turning ~0.4 rad/s on average) and drifts 0.01 rad/m driven,
# which shifts a gap 1-4 m away by a few cm per second (course seed 1742: a refused gap
# re-seen 0.5-1 m off after each 40 s round of the room, and driven to again and again).
GIVEN_UP_DRIFT = 0.03
# m: ... up to this far off: more is another gap, or the odometry lost beyond telling.
GIVEN_UP_REACH = 1.5
# rad: a sighting whose gap line is turned from a given-up one's by more than this is another
# gap, however near: a gap's line is measured to a few degrees, ~10 obliquely (course seed
# 10947: the gap between a block and the exit's jamb, refused, faces 90 deg from the exit
# beside it, which it claimed once 8 s out of view had grown its reach to 0.64 m, and the
# exit was passed over to the time limit) ...
GIVEN_UP_TURN = math.radians(30.0)
# rad/s: ... and more as the odometry's heading drifts while it is out of view (the realistic
# profile: up to 0.7 deg/s in a short run of turning, 0.5 deg/s over a 300 s one).
GIVEN_UP_TURN_DRIFT = math.radians(1.0)


@dataclass(frozen=True)
class ExitRecord:
    """What befell one exit candidate: its centre (odometry frame, m), how often a move to
    or through it failed, whether it was given up, and the last failure's reason; its
    ``width`` (m; 0: not known), when it was last placed (``seen_at``, s) and the normal of
    its gap's line then (``normal``, odometry frame; None: not known)."""

    centre: tuple[float, float]
    failures: int
    given_up: bool
    reason: keys.FailureReason
    width: float = 0.0
    seen_at: float = 0.0
    normal: tuple[float, float] | None = None  # unit, out through the gap; None: not known

    def faces_as(self, normal: FloatArray, now: float) -> bool:
        """Whether a sighting whose gap has ``normal`` (odometry frame) at time ``now`` lies
        along this record's line: within ``GIVEN_UP_TURN``, grown by the heading's drift
        since it was placed (``GIVEN_UP_TURN_DRIFT``); True when its line is not known."""
        if self.normal is None:
            return True
        turn = GIVEN_UP_TURN + GIVEN_UP_TURN_DRIFT * max(now - self.seen_at, 0.0)
        if turn >= math.pi / 2:
            return True
        along = abs(self.normal[0] * float(normal[0]) + self.normal[1] * float(normal[1]))
        return along >= math.cos(turn)

    def reach(self, now: float) -> float:
        """How far (m) from ``centre`` a sighting of this exit may lie at time ``now``: the
        odometry's drift since it was placed (``GIVEN_UP_DRIFT``); ``SAME_EXIT_M`` when its
        width is not known."""
        if self.width <= 0.0:
            return SAME_EXIT_M
        grown = SAME_EXIT_M + GIVEN_UP_DRIFT * max(now - self.seen_at, 0.0)
        return min(grown, GIVEN_UP_REACH)


@dataclass(frozen=True)
class ExitMemory:
    """The exit candidates tried so far (``/exit_memory``)."""

    records: tuple[ExitRecord, ...] = ()

    def find(self, centre: FloatArray) -> ExitRecord | None:
        for rec in self.records:
            if math.dist(rec.centre, (float(centre[0]), float(centre[1]))) <= SAME_EXIT_M:
                return rec
        return None

    def given_up(self, centre: FloatArray) -> bool:
        rec = self.find(centre)
        return rec is not None and rec.given_up

    def with_failure(
        self,
        centre: FloatArray,
        reason: keys.FailureReason,
        give_up: bool,
        width: float = 0.0,
        now: float = 0.0,
        normal: FloatArray | None = None,
    ) -> tuple[ExitMemory, ExitRecord]:
        old = self.find(centre)
        failures = (old.failures if old is not None else 0) + 1
        c = (float(centre[0]), float(centre[1]))
        n = None if normal is None else (float(normal[0]), float(normal[1]))
        rec = ExitRecord(c, failures, give_up, reason, width, now, n)
        rest = tuple(r for r in self.records if r is not old)
        return ExitMemory((*rest, rec)), rec

    def seen_again(self, seen: list[ExitEstimate], now: float) -> tuple[ExitMemory, list[bool]]:
        """Which of one scan's sightings (odometry frame) are given-up exits seen again, and
        the memory with each such record moved onto its sighting (placed anew at ``now``),
        so it follows the odometry's drift while in view. A given-up record claims at most
        one sighting: the nearest as wide (``SAME_WIDTH_M``) and along its line
        (``ExitRecord.faces_as``) within its ``reach``, so a refused gap in view never hides
        another gap beside it; others are matched as ``given_up`` matches them
        (``SAME_EXIT_M``)."""
        claimed = [False] * len(seen)
        records = list(self.records)
        for i, rec in enumerate(records):
            if not rec.given_up:
                continue
            reach = rec.reach(now)
            best, best_d = -1, math.inf
            for j, est in enumerate(seen):
                d = math.dist(rec.centre, (float(est.centre[0]), float(est.centre[1])))
                wide_alike = rec.width <= 0.0 or abs(est.width - rec.width) <= SAME_WIDTH_M
                alike = wide_alike and rec.faces_as(est.normal, now)
                if not claimed[j] and alike and d <= reach and d < best_d:
                    best, best_d = j, d
            if best < 0:
                continue
            claimed[best] = True
            if rec.width > 0.0:
                c, n = seen[best].centre, seen[best].normal
                records[i] = replace(
                    rec,
                    centre=(float(c[0]), float(c[1])),
                    seen_at=now,
                    normal=None if rec.normal is None else (float(n[0]), float(n[1])),
                )
        return ExitMemory(tuple(records)), claimed


# A narrower gap seen behind a gap's line and within its span is the exit the wider one was
# drawn in front of: a cabinet's front face beside the exit, extrapolated across to the side
# wall, makes a gap 0.4 m before the wall that holds the exit (course seed 1879, rotated: a
# 1.55 m "gap" across a 0.67 m exit beside a cabinet, whose centre led 0.2 m off the exit's
# axis into its jamb, three times each round). Behind by more than a sighting's error (a few
# cm), less than a cabinet is deep (the course's are up to ~0.6 m); within the span with
# ``NESTED_SLACK`` to spare; facing the same way within ``NESTED_TURN``.
NESTED_BEHIND_MIN = 0.15  # m
NESTED_BEHIND_MAX = 1.0  # m
NESTED_SLACK = 0.1  # m
NESTED_TURN = math.radians(30.0)


def nested_in(outer: ExitEstimate, inner: ExitEstimate) -> bool:
    """Whether ``inner`` (odometry frame, as ``outer``) is a narrower gap behind ``outer``'s
    line and within its span: the exit ``outer`` was seen across the front of."""
    if inner.width >= outer.width - SAME_WIDTH_M:
        return False
    if float(inner.normal @ outer.normal) < math.cos(NESTED_TURN):
        return False
    d = inner.centre - outer.centre
    behind = float(d @ outer.normal)
    lateral = abs(float(d[0] * -outer.normal[1] + d[1] * outer.normal[0]))
    within = lateral + inner.width / 2 <= outer.width / 2 + NESTED_SLACK
    return NESTED_BEHIND_MIN <= behind <= NESTED_BEHIND_MAX and within
