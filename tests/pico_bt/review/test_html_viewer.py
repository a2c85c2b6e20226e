"""The single-file HTML viewer: its data, and the page itself in a real headless Chromium."""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import py_trees
import pytest
from py_trees.common import Status

from pico_bt.cli import main
from pico_bt.review.html_viewer import (
    BLACKBOARD_WIDTH,
    browser_missing,
    build_html,
    headless_chromium,
    viewer_data,
)
from pico_bt.review.runlog import STATUS_CODE, RunLog, iter_status_changes
from pico_bt.review.stepper import format_value, odometry_in_world
from tests.pico_bt.conftest import node_index

STOP = "Stop outside"
DRIVE = "Drive to the exit mouth"
WAIT_S = 10.0  # bound of every browser wait (they return as soon as the page is there)


# --- the data, without a browser -------------------------------------------------------------


def test_per_tick_statuses_are_the_logged_ones(log: RunLog) -> None:
    doc, blob = viewer_data(log)
    assert len(doc["status"]) == len(log.ticks)
    for row, rec in zip(doc["status"], log.ticks, strict=True):
        assert row.upper() == "".join(STATUS_CODE[s] for s in rec.statuses)
        assert [i for i, c in enumerate(row) if c.isupper()] == sorted(rec.ticked)
    assert doc["transitions"] == [
        [p, i, STATUS_CODE[a], STATUS_CODE[b]] for p, i, a, b in iter_status_changes(log)
    ]
    assert doc["nScans"] == len(log.ticks) and doc["beams"] == 1000
    kind, offset, length = doc["bin"]["scanLo"]
    assert kind == "u8" and length == 1000 * len(log.ticks) and offset % 8 == 0
    assert len(blob) >= offset + length


def test_the_page_is_one_file_with_no_network(log: RunLog) -> None:
    page = build_html(log)
    assert "default-src 'none'" in page  # the page may not load anything
    assert not re.search(r"<(link|img|iframe)\b", page)
    assert not re.search(r"<script[^>]*\bsrc=", page)
    urls = set(re.findall(r"https?://[^\s\"'<>)]+", page))
    assert urls <= {"http://www.w3.org/2000/svg"}  # the SVG namespace name, never fetched
    assert "__DATA__" not in page and "/*__JS__*/" not in page


