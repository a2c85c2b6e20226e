"""The simulator's faults: what ``SimIO`` does to its sensors, its base and its world.

The names and parameters are ``pico_bt.core.faults`` (the vocabulary the command line checks);
this module applies the ``sim`` side of a ``FaultSet``:

* ``laser_outage``: no scans for ``duration`` (episodic);
* ``scan_latency``: each scan arrives ``latency + U(0, jitter)`` late, in order; a reader gets
  the newest arrived (as ``readLaserData`` does);
* ``blanked_sector``: beams in a sector of ``width`` at a random bearing read 0 (no return);
* ``odometry_jump``: the odometry pose jumps by ``distance`` and ``angle``;
* ``wheel_slip``: while the base is stalled (commanded but not moving), odometry integrates
  ``gain`` x the commanded motion, as slipping wheels do (an event at the start of each spell
  of slipping, so a run tells whether the fault ever acted);
* ``bump``: the base is pushed ``distance`` over ``BUMP_TIME_S`` without the odometry seeing it,
  only when the true clearance leaves room for the push (someone bumps it, nobody shoves it
  into a wall);
* ``moving_object``: a box appears ``CROSS_AHEAD_M`` ahead, beside PICO's way, crosses it at
  ``speed`` (waiting while PICO is within ``safety``) and leaves on the other side;
* ``door_closed``: one door of a room with a single door (not the ``object_room``) is closed
  ``delay`` after PICO came within ``seen`` of it, once PICO is neither in that room nor in the
  doorway; a room closed before PICO entered it is reported in ``truth.sealed_rooms``;
* ``command_latency``: each command reaches the base ``latency + U(0, jitter)`` late.

Each fault draws from its own stream (``FaultSet.rng``), never from the simulator's, so the
same seed gives the same noise with and without faults. ``events`` lists what happened.
"""

from __future__ import annotations

import math
from collections import deque
from typing import TYPE_CHECKING

import numpy as np

from pico_bt.core.faults import EPISODE_JITTER, FIRST_MIN_S, Fault, FaultSet
from pico_bt.core.io import ROBOT_RADIUS, LaserData

from .moving import Mover, box_pieces
from .obstacles import Piece

if TYPE_CHECKING:
    from .simio import SimIO

BUMP_TIME_S = 0.2  # s: a push lasts this long (0.1 m at 0.5 m/s)
BUMP_MARGIN_M = 0.05  # m: a push happens only with this much room beyond its length
RETRY_S = 1.0  # s: a bump or a crossing that found no room is tried again this much later
STALL_MIN_SPEED = 0.05  # m/s or rad/s: a command below this is "stopped", not stalled
STALL_FRACTION = 0.2  # the base is stalled when it moves less than this part of the command
CROSS_AHEAD_M = (1.2, 2.0)  # m: the crossing is this far ahead of PICO (uniform)
CROSS_HALF_M = (0.3, 1.0)  # m: half the crossing's length, shortened to fit the free space
CROSS_STEP_M = 0.05  # m: spacing of the checks along a crossing
CROSS_CLEARANCE_M = 0.05  # m: a crossing box keeps this from walls
DOORWAY_MARGIN_M = 0.05  # m: PICO is "in the doorway" within radius + this of the door
NO_RETURN = 0.0  # m: what a beam without a return reads (the EMC convention)
SLIP_SPELL_GAP_S = 1.0  # s: slipping after this long without is a new spell (a new event)


class Episodes:
    """Recurring episodes: the first at U(FIRST_MIN_S, FIRST_MIN_S + every / 2) s, then every
    ``every`` s (each gap x U(1 +- EPISODE_JITTER)), each lasting ``duration`` s."""

    def __init__(self, rng: np.random.Generator, every: float, duration: float) -> None:
        self.rng = rng
        self.every = every
        self.duration = duration
        self.next = FIRST_MIN_S + float(rng.uniform(0.0, 0.5 * every))
        self.end = -math.inf

    def started(self, t: float) -> bool:
        """True once at the start of each episode."""
        if t < self.next:
            return False
        self.end = t + self.duration
        gap = self.every * float(self.rng.uniform(1.0 - EPISODE_JITTER, 1.0 + EPISODE_JITTER))
        self.next = max(self.next + gap, self.end)
        return True

    def postpone(self, t: float) -> None:
        """No room for this episode now: try again ``RETRY_S`` later."""
        self.end = -math.inf
        self.next = t + RETRY_S

    def active(self, t: float) -> bool:
        return t < self.end


