"""``BridgeIO`` against the simulator served over rosbridge on loopback (``tests.bridge``).

The duties of a real robot: no start without a fresh scan and odometry (the missing topic
named), the laser checked against the profile, zero velocity on a stale scan, on close and
when a run raises; the robot's clock followed (``/clock`` from the lock-step server, the
laptop's clock with the stamps carried over otherwise); ground truth only from the simulator.
"""

from __future__ import annotations

import socket
from pathlib import Path

import numpy as np
import pytest

from pico_bt.core.problems import InputError
from pico_bt.robots.bridge import BridgeIO, parse_bridge_url
from pico_bt.robots.profiles import load_profile
from pico_bt.runtime.runner import MissionRunner
from tests.bridge import served

WAIT_S = 10.0
PICO = load_profile("pico")


def profile_file(tmp_path: Path, old: str, new: str) -> str:
    """The pico profile with one text replaced, as a user's file."""
    text = (Path(__file__).resolve().parents[3] / "pico_bt/robots/profiles/pico.yaml").read_text()
    assert old in text
    path = tmp_path / "variant.yaml"
    path.write_text(text.replace(old, new), encoding="utf-8")
    return str(path)


def test_open_waits_for_scan_and_odometry_and_follows_the_simulated_clock() -> None:
    with served() as server, BridgeIO.open(server.url, PICO) as io:
        assert io.ok() and io.now() == 0.0
        scan = io.read_laser_data()
        odom = io.read_odometry_data()
        assert scan is not None and odom is not None
        assert len(scan.ranges) == 1000 and scan.timestamp == 0.0
        # CBOR carries float32 ranges, as ROS holds them
        truth_scan = server.sim.true_ranges()
        hit = np.isfinite(truth_scan) & scan.valid
        assert np.abs(scan.ranges[hit] - truth_scan[hit]).max() < 0.05
        assert io.read_laser_data() is None  # a message is read once
        for k in range(1, 4):
            io.send_base_reference(0.3, 0.0, 0.0)
            io.sleep(0.1)  # returns when /clock has advanced
            assert io.now() == pytest.approx(0.1 * k)
            assert io.read_laser_data() is not None
        effort = io.read_control_effort()
        assert effort is not None and effort.x > 0.0  # accelerating forward
        assert io.truth is not None and io.truth.pose == server.sim.truth.pose
        assert len(io.truth.trajectory) == 4  # t = 0 and after each of the three steps


def test_without_published_truth_there_is_none() -> None:
    with served(publish_truth=False) as server, BridgeIO.open(server.url, PICO) as io:
        io.send_base_reference(0.0, 0.0, 0.0)
        io.sleep(0.1)
        assert io.truth is None


def test_a_silent_topic_is_named_after_the_timeout(tmp_path: Path) -> None:
    wrong = load_profile(profile_file(tmp_path, "/pico/laser", "/pico/lidar"))
    with served() as server, pytest.raises(InputError) as err:
        BridgeIO.open(server.url, wrong, ready_timeout_s=2.0)
    assert [p.file for p in err.value.problems] == ["/pico/lidar"]  # odometry did come
    assert "no message within 2 s" in err.value.problems[0].message


def test_a_laser_unlike_the_profile_is_refused(tmp_path: Path) -> None:
    hokuyo_only = load_profile(
        profile_file(tmp_path, "{min: 1000, max: 1081}", "{min: 1081, max: 1081}")
    )
    with served() as server, pytest.raises(InputError) as err:
        BridgeIO.open(server.url, hokuyo_only)
    assert "the scan has 1000 beams" in str(err.value) and "laser.beams expects 1081..1081" in str(
        err.value
    )


def test_no_bridge_at_the_address_is_bad_input() -> None:
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(InputError, match="no rosbridge answered"):
        BridgeIO.open(f"ws://127.0.0.1:{port}", PICO, connect_timeout_s=0.5)


@pytest.mark.parametrize("url", ["http://robot:9090", "ws://robot", "robot:9090", "ws://:9090"])
def test_a_bridge_url_needs_scheme_host_and_port(url: str) -> None:
    with pytest.raises(InputError, match="rosbridge URL"):
        parse_bridge_url(url)


class FakeWall:
    def __init__(self) -> None:
        self.t = 100.0

    def __call__(self) -> float:
        return self.t


