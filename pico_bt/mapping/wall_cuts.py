"""Doorway candidates from the occupancy grid and the wall lines: the *cuts* of
``pico_bt.mapping.regions``.

Every mapped wall line that runs along the building's axes (``axis``, within
``AXIS_TOLERANCE``; slanted clutter never cuts), taken only where the grid holds it as wall
(``wall_pieces``), is followed past each of its ends over free cells: when an occupied cell
lies ahead within ``CUT_RANGE`` (and not right at the end: that is a corner; nor through a
wall across the line's end, a T: that is the room behind), the stretch to it is a cut. A
wall across the line ahead ends a cut only off a line as long as a hallway's side; a door's
far jamb, which goes on along the line, ends one off any line. Wall past the line's end
(``WALL_RUN_ON``: the rest of a wall the line was not fitted to, a thick corner turning
away from the floor) is passed over when the floor the trace then comes out on is the
floor beside the line's end (``_opens_beside``): the opening begins there. Off a piece of
the measured hallway's side the trace goes on past each opening's far end to the next
(``SIDE_OPENINGS``): every opening along the hallway's side is a doorway or a bay's open
side, though no line was fitted along the side between them (bays side by side).

Pure numpy / scipy; global frame, metres.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from pico_bt.core.io import FloatArray
from pico_bt.mapping.occupancy import FREE, OCCUPIED, UNKNOWN, GridFrame

AXIS_TOLERANCE = math.radians(6.0)  # a wall line this close to an axis cuts
MIN_CUT_WALL = 0.4  # m: shorter wall lines do not cut (jamb faces, clutter) ...
# m: ... but one this long (a door's 0.3 m jamb, its line fitted a cell short) does when
# the trace off it ends on a far jamb that goes on along its line, a door's width away
# (``JAMB_DOOR``): a door between two rooms whose whole shared wall is the door and its
# jambs (generated course 6308: bays A and C, a 1.15 m door between 0.3 and 0.4 m jambs,
# one fitted 0.31 m, the other not at all; no cut, A and C one region, a false success)
MIN_JAMB_WALL = 0.25
JAMB_DOOR = 1.4  # m: the widest door (1.3 m) and a cell's smear at each jamb
MIN_PIECE = 0.25  # m: a stretch of a line the grid holds as wall this long cuts (a 0.3 m jamb)
LONG_WALL = 2.0  # m: only lines this long cut up to a wall across their line (a hallway's side)
EDGE_CELLS = 3  # half-cells: an unseen jamb edge is this thin
# half-cells: unknown samples on a traced line with the wall this near behind them (on the
# line or beside it) are the far jamb's unseen edge: two cells of it and a free one before
# its face, the jamb's cells a cell off the line (generated course map 3248: a 1.05 m
# door between two rooms, the trace stopped 0.1 m short of the jamb, the rooms merged)
EDGE_REACH = 6
SIDE_PROBE = 0.15  # m off the line where a wall that goes on along it leaves free floor
COLLINEAR_RUN = 0.1  # m on into a wall hit that goes on along the line (a jamb: 0.3 m) ...
# m: ... up to here on from the hit the jamb (or the wall it turns into) shows again: a
# jamb seen in part (its tip, the rest unknown) or jagged (a gap of a cell or two, its cells
# a cell off the line); a wall across the line is at most 0.15 m thick on the grid (4 px at
# 0.025 m/px and a cell's smear), the room behind it free or unknown (generated course
# maps 3204 and 3248: the far jamb seen 0.15 m, then unknown; or with a 0.15 m gap;
# taken as a wall across, no cut, two rooms merged through their door)
JAMB_REACH = 0.35
# m past a wall's end: occupied there is the rest of its wall (a line is fitted up to a cell
# or two short; a 4 px wall across its end is two cells thick), occupied farther on means a
# corner, not an opening (generated course map 3257: the hallway's wall line ended 0.125 m
# before the free floor of a bay's open side, no cut, the bay merged into the hallway)
CORNER_SKIP = 0.15
# m: a wall piece this near a side of the hallway as measured (its width to a cell or two,
# a wall 1-4 px thick) is the hallway's side, however short between two doors: off it, the
# wall across ahead is a bay's side wall, the stretch to it the bay's open side (generated
# course map 3256: the hallway's wall between a bay's open side and a door, 1.55 m, traced
# 2.5 m to the bay's side wall: no cut, being under LONG_WALL; the bay merged into the
# hallway, floor in no room, rooms_unseen)
HALLWAY_SIDE_TOLERANCE = 0.15
# m: narrower free runs are not doorways. No door is under 0.5 m, but the grid measures one
# short: a 5 cm cell of wall can reach up to a cell into the opening on each side, and the
# run is stepped in half cells (the bundled small map's 0.5 m door measured 0.40 and
# 0.425 m from its two jambs, and was not cut at 0.45: room C merged with B, unsearched)
MIN_CUT = 0.5 - 2 * 0.05 - 0.05 / 2
# m: pieces of wall on one line (``HALLWAY_SIDE_TOLERANCE`` across) with gaps up to a door's
# width between them are one wall: as long together as ``LONG_WALL``, each is a hallway's
# side however short between its doors (generated course 3313: an arm's side wall in
# pieces of 1.58 and 1.33 m between two doors, 5.4 m together; off its far piece the bay at
# the arm's end was not cut, the arm and bay counted as one room around the room beside)
CHAIN_GAP = 1.4
CUT_RANGE = 2.7  # m: wider than a bay's open side (2.5 m) is open floor, not an opening
# openings traced one after another off a piece of the hallway's side, on past each one's
# far end (generated course 3438, 3739: two bays side by side, their open sides 2.5 m
# between stubs and the wall between them; no wall line along the hallway's side there)
SIDE_OPENINGS = 6
# m: off any other line, the trace goes on past the far end of an opening that ends on a
# wall going on along the line when the next opening begins this near: a stub between two
# bays' open sides (0-0.3 m drawn, a cell's smear at each end), one more opening on the
# line (generated course 6210 under emc2018: bays E and F side by side off a T's branch,
# a 0.35 m stub between their open sides; F's, 2.05 m between the stub and a 0.3 m line,
# was not cut, and F and the branch were one region, no one room)
STUB_RUN = 0.5
# m past a line's end: occupied cells on the line (or a cell beside it) up to here may be
# the rest of its wall, not a corner: a bay's stub (up to 0.3 m) and the wall beside it the
# localiser fitted no line to (generated course 3717: 0.76 m of the hallway's side between
# its fitted line and a 2.5 m bay's open side), a thick corner turning away from the floor
# (3614: 0.2 m of a room's side wall across the hallway's side, a bay behind it); then
# the cut is measured from where the floor begins (``CUT_RANGE`` from there)
WALL_RUN_ON = 1.0
# m: a free stretch this short past the line's end, wall again right after it (on the line
# or a cell beside it), is a gap in the raster of the wall going on, not an opening: the
# wall's cells a cell off the line there (a jamb or stub drawn a cell farther out than the
# wall the line was fitted to), a cell of its face not seen (generated course 9616: the
# arm's side wall beside room C, its line ending 0.43 m short of the stub at bay D's open
# side; the trace came out between the two for 0.1 m, hit the stub beside the line and
# stopped there, no cut across D's 2 m open side, the arm and D one region too long for a
# room). The wall passed is then judged as any past the line's end (``WALL_RUN_ON``)
WALL_GAP = 0.1
# m: the window ``_opens_beside`` looks in: this far back from the line's end and past the
# opening, along the line, ...
BESIDE_ALONG = 0.3
# ... and this far to each side of it (a thick wall's 0.2 m and the floor beside it; a room
# behind a wall across the line's end lies past that wall, outside the window's floor)
BESIDE_ACROSS = 0.5
# m: off a piece of the hallway's side, a wall across the side (a bay's side wall, the wall
# between two bays) may end this far short of the side's line on the grid, away from the
# hallway: the line is fitted to the hallway's face of a wall up to 4 px thick, and the
# rays along the side graze the across wall's end face (generated course 3438: the wall
# between bays C and E and E's far side wall ended 0.1 m short; the trace, a cell either
# side of the line, passed over both to the hallway's end wall, past CUT_RANGE: the bays
# merged into the hallway). The hallway's own floor lies the other way: clutter in it
# does not end an opening
SHORT_ACROSS = 0.15
# m: the wall a trace ends on is clutter standing free in the floor when its occupied cells
# (8-connected) all lie this near where it was hit, ringed by free floor (``STANDING_FREE``
# of the cells around them); standing across the line (reaching ``SIDE_PROBE`` off it on
# both sides) it is no far jamb, though it goes on ahead: a jamb or a wall going on along
# the line is at most a wall's thickness across (generated course 9519: cuts off two
# cabinets' sides in room C ended on a 0.5 x 0.55 m obstacle standing in its floor, and
# parted 2.3 m^2 of C, a region inside C's box, no one room)
STANDING_REACH = 1.2
STANDING_FREE = 0.9


@dataclass(frozen=True)
class Cut:
    """A doorway candidate: from a wall's end to the wall ahead (global, m)."""

    p1: tuple[float, float]
    p2: tuple[float, float]

    @property
    def length(self) -> float:
        return float(math.dist(self.p1, self.p2))


