// The start page (/): the session's ships, which bridge steers which, a link to each
// station, and the sign-in step when the server has tokens.

import { api, openStream, signIn } from "/assets/api.js";
import * as fmt from "/assets/format.js";

const ROWS = 200;
let owners = new Map();
const modelOf = new Map();

/** `ships`: [id, lat, lon, heading, sog] entries of the fleet summary. */
function render(ships) {
  const body = document.querySelector("#ships tbody");
  body.textContent = "";
  for (const [id, , , heading, sog] of ships.slice(0, ROWS)) {
    const tr = body.insertRow();
    const bridge = document.createElement("a");
    bridge.href = `/bridge/${encodeURIComponent(id)}`;
    bridge.className = "btn small primary";
    bridge.textContent = "BRIDGE ▸";
    const cells = [id, modelOf.get(id) || "", (owners.get(id) || []).join(", ") || "—", fmt.bearing(heading), fmt.fixed(sog, 1)];
    cells.forEach((text, i) => {
      const td = tr.insertCell();
      td.textContent = text;
      if (i >= 3) td.className = "num";
      if (i === 0) td.className = "ship-cell";
    });
    tr.insertCell().append(bridge);
  }
  fmt.setText("ships-note", ships.length === 0 ? "No ships yet: the instructor creates them from the instructor console." : ships.length > ROWS ? `${ROWS} of ${ships.length} ships shown.` : "");
}

function showSim(s) {
  const badge = document.getElementById("run-state");
  badge.textContent = s.paused ? "PAUSED" : "RUNNING";
  badge.className = `badge ${s.paused ? "paused" : "on"}`;
  fmt.setText("scale", `${+s.time_scale.toFixed(2)}×`);
  fmt.setText("sim-time", fmt.simTime(s.sim_time_s));
}

async function main() {
  await signIn();
  try {
    const info = await api("GET", "/api/v1/stations");
    owners = new Map();
    for (const b of info.bridges) for (const id of b.ships) owners.set(id, [...(owners.get(id) || []), b.name]);
  } catch { /* the table shows no owners */ }
  const states = await api("GET", "/api/v1/ships").catch(() => []);
  for (const s of states) modelOf.set(s.id, s.model);
  render(states.map((s) => [s.id, s.lat_deg, s.lon_deg, s.heading_deg, s.sog_kn]));
  openStream("summary=1", {
    fleet: (f) => { render(f.ships); fmt.setText("sim-time", fmt.simTime(f.sim_time_s)); },
    sim: showSim,
    link: (s) => { if (s === "unauthorized") location.reload(); },
  });
}

main();
