"""``perceive`` benchmark: scans per second on 1081-beam Hokuyo recordings (target >= 200).

    python bench/bench_perceive.py [--seconds S] [--rounds N]

A simulated drive through the bundled hospital under the ``hokuyo`` profile, every scan
(35.7 Hz) with the newest odometry (10 Hz), as a robot's recorder keeps them, is written as a
rosbag2 MCAP recording with ``rosbags``;
then, best of ``--rounds`` (the machine is shared): reading it (``open_recording``), the
perception pipeline alone on every scan (points, lines, corners, doors both ways, furthest
point), the same with localisation, and the whole command (``perceive_recording``: JSON lines,
picture, summary). Each is printed as scans/s and its ratio to the target (wall clock, what
the target is about), and as scans/s of the process's CPU time (``time.process_time``: on a
machine shared with other work, the steadier figure). The same for the CARMEN logs of
``../shared`` when present (180 and 360 beams).
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

PROJECT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(PROJECT))  # for tests.pico_bt.recordings.bags (the bag writer)

from pico_bt.recordings import Recording, open_recording  # noqa: E402
from pico_bt.recordings.perceive import perceive_recording, perceive_scans  # noqa: E402
from pico_bt.sim import SimIO  # noqa: E402
from pico_bt.worlds.maps import load_map  # noqa: E402
from tests.pico_bt.recordings.bags import TICK, Drive, write_bag  # noqa: E402

TARGET = 200.0  # scans/s of 1081 beams (issue 11)


def hospital_drive(seconds: float) -> Drive:
    world = load_map(PROJECT / "maps" / "hospital.yaml")
    sio = SimIO(world, profile="hokuyo", seed=1)
    period = 1.0 / sio.profile.laser_rate_hz
    d = Drive([], [], [])
    odom = sio.read_odometry_data()
    for k in range(round(seconds / period)):
        sio.sleep(period)
        scan, new = sio.read_laser_data(), sio.read_odometry_data()
        odom = new or odom
        assert scan is not None and odom is not None
        d.scans.append(scan)
        d.odometry.append(odom)
        d.truth.append(sio.world.pose)
        if k % round(TICK / period) == 0:  # the tree's 10 Hz command
            sio.send_base_reference(0.3, 0.0, 0.25 * math.sin(0.3 * k * period))
    return d


def best(fn: Callable[[], object], rounds: int) -> tuple[float, float]:
    """The shortest wall time and the shortest CPU time of ``rounds`` calls, s."""
    wall = cpu = math.inf
    for _ in range(rounds):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu


def report(name: str, rec: Recording, rounds: int, out: Path) -> None:
    n = len(rec)
    beams = len(rec.scans[0].laser.ranges)
    rows = [
        ("perception", lambda: sum(1 for _ in perceive_scans(rec, localise=False))),
        ("perception + localisation", lambda: sum(1 for _ in perceive_scans(rec))),
        ("whole command (files, picture)", lambda: perceive_recording(rec, out)),
    ]
    print(f"{name}: {n} scans of {beams} beams")
    for label, fn in rows:
        wall, cpu = best(fn, rounds)
        rate = n / wall
        print(
            f"  {label:32s} {rate:7.0f} scans/s  ({rate / TARGET:.2f}x the {TARGET:.0f}/s target)"
            f"  CPU {n / cpu:5.0f} scans/s"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="simulated drive, s")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        bag = write_bag(hospital_drive(args.seconds), Path(tmp) / "hokuyo_mcap", "mcap")
        read, _ = best(lambda: open_recording(bag), args.rounds)
        rec = open_recording(bag)
        print(f"reading the MCAP recording: {len(rec) / read:.0f} scans/s")
        report("hokuyo drive through maps/hospital.yaml", rec, args.rounds, Path(tmp) / "out")
        carmen = PROJECT.parent / "shared" / "data" / "carmen"
        for log in sorted(carmen.glob("*.log.gz")):
            report(log.name, open_recording(log), args.rounds, Path(tmp) / log.name)


if __name__ == "__main__":
    main()