def _snapped(u: FloatArray, c: float, s: float) -> FloatArray:
    """The building's axis direction (``c``, ``s``: the axis' cosine and sine; along it or
    across it, either way) nearest unit vector ``u``: a wall line runs along an axis, and a
    short one is fitted a few degrees off it (a jamb's 0.5 m to within ``AXIS_TOLERANCE``),
    which traced on over ``CUT_RANGE`` misses the far jamb by a cell or more (generated
    course 6312: a 0.53 m jamb line 5 degrees off, its trace passed the door's far jamb
    0.14 m beside it and ran 2.3 m on, slanting across the room beyond; through that cut,
    wider than a door, the two rooms were one, a false success)."""
    axes = [np.array([c, s]), np.array([-s, c])]
    best = max(axes, key=lambda a: abs(float(a @ u)))
    return best if float(best @ u) >= 0 else -best


def _axis_aligned(d: FloatArray, axis: float) -> bool:
    a = math.atan2(float(d[1]), float(d[0])) - axis
    off = abs((a + math.pi / 4) % (math.pi / 2) - math.pi / 4)
    return off <= AXIS_TOLERANCE


def find_cuts(
    state: np.ndarray,
    frame: GridFrame,
    walls: FloatArray,
    axis: float,
    hallway_sides: Sequence[float] = (),
    sides_axis: float | None = None,
) -> list[Cut]:
    """Follow every axis-aligned wall line past its ends to the wall ahead (module doc).

    A fitted line may end a little short of its wall's end: occupied cells on the line up
    to ``CORNER_SKIP`` past it are the rest of the wall; then the cells must be free (else
    the wall turns or goes on: a corner, no opening) until the wall ahead (an occupied cell
    on the line or beside it) or unknown space (no opening known). ``hallway_sides``: the
    offsets (m, across the building's axis: ``-sin(axis) x + cos(axis) y``) of the measured
    hallway's two side walls; a piece of wall on one of them (``HALLWAY_SIDE_TOLERANCE``)
    is a hallway's side however short (doors beside it), and cuts up to a wall across it.
    ``sides_axis``: the axis those offsets are measured across (the hallway's as measured;
    None: ``axis``), when ``axis`` is the one the walls run along (``wall_axis``)."""
    res = frame.resolution
    cos_a, sin_a = math.cos(axis), math.sin(axis)
    side_axis = axis if sides_axis is None else sides_axis
    cos_h, sin_h = math.cos(side_axis), math.sin(side_axis)
    cuts = []
    steps = np.arange(res / 2, CUT_RANGE + WALL_RUN_ON + 1e-9, res / 2)
    near_steps = steps[steps <= CUT_RANGE + 1e-9]
    lines = [
        w
        for w in np.asarray(walls, dtype=float).reshape(-1, 4)
        if float(np.hypot(*(w[2:4] - w[0:2]))) >= MIN_JAMB_WALL
        and _axis_aligned(w[2:4] - w[0:2], axis)
    ]
    # a line under MIN_CUT_WALL cuts only a door between jambs (MIN_JAMB_WALL); the chains
    # are those of the longer lines' pieces
    pieces: list[FloatArray] = []
    short: list[bool] = []
    for w in lines:
        found = wall_pieces(state, frame, w)
        pieces += found
        short += [float(np.hypot(*(w[2:4] - w[0:2]))) < MIN_CUT_WALL] * len(found)
    chains = iter(
        _chain_lengths([p for p, j in zip(pieces, short, strict=True) if not j], cos_a, sin_a)
    )
    chained = [0.0 if j else next(chains) for j in short]
    for w, chain, jamb in zip(pieces, chained, short, strict=True):
        d = w[2:4] - w[0:2]
        length = float(np.hypot(*d))
        # traced along the building's axis, not the line's own fitted direction (``_snapped``)
        u = _snapped(d / length, cos_a, sin_a)
        n = np.array([-u[1], u[0]])
        side = not jamb and _on_side(w, cos_h, sin_h, hallway_sides)
        # off the hallway's side, the trace also looks SHORT_ACROSS away from the hallway
        beyond = _away_from_hallway(w, n, cos_h, sin_h, hallway_sides) if side else None
        for p, out in ((w[2:4], u), (w[0:2], -u)):
            # off a hallway's side, on past each opening's far end (a stub, a bay's side
            # wall, a jamb): every opening along the side is one (module docstring)
            here = p
            for _ in range(SIDE_OPENINGS):
                traced = _trace(state, frame, here, out, n, steps, near_steps, beyond)
                if traced is None:
                    break
                opened, hit = traced
                if here is not p and not side and (opened is None or opened > STUB_RUN):
                    break  # off any other line, on past a stub only (module docstring)
                # the wall ahead crosses the line (a bay's far side, an arm's end wall): an
                # opening only off a wall as long as a hallway's side; a short line
                # (clutter, a cabinet's front) pointing at a wall is no doorway
                across = hit is not None and not _collinear_hit(
                    state, frame, here + (hit + res) * out, n, out
                )
                # (a line is fitted to its occupied cells: up to a cell short at each end;
                # the bundled chain map's 2 m wall beside a door by a corner measured 1.98)
                if across and max(length, chain) < LONG_WALL - 2 * res and not side:
                    hit = None
                if jamb and (across or hit is None or hit - (opened or 0.0) > JAMB_DOOR):
                    break  # a short line cuts only a door to a far jamb
                if opened is None or hit is None or hit - opened < MIN_CUT:
                    break
                a = here + (opened - res / 2) * out
                q = here + hit * out
                if hallway_sides and not side:
                    a = _from_the_side(a, q, cos_h, sin_h, hallway_sides)
                cuts.append(Cut((float(a[0]), float(a[1])), (float(q[0]), float(q[1]))))
                if across and not side:
                    break  # the wall across ends the line's openings
                here = q
    return _cut_back_at_crossings(cuts)


