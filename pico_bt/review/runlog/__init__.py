"""The run log: one file per run, streamed tick by tick, read back whole.

``format`` describes the file and holds what writer and reader share (constants, the scan
encoding, the records); ``values`` makes the JSON copies of blackboard values; ``header``
the header's node table and run fields; ``recorder`` reads each tick from a py_trees
visitor and the tree, blackboard and IO after it; ``writer`` streams the ticks from a runner
observer; ``reader`` reads a log back up to its last whole tick. This package's names below are its public API.
"""

from pico_bt.review.runlog.format import (
    LOG_NAME,
    MAGIC,
    SCAN_F32,
    SCAN_F64,
    SCAN_MM,
    STATUS_CODE,
    LogHeader,
    NodeInfo,
    RunLog,
    TickRecord,
    decode_ranges,
    encode_ranges,
)
from pico_bt.review.runlog.header import node_table, run_header
from pico_bt.review.runlog.reader import iter_status_changes, read_run_log
from pico_bt.review.runlog.values import to_jsonable
from pico_bt.review.runlog.writer import RunLogWriter, TickRecorder

__all__ = [
    "LOG_NAME",
    "MAGIC",
    "SCAN_F32",
    "SCAN_F64",
    "SCAN_MM",
    "STATUS_CODE",
    "LogHeader",
    "NodeInfo",
    "RunLog",
    "RunLogWriter",
    "TickRecord",
    "TickRecorder",
    "decode_ranges",
    "encode_ranges",
    "iter_status_changes",
    "node_table",
    "read_run_log",
    "run_header",
    "to_jsonable",
]
