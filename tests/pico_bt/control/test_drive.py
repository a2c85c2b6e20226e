"""Drive control, checked by integrating its commands kinematically (holonomic base)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pytest

from pico_bt.control.drive import (
    DriveParams,
    Pose2D,
    Setpoint,
    braking_speed,
    drive_to_setpoint,
    pose_delta,
    to_local,
    to_move_frame,
    turn_command,
    wrap_angle,
)
from pico_bt.control.velocity_filter import is_blind_direction
from pico_bt.core.io import Command, OdometryData

P = DriveParams()
EPS = 1e-9


@dataclass
class Run:
    """A simulated move: poses in the move's frame (odometry reset at the start)."""

    poses: list[Pose2D] = field(default_factory=list)
    commands: list[Command] = field(default_factory=list)
    reached_at: int | None = None


def integrate(pose: Pose2D, cmd: Command, dt: float) -> Pose2D:
    """Exact holonomic kinematics over ``dt`` with a constant robot-frame command."""
    if abs(cmd.va) < 1e-12:
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        return Pose2D(
            pose.x + (c * cmd.vx - s * cmd.vy) * dt,
            pose.y + (s * cmd.vx + c * cmd.vy) * dt,
            pose.yaw,
        )
    th0, th1 = pose.yaw, pose.yaw + cmd.va * dt
    # integral of R(th) (vx, vy) dt with th linear in t
    ix = (math.sin(th1) - math.sin(th0)) / cmd.va
    iy = (math.cos(th0) - math.cos(th1)) / cmd.va
    dx = cmd.vx * ix - cmd.vy * iy
    dy = cmd.vx * iy + cmd.vy * ix
    return Pose2D(pose.x + dx, pose.y + dy, wrap_angle(th1))


def drive(
    goal: Setpoint, dt: float = 0.1, ticks: int = 300, start_odom: OdometryData | None = None
) -> Run:
    """Track ``goal`` (in the frame where the move began) through odometry deltas."""
    start = start_odom or OdometryData(3.0, -1.0, 2.5, 0.0)
    pose = Pose2D(0.0, 0.0, 0.0)  # truth, in the move frame
    previous = Command()
    run = Run(poses=[pose])
    for i in range(ticks):
        # the odometry the robot would report at ``pose``
        c, s = math.cos(start.a), math.sin(start.a)
        odom = OdometryData(
            start.x + c * pose.x - s * pose.y,
            start.y + s * pose.x + c * pose.y,
            start.a + pose.yaw,
            i * dt,
        )
        out = drive_to_setpoint(to_local(goal, pose_delta(start, odom)), previous, dt)
        if out.reached:
            run.reached_at = i
            assert out.command.is_stop
            return run
        run.commands.append(out.command)
        pose = integrate(pose, out.command, dt)
        run.poses.append(pose)
        previous = out.command
    return run


def assert_limits(run: Run, dt: float) -> None:
    previous = Command()
    for cmd in run.commands:
        assert abs(cmd.vx) <= P.max_vx + EPS and abs(cmd.vy) <= P.max_vy + EPS
        assert math.hypot(cmd.vx, cmd.vy) <= P.max_speed + EPS
        assert abs(cmd.va) <= P.max_va + EPS
        dv = math.hypot(cmd.vx - previous.vx, cmd.vy - previous.vy)
        assert dv <= P.max_acceleration * dt + EPS
        assert abs(cmd.va - previous.va) <= P.max_angular_acceleration * dt + EPS
        previous = cmd


# --- reaching setpoints ------------------------------------------------------------------


@pytest.mark.parametrize("dt", [0.05, 0.1, 0.2])
@pytest.mark.parametrize("goal", [Setpoint(1.0, 0.0), Setpoint(2.0, 1.0), Setpoint(0.2, -0.3)])
def test_reaches_a_position_setpoint_within_tolerance(goal: Setpoint, dt: float) -> None:
    run = drive(goal, dt)
    assert run.reached_at is not None
    end = run.poses[-1]
    assert math.hypot(end.x - goal.x, end.y - goal.y) <= P.position_tolerance
    assert_limits(run, dt)


@pytest.mark.parametrize("dt", [0.05, 0.1, 0.2])
def test_reaches_pose_while_turning_and_respects_limits(dt: float) -> None:
    goal = Setpoint(1.0, 0.5, 1.0)
    run = drive(goal, dt)
    assert run.reached_at is not None
    end = run.poses[-1]
    assert math.hypot(end.x - goal.x, end.y - goal.y) <= P.position_tolerance
    assert abs(wrap_angle(end.yaw - 1.0)) <= P.yaw_tolerance
    assert_limits(run, dt)


def test_translates_while_it_turns() -> None:
    run = drive(Setpoint(1.0, 0.5, 1.0), 0.1)
    both = [c for c in run.commands if math.hypot(c.vx, c.vy) > 0.1 and abs(c.va) > 0.3]
    assert len(both) >= 3