def _trace(
    state: np.ndarray,
    frame: GridFrame,
    p: FloatArray,
    out: FloatArray,
    n: FloatArray,
    steps: FloatArray,
    near_steps: FloatArray,
    beyond: FloatArray | None = None,
) -> tuple[float | None, float | None] | None:
    """From a line's end ``p`` on ``out`` (``n`` across): (t where the free stretch begins,
    t of the wall ahead), either None when not found; None when the trace is not made (off
    the grid within ``CUT_RANGE``, or a T at ``p``). ``steps``: the t sampled; ``beyond``
    (a unit vector across the line, or None): the wall ahead is also looked for up to
    ``SHORT_ACROSS`` off the line that way (a wall across a hallway's side ending short of
    it), not only a cell either side."""
    res = frame.resolution
    pts = p + np.outer(steps, out)
    offsets = [res * n, -res * n]
    if beyond is not None:
        offsets += [k * res * beyond for k in range(2, int(round(SHORT_ACROSS / res)) + 1)]
    rows, cols = frame.cells(np.vstack([pts, *(pts + o for o in offsets)]))
    bands = 1 + len(offsets)
    inside: np.ndarray = np.all(np.reshape(frame.inside(rows, cols), (bands, -1)), axis=0)
    # the trace within CUT_RANGE lies on the grid; past it (over wall passed first) only
    # as far as the grid goes
    if not inside[: len(near_steps)].all():
        return None
    count = len(steps) if inside.all() else int(np.argmin(inside))
    rows, cols = rows.reshape(bands, -1)[:, :count], cols.reshape(bands, -1)[:, :count]
    s = state[rows, cols]
    on = s[0]
    if _wall_across_end(state, frame, p, out, n):
        return None  # a T: the line ends at a wall across it, the room behind is not
    opened = None  # t where the free stretch begins
    reach = CUT_RANGE  # the trace's end (t): CUT_RANGE on from where the floor begins
    for k, t in enumerate(steps[: len(on)]):
        if t > reach:
            break
        if opened is None:
            if on[k] != FREE and t <= CORNER_SKIP:
                continue  # the rest of the wall past the line's end (or its edge)
            walled = on[k] == OCCUPIED or (s[1:, k] == OCCUPIED).any()
            if walled and on[k] != UNKNOWN and t <= WALL_RUN_ON:
                continue  # more wall: the rest of it, or a corner (told on leaving)
            if on[k] != FREE:
                break  # a corner
            if t > CORNER_SKIP + res and not _opens_beside(state, frame, p, out, n, t):
                break  # through a wall across the line's end: the room behind
            opened = float(t)
            if t > CORNER_SKIP + res:
                reach = t + CUT_RANGE
            continue
        if on[k] == OCCUPIED or (s[1:, k] == OCCUPIED).any():
            if t - opened <= WALL_GAP and t <= WALL_RUN_ON:
                opened = None  # a gap in the raster of the wall going on: more wall
                reach = CUT_RANGE
                continue
            return opened, float(t)
        if on[k] != FREE:
            # unknown: the unseen edge of the far jamb, if the wall is right behind; a speck
            # with free floor right behind (a jamb's corner cell, grazed by as many rays as
            # hit it) is passed over
            ahead = s[:, k + 1 : k + 1 + EDGE_REACH]
            if (ahead == OCCUPIED).any():
                return opened, float(t)
            if _speck(on, k):
                continue
            break
    return opened, None


