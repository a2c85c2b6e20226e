"""What the tree's compute costs in sim time: the ``tick_overrun`` fault's model.

A simulated run is free of compute time (sim time moves only in ``RobotIO.sleep``), so a slow
tick could never make a stale command. With ``tick_overrun:cpu=F`` the runner charges each tick

    cost = (NODE_COST_S * nodes ticked + SCAN_COST_S * new scans processed) / F

of sim time between reading the sensors and sending the command (the command is computed on
a snapshot that old), and sleeps only what is left of the period (none when the tick overran,
as ``emc::Rate`` does). The model is deterministic on purpose: a cost measured on the wall
clock would make a seed no longer repeat a run (``conventions.md``: no wall clock in logic).

The two costs are this project's reference machine (the 2-core development machine, measured
with ``time.perf_counter`` around ``tick_tree`` over the two bundled missions' default runs,
seed 0: 3.1 ms and 1.6 ms mean per tick with 16.5 and 6.6 nodes ticked and a new scan every
tick), rounded to a line through both; ``F = 1`` is that machine, ``F = 0.02`` a CPU fifty
times slower (a tick of the larger mission then overruns a 10 Hz period).
"""

from __future__ import annotations

from dataclasses import dataclass

NODE_COST_S = 1e-4  # s per node ticked on the reference machine
SCAN_COST_S = 1.5e-3  # s per new scan (conversion, line fitting, detection) on it


@dataclass(frozen=True)
class ComputeModel:
    """Sim time charged per tick for a CPU ``cpu`` times as fast as the reference."""

    cpu: float

    def __post_init__(self) -> None:
        if not self.cpu > 0.0:
            raise ValueError(f"cpu speed factor must be positive, got {self.cpu}")

    def cost_s(self, nodes_ticked: int, new_scans: int) -> float:
        """Seconds of sim time one tick takes."""
        return (NODE_COST_S * nodes_ticked + SCAN_COST_S * new_scans) / self.cpu
