// The bridge console of one ship (/bridge/{id}): conning display, helm, engine telegraph,
// heading-hold autopilot, a plan view and the ship's events.
//
// The page keeps its own ordered values (as examples/zenoh_keyboard.py does), so three
// quick presses of `d` order 5, 10, then 15° without waiting for the ship to show each;
// orders go out one at a time, the latest winning, so they can never arrive out of order.

import { api, openStream, signIn, ApiFailure } from "/assets/api.js";
import * as fmt from "/assets/format.js";
import * as chart from "/assets/chart.js";

const shipId = decodeURIComponent(location.pathname.split("/").filter(Boolean)[1] || "");
document.title = `Wheelhouse — bridge ${shipId}`;
fmt.setText("ship-id", shipId);

const RUDDER_STEP = 5;
const RPS_STEP = 0.1;
/** After this long without a key, the page takes the ship's own orders again. */
const RESYNC_MS = 2000;

const model = { max_rudder_deg: 35, rps_max_ahead: 2, rps_max_astern: -1.5, length_m: 320, beam_m: 58, telegraph: [] };
const models = new Map();
let own = null;
let ownAt = 0;
let sim = null;
let fleet = { ships: [], at: 0, sim_time_s: 0 };
const track = [];

// ---- orders --------------------------------------------------------------------------

const order = { rudder: null, rps: null, keyAt: 0 };

function baseRudder() {
  if (order.rudder !== null) return order.rudder;
  return own ? own.rudder_order_deg : 0;
}

function baseRps() {
  if (order.rps !== null) return order.rps;
  return own ? own.rps_order : 0;
}

const clamp = (v, lo, hi) => Math.max(lo, Math.min(hi, v));
const round = (v, d) => Math.round(v * 10 ** d) / 10 ** d;

function orderRudder(deg) {
  order.rudder = clamp(round(deg, 3), -model.max_rudder_deg, model.max_rudder_deg);
  order.keyAt = performance.now();
  send({ rudder_deg: order.rudder });
  showOrders();
}

function orderRps(rps) {
  order.rps = clamp(round(rps, 4), -Math.abs(model.rps_max_astern), model.rps_max_ahead);
  order.keyAt = performance.now();
  send({ rps: order.rps });
  showOrders();
}

// An order by telegraph position: the server resolves it to the ship's revolutions for
// that position (and records the position); the page shows those revolutions meanwhile.
function orderTelegraph(step) {
  order.rps = step.rps;
  order.keyAt = performance.now();
  send({ telegraph: step.position });
  showOrders();
}

function holdHeading(deg) {
  if (!Number.isFinite(deg)) return;
  order.rudder = null;
  order.keyAt = performance.now();
  send({ heading_deg: round(((deg % 360) + 360) % 360, 2) });
}

// One order in flight at a time; what comes meanwhile is merged, the latest value winning
// (a rudder order replaces a pending autopilot order and the other way round).
let inFlight = false;
let pending = null;

function send(command) {
  if (pending) {
    if ("rudder_deg" in command) delete pending.heading_deg;
    if ("heading_deg" in command) delete pending.rudder_deg;
    // A telegraph position and a revolutions order exclude each other (the server
    // refuses both in one order): the later one wins.
    if ("rps" in command) delete pending.telegraph;
    if ("telegraph" in command) delete pending.rps;
  }
  pending = { ...(pending || {}), ...command };
  pump();
}

async function pump() {
  if (inFlight || !pending) return;
  const body = pending;
  pending = null;
  inFlight = true;
  try {
    await api("POST", `/api/v1/ships/${encodeURIComponent(shipId)}/helm`, body);
  } catch (e) {
    refused(e, body);
  } finally {
    inFlight = false;
    pump();
  }
}

function refused(e, body) {
  const what = Object.entries(body).map(([k, v]) => `${k} ${v}`).join(", ");
  const message = e instanceof ApiFailure ? `${e.message} (${e.code}${e.status ? ", HTTP " + e.status : ""})` : String(e);
  alertBox(`Order refused: ${what} — ${message}`);
  addEvent("order_refused", `${what}: ${message}`, "alarm");
  // The ship did not take it: take the ship's own orders again.
  order.rudder = null;
  order.rps = null;
}

