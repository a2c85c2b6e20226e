"""The statistics a sweep's report and comparison need, with their sources.

* ``wilson``: the Wilson score interval of a binomial proportion (Wilson 1927; Brown, Cai and
  DasGupta 2001 recommend it over the normal interval for small n and rates near 0 or 1).
* ``mcnemar_exact``: McNemar's test on paired successes, in its exact form: under the null the
  discordant pairs split as Binomial(b + c, 1/2) (``scipy.stats.binomtest``, two-sided).
* ``wilcoxon_paired``: the Wilcoxon signed-rank test on paired differences
  (``scipy.stats.wilcoxon``, two-sided; zero differences dropped, ``zero_method="wilcox"``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

Z95 = 1.959963984540054  # the 97.5 % normal quantile: a two-sided 95 % interval


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval (low, high) of ``successes`` out of ``n``; (0, 1) for n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


@dataclass(frozen=True)
class McNemar:
    a_only: int  # pairs that succeeded in A only (B lost them)
    b_only: int  # pairs that succeeded in B only
    p_value: float


def mcnemar_exact(a: list[bool], b: list[bool]) -> McNemar:
    """Exact McNemar test on paired outcomes ``a[i]``, ``b[i]``."""
    from scipy.stats import binomtest

    a_only = sum(1 for x, y in zip(a, b, strict=True) if x and not y)
    b_only = sum(1 for x, y in zip(a, b, strict=True) if y and not x)
    n = a_only + b_only
    p = 1.0 if n == 0 else float(binomtest(b_only, n, 0.5, alternative="two-sided").pvalue)
    return McNemar(a_only, b_only, p)


@dataclass(frozen=True)
class Wilcoxon:
    n: int  # pairs with both values
    median_a: float
    median_b: float
    median_diff: float  # median of b - a
    p_value: float | None  # None when there are no non-zero differences


def wilcoxon_paired(a: list[float], b: list[float]) -> Wilcoxon:
    """Wilcoxon signed-rank test on the pairs where both values are finite."""
    from scipy.stats import wilcoxon

    x = np.asarray(a, dtype=float)
    y = np.asarray(b, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if len(x) == 0:
        return Wilcoxon(0, math.nan, math.nan, math.nan, None)
    d = y - x
    p: float | None = None
    if np.any(d != 0.0):
        p = float(wilcoxon(x, y, zero_method="wilcox", alternative="two-sided").pvalue)
    return Wilcoxon(len(x), float(np.median(x)), float(np.median(y)), float(np.median(d)), p)
