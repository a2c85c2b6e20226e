"""The simulator served over rosbridge: ``pico-bt sim serve`` answers rosbridge v2 clients.

``SimServer`` wraps a ``SimIO`` and speaks the rosbridge v2 protocol (``sim.rosbridge``)
on a websocket, as ``rosbridge_server`` does on a robot: it publishes the simulated laser
(``sensor_msgs/LaserScan``), odometry (``nav_msgs/Odometry``), the motor effort
(``geometry_msgs/WrenchStamped``, ``pico_bt.core.rosmsg.EFFORT_TOPIC`` by default) and, for
scoring, the ground
truth (``std_msgs/String``, JSON, on ``pico_bt.core.rosmsg.GROUND_TRUTH_TOPIC``: the true
pose each step, the totals when asked on ``GROUND_TRUTH_REQUEST_TOPIC``), and takes
the base reference (``geometry_msgs/Twist``) and speech (``std_msgs/String``) on the topics
a robot profile names (``ServedTopics``). A client cannot tell it from a robot, but for the
truth topic (``publish_truth=False`` leaves it out: exactly a robot).

Two clocks:

* real time (default): the world advances with the wall clock in steps of
  ``REALTIME_STEP_S``; commands apply when they arrive (the profile's watchdog stops the base
  when they cease, and so does a driving client's disconnecting); no ``/clock``, as on a
  robot;
* lock-step (``lockstep=True``): the world stands still until a base reference arrives, then
  advances ``step_s`` and publishes what the sensors measured and ``/clock``
  (``rosgraph_msgs/Clock``), as Gazebo's lockstep with ROS ``use_sim_time``: a client ticking
  once per clock period runs as fast as both sides compute, and a seed repeats the run.
  A new subscriber gets the newest message of its topic at once (the world may be waiting
  for it).

The websocket library is ``websockets`` (asyncio): a server in a few lines with a frame
size limit, no event-loop singleton (unlike Twisted's reactor, which ``roslibpy`` runs in
the same process in tests), and it does not bind ``txaio`` to asyncio, which would stop
``roslibpy``'s Twisted client from loading beside it.
"""

from __future__ import annotations

import asyncio
import json
import math
import signal
import socket
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass, field
from typing import Any

from pico_bt.core import rosmsg

from .rosbridge import (
    HARD_MAX_FRAME_BYTES,
    ProtocolError,
    Request,
    parse_request,
    publish,
    publish_cbor,
    same_type,
    status,
)
from .simio import SimIO

DEFAULT_PORT = 9090  # rosbridge_server's port
DEFAULT_STEP_S = 0.1  # s: one control tick at pico-bt's default 10 Hz
REALTIME_STEP_S = 0.01  # s of world per wake-up in real time (one physics step)
START_TIMEOUT_S = 10.0  # s: binding the port takes milliseconds


@dataclass(frozen=True)
class Topic:
    name: str
    type: str


@dataclass(frozen=True)
class ServedTopics:
    """What the server publishes and takes, from a robot profile (the CLI builds it)."""

    laser: Topic = Topic("/scan", "sensor_msgs/LaserScan")
    odometry: Topic = Topic("/odom", "nav_msgs/Odometry")
    base_reference: Topic = Topic("/cmd_vel", "geometry_msgs/Twist")
    speech: Topic | None = Topic("/text_to_speech/input", "std_msgs/String")
    clock: Topic = Topic("/clock", "rosgraph_msgs/Clock")
    effort: Topic = Topic(rosmsg.EFFORT_TOPIC, rosmsg.EFFORT_TYPE)
    laser_frame: str = "base_laser"
    odometry_frame: str = "odom"
    base_frame: str = "base_link"
    ros: rosmsg.RosVersion = 1


@dataclass(eq=False)
class _Client:
    websocket: Any
    subscribed: dict[str, str] = field(default_factory=dict)  # topic -> compression
    drives: bool = False  # it sent a base reference


