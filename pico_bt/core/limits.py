"""Limits on input files, checked before they are parsed or expanded, and the bounded reads.

Every file pico-bt reads comes from a user (a tree, a map, a world model, a run log), so a
hostile or broken one must be refused with a clear message naming the file, the place and
the limit, in well under a second, never a hang, a traceback or memory growing without end
(YAML "billion laughs", 100,000-deep JSON, a 20000 x 20000 PNG of 90 kB). The numbers are
far above anything a real tree, map or world model holds (the bundled ones: trees <= 6 kB,
<= 300 YAML nodes, <= 21 levels deep; maps <= 3 kB, <= 370 nodes) and far below what makes
the loaders slow.

``read_text_bounded`` refuses what is not a regular file (a FIFO or ``/dev/zero`` would
block or never end) and what is bigger than its limit, before reading it whole.
``check_json_text`` scans JSON text for its nesting depth and the length of its numbers
before ``json.loads`` (whose recursion and big-integer parsing it guards), and ``load_json``
does both with NaN and Infinity refused (they are not JSON).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from pico_bt.core.problems import InputError, Problem

# --- sizes ------------------------------------------------------------------------------

# bytes: a tree or map file (YAML or JSON). The largest bundled one is 5 kB; a hand-drawn map
# of thousands of walls fits in 1 MiB, and parsing 1 MiB takes well under a second.
MAX_YAML_BYTES = 1 << 20
# bytes: a world-model JSON (hundreds of rooms and thousands of mapped walls fit in 8 MiB).
MAX_JSON_BYTES = 8 << 20
# bytes: a run log (a 10-minute bundled run writes ~7 MB; 1 GiB is over an hour at 20 Hz).
MAX_RUN_LOG_BYTES = 1 << 30
# bytes: one decompressed frame of a run log (a header with a large raster map's walls is a
# few MB; a zlib bomb of a few kB could otherwise expand to gigabytes).
MAX_FRAME_BYTES = 64 << 20

# --- YAML -------------------------------------------------------------------------------

# nodes (scalars, mappings, sequences, aliases expanded): 130x the largest bundled file,
# yet every loader stage walks 50,000 nodes in well under a second.
MAX_YAML_NODES = 50_000
# nesting levels of mappings and sequences: 3x the deepest bundled tree (a decorator costs two
# levels: its mapping and its 'child:'); far below the parser's C stack (100,000 levels
# crash libyaml's composer).
MAX_YAML_DEPTH = 64
# alias uses ("*name") in one file: sharing a few parameter blocks needs a handful; a
# "billion laughs" needs many (its expansion is bounded by MAX_YAML_NODES anyway).
MAX_YAML_ALIASES = 256
# characters of one scalar: a description is a sentence; Python refuses int() of > 4300 digits.
MAX_SCALAR_CHARS = 10_000

# --- JSON -------------------------------------------------------------------------------

# nesting levels of arrays and objects (a world model is <= 6 deep; json.loads recurses).
MAX_JSON_DEPTH = 64
# digits of one number: a float64 needs 17 significant digits; int() of a 5000-digit number
# raises (and parsing longer ones takes quadratic time).
MAX_NUMBER_DIGITS = 40

# --- geometry ---------------------------------------------------------------------------

# m: any coordinate of a map, an object, an annotation or a world model. The course's
# buildings span tens of metres; beyond 100 km the float32 pictures and the simulator's
# ray casts lose the millimetres they need (and 1e300 overflows their arithmetic).
MAX_COORD_M = 1e5
# pixels of a raster map (4096 x 4096: 102 m x 102 m at the EMC's 0.025 m/px), checked from
# the image header before its pixels are decoded.
MAX_IMAGE_PIXELS = 4096 * 4096


def refuse(file: str | Path, message: str, where: str = "", line: int | None = None) -> InputError:
    return InputError([Problem(str(file), line, where, message)])


def read_bytes_bounded(path: str | Path, limit: int, what: str = "file") -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes; ``InputError`` otherwise."""
    p = Path(path)
    try:
        if not p.exists():
            raise refuse(p, f"{what} not found")
        if not p.is_file():
            raise refuse(p, f"not a regular file (a folder, device or pipe): cannot read a {what}")
        size = p.stat().st_size
        if size > limit:
            raise refuse(p, f"{what} is {size:,} bytes, more than the limit of {limit:,} bytes")
        with p.open("rb") as f:
            data = f.read(limit + 1)
    except OSError as exc:
        raise refuse(p, f"cannot read the {what}: {exc.strerror or exc}") from None
    if len(data) > limit:  # grew while read
        raise refuse(p, f"{what} is more than the limit of {limit:,} bytes")
    return data


