// Drawing on a <canvas>: a north-up local projection around a centre point, a
// latitude/longitude grid with labels, a scale bar in nautical miles, range rings, ships
// as outlines to scale when close and as symbols when far, heading lines and tracks.
// Works with no chart data at all; everything is drawn from the ships' own positions.

/** Metres in one degree of latitude (60 nautical miles). */
export const M_PER_DEG_LAT = 1852 * 60;
export const M_PER_NM = 1852;

export const COLOURS = {
  sea: "#061019",
  grid: "rgba(120, 160, 190, 0.16)",
  gridLabel: "rgba(150, 185, 210, 0.65)",
  ring: "rgba(79, 195, 247, 0.28)",
  ringLabel: "rgba(79, 195, 247, 0.7)",
  own: "#ffca28",
  other: "#4dd0e1",
  selected: "#ffffff",
  frozen: "#ef5350",
  track: "rgba(77, 208, 225, 0.35)",
  ownTrack: "rgba(255, 202, 40, 0.45)",
  text: "#cfe3ee",
  scale: "#cfe3ee",
};

/** A north-up view: centre, metres per CSS pixel, and the canvas's CSS size. */
export class View {
  constructor(lat, lon, mPerPx) {
    this.lat = lat;
    this.lon = lon;
    this.mPerPx = mPerPx;
    this.width = 1;
    this.height = 1;
  }
  get mPerDegLon() {
    return M_PER_DEG_LAT * Math.cos((this.lat * Math.PI) / 180);
  }
  toScreen(lat, lon) {
    return [
      this.width / 2 + ((lon - this.lon) * this.mPerDegLon) / this.mPerPx,
      this.height / 2 - ((lat - this.lat) * M_PER_DEG_LAT) / this.mPerPx,
    ];
  }
  toGeo(x, y) {
    return [
      this.lat - ((y - this.height / 2) * this.mPerPx) / M_PER_DEG_LAT,
      this.lon + ((x - this.width / 2) * this.mPerPx) / this.mPerDegLon,
    ];
  }
}

/** Keeps the canvas's pixel size in step with its CSS size; returns the 2D context. */
export function fitCanvas(canvas, view) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth));
  const h = Math.max(1, Math.round(canvas.clientHeight));
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
  }
  view.width = w;
  view.height = h;
  const ctx = canvas.getContext("2d");
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  return ctx;
}

export function clear(ctx, view) {
  ctx.fillStyle = COLOURS.sea;
  ctx.fillRect(0, 0, view.width, view.height);
}

const GRID_MINUTES = [0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 1200];

function minuteLabel(deg, isLat) {
  const hemi = isLat ? (deg < 0 ? "S" : "N") : deg < 0 ? "W" : "E";
  const a = Math.abs(deg) + 1e-9;
  const d = Math.floor(a);
  const m = (a - d) * 60;
  const digits = m % 1 < 0.001 || m % 1 > 0.999 ? 0 : m % 0.1 < 0.001 ? 1 : 2;
  return `${d}°${m.toFixed(digits).padStart(digits ? 3 + digits : 2, "0")}′${hemi}`;
}

/** The latitude/longitude grid, labelled along the left and bottom edges. */
export function drawGrid(ctx, view) {
  const pxPerMinLat = M_PER_NM / view.mPerPx;
  const step = (GRID_MINUTES.find((m) => m * pxPerMinLat >= 110) || 1200) / 60;
  const [latTop, lonLeft] = view.toGeo(0, 0);
  const [latBottom, lonRight] = view.toGeo(view.width, view.height);
  ctx.save();
  ctx.strokeStyle = COLOURS.grid;
  ctx.lineWidth = 1;
  ctx.fillStyle = COLOURS.gridLabel;
  ctx.font = "11px ui-monospace, 'DejaVu Sans Mono', monospace";
  ctx.beginPath();
  for (let la = Math.ceil(latBottom / step) * step; la <= latTop; la += step) {
    const y = Math.round(view.toScreen(la, view.lon)[1]) + 0.5;
    ctx.moveTo(0, y);
    ctx.lineTo(view.width, y);
  }
  for (let lo = Math.ceil(lonLeft / step) * step; lo <= lonRight; lo += step) {
    const x = Math.round(view.toScreen(view.lat, lo)[0]) + 0.5;
    ctx.moveTo(x, 0);
    ctx.lineTo(x, view.height);
  }
  ctx.stroke();
  ctx.textBaseline = "bottom";
  for (let la = Math.ceil(latBottom / step) * step; la <= latTop; la += step) {
    const y = view.toScreen(la, view.lon)[1];
    ctx.fillText(minuteLabel(la, true), 4, y - 2);
  }
  ctx.textBaseline = "alphabetic";
  for (let lo = Math.ceil(lonLeft / step) * step; lo <= lonRight; lo += step) {
    const x = view.toScreen(view.lat, lo)[0];
    ctx.fillText(minuteLabel(lo, false), x + 3, view.height - 4);
  }
  ctx.restore();
}

