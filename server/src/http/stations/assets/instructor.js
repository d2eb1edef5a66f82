// The instructor console (/instructor): the chart of every ship, the fleet table, the
// clock (#pause, #time-scale), the environment, creating, placing, re-speeding and
// removing ships, scripted manoeuvres, and the session's log with its authors.
//
// The chart reads the compact fleet summary (at most once a second, whatever the fleet's
// size) and dead-reckons each ship between summaries, so it moves smoothly at 1 000 ships
// and stays usable at 20 000; only the selected ship's full state is streamed.

import { api, openStream, signIn, ApiFailure } from "/assets/api.js";
import * as fmt from "/assets/format.js";
import * as chart from "/assets/chart.js";

const TRACK_POINTS = 180;
const TRACKS_UP_TO = 2500;
const LABELS_UP_TO = 400;

let sim = null;
const models = new Map(); // model id -> ModelInfo
const shipModel = new Map(); // ship id -> model id
let fleet = { tick: 0, sim_time_s: 0, ships: [], at: 0 };
const tracks = new Map();
let selected = null;
let selectedState = null;
let stream = null;
let fitted = false;

const $ = (id) => document.getElementById(id);
const view = new chart.View(35.4, 139.8, 40);
const canvas = $("chart");

// ---- log ---------------------------------------------------------------------------------

function log(kind, text, level = "info", author) {
  fmt.logEvent($("events"), { time: fmt.simTime(sim ? sim.sim_time_s : fleet.sim_time_s), kind, text, level, author }, 400);
}

let alertTimer = null;
function alertBox(text) {
  const box = $("alert");
  box.textContent = text;
  box.hidden = false;
  clearTimeout(alertTimer);
  alertTimer = setTimeout(() => { box.hidden = true; }, 12000);
}

function failed(what, e) {
  const message = e instanceof ApiFailure ? `${e.message}${e.field ? ` (field ${e.field})` : ""}` : String(e);
  alertBox(`${what}: ${message}`);
  log("refused", `${what}: ${message}`, "alarm");
}

// ---- clock ---------------------------------------------------------------------------------

function showSim(s) {
  sim = s;
  const badge = $("run-state");
  badge.textContent = s.paused ? "PAUSED" : "RUNNING";
  badge.className = `badge ${s.paused ? "paused" : "on"}`;
  const pause = $("pause");
  pause.textContent = s.paused ? "RESUME" : "PAUSE";
  pause.setAttribute("aria-pressed", String(s.paused));
  pause.className = `btn ${s.paused ? "primary" : "warn"}`;
  const select = $("time-scale");
  const value = String(+s.time_scale.toFixed(4));
  if (![...select.options].some((o) => o.value === value)) {
    const o = document.createElement("option");
    o.value = value;
    o.textContent = `${value}×`;
    select.append(o);
  }
  if (document.activeElement !== select) select.value = value;
  fmt.setText("sim-time", fmt.simTime(s.sim_time_s));
}

$("pause").addEventListener("click", async () => {
  try {
    showSim(await api("PUT", "/api/v1/sim", { paused: !(sim && sim.paused) }));
  } catch (e) { failed("pause", e); }
});

$("time-scale").addEventListener("change", async (ev) => {
  try {
    showSim(await api("PUT", "/api/v1/sim", { time_scale: Number(ev.target.value) }));
  } catch (e) { failed("time scale", e); }
});

// ---- chart ---------------------------------------------------------------------------------

function fit() {
  if (!fleet.ships.length) return;
  let [la0, la1, lo0, lo1] = [Infinity, -Infinity, Infinity, -Infinity];
  for (const [, la, lo] of fleet.ships) {
    la0 = Math.min(la0, la); la1 = Math.max(la1, la);
    lo0 = Math.min(lo0, lo); lo1 = Math.max(lo1, lo);
  }
  view.lat = (la0 + la1) / 2;
  view.lon = (lo0 + lo1) / 2;
  const spanM = Math.max((la1 - la0) * chart.M_PER_DEG_LAT, (lo1 - lo0) * view.mPerDegLon, 3 * chart.M_PER_NM);
  view.mPerPx = (spanM * 1.3) / Math.max(200, Math.min(view.width, view.height));
}

