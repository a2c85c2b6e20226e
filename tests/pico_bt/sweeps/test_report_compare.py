"""``pico-bt sweep report`` (the page in headless Chromium, as the run viewer is checked) and
``pico-bt sweep compare`` (paired tests, the flipped runs, the exit code that gates CI)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest

from pico_bt.cli import main
from pico_bt.review.html_viewer import browser_missing, headless_chromium
from pico_bt.sweeps.report import build_report, failure_reason
from pico_bt.sweeps.stats import wilson
from pico_bt.sweeps.table import read_table, write_table

WAIT_S = 10.0  # bound of the browser wait


def test_the_report_is_one_offline_file(swept: Path, tmp_path: Path) -> None:
    html = tmp_path / "report.html"
    assert main(["sweep", "report", str(swept), "-o", str(html)]) == 0
    page = html.read_text()
    assert "default-src 'none'" in page
    assert not re.search(r"<(link|iframe)\b", page) and not re.search(r"<script[^>]*\bsrc=", page)
    assert set(re.findall(r'<img[^>]*src="([a-z]+):', page)) == {"data"}
    urls = set(re.findall(r"https?://[^\s\"'<>)]+", page))
    assert urls <= {"http://www.w3.org/2000/svg"}


def test_report_options_are_checked(
    swept: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["sweep", "report", str(swept), "-o", str(tmp_path / "r.txt")]) == 2
    assert (
        main(["sweep", "report", str(swept), "-o", str(tmp_path / "r.html"), "--seeds", "1"]) == 2
    )
    assert main(["sweep", "report", str(tmp_path / "none"), "-o", str(tmp_path / "r.html")]) == 2
    err = capsys.readouterr().err
    assert (
        "must end in .html" in err
        and "does not take --seeds" in err
        and "not a sweep folder" in err
    )


@pytest.fixture(scope="module")
def page(swept: Path, tmp_path_factory: pytest.TempPathFactory) -> Any:
    missing = browser_missing()
    if missing:
        pytest.skip(f"no headless browser for the report test: {missing} (.ci/run installs it)")
    from selenium.webdriver.support.ui import WebDriverWait

    folder = tmp_path_factory.mktemp("report")
    html = folder / "report.html"
    assert main(["sweep", "report", str(swept), "-o", str(html)]) == 0
    driver = headless_chromium(folder / "profile")
    try:
        driver.get(html.as_uri())
        WebDriverWait(driver, WAIT_S).until(
            lambda d: d.execute_script("return document.body.dataset.ready")
        )
        yield driver
    finally:
        driver.quit()


def test_the_page_opens_without_errors_or_loads(page: Any) -> None:
    assert [e for e in page.get_log("browser") if e["level"] == "SEVERE"] == []
    assert page.execute_script("return performance.getEntriesByType('resource').length") == 0


def test_success_rates_with_wilson_intervals_per_group(page: Any, swept: Path) -> None:
    rows = read_table(swept)
    shown = page.execute_script(
        "return [...document.querySelectorAll('tr.rate')].map(r => [r.dataset.family,"
        " r.dataset.profile, r.dataset.faults, +r.dataset.n, +r.dataset.ok, r.cells[6].textContent]);"
    )
    groups: dict[tuple[str, str, str], list[bool]] = {}
    for r in rows:
        groups.setdefault((r["family"], r["profile"], r["faults"]), []).append(bool(r["success"]))
    assert len(shown) == len(groups) == 4
    for family, profile, faults, n, ok, interval in shown:
        outcomes = groups[(family, profile, faults)]
        assert (n, ok) == (len(outcomes), sum(outcomes))
        lo, hi = wilson(ok, n)
        assert interval == f"{lo:.1%} - {hi:.1%}"


def test_failures_are_grouped_by_reason_with_pictures_and_commands(page: Any, swept: Path) -> None:
    failed = [r for r in read_table(swept) if not r["success"]]
    reasons: dict[str, int] = {}
    for r in failed:
        reasons[failure_reason(r)] = reasons.get(failure_reason(r), 0) + 1
    shown = page.execute_script(
        "return [...document.querySelectorAll('details.reason')].map(d => [d.dataset.reason, +d.dataset.n,"
        " d.querySelectorAll('.run').length, d.querySelectorAll('.run img').length]);"
    )
    assert {reason: n for reason, n, _, _ in shown} == reasons
    assert all(runs == n == pictures for _, n, runs, pictures in shown)  # every kept run pictured
    commands = page.execute_script(
        "return [...document.querySelectorAll('code.cmd')].map(c => c.textContent)"
    )
    assert sorted(commands) == sorted(r["command"] for r in failed)
    widths = page.execute_script(
        "return [...document.querySelectorAll('.run img')].map(i => i.naturalWidth)"
    )
    assert all(w > 100 for w in widths)  # the pictures decode


def test_distributions_are_plotted(page: Any, swept: Path) -> None:
    rows = read_table(swept)
    n = page.execute_script(
        "return Object.fromEntries([...document.querySelectorAll('svg.plot')].map(s =>"
        " [s.classList[1], [+s.dataset.n, s.querySelectorAll('rect.bar').length]]))"
    )
    assert n["time"][0] == sum(1 for r in rows if r["success"]) and n["time"][1] >= 1
    assert n["clearance"][0] == len(rows)
    assert n["ratio"][0] == 0  # the sweep ran with --no-bounds


# --- compare ----------------------------------------------------------------------------------


def _sweep_dir(folder: Path, outcomes: list[bool], time_s: float) -> Path:
    folder.mkdir()
    rows = [
        {"map": "m.yaml", "seed": k, "profile": "realistic", "faults": "none", "success": ok,
         "sim_time_s": time_s + 0.1 * k, "min_clearance_m": 0.2, "distance_m": 8.0,
         "result": "ok" if ok else "failed", "command": f"pico-bt run t.yaml --seed {k}"}
        for k, ok in enumerate(outcomes)
    ]  # fmt: skip
    write_table(folder, rows)
    return folder


def test_compare_exits_1_when_b_is_significantly_worse(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    a = _sweep_dir(tmp_path / "a", [True] * 20, 20.0)
    b = _sweep_dir(tmp_path / "b", [False] * 8 + [True] * 12, 21.0)
    assert main(["sweep", "compare", str(a), str(b)]) == 1
    out = capsys.readouterr().out
    assert "20 paired runs" in out and "McNemar exact (8 lost, 0 won)" in out
    assert "lost in B (A succeeded, B failed): 8" in out and "pico-bt run t.yaml --seed 7" in out
    assert "B is significantly worse in success (p = 0.008 < 0.05)" in out
    # times compared on the 12 pairs where both succeeded: B is 1 s slower on each
    assert re.search(r"mission time \(s\)\s+21\.350\s+22\.350\s+\+1\.000\s+12\s", out)
    assert main(["sweep", "compare", str(b), str(a)]) == 0  # B better: no gate
    assert "not significantly worse" in capsys.readouterr().out


def test_compare_is_not_fooled_by_a_few_flips(tmp_path: Path) -> None:
    a = _sweep_dir(tmp_path / "a", [True] * 20, 20.0)
    b = _sweep_dir(tmp_path / "b", [False] * 2 + [True] * 18, 20.0)
    assert main(["sweep", "compare", str(a), str(b)]) == 0  # p = 0.5: noise


def test_compare_needs_pairs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a = _sweep_dir(tmp_path / "a", [True], 20.0)
    (tmp_path / "b").mkdir()
    write_table(
        tmp_path / "b",
        [
            {
                "map": "other.yaml",
                "seed": 0,
                "profile": "realistic",
                "faults": "none",
                "success": True,
            }
        ],
    )
    assert main(["sweep", "compare", str(a), str(tmp_path / "b")]) == 2
    assert "no run pairs" in capsys.readouterr().err


def test_report_builds_without_a_browser(swept: Path) -> None:
    page, n = build_report(swept)
    assert n == 8 and page.count('class="run"') == 4
