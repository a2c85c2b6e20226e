"""The line through a door: its middle and normal from the opening's narrowest chord.

Course hospital 3600 (the grid tree, realistic): planned from a cell beside the 0.7 m door of
room B, 0.1 m off its middle, the line through the door ran 36 deg off the door's normal (the
nearest occupied cell was a wall cell beside the jamb, and the nearest one across from it
another), and PICO passed 0.11 m from a jamb where the door leaves 0.15 m. The jambs are the
ends of the narrowest chord across the opening near the cell, wherever in the door it lies.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pico_bt.behaviours.frontiers import OccupancyMap
from pico_bt.control.grid_paths import cost_field, door_line
from pico_bt.mapping.occupancy import OccupancyParams, known_window, new_grid
from tests.behaviours.grid_helpers import paint_walls, turned_cells, world

PARAMS = OccupancyParams(x_range=(-1.0, 12.0), y_range=(-6.0, 6.0))
DOOR = (2.75, 3.45)  # x of the jambs of a 0.7 m door in the hallway's north wall (y 0.7)
MIDDLE = ((DOOR[0] + DOOR[1]) / 2, 0.7)  # the door's middle (layout frame)


def hallway_and_room(turn: float, thick: float) -> OccupancyMap:
    """A hallway (x 0..6, y -0.7..0.7) and a room north of it (x 1.5..4.5, y 0.7..3) through
    the door at ``DOOR``, walls ``thick`` m thick (a raster's 1-4 px), turned ``turn`` rad."""
    frame, logodds = new_grid(PARAMS)
    lx, ly = turned_cells(frame, turn)
    hall = (lx >= 0.0) & (lx <= 6.0) & (ly >= -0.7) & (ly <= 0.7)
    room = (lx >= 1.5) & (lx <= 4.5) & (ly >= 0.7) & (ly <= 3.0)
    logodds[hall | room] = -2.0
    for k in np.arange(0.0, thick + 1e-9, 0.025):
        walls = [((0.0, -0.7 - k), (6.0, -0.7 - k)), ((-k, -0.7), (-k, 0.7))]
        walls += [((6.0 + k, -0.7), (6.0 + k, 0.7))]
        walls += [((0.0, 0.7 + k), (DOOR[0], 0.7 + k)), ((DOOR[1], 0.7 + k), (6.0, 0.7 + k))]
        walls += [((1.5 - k, 0.7), (1.5 - k, 3.0)), ((1.5, 3.0 + k), (4.5, 3.0 + k))]
        walls += [((4.5 + k, 0.7), (4.5 + k, 3.0))]
        paint_walls(frame, logodds, walls, turn)
    return OccupancyMap(frame, logodds, PARAMS)


@pytest.mark.parametrize("thick", [0.0, 0.1])
@pytest.mark.parametrize("turn_deg", [0.0, 8.7, 17.0, 30.0])
# m from the door's middle: along the door, then across it (before and behind its plane)
@pytest.mark.parametrize(
    ("dx", "dy"), [(0.0, 0.0), (-0.15, 0.0), (0.15, 0.0), (0.0, -0.15), (0.0, 0.15)]
)
def test_the_line_through_a_door_is_its_middle_and_normal_from_off_centre_cells(
    turn_deg: float, dx: float, dy: float, thick: float
) -> None:
    turn = math.radians(turn_deg)
    grid = hallway_and_room(turn, thick)
    st = grid.states()
    field = cost_field(st, grid.frame, known_window(st, margin=4), world(turn, 5.0, 0.0))
    assert field is not None
    cell = field.cell_of(world(turn, MIDDLE[0] + dx, MIDDLE[1] + dy))
    assert cell is not None
    into = world(turn, 0.0, 1.0)  # heading into the room (north in the layout)
    found = door_line(field, cell, into)
    assert found is not None
    middle, normal = found
    true_middle = world(turn, *MIDDLE)
    across = world(turn, 1.0, 0.0)
    assert abs(float((middle - true_middle) @ across)) <= 0.04, middle
    off = math.degrees(math.acos(min(1.0, float(normal @ into))))
    assert off <= 6.0, f"the line runs {off:.0f} deg off the door's normal"
