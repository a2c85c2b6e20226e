"""The simulator served over rosbridge (``pico_bt.sim.server``), driven as any client would.

A plain ``roslibpy`` client (no pico-bt code on its side) subscribes, publishes a base
reference and sees the lock-step world advance; a raw websocket client sends what no
rosbridge client should (malformed, unknown, oversized, binary frames) and gets rosbridge
``status`` errors while the server goes on serving. Waits are on queues with timeouts
(no sleeps); every server is stopped and its port closed by ``tests.bridge.served``.
"""

from __future__ import annotations

import json
import queue
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import pytest
import roslibpy
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from pico_bt.core import rosmsg
from pico_bt.sim.rosbridge import HARD_MAX_FRAME_BYTES, MAX_MESSAGE_BYTES
from pico_bt.sim.server import SimServer
from tests.bridge import served

WAIT_S = 10.0  # s: a generous bound for one message on loopback
PICO = {"laser": "/pico/laser", "odom": "/pico/odom", "cmd": "/pico/cmd_vel"}


@contextmanager
def ros_client(server: SimServer) -> Iterator[roslibpy.Ros]:
    ros = roslibpy.Ros(host=server.host, port=server.port)
    ros.run(timeout=WAIT_S)
    try:
        yield ros
    finally:
        ros.close()
        ros.factory.stopTrying()


def subscribe(ros: roslibpy.Ros, topic: str, type_: str) -> queue.Queue[dict[str, Any]]:
    inbox: queue.Queue[dict[str, Any]] = queue.Queue()
    roslibpy.Topic(ros, topic, type_).subscribe(inbox.put)
    return inbox


def twist(vx: float, va: float = 0.0) -> roslibpy.Message:
    return roslibpy.Message(rosmsg.twist(vx, 0.0, va))


def test_a_plain_roslibpy_client_drives_the_lockstep_world() -> None:
    with served() as server, ros_client(server) as ros:
        clock = subscribe(ros, "/clock", "rosgraph_msgs/Clock")
        scans = subscribe(ros, PICO["laser"], "sensor_msgs/LaserScan")
        odom = subscribe(ros, PICO["odom"], "nav_msgs/Odometry")
        # a new subscriber gets the newest message at once: the world waits at t = 0
        assert rosmsg.clock_seconds(clock.get(timeout=WAIT_S)) == 0.0
        first = rosmsg.laser_data(scans.get(timeout=WAIT_S))
        assert len(first.ranges) == 1000 and first.timestamp == 0.0
        assert rosmsg.odometry_data(odom.get(timeout=WAIT_S)).x == 0.0
        cmd = roslibpy.Topic(ros, PICO["cmd"], "geometry_msgs/Twist")
        for k in range(1, 6):
            cmd.publish(twist(0.4))
            assert rosmsg.clock_seconds(clock.get(timeout=WAIT_S)) == pytest.approx(0.1 * k)
            scan = rosmsg.laser_data(scans.get(timeout=WAIT_S))
            assert scan.timestamp == pytest.approx(0.1 * k)
        moved = rosmsg.odometry_data(odom.get(timeout=WAIT_S))
        while not odom.empty():
            moved = rosmsg.odometry_data(odom.get_nowait())
        assert 0.05 < moved.x < 0.25  # 0.5 s at up to 0.4 m/s, from standstill
        assert clock.empty()  # nothing happens without a command
        assert server.stats.commands == 5 and server.stats.refused == 0


def test_the_real_time_world_advances_without_commands() -> None:
    with served(lockstep=False) as server, ros_client(server) as ros:
        scans = subscribe(ros, PICO["laser"], "sensor_msgs/LaserScan")
        stamps = [rosmsg.header_seconds(scans.get(timeout=WAIT_S)) for _ in range(3)]
        assert stamps[0] < stamps[1] < stamps[2]  # 10 Hz in wall time
        assert server.stats.steps > 0 and server.stats.commands == 0


def test_a_cbor_subscriber_gets_binary_frames_with_float32_ranges() -> None:
    import cbor2

    with served() as server, connect(server.url) as ws:
        ws.send(json.dumps({"op": "subscribe", "topic": PICO["laser"], "compression": "cbor"}))
        frame = ws.recv(timeout=WAIT_S)
        assert isinstance(frame, bytes)
        doc = cbor2.loads(frame)
        tag = doc["msg"]["ranges"]
        assert doc["op"] == "publish" and tag.tag == 85  # RFC 8746 float32 little endian
        assert len(tag.value) == 4 * 1000


def status_of(ws: Any, frame: str | bytes) -> dict[str, Any]:
    ws.send(frame)
    reply = json.loads(ws.recv(timeout=WAIT_S))
    assert reply["op"] == "status" and reply["level"] == "error", reply
    return reply


