"""The single-file HTML viewer of a run log (``pico-bt replay LOG --html FILE``).

One self-contained file, no network: the page (``pico_bt/viewer/``: HTML, CSS, JS) with the
run inlined. Everything per tick is precomputed here into compact arrays so that the page
only looks values up when the slider moves, and renders only what changed:

* JSON (``<script type="application/json">``): the header (node table, walls, objects),
  per-tick status strings (one letter per node, upper case when the node was ticked),
  feedback and blackboard values as change lists per node and per key (the page finds the
  value at a tick by binary search), the status transitions, the events;
* binary (base64 of a zlib stream, unpacked by the browser's own ``DecompressionStream``):
  times, true and estimated poses, commands (float32), and the scans as uint16 mm,
  delta-coded beam to beam and split into low and high byte planes, as in the run log.

The estimated pose is the mission's first pose track (``Mission.tracks``, recorded in the log
header's ``tracks``: a blackboard key holding a pose in the start frame), composed with the
map's start pose so it lies in the map frame as the truth does; without one, odometry composed
with the start pose. The map's annotated rooms are drawn with their names (header ``rooms``).
"""

from __future__ import annotations

import base64
import html
import json
import math
import re
import zlib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from pico_bt.review.runlog import STATUS_CODE, RunLog, iter_status_changes, read_run_log
from pico_bt.review.stepper import format_value, odometry_in_world

VIEWER_PACKAGE = "pico_bt.review.viewer"
BLACKBOARD_WIDTH = 400  # characters of a blackboard value kept for the page
_ALIGN = 8  # bytes: every array in the binary blob starts at a multiple of this


@dataclass
class ViewerStats:
    ticks: int
    scans: int
    json_bytes: int
    binary_bytes: int  # compressed
    html_bytes: int


def _round(values: Any, digits: int = 4) -> list[float]:
    return [round(float(v), digits) for v in np.asarray(values, dtype=float).ravel()]


def _pose_of(value: Any) -> tuple[float, float, float] | None:
    """A pose from a blackboard JSON copy: ``{x, y, yaw|a|theta}`` or ``[x, y, yaw]``."""
    if (
        isinstance(value, list)
        and len(value) == 3
        and all(isinstance(v, float | int) for v in value)
    ):
        return float(value[0]), float(value[1]), float(value[2])
    if isinstance(value, dict) and "x" in value and "y" in value:
        for k in ("yaw", "a", "theta"):
            if k in value:
                try:
                    return float(value["x"]), float(value["y"]), float(value[k])
                except (TypeError, ValueError):
                    return None
    return None


class _Blob:
    """Typed arrays packed one after another, aligned, for the page's ``DataView``."""

    def __init__(self) -> None:
        self.parts: list[bytes] = []
        self.index: dict[str, list[Any]] = {}
        self.size = 0

    def add(self, name: str, array: npt.NDArray[Any]) -> None:
        dtype = {
            np.dtype("float32"): "f32",
            np.dtype("uint16"): "u16",
            np.dtype("int32"): "i32",
            np.dtype("uint8"): "u8",
            np.dtype("float64"): "f64",
        }[array.dtype]
        data = np.ascontiguousarray(array).astype(array.dtype.newbyteorder("<")).tobytes()
        self.index[name] = [dtype, self.size, int(array.size)]
        self.parts.append(data)
        self.size += len(data)
        pad = (-self.size) % _ALIGN
        if pad:
            self.parts.append(b"\0" * pad)
            self.size += pad

    def bytes(self) -> bytes:
        return b"".join(self.parts)


