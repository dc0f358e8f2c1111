// The live map of `ascent watch --http` (docs/LIVE.md, "The live map"): a canvas in Web
// Mercator, readable with no tiles at all (range rings, the runway, every aircraft, its trail and
// its forecast modes, the alerts), tiles under it when `--tiles` names a server. Updates arrive
// as Server-Sent Events on /events (src/output/map_feed.rs says what each holds).
//
// The contract the tests read: <body data-status> is "connecting", then "live" once an update is
// drawn ("stale" after three missed updates, "disconnected" while the stream is down);
// data-aircraft and data-alerts are the counts drawn, data-time the update's feed time.
"use strict";

const canvas = document.getElementById("map");
const ctx = canvas.getContext("2d");
const body = document.body;
const TIER_COLOUR = { none: "#e0e6ec", advisory: "#4fc3f7", caution: "#ffb300", warning: "#ff5252" };
const TIER_RANK = { none: 0, advisory: 1, caution: 2, warning: 3 };
const MODE_COLOURS = ["#80cbc4", "#b39ddb", "#f48fb1", "#ffcc80", "#a5d6a7"];
const NM_M = 1852;
const TRAIL_S = 180; // seconds of trail kept per aircraft
const MAX_TILES = 400; // tile images kept

let latest = null; // the last update drawn
let view = null; // { lat, lon, zoom }
const trails = new Map(); // id -> [[time_s, lat, lon], ...]
const tiles = new Map(); // url -> Image
let lastUpdateAt = 0;
let drawQueued = false;

function setStatus(s) {
  body.dataset.status = s;
  const el = document.getElementById("state");
  el.textContent = s;
  el.className = s;
}

// Web Mercator: world pixels at fractional zoom z.
function world(lat, lon, z) {
  const scale = 256 * Math.pow(2, z);
  const phi = (Math.max(-85.05, Math.min(85.05, lat)) * Math.PI) / 180;
  return [((lon + 180) / 360) * scale,
    ((1 - Math.log(Math.tan(phi) + 1 / Math.cos(phi)) / Math.PI) / 2) * scale];
}

function metresPerPixel(lat, z) {
  return (156543.03392 * Math.cos((lat * Math.PI) / 180)) / Math.pow(2, z);
}

function screen(lat, lon) {
  const c = world(view.lat, view.lon, view.zoom);
  const p = world(lat, lon, view.zoom);
  return [p[0] - c[0] + canvas.width / 2, p[1] - c[1] + canvas.height / 2];
}

function fitView(field) {
  const r = Math.min(5 * NM_M, field.radius_km * 1000) * 1.1; // the pattern and what joins it
  const px = Math.max(200, Math.min(canvas.width, canvas.height) / 2);
  const z = Math.log2((156543.03392 * Math.cos((field.lat * Math.PI) / 180) * px) / r);
  view = { lat: field.lat, lon: field.lon, zoom: Math.max(3, Math.min(17, z)) };
}

function resize() {
  const dpr = window.devicePixelRatio || 1;
  canvas.width = Math.round(window.innerWidth * dpr);
  canvas.height = Math.round(window.innerHeight * dpr);
  queueDraw();
}

function queueDraw() {
  if (!drawQueued) {
    drawQueued = true;
    requestAnimationFrame(() => {
      drawQueued = false;
      draw();
    });
  }
}

function drawTiles(template) {
  const z = Math.max(0, Math.min(19, Math.round(view.zoom)));
  const k = Math.pow(2, view.zoom - z);
  const size = 256 * k;
  const c = world(view.lat, view.lon, view.zoom);
  const left = c[0] - canvas.width / 2;
  const top = c[1] - canvas.height / 2;
  const n = Math.pow(2, z);
  for (let ty = Math.floor(top / size); ty <= Math.floor((top + canvas.height) / size); ty++) {
    if (ty < 0 || ty >= n) continue;
    for (let tx = Math.floor(left / size); tx <= Math.floor((left + canvas.width) / size); tx++) {
      const wx = ((tx % n) + n) % n;
      const url = template.replace("{z}", z).replace("{x}", wx).replace("{y}", ty);
      let img = tiles.get(url);
      if (!img) {
        if (tiles.size >= MAX_TILES) tiles.delete(tiles.keys().next().value);
        img = new Image();
        img.onload = queueDraw;
        img.src = url;
        tiles.set(url, img);
      }
      if (img.complete && img.naturalWidth > 0) {
        ctx.drawImage(img, tx * size - left, ty * size - top, size, size);
      }
    }
  }
  ctx.fillStyle = "rgba(13, 22, 32, 0.35)"; // keeps the overlay readable on bright tiles
  ctx.fillRect(0, 0, canvas.width, canvas.height);
}