def _chain_lengths(pieces: list[FloatArray], c: float, s: float) -> list[float]:
    """Per wall piece (axis-aligned, ``c``, ``s`` the building axis' cosine and sine) the
    length (m) of the wall it is part of: it and the pieces on its line
    (``HALLWAY_SIDE_TOLERANCE`` across) joined to it through gaps up to ``CHAIN_GAP``, from
    the first one's start to the last one's end."""
    rows = []
    for w in pieces:
        d = w[2:4] - w[0:2]
        along = int(abs(float(d[0] * c + d[1] * s)) < abs(float(-d[0] * s + d[1] * c)))
        ends = [(float(p[0] * c + p[1] * s), float(-p[0] * s + p[1] * c)) for p in (w[0:2], w[2:4])]
        t = sorted(e[along] for e in ends)
        rows.append((along, (ends[0][1 - along] + ends[1][1 - along]) / 2, t[0], t[1]))
    out = []
    for along, off, lo, hi in rows:
        same = sorted(
            (r[2], r[3])
            for r in rows
            if r[0] == along and abs(r[1] - off) <= HALLWAY_SIDE_TOLERANCE
        )
        # grow the run holding this piece over its neighbours on the line
        start, end = lo, hi
        changed = True
        while changed:
            changed = False
            for a, b in same:
                if a <= end + CHAIN_GAP and b >= start - CHAIN_GAP and (a < start or b > end):
                    start, end = min(start, a), max(end, b)
                    changed = True
        out.append(end - start)
    return out


