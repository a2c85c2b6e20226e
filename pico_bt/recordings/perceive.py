"""``perceive``: the perception pipeline on every scan of a recording, one JSON line a scan.

Per scan: the valid points (``scan_to_points``: the message's own beam count and spacing),
the wall lines, corners and doors searched both ways (``extract_features``) and the furthest
point; with odometry, the localised pose (``tracking``). Features are in the robot frame
(x forward, y left), metres and radians, as the detection reports them; the pose puts them
on the picture.

A line of ``scans.jsonl``::

    {"i": 0, "t": 12.3, "beams": 1081, "valid": 1050,
     "odometry": [x, y, a] | null, "pose": [x, y, a] | null, "match": "ok" | ... | null,
     "reference": [x, y, a] | null,
     "lines": [[x1, y1, x2, y2, rms], ...], "corners": [[x, y, "concave"], ...],
     "doors": [[x1, y1, x2, y2, width], ...], "furthest": [x, y] | null}
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import numpy as np

from pico_bt.core.files import atomic_write_text
from pico_bt.core.io import FloatArray
from pico_bt.core.scan import scan_to_points
from pico_bt.mapping.localisation import compose, relative
from pico_bt.perception.features import ScanFeatures, extract_features
from pico_bt.perception.furthest import FurthestPoint, furthest_point
from pico_bt.recordings.frames import RecordedScan, Recording
from pico_bt.recordings.picture import draw_recording
from pico_bt.recordings.tracking import Tracker, laser_profile, start_pose

DIGITS = 4  # decimals kept in the JSON lines: 0.1 mm, below any laser's resolution


@dataclass(frozen=True, eq=False)
class Perceived:
    """What the pipeline found in one scan."""

    index: int
    scan: RecordedScan
    features: ScanFeatures
    furthest: FurthestPoint | None
    valid: int
    pose: FloatArray | None  # localised (global frame), with odometry
    match: str | None  # the match status of the localisation, None when not matched


def perceive_scans(recording: Recording, localise: bool = True) -> Iterator[Perceived]:
    """The pipeline on every scan, in order (localised when the recording has odometry)."""
    tracker = None
    if localise and recording.has_odometry and len(recording):
        tracker = Tracker(laser_profile(recording), start_pose(recording))
    for i, s in enumerate(recording.scans):
        pts = scan_to_points(s.laser)
        feats = extract_features(pts)
        pose, match = None, None
        if tracker is not None:
            pose, status = tracker.step(s, pts)
            match = status.value if status is not None else None
        yield Perceived(i, s, feats, furthest_point(pts), len(pts), pose, match)


def as_json(p: Perceived) -> dict[str, Any]:
    """One JSON line's object (module docstring).

    Every number of the scan is rounded in one ``np.round`` (per number the same as
    rounding each group on its own), then cut back into its groups."""
    s, f = p.scan, p.features
    o = s.odometry
    flat: list[float] = []
    spans: list[tuple[int, int] | None] = []

    def add(values: list[float] | None) -> None:
        if values is None:
            spans.append(None)
        else:
            spans.append((len(flat), len(flat) + len(values)))
            flat.extend(values)

    add(None if o is None else [o.x, o.y, o.a])
    add(None if p.pose is None else np.asarray(p.pose, dtype=float).tolist())
    add(None if s.reference is None else np.asarray(s.reference, dtype=float).tolist())
    add(None if p.furthest is None else np.asarray(p.furthest.xy, dtype=float).tolist())
    for ln in f.lines:
        add([*ln.start.tolist(), *ln.end.tolist(), float(ln.rms)])
    for c in f.corners:
        add(np.asarray(c.xy, dtype=float).tolist())
    for d in f.doors:
        add([*d.first.tolist(), *d.second.tolist(), float(d.width)])
    rounded = np.round(np.array(flat, dtype=float), DIGITS).tolist()
    groups: list[Any] = [None if sp is None else rounded[sp[0] : sp[1]] for sp in spans]
    odometry, pose, reference, furthest = groups[0:4]
    n_lines, n_corners = len(f.lines), len(f.corners)
    corners = groups[4 + n_lines : 4 + n_lines + n_corners]
    return {
        "i": p.index,
        "t": round(s.laser.timestamp, 6),
        "beams": len(s.laser.ranges),
        "valid": p.valid,
        "odometry": odometry,
        "pose": pose,
        "match": p.match,
        "reference": reference,
        "lines": groups[4 : 4 + n_lines],
        "corners": [[*xy, c.kind.value] for xy, c in zip(corners, f.corners, strict=True)],
        "doors": groups[4 + n_lines + n_corners :],
        "furthest": furthest,
    }


@dataclass
class PerceiveSummary:
    scans: int = 0
    beams: set[int] | None = None
    lines: int = 0
    corners: int = 0
    doors: int = 0
    rejected: int = 0
    localised: int = 0
    localised_error_m: float | None = None  # median, against the reference
    odometry_error_m: float | None = None


def write_scans(
    perceived: Iterator[Perceived], out: IO[str]
) -> tuple[PerceiveSummary, list[Perceived]]:
    """Write one JSON line a scan; the summary and the results (for the picture)."""
    summary = PerceiveSummary(beams=set())
    kept: list[Perceived] = []
    for p in perceived:
        out.write(json.dumps(as_json(p), separators=(",", ":")) + "\n")
        summary.scans += 1
        assert summary.beams is not None
        summary.beams.add(len(p.scan.laser.ranges))
        summary.lines += len(p.features.lines)
        summary.corners += len(p.features.corners)
        summary.doors += len(p.features.doors)
        summary.rejected += p.match == "rejected"
        summary.localised += p.pose is not None
        kept.append(p)
    return summary, kept


def reference_errors(kept: list[Perceived]) -> tuple[float, float] | None:
    """Median localised and raw-odometry position errors (m) against the reference poses."""
    rows = [p for p in kept if p.pose is not None and p.scan.reference is not None]
    if not rows:
        return None
    start = np.asarray(rows[0].scan.reference, float)
    o0 = rows[0].scan.odometry
    assert o0 is not None
    o0p = np.array([o0.x, o0.y, o0.a])
    loc, raw = [], []
    for p in rows:
        ref = np.asarray(p.scan.reference, float)
        assert p.pose is not None and p.scan.odometry is not None
        o = p.scan.odometry
        odo = compose(start, relative(o0p, np.array([o.x, o.y, o.a])))
        loc.append(float(np.hypot(*(p.pose[:2] - ref[:2]))))
        raw.append(float(np.hypot(*(odo[:2] - ref[:2]))))
    return float(np.median(loc)), float(np.median(raw))


def perceive_recording(recording: Recording, out_dir: Path) -> PerceiveSummary:
    """``scans.jsonl``, ``recording.png`` and ``summary.json`` in ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    tmp = out_dir / "scans.jsonl.part"
    with tmp.open("w", encoding="utf-8") as f:
        summary, kept = write_scans(perceive_scans(recording), f)
    tmp.replace(out_dir / "scans.jsonl")
    errs = reference_errors(kept)
    if errs is not None:
        summary.localised_error_m, summary.odometry_error_m = errs
    draw_recording(recording, kept, out_dir / "recording.png")
    doc = {
        "recording": str(recording.path),
        "kind": recording.kind,
        "laser_topic": recording.laser_topic,
        "odometry_topic": recording.odometry_topic,
        "scans": summary.scans,
        "beams": sorted(summary.beams or ()),
        "lines": summary.lines,
        "corners": summary.corners,
        "doors": summary.doors,
        "localised_scans": summary.localised,
        "rejected_matches": summary.rejected,
        "median_localised_error_m": summary.localised_error_m,
        "median_odometry_error_m": summary.odometry_error_m,
    }
    atomic_write_text(out_dir / "summary.json", json.dumps(doc, indent=2) + "\n")
    return summary
