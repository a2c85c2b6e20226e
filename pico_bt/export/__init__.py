"""Export: a run log turned into the files ROS and Foxglove tools read.

``pico-bt export RUN_LOG --mcap FILE`` writes an MCAP file with Foxglove's message schemas
(JSON encoding; ``mcap_file``) and ``--rosbag2 DIR`` a rosbag2 recording of ROS 2 messages
(``rosbag2``); both take the run's time series from the run log (``series``).

It sits above ``review`` (it reads the run log, ``pico_bt.review.runlog``): it may import
``pico_bt.core`` and ``pico_bt.review``; only the CLI uses it.
"""

from pico_bt.export.mcap_file import McapStats, write_mcap
from pico_bt.export.rosbag2 import Rosbag2Stats, write_rosbag2
from pico_bt.export.series import RunSeries, run_series

__all__ = ["McapStats", "Rosbag2Stats", "RunSeries", "run_series", "write_mcap", "write_rosbag2"]
