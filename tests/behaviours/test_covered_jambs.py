"""The edge of a covered sector is no door jamb (a generated hospital, seed 50, under
blanked_sector: 8 doors counted in a hallway of 5)."""

from __future__ import annotations

from pico_bt.behaviours.exploration import scan_doors
from pico_bt.behaviours.localise import scan_lines_for
from pico_bt.behaviours.standing import uncovered_doors
from pico_bt.control.drive import Pose2D
from pico_bt.core.scan import scan_to_points
from pico_bt.perception.moving_view import beside_covered
from tests.behaviours.helpers import BEAM_ANGLES, laser_at, laser_from_ranges
from tests.behaviours.hospital_helpers import small_hospital

POSE = (1.0, 0.0, 0.0)  # in the hallway, looking along it: A's door (x 2.1..2.9) on the left


def doors_of(laser):  # type: ignore[no-untyped-def]
    points = scan_to_points(laser)
    return scan_doors(points, scan_lines_for(points, None), Pose2D(*POSE))


def near(doors, x: float) -> bool:  # type: ignore[no-untyped-def]
    return any(abs(0.5 * (a[0] + b[0]) - x) < 0.3 for a, b in doors)


def test_a_covered_sector_on_a_wall_makes_no_door() -> None:
    clear = laser_at(POSE, small_hospital())
    assert near(doors_of(clear), 2.5)
    r = clear.ranges.copy()
    # someone in front of the laser: no return from the right-hand wall between x 1.9 and 3.5
    r[(BEAM_ANGLES > -1.1) & (BEAM_ANGLES < -0.4)] = 0.0
    covered = laser_from_ranges(r)
    found = doors_of(covered)
    assert any(0.5 * (a[1] + b[1]) < 0 for a, b in found)  # a 'door' in the right wall
    kept = uncovered_doors(found, POSE, covered)
    assert near(kept, 2.5) and not any(0.5 * (a[1] + b[1]) < 0 for a, b in kept)
    assert uncovered_doors(found, POSE, clear) == found


def test_beside_covered_marks_the_sector_and_its_edges() -> None:
    r = laser_at(POSE, small_hospital()).ranges.copy()
    r[300:360] = 0.0
    r[100] = 0.0  # one lost beam is no covered sector
    scan = laser_from_ranges(r)
    hit = beside_covered(BEAM_ANGLES, scan)
    assert hit[298:362].all() and not hit[290] and not hit[370] and not hit[100]
