"""``SimIO``: the simulated PICO behind the ``pico_bt.core.io.RobotIO`` contract.

Time is simulated: ``sleep(dt)`` advances the physics by ``dt`` in fixed steps and produces
laser, odometry and control-effort messages at the profile's rates (message times are
whole physics steps, so a 10 Hz laser stays in step with a 10 Hz control tick). A message
is returned by its ``read_*`` once; later reads return ``None`` until the next one.
All randomness comes from one ``numpy.random.Generator(seed)``, drawn in a fixed order.
"""

from __future__ import annotations

import math

import numpy as np

from pico_bt.core.faults import FaultSet
from pico_bt.core.io import (
    MAX_ROTATION,
    MAX_TRANSLATION,
    ControlEffort,
    LaserData,
    OdometryData,
    SpeechLog,
)
from pico_bt.worlds.maps import WorldMap

from .faults import SimFaults
from .profiles import DEFAULT_PROFILE, SimProfile, get_profile
from .sensors import EffortSensor, LaserDraws, LaserSensor, OdometrySensor
from .truth import GroundTruth
from .world import SimWorld

PARKED_PHRASE = "I am parked!"  # saying it makes the tutors place the hidden object
_TIME_EPS = 1e-9  # s: slack when turning a sleep into whole physics steps


def _clamp(v: float, limit: float) -> float:
    return max(-limit, min(limit, v))