// ---- keyboard: at document level, from load ------------------------------------------

document.addEventListener("keydown", (ev) => {
  const t = ev.target;
  if (ev.ctrlKey || ev.metaKey || ev.altKey) return;
  if (t && (t.tagName === "INPUT" || t.tagName === "SELECT" || t.tagName === "TEXTAREA")) {
    if (t.type !== "range") return;
  }
  const key = ev.key;
  let handled = true;
  if (key === "a" || key === "A" || key === "ArrowLeft") orderRudder(baseRudder() - RUDDER_STEP);
  else if (key === "d" || key === "D" || key === "ArrowRight") orderRudder(baseRudder() + RUDDER_STEP);
  else if (key === "0") orderRudder(0);
  else if (key === "w" || key === "W" || key === "ArrowUp") orderRps(baseRps() + RPS_STEP);
  else if (key === "s" || key === "S" || key === "ArrowDown") orderRps(baseRps() - RPS_STEP);
  else if (key === "x" || key === "X") orderRps(0);
  else if (key === "h" || key === "H") { if (own) holdHeading(own.heading_deg); }
  else handled = false;
  if (handled) ev.preventDefault();
});

// ---- controls --------------------------------------------------------------------------

const slider = document.getElementById("rudder-slider");
slider.addEventListener("input", () => orderRudder(Number(slider.value)));
document.getElementById("rudder-port").addEventListener("click", () => orderRudder(baseRudder() - RUDDER_STEP));
document.getElementById("rudder-stbd").addEventListener("click", () => orderRudder(baseRudder() + RUDDER_STEP));
document.getElementById("rudder-mid").addEventListener("click", () => orderRudder(0));
document.getElementById("rps-up").addEventListener("click", () => orderRps(baseRps() + RPS_STEP));
document.getElementById("rps-down").addEventListener("click", () => orderRps(baseRps() - RPS_STEP));
document.getElementById("rps-stop").addEventListener("click", () => orderRps(0));
const apInput = document.getElementById("ap-heading");
document.getElementById("ap-engage").addEventListener("click", () => {
  const v = apInput.value === "" ? (own ? own.heading_deg : NaN) : Number(apInput.value);
  holdHeading(v);
});
document.getElementById("ap-disengage").addEventListener("click", () => orderRudder(own ? own.rudder_deg : 0));
apInput.addEventListener("keydown", (ev) => {
  if (ev.key === "Enter") { ev.preventDefault(); document.getElementById("ap-engage").click(); apInput.blur(); }
});

// Without telegraph positions in the model (the model scales) the telegraph orders
// revolutions at these fractions of the model's limits.
const TELEGRAPH = [
  ["FULL AHEAD", 1], ["HALF AHEAD", 0.65], ["SLOW AHEAD", 0.4], ["DEAD SLOW AHEAD", 0.2], ["STOP", 0],
  ["DEAD SLOW ASTERN", -0.2], ["SLOW ASTERN", -0.4], ["HALF ASTERN", -0.65], ["FULL ASTERN", -1],
];

function telegraphButton(name, rps, onClick) {
  const b = document.createElement("button");
  b.type = "button";
  b.className = `btn telegraph-step ${rps > 0 ? "ahead" : rps < 0 ? "astern" : "stop"}`;
  b.dataset.rps = String(round(rps, 4));
  b.innerHTML = `<span class="t-name"></span><span class="t-rps"></span>`;
  b.querySelector(".t-name").textContent = name;
  b.querySelector(".t-rps").textContent = `${fmt.fixed(rps, 2)} rps`;
  b.addEventListener("click", onClick);
  return b;
}

