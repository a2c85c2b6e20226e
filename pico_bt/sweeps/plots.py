"""Small SVG plots drawn by hand for the sweep report: histograms and interval bars.

The report must be one offline file, so its plots are inline SVG text with no script or
library behind them (a plotting library would add a dependency of tens of MB, or a script
from a CDN the page may not load). Each function returns an ``<svg>`` element as a string.
"""

from __future__ import annotations

import math
from html import escape

import numpy as np

WIDTH = 420  # px
HEIGHT = 180  # px
MARGIN = (34, 10, 28, 40)  # top, right, bottom, left, px
BAR = "#4a7bb7"
FAIL = "#c0504d"


def _nice_ticks(lo: float, hi: float, n: int = 5) -> list[float]:
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return [lo]
    raw = (hi - lo) / n
    mag = 10 ** math.floor(math.log10(raw))
    step = min((m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw), default=raw)
    start = math.ceil(lo / step) * step
    return [round(start + k * step, 10) for k in range(int((hi - start) / step) + 1)]


def histogram(values: list[float], title: str, unit: str, bins: int = 20, cls: str = "") -> str:
    """A histogram of the finite ``values`` with its median marked."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    top, right, bottom, left = MARGIN
    w, h = WIDTH - left - right, HEIGHT - top - bottom
    head = (
        f'<svg class="plot {cls}" data-n="{len(v)}" xmlns="http://www.w3.org/2000/svg" '
        f'width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}">'
        f'<text x="{left}" y="14" class="t">{escape(title)} (n = {len(v)})</text>'
    )
    if len(v) == 0:
        return head + f'<text x="{left}" y="{top + h / 2}">no values</text></svg>'
    lo, hi = float(v.min()), float(v.max())
    if hi == lo:
        lo, hi = lo - 0.5, hi + 0.5
    counts, edges = np.histogram(v, bins=bins, range=(lo, hi))
    cmax = max(int(counts.max()), 1)

    def sx(x: float) -> float:
        return left + (x - lo) / (hi - lo) * w

    def sy(c: float) -> float:
        return top + h - c / cmax * h

    parts = [head]
    for c, e0, e1 in zip(counts, edges[:-1], edges[1:], strict=True):
        if c:
            parts.append(
                f'<rect class="bar" x="{sx(e0):.1f}" y="{sy(c):.1f}" width="{max(sx(e1) - sx(e0) - 1, 1):.1f}" '
                f'height="{top + h - sy(c):.1f}" fill="{BAR}" data-count="{int(c)}"><title>{e0:.3g}-{e1:.3g} {escape(unit)}: {int(c)}</title></rect>'
            )
    parts.append(f'<line x1="{left}" y1="{top + h}" x2="{left + w}" y2="{top + h}" stroke="#333"/>')
    parts.append(f'<line x1="{left}" y1="{top}" x2="{left}" y2="{top + h}" stroke="#333"/>')
    for t in _nice_ticks(lo, hi):
        parts.append(
            f'<line x1="{sx(t):.1f}" y1="{top + h}" x2="{sx(t):.1f}" y2="{top + h + 4}" stroke="#333"/>'
            f'<text x="{sx(t):.1f}" y="{top + h + 16}" text-anchor="middle">{t:g}</text>'
        )
    for t in _nice_ticks(0, cmax, 3):
        if t == int(t):
            parts.append(
                f'<text x="{left - 4}" y="{sy(t) + 4:.1f}" text-anchor="end">{int(t)}</text>'
            )
    med = float(np.median(v))
    parts.append(
        f'<line class="median" x1="{sx(med):.1f}" y1="{top}" x2="{sx(med):.1f}" y2="{top + h}" '
        f'stroke="{FAIL}" stroke-dasharray="4 3"/>'
        f'<text x="{min(sx(med) + 4, left + w - 60):.1f}" y="{top + 10}" fill="{FAIL}">median {med:.3g} {escape(unit)}</text>'
    )
    parts.append(
        f'<text x="{left + w}" y="{HEIGHT - 2}" text-anchor="end">{escape(unit)}</text></svg>'
    )
    return "".join(parts)


def interval_bar(rate: float, low: float, high: float, width: int = 160) -> str:
    """A success rate as a bar in [0, 1] with its interval as a whisker."""
    h = 14
    x = rate * width
    return (
        f'<svg class="ci" width="{width}" height="{h}" viewBox="0 0 {width} {h}" '
        f'xmlns="http://www.w3.org/2000/svg"><rect x="0" y="2" width="{width}" height="{h - 4}" fill="#eee"/>'
        f'<rect x="0" y="2" width="{x:.1f}" height="{h - 4}" fill="{BAR}"/>'
        f'<line x1="{low * width:.1f}" y1="{h / 2}" x2="{high * width:.1f}" y2="{h / 2}" stroke="#000" stroke-width="1.5"/>'
        f'<line x1="{low * width:.1f}" y1="3" x2="{low * width:.1f}" y2="{h - 3}" stroke="#000"/>'
        f'<line x1="{high * width:.1f}" y1="3" x2="{high * width:.1f}" y2="{h - 3}" stroke="#000"/></svg>'
    )