def _on_side(w: FloatArray, c: float, s: float, sides: Sequence[float]) -> bool:
    """Whether wall piece ``w`` runs along the building's axis (``c``, ``s``: its cosine
    and sine) on one of the hallway's ``sides`` (offsets across it, m)."""
    d = w[2:4] - w[0:2]
    if abs(float(d[0] * c + d[1] * s)) < abs(float(-d[0] * s + d[1] * c)):
        return False  # across the axis
    mid = (w[0:2] + w[2:4]) / 2
    v = float(-s * mid[0] + c * mid[1])
    return any(abs(v - side) <= HALLWAY_SIDE_TOLERANCE for side in sides)


def _away_from_hallway(
    w: FloatArray, n: FloatArray, c: float, s: float, sides: Sequence[float]
) -> FloatArray:
    """The unit vector across wall piece ``w`` (``n`` or ``-n``) pointing away from the
    hallway (``sides``: its side walls' offsets across the building's axis, ``c``, ``s`` the
    axis' cosine and sine), for a piece on one of its sides."""
    mid = (w[0:2] + w[2:4]) / 2
    v = float(-s * mid[0] + c * mid[1])
    centre = (min(sides) + max(sides)) / 2
    across = np.array([-s, c]) * (1.0 if v >= centre else -1.0)
    return n if float(n @ across) >= 0 else -n