function zoom(factor, x = view.width / 2, y = view.height / 2) {
  const [la, lo] = view.toGeo(x, y);
  view.mPerPx = Math.max(0.05, Math.min(20000, view.mPerPx * factor));
  const [la2, lo2] = view.toGeo(x, y);
  view.lat += la - la2;
  view.lon += lo - lo2;
}

$("zoom-in").addEventListener("click", () => zoom(1 / 1.6));
$("zoom-out").addEventListener("click", () => zoom(1.6));
$("zoom-fit").addEventListener("click", fit);
canvas.addEventListener("wheel", (ev) => {
  ev.preventDefault();
  const r = canvas.getBoundingClientRect();
  zoom(Math.exp(ev.deltaY * 0.0015), ev.clientX - r.left, ev.clientY - r.top);
}, { passive: false });

/** Every ship where it is now (dead-reckoned from the latest summary). */
let positions = []; // [id, lat, lon, heading, sog, x, y]
function reckon() {
  const dt = sim && !sim.paused ? Math.min(((performance.now() - fleet.at) / 1000) * sim.time_scale, 5 * sim.time_scale) : 0;
  positions = fleet.ships.map(([id, la, lo, hdg, sog]) => {
    const [a, b] = dt > 0 ? chart.deadReckon(la, lo, hdg, sog, dt) : [la, lo];
    const [x, y] = view.toScreen(a, b);
    return [id, a, b, hdg, sog, x, y];
  });
}

function shipAt(x, y) {
  let best = null;
  for (const p of positions) {
    const d = Math.hypot(p[5] - x, p[6] - y);
    if (d < 14 && (!best || d < best.d)) best = { d, p };
  }
  return best && best.p;
}

let drag = null;
canvas.addEventListener("pointerdown", (ev) => {
  const r = canvas.getBoundingClientRect();
  const x = ev.clientX - r.left, y = ev.clientY - r.top;
  const hit = shipAt(x, y);
  drag = { x0: x, y0: y, x, y, ship: hit ? hit[0] : null, moved: false, lat: view.lat, lon: view.lon };
  canvas.setPointerCapture(ev.pointerId);
});
canvas.addEventListener("pointermove", (ev) => {
  const r = canvas.getBoundingClientRect();
  const x = ev.clientX - r.left, y = ev.clientY - r.top;
  const [la, lo] = view.toGeo(x, y);
  fmt.setText("cursor", `${fmt.lat(la)}  ${fmt.lon(lo)}`);
  if (!drag) return;
  drag.x = x; drag.y = y;
  if (Math.hypot(x - drag.x0, y - drag.y0) > 4) drag.moved = true;
  if (drag.moved && !drag.ship) {
    view.lat = drag.lat + ((y - drag.y0) * view.mPerPx) / chart.M_PER_DEG_LAT;
    view.lon = drag.lon - ((x - drag.x0) * view.mPerPx) / view.mPerDegLon;
  }
});
canvas.addEventListener("pointerup", async (ev) => {
  const d = drag;
  drag = null;
  if (!d) return;
  if (!d.moved) {
    select(d.ship);
    return;
  }
  if (d.ship) {
    const [la, lo] = view.toGeo(d.x, d.y);
    select(d.ship);
    try {
      await api("PUT", `/api/v1/ships/${encodeURIComponent(d.ship)}`, { lat_deg: round(la, 7), lon_deg: round(lo, 7) });
      log("place_ship", `${d.ship} placed at ${fmt.lat(la)} ${fmt.lon(lo)}`);
    } catch (e) { failed(`place ${d.ship}`, e); }
  }
});

const round = (v, d) => Math.round(v * 10 ** d) / 10 ** d;

function symbolPath(ctx, x, y, hdg, size) {
  const a = (hdg * Math.PI) / 180, s = Math.sin(a), c = Math.cos(a);
  const pt = (px, py) => [x + px * c - py * s, y + px * s + py * c];
  const p = [pt(0, -size), pt(size * 0.62, size * 0.75), pt(0, size * 0.35), pt(-size * 0.62, size * 0.75)];
  ctx.moveTo(p[0][0], p[0][1]);
  for (let i = 1; i < 4; i++) ctx.lineTo(p[i][0], p[i][1]);
  ctx.closePath();
}