function buildTelegraph() {
  const box = document.getElementById("telegraph");
  box.textContent = "";
  const steps = Array.isArray(model.telegraph) ? model.telegraph : [];
  if (steps.length > 0) {
    // The ship's own engine telegraph: its positions and revolutions from the ship file.
    for (const step of steps) {
      const name = step.position.replace(/_/g, " ").toUpperCase();
      const b = telegraphButton(name, step.rps, () => orderTelegraph(step));
      b.dataset.telegraph = step.position;
      box.append(b);
    }
    return;
  }
  for (const [name, frac] of TELEGRAPH) {
    const rps = frac >= 0 ? frac * model.rps_max_ahead : frac * Math.abs(model.rps_max_astern);
    const b = telegraphButton(name, rps, () => orderRps(Number(b.dataset.rps)));
    box.append(b);
  }
}

// ---- display ---------------------------------------------------------------------------

const events = document.getElementById("events");
function addEvent(kind, text, level = "info", author) {
  fmt.logEvent(events, { time: fmt.simTime(own ? own.sim_time_s : sim ? sim.sim_time_s : NaN), kind, text, level, author });
}

let alertTimer = null;
function alertBox(text) {
  const box = document.getElementById("alert");
  box.textContent = text;
  box.hidden = false;
  clearTimeout(alertTimer);
  alertTimer = setTimeout(() => { box.hidden = true; }, 12000);
}

function showOrders() {
  const r = order.rudder !== null ? order.rudder : own ? own.rudder_order_deg : 0;
  if (document.activeElement !== slider) slider.value = String(Math.round(r));
  const rps = order.rps !== null ? order.rps : own ? own.rps_order : 0;
  let best = null;
  for (const b of document.querySelectorAll(".telegraph-step")) {
    const d = Math.abs(Number(b.dataset.rps) - rps);
    if (best === null || d < best.d) best = { b, d };
  }
  for (const b of document.querySelectorAll(".telegraph-step")) b.classList.toggle("active", best && b === best.b && best.d < 0.02);
}

function signed(v, d) {
  if (!Number.isFinite(v)) return "—";
  const s = v.toFixed(d);
  return Number(s) === 0 ? (0).toFixed(d) : (v > 0 ? "+" : "") + s;
}

function showState(s) {
  fmt.setText("heading", fmt.bearing(s.heading_deg));
  fmt.setText("rot", signed(s.r_degps * 60, 1));
  fmt.setText("stw", fmt.fixed(s.stw_kn, 1));
  fmt.setText("sog", fmt.fixed(s.sog_kn, 1));
  fmt.setText("cog", fmt.bearing(s.cog_deg));
  fmt.setText("drift", signed(s.drift_deg, 1));
  fmt.setText("wind-speed", fmt.fixed(s.apparent_wind_speed_mps, 1));
  fmt.setText("wind-angle", signed(s.apparent_wind_angle_deg, 0));
  fmt.setText("rudder", signed(s.rudder_deg, 1));
  fmt.setText("rudder-order", signed(s.rudder_order_deg, 1));
  fmt.setText("rps", signed(s.rps, 2));
  fmt.setText("rps-order", signed(s.rps_order, 2));
  fmt.setText("sim-time", fmt.simTime(s.sim_time_s));
  fmt.setText("position", `${fmt.lat(s.lat_deg)}  ${fmt.lon(s.lon_deg)}`);
  const rot = clamp((s.r_degps * 60) / 30, -1, 1);
  const bar = document.getElementById("rot-bar");
  bar.style.left = rot < 0 ? `${50 + rot * 50}%` : "50%";
  bar.style.width = `${Math.abs(rot) * 50}%`;
  bar.className = `bar-fill ${rot < 0 ? "port" : "stbd"}`;
  const ap = document.getElementById("autopilot");
  if (s.autopilot && s.autopilot.engaged) {
    ap.textContent = `HOLD ${fmt.bearing(s.autopilot.heading_deg)}°`;
    ap.className = "badge on";
  } else {
    ap.textContent = "OFF";
    ap.className = "badge";
  }
  const frozen = s.status === "frozen";
  document.body.classList.toggle("frozen", frozen);
  drawRudder(s);
  showOrders();
}