def viewer_data(log: RunLog) -> tuple[dict[str, Any], bytes]:
    """The page's JSON document and its (uncompressed) binary blob."""
    head = log.header
    ticks = log.ticks
    n = len(ticks)
    nodes = log.nodes
    blob = _Blob()

    # -- statuses: one string per tick, upper case = ticked -------------------------
    lower = {s: c.lower() for s, c in STATUS_CODE.items()}
    status_rows: list[str] = []
    for rec in ticks:
        ticked = set(rec.ticked)
        status_rows.append(
            "".join(STATUS_CODE[s] if i in ticked else lower[s] for i, s in enumerate(rec.statuses))
        )
    ended = [
        [pos, i, STATUS_CODE[s]] for pos, rec in enumerate(ticks) for i, s in rec.ended.items()
    ]

    # -- feedback: per node, [pos, text index, ...] -----------------------------------
    texts: dict[str, int] = {"": 0}
    feedback: list[list[int]] = [[] for _ in nodes]
    prev = list(head.initial_feedback)
    for i, text in enumerate(prev):
        if text:
            feedback[i] += [-1, texts.setdefault(text, len(texts))]
    for pos, rec in enumerate(ticks):
        for i, text in enumerate(rec.feedback):
            if text != prev[i]:
                feedback[i] += [pos, texts.setdefault(text, len(texts))]
                prev[i] = text

    # -- blackboard: per key, [[pos, text | null], ...] ------------------------------
    board: dict[str, list[list[Any]]] = {}
    for key, value in head.raw.get("initial_blackboard", {}).items():
        board.setdefault(key, []).append([-1, format_value(value, BLACKBOARD_WIDTH)])
    tracks = [t for t in head.raw.get("tracks", ()) if isinstance(t, dict)]
    track = tracks[0] if tracks else None
    estimate_key = str(track["key"]) if track is not None else None
    for pos, rec in enumerate(ticks):
        for key, value in rec.blackboard.items():
            board.setdefault(key, []).append([pos, format_value(value, BLACKBOARD_WIDTH)])
        for key in rec.removed:
            board.setdefault(key, []).append([pos, None])

    # -- transitions and events ------------------------------------------------------
    transitions = [
        [pos, i, STATUS_CODE[a], STATUS_CODE[b]] for pos, i, a, b in iter_status_changes(log)
    ]
    events: list[dict[str, Any]] = []
    for pos, rec in enumerate(ticks):
        for ev in rec.events:
            events.append({"pos": pos, **ev})

    # -- numbers: time, poses, command, scans ---------------------------------------
    times = np.array([r.time for r in ticks], dtype=np.float64)
    true_pose = np.full((n, 3), np.nan, dtype=np.float32)
    est_pose = np.full((n, 3), np.nan, dtype=np.float32)
    command = np.zeros((n, 3), dtype=np.float32)
    scan_of = np.full(n, -1, dtype=np.int32)
    scans: list[npt.NDArray[np.uint16]] = []
    scan_meta: list[tuple[float, float, float, float]] = []
    odom = None
    estimate: tuple[float, float, float] | None = None
    for pos, rec in enumerate(ticks):
        if rec.pose is not None:
            true_pose[pos] = rec.pose
        if rec.odometry is not None:
            odom = rec.odometry
        if estimate_key is not None and estimate_key in rec.blackboard:
            estimate = _pose_of(rec.blackboard[estimate_key])
        if estimate is not None:  # a track's pose is in the start frame: compose with the start
            est_pose[pos] = odometry_in_world(head.start, *estimate)
        elif odom is not None:
            est_pose[pos] = odometry_in_world(head.start, odom.x, odom.y, odom.a)
        c = rec.command
        command[pos] = (c.vx, c.vy, c.va)
        if rec.laser is not None:
            las = rec.laser
            r = np.asarray(las.ranges, dtype=np.float64)
            valid = np.isfinite(r) & (r >= las.range_min) & (r <= las.range_max)
            mm = np.where(valid, np.round(r * 1000.0), 0.0).clip(0, 65535).astype(np.uint16)
            scans.append(mm)
            scan_meta.append((las.angle_min, las.angle_increment, las.range_min, las.range_max))
        scan_of[pos] = len(scans) - 1
    blob.add("time", times)
    blob.add("pose", true_pose.ravel())
    blob.add("est", est_pose.ravel())
    blob.add("cmd", command.ravel())
    blob.add("scanOf", scan_of)
    beams = max((len(s) for s in scans), default=0)
    if scans:
        same = all(len(s) == beams for s in scans)
        if not same:  # pad to one width (a real IO could vary); 0 reads as invalid
            scans = [np.pad(s, (0, beams - len(s))) for s in scans]
        mat = np.vstack(scans)
        delta = np.diff(mat, axis=1, prepend=np.zeros((len(scans), 1), np.uint16))
        delta = delta.view(np.int16)
        zig = ((delta << 1) ^ (delta >> 15)).view(np.uint16)
        blob.add("scanLo", (zig & 0xFF).astype(np.uint8).ravel())
        blob.add("scanHi", (zig >> 8).astype(np.uint8).ravel())
        blob.add("scanMeta", np.asarray(scan_meta, dtype=np.float32).ravel())

    walls = head.walls
    bounds = _bounds(walls, true_pose, est_pose)
    doc: dict[str, Any] = {
        "meta": {
            "log": str(log.path),
            "tree": head.tree,
            "map": head.raw.get("map"),
            "mapName": head.raw.get("map_name"),
            "mission": head.raw.get("mission"),
            "description": head.raw.get("description"),
            "seed": head.seed,
            "profile": head.raw.get("profile"),
            "tickHz": head.tick_hz,
            "end": log.end,
            "truncated": log.truncated,
            "estimate": f"{track['label']}: {estimate_key}" if track is not None else "odometry",
            "robotRadius": 0.2,
        },
        "nodes": [
            {
                "n": nd.name,
                "t": nd.type,
                "k": nd.kind,
                "p": nd.parent,
                "path": nd.path,
                "s": nd.is_safety,
                "m": nd.memory,
            }
            for nd in nodes
        ],
        "ticks": [r.tick for r in ticks],
        "walls": _round(walls),
        "objSegs": _round(head.raw.get("object_segments", [])),
        "objCircles": _round(head.raw.get("object_circles", [])),
        "start": head.start,
        "rooms": [
            {"name": str(r["name"]), "polygon": _round(r["polygon"])}
            for r in head.raw.get("rooms", ())
        ],
        "bounds": bounds,
        "status": status_rows,
        "ended": ended,
        "texts": list(texts),
        "feedback": feedback,
        "board": board,
        "transitions": transitions,
        "events": events,
        "beams": beams,
        "nScans": len(scans),
        "bin": blob.index,
    }
    return doc, blob.bytes()


