"""Vector maps drawn as EMC heightmaps with the course maps' imperfections, loaded back."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from pico_bt.worlds.generation import write_map
from pico_bt.worlds.maps import heightmap_segments, load_map
from pico_bt.worlds.raster import (
    FREE,
    RasterStyle,
    centre_on_origin,
    disc_mask,
    frame_for,
    mask_of_polygon,
    rasterize,
)

ROOM = np.array([[-2.0, -1.5], [2.0, -1.5], [2.0, 1.5], [-2.0, 1.5]])
WALLS = np.hstack([ROOM, np.roll(ROOM, -1, axis=0)])  # a closed 4 x 3 m room
COURSE = RasterStyle(
    wall_px=(1, 4), antialias=0.5, jagged=0.05, notches=8, stubs=6, stray_pixels=20, stray_pieces=4
)


def _closed(img: np.ndarray, x: float, y: float) -> bool:
    """The free region holding (x, y) does not reach the image border."""
    labels, _ = ndimage.label(img == FREE)
    frame = frame_for(WALLS, 0.025)
    r, c = frame.pixel(x, y)
    mine = labels == labels[r, c]
    return not (mine[0].any() or mine[-1].any() or mine[:, 0].any() or mine[:, -1].any())


@pytest.mark.parametrize("seed", range(5))
def test_a_roughened_room_stays_closed_and_near_its_walls(seed: int) -> None:
    rng = np.random.default_rng(seed)
    frame = frame_for(WALLS, COURSE.resolution)
    inside = mask_of_polygon(frame, ROOM, grow=0.1)
    img, frame = rasterize(WALLS, [], rng, COURSE, inside=inside)
    assert _closed(img, 0.0, 0.0)
    segs = heightmap_segments(img < FREE, frame.resolution)
    # every traced edge inside the room lies within 4 px + one bump of a drawn wall
    mid = (segs[:, :2] + segs[:, 2:]) / 2
    inner = np.all(np.abs(mid) < [1.9, 1.4], axis=1)
    assert not inner.any(), mid[inner][:5]  # nothing scattered inside the room


def test_stray_pixels_and_pieces_stay_outside_the_rooms() -> None:
    frame = frame_for(WALLS, 0.025)
    inside = mask_of_polygon(frame, ROOM, grow=0.1)
    plain, _ = rasterize(WALLS, [], np.random.default_rng(1), RasterStyle())
    messy, _ = rasterize(
        WALLS,
        [],
        np.random.default_rng(1),
        RasterStyle(stray_pixels=50, stray_pieces=5),
        inside=inside,
    )
    added = (messy < FREE) & (plain == FREE)
    assert added.sum() >= 50 and not (added & inside).any()


def test_keep_free_is_never_drawn_on() -> None:
    frame = frame_for(WALLS, 0.025)
    keep = disc_mask(frame, 1.75, 0.0, 0.3)  # a disc over the east wall's inner face
    for seed in range(5):
        # the same seed draws the same walls; only the imperfections differ
        plain, _ = rasterize(WALLS, [], np.random.default_rng(seed), RasterStyle())
        rough, _ = rasterize(
            WALLS,
            [],
            np.random.default_rng(seed),
            RasterStyle(jagged=0.5, stubs=50),
            keep_free=keep,
        )
        assert np.array_equal(rough[keep], plain[keep])
        assert (rough[~keep] != plain[~keep]).any()  # the imperfections were drawn elsewhere


def test_a_seed_repeats_the_picture_and_polygons_are_filled() -> None:
    block = np.array([[0.0, 0.0], [0.3, 0.0], [0.3, 0.3], [0.0, 0.3]])
    a, frame = rasterize(WALLS, [block], np.random.default_rng(7), COURSE)
    b, _ = rasterize(WALLS, [block], np.random.default_rng(7), COURSE)
    assert np.array_equal(a, b)
    r, c = frame.pixel(0.15, 0.15)
    assert a[r, c] < FREE


def test_write_map_writes_the_picture_and_its_sidecar_together(tmp_path: Path) -> None:
    img, frame = rasterize(WALLS, [], np.random.default_rng(3), COURSE)
    doc = {
        "name": "box",
        "description": "A closed 4 x 3 m room drawn as a course heightmap.",
        "mission": "escape_room",
        "image": img,
        "resolution": frame.resolution,
        "start": {"x": 0.0, "y": 0.0, "yaw": 0.0},
    }
    out = write_map(doc, tmp_path / "box.yaml")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["box.png", "box.yaml"]
    world = load_map(out)
    assert world.walls.shape[0] > 4
    xs, ys = world.walls[:, [0, 2]], world.walls[:, [1, 3]]
    assert abs(xs.min() + 2.0) < 0.2 and abs(ys.max() - 1.5) < 0.2


def test_write_map_leaves_nothing_when_the_pair_is_refused(tmp_path: Path) -> None:
    img, _ = rasterize(WALLS, [], np.random.default_rng(3), RasterStyle())
    doc = {
        "name": "box",
        "description": "Its start is inside a wall.",
        "mission": "escape_room",
        "image": img,
        "start": {"x": 2.0, "y": 0.0, "yaw": 0.0},
    }
    from pico_bt.core.problems import InputError

    with pytest.raises(InputError):
        write_map(doc, tmp_path / "box.yaml")
    assert list(tmp_path.iterdir()) == []


def test_centre_on_origin_moves_every_point_of_a_document() -> None:
    doc = {
        "name": "n",
        "walls": [[[10.0, 4.0], [14.0, 4.0]], [[10.0, 7.0], [14.0, 7.0]]],
        "start": {"x": 11.0, "y": 5.0, "yaw": 1.0},
        "annotations": {"finish_line": [[13.0, 4.0], [13.0, 7.0]]},
    }
    walls = np.array([[10.0, 4.0, 14.0, 4.0], [10.0, 7.0, 14.0, 7.0]])
    moved, dx, dy = centre_on_origin(doc, walls)
    assert (dx, dy) == (-12.0, -5.5)
    assert moved["walls"][0] == [[-2.0, -1.5], [2.0, -1.5]]
    assert moved["start"] == {"x": -1.0, "y": -0.5, "yaw": 1.0}
    assert moved["annotations"]["finish_line"] == [[1.0, -1.5], [1.0, 1.5]]
    assert moved["name"] == "n"


@pytest.mark.parametrize("seed", range(4))
def test_notches_never_open_a_slanted_one_pixel_wall(seed: int) -> None:
    """A slanted wall one pixel thick is a staircase: the pixel at a step has the next run's
    pixel behind it, and removing it (the straight-wall notch rule alone) opens the wall."""
    a = np.radians(7.0)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    room = ROOM @ rot.T
    walls = np.hstack([room, np.roll(room, -1, axis=0)])
    style = RasterStyle(wall_px=(1, 1), notches=2000)
    img, frame = rasterize(walls, [], np.random.default_rng(seed), style)
    labels, _ = ndimage.label(img == FREE)
    r, c = frame.pixel(0.0, 0.0)
    mine = labels == labels[r, c]
    assert not (mine[0].any() or mine[-1].any() or mine[:, 0].any() or mine[:, -1].any())
    assert (img[mask_of_polygon(frame, room, grow=0.05)] < FREE).sum() > 0  # walls were drawn
