"""pico_bt.sweeps.stats against values worked out by hand or published."""

from __future__ import annotations

import math

import pytest

from pico_bt.sweeps.stats import mcnemar_exact, wilcoxon_paired, wilson


def test_wilson_matches_the_closed_form() -> None:
    # 95 of 100: the textbook Wilson interval (Brown, Cai and DasGupta 2001 tables) 0.888-0.978
    lo, hi = wilson(95, 100)
    assert (lo, hi) == pytest.approx((0.8882, 0.9785), abs=1e-4)
    assert wilson(0, 10)[0] == 0.0 and wilson(0, 10)[1] == pytest.approx(0.2775, abs=1e-4)
    assert wilson(10, 10)[1] == pytest.approx(1.0) and wilson(0, 0) == (0.0, 1.0)
    # symmetric: k of n and n - k of n mirror each other
    assert wilson(3, 17) == pytest.approx(tuple(1 - x for x in reversed(wilson(14, 17))))


def test_mcnemar_counts_only_the_discordant_pairs() -> None:
    a = [True] * 20
    b = [False] * 8 + [True] * 12
    m = mcnemar_exact(a, b)
    assert (m.a_only, m.b_only) == (8, 0)
    assert m.p_value == pytest.approx(2 * 0.5**8)  # two-sided exact binomial
    assert mcnemar_exact(a, a).p_value == 1.0
    balanced = mcnemar_exact([True, False] * 5, [False, True] * 5)
    assert balanced.p_value == pytest.approx(1.0)


def test_wilcoxon_on_finite_pairs() -> None:
    w = wilcoxon_paired([1, 2, 3, 4, 5, 6, math.nan], [2, 3, 4, 5, 6, 8, 1])
    assert w.n == 6 and w.median_diff == 1.0
    assert w.p_value == pytest.approx(0.03125)  # all six differences positive: 2 / 2**6
    same = wilcoxon_paired([1.0, 2.0], [1.0, 2.0])
    assert same.p_value is None and same.median_diff == 0.0