let lastDraw = 0;
function draw(now) {
  requestAnimationFrame(draw);
  // Very large fleets: fewer frames, the page stays responsive.
  const minGap = fleet.ships.length > 5000 ? 150 : fleet.ships.length > 2000 ? 50 : 0;
  if (now - lastDraw < minGap) return;
  lastDraw = now;
  const ctx = chart.fitCanvas(canvas, view);
  if (!fitted && fleet.ships.length) { fit(); fitted = true; }
  chart.clear(ctx, view);
  chart.drawChart(ctx, view, seaChart);
  chart.drawGrid(ctx, view);
  reckon();
  const W = view.width, H = view.height;
  const visible = positions.filter((p) => p[5] > -40 && p[6] > -40 && p[5] < W + 40 && p[6] < H + 40);
  if ($("show-tracks").checked) {
    const all = fleet.ships.length <= TRACKS_UP_TO;
    for (const p of all ? visible : visible.filter((q) => q[0] === selected)) {
      const t = tracks.get(p[0]);
      if (t) chart.drawTrack(ctx, view, t, p[0] === selected ? "rgba(255,255,255,0.6)" : chart.COLOURS.track);
    }
  }
  const symbols = [];
  for (const p of visible) {
    const [id, , , hdg, sog, x, y] = p;
    const m = models.get(shipModel.get(id));
    const lenPx = m ? m.length_m / view.mPerPx : 0;
    const colour = id === selected ? chart.COLOURS.selected : chart.COLOURS.other;
    if (lenPx >= 12) {
      chart.drawHull(ctx, x, y, hdg, lenPx, m.beam_m / view.mPerPx, colour, "rgba(77,208,225,0.14)");
      chart.drawHeadingLine(ctx, x, y, hdg, lenPx / 2 + 40, colour);
    } else symbols.push(p);
  }
  // Symbols filled 256 to a path, heading lines in one stroke: cheap at thousands. (One
  // path of 20 000 symbols took Chromium's rasteriser over a second a frame; in batches
  // the page keeps 60 frames a second: `cargo bench -p wheelhouse-tests --bench stations`.)
  const size = visible.length > 3000 ? 3.5 : 6;
  ctx.fillStyle = chart.COLOURS.other;
  let inPath = 0;
  ctx.beginPath();
  for (const p of symbols) {
    if (p[0] === selected) continue;
    symbolPath(ctx, p[5], p[6], p[3], size);
    if (++inPath === 256) { ctx.fill(); ctx.beginPath(); inPath = 0; }
  }
  ctx.fill();
  if (visible.length <= 5000) {
    ctx.beginPath();
    for (const p of symbols) {
      const a = (p[3] * Math.PI) / 180, len = 10 + Math.min(30, p[4] * 1.5);
      ctx.moveTo(p[5], p[6]);
      ctx.lineTo(p[5] + Math.sin(a) * (size + len), p[6] - Math.cos(a) * (size + len));
    }
    ctx.strokeStyle = "rgba(77,208,225,0.7)";
    ctx.lineWidth = 1;
    ctx.stroke();
  }
  const sel = visible.find((p) => p[0] === selected);
  if (sel) {
    chart.drawSymbol(ctx, sel[5], sel[6], sel[3], chart.COLOURS.selected, 8);
    ctx.strokeStyle = chart.COLOURS.selected;
    ctx.lineWidth = 1;
    ctx.strokeRect(sel[5] - 14, sel[6] - 14, 28, 28);
  }
  if (visible.length <= LABELS_UP_TO) {
    ctx.font = "12px ui-monospace, 'DejaVu Sans Mono', monospace";
    ctx.fillStyle = chart.COLOURS.text;
    ctx.textBaseline = "middle";
    for (const p of visible) ctx.fillText(p[0], p[5] + 10, p[6] - 10);
  }
  if (drag && drag.ship && drag.moved) {
    ctx.setLineDash([4, 4]);
    ctx.strokeStyle = chart.COLOURS.own;
    const from = positions.find((p) => p[0] === drag.ship);
    if (from) { ctx.beginPath(); ctx.moveTo(from[5], from[6]); ctx.lineTo(drag.x, drag.y); ctx.stroke(); }
    ctx.setLineDash([]);
    chart.drawSymbol(ctx, drag.x, drag.y, from ? from[3] : 0, chart.COLOURS.own, 8);
  }
  if (!fleet.ships.length) {
    ctx.fillStyle = chart.COLOURS.gridLabel;
    ctx.font = "14px ui-monospace, monospace";
    ctx.textAlign = "center";
    ctx.fillText("no ships in the session", W / 2, H / 2);
    ctx.textAlign = "left";
  }
  chart.drawScaleBar(ctx, view);
}

