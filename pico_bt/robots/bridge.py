"""``BridgeIO``: the ``RobotIO`` contract over the rosbridge v2 protocol, with ``roslibpy``.

A ``rosbridge_server`` on the robot (ROS 1 or ROS 2) relays the topics a robot profile names
(``pico_bt.robots.profiles``) as JSON over a websocket; nothing of ROS is needed on the
laptop. ``roslibpy`` runs its connection on a thread of its own (Twisted's reactor); its
callbacks only store the newest raw message of each topic with its arrival time, and the
run's thread decodes a message when it reads it (``pico_bt.core.rosmsg``), so a 36 Hz laser
read at 10 Hz costs three decodes in ten.

The duties of a real robot:

* ``BridgeIO.open`` refuses to return until a fresh scan and odometry arrived and the first
  scan meets the profile's laser expectations; after ``ready_timeout_s`` it raises
  ``InputError`` naming the missing topic (the CLI exits 2, nothing written);
* zero velocity is sent by ``close`` (the CLI calls it on Ctrl-C, on any exception and at
  the end; the runner sends zero in its own ``finally`` too) and instead of any command
  while the newest scan is older than ``stale_scan_s``;
* one base reference per call of ``send_base_reference``, which the runner makes once per
  tick;
* no ground truth: ``truth`` is None, unless the robot is pico-bt's own simulator served
  over rosbridge (``pico-bt sim serve``), which publishes its truth on
  ``pico_bt.core.rosmsg.GROUND_TRUTH_TOPIC``; a real robot never does, so nothing is invented.

Time follows the robot (``pico_bt.robots.clocks``): ROS ``/clock`` when the profile says
``clock: sim`` (or ``auto`` and the robot publishes one), else the laptop's clock with the
messages' stamps carried over to it.
"""

from __future__ import annotations

import json
import math
import sys
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any
from urllib.parse import urlparse

import numpy as np

from pico_bt.core import rosmsg
from pico_bt.core.io import (
    MAX_ROTATION,
    MAX_TRANSLATION,
    ControlEffort,
    FloatArray,
    LaserData,
    OdometryData,
    SpeechLog,
)
from pico_bt.core.problems import InputError, Problem
from pico_bt.robots.clocks import SimClock, StampClock, WallClock
from pico_bt.robots.profiles import RobotProfile, TopicSpec

CONNECT_TIMEOUT_S = 5.0  # s: a rosbridge on the local network answers well within this
CLOSE_TIMEOUT_S = 2.0  # s: the websocket closing handshake (the stop command goes first)
CLOCK_TIMEOUT_S = 10.0  # s of wall time without /clock advancing: the simulator is gone
_CLOCK_EPS_S = 1e-6  # s: a requested time counts as reached within this (stamps are whole ns)
_BEAM_COUNT_SLACK = 1  # beams: drivers differ on whether angle_max is the last beam or past it


def parse_bridge_url(url: str) -> tuple[str, int, bool]:
    """``ws://HOST:PORT`` (or ``wss://``) -> host, port, secure; ``InputError`` otherwise."""
    parsed = urlparse(url)
    try:
        port = parsed.port
    except ValueError:
        port = None
    if parsed.scheme not in ("ws", "wss") or not parsed.hostname or port is None:
        raise InputError(
            [Problem("--bridge", None, "", f"'{url}' is not a rosbridge URL like ws://HOST:9090")]
        )
    return parsed.hostname, port, parsed.scheme == "wss"


@dataclass
class _Inbox:
    """The newest raw message of one topic (written by the connection's thread)."""

    spec: TopicSpec
    raw: Mapping[str, Any] | None = None
    arrived: float = -math.inf  # on the run's clock (wall clock until the mode is known)
    new: bool = False
    count: int = 0


@dataclass
class RemoteTruth:
    """Ground truth as pico-bt's simulator server publishes it (``GroundTruth`` contract):
    the true pose and contact count each step; the totals (clearance, distance) are asked
    for when read (``ask`` publishes a request and waits for its answer)."""

    ask: Callable[[], None]
    rows: list[tuple[float, float, float, float]] = field(default_factory=list)
    collisions: int = 0
    totals: tuple[str, float, float, float] | None = None  # request, t, clearance, distance

    def update(self, doc: Mapping[str, Any]) -> None:
        self.collisions = int(doc["collisions"])
        if "request" in doc:
            clearance = doc["min_clearance"]
            self.totals = (
                str(doc["request"]),
                float(doc["t"]),
                math.inf if clearance is None else float(clearance),
                float(doc["distance"]),
            )
        else:
            self.rows.append((float(doc["t"]), float(doc["x"]), float(doc["y"]), float(doc["yaw"])))

    def _current(self) -> tuple[str, float, float, float]:
        if self.totals is None or (self.rows and self.totals[1] < self.rows[-1][0]):
            self.ask()
        assert self.totals is not None
        return self.totals

    @property
    def min_clearance(self) -> float:
        return self._current()[2]

    @property
    def distance(self) -> float:
        return self._current()[3]

    @property
    def pose(self) -> tuple[float, float, float]:
        _, x, y, yaw = self.rows[-1]
        return x, y, yaw

    @property
    def trajectory(self) -> FloatArray:
        return np.asarray(self.rows, dtype=float).reshape(-1, 4)


