"""A sweep's table: one row per run, journalled as it finishes, written as Parquet and CSV.

Every finished run is appended to ``DIR/rows.jsonl`` at once (one JSON line, flushed and
fsynced), so an interrupted or killed sweep keeps what finished and a re-run skips those rows.
``write_table`` turns the journal into ``DIR/results.parquet`` and ``DIR/results.csv``
(atomically), rows sorted by their key (map, seed, profile, faults) and columns in a fixed
order, so a sweep gives the same table whatever order its runs finished in and wherever they
ran; only the wall-clock columns (``WALL_COLUMNS``) differ from one execution to another.
"""

from __future__ import annotations

import csv
import io
import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from pico_bt.core.files import atomic_path, atomic_write_text

JOURNAL = "rows.jsonl"
PARQUET = "results.parquet"
CSV = "results.csv"
KEY_COLUMNS = ("map", "seed", "profile", "faults")
FIRST_COLUMNS = (
    *KEY_COLUMNS,
    "family",
    "mission",
    "success",
    "result",
    "end",
    "failure",
    "error",
    "sim_time_s",
    "ticks",
    "collisions",
    "min_clearance_m",
    "distance_m",
    "lower_bound_m",
    "bound_ratio",
)
LAST_COLUMNS = (
    "tree",
    "tree_sha256",
    "tree_files",
    "code_version",
    "run_id",
    "kept",
    "command",
    "wall_time_s",
    "realtime_factor",
    "job_wall_s",
    "job_cpu_s",
    "worker",
)
WALL_COLUMNS = ("wall_time_s", "realtime_factor", "job_wall_s", "job_cpu_s", "worker")


def row_key(row: dict[str, Any]) -> tuple[str, int, str, str]:
    return (str(row["map"]), int(row["seed"]), str(row["profile"]), str(row["faults"]))


class Journal:
    """``DIR/rows.jsonl``: the rows finished so far, appended one line at a time."""

    def __init__(self, folder: Path) -> None:
        self.path = folder / JOURNAL
        self.rows: dict[tuple[str, int, str, str], dict[str, Any]] = {}
        if self.path.exists():
            for line in self.path.read_text(encoding="utf-8").splitlines():
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:
                    continue  # a line cut short by a kill: that run is run again
                self.rows[row_key(row)] = row

    def __contains__(self, key: tuple[str, int, str, str]) -> bool:
        return key in self.rows

    def append(self, row: dict[str, Any]) -> None:
        self.rows[row_key(row)] = row
        with self.path.open("a", encoding="utf-8") as f:
            f.write(json.dumps(row, sort_keys=True) + "\n")
            f.flush()
            os.fsync(f.fileno())


def ordered_columns(rows: Iterable[dict[str, Any]]) -> list[str]:
    seen: dict[str, None] = {}
    for row in rows:
        for k in row:
            seen.setdefault(k, None)
    middle = sorted(k for k in seen if k not in FIRST_COLUMNS and k not in LAST_COLUMNS)
    return [c for c in (*FIRST_COLUMNS, *middle, *LAST_COLUMNS) if c in seen]


def sorted_rows(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    return sorted(rows, key=row_key)


def load_writer() -> None:
    """Import the Parquet writer (pyarrow: 0.06 s of CPU, 0.2 s of wall clock at load 10 on
    2 cores), so a sweep can pay it while its workers run rather than after the last."""
    import pyarrow.parquet  # noqa: F401


def write_table(folder: Path, rows: Iterable[dict[str, Any]]) -> int:
    """Write ``results.parquet`` and ``results.csv`` from ``rows``; returns the row count."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    ordered = sorted_rows(rows)
    columns = ordered_columns(ordered)
    data = {c: [_cell(r.get(c)) for r in ordered] for c in columns}
    table = pa.table({c: _array(v) for c, v in data.items()})
    with atomic_path(folder / PARQUET) as tmp:
        pq.write_table(table, tmp)
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(columns)
    for r in ordered:
        writer.writerow(["" if r.get(c) is None else _cell(r.get(c)) for c in columns])
    atomic_write_text(folder / CSV, text.getvalue())
    return len(ordered)


def _cell(v: Any) -> Any:
    return json.dumps(v, sort_keys=True) if isinstance(v, (dict, list)) else v


def _array(values: list[Any]) -> Any:
    """A column: ints and floats mixed become floats; anything else mixed becomes text."""
    import pyarrow as pa

    kinds = {type(v) for v in values if v is not None}
    if kinds <= {int, float} and float in kinds:
        return pa.array([None if v is None else float(v) for v in values], type=pa.float64())
    if len(kinds) > 1:
        return pa.array([None if v is None else str(v) for v in values], type=pa.string())
    return pa.array(values)


def read_table(folder: Path) -> list[dict[str, Any]]:
    """The rows of a sweep folder (its Parquet table, or the journal of an unfinished one)."""
    parquet = folder / PARQUET
    if parquet.exists():
        import pyarrow.parquet as pq

        return list(pq.read_table(parquet).to_pylist())
    journal = Journal(folder)
    return sorted_rows(journal.rows.values())
