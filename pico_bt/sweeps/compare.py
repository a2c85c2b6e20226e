"""A/B comparison of two sweeps: runs paired by map, seed and profile (and faults, when the two
sweeps share fault sets), a paired test per metric, and the runs that flipped.

Success is compared with the exact McNemar test (only the discordant pairs carry evidence),
mission time and the ratio to the lower bound on the pairs where both runs succeeded (a
failed run's time is where it stopped, not a mission time), clearance and distance on every
pair, each with the Wilcoxon signed-rank test (``stats``). B is *significantly worse* when
McNemar's p is below ``alpha`` and more pairs were lost than won: ``sweep compare`` then exits 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pico_bt.core.problems import InputError, Problem
from pico_bt.sweeps.stats import McNemar, Wilcoxon, mcnemar_exact, wilcoxon_paired
from pico_bt.sweeps.table import read_table

# metric column -> (what it is, compared on pairs where both succeeded?)
METRICS: dict[str, tuple[str, bool]] = {
    "sim_time_s": ("mission time (s)", True),
    "bound_ratio": ("time / lower bound", True),
    "min_clearance_m": ("min clearance (m)", False),
    "distance_m": ("distance (m)", False),
}


@dataclass
class Comparison:
    a: Path
    b: Path
    paired: int
    only_a: int  # runs without a partner
    only_b: int
    success_a: int
    success_b: int
    mcnemar: McNemar
    metrics: dict[str, Wilcoxon]
    lost: list[dict[str, Any]] = field(default_factory=list)  # A succeeded, B failed
    won: list[dict[str, Any]] = field(default_factory=list)
    alpha: float = 0.05

    @property
    def b_worse(self) -> bool:
        m = self.mcnemar
        return m.p_value < self.alpha and m.a_only > m.b_only


def _load(folder: Path) -> list[dict[str, Any]]:
    if not folder.is_dir():
        raise InputError([Problem(str(folder), None, "", "not a sweep folder")])
    rows = read_table(folder)
    if not rows:
        raise InputError([Problem(str(folder), None, "", "holds no finished runs")])
    return rows


def compare_sweeps(a: Path, b: Path, alpha: float = 0.05) -> Comparison:
    rows_a, rows_b = _load(a), _load(b)
    shared_faults = {r["faults"] for r in rows_a} & {r["faults"] for r in rows_b}

    def key(r: dict[str, Any]) -> tuple[Any, ...]:
        base = (r["map"], int(r["seed"]), r["profile"])
        return (*base, r["faults"]) if shared_faults else base

    by_a = {key(r): r for r in rows_a}
    by_b = {key(r): r for r in rows_b}
    keys = sorted(set(by_a) & set(by_b), key=str)
    if not keys:
        raise InputError(
            [Problem(str(b), None, "", f"no run pairs with {a} (same map, seed and profile)")]
        )
    pa = [by_a[k] for k in keys]
    pb = [by_b[k] for k in keys]
    ok_a = [bool(r.get("success")) for r in pa]
    ok_b = [bool(r.get("success")) for r in pb]
    metrics = {}
    for col, (_, both_ok) in METRICS.items():
        xs, ys = [], []
        for ra, rb, sa, sb in zip(pa, pb, ok_a, ok_b, strict=True):
            if both_ok and not (sa and sb):
                continue
            xs.append(_num(ra.get(col)))
            ys.append(_num(rb.get(col)))
        metrics[col] = wilcoxon_paired(xs, ys)
    return Comparison(
        a=a,
        b=b,
        paired=len(keys),
        only_a=len(by_a) - len(keys),
        only_b=len(by_b) - len(keys),
        success_a=sum(ok_a),
        success_b=sum(ok_b),
        mcnemar=mcnemar_exact(ok_a, ok_b),
        metrics=metrics,
        lost=[rb for sa, sb, rb in zip(ok_a, ok_b, pb, strict=True) if sa and not sb],
        won=[rb for sa, sb, rb in zip(ok_a, ok_b, pb, strict=True) if sb and not sa],
        alpha=alpha,
    )


def _num(v: Any) -> float:
    try:
        return float(v) if v is not None else math.nan
    except (TypeError, ValueError):
        return math.nan


def _p(p: float | None) -> str:
    return "-" if p is None else (f"{p:.2g}" if p < 0.001 else f"{p:.3f}")


def format_comparison(c: Comparison) -> str:
    n = c.paired
    m = c.mcnemar
    lines = [
        f"A: {c.a}  B: {c.b}",
        f"{n} paired runs ({c.only_a} only in A, {c.only_b} only in B)",
        "",
        f"{'metric':24} {'A':>10} {'B':>10} {'B-A':>10} {'n':>6} {'p':>8}  test",
        f"{'success':24} {c.success_a / n:>10.1%} {c.success_b / n:>10.1%} "
        f"{(c.success_b - c.success_a) / n:>+10.1%} {n:>6} {_p(m.p_value):>8}  "
        f"McNemar exact ({m.a_only} lost, {m.b_only} won)",
    ]
    for col, (label, both_ok) in METRICS.items():
        w = c.metrics[col]
        if w.n == 0:
            lines.append(f"{label:24} {'-':>10} {'-':>10} {'-':>10} {0:>6} {'-':>8}")
            continue
        lines.append(
            f"{label:24} {w.median_a:>10.3f} {w.median_b:>10.3f} {w.median_diff:>+10.3f} "
            f"{w.n:>6} {_p(w.p_value):>8}  Wilcoxon (medians{', both succeeded' if both_ok else ''})"
        )
    for title, rows in (("lost in B (A succeeded, B failed)", c.lost), ("won in B", c.won)):
        if rows:
            lines += ["", f"{title}: {len(rows)}"]
            lines += [
                f"  {r['map']} seed {r['seed']} {r['profile']} {r['faults']}: {r.get('result', '')}\n    {r.get('command', '')}"
                for r in rows
            ]
    verdict = (
        f"B is significantly worse in success (p = {_p(m.p_value)} < {c.alpha})"
        if c.b_worse
        else f"B is not significantly worse in success (alpha {c.alpha})"
    )
    return "\n".join([*lines, "", verdict])