def test_a_stale_scan_stops_the_base(tmp_path: Path) -> None:
    wall_clock = load_profile(profile_file(tmp_path, "clock: auto", "clock: wall"))
    wall = FakeWall()
    with served() as server, BridgeIO.open(server.url, wall_clock, wall=wall) as io:
        io.send_base_reference(0.3, 0.0, 0.0)
        assert io.last_sent == (0.3, 0.0, 0.0) and io.stale_stops == 0
        wall.t += 0.6  # no scan for 0.6 s of the laptop's clock
        assert io.scan_age() > 0.5
        io.send_base_reference(0.3, 0.0, 0.0)
        assert io.last_sent == (0.0, 0.0, 0.0) and io.stale_stops == 1


def test_close_sends_zero_velocity_before_the_connection_closes() -> None:
    with served() as server:
        io = BridgeIO.open(server.url, PICO)
        io.send_base_reference(0.4, 0.0, 0.5)
        io.sleep(0.1)
        assert server.sim.command == (0.4, 0.0, 0.5)
        io.close()
        assert server.sim.command == (0.0, 0.0, 0.0)
        assert not io.ok()


class Explodes:
    """A tree whose third tick raises (a bug in a behaviour)."""

    def __new__(cls) -> object:
        import py_trees
        from py_trees.common import Status

        class Boom(py_trees.behaviour.Behaviour):
            def __init__(self) -> None:
                super().__init__("Boom")
                self.ticks = 0
                self.bb = self.attach_blackboard_client("Boom")
                self.bb.register_key("/command", access=py_trees.common.Access.WRITE)

            def update(self) -> Status:
                from pico_bt.core.io import Command

                self.ticks += 1
                if self.ticks == 3:
                    raise RuntimeError("a bug")
                self.bb.set("/command", Command(0.4, 0.0, 0.0))
                return Status.RUNNING

        return Boom()


def test_a_run_that_raises_leaves_the_base_stopped() -> None:
    with served() as server, BridgeIO.open(server.url, PICO) as io:
        runner = MissionRunner(Explodes(), io)  # type: ignore[arg-type]
        with pytest.raises(RuntimeError, match="a bug"):
            runner.run()
        assert io.last_sent == (0.0, 0.0, 0.0) and io.commands_sent == 3


def test_a_lost_connection_stops_the_run() -> None:
    with served() as server:
        io = BridgeIO.open(server.url, PICO)
        try:
            server.stop()
            assert io._disconnected.wait(WAIT_S)
            assert not io.ok() and "lost" in (io.stop_reason or "")
        finally:
            io.close()


def test_against_a_real_time_robot_the_laptops_clock_is_followed() -> None:
    with served(lockstep=False) as server, BridgeIO.open(server.url, PICO) as io:
        assert not io.uses_sim_time  # no /clock: a robot
        stamps = []
        for _ in range(3):
            io.send_base_reference(0.0, 0.0, 0.2)
            io.sleep(0.1)  # a real 0.1 s: the robot's world moves on its own
            scan = io.read_laser_data()
            if scan is not None:
                stamps.append(scan.timestamp)
                # robot stamps carried to the laptop's clock: never after their arrival
                assert io.now() - scan.timestamp >= 0.0 and io.scan_age() >= 0.0
        assert len(stamps) >= 1 and stamps == sorted(stamps)


def test_cbor_typed_arrays_become_numpy_arrays_wherever_they_are() -> None:
    import cbor2

    from pico_bt.robots.transport import typed_arrays

    f32 = cbor2.CBORTag(85, np.array([1.5, 2.5], dtype="<f4").tobytes())
    u16 = cbor2.CBORTag(69, np.array([7], dtype="<u2").tobytes())
    doc = cbor2.loads(cbor2.dumps({"msg": {"ranges": f32, "covariance": [0.0] * 36,
                                           "nested": [{"ids": u16}], "other": cbor2.CBORTag(999, 5)}}))  # fmt: skip
    out = typed_arrays(doc)["msg"]
    assert out["ranges"].tolist() == [1.5, 2.5] and out["ranges"].dtype == np.float32
    assert out["nested"][0]["ids"].tolist() == [7]
    assert out["covariance"] == [0.0] * 36
    assert isinstance(out["other"], cbor2.CBORTag)  # not a typed array: left alone