def _from_the_side(
    a: FloatArray, q: FloatArray, c: float, s: float, sides: Sequence[float]
) -> FloatArray:
    """A cut's start ``a``, moved on towards its end ``q`` to the hallway's side line when
    it begins up to ``SHORT_ACROSS`` outside the hallway (``sides``: the side walls' offsets
    across the building's axis, ``c``, ``s`` its cosine and sine) and ends inside: the trace
    off a wall across the side that ended short of it (``SHORT_ACROSS``) first runs between
    the two rooms or bays that wall parts, and a cut there would join them (generated course
    3438: the cut across the hallway from the wall between bays C and E joined C and E)."""
    across = np.array([-s, c])
    lo, hi = min(sides), max(sides)
    va, vq = float(a @ across), float(q @ across)
    if not lo <= vq <= hi:
        return a
    edge = lo if va < lo else hi if va > hi else None
    if edge is None or abs(va - edge) > SHORT_ACROSS or abs(vq - va) < 1e-9:
        return a
    return a + (edge - va) / (vq - va) * (q - a)


def _wall_across_end(
    state: np.ndarray, frame: GridFrame, p: FloatArray, out: FloatArray, n: FloatArray
) -> bool:
    """Whether the wall line ending at ``p`` (going on ``out``) meets a wall across it
    there, running on to both sides (a T): occupied on the line within ``CORNER_SKIP`` past
    its end, and ``SIDE_PROBE`` off the line on each side. The trace through such a wall
    (thin: a cell or two) comes out in the room behind it and crosses that room: no opening
    of this wall (generated course map 3204: a room's side wall ending at the next
    room's wall, traced through it 1.75 m across that room to clutter, cut a strip off it
    as a room of its own, and so the room count matched with two rooms merged elsewhere)."""
    res = frame.resolution
    t = np.arange(0.0, CORNER_SKIP + 1e-9, res / 2)
    pts = p + np.outer(t, out)
    probes = np.vstack([pts, pts + SIDE_PROBE * n, pts - SIDE_PROBE * n])
    rows, cols = frame.cells(probes)
    if not frame.inside(rows, cols).all():
        return False
    occupied = (state[rows, cols] == OCCUPIED).reshape(3, -1)
    return bool(occupied[0].any() and occupied[1].any() and occupied[2].any())


