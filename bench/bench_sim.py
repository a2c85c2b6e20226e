"""Simulator speed: real-time factor driving a scripted path through maps/escape_room.yaml.

A 10 Hz loop (read laser, odometry, effort; send a command; ``sleep(0.1)``) steers PICO from
its start pose through waypoints out along the exit corridor. It steers from the ground-truth
pose (this measures the simulator, not a controller; with the realistic profile's odometry
drift an odometry-steered run meets the corridor wall) but reads every message as a robot
program would. Prints, per profile, simulated and wall time, the
real-time factor, the wall time per simulated second and per control tick, and the ground
truth at the end. Run: ``python bench/bench_sim.py``.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

from pico_bt.sim import SimIO
from pico_bt.worlds.maps import load_map

MAP = Path(__file__).resolve().parent.parent / "maps" / "escape_room.yaml"
WAYPOINTS = [(2.5, 2.0), (4.6, 2.0), (8.8, 2.0)]  # m, world frame: to the exit, down the corridor
TICK_S = 0.1
MAX_SIM_S = 120.0
REACHED_M = 0.1
SPEED = 0.5  # m/s
TURN_GAIN = 2.0  # rad/s per rad of heading error


def drive(profile: str, seed: int = 0) -> tuple[float, float, SimIO]:
    m = load_map(MAP)
    sio = SimIO(m, profile, seed)
    goal = 0
    t0 = time.perf_counter()
    while goal < len(WAYPOINTS) and sio.now() < MAX_SIM_S:
        sio.read_laser_data()
        sio.read_control_effort()
        sio.read_odometry_data()
        pose = sio.truth.pose
        gx, gy = WAYPOINTS[goal]
        dx, dy = gx - pose[0], gy - pose[1]
        if math.hypot(dx, dy) < REACHED_M:
            goal += 1
            continue
        err = math.remainder(math.atan2(dy, dx) - pose[2], 2 * math.pi)
        forward = SPEED * max(0.0, math.cos(err)) ** 4
        sio.send_base_reference(forward, 0.0, TURN_GAIN * err)
        sio.sleep(TICK_S)
    wall = time.perf_counter() - t0
    return sio.now(), wall, sio


def main() -> None:
    for profile in ("emc2018", "realistic"):
        drive(profile)  # warm-up
        sim_s, wall_s, sio = drive(profile)
        ticks = round(sim_s / TICK_S)
        tr = sio.truth
        x, y, _ = tr.pose
        print(
            f"{profile:9s}: {sim_s:6.1f} s simulated in {wall_s * 1e3:7.1f} ms wall "
            f"-> real-time factor {sim_s / wall_s:6.0f}x; {wall_s / sim_s * 1e3:5.2f} ms per "
            f"simulated s, {wall_s / ticks * 1e3:5.3f} ms per 0.1 s tick (incl. one scan)"
        )
        print(
            f"{'':11s}end ({x:.2f}, {y:.2f}), distance {tr.distance:.2f} m, collisions "
            f"{tr.collisions}, min clearance {tr.min_clearance:.3f} m"
        )


if __name__ == "__main__":
    main()
