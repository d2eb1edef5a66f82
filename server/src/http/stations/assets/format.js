// Number formatting for the consoles: fixed widths so digits do not jump, degrees of
// arc as a navigator writes them, sim time as hh:mm:ss.

export function fixed(value, digits, width = 0) {
  if (value === null || value === undefined || !Number.isFinite(value)) return "—";
  let s = value.toFixed(digits);
  if (s === "-0" || /^-0\.0*$/.test(s)) s = s.slice(1);
  return width ? s.padStart(width, " ") : s;
}

/** A signed value with its side: "12.0 S" (starboard), "5.0 P" (port), "0.0". */
export function sided(value, digits) {
  if (!Number.isFinite(value)) return "—";
  const s = Math.abs(value).toFixed(digits);
  if (Number(s) === 0) return s;
  return `${s} ${value > 0 ? "S" : "P"}`;
}

/** A bearing 000.0 to 359.9. */
export function bearing(value) {
  if (!Number.isFinite(value)) return "---.-";
  let v = ((value % 360) + 360) % 360;
  if (v >= 359.95) v = 0;
  return v.toFixed(1).padStart(5, "0");
}

export function simTime(seconds) {
  if (!Number.isFinite(seconds)) return "--:--:--";
  const s = Math.max(0, Math.floor(seconds));
  const h = Math.floor(s / 3600);
  const m = Math.floor((s % 3600) / 60);
  const sec = s % 60;
  return `${String(h).padStart(2, "0")}:${String(m).padStart(2, "0")}:${String(sec).padStart(2, "0")}`;
}

/** 35°24.123′N */
export function lat(deg, minuteDigits = 3) {
  return dm(deg, minuteDigits, "N", "S", 2);
}

export function lon(deg, minuteDigits = 3) {
  return dm(deg, minuteDigits, "E", "W", 3);
}

function dm(deg, minuteDigits, pos, neg, width) {
  if (!Number.isFinite(deg)) return "—";
  const a = Math.abs(deg);
  let d = Math.floor(a);
  let m = (a - d) * 60;
  if (Number(m.toFixed(minuteDigits)) >= 60) { d += 1; m = 0; }
  return `${String(d).padStart(width, "0")}°${m.toFixed(minuteDigits).padStart(minuteDigits + 3, "0")}′${deg < 0 ? neg : pos}`;
}

/** Sets an element's text only when it changed (no needless layout). */
export function setText(id, text) {
  const el = typeof id === "string" ? document.getElementById(id) : id;
  if (el && el.textContent !== text) el.textContent = text;
}

/** An entry of an events list: time, kind, message; newest first, at most `keep`. */
export function logEvent(list, { time, kind, text, level = "info", author }, keep = 200) {
  const li = document.createElement("li");
  li.className = `ev ev-${level}`;
  const t = document.createElement("span");
  t.className = "ev-time";
  t.textContent = time;
  const k = document.createElement("span");
  k.className = "ev-kind";
  k.textContent = kind;
  const m = document.createElement("span");
  m.className = "ev-text";
  m.textContent = text;
  li.append(t, k, m);
  if (author) {
    const a = document.createElement("span");
    a.className = "ev-author";
    a.textContent = author;
    li.append(a);
  }
  list.prepend(li);
  while (list.children.length > keep) list.lastChild.remove();
}

/** A session event's `detail` in words, as an instructor or a bridge reads it in a log. */
export function describeSession(e) {
  const d = e.detail || {};
  const p = d.place || {};
  switch (e.kind) {
    case "pause": return "session paused";
    case "resume": return "session resumed";
    case "time_scale": return `time scale ${d.time_scale ?? "?"}×`;
    case "environment":
      return `wind ${fixed(d.wind_speed_mps, 1)} m/s from ${bearing(d.wind_from_deg)}°, current ${fixed(d.current_speed_mps, 1)} m/s toward ${bearing(d.current_toward_deg)}°`;
    case "place_ship": {
      const parts = [];
      if (Number.isFinite(p.lat_deg) && Number.isFinite(p.lon_deg)) parts.push(`at ${lat(p.lat_deg)} ${lon(p.lon_deg)}`);
      if (Number.isFinite(p.heading_deg)) parts.push(`heading ${bearing(p.heading_deg)}°`);
      if (Number.isFinite(p.speed_mps)) parts.push(`${fixed(p.speed_mps / 0.514444, 1)} kn`);
      if (Number.isFinite(p.rps)) parts.push(`${fixed(p.rps, 2)} rps`);
      return `${d.id} placed${parts.length ? ` ${parts.join(", ")}` : ""}`;
    }
    case "autopilot":
      return `${d.id}: heading hold ${bearing(d.heading_deg)}°${Number.isFinite(d.rps) ? `, ${fixed(d.rps, 2)} rps` : ""}`;
    case "create_ship": return `${d.id} (${d.model ?? "?"}) entered the session`;
    case "remove_ship": return `${d.id} removed from the session`;
    case "manoeuvre_started": return `${d.ship}: ${(d.spec && d.spec.kind) || ""} manoeuvre ${d.manoeuvre} started`;
    case "manoeuvre_cancelled": return `${d.ship}: manoeuvre ${d.manoeuvre} cancelled`;
    case "chart":
      return `chart ${d.name ? `"${d.name}" ` : ""}in force: ${d.land ?? 0} land, ${d.depth_areas ?? 0} depth areas, ${d.soundings ?? 0} soundings`;
    default: return JSON.stringify(d).slice(0, 200);
  }
}