class SimIO:
    """A simulated PICO in ``world_map`` (implements ``pico_bt.core.io.RobotIO``).

    ``profile``: a ``SimProfile`` or its name in ``sim.profiles.PROFILES``. ``start``
    overrides the map's start pose (x, y, yaw). ``echo`` prints speech as the EMC
    simulator did. ``faults``: the run's faults (``pico_bt.core.faults``; the ``sim`` ones
    are applied here by ``sim.faults.SimFaults``, drawn from ``seed``). Ground truth is in
    ``truth``; the physics in ``world``.
    """

    def __init__(
        self,
        world_map: WorldMap,
        profile: str | SimProfile = DEFAULT_PROFILE,
        seed: int = 0,
        *,
        start: tuple[float, float, float] | None = None,
        echo: bool = False,
        faults: FaultSet | None = None,
    ) -> None:
        self.profile = get_profile(profile) if isinstance(profile, str) else profile
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.echo = echo
        p = self.profile
        self.world = SimWorld(world_map, p.physics_step_s, start=start)
        self.speech = SpeechLog()
        self._laser = LaserSensor(
            self.world.obstacles.laser_segments(), self.world.obstacles.circles, p
        )
        self._odom = OdometrySensor(self.world.pose, p, self.rng)
        self._effort = EffortSensor(p.physics_step_s)
        self._laser_every = p.steps_per(p.laser_rate_hz)
        self._odom_every = p.steps_per(p.odometry_rate_hz)
        self._effort_every = p.steps_per(p.effort_rate_hz)
        self._watchdog_steps = round(p.watchdog_timeout_s / p.physics_step_s)
        self._cmd = (0.0, 0.0, 0.0)
        self._cmd_step = 0
        self._requested_time = 0.0
        self._ok = True
        self._new_laser: LaserData | None = None
        # a scan that is due but not cast yet: pose, time and its random values, drawn when it
        # was due (``LaserSensor.draw``); cast when read, or before the geometry changes
        self._pending_laser: tuple[float, float, float, float, LaserDraws] | None = None
        self._new_odom: OdometryData | None = None
        self._new_effort: ControlEffort | None = None
        self._geometry_version = self.world.geometry_version
        self.faults = SimFaults(faults, seed, self) if faults else None
        self._publish(laser=True, odom=True, effort=True)

    # -- RobotIO ----------------------------------------------------------------------------
    def read_laser_data(self) -> LaserData | None:
        self._cast_pending()
        msg, self._new_laser = self._new_laser, None
        return msg

    def read_odometry_data(self) -> OdometryData | None:
        msg, self._new_odom = self._new_odom, None
        return msg

    def read_control_effort(self) -> ControlEffort | None:
        msg, self._new_effort = self._new_effort, None
        return msg

    def send_base_reference(self, vx: float, vy: float, va: float) -> None:
        """Velocity reference in the robot frame (m/s, m/s, rad/s), clamped per component to
        PICO's limits; with the watchdog on it lapses after ``watchdog_timeout_s``."""
        if not all(math.isfinite(v) for v in (vx, vy, va)):
            raise ValueError(f"non-finite base reference ({vx}, {vy}, {va})")
        cmd = (
            _clamp(float(vx), MAX_TRANSLATION),
            _clamp(float(vy), MAX_TRANSLATION),
            _clamp(float(va), MAX_ROTATION),
        )
        if self.faults is not None and self.faults.delays_commands:
            self.faults.queue_command(self.now(), cmd)
            return
        self._cmd = cmd
        self._cmd_step = self.world.steps

    def speak(self, text: str) -> None:
        self.speech.say(self.now(), text)
        if self.echo:
            print(f"[PICO {self.now():7.2f} s] {text}")
        if text == PARKED_PHRASE and self.world.reveal_hidden_objects():
            self._cast_pending()  # a scan due before the objects appeared does not see them
            obs = self.world.obstacles
            self._laser.set_geometry(obs.laser_segments(), obs.circles)

    def ok(self) -> bool:
        return self._ok

    def now(self) -> float:
        return self.world.time

    def sleep(self, seconds: float) -> None:
        """Advance the world by ``seconds`` (whole physics steps; a remainder carries over)."""
        if seconds < 0 or not math.isfinite(seconds):
            raise ValueError(f"cannot sleep {seconds} s")
        self._requested_time = max(self._requested_time, self.now()) + seconds
        dt = self.profile.physics_step_s
        n = math.floor((self._requested_time - self.now()) / dt + _TIME_EPS)
        if self.faults is None and type(self)._step is SimIO._step:
            self._steps_unfaulted(n)
            return
        for _ in range(n):
            self._step()

    # -- extras -------------------------------------------------------------------------------
    def shutdown(self) -> None:
        """Stop the base and make ``ok()`` False."""
        self._cmd = (0.0, 0.0, 0.0)
        self._ok = False

    @property
    def truth(self) -> GroundTruth:
        return self.world.truth

    @property
    def command(self) -> tuple[float, float, float]:
        """The velocity reference the base executes now (after clamping and watchdog)."""
        if self.profile.watchdog and self.world.steps - self._cmd_step >= self._watchdog_steps:
            return (0.0, 0.0, 0.0)
        return self._cmd

    @property
    def odometry_sensor(self) -> OdometrySensor:
        return self._odom

    @property
    def fault_events(self) -> list[tuple[float, str]]:
        """What the faults did, with sim time (empty without faults)."""
        return self.faults.events if self.faults is not None else []

    def true_ranges(self) -> np.ndarray:
        """Noise-free laser ranges from the true pose now (``inf`` for no hit), for tests."""
        return self._laser.true_ranges(*self.world.pose)

    # -- internals ------------------------------------------------------------------------------
    def _cast_pending(self) -> None:
        """Cast the scan that is due and not read yet, from the pose and time it was due."""
        if self._pending_laser is not None:
            x, y, yaw, t, draws = self._pending_laser
            self._pending_laser = None
            self._new_laser = self._laser.compute(x, y, yaw, t, draws)

    def _step(self) -> None:
        w = self.world
        f = self.faults
        if f is None:
            vx, vy, va = self.command
            x, y, yaw = w.step(vx, vy, va)
            self._odom.update(x, y, yaw)
        else:
            arrived = f.due_command(self.now()) if f.delays_commands else None
            if arrived is not None:
                self._cmd, self._cmd_step = arrived, w.steps
            vx, vy, va = self.command
            f.before_step(self.now())
            x, y, yaw = w.step(vx, vy, va, f.push)
            if f.odometry_blind:
                self._odom.update_pushed(x, y, yaw, f.push[0] * w.dt, f.push[1] * w.dt)
            else:
                self._odom.update(x, y, yaw)
            f.after_step(self.now(), (vx, vy, va))
        if w.geometry_version != self._geometry_version:
            self._cast_pending()  # a scan due before the change sees the geometry before it
            self._geometry_version = w.geometry_version
            self._laser.set_geometry(w.obstacles.laser_segments(), w.obstacles.circles)
        wx, wy, wa = w.robot_velocity()
        c, s = math.cos(yaw), math.sin(yaw)
        self._effort.update(
            w.load, c * wx + s * wy, c * wy - s * wx, wa, MAX_TRANSLATION, MAX_ROTATION
        )
        k = w.steps
        laser = k % self._laser_every == 0
        odom = k % self._odom_every == 0
        effort = k % self._effort_every == 0
        # (without faults a step with nothing due publishes nothing: most steps; faults see
        # every step's laser, due or not)
        if laser or odom or effort or f is not None:
            self._publish(laser=laser, odom=odom, effort=effort)

    def _steps_unfaulted(self, n: int) -> None:
        """``n`` times ``_step`` without faults, what it looks up looked up once: the same
        operations on the same numbers in the same order (nothing sent can change the command
        or its time between two of them, nor can a fault come)."""
        w, effort = self.world, self._effort
        world_step, odom_update = w.step, self._odom.update
        velocity = w.robot_velocity
        lapses = self.profile.watchdog
        lapse_at = self._cmd_step + self._watchdog_steps
        cmd = self._cmd
        laser_every, odom_every, effort_every = (
            self._laser_every,
            self._odom_every,
            self._effort_every,
        )
        cos, sin = math.cos, math.sin
        for _ in range(n):
            # (``command``: the reference lapses ``_watchdog_steps`` after it was sent)
            vx, vy, va = (0.0, 0.0, 0.0) if lapses and w.steps >= lapse_at else cmd
            x, y, yaw = world_step(vx, vy, va)
            odom_update(x, y, yaw)
            if w.geometry_version != self._geometry_version:
                self._cast_pending()  # a scan due before the change sees the geometry before it
                self._geometry_version = w.geometry_version
                self._laser.set_geometry(w.obstacles.laser_segments(), w.obstacles.circles)
            wx, wy, wa = velocity()
            c, s = cos(yaw), sin(yaw)
            effort.update(
                w.load, c * wx + s * wy, c * wy - s * wx, wa, MAX_TRANSLATION, MAX_ROTATION
            )
            k = w.steps
            laser = k % laser_every == 0
            odom = k % odom_every == 0
            eff = k % effort_every == 0
            if laser or odom or eff:
                self._publish(laser=laser, odom=odom, effort=eff)

    def _publish(self, *, laser: bool, odom: bool, effort: bool) -> None:
        t = self.now()
        if self.faults is None:
            if laser:
                # drawn now (the run's random stream as ever), cast only if it is read before
                # the next scan replaces it: the same scan, bit for bit, as casting it now
                x, y, yaw = self.world.pose
                self._pending_laser = (x, y, yaw, t, self._laser.draw(self.rng))
                self._new_laser = None
        else:
            scan = None
            if laser:
                x, y, yaw = self.world.pose
                scan = self._laser.measure(x, y, yaw, t, self.rng)
            scan = self.faults.laser(scan, t)  # faults see every scan, as it is due
            if scan is not None:
                self._new_laser = scan
        if odom:
            self._new_odom = self._odom.message(t)
        if effort:
            self._new_effort = self._effort.message(t)