def read_text_bounded(path: str | Path, limit: int, what: str = "file") -> str:
    """The UTF-8 text of a regular file of at most ``limit`` bytes; ``InputError`` otherwise."""
    data = read_bytes_bounded(path, limit, what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise refuse(path, f"not UTF-8 text (byte {exc.start})", line=line) from None


_JSON_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)
_LONG_NUMBER = re.compile("[0-9]{" + str(MAX_NUMBER_DIGITS + 1) + ",}")


def check_json_text(text: str, file: str) -> None:
    """Refuse JSON nested deeper than ``MAX_JSON_DEPTH`` or with a number longer than
    ``MAX_NUMBER_DIGITS`` digits, before a parser sees it (``InputError`` with the line)."""
    bare = _JSON_STRING.sub(lambda m: '""' + "\n" * m.group(0).count("\n"), text)
    raw = np.frombuffer(bare.encode("utf-8", "replace"), dtype=np.uint8)
    if raw.size:
        step = np.isin(raw, (ord("["), ord("{"))).astype(np.int32) - np.isin(
            raw, (ord("]"), ord("}"))
        ).astype(np.int32)
        depth = np.cumsum(step)
        deepest = int(depth.max())
        if deepest > MAX_JSON_DEPTH:
            at = int(np.argmax(depth > MAX_JSON_DEPTH))
            line = bare.encode("utf-8", "replace")[:at].count(b"\n") + 1
            raise refuse(
                file,
                f"JSON nested {deepest} levels deep, more than the limit of {MAX_JSON_DEPTH}",
                line=line,
            )
    long = _LONG_NUMBER.search(bare)
    if long is not None:
        line = bare[: long.start()].count("\n") + 1
        raise refuse(
            file,
            f"a number of {len(long.group(0))} digits, more than the limit of {MAX_NUMBER_DIGITS}",
            line=line,
        )


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a JSON number")


def load_json(text: str, file: str) -> Any:
    """``json.loads`` after ``check_json_text``, with NaN and Infinity refused; any refusal is
    an ``InputError`` with the line."""
    check_json_text(text, file)
    try:
        return json.loads(text, parse_constant=_no_constant)
    except json.JSONDecodeError as exc:
        raise refuse(file, f"not valid JSON: {exc.msg}", line=exc.lineno) from None
    except (ValueError, RecursionError) as exc:
        raise refuse(file, f"not valid JSON: {exc}") from None


def coordinate_problem(value: float) -> str | None:
    """Why a coordinate cannot be used (non-finite or beyond ``MAX_COORD_M``), or None."""
    if not math.isfinite(value):
        return f"{value} is not a finite number"
    if abs(value) > MAX_COORD_M:
        return f"{value:g} m is beyond the coordinate limit of +-{MAX_COORD_M:g} m"
    return None


# --- run settings (tree headers and the run options) --------------------------------------

# Hz: the team's control loops ran at 10-20 Hz; below 1 Hz the robot drives 0.5 m blind
# between ticks, above 100 Hz the 10-Hz-class laser repeats itself and a run crawls.
MIN_TICK_HZ = 1.0
MAX_TICK_HZ = 100.0
# s: the challenges last 5 and 10 minutes; an hour of simulated time is a generous ceiling.
MAX_TIME_LIMIT_S = 3600.0
# seeds: numpy's generators take any non-negative integer; 2**63 keeps it an int64.
MAX_SEED = 2**63 - 1