def test_translation_heads_toward_the_target_not_only_forward() -> None:
    out = drive_to_setpoint(Setpoint(0.0, 1.0), Command(), 0.1)
    assert out.command.vx == pytest.approx(0.0, abs=EPS)
    assert out.command.vy == pytest.approx(0.1)  # a dt = 1.0 m/s^2 * 0.1 s, from rest
    assert out.command.va == 0.0
    assert out.distance == pytest.approx(1.0)
    assert out.heading_error == 0.0


def test_saturates_at_the_speed_limit_on_a_long_move() -> None:
    run = drive(Setpoint(3.0, 0.0), 0.1)
    assert max(c.vx for c in run.commands) == pytest.approx(P.max_speed)
    assert_limits(run, 0.1)


def test_diagonal_move_keeps_the_speed_limit_on_the_norm() -> None:
    run = drive(Setpoint(3.0, 3.0), 0.1)
    assert max(math.hypot(c.vx, c.vy) for c in run.commands) == pytest.approx(P.max_speed)
    assert_limits(run, 0.1)


@pytest.mark.parametrize("dt", [0.05, 0.1, 0.2, 0.25])
@pytest.mark.parametrize("length", [0.1, 0.5, 2.0])
def test_no_overshoot_along_the_line(length: float, dt: float) -> None:
    run = drive(Setpoint(length, 0.0), dt)
    assert run.reached_at is not None
    assert max(p.x for p in run.poses) <= length + EPS
    assert all(abs(p.y) < EPS for p in run.poses)


@pytest.mark.parametrize("dt", [0.05, 0.1, 0.2])
def test_no_overshoot_of_the_final_yaw(dt: float) -> None:
    run = drive(Setpoint(0.0, 0.0, 2.0), dt)
    assert run.reached_at is not None
    assert max(p.yaw for p in run.poses) <= 2.0 + EPS
    assert_limits(run, dt)


def test_target_behind_turns_first_and_never_drives_into_the_unseen_rear() -> None:
    run = drive(Setpoint(-1.0, 0.0), 0.1)
    assert run.reached_at is not None
    first = run.commands[0]
    assert (first.vx, first.vy) == (0.0, 0.0) and first.va > 0.0
    assert not any(is_blind_direction(c.vx, c.vy) for c in run.commands)


def test_pose_behind_with_yaw_never_drives_into_the_unseen_rear() -> None:
    run = drive(Setpoint(-0.5, 0.3, math.pi), 0.1)
    assert run.reached_at is not None
    assert not any(is_blind_direction(c.vx, c.vy) for c in run.commands)
    assert abs(wrap_angle(run.poses[-1].yaw - math.pi)) <= P.yaw_tolerance


# --- reach tolerance, both sides ---------------------------------------------------------


def test_position_just_inside_tolerance_is_reached_and_stops() -> None:
    out = drive_to_setpoint(Setpoint(0.029, 0.0), Command(0.04, 0.0, 0.0), 0.1)
    assert out.reached
    assert out.command.is_stop


def test_position_just_outside_tolerance_is_not_reached() -> None:
    out = drive_to_setpoint(Setpoint(0.031, 0.0), Command(), 0.1)
    assert not out.reached
    assert out.command.vx > 0.0


def test_yaw_just_inside_tolerance_is_reached() -> None:
    out = drive_to_setpoint(Setpoint(0.0, 0.0, 0.029), Command(), 0.1)
    assert out.reached and out.command.is_stop
    assert out.heading_error == pytest.approx(0.029)


def test_yaw_just_outside_tolerance_turns() -> None:
    out = drive_to_setpoint(Setpoint(0.0, 0.0, -0.031), Command(), 0.1)
    assert not out.reached
    assert out.command.va < 0.0
    assert (out.command.vx, out.command.vy) == (0.0, 0.0)


def test_no_yaw_means_any_heading_will_do() -> None:
    out = drive_to_setpoint(Setpoint(0.01, 0.01, None), Command(), 0.1)
    assert out.reached


def test_yaw_error_is_wrapped() -> None:
    out = drive_to_setpoint(Setpoint(0.0, 0.0, 2 * math.pi + 0.01), Command(), 0.1)
    assert out.reached
    assert out.heading_error == pytest.approx(0.01)


# --- acceleration and braking ------------------------------------------------------------


def test_acceleration_is_limited_relative_to_the_previous_command() -> None:
    out = drive_to_setpoint(Setpoint(2.0, 0.0, 1.0), Command(0.2, 0.0, 0.1), 0.1)
    assert out.command.vx == pytest.approx(0.3)  # + 1.0 m/s^2 * 0.1 s
    assert out.command.va == pytest.approx(0.4)  # + 3.0 rad/s^2 * 0.1 s


