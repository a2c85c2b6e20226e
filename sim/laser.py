"""Vectorised 2-D ray casting: all beams against all segments and circles at once.

Ray-segment intersection by the 2-D cross-product form (Antonio, "Faster line segment
intersection", Graphics Gems III): for a ray o + s d and a segment a + t e,
s = ((a - o) x e) / (d x e) and t = ((a - o) x d) / (d x e), hit when s > 0 and 0 <= t <= 1.
"""

from __future__ import annotations

import numpy as np

from pico_bt.io import FloatArray


def cast_rays(
    origin: FloatArray,
    angles: FloatArray,
    segments: FloatArray,
    circles: FloatArray | None = None,
    max_range: float = np.inf,
) -> FloatArray:
    """Distance along each ray (world angles, rad) to the first hit; ``inf`` for no hit.

    ``segments`` is ``(M, 4)`` ``[x1, y1, x2, y2]``, ``circles`` is ``(K, 3)`` ``[cx, cy, r]``.
    """
    ox, oy = float(origin[0]), float(origin[1])
    dx = np.cos(angles)[:, None]
    dy = np.sin(angles)[:, None]
    best = np.full(len(angles), np.inf)
    if len(segments):
        ax = segments[:, 0] - ox
        ay = segments[:, 1] - oy
        ex = segments[:, 2] - segments[:, 0]
        ey = segments[:, 3] - segments[:, 1]
        denom = dx * ey - dy * ex  # (N, M)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (ax * ey - ay * ex) / denom
            t = (ax * dy - ay * dx) / denom
        hit = (s > 0) & (t >= 0) & (t <= 1)
        s = np.where(hit, s, np.inf)
        best = np.minimum(best, s.min(axis=1))
    if circles is not None and len(circles):
        cx = circles[:, 0] - ox
        cy = circles[:, 1] - oy
        r = circles[:, 2]
        b = dx * cx + dy * cy  # projection of centre on ray (N, K)
        c = cx * cx + cy * cy - r * r
        disc = b * b - c
        with np.errstate(invalid="ignore"):
            root = np.sqrt(np.where(disc >= 0, disc, np.nan))
        s1 = b - root
        s2 = b + root
        s = np.where(s1 > 0, s1, np.where(s2 > 0, s2, np.inf))
        s = np.where(np.isnan(s), np.inf, s)
        best = np.minimum(best, s.min(axis=1))
    best[best > max_range] = np.inf
    return best
