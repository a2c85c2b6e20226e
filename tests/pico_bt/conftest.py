"""Fixtures shared by the run-log, replay and viewer tests: one recorded escape run per module."""

from __future__ import annotations

from pathlib import Path

import pytest

from pico_bt.review.runlog import RunLog, read_run_log
from tests.pico_bt.review.test_runlog import record_escape_run


@pytest.fixture(scope="module")
def escape_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return record_escape_run(tmp_path_factory.mktemp("escape"))


@pytest.fixture(scope="module")
def log(escape_log: Path) -> RunLog:
    return read_run_log(escape_log)


def node_index(log: RunLog, name: str) -> int:
    """The log's index of the one node called ``name``."""
    (hit,) = [n.index for n in log.nodes if n.name == name]
    return hit
