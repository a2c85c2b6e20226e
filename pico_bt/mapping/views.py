"""Where to look from: line of sight on the occupancy grid.

The object search looks at a room from one point; clutter (an arc, a cabinet) may hide part
of the floor from there. ``hidden_view`` picks another point of the room that sees most of
the floor the first one does not; exploring looks at a frontier from the cheapest cell that
sees the unknown beside it (``first_in_sight``). Sight is a straight line of cells with no
occupied cell on it, sampled every half cell, up to the laser's useful range.

Pure numpy on (row, col) cells of one grid.
"""

from __future__ import annotations

import math

import numpy as np

from pico_bt.mapping.occupancy import OCCUPIED

SIGHT_RANGE_CELLS = 100  # cells (5 m at 0.05 m): farther, the object is too few points
MAX_TARGETS = 300  # floor cells sampled for the count (evenly)
MAX_VIEWS = 120  # candidate view cells sampled (evenly)
CHUNK = 16  # candidates at a time (a chunk's line samples stay a few MB)


def in_sight(state: np.ndarray, cells: np.ndarray, target: np.ndarray) -> np.ndarray:
    """``(M, T)`` bool: whether cell ``cells[m]`` sees cell ``target[t]`` (``(M, 2)``,
    ``(T, 2)`` (row, col); no occupied cell on the straight line between them, and within
    ``SIGHT_RANGE_CELLS``)."""
    a = np.asarray(cells, dtype=float).reshape(-1, 1, 2)
    b = np.asarray(target, dtype=float).reshape(1, -1, 2)
    d = b - a
    span = float(np.abs(d).max()) if d.size else 0.0
    n = int(math.ceil(span * 2)) + 1
    t = np.linspace(0.0, 1.0, n).reshape(1, 1, -1)
    r = np.rint(a[..., 0:1] + t * d[..., 0:1]).astype(np.int64)
    c = np.rint(a[..., 1:2] + t * d[..., 1:2]).astype(np.int64)
    r = np.clip(r, 0, state.shape[0] - 1)
    c = np.clip(c, 0, state.shape[1] - 1)
    blocked = (state[r, c] == OCCUPIED).any(axis=2)
    near = np.hypot(d[..., 0], d[..., 1]) <= SIGHT_RANGE_CELLS
    return np.asarray(~blocked & near)


def _even(cells: np.ndarray, k: int) -> np.ndarray:
    if len(cells) <= k:
        return cells
    return cells[np.linspace(0, len(cells) - 1, k).round().astype(np.int64)]


def hidden_view(
    state: np.ndarray, floor: np.ndarray, views: np.ndarray, seen_from: np.ndarray
) -> tuple[int, int] | None:
    """Of the candidate ``views`` ``(V, 2)``, the cell that sees the most ``floor`` cells
    ``(F, 2)`` hidden from ``seen_from`` ``(2,)`` (all (row, col) of ``state``); None when
    nothing hidden is seen from any (every cell of the floor was in sight)."""
    if len(floor) == 0 or len(views) == 0:
        return None
    targets = _even(np.asarray(floor), MAX_TARGETS)
    hidden = ~in_sight(state, np.asarray(seen_from).reshape(1, 2), targets)[0]
    if not hidden.any():
        return None
    cand = _even(np.asarray(views), MAX_VIEWS)
    gain = np.concatenate(
        [
            in_sight(state, cand[i : i + CHUNK], targets[hidden]).sum(axis=1)
            for i in range(0, len(cand), CHUNK)
        ]
    )
    k = int(np.argmax(gain))
    if gain[k] == 0:
        return None
    return int(cand[k, 0]), int(cand[k, 1])


# a view of a frontier sees this share of the unknown cells beside it (sampled evenly) ...
SIGHT_SHARE = 0.5
# ... and, of the candidates tried, nearly as many as the best (a view from the line a
# narrow cone through a door was seen from sees its edges only as the jamb lets it)
BEST_SHARE = 0.9
MAX_FRONTIER_TARGETS = 40  # unknown cells sampled at most
MAX_TRIED = 400  # candidate views tried (the cheapest)


def first_in_sight(state: np.ndarray, candidates: np.ndarray, unknown: np.ndarray) -> int | None:
    """The index of the first of ``candidates`` ``(V, 2)`` (cheapest first; the first
    ``MAX_TRIED``) that sees ``BEST_SHARE`` of the ``unknown`` cells ``(U, 2)`` beside a
    frontier (sampled; all (row, col) of ``state``), else the first that sees
    ``BEST_SHARE`` of what the best of them sees, if that is ``SIGHT_SHARE`` of them; None
    when none sees that much. A frontier seen through a door at a grazing angle is hidden
    from the cells beside the door by its jamb."""
    if len(candidates) == 0 or len(unknown) == 0:
        return None
    targets = _even(np.asarray(unknown), MAX_FRONTIER_TARGETS)
    cand = np.asarray(candidates)[:MAX_TRIED]
    counts = []
    for i in range(0, len(cand), CHUNK):
        seen = in_sight(state, cand[i : i + CHUNK], targets).sum(axis=1)
        ok = np.flatnonzero(seen >= BEST_SHARE * len(targets))
        if len(ok):  # the cheapest that sees nearly all (the first chunk, mostly)
            return i + int(ok[0])
        counts.append(seen)
    every = np.concatenate(counts)
    best = int(every.max())
    if best < SIGHT_SHARE * len(targets):
        return None
    return int(np.flatnonzero(every >= BEST_SHARE * best)[0])