const SCALE_NM = [0.01, 0.02, 0.05, 0.1, 0.2, 0.25, 0.5, 1, 2, 5, 10, 20, 50, 100, 200];

/** A scale bar in nautical miles (cables below a mile), bottom right. */
export function drawScaleBar(ctx, view) {
  const maxPx = Math.min(180, view.width * 0.3);
  const nm = [...SCALE_NM].reverse().find((n) => (n * M_PER_NM) / view.mPerPx <= maxPx) || 0.01;
  const px = (nm * M_PER_NM) / view.mPerPx;
  const x1 = view.width - 16;
  const x0 = x1 - px;
  const y = view.height - 26;
  ctx.save();
  ctx.strokeStyle = COLOURS.scale;
  ctx.fillStyle = COLOURS.scale;
  ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.moveTo(x0, y - 5);
  ctx.lineTo(x0, y);
  ctx.lineTo(x1, y);
  ctx.lineTo(x1, y - 5);
  ctx.moveTo((x0 + x1) / 2, y - 3);
  ctx.lineTo((x0 + x1) / 2, y);
  ctx.stroke();
  ctx.font = "12px ui-monospace, 'DejaVu Sans Mono', monospace";
  ctx.textAlign = "center";
  const label = nm < 1 ? `${+(nm * 10).toFixed(2)} cbl` : `${nm} NM`;
  ctx.fillText(label, (x0 + x1) / 2, y - 8);
  ctx.restore();
}