def _opens_beside(
    state: np.ndarray, frame: GridFrame, p: FloatArray, out: FloatArray, n: FloatArray, t: float
) -> bool:
    """Whether the free cell ``t`` past the line's end ``p`` (going ``out``; ``n`` across),
    reached over wall on the line, is the floor beside the line's end: free cells join it
    to one beside the line (``SIDE_PROBE`` off it, a cell or two before its end) within
    ``BESIDE_ALONG`` and ``BESIDE_ACROSS`` of them (the floor goes on around the wall's end
    or a corner turning away from it, as along a bay's stub); else the wall passed is one
    across the line's end and the floor a room behind it."""
    res = frame.resolution
    corners = np.array(
        [
            p + a * out + b * BESIDE_ACROSS * n
            for a in (-BESIDE_ALONG, t + BESIDE_ALONG)
            for b in (-1.0, 1.0)
        ]
    )
    rows, cols = frame.cells(corners)
    r0, r1 = max(int(rows.min()), 0), min(int(rows.max()) + 1, state.shape[0])
    c0, c1 = max(int(cols.min()), 0), min(int(cols.max()) + 1, state.shape[1])
    labels, _ = ndimage.label(state[r0:r1, c0:c1] == FREE)
    back = p - 2 * res * out
    probes = np.vstack([p + t * out, back + SIDE_PROBE * n, back - SIDE_PROBE * n])
    pr, pc = frame.cells(probes)
    pr, pc = pr - r0, pc - c0
    ok = (pr >= 0) & (pr < r1 - r0) & (pc >= 0) & (pc < c1 - c0)
    if not ok[0]:
        return False
    here = labels[pr[0], pc[0]]
    beside = [labels[pr[i], pc[i]] for i in (1, 2) if ok[i]]
    return bool(here > 0 and here in beside)


def _speck(on: np.ndarray, k: int) -> bool:
    """Whether the unknown samples from ``k`` on along a traced line are a speck: fewer than
    ``EDGE_CELLS`` of them, free floor right after."""
    run = on[k : k + EDGE_CELLS]
    known = np.flatnonzero(run != UNKNOWN)
    return len(known) > 0 and bool(run[known[0]] == FREE)


def _cut_back_at_crossings(cuts: list[Cut]) -> list[Cut]:
    """Where two cuts cross, the longer ends at the crossing: a cut across the hallway from a
    room's side wall does not run on through the doorway opposite into the room behind."""
    out = list(cuts)
    for i in range(len(out)):
        for j in range(len(out)):
            a, b = out[i], out[j]
            if i == j or a.length <= b.length:
                continue
            t = _crossing(np.asarray(a.p1), np.asarray(a.p2), np.asarray(b.p1), np.asarray(b.p2))
            if t is not None and t * a.length >= MIN_CUT:
                p = np.asarray(a.p1) + t * np.subtract(a.p2, a.p1)
                out[i] = Cut(a.p1, (float(p[0]), float(p[1])))
    return out


def _crossing(a1: FloatArray, a2: FloatArray, b1: FloatArray, b2: FloatArray) -> float | None:
    """Where segment a crosses segment b inside both (t along a, 0..1), or None."""
    da, db, w = a2 - a1, b2 - b1, b1 - a1
    den = float(da[0] * db[1] - da[1] * db[0])
    if abs(den) < 1e-12:
        return None
    t = float(w[0] * db[1] - w[1] * db[0]) / den
    u = float(w[0] * da[1] - w[1] * da[0]) / den
    eps = 1e-6
    return t if eps < t < 1 - eps and eps < u < 1 - eps else None