// ---- fleet table and selection ---------------------------------------------------------------

function onFleet(f) {
  fleet = { ...f, at: performance.now() };
  // The sim object comes only when the clock's settings change; the time runs on here.
  if (Number.isFinite(f.sim_time_s)) fmt.setText("sim-time", fmt.simTime(f.sim_time_s));
  fmt.setText("ship-count", String(f.ships.length));
  const keepTracks = f.ships.length <= TRACKS_UP_TO;
  const present = new Set();
  for (const [id, la, lo] of f.ships) {
    present.add(id);
    if (!keepTracks && id !== selected) continue;
    let t = tracks.get(id);
    if (!t) { t = []; tracks.set(id, t); }
    const last = t[t.length - 1];
    if (!last || last[0] !== la || last[1] !== lo) {
      t.push([la, lo]);
      if (t.length > TRACK_POINTS) t.shift();
    }
  }
  for (const id of tracks.keys()) if (!present.has(id)) tracks.delete(id);
  for (const [id] of f.ships) if (!shipModel.has(id)) learnModel(id);
  renderTable();
  if (selected && !present.has(selected)) select(null);
}

const asking = new Set();
async function learnModel(id) {
  if (asking.has(id) || asking.size > 20) return;
  asking.add(id);
  try {
    const s = await api("GET", `/api/v1/ships/${encodeURIComponent(id)}`);
    shipModel.set(id, s.model);
  } catch { /* a removed ship */ } finally { asking.delete(id); }
}

const TABLE_ROWS = 200;
function renderTable() {
  const filter = $("fleet-filter").value.trim().toLowerCase();
  const rows = filter ? fleet.ships.filter(([id]) => id.toLowerCase().includes(filter)) : fleet.ships;
  const body = $("fleet").tBodies[0];
  const shown = rows.slice(0, TABLE_ROWS);
  while (body.rows.length > shown.length) body.deleteRow(-1);
  shown.forEach(([id, la, lo, hdg, sog], i) => {
    const row = body.rows[i] || body.insertRow();
    if (row.cells.length === 0) for (let k = 0; k < 5; k++) row.insertCell().className = k ? "num" : "";
    row.dataset.id = id;
    row.classList.toggle("selected", id === selected);
    const cells = [id, fmt.lat(la, 2), fmt.lon(lo, 2), fmt.bearing(hdg), fmt.fixed(sog, 1)];
    cells.forEach((c, k) => { if (row.cells[k].textContent !== c) row.cells[k].textContent = c; });
  });
  fmt.setText("fleet-note", rows.length > TABLE_ROWS ? `showing ${TABLE_ROWS} of ${rows.length} ships — filter by id` : "");
}
$("fleet-filter").addEventListener("input", renderTable);
$("fleet").tBodies[0].addEventListener("click", (ev) => {
  const row = ev.target.closest("tr");
  if (row) select(row.dataset.id);
});

function select(id) {
  if (id === selected) return;
  selected = id || null;
  selectedState = null;
  fmt.setText("sel-id", selected || "none");
  const link = $("sel-bridge");
  link.hidden = !selected;
  if (selected) link.href = `/bridge/${encodeURIComponent(selected)}`;
  $("sel-values").textContent = "";
  const form = $("place-form");
  const p = fleet.ships.find((s) => s[0] === selected);
  if (p) {
    form.lat_deg.value = p[1].toFixed(6);
    form.lon_deg.value = p[2].toFixed(6);
    form.heading_deg.value = p[3].toFixed(1);
  }
  form.speed_mps.value = "";
  renderTable();
  connect();
}