def test_braking_speed_is_the_discrete_braking_curve() -> None:
    for d in (0.01, 0.1, 0.5, 2.0):
        for dt in (0.05, 0.1, 0.2):
            v = braking_speed(d, 1.0, dt)
            assert v**2 / 2.0 + v * dt / 2.0 == pytest.approx(d)
            assert v < math.sqrt(2.0 * d)
            # braking a dt per period from v travels at most d (plus the last partial
            # period, a dt^2 / 8 at most, which the d / dt cap of the controller removes)
            travelled, u = 0.0, v
            while u > 0.0:
                travelled += u * dt
                u -= 1.0 * dt
            assert travelled <= d + dt**2 / 8.0 + EPS
    assert braking_speed(0.0, 1.0, 0.1) == 0.0
    assert braking_speed(1.0, 1.0, 1e-9) == pytest.approx(math.sqrt(2.0), rel=1e-6)


def test_invalid_dt_is_refused() -> None:
    with pytest.raises(ValueError, match="dt"):
        drive_to_setpoint(Setpoint(1.0, 0.0), Command(), 0.0)
    with pytest.raises(ValueError, match="dt"):
        turn_command(1.0, Command(), math.nan)


# --- pure turns --------------------------------------------------------------------------


@pytest.mark.parametrize("angle", [math.pi / 2, -math.pi, 0.5])
def test_turn_command_turns_by_the_angle_without_overshoot(angle: float) -> None:
    dt, turned, previous = 0.1, 0.0, Command()
    peak = 0.0
    for _ in range(200):
        cmd = turn_command(angle - turned, previous, dt)
        assert (cmd.vx, cmd.vy) == (0.0, 0.0)
        assert abs(cmd.va) <= P.max_va + EPS
        assert abs(cmd.va - previous.va) <= P.max_angular_acceleration * dt + EPS
        if cmd.va == 0.0:
            break
        turned += cmd.va * dt
        peak = max(peak, abs(turned))
        previous = cmd
    assert abs(turned - angle) <= P.yaw_tolerance
    assert peak <= abs(angle) + EPS


def test_turn_command_brakes_translation_and_stops_within_tolerance() -> None:
    cmd = turn_command(1.0, Command(0.3, 0.0, 0.0), 0.1)
    assert cmd.vx == pytest.approx(0.2) and cmd.va > 0.0
    assert turn_command(0.02, Command(0.0, 0.0, 0.05), 0.1).va == 0.0


# --- local frames ------------------------------------------------------------------------


def test_pose_delta_is_the_pose_in_the_start_frame() -> None:
    start = OdometryData(1.0, 2.0, math.pi / 2, 0.0)
    now = OdometryData(1.0, 3.0, math.pi / 2 + 0.3, 1.0)
    d = pose_delta(start, now)
    assert d.x == pytest.approx(1.0) and d.y == pytest.approx(0.0, abs=EPS)
    assert d.yaw == pytest.approx(0.3)


def test_to_local_and_back() -> None:
    pose = Pose2D(1.0, 0.5, math.pi / 2)
    local = to_local(Setpoint(1.0, 1.5, math.pi), pose)
    assert local.x == pytest.approx(1.0) and local.y == pytest.approx(0.0, abs=EPS)
    assert local.yaw == pytest.approx(math.pi / 2)
    back = to_move_frame(local, pose)
    assert back.x == pytest.approx(1.0) and back.y == pytest.approx(1.5)
    assert back.yaw is not None and abs(wrap_angle(back.yaw - math.pi)) < EPS
    assert to_local(Setpoint(2.0, 0.0), pose).yaw is None


def test_odometry_reset_makes_the_move_independent_of_the_global_pose() -> None:
    a = drive(Setpoint(1.0, 0.5, 1.0), 0.1, start_odom=OdometryData(0.0, 0.0, 0.0, 0.0))
    b = drive(Setpoint(1.0, 0.5, 1.0), 0.1, start_odom=OdometryData(-7.0, 4.0, -2.0, 0.0))
    assert a.reached_at == b.reached_at
    for ca, cb in zip(a.commands, b.commands, strict=True):
        assert ca.vx == pytest.approx(cb.vx, abs=1e-9)
        assert ca.va == pytest.approx(cb.va, abs=1e-9)


def test_remaining_turn_keeps_its_direction_past_half_a_revolution() -> None:
    from pico_bt.control.drive import remaining_turn_command

    still = Command()
    # 3.5 rad still to go CCW: turn_command wraps it to -2.78 and would turn clockwise
    assert turn_command(3.5, still, 0.1).va < 0.0
    assert remaining_turn_command(3.5, still, 0.1).va > 0.0
    assert remaining_turn_command(-3.5, still, 0.1).va < 0.0
    # within half a turn it is turn_command itself
    assert remaining_turn_command(1.0, still, 0.1) == turn_command(1.0, still, 0.1)