def test_replay_html_writes_the_viewer(
    escape_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "view.html"
    assert main(["replay", str(escape_log), "--html", str(out)]) == 0
    assert out.stat().st_size < 2_000_000
    assert f"wrote {out}" in capsys.readouterr().out


# --- in a real browser ----------------------------------------------------------------------


def open_page(driver: Any, html: Path) -> None:
    from selenium.webdriver.support.ui import WebDriverWait

    driver.get(html.as_uri())
    WebDriverWait(driver, WAIT_S).until(
        lambda d: d.execute_script(
            "return document.body.dataset.ready || document.body.dataset.error"
        )
    )


@pytest.fixture(scope="module")
def viewer_html(escape_log: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    html = tmp_path_factory.mktemp("viewer") / "view.html"
    assert main(["replay", str(escape_log), "--html", str(html)]) == 0
    return html


@pytest.fixture(scope="module")
def page(viewer_html: Path, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    """The escape run's viewer, open in headless Chromium (fresh profile)."""
    missing = browser_missing()
    if missing:
        pytest.skip(f"no headless browser for the viewer test: {missing} (.ci/run installs it)")
    driver = headless_chromium(tmp_path_factory.mktemp("profile"))
    try:
        open_page(driver, viewer_html)
        yield driver
    finally:
        driver.quit()


def go_to(driver: Any, pos: int) -> None:
    """Move the slider as a user does (its value, then its input event) and wait for the page."""
    from selenium.webdriver.support.ui import WebDriverWait

    driver.execute_script(
        "const s = document.getElementById('slider'); s.value = arguments[0];"
        "s.dispatchEvent(new Event('input', {bubbles: true}));",
        pos,
    )
    WebDriverWait(driver, WAIT_S).until(
        lambda d: d.execute_script("return document.body.dataset.tick") == str(pos)
    )


def tree_state(driver: Any) -> list[list[str]]:
    return driver.execute_script(
        "return [...document.querySelectorAll('#tree .node')]"
        ".map(e => [e.dataset.status, e.dataset.ticked]);"
    )


def assert_tree_is(driver: Any, log: RunLog, pos: int) -> None:
    rec = log.ticks[pos]
    expected = [[s.name, "1" if i in rec.ticked else "0"] for i, s in enumerate(rec.statuses)]
    assert tree_state(driver) == expected


def test_the_page_opens_without_errors(page: Any, log: RunLog) -> None:
    assert page.execute_script("return document.body.dataset.error || ''") == ""
    severe = [e for e in page.get_log("browser") if e["level"] == "SEVERE"]
    assert severe == []
    assert page.execute_script("return performance.getEntriesByType('resource').length") == 0
    assert page.execute_script("return document.getElementById('slider').max") == str(
        len(log.ticks) - 1
    )
    assert_tree_is(page, log, 0)


def test_the_slider_moves_tree_robot_and_blackboard_as_logged(page: Any, log: RunLog) -> None:
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import WebDriverWait

    go_to(page, 0)
    slider = page.find_element("id", "slider")
    slider.send_keys(Keys.ARROW_RIGHT)  # the keyboard moves a range input by one step
    WebDriverWait(page, WAIT_S).until(
        lambda d: d.execute_script("return document.body.dataset.tick") == "1"
    )
    assert_tree_is(page, log, 1)

    drive, stop = node_index(log, DRIVE), node_index(log, STOP)
    pos = next(p for p, r in enumerate(log.ticks) if r.statuses[drive] == Status.RUNNING) + 5
    later = next(p for p, r in enumerate(log.ticks) if r.statuses[stop] == Status.RUNNING)
    for p in (pos, later):
        go_to(page, p)
        rec = log.ticks[p]
        assert_tree_is(page, log, p)
        # the robots where the log says (float32 in the page)
        x, y, _ = rec.pose  # type: ignore[misc]
        cx, cy = page.execute_script(
            "const c = document.querySelector('#robot-true circle');"
            "return [Number(c.getAttribute('cx')), Number(c.getAttribute('cy'))];"
        )
        assert (cx, cy) == pytest.approx((x, y), abs=1e-5)
        odom = log.last_odometry(p)
        assert odom is not None
        ex, ey, _ = odometry_in_world(log.header.start, odom.x, odom.y, odom.a)
        got = page.execute_script(
            "const c = document.querySelector('#robot-est circle');"
            "return [Number(c.getAttribute('cx')), Number(c.getAttribute('cy'))];"
        )
        assert got == pytest.approx((ex, ey), abs=1e-5)
        # the blackboard: every value as logged, this tick's changes highlighted
        board = log.blackboard_at(p)
        rows = page.execute_script(
            "return [...document.querySelectorAll('#bb tr')]"
            ".map(r => [r.dataset.key, r.querySelector('.val').textContent, r.className]);"
        )
        assert set(board) <= {k for k, _, _ in rows}
        for key, text, cls in rows:
            shown = format_value(board[key], BLACKBOARD_WIDTH) if key in board else "(not set)"
            assert text == shown, key
            assert ("changed" in cls.split()) == (key in rec.blackboard), key
    # the colours change with the statuses: Stop went from INVALID (grey) to RUNNING (amber)
    colour = page.execute_script(
        f"return getComputedStyle(document.querySelector('#node-{stop} .st')).backgroundColor"
    )
    assert colour == "rgb(255, 204, 92)"  # --run: #ffcc5c
    go_to(page, pos)
    colour = page.execute_script(
        f"return getComputedStyle(document.querySelector('#node-{stop} .st')).backgroundColor"
    )
    assert colour == "rgb(208, 208, 208)"  # --inv: #d0d0d0


def test_transitions_filter_by_node_and_status(page: Any, log: RunLog) -> None:
    from selenium.webdriver.support.ui import Select, WebDriverWait

    go_to(page, 0)
    drive = node_index(log, DRIVE)
    changes = [c for c in iter_status_changes(log) if c[1] == drive]
    Select(page.find_element("id", "tr-node")).select_by_value(str(drive))
    rows = page.execute_script(
        "return [...document.querySelectorAll('#tr tbody tr')].map(r => [Number(r.dataset.pos), r.dataset.node]);"
    )
    assert rows == [[p, str(drive)] for p, _, _, _ in changes]
    Select(page.find_element("id", "tr-status")).select_by_value("S")
    rows = page.execute_script(
        "return [...document.querySelectorAll('#tr tbody tr')].map(r => Number(r.dataset.pos));"
    )
    assert rows == [p for p, _, _, b in changes if b == Status.SUCCESS]
    # a click on a row goes to its tick
    page.find_element("css selector", "#tr tbody tr").click()
    WebDriverWait(page, WAIT_S).until(
        lambda d: d.execute_script("return document.body.dataset.tick") == str(rows[0])
    )
    Select(page.find_element("id", "tr-node")).select_by_value("")
    Select(page.find_element("id", "tr-status")).select_by_value("")


def test_timeline_marks_phases_and_speech(page: Any, log: RunLog) -> None:
    phases = [e for r in log.ticks for e in r.events if e["kind"] == "phase"]
    shown = page.execute_script(
        "return [...document.querySelectorAll('.tl-phase')].map(e => e.textContent);"
    )
    assert shown == [e["phase"] for e in phases]
    assert page.execute_script("return document.querySelectorAll('.tl-speech').length") == 1
    safety_on = sum(1 for r in log.ticks for e in r.events if e["kind"] == "safety" and e["active"])
    assert page.execute_script("return document.querySelectorAll('.tl-safety').length") == safety_on


def test_play_and_pause(page: Any) -> None:
    from selenium.webdriver.support.ui import WebDriverWait

    go_to(page, 0)
    page.execute_script("document.getElementById('speed').value = '2';")  # 20 ticks/s
    page.find_element("id", "btn-play").click()
    WebDriverWait(page, WAIT_S).until(
        lambda d: int(d.execute_script("return document.body.dataset.tick")) >= 3
    )
    page.find_element("id", "btn-play").click()
    assert page.execute_script("return document.body.dataset.playing") == "0"


def test_a_log_without_ticks_opens_and_says_so(
    page: Any, viewer_html: Path, tmp_path: Path
) -> None:
    from pico_bt.review.runlog import RunLogWriter

    root = py_trees.behaviours.Running(name="Only")
    RunLogWriter(tmp_path / "empty.pblog", root, header={"tree": "x.yaml"}).close()
    html = tmp_path / "empty.html"
    assert main(["replay", str(tmp_path / "empty.pblog"), "--html", str(html)]) == 0
    try:
        open_page(page, html)
        assert page.execute_script("return document.body.dataset.error || ''") == ""
        assert "no tick" in page.find_element("id", "status-line").text
        assert "did not close its log" in page.find_element("id", "meta").text
    finally:
        open_page(page, viewer_html)
