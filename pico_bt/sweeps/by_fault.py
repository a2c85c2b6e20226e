"""A sweep's outcome under each of its fault sets: what ``pico-bt sweep`` prints at the end of a
sweep of several (``--faults A --faults B ...``).

One line per fault set, in the order the sweep gave them: its runs, the share that succeeded
with its Wilson 95 % interval (``stats.wilson``), the runs in which the fault left an event
(``fault_events`` > 0: an episode struck, or the fault noted why it could not; a fault that acts
on every step, as a latency does, leaves none), the runs with a collision, the least clearance
any of its runs kept (m), and the seeds that failed (with their map family when the
sweep ran several, and their profile when several profiles). A fault set with no finished run
yet (an interrupted sweep) is printed with 0 runs, so the table always has every line.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from pico_bt.sweeps.stats import wilson

MAX_FAILED = 12  # failed runs named on a line; the rest counted


@dataclass(frozen=True)
class FaultLine:
    faults: str  # the fault set, as the table writes it
    runs: int
    succeeded: int
    evented: int  # runs with at least one fault event (``fault_events``)
    collided: int  # runs with at least one collision
    min_clearance_m: float | None  # the least over its runs (None: no run told one)
    failed: tuple[str, ...]  # the failed runs, as ``seed`` (or ``map@seed``, ``seed/profile``)

    @property
    def interval(self) -> tuple[float, float]:
        return wilson(self.succeeded, self.runs)


def fault_lines(rows: Iterable[dict[str, Any]], fault_sets: Sequence[str]) -> list[FaultLine]:
    """The lines of ``rows`` (table rows) for each of ``fault_sets`` (in that order)."""
    rows = list(rows)
    several_maps = len({_family(r) for r in rows}) > 1
    several_profiles = len({r["profile"] for r in rows}) > 1
    lines = []
    for faults in fault_sets:
        group = sorted(
            (r for r in rows if r["faults"] == faults),
            key=lambda r: (_family(r), int(r["seed"]), str(r["map"]), str(r["profile"])),
        )
        clearances = [
            float(r["min_clearance_m"]) for r in group if r.get("min_clearance_m") is not None
        ]
        failed = []
        for r in group:
            if r.get("success"):
                continue
            name = f"{_family(r)}@{r['seed']}" if several_maps else str(r["seed"])
            failed.append(f"{name}/{r['profile']}" if several_profiles else name)
        lines.append(
            FaultLine(
                faults=faults,
                runs=len(group),
                succeeded=sum(1 for r in group if r.get("success")),
                evented=sum(1 for r in group if int(r.get("fault_events") or 0) > 0),
                collided=sum(1 for r in group if int(r.get("collisions") or 0) > 0),
                min_clearance_m=min(clearances) if clearances else None,
                failed=tuple(failed),
            )
        )
    return lines


def _family(row: dict[str, Any]) -> str:
    """A row's map family (a file map's path, a generated family's ``generated:...``)."""
    return str(row.get("family") or row["map"])


def format_fault_table(lines: Sequence[FaultLine]) -> str:
    """The lines as a text table (a header, then one row per fault set)."""
    width = max([len("faults"), *(len(x.faults) for x in lines)])
    out = [
        f"{'faults':{width}}  {'runs':>5}  {'success':>7}  {'95 % interval':>13}  "
        f"{'events':>6}  {'collided':>8}  {'min clearance':>13}  failed"
    ]
    for x in lines:
        if x.runs:
            lo, hi = x.interval
            share = f"{x.succeeded / x.runs:7.1%}"
            interval = f"{lo:5.1%}-{hi:.1%}"
        else:
            share, interval = f"{'-':>7}", "-"
        clearance = "-" if x.min_clearance_m is None else f"{x.min_clearance_m:.3f} m"
        failed = " ".join(x.failed[:MAX_FAILED]) or "-"
        if len(x.failed) > MAX_FAILED:
            failed += f" (+{len(x.failed) - MAX_FAILED} more)"
        out.append(
            f"{x.faults:{width}}  {x.runs:>5}  {share}  {interval:>13}  {x.evented:>6}  {x.collided:>8}  "
            f"{clearance:>13}  {failed}"
        )
    return "\n".join(out)
