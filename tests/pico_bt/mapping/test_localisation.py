"""Localisation against ground truth: synthetic scans (ray cast from a true pose, noise) and
a perturbed odometry guess; rejection and fallback; wall accumulation; and, when the
simulator is there, a scripted drive through every room of the default hospital."""

from __future__ import annotations

import importlib.util
import math

import numpy as np
import pytest

from pico_bt.core.io import PICO_ANGLE_MIN, PICO_BEAMS, OdometryData
from pico_bt.mapping.localisation import (
    Localiser,
    LocaliserParams,
    MatchParams,
    MatchStatus,
    build_wall_index,
    compose,
    correction_due,
    initial_state,
    lines_to_global,
    localise_step,
    match_scan,
    merge_walls,
    nearest_walls,
    pose_difference,
    predict,
    relative,
    scan_segments,
    transform_points,
    wrap_angle,
)
from pico_bt.sim.laser import cast_rays
from pico_bt.worlds.maps import WorldMap, load_map, point_segment_distance
from tests.paths import PROJECT

MAPS = PROJECT / "maps"
ANGLES = PICO_ANGLE_MIN + 4.0 / 999.0 * np.arange(PICO_BEAMS)
NOISE = 0.01  # m, the EMC simulator's uniform laser noise (half-width)
POS_TOL = 0.02  # m
ANG_TOL = math.radians(1.0)


@pytest.fixture(scope="module")
def hospital() -> WorldMap:
    return load_map(MAPS / "hospital.yaml")


def synthetic_scan(
    walls: np.ndarray, pose: np.ndarray, rng: np.random.Generator, noise: float = NOISE
) -> np.ndarray:
    """Robot-frame points of PICO's laser at ``pose`` (uniform noise, 10 m range)."""
    r = cast_rays(pose[:2], ANGLES + pose[2], walls, max_range=10.0)
    ok = np.isfinite(r)
    r = r[ok] + rng.uniform(-noise, noise, int(ok.sum()))
    a = ANGLES[ok]
    return np.column_stack([r * np.cos(a), r * np.sin(a)])


def error(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    d = pose_difference(a, b)
    return math.hypot(d[0], d[1]), abs(float(d[2]))


# --- poses ------------------------------------------------------------------------------


def test_compose_and_relative_are_inverse() -> None:
    a = np.array([1.0, -2.0, 2.5])
    b = np.array([0.3, 0.4, -1.0])
    np.testing.assert_allclose(relative(a, compose(a, b)), b, atol=1e-12)
    assert wrap_angle(3 * math.pi) == pytest.approx(-math.pi)
    np.testing.assert_allclose(
        transform_points(np.array([1.0, 0.0, math.pi / 2]), np.array([[1.0, 0.0]])),
        [[1.0, 1.0]],
        atol=1e-12,
    )


def test_nearest_walls_brute_force_and_kd_tree_agree(hospital: WorldMap) -> None:
    rng = np.random.default_rng(3)
    q = rng.uniform([0, -6], [11, 3.7], size=(400, 2))
    small = nearest_walls(build_wall_index(hospital.walls), q[:10])  # brute force
    big = nearest_walls(build_wall_index(hospital.walls), q, reach=0.5)  # k-d tree path
    brute = np.array([point_segment_distance(p, hospital.walls).min() for p in q])
    near = brute <= 0.5
    np.testing.assert_allclose(big.distance[near], brute[near], atol=1e-9)
    assert np.all(big.segment[~near] == -1)
    np.testing.assert_allclose(small.distance, brute[:10], atol=1e-9)


def reference_nearest_walls(walls: np.ndarray, q: np.ndarray, reach: float) -> tuple:
    """The every-segment comparison as written before the segment terms were kept in the
    index: what ``nearest_walls`` must answer bit for bit (segment, closest, normal, distance)."""
    rows = np.arange(len(q))
    qx, qy = q[:, 0:1], q[:, 1:2]
    ax, ay = walls[:, 0], walls[:, 1]
    dx, dy = walls[:, 2] - ax, walls[:, 3] - ay
    len2 = dx * dx + dy * dy
    t_all = ((qx - ax) * dx + (qy - ay) * dy) / np.where(len2 > 0.0, len2, 1.0)
    np.clip(t_all, 0.0, 1.0, out=t_all)
    ex, ey = qx - (ax + t_all * dx), qy - (ay + t_all * dy)
    d2_all = ex * ex + ey * ey
    seg = np.argmin(d2_all, axis=1)
    t, dist = t_all[rows, seg], np.sqrt(d2_all[rows, seg])
    seg = np.where(np.isfinite(dist) & (dist <= reach), seg, -1)
    dist = np.where(seg >= 0, dist, np.inf)
    ws = walls[np.maximum(seg, 0)]
    d = ws[:, 2:4] - ws[:, 0:2]
    closest = ws[:, 0:2] + t[:, None] * d
    line_n = (
        np.column_stack([-d[:, 1], d[:, 0]])
        / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)[:, None]
    )
    to_q = q - closest
    lq = np.hypot(to_q[:, 0], to_q[:, 1])
    use_dir = ((t <= 0.0) | (t >= 1.0)) & (lq > 1e-6)
    normal = np.where(use_dir[:, None], to_q / np.maximum(lq, 1e-12)[:, None], line_n)
    return seg, closest, normal, dist