function showSelected(states) {
  const s = states.find((x) => x.id === selected);
  if (!s) return;
  selectedState = s;
  shipModel.set(s.id, s.model);
  const rows = [
    ["MODEL", s.model, ""], ["STATUS", s.status.toUpperCase(), ""],
    ["HDG", fmt.bearing(s.heading_deg), "°"], ["COG", fmt.bearing(s.cog_deg), "°"],
    ["STW", fmt.fixed(s.stw_kn, 1), "kn"], ["SOG", fmt.fixed(s.sog_kn, 1), "kn"],
    ["RUDDER", fmt.fixed(s.rudder_deg, 1), "°"], ["ORDER", fmt.fixed(s.rudder_order_deg, 1), "°"],
    ["RPS", fmt.fixed(s.rps, 2), ""], ["ORDER", fmt.fixed(s.rps_order, 2), ""],
    ["ROT", fmt.fixed(s.r_degps * 60, 1), "°/min"],
    ["AUTOPILOT", s.autopilot && s.autopilot.engaged ? `HOLD ${fmt.bearing(s.autopilot.heading_deg)}°` : "OFF", ""],
  ];
  const box = $("sel-values");
  if (box.children.length !== rows.length) {
    box.textContent = "";
    for (let i = 0; i < rows.length; i++) {
      const d = document.createElement("div");
      d.className = "sel-item";
      d.innerHTML = '<span class="label"></span><span class="value"></span><span class="unit"></span>';
      box.append(d);
    }
  }
  rows.forEach(([k, v, u], i) => {
    const [a, b, c] = box.children[i].children;
    fmt.setText(a, k); fmt.setText(b, v); fmt.setText(c, u);
  });
}

// ---- instructor actions -----------------------------------------------------------------------

const numberOf = (input) => (input.value === "" ? undefined : Number(input.value));

$("place-form").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  if (!selected) return alertBox("Select a ship first (click it on the chart or in the table).");
  const f = ev.target;
  const body = {};
  for (const k of ["lat_deg", "lon_deg", "heading_deg", "speed_mps"]) {
    const v = numberOf(f[k]);
    if (v !== undefined) body[k] = v;
  }
  const m = models.get(shipModel.get(selected));
  if (body.speed_mps !== undefined && m) body.rps = round((m.approach_rps * body.speed_mps) / m.approach_speed_mps, 4);
  try {
    await api("PUT", `/api/v1/ships/${encodeURIComponent(selected)}`, body);
    log("place_ship", `${selected}: ${JSON.stringify(body)}`);
  } catch (e) { failed(`place ${selected}`, e); }
});

let removeArmed = null;
$("remove").addEventListener("click", async () => {
  if (!selected) return;
  const b = $("remove");
  if (removeArmed !== selected) {
    removeArmed = selected;
    b.textContent = `REMOVE ${selected}?`;
    setTimeout(() => { removeArmed = null; b.textContent = "REMOVE"; }, 4000);
    return;
  }
  const id = selected;
  removeArmed = null;
  b.textContent = "REMOVE";
  try {
    await api("DELETE", `/api/v1/ships/${encodeURIComponent(id)}`);
    select(null);
  } catch (e) { failed(`remove ${id}`, e); }
});

let manoeuvre = null;
$("manoeuvre-form").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  if (!selected) return alertBox("Select a ship first.");
  const f = ev.target;
  const kind = f.kind.value;
  const spec = { kind, approach: f.approach.value };
  if (kind !== "stopping") spec.rudder_deg = Number(f.rudder_deg.value);
  if (kind === "zigzag") { spec.heading_deg = Number(f.heading_deg.value); spec.first = "starboard"; }
  try {
    const status = await api("POST", `/api/v1/ships/${encodeURIComponent(selected)}/manoeuvres`, spec);
    manoeuvre = { ship: selected, id: status.id };
    showManoeuvre(status);
    pollManoeuvre();
  } catch (e) { failed(`${kind} on ${selected}`, e); }
});

$("manoeuvre-cancel").addEventListener("click", async () => {
  if (!manoeuvre) return;
  try {
    showManoeuvre(await api("DELETE", `/api/v1/ships/${encodeURIComponent(manoeuvre.ship)}/manoeuvres/${encodeURIComponent(manoeuvre.id)}`));
  } catch (e) { failed("cancel manoeuvre", e); }
});

function showManoeuvre(s) {
  if (!s) return;
  const lines = [
    `${s.spec.kind} on ${s.ship} (${s.id}): ${s.state}`,
    `elapsed ${fmt.fixed(s.elapsed_s, 1)} s  heading change ${fmt.fixed(s.heading_change_deg, 1)}°  reversals ${s.reversals}`,
  ];
  if (s.reason) lines.push(`reason: ${s.reason}`);
  if (s.result) {
    for (const [k, v] of Object.entries(s.result)) {
      if (typeof v === "number") lines.push(`${k}: ${+v.toFixed(3)}`);
    }
  }
  $("manoeuvre-status").textContent = lines.join("\n");
}