@pytest.mark.parametrize(
    ("frame", "words"),
    [
        ("not json at all", "not JSON"),
        ("[1, 2, 3]", "JSON object"),
        (json.dumps({"topic": "/x"}), "no 'op'"),
        (json.dumps({"op": "call_service", "service": "/reset", "id": "c1"}), "not served"),
        (json.dumps({"op": "subscribe"}), "topic"),
        (json.dumps({"op": "subscribe", "topic": "/nothing/here"}), "unknown topic"),
        (json.dumps({"op": "subscribe", "topic": PICO["laser"], "type": "std_msgs/String"}), "carries"),
        (json.dumps({"op": "subscribe", "topic": PICO["laser"], "compression": "png"}), "compression"),
        (json.dumps({"op": "publish", "topic": PICO["cmd"]}), "'msg'"),
        (json.dumps({"op": "publish", "topic": PICO["cmd"], "msg": {"linear": 1}}), "Twist"),
        ('{"op": "publish", "topic": "/pico/cmd_vel", "msg": '
         '{"linear": {"x": NaN}, "angular": {"z": 0}}}', "finite"),
        (json.dumps({"op": "publish", "topic": PICO["laser"], "msg": {}}), "publishes this topic"),
        (json.dumps({"op": "advertise", "topic": PICO["cmd"]}), "'type'"),
        (b"\x82\x01\x02", "binary"),
        ("x" * (MAX_MESSAGE_BYTES + 1), "refused"),
    ],
    ids=lambda v: v[:30] if isinstance(v, str) else None,
)  # fmt: skip
def test_bad_messages_get_a_status_error_and_the_server_serves_on(
    frame: str | bytes, words: str
) -> None:
    with served() as server:
        with connect(server.url, max_size=None) as ws:
            reply = status_of(ws, frame)
            assert words in reply["msg"]
            # the same connection still works
            ws.send(json.dumps({"op": "subscribe", "topic": "/clock"}))
            assert json.loads(ws.recv(timeout=WAIT_S))["topic"] == "/clock"
        assert server.stats.refused == 1 and server.stats.commands == 0
        assert server.sim.command == (0.0, 0.0, 0.0)


def test_a_request_id_is_echoed_in_its_status() -> None:
    with served() as server, connect(server.url) as ws:
        reply = status_of(ws, json.dumps({"op": "call_service", "service": "/s", "id": "q7"}))
        assert reply["id"] == "q7"


def test_a_frame_past_the_hard_limit_closes_only_its_connection() -> None:
    with served() as server:
        with connect(server.url, max_size=None) as ws:
            ws.send("y" * (HARD_MAX_FRAME_BYTES + 1))
            with pytest.raises(ConnectionClosed) as closed:
                ws.recv(timeout=WAIT_S)
            assert closed.value.rcvd is not None and closed.value.rcvd.code == 1009
        with connect(server.url) as ws:  # the server itself serves on
            ws.send(json.dumps({"op": "subscribe", "topic": "/clock"}))
            assert json.loads(ws.recv(timeout=WAIT_S))["op"] == "publish"


def test_speech_reaches_the_simulator_and_truth_is_published_and_answered() -> None:
    with served() as server, ros_client(server) as ros:
        truth = subscribe(ros, rosmsg.GROUND_TRUTH_TOPIC, rosmsg.GROUND_TRUTH_TYPE)
        clock = subscribe(ros, "/clock", "rosgraph_msgs/Clock")
        clock.get(timeout=WAIT_S)
        roslibpy.Topic(ros, "/pico/text_to_speech/input", "std_msgs/String").publish(
            roslibpy.Message({"data": "hello"})
        )
        roslibpy.Topic(ros, PICO["cmd"], "geometry_msgs/Twist").publish(twist(0.0))
        clock.get(timeout=WAIT_S)  # the command arrived after the speech, on one connection
        assert server.sim.speech.said("hello")
        start = json.loads(rosmsg.string_data(truth.get(timeout=WAIT_S)))
        after = json.loads(rosmsg.string_data(truth.get(timeout=WAIT_S)))
        x, y, yaw = server.sim.truth.pose
        assert start["t"] == 0.0 and after["t"] == pytest.approx(0.1)
        assert (after["x"], after["y"], after["yaw"]) == (x, y, yaw)
        assert after["collisions"] == 0
        # the totals (a pass over every pose) come when asked
        roslibpy.Topic(ros, rosmsg.GROUND_TRUTH_REQUEST_TOPIC, "std_msgs/String").publish(
            roslibpy.Message({"data": "r1"})
        )
        totals = json.loads(rosmsg.string_data(truth.get(timeout=WAIT_S)))
        assert totals["request"] == "r1" and totals["t"] == pytest.approx(0.1)
        assert totals["min_clearance"] == pytest.approx(server.sim.truth.min_clearance)
        assert totals["distance"] == server.sim.truth.distance


def test_without_truth_nothing_is_published_on_the_truth_topic() -> None:
    with served(publish_truth=False) as server, connect(server.url) as ws:
        ws.send(json.dumps({"op": "subscribe", "topic": rosmsg.GROUND_TRUTH_TOPIC}))
        ws.send(json.dumps({"op": "subscribe", "topic": "/clock"}))
        assert json.loads(ws.recv(timeout=WAIT_S))["topic"] == "/clock"


def test_stop_closes_the_port() -> None:
    with served() as server:
        url = server.url
    with pytest.raises(OSError):
        connect(url, open_timeout=WAIT_S).close()
