"""Raster map images: read within the pixel limit, and traced into wall/free boundaries.

``read_image`` opens a PNG or PGM lazily, refuses one with more than ``MAX_IMAGE_PIXELS``
pixels from its header before any pixel is decoded (a 90 kB PNG can declare 20000 x 20000
pixels: Pillow's decompression-bomb guard would otherwise raise mid-load), and gives its
grey levels (and its alpha channel, when it has one). ``boundary_edges`` traces the
boundary between wall and free pixels and merges collinear runs of pixel edges, so a
straight wall of n pixels is one segment, in pixel-edge units; each map format maps those
to the world in its own frame (``maps``: EMC heightmaps, ``ros_maps``: map_server).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from pico_bt.core.io import FloatArray
from pico_bt.core.limits import MAX_IMAGE_PIXELS
from pico_bt.core.problems import InputError
from pico_bt.core.yaml_source import LineIndex


def read_image(path: Path, index: LineIndex, key: str) -> tuple[np.ndarray, np.ndarray | None]:
    """The grey levels (uint8, rows from the top) and the alpha channel (or None) of an
    image; ``InputError`` at ``key`` of the file that names it when it cannot be used."""
    from PIL import Image, UnidentifiedImageError

    def refuse(message: str) -> InputError:
        return InputError([index.problem((key,), message)])

    if not path.exists():
        raise refuse(f"image not found: {path}")
    if not path.is_file():
        raise refuse(f"image is not a regular file: {path}")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(path) as im:
                w, h = im.size
                if w * h > MAX_IMAGE_PIXELS:
                    raise refuse(
                        f"image {path.name} is {w} x {h} = {w * h:,} pixels, more than the "
                        f"limit of {MAX_IMAGE_PIXELS:,}"
                    )
                if w == 0 or h == 0:
                    raise refuse(f"image {path.name} has no pixels")
                alpha = np.asarray(im.getchannel("A")) if "A" in im.getbands() else None
                gray = np.asarray(im.convert("L"))
    except InputError:
        raise
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as exc:
        raise refuse(f"image {path.name} is too large to decode: {exc}") from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError) as exc:
        raise refuse(f"image is not a readable grayscale picture: {exc}") from None
    return gray, alpha


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Half-open index runs [start, stop) where ``mask`` is True."""
    m = np.concatenate([[False], mask.astype(bool), [False]])
    d = np.diff(m.astype(np.int8))
    starts = np.flatnonzero(d == 1)
    stops = np.flatnonzero(d == -1)
    return list(zip(starts.tolist(), stops.tolist(), strict=True))


def boundary_edges(wall: np.ndarray) -> FloatArray:
    """Wall/free pixel boundaries of a boolean wall image as merged segments
    ``(c1, r1, c2, r2)`` in pixel-edge units (column edge c is left of column c, row edge r
    above row r): first the horizontal runs, row edge by row edge, then the vertical ones."""
    segs: list[tuple[float, float, float, float]] = []
    diff_rows = wall[1:, :] != wall[:-1, :]  # (h-1, w): the edge above row i+1
    for i in np.flatnonzero(diff_rows.any(axis=1)):
        r = int(i) + 1
        for c0, c1 in _runs(diff_rows[i]):
            segs.append((c0, r, c1, r))
    diff_cols = wall[:, 1:] != wall[:, :-1]  # (h, w-1): the edge left of column j+1
    for j in np.flatnonzero(diff_cols.any(axis=0)):
        c = int(j) + 1
        for r0, r1 in _runs(diff_cols[:, j]):
            segs.append((c, r0, c, r1))
    return np.asarray(segs, dtype=float).reshape(-1, 4)