async function pollManoeuvre() {
  while (manoeuvre) {
    await new Promise((r) => setTimeout(r, 1000));
    if (!manoeuvre) return;
    try {
      const s = await api("GET", `/api/v1/ships/${encodeURIComponent(manoeuvre.ship)}/manoeuvres/${encodeURIComponent(manoeuvre.id)}`);
      showManoeuvre(s);
      if (["done", "cancelled", "failed"].includes(s.state)) return;
    } catch (e) { return; }
  }
}

$("create-form").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  const f = ev.target;
  const body = { model: f.model.value, lat_deg: round(view.lat, 7), lon_deg: round(view.lon, 7) };
  if (f.id.value.trim()) body.id = f.id.value.trim();
  const hdg = numberOf(f.heading_deg);
  if (hdg !== undefined) body.heading_deg = hdg;
  const v = numberOf(f.speed_mps);
  const m = models.get(body.model);
  if (v) { body.speed_mps = v; if (m) body.rps = round((m.approach_rps * v) / m.approach_speed_mps, 4); }
  try {
    const s = await api("POST", "/api/v1/ships", body);
    shipModel.set(s.id, s.model);
    log("create_ship", `${s.id} (${s.model}) created`);
    f.id.value = "";
  } catch (e) { failed("create ship", e); }
});

$("env-form").addEventListener("submit", async (ev) => {
  ev.preventDefault();
  const f = ev.target;
  const body = {};
  for (const k of ["wind_speed_mps", "wind_from_deg", "current_speed_mps", "current_toward_deg"]) {
    const v = numberOf(f[k]);
    if (v !== undefined) body[k] = v;
  }
  if (f.gusts.checked) body.gust = { seed: 1 };
  try {
    fillEnvironment(await api("PUT", "/api/v1/environment", body));
  } catch (e) { failed("environment", e); }
});

function fillEnvironment(env) {
  const f = $("env-form");
  for (const k of ["wind_speed_mps", "wind_from_deg", "current_speed_mps", "current_toward_deg"]) {
    if (typeof env[k] === "number") f[k].value = String(env[k]);
  }
  f.gusts.checked = !!env.gust;
}

// ---- events --------------------------------------------------------------------------------

// The session's chart (issue 21): loaded at start and on every `chart` event.
let seaChart = null;
async function reloadChart() { seaChart = await chart.loadChart(api); }

function onEvent(e) {
  if (e.kind === "chart" && e.source !== "ship") reloadChart();
  if (e.source === "ship") {
    const level = ["order_rejected", "frozen", "grounded", "collision"].includes(e.kind) ? "alarm" : "info";
    log(e.kind, `${e.id}: ${e.message}`, level);
    return;
  }
  const d = e.detail || {};
  const text = fmt.describeSession(e);
  if (e.kind === "create_ship" && d.id) learnModel(d.id);
  log(e.kind, text, "info", e.author);
}

// ---- live data -------------------------------------------------------------------------------

function link(state) {
  const b = $("link-state");
  b.textContent = state === "live" ? "LIVE" : state.toUpperCase();
  b.className = `badge ${state === "live" ? "on" : "alarm"}`;
  if (state === "unauthorized") location.reload();
}

function connect() {
  if (stream) stream.close();
  const q = `summary=1${selected ? `&ships=${encodeURIComponent(selected)}` : ""}`;
  stream = openStream(q, {
    fleet: onFleet,
    state: showSelected,
    sim: showSim,
    event: onEvent,
    lagged: (l) => log("lagged", `${l.skipped_events} events skipped`, "warn"),
    link,
  });
}

async function main() {
  requestAnimationFrame(draw);
  await signIn();
  try {
    const list = await api("GET", "/api/v1/models");
    const select = $("models");
    for (const m of list) {
      models.set(m.id, m);
      const o = document.createElement("option");
      o.value = m.id;
      o.textContent = `${m.id} — ${m.name}`;
      select.append(o);
    }
  } catch (e) { failed("models", e); }
  try {
    for (const s of await api("GET", "/api/v1/ships")) shipModel.set(s.id, s.model);
  } catch (e) { /* the stream tells */ }
  try { fillEnvironment(await api("GET", "/api/v1/environment")); } catch (e) { /* shown on apply */ }
  await reloadChart();
  connect();
}

main();