def wall_pieces(state: np.ndarray, frame: GridFrame, line: FloatArray) -> list[FloatArray]:
    """The stretches of a fitted wall line ``(4,)`` the grid holds as wall: the line split
    where the grid shows free floor across it for ``MIN_CUT`` or more (a line merged over a
    doorway or a bay's open side), each trimmed to its occupied cells (a line fitted past
    its wall's end over the open floor beyond); pieces shorter than ``MIN_PIECE`` are left
    out. Each ``(4,)``, global m."""
    res = frame.resolution
    a, b = line[0:2], line[2:4]
    length = float(np.hypot(*(b - a)))
    u = (b - a) / length
    n = np.array([-u[1], u[0]])
    t = np.arange(0.0, length + 1e-9, res / 2)
    pts = a + np.outer(t, u)
    rows, cols = frame.cells(np.vstack([pts, pts + res * n, pts - res * n]))
    if not frame.inside(rows, cols).all():
        return [np.asarray(line, dtype=float)]
    s = state[rows, cols].reshape(3, -1)
    occupied = (s == OCCUPIED).any(axis=0)
    free = (s == FREE).all(axis=0)
    # split at runs of free floor across the line at least MIN_CUT long
    gap = max(int(math.ceil(MIN_CUT / (res / 2))), 1)
    edges = np.diff(np.concatenate([[0], free.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    bounds = [0]
    for s0, e0 in zip(starts, ends, strict=True):
        if e0 - s0 >= gap:
            bounds += [int(s0), int(e0)]
    bounds.append(len(t))
    out = []
    for lo, hi in zip(bounds[0::2], bounds[1::2], strict=True):
        k = np.flatnonzero(occupied[lo:hi])
        if len(k) and t[lo + k[-1]] - t[lo + k[0]] >= MIN_PIECE:
            out.append(np.concatenate([pts[lo + k[0]], pts[lo + k[-1]]]))
    return out


def _collinear_hit(
    state: np.ndarray, frame: GridFrame, q: FloatArray, n: FloatArray, out: FloatArray
) -> bool:
    """Whether the wall hit just before ``q`` (a cell into it, going ``out``) goes on along
    the line (a door's far jamb) rather than across it: free on at least one side,
    ``SIDE_PROBE`` off the line there, and occupied somewhere from ``COLLINEAR_RUN`` to
    ``JAMB_REACH`` farther on (on the line or a cell beside it)."""
    res = frame.resolution
    t = np.arange(COLLINEAR_RUN, JAMB_REACH + 1e-9, res / 2)
    ahead = q + np.outer(t, out)
    probes = np.vstack(
        [q + SIDE_PROBE * n, q - SIDE_PROBE * n, ahead, ahead + res * n, ahead - res * n]
    )
    rows, cols = frame.cells(probes)
    if not frame.inside(rows, cols).all():
        return False
    s = state[rows, cols]
    # ... and it goes on ahead (a jamb is 0.3 m long): the end of a wall across the line,
    # beside a doorway in it, is free on one side too
    if not ((s[:2] == FREE).any() and (s[2:] == OCCUPIED).any()):
        return False
    return not _standing_across(state, frame, q, n)


def _standing_across(state: np.ndarray, frame: GridFrame, q: FloatArray, n: FloatArray) -> bool:
    """Whether the wall hit at ``q`` (on the line or a cell beside it, ``n`` across) is
    clutter standing free in the floor across the line: its occupied cells (8-connected)
    lie within ``STANDING_REACH`` of ``q``, are ringed by free floor (``STANDING_FREE`` of
    the cells around them, holes filled) and reach ``SIDE_PROBE`` off the line on both
    sides. A wall, a jamb or a cabinet runs on into the building's walls (or has unseen
    space around it); a wall piece seen alone (a stub, a jamb) is a wall's thickness across
    the line it goes on along, or lies to one side of it."""
    res = frame.resolution
    k = int(math.ceil(STANDING_REACH / res))
    (r,), (c,) = frame.cells(q)
    if not (k + 2 <= r < state.shape[0] - k - 2 and k + 2 <= c < state.shape[1] - k - 2):
        return False
    # the occupied cell nearest q (the hit was on the line or a cell beside it, a cell back)
    near = np.argwhere(state[r - 2 : r + 3, c - 2 : c + 3] == OCCUPIED) - 2
    if not len(near):
        return False
    dr, dc = near[int(np.argmin(np.hypot(near[:, 0], near[:, 1])))]
    r, c = r + int(dr), c + int(dc)
    sub = state[r - k : r + k + 1, c - k : c + k + 1]
    labels, _ = ndimage.label(sub == OCCUPIED, structure=np.ones((3, 3), dtype=bool))
    piece = labels == labels[k, k]
    if piece[0].any() or piece[-1].any() or piece[:, 0].any() or piece[:, -1].any():
        return False  # runs on beyond the window: a wall
    filled = ndimage.binary_fill_holes(piece)
    ring = ndimage.binary_dilation(filled, iterations=2) & ~filled
    if float(np.mean(sub[ring] == FREE)) < STANDING_FREE:
        return False
    pr, pc = np.nonzero(piece)
    off = (frame.centre(pr + r - k, pc + c - k) - q) @ n
    return bool(off.max() >= SIDE_PROBE and off.min() <= -SIDE_PROBE)