class BridgeIO:
    """A robot over rosbridge (implements ``pico_bt.core.io.RobotIO``); use ``open``."""

    def __init__(
        self,
        url: str,
        profile: RobotProfile,
        *,
        wall: WallClock = time.monotonic,
        warn: Callable[[str], None] | None = None,
    ) -> None:
        from pico_bt.robots.transport import CborRos, CborTopic

        self.url = url
        self.profile = profile
        self.speech = SpeechLog()
        self.stale_stops = 0  # commands replaced by zero because the scan was stale
        self.commands_sent = 0
        self.last_sent: tuple[float, float, float] | None = None  # the last base reference
        self.bad_messages = 0
        self.bumper_presses = 0
        self._warn = warn or (lambda text: print(f"warning: {text}", file=sys.stderr))
        self._warned: set[str] = set()
        self._wall = StampClock(wall)
        self._clock: StampClock | SimClock = self._wall
        self._sim = SimClock()
        self._cond = threading.Condition()
        self._closed = threading.Event()
        self._disconnected = threading.Event()
        self._stop_reason: str | None = None
        self._running = False  # open() returned
        self._requested = -math.inf  # the end of the last wait (set when the run starts)
        self._last_scan_time = -math.inf
        self._truth: RemoteTruth | None = None
        self._bumped: dict[str, bool] = {}
        host, port, secure = parse_bridge_url(url)
        self._ros = CborRos(host=host, port=port, is_secure=secure)
        self._topic_class = CborTopic
        t = profile.topics
        self._laser = _Inbox(t.laser)
        self._odom = _Inbox(t.odometry)
        self._effort = _Inbox(t.effort)
        self._cmd = CborTopic(self._ros, t.base_reference.topic, t.base_reference.type)
        self._say = CborTopic(self._ros, t.speech.topic, t.speech.type) if t.speech else None
        self._truth_request = CborTopic(
            self._ros, rosmsg.GROUND_TRUTH_REQUEST_TOPIC, rosmsg.GROUND_TRUTH_TYPE
        )
        self._requests = 0
        packed = profile.compression
        # the laser and odometry last: a simulator answers each subscription at once with its
        # newest message, in order, so once they are in (``open``) so is everything else
        # and a lock-step run starts the same whatever the timing
        self._subscriptions = [
            self._subscribe(t.clock, self._on_clock),
            self._subscribe(
                TopicSpec(topic=rosmsg.GROUND_TRUTH_TOPIC, type=rosmsg.GROUND_TRUTH_TYPE),
                self._on_truth,
            ),
            self._subscribe(t.effort, lambda m: self._on_sensor(self._effort, m), packed),
            *(self._subscribe(b, self._bumper_callback(b.topic)) for b in t.bumpers),
            self._subscribe(t.laser, lambda m: self._on_sensor(self._laser, m), packed),
            self._subscribe(t.odometry, lambda m: self._on_sensor(self._odom, m), packed),
        ]
        self._ros.on("close", lambda *_: self._disconnected.set())

    # -- opening ---------------------------------------------------------------------------

    @classmethod
    def open(
        cls,
        url: str,
        profile: RobotProfile,
        *,
        connect_timeout_s: float = CONNECT_TIMEOUT_S,
        ready_timeout_s: float | None = None,
        wall: WallClock = time.monotonic,
    ) -> BridgeIO:
        """Connect, subscribe and wait for a fresh scan and odometry (``InputError`` if the
        bridge cannot be reached or a topic stays silent; the connection is closed then)."""
        io = cls(url, profile, wall=wall)
        try:
            io._connect(connect_timeout_s)
            io._wait_ready(
                ready_timeout_s if ready_timeout_s is not None else profile.ready_timeout_s
            )
        except BaseException:
            io.close()
            raise
        return io

    def _connect(self, timeout_s: float) -> None:
        from roslibpy.core import RosTimeoutError

        try:
            self._ros.run(timeout=timeout_s)
        except RosTimeoutError:
            raise InputError(
                [
                    Problem(
                        "--bridge",
                        None,
                        "",
                        f"no rosbridge answered at {self.url} within {timeout_s:.0f} s "
                        "(is rosbridge_server running on the robot, and the address right?)",
                    )
                ]
            ) from None
        self._cmd.advertise()
        if self._say is not None:
            self._say.advertise()

    def _wait_ready(self, timeout_s: float) -> None:
        deadline = self._wall.now() + timeout_s
        with self._cond:
            while True:
                missing = self._not_ready()
                if not missing or self._disconnected.is_set():
                    break
                left = deadline - self._wall.now()
                if left <= 0:
                    break
                self._cond.wait(left)
            missing = self._not_ready()
        if self._disconnected.is_set():
            raise InputError([Problem("--bridge", None, "", f"{self.url} closed the connection")])
        if missing:
            raise InputError(
                [
                    Problem(
                        topic,
                        None,
                        "",
                        f"{why} within {timeout_s:.0f} s (robot profile '{self.profile.name}'; "
                        "is the driver running and the topic name right? rostopic list)",
                    )
                    for topic, why in missing
                ]
            )
        self._check_first_scan()

    def _use_sim_time(self) -> bool:
        mode = self.profile.clock
        return mode == "sim" or (mode == "auto" and self._sim.seen)

    def _not_ready(self) -> list[tuple[str, str]]:
        """(topic, why) of every topic still missing (called with the lock held)."""
        missing = []
        if self.profile.clock == "sim" and not self._sim.seen:
            missing.append((self.profile.topics.clock.topic, "no clock message"))
        sim = self._use_sim_time()
        for box in (self._laser, self._odom):
            if box.raw is None:
                missing.append((box.spec.topic, "no message"))
                continue
            if sim:
                try:
                    age = self._sim.now() - rosmsg.header_seconds(box.raw)
                except rosmsg.MessageError as exc:
                    missing.append((box.spec.topic, f"unreadable message ({exc})"))
                    continue
            else:
                age = self._wall.now() - box.arrived
            if age > self.profile.stale_scan_s:
                missing.append((box.spec.topic, f"no fresh message (the last is {age:.1f} s old)"))
        return missing

    def _check_first_scan(self) -> None:
        with self._cond:
            if self._use_sim_time():
                self._clock = self._sim
            self._last_scan_time = self._message_time(self._laser)
            raw = self._laser.raw
            self._laser.new = True  # the tree gets the first scan too
        assert raw is not None
        spec, expect = self.profile.topics.laser, self.profile.laser
        where = f"robot profile '{self.profile.name}', laser"
        try:
            scan = rosmsg.laser_data(raw)
        except rosmsg.MessageError as exc:
            raise InputError(
                [Problem(spec.topic, None, "", f"not a readable scan: {exc}")]
            ) from None
        n = len(scan.ranges)
        fov = scan.angle_max - scan.angle_min
        problems = []
        if not expect.beams.holds(n):
            problems.append(
                f"{n} beams, {where}.beams expects {expect.beams.min:g}..{expect.beams.max:g}"
            )
        if not expect.fov_rad.holds(fov):
            problems.append(
                f"a field of view of {fov:.3f} rad, {where}.fov_rad expects "
                f"{expect.fov_rad.min:g}..{expect.fov_rad.max:g}"
            )
        if not expect.range_max_m.holds(scan.range_max):
            problems.append(
                f"range_max {scan.range_max:g} m, {where}.range_max_m expects "
                f"{expect.range_max_m.min:g}..{expect.range_max_m.max:g}"
            )
        if scan.angle_increment <= 0 or abs(fov / scan.angle_increment + 1 - n) > _BEAM_COUNT_SLACK:
            problems.append(
                f"{n} ranges do not fit angle_min..angle_max at angle_increment "
                f"{scan.angle_increment:g} rad"
            )
        if problems:
            raise InputError([Problem(spec.topic, None, "", f"the scan has {p}") for p in problems])
        self._requested = self.now()  # the run starts now: the first period ends one later
        self._running = True
        frame = rosmsg.header_frame(raw)
        want = self.profile.frames.laser
        if want is not None and frame != want:
            self._warn(f"{spec.topic}: scans are in frame '{frame}', the profile says '{want}'")

    # -- the connection's thread -----------------------------------------------------------------

    def _subscribe(
        self,
        spec: TopicSpec,
        callback: Callable[[Mapping[str, Any]], None],
        compression: str = "none",
    ) -> Any:
        topic = self._topic_class(self._ros, spec.topic, spec.type, compression=compression)
        topic.subscribe(callback)
        return topic

    def _on_sensor(self, box: _Inbox, msg: Mapping[str, Any]) -> None:
        with self._cond:
            box.raw = msg
            box.arrived = self._clock.arrival() if self._clock is self._sim else self._wall.now()
            box.new = True
            box.count += 1
            if box is self._laser:
                self._last_scan_time = self._message_time(box)
            if not self._running:  # once running, only the clock wakes the run's thread
                self._cond.notify_all()

    def _on_clock(self, msg: Mapping[str, Any]) -> None:
        try:
            t = rosmsg.clock_seconds(msg)
        except rosmsg.MessageError as exc:
            self._bad("clock", exc)
            return
        with self._cond:
            self._sim.advance(t)
            self._cond.notify_all()

    def _on_truth(self, msg: Mapping[str, Any]) -> None:
        try:
            doc = json.loads(rosmsg.string_data(msg))
            with self._cond:
                truth = self._truth or RemoteTruth(self._ask_totals)
                truth.update(doc)
                self._truth = truth
                # once running, a step's pose comes in the clock's batch, before the clock,
                # whose wake-up finds it (``truth``): only the totals asked for wake the
                # run's thread (one wake-up per step, not two)
                if not self._running or "request" in doc:
                    self._cond.notify_all()
        except (rosmsg.MessageError, ValueError, KeyError, TypeError) as exc:
            self._bad("ground truth", exc)

    def _ask_totals(self) -> None:
        """Ask the simulator for the run's totals and wait for the answer."""
        import roslibpy

        self._requests += 1
        request = str(self._requests)
        self._truth_request.publish(roslibpy.Message(rosmsg.string(request)))
        with self._cond:
            answered = self._cond.wait_for(
                lambda: (
                    self._truth is not None
                    and self._truth.totals is not None
                    and self._truth.totals[0] == request
                ),
                CLOCK_TIMEOUT_S,
            )
        if not answered:
            raise RuntimeError(f"the simulator at {self.url} did not answer a ground-truth request")

    def _bumper_callback(self, topic: str) -> Callable[[Mapping[str, Any]], None]:
        return lambda msg: self._on_bumper(topic, msg)

    def _on_bumper(self, topic: str, msg: Mapping[str, Any]) -> None:
        try:
            pressed = rosmsg.bool_data(msg)
        except rosmsg.MessageError as exc:
            self._bad(topic, exc)
            return
        if pressed and not self._bumped.get(topic, False):
            self.bumper_presses += 1
        self._bumped[topic] = pressed

    def _bad(self, what: str, exc: Exception) -> None:
        self.bad_messages += 1
        if what not in self._warned:
            self._warned.add(what)
            self._warn(f"skipping a malformed {what} message ({exc}); later ones are not reported")

    def _message_time(self, box: _Inbox) -> float:
        assert box.raw is not None
        try:
            stamp = rosmsg.header_seconds(box.raw)
        except rosmsg.MessageError:
            return box.arrived
        return self._clock.local(stamp, box.arrived)

    # -- RobotIO ----------------------------------------------------------------------------

    def _take(self, box: _Inbox) -> tuple[Mapping[str, Any], float] | None:
        with self._cond:
            if not box.new or box.raw is None:
                return None
            box.new = False
            return box.raw, self._message_time(box)

    def read_laser_data(self) -> LaserData | None:
        got = self._take(self._laser)
        if got is None:
            return None
        try:
            return rosmsg.laser_data(got[0], timestamp=got[1])
        except rosmsg.MessageError as exc:
            self._bad("scan", exc)
            return None

    def read_odometry_data(self) -> OdometryData | None:
        got = self._take(self._odom)
        if got is None:
            return None
        try:
            return rosmsg.odometry_data(got[0], timestamp=got[1])
        except rosmsg.MessageError as exc:
            self._bad("odometry", exc)
            return None

    def read_control_effort(self) -> ControlEffort | None:
        got = self._take(self._effort)
        if got is None:
            return None
        try:
            return rosmsg.control_effort(got[0], timestamp=got[1])
        except rosmsg.MessageError as exc:
            self._bad("control effort", exc)
            return None

    def send_base_reference(self, vx: float, vy: float, va: float) -> None:
        """One base reference, clamped to PICO's limits; zero while the scan is stale."""
        if not all(math.isfinite(v) for v in (vx, vy, va)):
            raise ValueError(f"non-finite base reference ({vx}, {vy}, {va})")
        if self.scan_age() > self.profile.stale_scan_s:
            if (vx, vy, va) != (0.0, 0.0, 0.0):
                self.stale_stops += 1
            vx = vy = va = 0.0
        self._publish_twist(
            max(-MAX_TRANSLATION, min(MAX_TRANSLATION, vx)),
            max(-MAX_TRANSLATION, min(MAX_TRANSLATION, vy)),
            max(-MAX_ROTATION, min(MAX_ROTATION, va)),
        )

    def _publish_twist(self, vx: float, vy: float, va: float) -> None:
        import roslibpy

        if self._ros.is_connected:
            self._cmd.publish(roslibpy.Message(rosmsg.twist(vx, vy, va)))
            self.commands_sent += 1
            self.last_sent = (vx, vy, va)

    def speak(self, text: str) -> None:
        import roslibpy

        self.speech.say(self.now(), text)
        if self._say is not None and self._ros.is_connected:
            self._say.publish(roslibpy.Message(rosmsg.string(text)))

    def ok(self) -> bool:
        return (
            not self._closed.is_set()
            and not self._disconnected.is_set()
            and self._stop_reason is None
        )

    def now(self) -> float:
        return self._clock.now()

    def sleep(self, seconds: float) -> None:
        """Wait until ``seconds`` past the end of the last wait, as ``ros::Rate`` does: a
        tick's own time counts towards its period, and a run that fell behind starts anew
        from now. (Not from ``now()``: in lock-step the robot's clock may already have
        advanced on this tick's command before the wait begins.)"""
        if seconds < 0 or not math.isfinite(seconds):
            raise ValueError(f"cannot sleep {seconds} s")
        now = self.now()
        target = self._requested + seconds
        self._requested = target if target >= now else now
        if self._clock is self._sim:
            self._wait_for_clock(self._requested)
        else:
            self._closed.wait(max(0.0, self._requested - self.now()))

    def _wait_for_clock(self, t: float) -> None:
        with self._cond:
            while self._sim.now() < t - _CLOCK_EPS_S and self.ok():
                if not self._cond.wait(CLOCK_TIMEOUT_S):
                    self._stop_reason = (
                        f"the robot's clock stopped at {self._sim.now():.2f} s "
                        f"(no /clock for {CLOCK_TIMEOUT_S:.0f} s)"
                    )

    # -- extras -------------------------------------------------------------------------------

    @property
    def truth(self) -> RemoteTruth | None:
        """The simulator's truth when the robot is pico-bt's simulator server, else None.

        On the simulated clock this waits (if need be) for the truth of the current time."""
        truth = self._truth
        if truth is not None and self._clock is self._sim:
            with self._cond:
                self._cond.wait_for(
                    lambda: truth.rows[-1][0] >= self._sim.now() - _CLOCK_EPS_S or not self.ok(),
                    CLOCK_TIMEOUT_S,
                )
        return truth

    @property
    def uses_sim_time(self) -> bool:
        """The run follows the robot's ``/clock`` (else the laptop's clock)."""
        return self._clock is self._sim

    @property
    def stop_reason(self) -> str | None:
        if self._disconnected.is_set() and not self._closed.is_set():
            return f"the connection to {self.url} was lost"
        return self._stop_reason

    def scan_age(self) -> float:
        """Seconds since the newest scan was taken (by the robot's clock), ``inf`` if none."""
        return self.now() - self._last_scan_time

    def messages_received(self) -> dict[str, int]:
        return {b.spec.topic: b.count for b in (self._laser, self._odom)}

    def close(self) -> None:
        """Send zero velocity, then close the connection (idempotent). The stop goes out
        before the closing handshake on the same connection, so it has reached the bridge
        when the connection is closed; on a simulated clock (a lock-step simulator) this
        also waits until the clock has moved past it, i.e. until it was applied."""
        if self._closed.is_set():
            return
        self._closed.set()
        with self._cond:
            self._cond.notify_all()
        factory = self._ros.factory
        try:
            if self._ros.is_connected:
                before = self._sim.now()
                self._publish_twist(0.0, 0.0, 0.0)
                if self._clock is self._sim:
                    with self._cond:
                        self._cond.wait_for(lambda: self._sim.now() > before, CLOSE_TIMEOUT_S)
                self._ros.close(timeout=CLOSE_TIMEOUT_S)
                self._disconnected.wait(CLOSE_TIMEOUT_S)
        finally:
            factory.stopTrying()  # no reconnection attempts after a run

    def __enter__(self) -> BridgeIO:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