function drawRudder(s) {
  const c = document.getElementById("rudder-gauge");
  const ctx = c.getContext("2d");
  const w = c.width, h = c.height;
  ctx.clearRect(0, 0, w, h);
  const cx = w / 2, cy = 12, r = h - 24;
  const max = model.max_rudder_deg;
  const ang = (deg) => Math.PI / 2 - (deg / max) * (Math.PI / 3);
  ctx.lineWidth = 10;
  ctx.strokeStyle = "rgba(229,57,53,0.35)";
  ctx.beginPath(); ctx.arc(cx, cy, r, ang(0), ang(-max)); ctx.stroke();
  ctx.strokeStyle = "rgba(67,160,71,0.35)";
  ctx.beginPath(); ctx.arc(cx, cy, r, ang(max), ang(0)); ctx.stroke();
  ctx.lineWidth = 1;
  ctx.strokeStyle = "#7f93a3";
  ctx.fillStyle = "#7f93a3";
  ctx.font = "11px ui-monospace, monospace";
  ctx.textAlign = "center";
  for (let d = -max; d <= max + 0.01; d += 5) {
    const a = ang(d);
    const major = Math.round(d) % 10 === 0;
    ctx.beginPath();
    ctx.moveTo(cx + Math.cos(a) * (r - (major ? 14 : 8)), cy + Math.sin(a) * (r - (major ? 14 : 8)));
    ctx.lineTo(cx + Math.cos(a) * (r + 5), cy + Math.sin(a) * (r + 5));
    ctx.stroke();
    if (major) ctx.fillText(String(Math.abs(Math.round(d))), cx + Math.cos(a) * (r - 24), cy + Math.sin(a) * (r - 24) + 4);
  }
  const needle = (deg, colour, width, len) => {
    const a = ang(clamp(deg, -max, max));
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.beginPath();
    ctx.moveTo(cx, cy);
    ctx.lineTo(cx + Math.cos(a) * len, cy + Math.sin(a) * len);
    ctx.stroke();
  };
  needle(s.rudder_order_deg, "#ffb300", 2, r + 4);
  needle(s.rudder_deg, "#e8f1f2", 5, r - 6);
  ctx.fillStyle = "#e8f1f2";
  ctx.beginPath(); ctx.arc(cx, cy, 6, 0, 2 * Math.PI); ctx.fill();
  ctx.fillStyle = "#e57373"; ctx.textAlign = "left"; ctx.fillText("PORT", 6, 14);
  ctx.fillStyle = "#81c784"; ctx.textAlign = "right"; ctx.fillText("STBD", w - 6, 14);
}

function showSim(s) {
  sim = s;
  const badge = document.getElementById("run-state");
  badge.textContent = s.paused ? "PAUSED" : `RUNNING ${+s.time_scale.toFixed(2)}×`;
  badge.className = `badge ${s.paused ? "paused" : "on"}`;
  if (!own) fmt.setText("sim-time", fmt.simTime(s.sim_time_s));
}

// ---- plan view ---------------------------------------------------------------------------

const RINGS = { 0.5: 0.1, 1: 0.25, 3: 0.5, 6: 1, 12: 2 };
let rangeNm = Number(localStorage.getItem("wheelhouse.bridge.range")) || 3;
const plan = document.getElementById("plan");
const view = new chart.View(0, 0, 10);

for (const b of document.querySelectorAll("#ranges [data-range]")) {
  b.addEventListener("click", () => {
    rangeNm = Number(b.dataset.range);
    localStorage.setItem("wheelhouse.bridge.range", String(rangeNm));
    markRange();
  });
}
function markRange() {
  for (const b of document.querySelectorAll("#ranges [data-range]")) b.classList.toggle("active", Number(b.dataset.range) === rangeNm);
}

function simNow() {
  // Sim seconds elapsed since `at` (wall ms), from the clock the instructor set.
  if (!sim || sim.paused) return 0;
  return sim.time_scale;
}