function drawField(f) {
  const [cx, cy] = screen(f.lat, f.lon);
  const mpp = metresPerPixel(f.lat, view.zoom);
  ctx.lineWidth = 1;
  ctx.font = `${11 * (window.devicePixelRatio || 1)}px system-ui, sans-serif`;
  for (const nm of [1, 2, 5, 10, 20]) {
    if (nm * NM_M > f.radius_km * 1000 * 1.05) break;
    const r = (nm * NM_M) / mpp;
    ctx.strokeStyle = "rgba(120, 150, 180, 0.45)";
    ctx.beginPath();
    ctx.arc(cx, cy, r, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.fillStyle = "rgba(150, 175, 200, 0.8)";
    ctx.fillText(`${nm} NM`, cx + r * 0.707 + 3, cy - r * 0.707 - 3);
  }
  ctx.strokeStyle = "rgba(200, 80, 80, 0.35)"; // the tracking radius
  ctx.setLineDash([6, 6]);
  ctx.beginPath();
  ctx.arc(cx, cy, (f.radius_km * 1000) / mpp, 0, 2 * Math.PI);
  ctx.stroke();
  ctx.setLineDash([]);
  if (f.runway) {
    const a = screen(f.runway[0][0], f.runway[0][1]);
    const b = screen(f.runway[1][0], f.runway[1][1]);
    ctx.strokeStyle = "#f5f5f5";
    ctx.lineWidth = Math.max(4, 45 / mpp);
    ctx.lineCap = "butt";
    ctx.beginPath();
    ctx.moveTo(a[0], a[1]);
    ctx.lineTo(b[0], b[1]);
    ctx.stroke();
  } else {
    ctx.fillStyle = "#f5f5f5";
    ctx.fillRect(cx - 3, cy - 3, 6, 6);
  }
  ctx.fillStyle = "#f5f5f5";
  ctx.fillText(f.name, cx + 8, cy + 16);
}

function drawModes(a) {
  const pmax = Math.max(...a.modes.map((m) => m.p), 1e-6);
  // The least probable first, so the most probable is drawn on top.
  for (let i = a.modes.length - 1; i >= 0; i--) {
    const m = a.modes[i];
    const w = m.p / pmax;
    ctx.globalAlpha = 0.15 + 0.8 * w;
    ctx.strokeStyle = MODE_COLOURS[i % MODE_COLOURS.length];
    ctx.lineWidth = 1 + 3 * m.p;
    ctx.setLineDash(i === 0 ? [] : [5, 4]);
    ctx.beginPath();
    m.path.forEach((p, j) => {
      const s = screen(p[0], p[1]);
      if (j === 0) ctx.moveTo(s[0], s[1]);
      else ctx.lineTo(s[0], s[1]);
    });
    ctx.stroke();
    const end = screen(m.path[m.path.length - 1][0], m.path[m.path.length - 1][1]);
    ctx.fillStyle = ctx.strokeStyle;
    ctx.fillRect(end[0] - 2, end[1] - 2, 4, 4);
  }
  ctx.setLineDash([]);
  ctx.globalAlpha = 1;
}

function drawTrail(a) {
  const t = trails.get(a.id);
  if (!t || t.length < 2) return;
  ctx.strokeStyle = "rgba(190, 200, 210, 0.55)";
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  t.forEach((p, j) => {
    const s = screen(p[1], p[2]);
    if (j === 0) ctx.moveTo(s[0], s[1]);
    else ctx.lineTo(s[0], s[1]);
  });
  ctx.stroke();
}

function drawAircraft(a) {
  const [x, y] = screen(a.lat, a.lon);
  const dpr = window.devicePixelRatio || 1;
  ctx.save();
  ctx.translate(x, y);
  ctx.rotate((((a.track_deg ?? 0) * Math.PI) / 180));
  ctx.fillStyle = TIER_COLOUR[a.tier] || TIER_COLOUR.none;
  ctx.strokeStyle = "#0d1620";
  ctx.lineWidth = 1;
  const s = 7 * dpr;
  ctx.beginPath();
  ctx.moveTo(0, -s * 1.3);
  ctx.lineTo(s * 0.8, s);
  ctx.lineTo(0, s * 0.45);
  ctx.lineTo(-s * 0.8, s);
  ctx.closePath();
  ctx.fill();
  ctx.stroke();
  ctx.restore();
  const alt = Math.round(a.alt_ft / 100).toString().padStart(3, "0");
  const vr = a.vr_fpm == null ? "" : a.vr_fpm > 300 ? "↑" : a.vr_fpm < -300 ? "↓" : "";
  const gs = a.gs_kt == null ? "" : ` ${Math.round(a.gs_kt)}kt`;
  ctx.font = `${11 * dpr}px system-ui, sans-serif`;
  ctx.fillStyle = TIER_COLOUR[a.tier] || TIER_COLOUR.none;
  ctx.fillText((a.callsign || a.id).trim(), x + 10 * dpr, y - 2 * dpr);
  ctx.fillStyle = "#9fb2c5";
  ctx.fillText(`${alt}${vr}${gs}`, x + 10 * dpr, y + 11 * dpr);
}

function drawAlerts(u, byId) {
  ctx.font = `${11 * (window.devicePixelRatio || 1)}px system-ui, sans-serif`;
  for (const al of u.alerts) {
    const a = byId.get(al.a);
    const b = byId.get(al.b);
    if (!a || !b) continue;
    const pa = screen(a.lat, a.lon);
    const pb = screen(b.lat, b.lon);
    const at = screen(al.at[0], al.at[1]);
    ctx.strokeStyle = TIER_COLOUR[al.tier] || TIER_COLOUR.advisory;
    ctx.lineWidth = 2;
    ctx.setLineDash([8, 5]);
    ctx.beginPath();
    ctx.moveTo(pa[0], pa[1]);
    ctx.lineTo(at[0], at[1]);
    ctx.lineTo(pb[0], pb[1]);
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.beginPath();
    ctx.arc(at[0], at[1], 9, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.fillStyle = ctx.strokeStyle;
    ctx.fillText(`p ${al.probability.toFixed(2)} · loss in ${Math.round(al.first_loss_s)} s`,
      at[0] + 12, at[1] + 4);
  }
}

function alertList(u) {
  const list = document.getElementById("alert-list");
  if (u.alerts.length === 0) {
    list.textContent = "none";
    return;
  }
  const sorted = [...u.alerts].sort((x, y) =>
    (TIER_RANK[y.tier] - TIER_RANK[x.tier]) || (y.probability - x.probability));
  list.replaceChildren(...sorted.slice(0, 50).map((al) => {
    const d = document.createElement("div");
    d.className = `alert tier-${al.tier}`;
    const tier = al.tier === "none" ? "alert" : al.tier;
    d.textContent = `${tier.toUpperCase()} ${al.a} ↔ ${al.b}: p ${al.probability.toFixed(2)}, ` +
      `first loss in ${Math.round(al.first_loss_s)} s`;
    return d;
  }));
  if (sorted.length > 50) {
    const d = document.createElement("div");
    d.className = "alert";
    d.textContent = `and ${sorted.length - 50} more`;
    list.appendChild(d);
  }
}

function draw() {
  ctx.fillStyle = "#0d1620";
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  if (!latest || !view) return;
  const u = latest;
  if (u.tiles) drawTiles(u.tiles);
  drawField(u.field);
  const byId = new Map(u.aircraft.map((a) => [a.id, a]));
  for (const a of u.aircraft) drawTrail(a);
  for (const a of u.aircraft) drawModes(a);
  drawAlerts(u, byId);
  for (const a of u.aircraft) drawAircraft(a);
  body.dataset.aircraft = String(u.aircraft.length);
  body.dataset.alerts = String(u.alerts.length);
  body.dataset.time = String(u.time_s);
  if (body.dataset.status !== "disconnected" && body.dataset.status !== "stale") setStatus("live");
}

function onUpdate(u) {
  if (!view) fitView(u.field);
  document.getElementById("field").textContent = `ascent · ${u.field.name}`;
  document.getElementById("clock").textContent =
    new Date(u.time_s * 1000).toISOString().slice(11, 19) + " UTC";
  document.getElementById("counts").textContent =
    `${u.aircraft.length} aircraft forecast, ${u.alerts.length} alerts` +
    (u.not_forecast ? `, ${u.not_forecast} tracked not forecast` : "");
  const seen = new Set();
  for (const a of u.aircraft) {
    seen.add(a.id);
    let t = trails.get(a.id);
    if (!t) {
      t = a.history.map((p) => [u.time_s, p[0], p[1]]);
      trails.set(a.id, t);
    }
    t.push([u.time_s, a.lat, a.lon]);
    while (t.length > 2 && t[0][0] < u.time_s - TRAIL_S) t.shift();
  }
  for (const id of trails.keys()) if (!seen.has(id)) trails.delete(id);
  alertList(u);
  latest = u;
  lastUpdateAt = performance.now();
  setStatus("live");
  draw();
}

function connect() {
  const es = new EventSource("/events");
  es.addEventListener("update", (e) => {
    try {
      onUpdate(JSON.parse(e.data));
    } catch (err) {
      console.error("bad update", err);
    }
  });
  es.onerror = () => setStatus("disconnected");
}

setInterval(() => {
  if (latest && body.dataset.status === "live" &&
      performance.now() - lastUpdateAt > (3 * latest.every_s + 2) * 1000) setStatus("stale");
}, 1000);

// Zoom about the cursor; drag to pan.
canvas.addEventListener("wheel", (e) => {
  if (!view) return;
  e.preventDefault();
  zoomAt(e.deltaY < 0 ? 0.25 : -0.25, e.offsetX * (window.devicePixelRatio || 1),
    e.offsetY * (window.devicePixelRatio || 1));
}, { passive: false });

function zoomAt(dz, sx, sy) {
  const c = world(view.lat, view.lon, view.zoom);
  const px = c[0] + sx - canvas.width / 2;
  const py = c[1] + sy - canvas.height / 2;
  const z = Math.max(3, Math.min(18, view.zoom + dz));
  const k = Math.pow(2, z - view.zoom);
  const nc = [px * k - (sx - canvas.width / 2), py * k - (sy - canvas.height / 2)];
  setCentre(nc, z);
}

function setCentre(p, z) {
  const scale = 256 * Math.pow(2, z);
  const lon = (p[0] / scale) * 360 - 180;
  const n = Math.PI - (2 * Math.PI * p[1]) / scale;
  const lat = (180 / Math.PI) * Math.atan(0.5 * (Math.exp(n) - Math.exp(-n)));
  view = { lat, lon, zoom: z };
  queueDraw();
}

let drag = null;
canvas.addEventListener("mousedown", (e) => {
  drag = [e.clientX, e.clientY];
  canvas.classList.add("dragging");
});
window.addEventListener("mouseup", () => {
  drag = null;
  canvas.classList.remove("dragging");
});
window.addEventListener("mousemove", (e) => {
  if (!drag || !view) return;
  const dpr = window.devicePixelRatio || 1;
  const c = world(view.lat, view.lon, view.zoom);
  setCentre([c[0] - (e.clientX - drag[0]) * dpr, c[1] - (e.clientY - drag[1]) * dpr], view.zoom);
  drag = [e.clientX, e.clientY];
});
document.getElementById("zin").onclick = () => view && zoomAt(0.5, canvas.width / 2, canvas.height / 2);
document.getElementById("zout").onclick = () => view && zoomAt(-0.5, canvas.width / 2, canvas.height / 2);
window.addEventListener("resize", resize);
resize();
connect();
