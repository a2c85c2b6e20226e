// pico-bt run-log viewer: everything is in this file; no network.
// Data: the JSON document (#pblog-data) and a base64 zlib blob of typed arrays (#pblog-bin),
// both made by pico_bt/html_viewer.py. Rendering is lazy: moving the slider only schedules
// one redraw per animation frame, and each panel updates only what changed.
"use strict";

(async function main() {
  const D = JSON.parse(document.getElementById("pblog-data").textContent);
  const A = await loadArrays(D);
  const N = D.status.length;
  const nodes = D.nodes;
  const STATUS = { S: "SUCCESS", F: "FAILURE", R: "RUNNING", I: "INVALID" };
  const $ = (id) => document.getElementById(id);
  const SVGNS = "http://www.w3.org/2000/svg";
  const state = { pos: -1, want: 0, playing: false, frame: 0, acc: 0, last: 0 };
  const timings = {};  // ms spent per panel over all frames drawn (pbViewer.timings)

  // --- helpers ---------------------------------------------------------------------------
  function esc(s) {
    return String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c]);
  }
  function fmt(x, d) { return Number.isFinite(x) ? x.toFixed(d) : "–"; }
  function deg(a) { let d = (a * 180) / Math.PI; d = ((d + 180) % 360 + 360) % 360 - 180; return d.toFixed(1) + "°"; }
  // Last index i (step 'stride', key at i) with arr[i] <= pos, or -1.
  function lastAtOrBefore(arr, pos, stride) {
    let lo = 0, hi = arr.length / stride - 1, best = -1;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      if (arr[mid * stride] <= pos) { best = mid; lo = mid + 1; } else { hi = mid - 1; }
    }
    return best;
  }
  function firstAtOrAfter(list, pos, key) {
    let lo = 0, hi = list.length;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (key(list[mid]) < pos) lo = mid + 1; else hi = mid; }
    return lo;
  }
  function time(p) { return A.time[p]; }
  function tickNo(p) { return D.ticks[p]; }
  function feedbackAt(i, p) {
    const ch = D.feedback[i];
    const k = lastAtOrBefore(ch, p, 2);
    return k < 0 ? "" : D.texts[ch[2 * k + 1]];
  }
  function boardAt(key, p) {
    const ch = D.board[key];
    if (!ch) return null;
    let lo = 0, hi = ch.length - 1, best = -1;
    while (lo <= hi) { const mid = (lo + hi) >> 1; if (ch[mid][0] <= p) { best = mid; lo = mid + 1; } else hi = mid - 1; }
    return best < 0 ? null : ch[best];
  }

  // --- header ------------------------------------------------------------------------------
  const m = D.meta;
  const endText = m.end ? [m.end.end, m.end.result].filter(Boolean).join(": ") : "the run did not close its log";
  $("meta").innerHTML =
    `tree <b>${esc(m.tree)}</b> · map ${esc(m.mapName || m.map || "?")} · mission ${esc(m.mission || "?")}` +
    ` · seed ${esc(m.seed)} · profile ${esc(m.profile || "?")} · ${N} ticks at ${esc(m.tickHz || "?")} Hz · ` +
    esc(endText) + (m.truncated ? ' · <span class="warn">log cut short: shown up to its last whole tick</span>' : "");
  $("est-kind").textContent = m.estimate;

  // --- tree ------------------------------------------------------------------------------------
  const depth = nodes.map(() => 0);
  const kids = nodes.map(() => []);
  nodes.forEach((nd, i) => { if (nd.p !== null) { depth[i] = depth[nd.p] + 1; kids[nd.p].push(i); } });
  function markOf(nd) {
    if (nd.k === "composite") {
      if (nd.t === "Sequence") return nd.m ? "{-}" : "[-]";
      if (nd.t === "Selector") return nd.m ? "{o}" : "[o]";
      if (nd.t === "Parallel") return "/_/";
      return "[?]";
    }
    return nd.k === "decorator" ? "-^-" : "-->";
  }
  const treeEl = $("tree");
  const rows = [];
  const frag = document.createDocumentFragment();
  nodes.forEach((nd, i) => {
    const row = document.createElement("div");
    row.className = "node";
    row.id = "node-" + i;
    row.dataset.i = i;
    row.style.paddingLeft = depth[i] * 16 + "px";
    row.title = `${nd.path}\n${nd.k} ${nd.t}`;
    row.innerHTML =
      `<span class="fold">${kids[i].length ? "▾" : ""}</span><span class="st"></span>` +
      `<span class="mark">${esc(markOf(nd))}</span> <span class="name">${esc(nd.n)}</span> ` +
      `<span class="type">${esc(nd.t)}</span><span class="ended"></span><span class="fb"></span>`;
    if (nd.s) row.classList.add("safety");
    frag.appendChild(row);
    rows.push({ el: row, st: row.querySelector(".st"), fb: row.querySelector(".fb"), ended: row.querySelector(".ended"), code: "", text: null, end: "" });
  });
  treeEl.appendChild(frag);
  const folded = new Set();
  function applyFolds() {
    const hidden = nodes.map(() => false);
    nodes.forEach((nd, i) => { if (nd.p !== null && (hidden[nd.p] || folded.has(nd.p))) hidden[i] = true; });
    rows.forEach((r, i) => { r.el.classList.toggle("hidden", hidden[i]); r.el.querySelector(".fold").textContent = kids[i].length ? (folded.has(i) ? "▸" : "▾") : ""; });
  }
  treeEl.addEventListener("click", (e) => {
    const row = e.target.closest(".node");
    if (!row) return;
    const i = Number(row.dataset.i);
    if (e.target.classList.contains("fold") && kids[i].length) {
      if (folded.has(i)) folded.delete(i); else folded.add(i);
      applyFolds();
      return;
    }
    $("tr-node").value = String(i);
    filterTransitions();
  });
  const endedAt = new Map();
  for (const [p, i, s] of D.ended) { if (!endedAt.has(p)) endedAt.set(p, []); endedAt.get(p).push([i, s]); }

  function renderTree(p) {
    const codes = D.status[p];
    const ends = new Map(endedAt.get(p) || []);
    for (let i = 0; i < rows.length; i++) {
      const r = rows[i];
      const c = codes[i];
      if (c !== r.code) {
        const up = c.toUpperCase();
        r.el.className = "node st-" + up + (c === up ? " ticked" : "") + (nodes[i].s ? " safety" : "") +
          (folded.size && r.el.classList.contains("hidden") ? " hidden" : "") + (selectedNode === i ? " selected" : "");
        r.el.dataset.status = STATUS[up];
        r.el.dataset.ticked = c === up ? "1" : "0";
        r.st.textContent = STATUS[up];
        r.code = c;
      }
      const t = feedbackAt(i, p);
      if (t !== r.text) { r.fb.textContent = t ? "— " + t : ""; r.text = t; }
      const e = ends.has(i) ? "→" + STATUS[ends.get(i)] : "";
      if (e !== r.end) { r.ended.textContent = e; r.end = e; }
    }
  }

  // --- map ---------------------------------------------------------------------------------------
  const svg = $("map");
  const [bx0, by0, bx1, by1] = D.bounds;
  const margin = 0.5;
  const home = { x: bx0 - margin, y: -(by1 + margin), w: bx1 - bx0 + 2 * margin, h: by1 - by0 + 2 * margin };
  let view = { ...home };
  function setView() { svg.setAttribute("viewBox", `${view.x} ${view.y} ${view.w} ${view.h}`); }
  setView();
  svg.setAttribute("preserveAspectRatio", "xMidYMid meet");
  function el(tag, attrs, parent) {
    const e = document.createElementNS(SVGNS, tag);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  const world = el("g", { transform: "scale(1,-1)", id: "world" }, svg);
  function segPath(flat) {
    let d = "";
    for (let k = 0; k + 3 < flat.length; k += 4) d += `M${flat[k]} ${flat[k + 1]}L${flat[k + 2]} ${flat[k + 3]}`;
    return d;
  }
  for (const room of D.rooms || []) {  // the map's annotated rooms, with their names
    const pts = room.polygon;
    let d = "";
    for (let k = 0; k + 1 < pts.length; k += 2) d += `${k ? "L" : "M"}${pts[k]} ${pts[k + 1]}`;
    el("path", { d: d + "Z", fill: "#eef0fa", stroke: "#c5c9e0", "vector-effect": "non-scaling-stroke", class: "room" }, world);
    let cx = 0, cy = 0;
    for (let k = 0; k + 1 < pts.length; k += 2) { cx += pts[k]; cy += pts[k + 1]; }
    cx /= pts.length / 2; cy /= pts.length / 2;
    const label = el("text", { x: cx, y: -cy, transform: "scale(1,-1)", "font-size": 0.4, "text-anchor": "middle", fill: "#5a5f8c", class: "room-name" }, world);
    label.textContent = room.name;
  }
  el("path", { d: segPath(D.walls), stroke: "#222", "stroke-width": 2, fill: "none", "vector-effect": "non-scaling-stroke", id: "walls" }, world);
  el("path", { d: segPath(D.objSegs), stroke: "#7a4", "stroke-width": 2, fill: "none", "vector-effect": "non-scaling-stroke" }, world);
  for (let k = 0; k + 2 < D.objCircles.length; k += 3) {
    el("circle", { cx: D.objCircles[k], cy: D.objCircles[k + 1], r: D.objCircles[k + 2], fill: "#cde8b5", stroke: "#7a4", "vector-effect": "non-scaling-stroke" }, world);
  }
  const trueAll = el("path", { stroke: "var(--true)", "stroke-opacity": 0.2, "stroke-width": 1.5, fill: "none", "vector-effect": "non-scaling-stroke" }, world);
  const trueDone = el("path", { stroke: "var(--true)", "stroke-width": 2, fill: "none", "vector-effect": "non-scaling-stroke", id: "traj-true" }, world);
  const estDone = el("path", { stroke: "var(--est)", "stroke-width": 1.5, "stroke-dasharray": "4 3", fill: "none", "vector-effect": "non-scaling-stroke", id: "traj-est" }, world);
  const scanPath = el("path", { stroke: "var(--scan)", "stroke-width": 3, "stroke-linecap": "round", fill: "none", "vector-effect": "non-scaling-stroke", id: "scan" }, world);
  const R = m.robotRadius || 0.2;
  function robot(id, colour, dash) {
    const g = el("g", { id }, world);
    const c = el("circle", { r: R, fill: colour, "fill-opacity": 0.25, stroke: colour, "stroke-width": 2, "vector-effect": "non-scaling-stroke", "stroke-dasharray": dash }, g);
    const l = el("line", { stroke: colour, "stroke-width": 2, "vector-effect": "non-scaling-stroke" }, g);
    return { g, c, l };
  }
  const estBot = robot("robot-est", "var(--est)", "4 3");
  const trueBot = robot("robot-true", "var(--true)", "");
  function pose(arr, p) { return [arr[3 * p], arr[3 * p + 1], arr[3 * p + 2]]; }
  function ptsString(arr, upto) {
    let d = "", pen = "M";
    for (let p = 0; p <= upto; p++) {
      const x = arr[3 * p], y = arr[3 * p + 1];
      if (!Number.isFinite(x)) { pen = "M"; continue; }
      d += pen + x.toFixed(3) + " " + y.toFixed(3);
      pen = "L";
    }
    return d;
  }
  trueAll.setAttribute("d", ptsString(A.pose, N - 1));
  function placeRobot(bot, pz) {
    const ok = Number.isFinite(pz[0]);
    bot.g.style.display = ok ? "" : "none";
    if (!ok) return;
    bot.c.setAttribute("cx", pz[0]);
    bot.c.setAttribute("cy", pz[1]);
    bot.l.setAttribute("x1", pz[0]);
    bot.l.setAttribute("y1", pz[1]);
    bot.l.setAttribute("x2", pz[0] + R * 1.6 * Math.cos(pz[2]));
    bot.l.setAttribute("y2", pz[1] + R * 1.6 * Math.sin(pz[2]));
  }
  const scanCache = new Map();
  function scanRanges(k) {
    if (scanCache.has(k)) return scanCache.get(k);
    const B = D.beams, lo = A.scanLo, hi = A.scanHi, out = new Uint16Array(B);
    let acc = 0;
    for (let j = 0; j < B; j++) {
      const z = lo[k * B + j] | (hi[k * B + j] << 8);
      acc = (acc + ((z >>> 1) ^ -(z & 1))) & 0xffff;
      out[j] = acc;
    }
    if (scanCache.size > 64) scanCache.clear();
    scanCache.set(k, out);
    return out;
  }
  function renderScan(p) {
    const k = A.scanOf[p];
    if (!$("show-scan").checked || k < 0) { scanPath.setAttribute("d", ""); return; }
    const at = $("scan-at-est").checked ? pose(A.est, p) : pose(A.pose, p);
    if (!Number.isFinite(at[0])) { scanPath.setAttribute("d", ""); return; }
    const r = scanRanges(k), a0 = A.scanMeta[4 * k], inc = A.scanMeta[4 * k + 1];
    const rmin = A.scanMeta[4 * k + 2] * 1000, rmax = A.scanMeta[4 * k + 3] * 1000;
    const parts = [];
    for (let j = 0; j < r.length; j++) {
      const mm = r[j];
      if (mm === 0 || mm < rmin || mm > rmax) continue;
      const a = at[2] + a0 + inc * j, d = mm / 1000;
      parts.push("M" + (at[0] + d * Math.cos(a)).toFixed(3) + " " + (at[1] + d * Math.sin(a)).toFixed(3) + "h0");
    }
    scanPath.setAttribute("d", parts.join(""));
  }
  function renderMap(p) {
    const t = pose(A.pose, p), e = pose(A.est, p);
    placeRobot(trueBot, t);
    placeRobot(estBot, e);
    trueDone.setAttribute("d", ptsString(A.pose, p));
    estDone.setAttribute("d", ptsString(A.est, p));
    renderScan(p);
    svg.dataset.x = fmt(t[0], 4);
    svg.dataset.y = fmt(t[1], 4);
    if ($("follow").checked && Number.isFinite(t[0])) {
      view.x = t[0] - view.w / 2; view.y = -t[1] - view.h / 2; setView();
    }
  }
  // zoom (wheel) and pan (drag)
  svg.addEventListener("wheel", (ev) => {
    ev.preventDefault();
    const rect = svg.getBoundingClientRect();
    const f = ev.deltaY > 0 ? 1.15 : 1 / 1.15;
    const fx = (ev.clientX - rect.left) / rect.width, fy = (ev.clientY - rect.top) / rect.height;
    const nw = view.w * f, nh = view.h * f;
    view = { x: view.x + (view.w - nw) * fx, y: view.y + (view.h - nh) * fy, w: nw, h: nh };
    setView();
  }, { passive: false });
  let drag = null;
  svg.addEventListener("mousedown", (ev) => { drag = { x: ev.clientX, y: ev.clientY, v: { ...view } }; });
  window.addEventListener("mouseup", () => { drag = null; });
  window.addEventListener("mousemove", (ev) => {
    if (!drag) return;
    const rect = svg.getBoundingClientRect();
    const s = Math.max(view.w / rect.width, view.h / rect.height);
    view.x = drag.v.x - (ev.clientX - drag.x) * s; view.y = drag.v.y - (ev.clientY - drag.y) * s; setView();
  });
  $("map-reset").addEventListener("click", () => { view = { ...home }; setView(); });
  for (const id of ["show-scan", "scan-at-est"]) $(id).addEventListener("change", () => renderScan(state.pos));

  // --- blackboard ----------------------------------------------------------------------------
  const bbBody = document.querySelector("#bb tbody");
  const bbKeys = Object.keys(D.board).sort();
  const bbRows = bbKeys.map((key) => {
    const tr = document.createElement("tr");
    tr.dataset.key = key;
    tr.innerHTML = `<td class="key">${esc(key)}</td><td class="val"></td>`;
    bbBody.appendChild(tr);
    return { key, tr, val: tr.querySelector(".val"), text: null, cls: "" };
  });
  function renderBoard(p) {
    for (const r of bbRows) {
      const e = boardAt(r.key, p);
      const absent = !e || e[1] === null;
      const text = absent ? "(not set)" : e[1];
      const cls = (e && e[0] === p ? "changed" : "") + (absent ? " absent" : "");
      if (text !== r.text) { r.val.textContent = text; r.text = text; }
      if (cls !== r.cls) { r.tr.className = cls; r.cls = cls; }
    }
  }

  // --- windowed tables (transitions, events) -------------------------------------------------
  const WINDOW_BEFORE = 40, WINDOW_ROWS = 160;
  function windowedTable(tbody, countEl, noun, rowHtml, posOf) {
    const t = { items: [], start: -1, cur: -1 };
    t.set = (items) => { t.items = items; t.start = -1; t.cur = -1; countEl.textContent = `${items.length} ${noun}`; };
    t.render = (p) => {
      const at = firstAtOrAfter(t.items, p, posOf);
      // keep the rows drawn while this tick stays well inside them (cheap playback)
      const inside = t.start >= 0 && at >= t.start + (t.start ? 10 : 0) && at <= t.start + WINDOW_ROWS - 60;
      const start = inside ? t.start : Math.max(0, at - WINDOW_BEFORE);
      if (start !== t.start) {
        const end = Math.min(t.items.length, start + WINDOW_ROWS);
        let h = "";
        for (let k = start; k < end; k++) h += rowHtml(t.items[k], k);
        tbody.innerHTML = h;
        t.start = start; t.cur = -1;
        countEl.textContent = `${t.items.length} ${noun}` + (t.items.length > WINDOW_ROWS ? ` (rows ${start + 1}–${end} around this tick)` : "");
      }
      if (t.cur !== p) {
        for (const tr of tbody.children) tr.classList.toggle("current", Number(tr.dataset.pos) === p);
        t.cur = p;
        const first = tbody.querySelector("tr.current") || tbody.children[Math.min(at - start, tbody.children.length - 1)];
        if (first && first.parentElement) {
          const box = tbody.closest(".scroll");
          const top = first.offsetTop - box.clientHeight / 3;
          if (Math.abs(box.scrollTop - top) > box.clientHeight / 3) box.scrollTop = Math.max(0, top);
        }
      }
    };
    tbody.addEventListener("click", (e) => { const tr = e.target.closest("tr"); if (tr) setTick(Number(tr.dataset.pos)); });
    return t;
  }
  const trTable = windowedTable(
    document.querySelector("#tr tbody"), $("tr-count"), "transitions",
    (x) => {
      const [p, i, a, b] = x;
      return `<tr data-pos="${p}" data-node="${i}" data-to="${b}"><td>${tickNo(p)}</td><td>${fmt(time(p), 2)}</td>` +
        `<td title="${esc(nodes[i].path)}">${esc(nodes[i].n)}</td><td class="s-${a}">${STATUS[a]}</td>` +
        `<td class="s-${b}">${STATUS[b]}</td><td>${esc(feedbackAt(i, p))}</td></tr>`;
    },
    (x) => x[0]);
  const nodeSel = $("tr-node");
  nodes.forEach((nd, i) => { const o = document.createElement("option"); o.value = String(i); o.textContent = `#${i} ${nd.n}`; nodeSel.appendChild(o); });
  let selectedNode = null;
  function filterTransitions() {
    const ni = nodeSel.value === "" ? null : Number(nodeSel.value);
    const st = $("tr-status").value;
    if (selectedNode !== null) rows[selectedNode].el.classList.remove("selected");
    selectedNode = ni;
    if (ni !== null) rows[ni].el.classList.add("selected");
    trTable.set(D.transitions.filter((x) => (ni === null || x[1] === ni) && (!st || x[3] === st)));
    trTable.render(state.pos < 0 ? 0 : state.pos);
  }
  nodeSel.addEventListener("change", filterTransitions);
  $("tr-status").addEventListener("change", filterTransitions);
  function eventText(ev) {
    if (ev.kind === "safety") return `${ev.active ? "safety took over" : "safety released"}: ${esc(nodes[ev.node].n)}${ev.message ? " — " + esc(ev.message) : ""}`;
    if (ev.kind === "phase") return `phase → <b>${esc(ev.phase)}</b>`;
    if (ev.kind === "speech") return `said “${esc(ev.text)}”`;
    if (ev.kind === "contact") return `contact with ${esc(ev.parking ? "the parking wall" : ev.label)} at (${fmt(ev.x, 2)}, ${fmt(ev.y, 2)})`;
    return esc(JSON.stringify(ev));
  }
  const evTable = windowedTable(
    document.querySelector("#ev tbody"), $("ev-count"), "events",
    (ev) => `<tr data-pos="${ev.pos}" data-kind="${esc(ev.kind)}"><td>${tickNo(ev.pos)}</td><td>${fmt(time(ev.pos), 2)}</td><td>${eventText(ev)}</td></tr>`,
    (ev) => ev.pos);
  evTable.set(D.events);

  // --- timeline ---------------------------------------------------------------------------------
  const pct = (p) => (N > 1 ? (100 * p) / (N - 1) : 0) + "%";
  const palette = ["#cfe2ff", "#d1f2d9", "#ffe4c2", "#eadcff", "#ffd6e0", "#d6f5f5", "#f5f0c2"];
  const phases = D.events.filter((e) => e.kind === "phase");
  const phaseIds = new Map();
  phases.forEach((e, k) => {
    const end = k + 1 < phases.length ? phases[k + 1].pos : N - 1;
    if (!phaseIds.has(e.phase)) phaseIds.set(e.phase, phaseIds.size);
    const d = document.createElement("div");
    d.className = "tl-phase";
    d.style.left = pct(e.pos);
    d.style.width = `calc(${pct(end)} - ${pct(e.pos)})`;
    d.style.background = palette[phaseIds.get(e.phase) % palette.length];
    d.textContent = e.phase;
    d.title = `phase ${e.phase} from tick ${tickNo(e.pos)}`;
    $("tl-phases").appendChild(d);
  });
  const openSafety = new Map();
  function safetyBar(a, b, ev) {
    const d = document.createElement("div");
    d.className = "tl-safety";
    d.style.left = pct(a);
    d.style.width = `calc(${pct(b)} - ${pct(a)})`;
    d.dataset.pos = a;
    d.title = `${nodes[ev.node].n} took over at tick ${tickNo(a)}: ${ev.message || ""}`;
    $("tl-safety").appendChild(d);
  }
  for (const ev of D.events) {
    if (ev.kind === "safety") {
      if (ev.active) openSafety.set(ev.node, ev);
      else if (openSafety.has(ev.node)) { safetyBar(openSafety.get(ev.node).pos, ev.pos, openSafety.get(ev.node)); openSafety.delete(ev.node); }
    } else if (ev.kind === "speech" || ev.kind === "contact") {
      const d = document.createElement("div");
      d.className = "tl-mark tl-" + ev.kind;
      d.style.left = pct(ev.pos);
      d.title = ev.kind === "speech" ? `said “${ev.text}”` : `contact with ${ev.label}`;
      $("tl-marks").appendChild(d);
    }
  }
  for (const ev of openSafety.values()) safetyBar(ev.pos, N - 1, ev);
  $("timeline").addEventListener("click", (e) => {
    const rect = $("timeline").getBoundingClientRect();
    setTick(Math.round(((e.clientX - rect.left) / rect.width) * (N - 1)));
  });

  // --- status line ---------------------------------------------------------------------------------
  function renderStatus(p) {
    const ph = boardAt("/phase", p);
    const t = pose(A.pose, p), e = pose(A.est, p);
    const c = [A.cmd[3 * p], A.cmd[3 * p + 1], A.cmd[3 * p + 2]];
    const sa = boardAt("/safety_active", p);
    $("status-line").innerHTML =
      `phase <b>${esc(ph && ph[1] !== null ? ph[1] : "–")}</b> · ` +
      `true (${fmt(t[0], 3)}, ${fmt(t[1], 3)}, ${deg(t[2])}) · est (${fmt(e[0], 3)}, ${fmt(e[1], 3)}, ${deg(e[2])}) · ` +
      `command vx ${fmt(c[0], 3)} vy ${fmt(c[1], 3)} m/s va ${fmt(c[2], 3)} rad/s` +
      (sa && sa[1] === "True" ? ' · <b style="color:#d93025">safety active</b>' : "");
    $("tick-label").textContent = `tick ${tickNo(p)} (${p + 1}/${N}) · t = ${fmt(time(p), 2)} s`;
    $("tl-cursor").style.left = pct(p);
  }

  // --- the tick ------------------------------------------------------------------------------------
  function render() {
    state.frame = 0;
    const p = state.want;
    if (p === state.pos) return;
    state.pos = p;
    $("slider").value = String(p);
    const parts = [["tree", renderTree], ["map", renderMap], ["blackboard", renderBoard],
      ["status", renderStatus], ["transitions", trTable.render], ["events", evTable.render]];
    for (const [name, draw] of parts) {
      const t0 = performance.now();
      draw(p);
      timings[name] = (timings[name] || 0) + performance.now() - t0;
    }
    timings.frames = (timings.frames || 0) + 1;
    document.body.dataset.tick = String(p);
  }
  function setTick(p) {
    if (!N) return;
    state.want = Math.max(0, Math.min(N - 1, Math.round(p)));
    if (!state.frame) state.frame = requestAnimationFrame(render);
  }
  const slider = $("slider");
  slider.max = String(Math.max(0, N - 1));
  slider.addEventListener("input", () => setTick(Number(slider.value)));
  $("btn-first").addEventListener("click", () => setTick(0));
  $("btn-last").addEventListener("click", () => setTick(N - 1));
  $("btn-prev").addEventListener("click", () => setTick(state.want - 1));
  $("btn-next").addEventListener("click", () => setTick(state.want + 1));
  function play(on) {
    state.playing = on;
    $("btn-play").textContent = on ? "❚❚" : "▶";
    document.body.dataset.playing = on ? "1" : "0";
    if (on) { if (state.want >= N - 1) setTick(0); state.last = performance.now(); state.acc = 0; requestAnimationFrame(loop); }
  }
  function loop(now) {  // playback pacing only (display), never run logic
    if (!state.playing) return;
    state.acc += ((now - state.last) / 1000) * Number($("speed").value) * (m.tickHz || 10);
    state.last = now;
    const k = Math.floor(state.acc);
    if (k > 0) { state.acc -= k; setTick(state.want + k); }
    if (state.want >= N - 1) { play(false); return; }
    requestAnimationFrame(loop);
  }
  $("btn-play").addEventListener("click", () => play(!state.playing));
  document.addEventListener("keydown", (e) => {
    if (e.target.tagName === "SELECT" || (e.target.tagName === "INPUT" && e.target.type !== "range")) return;
    if (e.target === slider && (e.key === "ArrowLeft" || e.key === "ArrowRight" || e.key === "Home" || e.key === "End")) return;
    if (e.key === "ArrowRight") setTick(state.want + 1);
    else if (e.key === "ArrowLeft") setTick(state.want - 1);
    else if (e.key === "Home") setTick(0);
    else if (e.key === "End") setTick(N - 1);
    else if (e.key === " ") { e.preventDefault(); play(!state.playing); }
    else return;
    e.preventDefault();
  });

  if (!N) {
    $("status-line").textContent = "This log holds no tick: the run stopped before its first tick ended.";
    window.pbViewer = { setTick, play, timings, tick: -1, data: D, arrays: A };
    document.body.dataset.ready = "1";
    return;
  }
  filterTransitions();
  // For scripts (tests, the benchmark): renderNow draws a tick synchronously.
  function renderNow(p) { state.want = Math.max(0, Math.min(N - 1, Math.round(p))); if (state.frame) { cancelAnimationFrame(state.frame); } render(); }
  window.pbViewer = { setTick, renderNow, play, timings, get tick() { return state.pos; }, data: D, arrays: A };
  setTick(0);
  render();
  document.body.dataset.ready = "1";
})().catch((err) => {
  const box = document.getElementById("error");
  box.hidden = false;
  box.textContent = "The viewer could not start: " + (err && err.message ? err.message : err);
  document.body.dataset.error = String(err && err.stack ? err.stack : err);
});

async function loadArrays(D) {
  const text = document.getElementById("pblog-bin").textContent.trim();
  const s = atob(text);
  let bytes = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) bytes[i] = s.charCodeAt(i);
  if (D.meta.compressed) {
    if (typeof DecompressionStream === "undefined") throw new Error("this browser has no DecompressionStream (use a current Chromium, Firefox or Safari)");
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
    bytes = new Uint8Array(await new Response(stream).arrayBuffer());
  }
  const buf = bytes.buffer;
  const types = { f32: Float32Array, f64: Float64Array, u16: Uint16Array, i32: Int32Array, u8: Uint8Array };
  const out = {};
  for (const [name, [type, offset, length]] of Object.entries(D.bin)) out[name] = new types[type](buf, offset, length);
  if (!out.scanLo) { out.scanLo = new Uint8Array(0); out.scanHi = new Uint8Array(0); out.scanMeta = new Float32Array(0); }
  return out;
}