/** Range rings around (x, y) every `stepNm`, labelled on the north side. */
export function drawRings(ctx, view, x, y, stepNm, count) {
  ctx.save();
  ctx.strokeStyle = COLOURS.ring;
  ctx.fillStyle = COLOURS.ringLabel;
  ctx.setLineDash([4, 6]);
  ctx.font = "11px ui-monospace, 'DejaVu Sans Mono', monospace";
  ctx.textAlign = "left";
  for (let i = 1; i <= count; i++) {
    const r = (i * stepNm * M_PER_NM) / view.mPerPx;
    ctx.beginPath();
    ctx.arc(x, y, r, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.fillText(`${+(i * stepNm).toFixed(2)}`, x + 3, y - r - 3);
  }
  ctx.restore();
}

/** A hull outline, bow at +length/2, drawn to scale (pixels). */
export function drawHull(ctx, x, y, headingDeg, lengthPx, beamPx, colour, fill) {
  const L = lengthPx / 2;
  const B = beamPx / 2;
  const bow = Math.min(beamPx * 1.2, lengthPx * 0.3);
  ctx.save();
  ctx.translate(x, y);
  ctx.rotate((headingDeg * Math.PI) / 180);
  ctx.beginPath();
  ctx.moveTo(0, -L);
  ctx.quadraticCurveTo(B, -L + bow * 0.35, B, -L + bow);
  ctx.lineTo(B, L - B * 0.4);
  ctx.quadraticCurveTo(B, L, B * 0.55, L);
  ctx.lineTo(-B * 0.55, L);
  ctx.quadraticCurveTo(-B, L, -B, L - B * 0.4);
  ctx.lineTo(-B, -L + bow);
  ctx.quadraticCurveTo(-B, -L + bow * 0.35, 0, -L);
  ctx.closePath();
  ctx.fillStyle = fill;
  ctx.fill();
  ctx.strokeStyle = colour;
  ctx.lineWidth = 1.5;
  ctx.stroke();
  ctx.restore();
}

/** A ship symbol (a small arrowhead) for scales where the hull would be a dot. */
export function drawSymbol(ctx, x, y, headingDeg, colour, size = 7) {
  ctx.save();
  ctx.translate(x, y);
  ctx.rotate((headingDeg * Math.PI) / 180);
  ctx.beginPath();
  ctx.moveTo(0, -size);
  ctx.lineTo(size * 0.62, size * 0.75);
  ctx.lineTo(0, size * 0.35);
  ctx.lineTo(-size * 0.62, size * 0.75);
  ctx.closePath();
  ctx.fillStyle = colour;
  ctx.fill();
  ctx.restore();
}

/** The heading line from (x, y), `lengthPx` long. */
export function drawHeadingLine(ctx, x, y, headingDeg, lengthPx, colour, dashed = false) {
  const a = (headingDeg * Math.PI) / 180;
  ctx.save();
  ctx.strokeStyle = colour;
  ctx.lineWidth = 1.2;
  if (dashed) ctx.setLineDash([5, 4]);
  ctx.beginPath();
  ctx.moveTo(x, y);
  ctx.lineTo(x + Math.sin(a) * lengthPx, y - Math.cos(a) * lengthPx);
  ctx.stroke();
  ctx.restore();
}

export function drawLabel(ctx, x, y, text, colour) {
  ctx.save();
  ctx.font = "12px ui-monospace, 'DejaVu Sans Mono', monospace";
  ctx.fillStyle = colour;
  ctx.textBaseline = "middle";
  ctx.fillText(text, x + 10, y - 10);
  ctx.restore();
}

/** A polyline of [lat, lon] points. */
export function drawTrack(ctx, view, points, colour) {
  if (points.length < 2) return;
  ctx.save();
  ctx.strokeStyle = colour;
  ctx.lineWidth = 1;
  ctx.beginPath();
  points.forEach(([la, lo], i) => {
    const [x, y] = view.toScreen(la, lo);
    if (i === 0) ctx.moveTo(x, y);
    else ctx.lineTo(x, y);
  });
  ctx.stroke();
  ctx.restore();
}

/** Where a ship is `dtSim` seconds later at `sogKn` on `headingDeg` (dead reckoning). */
export function deadReckon(lat, lon, headingDeg, sogKn, dtSim) {
  const d = sogKn * (M_PER_NM / 3600) * dtSim;
  const a = (headingDeg * Math.PI) / 180;
  return [
    lat + (d * Math.cos(a)) / M_PER_DEG_LAT,
    lon + (d * Math.sin(a)) / (M_PER_DEG_LAT * Math.cos((lat * Math.PI) / 180)),
  ];
}

// ---- the session's chart (issue 21) ----------------------------------------------------------

export const CHART_COLOURS = {
  land: "#3a3326",
  landEdge: "#8d7b55",
  shoal: "rgba(79, 195, 247, 0.10)",
  depthEdge: "rgba(79, 195, 247, 0.35)",
  bank: "rgba(255, 167, 38, 0.8)",
  sounding: "rgba(150, 185, 210, 0.8)",
};

/**
 * Loads `GET /api/v1/chart` with `api` (the pages' fetch helper): the GeoJSON, or null
 * when the session has no chart (404).
 */
export async function loadChart(api) {
  try {
    return await api("GET", "/api/v1/chart");
  } catch (e) {
    return null;
  }
}

function tracePolygons(ctx, view, geometry) {
  const polys = geometry.type === "Polygon" ? [geometry.coordinates] : geometry.coordinates;
  for (const rings of polys) {
    for (const ring of rings) {
      ring.forEach(([lon, lat], i) => {
        const [x, y] = view.toScreen(lat, lon);
        if (i === 0) ctx.moveTo(x, y);
        else ctx.lineTo(x, y);
      });
      ctx.closePath();
    }
  }
}

/**
 * Draws a chart (GeoJSON with `kind` land / depth_area / sounding / bank) under the
 * ships: depth areas shallower than `draughtM` shaded, land filled, banks dashed,
 * soundings as figures.
 */
export function drawChart(ctx, view, geojson, draughtM = 0) {
  if (!geojson || !Array.isArray(geojson.features)) return;
  const tide = Number(geojson.tide_m) || 0;
  ctx.save();
  ctx.lineWidth = 1;
  for (const f of geojson.features) {
    const p = f.properties || {};
    const g = f.geometry || {};
    if (p.kind !== "depth_area" || !(g.type === "Polygon" || g.type === "MultiPolygon")) continue;
    ctx.beginPath();
    tracePolygons(ctx, view, g);
    if (p.depth_m + tide < draughtM + 2) {
      ctx.fillStyle = CHART_COLOURS.shoal;
      ctx.fill("evenodd");
    }
    ctx.strokeStyle = CHART_COLOURS.depthEdge;
    ctx.stroke();
  }
  ctx.beginPath();
  for (const f of geojson.features) {
    const g = f.geometry || {};
    if ((f.properties || {}).kind === "land" && (g.type === "Polygon" || g.type === "MultiPolygon")) tracePolygons(ctx, view, g);
  }
  ctx.fillStyle = CHART_COLOURS.land;
  ctx.fill("evenodd");
  ctx.strokeStyle = CHART_COLOURS.landEdge;
  ctx.stroke();
  ctx.setLineDash([6, 4]);
  ctx.strokeStyle = CHART_COLOURS.bank;
  for (const f of geojson.features) {
    const g = f.geometry || {};
    if ((f.properties || {}).kind !== "bank") continue;
    ctx.beginPath();
    if (g.type === "LineString") {
      g.coordinates.forEach(([lon, lat], i) => {
        const [x, y] = view.toScreen(lat, lon);
        if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
      });
    } else if (g.type === "Polygon") tracePolygons(ctx, view, g);
    ctx.stroke();
  }
  ctx.setLineDash([]);
  ctx.fillStyle = CHART_COLOURS.sounding;
  ctx.font = "10px ui-monospace, monospace";
  ctx.textAlign = "center";
  for (const f of geojson.features) {
    const g = f.geometry || {};
    if ((f.properties || {}).kind !== "sounding" || g.type !== "Point") continue;
    const [x, y] = view.toScreen(g.coordinates[1], g.coordinates[0]);
    ctx.fillText(String(Math.round((f.properties.depth_m + tide) * 10) / 10), x, y);
  }
  ctx.restore();
}