@contextmanager
def _corked(clients: set[_Client]) -> Iterator[None]:
    """Hold the frames of one step in the kernel and send them as one (Linux ``TCP_CORK``):
    a client is woken once per step instead of once per topic."""
    cork = getattr(socket, "TCP_CORK", None)
    socks = []
    if cork is not None:
        for c in clients:
            sock = c.websocket.transport.get_extra_info("socket") if c.websocket else None
            if sock is not None:
                with suppress(OSError):
                    sock.setsockopt(socket.IPPROTO_TCP, cork, 1)
                    socks.append(sock)
    try:
        yield
    finally:
        for sock in socks:
            with suppress(OSError):
                sock.setsockopt(socket.IPPROTO_TCP, cork, 0)


@dataclass
class ServerStats:
    connections: int = 0
    requests: int = 0
    refused: int = 0
    commands: int = 0
    steps: int = 0
    busy_s: float = 0.0  # wall time spent answering messages (a measure, not used for logic)


class SimServer:
    """A ``SimIO`` behind a rosbridge v2 websocket (see the module docstring)."""

    def __init__(
        self,
        sim: SimIO,
        topics: ServedTopics = ServedTopics(),
        *,
        host: str = "127.0.0.1",
        port: int = DEFAULT_PORT,
        lockstep: bool = False,
        step_s: float = DEFAULT_STEP_S,
        publish_truth: bool = True,
        log: Callable[[str], None] | None = None,
    ) -> None:
        if not (step_s > 0.0 and math.isfinite(step_s)):
            raise ValueError(f"step_s must be a positive number of seconds, got {step_s}")
        self.sim = sim
        self.topics = topics
        self.host = host
        self.port = port
        self.lockstep = lockstep
        self.step_s = step_s
        self.publish_truth = publish_truth
        self.stats = ServerStats()
        self._log = log or (lambda _text: None)
        self._clients: set[_Client] = set()
        self._latest: dict[str, dict[str, Any]] = {}  # topic -> the newest message
        self._seq: dict[str, int] = {}
        self._published = {
            topics.laser.name,
            topics.odometry.name,
            topics.effort.name,
            rosmsg.GROUND_TRUTH_TOPIC,
        }
        if lockstep:
            self._published.add(topics.clock.name)
        self._types = {
            topics.laser.name: topics.laser.type,
            topics.odometry.name: topics.odometry.type,
            topics.clock.name: topics.clock.type,
            topics.effort.name: topics.effort.type,
            rosmsg.GROUND_TRUTH_TOPIC: rosmsg.GROUND_TRUTH_TYPE,
            rosmsg.GROUND_TRUTH_REQUEST_TOPIC: rosmsg.GROUND_TRUTH_TYPE,
            topics.base_reference.name: topics.base_reference.type,
        }
        if topics.speech is not None:
            self._types[topics.speech.name] = topics.speech.type
        self._thread: threading.Thread | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stop: asyncio.Event | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._publish_new()

    # -- running -----------------------------------------------------------------------------

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    async def serve(
        self, started: Callable[[], None] | None = None, *, stop_on_signals: bool = False
    ) -> None:
        """Serve until ``stop()`` (or the task is cancelled); ``stop_on_signals``: also on
        SIGINT and SIGTERM (the command line's main thread)."""
        from websockets.asyncio.server import serve

        self._loop = asyncio.get_running_loop()
        self._stop = asyncio.Event()
        if stop_on_signals:
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._loop.add_signal_handler(sig, self._stop.set)
        async with serve(
            self._handle,
            self.host,
            self.port,
            max_size=HARD_MAX_FRAME_BYTES,
            compression=None,  # as rosbridge_server (no permessage-deflate): CBOR is the packing
        ) as server:
            self.port = server.sockets[0].getsockname()[
                1
            ]  # the port given, or the one picked for 0
            ticker = None if self.lockstep else asyncio.create_task(self._real_time())
            if started is not None:
                started()
            try:
                await self._stop.wait()
            finally:
                if ticker is not None:
                    ticker.cancel()
                server.close()
                await server.wait_closed()

    def start(self) -> SimServer:
        """Serve on a thread of its own; returns once the port is bound (tests, benchmarks)."""

        def run() -> None:
            try:
                asyncio.run(self.serve(self._ready.set))
            except BaseException as exc:  # reported to start()'s caller
                self._error = exc
                self._ready.set()

        self._thread = threading.Thread(target=run, name="sim-server", daemon=True)
        self._thread.start()
        if not self._ready.wait(START_TIMEOUT_S) or self._error is not None:
            raise RuntimeError(f"the simulator server did not start: {self._error}")
        return self

    def stop(self) -> None:
        """Close every connection and the port; joins the thread ``start`` made."""
        loop, stop = self._loop, self._stop
        if loop is not None and stop is not None and not loop.is_closed():
            loop.call_soon_threadsafe(stop.set)
        if self._thread is not None:
            self._thread.join(START_TIMEOUT_S)
            self._thread = None

    def __enter__(self) -> SimServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # -- connections -------------------------------------------------------------------------

    async def _handle(self, websocket: Any) -> None:
        from websockets.exceptions import ConnectionClosed

        client = _Client(websocket)
        self._clients.add(client)
        self.stats.connections += 1
        self._log(f"client connected from {websocket.remote_address}")
        try:
            async for frame in websocket:
                for reply in self._answer(client, frame):
                    await websocket.send(reply)
        except ConnectionClosed as exc:
            self._log(f"client connection closed ({exc})")
        finally:
            self._clients.discard(client)
            if client.drives and not self.lockstep:
                self.sim.send_base_reference(0.0, 0.0, 0.0)  # the driver is gone: stop the base

    def _answer(self, client: _Client, frame: str | bytes) -> list[str | bytes]:
        """The replies to one frame, in order (a refusal is a status message)."""
        self.stats.requests += 1
        t0 = time.perf_counter()
        try:
            request = parse_request(frame)
            return self._serve_request(client, request)
        except (ProtocolError, rosmsg.MessageError) as exc:
            self.stats.refused += 1
            rid = exc.id if isinstance(exc, ProtocolError) else None
            return [status(str(exc), id=rid)]
        except Exception as exc:  # a bug here must not end the server
            self.stats.refused += 1
            self._log(f"internal error on a client message: {exc!r}")
            return [status(f"internal error: {exc!r}")]
        finally:
            self.stats.busy_s += time.perf_counter() - t0

    def _serve_request(self, client: _Client, r: Request) -> list[str | bytes]:
        known = self._types.get(r.topic)
        if r.type is not None and known is not None and not same_type(r.type, known):
            raise ProtocolError(f"{r.op} {r.topic}: the topic carries {known}, not {r.type}", r.id)
        if r.op == "subscribe":
            if known is None and r.type is None:
                raise ProtocolError(f"subscribe {r.topic}: unknown topic and no 'type' given", r.id)
            client.subscribed[r.topic] = r.compression
            latest = self._latest.get(r.topic)
            return [self._frame(r.topic, latest, r.compression)] if latest is not None else []
        if r.op == "unsubscribe":
            client.subscribed.pop(r.topic, None)
            return []
        if r.op in ("advertise", "unadvertise"):
            return []
        assert r.msg is not None  # publish
        if r.topic == self.topics.base_reference.name:
            return self._take_command(client, r.msg)
        if self.topics.speech is not None and r.topic == self.topics.speech.name:
            self.sim.speak(rosmsg.string_data(r.msg))
            return []
        if r.topic == rosmsg.GROUND_TRUTH_REQUEST_TOPIC:
            if self.publish_truth:
                request = rosmsg.string_data(r.msg)
                self._send(
                    rosmsg.GROUND_TRUTH_TOPIC, rosmsg.string(json.dumps(self._totals(request)))
                )
            return []
        if r.topic in self._published:
            raise ProtocolError(f"publish {r.topic}: the simulator publishes this topic", r.id)
        return []  # nothing here listens to it (a door, a bumper): accepted, as ROS would

    def _take_command(self, client: _Client, msg: dict[str, Any]) -> list[str | bytes]:
        vx, vy, va = rosmsg.twist_velocity(msg)
        self.sim.send_base_reference(vx, vy, va)
        client.drives = True
        self.stats.commands += 1
        if self.lockstep:
            self.sim.sleep(self.step_s)
            self.stats.steps += 1
            with _corked(self._clients):
                self._publish_new()
        return []

    # -- publishing ------------------------------------------------------------------------------

    async def _real_time(self) -> None:
        loop = asyncio.get_running_loop()
        t0 = loop.time()
        k = 0
        while True:
            k += 1
            await asyncio.sleep(max(0.0, t0 + k * REALTIME_STEP_S - loop.time()))
            self.sim.sleep(REALTIME_STEP_S)
            self.stats.steps += 1
            self._publish_new()

    def _publish_new(self) -> None:
        """Send what the sensors measured since the last call and the true pose (with each
        odometry message), the clock last (lock-step): a client woken by the clock has all
        of the step."""
        t = self.topics
        scan = self.sim.read_laser_data()
        if scan is not None:
            self._send(
                t.laser.name,
                rosmsg.laser_scan(
                    scan, t.laser_frame, t.ros, self._next(t.laser.name), as_array=True
                ),
            )
        odom = self.sim.read_odometry_data()
        if odom is not None:
            self._send(
                t.odometry.name,
                rosmsg.odometry(
                    odom, t.odometry_frame, t.base_frame, t.ros, self._next(t.odometry.name)
                ),
            )
        effort = self.sim.read_control_effort()
        if effort is not None:
            self._send(
                t.effort.name,
                rosmsg.wrench_stamped(effort, t.base_frame, t.ros, self._next(t.effort.name)),
            )
        if odom is not None:
            self._publish_truth()
        if self.lockstep:
            self._send(t.clock.name, rosmsg.clock(self.sim.now(), t.ros))

    def _publish_truth(self) -> None:
        """The true pose and contacts (cheap: no pass over the poses); the totals
        (clearance, distance: a pass over every pose since the last) only when asked
        (``_totals``), so they cost nothing per step."""
        if self.publish_truth:
            truth = self.sim.truth
            x, y, yaw = truth.pose
            doc = {"t": self.sim.now(), "x": x, "y": y, "yaw": yaw, "collisions": truth.collisions}
            self._send(rosmsg.GROUND_TRUTH_TOPIC, rosmsg.string(json.dumps(doc)))

    def _totals(self, request: str) -> dict[str, Any]:
        """The answer to a request on ``GROUND_TRUTH_REQUEST_TOPIC``: the run's totals now."""
        truth = self.sim.truth
        clearance = truth.min_clearance
        return {
            "request": request,
            "t": self.sim.now(),
            "collisions": truth.collisions,
            "min_clearance": clearance if math.isfinite(clearance) else None,
            "distance": truth.distance,
        }

    def _next(self, topic: str) -> int:
        self._seq[topic] = self._seq.get(topic, -1) + 1
        return self._seq[topic]

    @staticmethod
    def _frame(topic: str, msg: dict[str, Any], compression: str) -> str | bytes:
        return publish_cbor(topic, msg) if compression == "cbor" else publish(topic, msg)

    def _send(self, topic: str, msg: dict[str, Any]) -> None:
        """Publish ``msg`` to the topic's subscribers, encoded once per compression asked."""
        self._latest[topic] = msg
        by_compression: dict[str, list[Any]] = {}
        for c in self._clients:
            compression = c.subscribed.get(topic)
            if compression is not None:
                by_compression.setdefault(compression, []).append(c.websocket)
        if by_compression:
            from websockets.asyncio.server import broadcast

            for compression, sockets in by_compression.items():
                broadcast(sockets, self._frame(topic, msg, compression))
