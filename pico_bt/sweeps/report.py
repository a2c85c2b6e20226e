"""``pico-bt sweep report DIR -o FILE.html``: one offline HTML file about a sweep.

What it shows: the success rate with its Wilson 95 % interval per map family, profile and
fault set (``stats.wilson``); the failures grouped by reason (the run's failure reason, or its
end when the tree gave none, or ``error`` for a run that raised), each with its map, the
picture of the run when its folder was kept, the result line and the command that reproduces
it; and the distributions of mission time, time over the lower bound and min clearance as
SVG histograms (``plots``). Pictures are embedded as data URIs (at most ``MAX_PICTURES`` per
reason, so a thousand failures do not make a page of a gigabyte); the page loads nothing
(a Content-Security-Policy of ``default-src 'none'``) and marks ``body[data-ready]`` once its
script has run, for the browser test.
"""

from __future__ import annotations

import base64
import json
from collections import defaultdict
from html import escape
from pathlib import Path
from typing import Any

from pico_bt.core.files import atomic_write_text
from pico_bt.core.problems import InputError, Problem
from pico_bt.sweeps.engine import RUNS, SWEEP_FILE
from pico_bt.sweeps.plots import histogram, interval_bar
from pico_bt.sweeps.stats import wilson
from pico_bt.sweeps.table import read_table

MAX_PICTURES = 12  # pictures embedded per failure reason; the others are linked by folder
PICTURE = "trajectory.png"

CSS = """
body{font:14px/1.4 system-ui,sans-serif;margin:1.5em;color:#222}
h1{font-size:1.4em}h2{font-size:1.15em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;margin:.5em 0}td,th{padding:2px 8px;border-bottom:1px solid #eee;text-align:left}
td.n{text-align:right;font-variant-numeric:tabular-nums}
.plots{display:flex;flex-wrap:wrap;gap:12px}.plot text{font-size:11px}.plot .t{font-weight:600}
details{margin:.4em 0}summary{cursor:pointer;font-weight:600}
.run{border:1px solid #ddd;padding:6px;margin:6px 0}.run img{max-width:420px;max-height:420px;display:block}
code{background:#f4f4f4;padding:1px 4px;word-break:break-all}
.bad{color:#a00}
"""

SCRIPT = """
document.querySelectorAll('button.copy').forEach(b => b.addEventListener('click', () => {
  const c = b.previousElementSibling.textContent;
  if (navigator.clipboard) navigator.clipboard.writeText(c);
}));
document.body.dataset.ready = '1';
"""


def failure_reason(row: dict[str, Any]) -> str:
    if row.get("error"):
        return "error"
    failure = row.get("failure")
    if failure and failure != "none":
        return str(failure)
    if row.get("collisions"):
        return "collision"
    end = row.get("end")
    return str(end) if end and end != "success" else "scored as failed"


