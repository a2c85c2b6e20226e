"""``pico-bt sim serve``: the simulator as a robot behind rosbridge (``pico_bt.sim.server``).

It publishes the simulated laser and odometry on the topics of a robot profile and takes
its base reference and speech, so ``pico-bt run TREE --robot NAME --bridge ws://HOST:PORT``
(or any rosbridge client: roslibjs, roslibpy, Foxglove) drives it as it would the robot.
It listens on 127.0.0.1 unless ``--host`` says otherwise. ``--lockstep`` makes the world
wait for each base reference and publish ``/clock`` (simulated time), for runs much faster
than real time that repeat from the seed.
"""

from __future__ import annotations

import argparse
import asyncio
import sys
from pathlib import Path
from typing import Any

from pico_bt.cli.common import EXIT_OK, bad_input, behaviour_registry, mission_registry
from pico_bt.core.problems import InputError, Problem, closest_name

LOOPBACK = ("127.0.0.1", "localhost", "::1")


def resolve_map(name: str | None) -> Path:
    """A map from what the user typed: a path, a bundled map's name or a mission's name (the
    map of its default tree); without one, the map of the first installed mission's tree."""
    from pico_bt.core.bundled import bundled_file, bundled_names

    missions = mission_registry()
    if name is not None:
        path = Path(name)
        if path.exists() or path.suffix in (".yaml", ".yml", ".json", ".png", ".pgm"):
            return path
        found = bundled_file("maps", name)
        if found is not None:
            return found
        if name not in missions:
            names = bundled_names("maps")
            raise InputError(
                [
                    Problem(
                        name,
                        None,
                        "",
                        "no such map file, bundled map or mission; bundled maps: "
                        + ", ".join(names),
                        closest_name(name, names + missions.names()),
                    )
                ]
            )
    mission = missions.get(name) if name is not None else missions.get(missions.names()[0])
    from pico_bt.cli.run import resolve_tree
    from pico_bt.trees.loader import load_tree

    loaded = load_tree(resolve_tree(mission.name, missions), behaviour_registry())
    if loaded.map_path is None:
        raise InputError(
            [Problem("--map", None, "", f"mission '{mission.name}' names no map; pass --map")]
        )
    return Path(loaded.map_path)


def served_topics(profile: Any) -> Any:
    """The server's topics from a robot profile (the simulator does not read profiles)."""
    from pico_bt.sim.server import ServedTopics, Topic

    t = profile.topics
    return ServedTopics(
        laser=Topic(t.laser.topic, t.laser.type),
        odometry=Topic(t.odometry.topic, t.odometry.type),
        base_reference=Topic(t.base_reference.topic, t.base_reference.type),
        speech=Topic(t.speech.topic, t.speech.type) if t.speech is not None else None,
        clock=Topic(t.clock.topic, t.clock.type),
        effort=Topic(t.effort.topic, t.effort.type),
        laser_frame=profile.frames.laser or "base_laser",
        odometry_frame=profile.frames.odometry,
        base_frame=profile.frames.base,
        ros=profile.ros,
    )


def cmd_serve(args: argparse.Namespace) -> int:
    from pico_bt.robots.profiles import load_profile
    from pico_bt.sim.profiles import PROFILES
    from pico_bt.sim.server import SimServer
    from pico_bt.sim.simio import SimIO
    from pico_bt.worlds.maps import load_map

    problems = []
    if args.profile not in PROFILES:
        problems.append(
            Problem(
                "--profile",
                None,
                "",
                f"unknown profile '{args.profile}'; valid: {', '.join(sorted(PROFILES))}",
                closest_name(args.profile, PROFILES),
            )
        )
    if not 0 <= args.port <= 65535:
        problems.append(Problem("--port", None, "", f"{args.port} is not a TCP port (0..65535)"))
    if not args.step > 0:
        problems.append(Problem("--step", None, "", "must be a positive number of seconds"))
    try:
        robot = load_profile(args.robot)
        world = load_map(resolve_map(args.map), missions=mission_registry().names())
    except InputError as exc:
        problems += exc.problems
    if problems:
        return bad_input(InputError(problems))
    if args.host not in LOOPBACK:
        print(
            f"warning: listening on {args.host}: anyone who reaches it can drive the simulated robot",
            file=sys.stderr,
        )
    sim = SimIO(world, profile=args.profile, seed=args.seed)
    server = SimServer(
        sim,
        served_topics(robot),
        host=args.host,
        port=args.port,
        lockstep=args.lockstep,
        step_s=args.step,
        publish_truth=not args.no_truth,
        log=(lambda text: print(text, file=sys.stderr)) if args.verbose else None,
    )
    clock = f"lock-step, {args.step:g} s per base reference" if args.lockstep else "real time"
    started = lambda: print(  # noqa: E731
        f"serving {world.name} as {robot.name} on {server.url} ({clock}); Ctrl-C stops", flush=True
    )
    try:
        asyncio.run(server.serve(started, stop_on_signals=True))  # Ctrl-C and `kill` stop it
    except OSError as exc:  # the port is taken, the host is not this machine's
        return bad_input(
            InputError(
                [Problem("--port", None, "", f"cannot listen on {args.host}:{args.port}: {exc}")]
            )
        )
    truth = sim.truth
    print(
        f"stopped at sim {sim.now():.1f} s: {server.stats.commands} base references, "
        f"{server.stats.refused} messages refused, "
        f"{1e3 * server.stats.busy_s / max(1, server.stats.requests):.2f} ms per message, "
        f"collisions {truth.collisions}, "
        f"min clearance {truth.min_clearance:.3f} m, distance {truth.distance:.1f} m"
    )
    return EXIT_OK


def add_parser(sub: Any) -> None:
    from pico_bt.sim.server import DEFAULT_PORT, DEFAULT_STEP_S

    sim = sub.add_parser("sim", help="the simulator as a service")
    sim_sub = sim.add_subparsers(dest="sim_command", required=True)
    serve = sim_sub.add_parser(
        "serve", help="serve the simulator over rosbridge, as a robot (roslibpy, roslibjs)"
    )
    serve.add_argument("--robot", default="pico", help="robot profile whose topics to serve")
    serve.add_argument(
        "--map", help="map file, bundled map or mission name (default: the first mission's map)"
    )
    serve.add_argument("--host", default="127.0.0.1", help="address to listen on")
    serve.add_argument("--port", type=int, default=DEFAULT_PORT, help="port (0: any free one)")
    serve.add_argument("--seed", type=int, default=0, help="random seed of the simulation")
    serve.add_argument("--profile", default="realistic", help="simulator profile")
    serve.add_argument(
        "--lockstep",
        action="store_true",
        help="simulated time: advance --step per base reference and publish /clock",
    )
    serve.add_argument(
        "--step", type=float, default=DEFAULT_STEP_S, help="with --lockstep: seconds per step"
    )
    serve.add_argument(
        "--no-truth",
        action="store_true",
        help="do not publish the ground truth (clients see exactly what a robot gives)",
    )
    serve.add_argument("--verbose", action="store_true", help="log connections and errors")
    serve.set_defaults(func=cmd_serve)