@pytest.mark.parametrize("name", ["hospital.yaml", "hospital_chain.yaml", "escape_room.yaml"])
def test_nearest_walls_answers_bit_for_bit_what_it_did(name: str) -> None:
    """On scans cast in the bundled maps from a guess off the truth (as the matcher's
    iterations see them), ties included (a wall given twice: the first one wins)."""
    walls = np.asarray(load_map(MAPS / name).walls, dtype=float).reshape(-1, 4)
    walls = np.vstack([walls, walls[:3]])  # equally near duplicates
    index = build_wall_index(walls)
    lo, hi = walls[:, 0:2].min(axis=0), walls[:, 0:2].max(axis=0)
    rng = np.random.default_rng(11)
    for _ in range(30):
        pose = np.array([*rng.uniform(lo, hi), rng.uniform(-np.pi, np.pi)])
        pts = synthetic_scan(walls, pose, rng)[: 60_000 // len(walls)]  # the every-segment path
        q = transform_points(pose + rng.normal(0.0, [0.1, 0.1, 0.05]), pts)
        for reach in (np.inf, 0.5, 0.1):
            got = nearest_walls(index, q, reach)
            want = reference_nearest_walls(walls, q, reach)
            for field, ref in zip(("segment", "closest", "normal", "distance"), want, strict=True):
                x = getattr(got, field)
                assert x.shape == ref.shape and x.tobytes() == ref.tobytes(), (name, field)
            assert (got.segment < len(walls) - 3).all()  # a duplicate never wins the tie


# --- scan matching on synthetic scans ---------------------------------------------------

TRUE_POSES = [
    (0.8, 0.1, 0.3),  # hallway near the parking wall: end wall + side walls
    (3.0, 2.2, 1.2),  # room A
    (4.0, -2.0, -2.5),  # room C
    (8.0, -5.0, 0.6),  # room E (nested)
    (9.0, -0.2, -1.57),  # hallway, facing D's door
]


@pytest.mark.parametrize("true", TRUE_POSES)
def test_a_perturbed_guess_is_corrected_to_2_cm_and_1_degree(
    hospital: WorldMap, true: tuple[float, float, float]
) -> None:
    rng = np.random.default_rng(7)
    t = np.array(true)
    pts = synthetic_scan(hospital.walls, t, rng)
    guess = t + np.array([0.12, -0.1, math.radians(5.0)])
    prior = np.diag([0.1, 0.1, 0.1]) ** 2
    m = match_scan(pts, hospital.walls, guess, prior)
    assert m.status is MatchStatus.OK, m.reason
    pos, ang = error(m.pose, t)
    assert pos <= POS_TOL and ang <= ANG_TOL
    # the covariance is honest to within the floor: the true error is inside 3 sigma
    d = pose_difference(m.pose, t)
    assert float(d @ np.linalg.solve(m.covariance, d)) < 3.0**2 * 3
    assert m.inlier_ratio > 0.95 and m.rms < 0.01


def test_a_featureless_corridor_is_corrected_across_but_not_along(hospital: WorldMap) -> None:
    walls = np.array([[-30.0, -0.7, 30.0, -0.7], [-30.0, 0.7, 30.0, 0.7]])
    t = np.array([0.0, 0.15, 0.1])
    pts = synthetic_scan(walls, t, np.random.default_rng(1))
    guess = t + np.array([0.2, -0.08, 0.05])
    m = match_scan(pts, walls, guess, np.diag([0.1, 0.1, 0.1]) ** 2)
    assert m.status is MatchStatus.PARTIAL and m.accepted
    (weak,) = m.weak_directions
    assert abs(weak[0]) > 0.99  # the corridor's axis
    d = pose_difference(m.pose, t)
    assert abs(d[1]) < POS_TOL and abs(d[2]) < ANG_TOL  # across and heading: corrected
    assert d[0] == pytest.approx(0.2, abs=0.01)  # along: stays with odometry
    assert math.sqrt(m.covariance[0, 0]) > 0.05 > 5 * math.sqrt(m.covariance[1, 1])


def test_a_scan_of_another_place_is_rejected(hospital: WorldMap) -> None:
    rng = np.random.default_rng(2)
    pts = synthetic_scan(hospital.walls, np.array([3.0, 2.2, 1.2]), rng)  # seen in room A
    odometry = np.diag([0.1, 0.1, 0.1]) ** 2
    m = match_scan(pts, hospital.walls, np.array([8.0, -5.0, 0.0]), odometry)  # believed in E
    assert m.status is MatchStatus.REJECTED
    assert m.reason
    np.testing.assert_array_equal(m.pose, [8.0, -5.0, 0.0])


def test_a_scan_mostly_off_the_map_is_rejected_for_its_inlier_ratio(hospital: WorldMap) -> None:
    rng = np.random.default_rng(4)
    t = np.array([3.0, 2.2, 1.2])
    pts = synthetic_scan(hospital.walls, t, rng)
    partial_map = hospital.walls[[8]]  # only room A's west/north polyline start: one wall
    m = match_scan(pts, partial_map, t)
    assert m.status is MatchStatus.REJECTED and "inlier ratio" in m.reason


def test_an_implausible_jump_for_the_odometry_uncertainty_is_rejected(hospital: WorldMap) -> None:
    rng = np.random.default_rng(5)
    t = np.array([8.0, -5.0, 0.6])
    pts = synthetic_scan(hospital.walls, t, rng)
    guess = t + np.array([0.25, 0.0, 0.0])
    tight = np.diag([0.005, 0.005, 0.002]) ** 2  # odometry claims to know better
    m = match_scan(
        pts, hospital.walls, guess, tight, MatchParams(covariance_floor=(0.001, 0.001, 0.001))
    )
    assert m.status is MatchStatus.REJECTED and "implausible" in m.reason


def test_too_few_points_and_no_walls_are_rejected(hospital: WorldMap) -> None:
    g = np.zeros(3)
    assert "too few" in match_scan(np.zeros((5, 2)), hospital.walls, g).reason
    assert "no walls" in match_scan(np.ones((100, 2)), np.zeros((0, 4)), g).reason


# --- the localiser ----------------------------------------------------------------------


def test_predict_composes_odometry_deltas_and_grows_the_covariance() -> None:
    st = initial_state((1.0, 1.0, math.pi / 2))
    st = predict(st, OdometryData(5.0, 5.0, 0.0, 0.0))  # first odometry: reference only
    np.testing.assert_allclose(st.pose, [1.0, 1.0, math.pi / 2])
    cov0 = st.covariance.copy()
    st = predict(st, OdometryData(5.5, 5.0, 0.2, 0.1))  # 0.5 m forward in odometry frame
    np.testing.assert_allclose(st.pose, [1.0, 1.5, math.pi / 2 + 0.2], atol=1e-12)
    assert np.all(np.linalg.eigvalsh(st.covariance - cov0) > 0)
    assert st.driven == pytest.approx(0.5) and st.turned == pytest.approx(0.2)


def test_corrections_are_due_at_least_every_0_2_m_and_in_long_turns() -> None:
    p = LocaliserParams()
    assert p.correct_every <= 0.2 and p.correct_every_turn <= 0.3
    st = initial_state((0.0, 0.0, 0.0))
    assert correction_due(st, p)  # never matched yet
    from dataclasses import replace

    from pico_bt.mapping.localisation import ScanMatch

    ok = ScanMatch(MatchStatus.OK, np.zeros(3), np.eye(3), 0.0, 1.0, 100, 100, 3, np.zeros((0, 3)))
    st = replace(st, last_match=ok, driven=p.correct_every - 1e-3)
    assert not correction_due(st, p)
    assert correction_due(replace(st, driven=p.correct_every), p)
    assert correction_due(replace(st, turned=p.correct_every_turn), p)
    assert correction_due(replace(st, fallback=True), p)


def test_localiser_follows_a_drifting_odometry_and_flags_the_fallback(hospital: WorldMap) -> None:
    """Drive down the hallway with odometry that over-reads 5 % and drifts; the laser holds
    the pose; a blinded laser (no walls) falls back to odometry, flagged, then recovers."""
    rng = np.random.default_rng(11)
    index = build_wall_index(hospital.walls)
    loc = Localiser((0.6, 0.0, 0.0))
    true = np.array([0.6, 0.0, 0.0])
    odom = np.zeros(3)
    worst = 0.0
    for k in range(80):
        step = np.array([0.1, 0.0, 0.01 * math.sin(k / 5)])
        true = compose(true, step)
        odom = compose(odom, step * np.array([1.05, 1.0, 1.0]) + np.array([0.0, 0.002, 0.004]))
        blind = 40 <= k < 44  # nothing mapped to match against: every match fails
        pts = synthetic_scan(hospital.walls, true, rng)
        st = loc.step(odom, pts, np.zeros((0, 4)) if blind else index)
        if blind:
            assert st.fallback and st.last_match is not None
            assert st.last_match.status is MatchStatus.REJECTED
            continue
        assert not st.fallback, st.last_match.reason if st.last_match else ""
        worst = max(worst, error(st.pose, true)[0])
    assert worst <= POS_TOL
    raw = compose(np.array([0.6, 0.0, 0.0]), odom)
    assert error(raw, true)[0] > 10 * worst  # odometry alone is far off


def test_a_rejected_match_falls_back_to_odometry_flagged(hospital: WorldMap) -> None:
    rng = np.random.default_rng(12)
    st = initial_state((3.0, 2.2, 1.2))
    st = localise_step(
        st,
        np.zeros(3),
        synthetic_scan(hospital.walls, np.array([3.0, 2.2, 1.2]), rng),
        hospital.walls,
    )
    assert st.corrections == 1 and not st.fallback
    cov = st.covariance.copy()
    # odometry says 0.3 m forward; the scan is of room E (a kidnapping): rejected
    pts = synthetic_scan(hospital.walls, np.array([8.0, -5.0, 0.6]), rng)
    st = localise_step(st, np.array([0.3, 0.0, 0.0]), pts, hospital.walls)
    assert st.fallback and st.rejections == 1
    assert st.last_match is not None and st.last_match.status is MatchStatus.REJECTED
    np.testing.assert_allclose(
        st.pose, compose(np.array([3.0, 2.2, 1.2]), np.array([0.3, 0.0, 0.0])), atol=0.02
    )
    assert np.trace(st.covariance) > np.trace(cov)  # uncertainty keeps growing
    assert correction_due(st)  # retried at the next scan


# --- walls from fitted lines ------------------------------------------------------------


def test_collinear_overlapping_lines_merge_and_door_gaps_stay_open() -> None:
    walls = np.array([[0.0, 0.7, 2.0, 0.7]])
    lines = np.array(
        [
            [1.5, 0.72, 3.0, 0.71],  # overlaps: extends the wall
            [3.08, 0.7, 4.0, 0.7],  # 8 cm gap: bridged (noise, not a door)
            [4.6, 0.7, 6.0, 0.7],  # 0.6 m gap: a door, stays open
            [0.0, 0.85, 1.0, 0.85],  # parallel 15 cm away: another wall
            [2.0, 0.0, 2.0, 0.6],  # perpendicular
            [7.0, 0.0, 7.05, 0.0],  # too short to keep
        ]
    )
    out = merge_walls(walls, lines)
    assert len(out) == 4
    long = out[np.argmax(np.hypot(out[:, 2] - out[:, 0], out[:, 3] - out[:, 1]))]
    xs = sorted([long[0], long[2]])
    assert xs[0] == pytest.approx(0.0, abs=0.01) and xs[1] == pytest.approx(4.0, abs=0.01)
    assert abs(long[1] - 0.7) < 0.02 and abs(long[3] - 0.7) < 0.02
    assert merge_walls(np.zeros((0, 4)), np.zeros((0, 4))).shape == (0, 4)


def test_a_line_bridging_two_walls_joins_them() -> None:
    walls = np.array([[0.0, 0.0, 1.0, 0.0], [1.5, 0.0, 2.5, 0.0]])
    out = merge_walls(walls, np.array([[0.8, 0.01, 1.7, 0.0]]))
    assert out.shape == (1, 4)
    assert sorted([out[0, 0], out[0, 2]]) == pytest.approx([0.0, 2.5], abs=0.01)


def test_lines_to_global_and_scan_segments() -> None:
    g = lines_to_global(np.array([1.0, 0.0, math.pi / 2]), np.array([[1.0, 0.0, 2.0, 0.0]]))
    np.testing.assert_allclose(g, [[1.0, 1.0, 1.0, 2.0]], atol=1e-12)
    pts = np.array([[1.0, 0.0], [1.0, 0.1], [1.0, 0.2], [3.0, 2.0], [3.0, 2.1], [30.0, 0.0]])
    segs = scan_segments(pts, max_gap=0.3, max_range=10.0)
    assert segs.shape == (3, 4)


# --- the simulator: a scripted drive through every room ---------------------------------

HAS_SIM = importlib.util.find_spec("pico_bt.sim.simio") is not None
# Waypoints through the doors of maps/hospital.yaml: every room, E through D, back to start.
# fmt: off
TOUR = [
    (2.9, 0.0), (2.9, 1.3), (3.0, 2.2), (2.9, 1.3), (2.9, 0.0),  # A
    (5.0, 0.0), (5.0, -1.3), (4.0, -2.2), (5.0, -1.3), (5.0, 0.0),  # C
    (5.95, 0.0), (5.95, 1.3), (6.2, 2.2), (5.95, 1.3), (5.95, 0.0),  # B
    (9.0, 0.0), (9.0, -1.3), (7.4, -2.9), (7.4, -4.4), (8.0, -5.0),  # D, then E
    (7.4, -4.4), (7.4, -2.9), (9.0, -1.3), (9.0, 0.0), (0.8, 0.0),  # back to the start
]
# fmt: on
DRIVE_SPEED = 0.4  # m/s
CONTROL_PERIOD = 0.1  # s
SIM_POS_TOL = 0.05  # m, target throughout the drive
SIM_ANG_TOL = math.radians(2.0)


def drive_tour(world: WorldMap, seed: int, build_map: bool) -> dict[str, float]:
    """Drive the tour with the simulator, steering on the localised pose; returns the worst
    localisation and raw-odometry errors against the simulator's true pose."""
    from pico_bt.core.scan import scan_to_points
    from pico_bt.perception.lines import fit_lines
    from pico_bt.sim.simio import SimIO

    io = SimIO(world, "realistic", seed)
    s = world.start
    start = np.array([s.x, s.y, s.yaw])
    params = LocaliserParams()
    st = initial_state(start, params)
    walls = world.walls if not build_map else np.zeros((0, 4))
    index = build_wall_index(walls)
    worst = {"pos": 0.0, "ang": 0.0, "odom_pos": 0.0, "odom_ang": 0.0}
    wp = 0
    t = 0.0
    while wp < len(TOUR):
        assert t < 300.0, f"tour not finished: stuck before waypoint {wp}"
        laser, odom = io.read_laser_data(), io.read_odometry_data()
        pts = scan_to_points(laser) if laser is not None else None
        if not build_map:
            st = localise_step(st, odom, pts, index, params)
        else:
            if odom is not None:
                st = predict(st, odom, params)
            if pts is not None and (len(walls) == 0 or correction_due(st, params)):
                if len(walls):
                    st = localise_step(st, None, pts, index, params, force=True)
                if len(walls) == 0 or (st.last_match is not None and st.last_match.accepted):
                    lines = np.array([[*ln.start, *ln.end] for ln in fit_lines(pts)]).reshape(-1, 4)
                    walls = merge_walls(walls, lines_to_global(st.pose, lines))
                    index = build_wall_index(walls)
        if odom is not None:
            truth = np.array(io.truth.pose)
            pos, ang = error(st.pose, truth)
            raw = compose(start, np.array([odom.x, odom.y, odom.a]))
            opos, oang = error(raw, truth)
            worst = {
                "pos": max(worst["pos"], pos),
                "ang": max(worst["ang"], ang),
                "odom_pos": max(worst["odom_pos"], opos),
                "odom_ang": max(worst["odom_ang"], oang),
            }
        p = st.pose
        d = np.asarray(TOUR[wp]) - p[:2]
        dist = float(np.hypot(*d))
        if dist < 0.05:
            wp += 1
            continue
        v = d / dist * min(DRIVE_SPEED, dist + 0.05)
        c, sn = math.cos(p[2]), math.sin(p[2])
        turn = wrap_angle(math.atan2(d[1], d[0]) - p[2]) if dist > 0.3 else 0.0
        io.send_base_reference(
            c * v[0] + sn * v[1], -sn * v[0] + c * v[1], max(-1.0, min(1.0, 1.5 * turn))
        )
        io.sleep(CONTROL_PERIOD)
        t += CONTROL_PERIOD
    assert io.truth.collisions == 0
    return worst


@pytest.mark.skipif(not HAS_SIM, reason="pico_bt.sim.simio (the simulator) is not there yet")
def test_sim_tour_of_the_hospital_localised_against_the_known_map(hospital: WorldMap) -> None:
    w = drive_tour(hospital, seed=0, build_map=False)
    print(
        f"\nknown map: localised error max {w['pos'] * 100:.1f} cm / {math.degrees(w['ang']):.2f} deg; "
        f"raw odometry max {w['odom_pos'] * 100:.1f} cm / {math.degrees(w['odom_ang']):.2f} deg"
    )
    assert w["pos"] <= SIM_POS_TOL and w["ang"] <= SIM_ANG_TOL
    assert w["odom_pos"] > 4 * SIM_POS_TOL  # the realistic profile's odometry does drift


@pytest.mark.skipif(not HAS_SIM, reason="pico_bt.sim.simio (the simulator) is not there yet")
def test_sim_tour_of_the_hospital_with_walls_mapped_as_it_goes(hospital: WorldMap) -> None:
    """Phase 1: no map; walls accumulate from the lines fitted in each corrected scan."""
    pytest.importorskip("pico_bt.perception.lines")
    w = drive_tour(hospital, seed=1, build_map=True)
    print(
        f"\nmapped as it goes: localised error max {w['pos'] * 100:.1f} cm / "
        f"{math.degrees(w['ang']):.2f} deg; raw odometry max {w['odom_pos'] * 100:.1f} cm / "
        f"{math.degrees(w['odom_ang']):.2f} deg"
    )
    assert w["pos"] <= SIM_POS_TOL and w["ang"] <= SIM_ANG_TOL
