"""The simulator served over rosbridge on loopback, for tests (``pico_bt.sim.server``).

``served`` starts a ``SimServer`` on a free port on a thread of the test's process and
stops it (closing its port and connections) when the block ends, even on failure.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from pico_bt.cli.sim import served_topics
from pico_bt.robots.profiles import load_profile
from pico_bt.sim.server import SimServer
from pico_bt.sim.simio import SimIO
from pico_bt.worlds.maps import load_map
from tests.paths import PROJECT

ESCAPE_MAP = PROJECT / "maps" / "escape_room.yaml"


@contextmanager
def served(
    map_path: Path = ESCAPE_MAP,
    *,
    robot: str = "pico",
    lockstep: bool = True,
    profile: str = "realistic",
    seed: int = 0,
    **options: Any,
) -> Iterator[SimServer]:
    sim = SimIO(load_map(map_path), profile=profile, seed=seed)
    server = SimServer(
        sim, served_topics(load_profile(robot)), port=0, lockstep=lockstep, **options
    )
    server.start()
    try:
        yield server
    finally:
        server.stop()