def _groups(rows: list[dict[str, Any]]) -> list[tuple[tuple[str, str, str], list[dict[str, Any]]]]:
    groups: dict[tuple[str, str, str], list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        groups[(str(r.get("family")), str(r.get("profile")), str(r.get("faults")))].append(r)
    return sorted(groups.items())


def _num(rows: list[dict[str, Any]], col: str, only_ok: bool = False) -> list[float]:
    out = []
    for r in rows:
        v = r.get(col)
        if v is None or (only_ok and not r.get("success")):
            continue
        try:
            out.append(float(v))
        except (TypeError, ValueError):
            continue
    return out


def _picture(folder: Path, row: dict[str, Any]) -> str:
    path = folder / RUNS / str(row.get("run_id")) / PICTURE
    if not row.get("kept") or not path.is_file():
        return ""
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img alt="trajectory of {escape(str(row.get("run_id")))}" src="data:image/png;base64,{data}">'


def build_report(folder: Path) -> tuple[str, int]:
    """The page's HTML and how many runs it covers."""
    if not folder.is_dir():
        raise InputError([Problem(str(folder), None, "", "not a sweep folder")])
    rows = read_table(folder)
    if not rows:
        raise InputError([Problem(str(folder), None, "", "holds no finished runs")])
    meta: dict[str, Any] = {}
    if (folder / SWEEP_FILE).is_file():
        meta = json.loads((folder / SWEEP_FILE).read_text(encoding="utf-8"))
    n_ok = sum(1 for r in rows if r.get("success"))
    versions = sorted({str(r.get("code_version")) for r in rows})
    lo, hi = wilson(n_ok, len(rows))
    out = [
        "<!DOCTYPE html><html lang=en><head><meta charset=utf-8>",
        '<meta http-equiv="Content-Security-Policy" content="default-src \'none\'; '
        "script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:\">",
        f"<title>sweep {escape(folder.name)}</title><style>{CSS}</style></head><body>",
        f"<h1>Sweep {escape(str(folder))}</h1>",
        f"<p>Tree <code>{escape(str(meta.get('tree', rows[0].get('tree'))))}</code> "
        f"(sha256 {escape(str(meta.get('tree_sha256', rows[0].get('tree_sha256'))))}), "
        f"code {escape(', '.join(versions))}"
        + (f", git {escape(str(meta['git']))}" if meta.get("git") else "")
        + "</p>",
        f'<p id="overall" data-runs="{len(rows)}" data-ok="{n_ok}">{len(rows)} runs, '
        f"{n_ok} succeeded ({n_ok / len(rows):.1%}, 95 % interval {lo:.1%}-{hi:.1%}), "
        f"{sum(int(r.get('collisions') or 0) > 0 for r in rows)} with collisions.</p>",
        "<h2>Success by map family, profile and faults</h2>",
        '<table id="rates"><tr><th>family</th><th>profile</th><th>faults</th><th>runs</th>'
        "<th>succeeded</th><th>rate</th><th>95 % interval (Wilson)</th><th></th>"
        "<th>collisions</th></tr>",
    ]
    for (family, profile, faults), group in _groups(rows):
        k = sum(1 for r in group if r.get("success"))
        a, b = wilson(k, len(group))
        coll = sum(1 for r in group if int(r.get("collisions") or 0) > 0)
        out.append(
            f'<tr class="rate" data-family="{escape(family)}" data-profile="{escape(profile)}" '
            f'data-faults="{escape(faults)}" data-n="{len(group)}" data-ok="{k}">'
            f"<td>{escape(family)}</td><td>{escape(profile)}</td><td>{escape(faults)}</td>"
            f'<td class="n">{len(group)}</td><td class="n">{k}</td>'
            f'<td class="n">{k / len(group):.1%}</td><td class="n">{a:.1%} - {b:.1%}</td>'
            f"<td>{interval_bar(k / len(group), a, b)}</td>"
            f'<td class="n{" bad" if coll else ""}">{coll}</td></tr>'
        )
    out.append("</table>")
    out.append("<h2>Distributions</h2><div class=plots>")
    out.append(
        histogram(
            _num(rows, "sim_time_s", only_ok=True), "mission time, successful runs", "s", cls="time"
        )
    )
    out.append(
        histogram(
            _num(rows, "bound_ratio", only_ok=True),
            "time / lower-bound time, successful runs",
            "x",
            cls="ratio",
        )
    )
    out.append(
        histogram(_num(rows, "min_clearance_m"), "min clearance, all runs", "m", cls="clearance")
    )
    out.append("</div>")
    failed = [r for r in rows if not r.get("success")]
    out.append(f"<h2>Failures ({len(failed)})</h2>")
    by_reason: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in failed:
        by_reason[failure_reason(r)].append(r)
    if not failed:
        out.append("<p>None.</p>")
    for reason, group in sorted(by_reason.items(), key=lambda kv: (-len(kv[1]), kv[0])):
        out.append(
            f'<details class="reason" data-reason="{escape(reason)}" data-n="{len(group)}" open>'
            f"<summary>{escape(reason)}: {len(group)} run{'s' if len(group) != 1 else ''}</summary>"
        )
        for i, r in enumerate(group):
            pic = _picture(folder, r) if i < MAX_PICTURES else ""
            kept = f"{RUNS}/{r.get('run_id')}/" if r.get("kept") else "not kept"
            out.append(
                f'<div class="run" data-run="{escape(str(r.get("run_id")))}">'
                f"<b>{escape(str(r.get('map')))}</b> seed {r.get('seed')}, "
                f"{escape(str(r.get('profile')))}, faults {escape(str(r.get('faults')))}: "
                f"{escape(str(r.get('result')))} (collisions {r.get('collisions')}, "
                f"min clearance {r.get('min_clearance_m')} m, sim {r.get('sim_time_s')} s; "
                f"folder {escape(kept)})<br>"
                f'<code class="cmd">{escape(str(r.get("command")))}</code> '
                f'<button class="copy">copy</button>{pic}</div>'
            )
        out.append("</details>")
    out.append(f"<script>{SCRIPT}</script></body></html>")
    return "\n".join(out), len(rows)


def write_report(folder: Path, html: Path) -> int:
    page, n = build_report(folder)
    atomic_write_text(html, page)
    return n