def _bounds(walls: npt.NDArray[np.float64], *poses: npt.NDArray[np.float32]) -> list[float]:
    xs = [walls[:, 0], walls[:, 2]] + [p[:, 0] for p in poses]
    ys = [walls[:, 1], walls[:, 3]] + [p[:, 1] for p in poses]
    x = np.concatenate([np.asarray(a, float) for a in xs])
    y = np.concatenate([np.asarray(a, float) for a in ys])
    x, y = x[np.isfinite(x)], y[np.isfinite(y)]
    if not len(x):
        return [-5.0, -5.0, 5.0, 5.0]
    return [
        round(float(x.min()), 3),
        round(float(y.min()), 3),
        round(float(x.max()), 3),
        round(float(y.max()), 3),
    ]


def _asset(name: str) -> str:
    return resources.files(VIEWER_PACKAGE).joinpath(name).read_text(encoding="utf-8")


def _script_json(doc: Any) -> str:
    """JSON safe inside ``<script>``: no ``</``, no NaN."""
    text = json.dumps(doc, separators=(",", ":"), allow_nan=False, default=_no_nan)
    return text.replace("</", "<\\/").replace("<!--", "<\\!--")


def _no_nan(value: Any) -> Any:
    raise TypeError(f"not JSON: {value!r}")


def _finite(doc: Any) -> Any:
    """Replace non-finite floats (JSON has none) by None."""
    if isinstance(doc, float):
        return doc if math.isfinite(doc) else None
    if isinstance(doc, list):
        return [_finite(v) for v in doc]
    if isinstance(doc, tuple):
        return [_finite(v) for v in doc]
    if isinstance(doc, dict):
        return {k: _finite(v) for k, v in doc.items()}
    return doc


def build_html(log: RunLog, *, title: str | None = None, compress: bool = True) -> str:
    """The whole page for ``log`` as text."""
    doc, blob = viewer_data(log)
    doc["meta"]["compressed"] = compress
    data = _script_json(_finite(doc))
    payload = zlib.compress(blob, 6) if compress else blob
    page = _asset("viewer.html")
    name = title or f"{Path(log.header.tree).name} run: {log.path.name}"
    parts = {
        "/*__CSS__*/": _asset("viewer.css"),
        "/*__JS__*/": _asset("viewer.js").replace("</", "<\\/"),
        "__TITLE__": html.escape(name),
        "__DATA__": data,
        "__BIN__": base64.b64encode(payload).decode("ascii"),
    }
    # One pass over the template: text put in is never searched for markers again.
    pattern = re.compile("|".join(re.escape(k) for k in parts))
    return pattern.sub(lambda m: parts[m.group(0)], page)


def write_html(
    log_path: str | Path | RunLog, out: str | Path, *, title: str | None = None
) -> ViewerStats:
    """Write the viewer of a run log to ``out``."""
    log = log_path if isinstance(log_path, RunLog) else read_run_log(log_path)
    page = build_html(log, title=title)
    target = Path(out)
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(page, encoding="utf-8")
    data_start = page.find('id="pblog-data"')
    bin_start = page.find('id="pblog-bin"')
    return ViewerStats(
        ticks=len(log.ticks),
        scans=sum(1 for r in log.ticks if r.laser is not None),
        json_bytes=bin_start - data_start if 0 <= data_start < bin_start else 0,
        binary_bytes=len(page) - bin_start if bin_start >= 0 else 0,
        html_bytes=len(page.encode("utf-8")),
    )


# --- opening it in a headless browser (tests and benchmark) -------------------------------

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--window-size=1400,1100",
)


def browser_missing() -> str | None:
    """Why the viewer cannot be opened in headless Chromium here, or None when it can."""
    import importlib.util

    if importlib.util.find_spec("selenium") is None:
        return "selenium is not installed (pip install selenium)"
    for path, package in ((CHROMIUM, "chromium"), (CHROMEDRIVER, "chromium-driver")):
        if not path.exists():
            return f"{path} not found (apt-get install -y {package})"
    return None


def headless_chromium(user_data_dir: str | Path) -> Any:
    """A selenium Chrome driver on Debian's chromium, headless, with a fresh profile."""
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    options = Options()
    options.binary_location = str(CHROMIUM)
    for flag in CHROMIUM_FLAGS:
        options.add_argument(flag)
    options.add_argument(f"--user-data-dir={user_data_dir}")
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=options)