function drawPlan() {
  const ctx = chart.fitCanvas(plan, view);
  chart.clear(ctx, view);
  const radiusPx = Math.min(view.width, view.height) / 2 - 8;
  view.mPerPx = (rangeNm * chart.M_PER_NM) / radiusPx;
  if (own) {
    const dt = ((performance.now() - ownAt) / 1000) * simNow();
    const [la, lo] = chart.deadReckon(own.lat_deg, own.lon_deg, own.cog_deg, own.sog_kn, Math.min(dt, 2));
    view.lat = la;
    view.lon = lo;
  }
  chart.drawChart(ctx, view, seaChart, model.draught_m || 0);
  chart.drawGrid(ctx, view);
  const cx = view.width / 2, cy = view.height / 2;
  chart.drawRings(ctx, view, cx, cy, RINGS[rangeNm] || rangeNm / 6, Math.round(rangeNm / (RINGS[rangeNm] || rangeNm / 6)));
  if (own) chart.drawTrack(ctx, view, track, chart.COLOURS.ownTrack);
  const fleetDt = ((performance.now() - fleet.at) / 1000) * simNow();
  for (const [id, la0, lo0, hdg, sog] of fleet.ships) {
    if (id === shipId) continue;
    const [la, lo] = chart.deadReckon(la0, lo0, hdg, sog, Math.min(fleetDt, 3));
    const [x, y] = view.toScreen(la, lo);
    if (x < -50 || y < -50 || x > view.width + 50 || y > view.height + 50) continue;
    const m = models.get(id);
    const lenPx = m ? m.length_m / view.mPerPx : 0;
    if (lenPx >= 14) chart.drawHull(ctx, x, y, hdg, lenPx, m.beam_m / view.mPerPx, chart.COLOURS.other, "rgba(77,208,225,0.12)");
    else chart.drawSymbol(ctx, x, y, hdg, chart.COLOURS.other);
    chart.drawHeadingLine(ctx, x, y, hdg, Math.max(lenPx / 2 + 30, 30), chart.COLOURS.other);
    chart.drawLabel(ctx, x, y, id, chart.COLOURS.other);
  }
  if (own) {
    const lenPx = model.length_m / view.mPerPx;
    const hdg = own.heading_deg;
    chart.drawHeadingLine(ctx, cx, cy, hdg, Math.max(view.width, view.height), "rgba(255,202,40,0.55)");
    // The course-over-ground vector: where the ship is in three minutes.
    const vec = (own.sog_kn * chart.M_PER_NM * 3) / 60 / view.mPerPx;
    chart.drawHeadingLine(ctx, cx, cy, own.cog_deg, vec, chart.COLOURS.own, true);
    if (lenPx >= 8) chart.drawHull(ctx, cx, cy, hdg, lenPx, model.beam_m / view.mPerPx, chart.COLOURS.own, "rgba(255,202,40,0.18)");
    else chart.drawSymbol(ctx, cx, cy, hdg, chart.COLOURS.own, 9);
  } else {
    ctx.fillStyle = chart.COLOURS.text;
    ctx.font = "14px ui-monospace, monospace";
    ctx.textAlign = "center";
    ctx.fillText(`waiting for ${shipId}…`, cx, cy);
  }
  chart.drawScaleBar(ctx, view);
  requestAnimationFrame(drawPlan);
}

// ---- live data ---------------------------------------------------------------------------

function onStates(states) {
  const s = states.find((x) => x.id === shipId);
  if (!s) return;
  if (!own) {
    const m = models.get(shipId) || [...models.values()].find((x) => x.id === s.model);
    fmt.setText("ship-model", s.model);
  }
  own = s;
  ownAt = performance.now();
  if (performance.now() - order.keyAt > RESYNC_MS) {
    order.rudder = null;
    order.rps = null;
  }
  const last = track[track.length - 1];
  if (!last || Math.abs(last[0] - s.lat_deg) + Math.abs(last[1] - s.lon_deg) > 1e-5) {
    track.push([s.lat_deg, s.lon_deg]);
    if (track.length > 2000) track.shift();
  }
  const m = modelInfo.get(s.model);
  if (m) Object.assign(model, m);
  showState(s);
}