class SimFaults:
    """The ``sim`` faults of one run, applied by ``SimIO`` each physics step."""

    def __init__(self, faults: FaultSet, seed: int, io: SimIO) -> None:
        self.io = io
        self.faults = faults.side("sim")
        self.events: list[tuple[float, str]] = []
        self.push = (0.0, 0.0)
        self.odometry_blind = False
        self._rng = {f.name: faults.rng(seed, f) for f in self.faults}
        self._episodes: dict[str, Episodes] = {}
        for f in self.faults:
            if "every" in dict(f.values):
                duration = f["duration"] if "duration" in dict(f.values) else BUMP_TIME_S
                self._episodes[f.name] = Episodes(self._rng[f.name], f["every"], duration)
        self._scans: deque[tuple[float, LaserData]] = deque()
        self._last_scan_due = -math.inf
        self._commands: deque[tuple[float, tuple[float, float, float]]] = deque()
        self._last_command_due = -math.inf
        self._sector: tuple[float, float] | None = None
        self._crossings = 0
        self._door = self._choose_door()
        self._door_seen: float | None = None
        self._door_closed = False
        self._last_slip = -math.inf  # when the wheels last slipped (``wheel_slip``)

    def get(self, name: str) -> Fault | None:
        return self.faults.get(name)

    def note(self, t: float, text: str) -> None:
        self.events.append((round(t, 3), text))

    # -- commands --------------------------------------------------------------------------
    @property
    def delays_commands(self) -> bool:
        return self.get("command_latency") is not None

    def queue_command(self, t: float, command: tuple[float, float, float]) -> None:
        f = self.get("command_latency")
        assert f is not None
        delay = f["latency"] + float(self._rng[f.name].uniform(0.0, f["jitter"]))
        due = max(t + delay, self._last_command_due)  # commands arrive in order
        self._last_command_due = due
        self._commands.append((due, command))

    def due_command(self, t: float) -> tuple[float, float, float] | None:
        """The newest command that has reached the base by ``t``, if any arrived."""
        arrived = None
        while self._commands and self._commands[0][0] <= t + 1e-9:
            arrived = self._commands.popleft()[1]
        return arrived

    # -- every physics step ---------------------------------------------------------------------
    def before_step(self, t: float) -> None:
        """Decide this step's push (a bump)."""
        f = self.get("bump")
        self.push = (0.0, 0.0)
        self.odometry_blind = False
        if f is None:
            return
        ep = self._episodes["bump"]
        if ep.started(t):
            if self.io.truth.clearance_now < f["distance"] + BUMP_MARGIN_M:
                ep.postpone(t)
            else:
                theta = float(self._rng["bump"].uniform(-math.pi, math.pi))
                self._bump_dir = (math.cos(theta), math.sin(theta))
                self.note(t, f"bump {f['distance']:.2f} m toward {math.degrees(theta):+.0f} deg")
        if ep.active(t):
            speed = f["distance"] / BUMP_TIME_S
            self.push = (speed * self._bump_dir[0], speed * self._bump_dir[1])
            self.odometry_blind = True

    def after_step(self, t: float, command: tuple[float, float, float]) -> None:
        """Odometry faults, doors and crossings after the world moved one step."""
        if (f := self.get("wheel_slip")) is not None and self._slip(f, command):
            if t - self._last_slip > SLIP_SPELL_GAP_S:  # a new spell of slipping: say so once
                self.note(
                    t, f"wheel slip: the base stalls, odometry shows {f['gain']:g} x the command"
                )
            self._last_slip = t
        if (f := self.get("odometry_jump")) is not None and self._episodes[f.name].started(t):
            rng = self._rng[f.name]
            theta = float(rng.uniform(-math.pi, math.pi))
            da = f["angle"] * (1.0 if rng.random() < 0.5 else -1.0)
            odom = self.io.odometry_sensor
            odom.x += f["distance"] * math.cos(theta)
            odom.y += f["distance"] * math.sin(theta)
            odom.a += da
            self.note(t, f"odometry jump {f['distance']:.2f} m, {math.degrees(da):+.1f} deg")
        if (f := self.get("moving_object")) is not None and self._episodes[f.name].started(t):
            self._start_crossing(f, t)
        if self._door is not None and not self._door_closed:
            self._watch_door(t)

    def _slip(self, f: Fault, command: tuple[float, float, float]) -> bool:
        """Integrate the slip of this step into the odometry; True when the wheels slipped."""
        vx, vy, va = command
        w = self.io.world
        dt = w.dt
        yaw = w.robot.angle
        v = w.robot.velocity
        c, s = math.cos(yaw), math.sin(yaw)
        true_vx, true_vy = c * v.x + s * v.y, c * v.y - s * v.x
        odom = self.io.odometry_sensor
        speed = math.hypot(vx, vy)
        slipped = False
        if speed > STALL_MIN_SPEED and math.hypot(true_vx, true_vy) < STALL_FRACTION * speed:
            dx, dy = f["gain"] * (vx - true_vx) * dt, f["gain"] * (vy - true_vy) * dt
            ca, sa = math.cos(odom.a), math.sin(odom.a)
            odom.x += ca * dx - sa * dy
            odom.y += sa * dx + ca * dy
            slipped = True
        w_true = w.robot.angular_velocity
        if abs(va) > STALL_MIN_SPEED and abs(w_true) < STALL_FRACTION * abs(va):
            odom.a += f["gain"] * (va - w_true) * dt
            slipped = True
        return slipped

    # -- the laser ---------------------------------------------------------------------------
    def laser(self, scan: LaserData | None, t: float) -> LaserData | None:
        """What reaches the reader at ``t``: ``scan`` (measured now, or None) after the faults."""
        if scan is not None and (f := self.get("laser_outage")) is not None:
            ep = self._episodes[f.name]
            if ep.started(t):
                self.note(t, f"laser outage for {f['duration']:.1f} s")
            if ep.active(t):
                scan = None
        if scan is not None and (f := self.get("blanked_sector")) is not None:
            scan = self._blank(f, scan, t)
        f = self.get("scan_latency")
        if f is None:
            return scan
        if scan is not None:
            delay = f["latency"] + float(self._rng[f.name].uniform(0.0, f["jitter"]))
            due = max(t + delay, self._last_scan_due)  # scans arrive in order
            self._last_scan_due = due
            self._scans.append((due, scan))
        arrived = None
        while self._scans and self._scans[0][0] <= t + 1e-9:
            arrived = self._scans.popleft()[1]
        return arrived

    def _blank(self, f: Fault, scan: LaserData, t: float) -> LaserData:
        ep = self._episodes[f.name]
        if ep.started(t):
            half = 0.5 * f["width"]
            centre = float(self._rng[f.name].uniform(scan.angle_min + half, scan.angle_max - half))
            self._sector = (centre - half, centre + half)
            self.note(
                t, f"blanked sector {math.degrees(centre):+.0f} deg for {f['duration']:.1f} s"
            )
        if not ep.active(t) or self._sector is None:
            return scan
        angles = scan.angles
        ranges = scan.ranges.copy()
        ranges[(angles >= self._sector[0]) & (angles <= self._sector[1])] = NO_RETURN
        return LaserData(
            scan.range_min,
            scan.range_max,
            scan.angle_min,
            scan.angle_max,
            scan.angle_increment,
            ranges,
            scan.timestamp,
        )

    # -- the world ------------------------------------------------------------------------------
    def _start_crossing(self, f: Fault, t: float) -> None:
        rng = self._rng[f.name]
        x, y, yaw = self.io.world.pose
        ahead = float(rng.uniform(*CROSS_AHEAD_M))
        side = 1.0 if rng.random() < 0.5 else -1.0
        cx, cy = x + ahead * math.cos(yaw), y + ahead * math.sin(yaw)
        nx, ny = -math.sin(yaw) * side, math.cos(yaw) * side  # from where it comes
        half_diag = f["size"] / math.sqrt(2.0)
        obstacles = self.io.world.obstacles
        for half in np.arange(CROSS_HALF_M[1], CROSS_HALF_M[0] - 1e-9, -0.1):
            a = (cx + half * nx, cy + half * ny)
            b = (cx - half * nx, cy - half * ny)
            n = max(2, int(2 * half / CROSS_STEP_M) + 1)
            path = np.linspace(a, b, n)
            other, parking = obstacles.clearances(path, half_diag)
            if min(float(other.min()), float(parking.min())) < CROSS_CLEARANCE_M:
                continue
            if math.hypot(a[0] - x, a[1] - y) - half_diag - ROBOT_RADIUS < f["safety"]:
                continue
            self._crossings += 1
            name = f"crossing{self._crossings}"
            self.io.world.add_mover(
                Mover(
                    name=name,
                    pieces=box_pieces(name, a[0], a[1], f["size"]),
                    start=a,
                    target=b,
                    speed=f["speed"],
                    trigger_radius=math.inf,
                    safety_radius=f["safety"],
                    leave_at_end=True,
                )
            )
            self.note(t, f"a box crosses {ahead:.1f} m ahead over {2 * half:.1f} m")
            return
        self._episodes[f.name].postpone(t)

    def _choose_door(self) -> tuple[str, tuple[float, float, float, float], list] | None:
        f = self.get("door_closed")
        if f is None:
            return None
        ann = self.io.world.map.annotations
        rooms = [r for r in ann.rooms if len(r.doors) == 1 and r.name != ann.object_room]
        if not rooms:
            self.note(0.0, "door_closed: no room with a single door to close on this map")
            return None
        room = rooms[int(self._rng[f.name].integers(len(rooms)))]
        (x1, y1), (x2, y2) = room.doors[0]
        return room.name, (float(x1), float(y1), float(x2), float(y2)), list(room.polygon)

    def _watch_door(self, t: float) -> None:
        f = self.get("door_closed")
        assert f is not None and self._door is not None
        name, seg, polygon = self._door
        x, y, _ = self.io.world.pose
        mid = (0.5 * (seg[0] + seg[2]), 0.5 * (seg[1] + seg[3]))
        if self._door_seen is None:
            if math.hypot(x - mid[0], y - mid[1]) <= f["seen"]:
                self._door_seen = t
            return
        if t < self._door_seen + f["delay"]:
            return
        if _inside(np.array([[x, y]]), polygon)[0] or _segment_distance(x, y, seg) < (
            ROBOT_RADIUS + DOORWAY_MARGIN_M
        ):
            return  # never shut PICO in, never close the door on it
        traj = self.io.truth.trajectory
        entered = bool(_inside(traj[:, 1:3], polygon).any())
        self.io.world.add_wall(Piece("wall", "door", seg, None))
        self._door_closed = True
        if not entered:
            self.io.truth.sealed_rooms.append(name)
        self.note(t, f"door of room {name} closed ({'after' if entered else 'before'} PICO was in)")


def _segment_distance(x: float, y: float, seg: tuple[float, float, float, float]) -> float:
    ax, ay, bx, by = seg
    dx, dy = bx - ax, by - ay
    len2 = dx * dx + dy * dy
    u = 0.0 if len2 == 0 else max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / len2))
    return math.hypot(x - ax - u * dx, y - ay - u * dy)


def _inside(points: np.ndarray, polygon: list) -> np.ndarray:
    """Even-odd rule for many points at once."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    v = np.asarray(polygon, dtype=float)
    inside = np.zeros(len(p), dtype=bool)
    for (x1, y1), (x2, y2) in zip(v, np.roll(v, -1, axis=0), strict=True):
        crosses = (y1 > p[:, 1]) != (y2 > p[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x1 + (p[:, 1] - y1) * (x2 - x1) / (y2 - y1)
        inside ^= crosses & (xc > p[:, 0])
    return inside