const modelInfo = new Map();

// The session's chart (issue 21): loaded at start and on every `chart` event.
let seaChart = null;
async function reloadChart() { seaChart = await chart.loadChart(api); }

function onEvent(e) {
  if (e.kind === "chart" && e.source !== "ship") reloadChart();
  if (e.source === "ship") {
    const level = ["order_rejected", "frozen", "grounded", "collision"].includes(e.kind) ? "alarm" : "info";
    addEvent(e.kind, e.message, level);
    if (level === "alarm") alertBox(`${e.kind.replace("_", " ")}: ${e.message}`);
  } else {
    const d = e.detail || {};
    const mine = d.id === shipId || d.ship === shipId;
    const general = ["pause", "resume", "time_scale", "tick_hz", "environment"].includes(e.kind);
    if (mine || general) addEvent(e.kind, fmt.describeSession(e), "info", e.author);
  }
}

// The sounder: the chart's depth under the ship and the under-keel clearance (depth −
// draught − squat, as groundings count it), once a second. The clearance turns red below
// a tenth of the draught, a common harbour-approach minimum.
const UKC_ALARM_FRACTION = 0.1;
async function pollDepth() {
  try {
    const d = await api("GET", `/api/v1/ships/${encodeURIComponent(shipId)}/depth`);
    const depth = d.depth_m ?? null;
    fmt.setText("depth", depth !== null ? fmt.fixed(depth, 1) : d.sounding === "land" ? "LAND" : "—");
    fmt.setText("ukc", d.ukc_m != null ? fmt.fixed(d.ukc_m, 1) : "—");
    const low = d.ukc_m != null && d.ukc_m < UKC_ALARM_FRACTION * d.draught_m;
    document.getElementById("ukc-readout").classList.toggle("alarm", low || d.sounding === "land");
  } catch { /* no such ship yet, or the link is down: the stream says so */ }
  setTimeout(pollDepth, 1000);
}

function link(state) {
  const b = document.getElementById("link-state");
  b.textContent = state === "live" ? "LIVE" : state.toUpperCase();
  b.className = `badge ${state === "live" ? "on" : "alarm"}`;
  if (state === "unauthorized") location.reload();
}

async function main() {
  markRange();
  buildTelegraph();
  requestAnimationFrame(drawPlan);
  await signIn();
  try {
    for (const m of await api("GET", "/api/v1/models")) modelInfo.set(m.id, m);
  } catch (e) { /* the defaults stay */ }
  try {
    const ships = await api("GET", "/api/v1/ships");
    for (const s of ships) { const m = modelInfo.get(s.model); if (m) models.set(s.id, m); }
    if (!ships.some((s) => s.id === shipId)) alertBox(`There is no ship "${shipId}" in this session (yet).`);
  } catch (e) { /* the stream tells */ }
  await reloadChart();
  const first = own && modelInfo.get(own.model);
  if (first) { Object.assign(model, { telegraph: [] }, first); buildTelegraph(); }
  slider.min = String(-model.max_rudder_deg);
  slider.max = String(model.max_rudder_deg);
  let builtFor = null;
  pollDepth();
  openStream(`ships=${encodeURIComponent(shipId)}&summary=1`, {
    state: (states) => {
      onStates(states);
      if (own && builtFor !== own.model && modelInfo.get(own.model)) {
        builtFor = own.model;
        Object.assign(model, { telegraph: [] }, modelInfo.get(own.model));
        slider.min = String(-model.max_rudder_deg);
        slider.max = String(model.max_rudder_deg);
        buildTelegraph();
      }
    },
    sim: showSim,
    fleet: (f) => { fleet = { ships: f.ships, at: performance.now(), sim_time_s: f.sim_time_s }; },
    event: onEvent,
    lagged: (l) => addEvent("lagged", `${l.skipped_events} events skipped`, "warn"),
    link,
  });
}

main();
