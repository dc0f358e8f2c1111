// The live map of `ascent watch --http` (docs/LIVE.md, "The live map"): a canvas in Web
// Mercator, readable with no tiles at all (range rings, the runway, every aircraft, its trail and
// its forecast modes, the alerts), tiles under it when `--tiles` names a server. Updates arrive
// as Server-Sent Events on /events (src/output/map_feed.rs says what each holds).
//
// The contract the tests read: <body data-status> is "connecting", then "live" once an update is
// drawn ("stale" after three missed updates, "disconnected" while the stream is down);
// data-aircraft and data-alerts are the counts drawn, data-time the update's feed time. Each
// draw also sets data-in-view (forecast aircraft whose position is inside the canvas),
// data-labels-cut (labels of those that do not lie whole inside it: 0 unless the canvas is
// narrower than a label), data-edge (the ids marked at the edge, space separated, a pair as
// "A+B"), data-auto-fit ("on" while the view follows the traffic) and data-rings-nm (the
// range rings' spacing).
//
// The view: the first one fits the field and every aircraft forecast within the tracking
// radius (gliders and holds are tens of km out, where a fixed pattern-sized view showed
// nothing), and is fitted again at each update until the user pans or zooms; "fit" brings
// that back. What lies outside the view is marked at the edge with its bearing and distance
// from the middle of the view, so that nothing forecast or alerted is out of sight unsaid.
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
const RING_STEPS_NM = [0.5, 1, 2, 5, 10, 20, 50];
const MIN_FIT_M = 2 * NM_M; // the fitted view shows at least this far round the field
const MAX_ZOOM = 18;
const MIN_ZOOM = 3;

let latest = null; // the last update drawn
let view = null; // { lat, lon, zoom }
let autoFit = true; // the view follows the traffic until the user pans or zooms
let markers = []; // the edge markers of the last draw, for clicks: { x, y, ids }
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

function dpr() {
  return window.devicePixelRatio || 1;
}

// World pixels at zoom z back to a position.
function fromWorld(p, z) {
  const scale = 256 * Math.pow(2, z);
  const lon = (p[0] / scale) * 360 - 180;
  const n = Math.PI - (2 * Math.PI * p[1]) / scale;
  return [(180 / Math.PI) * Math.atan(0.5 * (Math.exp(n) - Math.exp(-n))), lon];
}

// Great-circle distance (m) and initial bearing (degrees true) from a to b.
function rangeBearing(a, b) {
  const r = Math.PI / 180;
  const [p1, p2, dl] = [a[0] * r, b[0] * r, (b[1] - a[1]) * r];
  const h = Math.sin((p2 - p1) / 2) ** 2 + Math.cos(p1) * Math.cos(p2) * Math.sin(dl / 2) ** 2;
  const d = 2 * 6371008.8 * Math.asin(Math.min(1, Math.sqrt(h)));
  const y = Math.sin(dl) * Math.cos(p2);
  const x = Math.cos(p1) * Math.sin(p2) - Math.sin(p1) * Math.cos(p2) * Math.cos(dl);
  return [d, ((Math.atan2(y, x) / r) + 360) % 360];
}

// The canvas less what the panels and labels need (device pixels): the fitted view puts every
// point inside it, so no aircraft starts under a panel or with its label off the canvas.
function fitFrame() {
  const k = dpr();
  const bottomOf = (id) => document.getElementById(id).getBoundingClientRect().bottom;
  const topOf = (id) => document.getElementById(id).getBoundingClientRect().top;
  // A label reaches 11 px above its aircraft and 15 below.
  const top = Math.max(30, bottomOf("status") + 24) * k;
  const bottom = Math.max(30, window.innerHeight - topOf("legend") + 28) * k;
  const left = 30 * k;
  const right = 130 * k; // a label to the right of its aircraft
  return { left, top, w: Math.max(50, canvas.width - left - right),
    h: Math.max(50, canvas.height - top - bottom) };
}

// The view that shows `points` ([lat, lon]) and at least `minM` round `centre` in the frame.
function fitted(points, centre, minM) {
  const mpw = 156543.03392 * Math.cos((centre[0] * Math.PI) / 180); // m per world px at zoom 0
  const c = world(centre[0], centre[1], 0);
  const rw = minM / mpw;
  let [x0, y0, x1, y1] = [c[0] - rw, c[1] - rw, c[0] + rw, c[1] + rw];
  for (const p of points) {
    const w = world(p[0], p[1], 0);
    x0 = Math.min(x0, w[0]); y0 = Math.min(y0, w[1]);
    x1 = Math.max(x1, w[0]); y1 = Math.max(y1, w[1]);
  }
  const f = fitFrame();
  const z = Math.max(MIN_ZOOM, Math.min(MAX_ZOOM - 1,
    Math.log2(Math.min(f.w / (x1 - x0), f.h / (y1 - y0)))));
  const s = Math.pow(2, z);
  // The box's middle at the frame's middle.
  const mid = [((x0 + x1) / 2) * s - (f.left + f.w / 2 - canvas.width / 2),
    ((y0 + y1) / 2) * s - (f.top + f.h / 2 - canvas.height / 2)];
  const [lat, lon] = fromWorld(mid, z);
  return { lat, lon, zoom: z };
}

// What the fitted view must show: every forecast aircraft within the tracking radius of the
// field, where its most probable mode ends, and where each alert's pair first loses separation
// (so that an alert's label is on the map with its pair).
function fitPoints(u) {
  const f = u.field;
  const near = (p) => rangeBearing([f.lat, f.lon], p)[0] <= f.radius_km * 1000 * 1.05;
  const pts = [];
  for (const a of u.aircraft) {
    if (!near([a.lat, a.lon])) continue;
    pts.push([a.lat, a.lon]);
    const path = a.modes[0]?.path;
    if (path?.length) pts.push(path[path.length - 1]);
  }
  for (const al of u.alerts) if (near(al.at)) pts.push(al.at);
  return pts;
}

// Fits the view to the field and its traffic, keeping the present one while it still shows
// everything and is not much too wide (a view that jumped every second would be hard to read).
function fitTraffic(u, always) {
  const want = fitted(fitPoints(u), [u.field.lat, u.field.lon],
    Math.min(MIN_FIT_M, u.field.radius_km * 1000));
  if (!always && view) {
    const f = fitFrame();
    const inside = fitPoints(u).every((p) => {
      const [x, y] = screen(p[0], p[1]);
      return x >= f.left && x <= f.left + f.w && y >= f.top && y <= f.top + f.h;
    });
    if (inside && want.zoom - view.zoom < 0.5) return;
  }
  view = want;
}

function setAutoFit(on) {
  autoFit = on;
  body.dataset.autoFit = on ? "on" : "off";
  document.getElementById("fit").classList.toggle("off", !on);
}

function resize() {
  canvas.width = Math.round(window.innerWidth * dpr());
  canvas.height = Math.round(window.innerHeight * dpr());
  if (autoFit && latest) fitTraffic(latest, true);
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

// Ring spacing for the present zoom: the smallest step that needs at most four rings across
// half the view's diagonal.
function ringStepNm() {
  const half = (metresPerPixel(view.lat, view.zoom) * Math.hypot(canvas.width, canvas.height)) / 2;
  return RING_STEPS_NM.find((nm) => nm * NM_M * 4 >= half) ?? RING_STEPS_NM[RING_STEPS_NM.length - 1];
}

function drawField(f, taken) {
  const [cx, cy] = screen(f.lat, f.lon);
  const mpp = metresPerPixel(f.lat, view.zoom);
  ctx.lineWidth = 1;
  ctx.font = `${11 * dpr()}px system-ui, sans-serif`;
  // Rings out to the radius, but none wholly beyond the farthest corner of the canvas.
  const step = ringStepNm();
  const far = Math.max(...[[0, 0], [canvas.width, 0], [0, canvas.height],
    [canvas.width, canvas.height]].map(([x, y]) => Math.hypot(x - cx, y - cy))) * mpp;
  for (let k = 1; k * step * NM_M <= Math.min(f.radius_km * 1000 * 1.05, far + step * NM_M); k++) {
    const nm = k * step;
    const r = (nm * NM_M) / mpp;
    ctx.strokeStyle = "rgba(120, 150, 180, 0.45)";
    ctx.beginPath();
    ctx.arc(cx, cy, r, 0, 2 * Math.PI);
    ctx.stroke();
    ctx.fillStyle = "rgba(150, 175, 200, 0.8)";
    ctx.fillText(`${nm} NM`, cx + r * 0.707 + 3, cy - r * 0.707 - 3);
  }
  body.dataset.ringsNm = String(step);
  document.getElementById("rings").textContent = `rings every ${step} NM`;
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
  // Aircraft labels keep clear of the field's name.
  taken.push({ left: cx + 8, top: cy + 16 - 11 * dpr(), w: ctx.measureText(f.name).width, h: 13 * dpr() });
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

// Where a label of `lines` goes beside a point: to its right (or `side`: "left", "above"),
// else its left, moved up or down so that it lies whole inside the canvas. Returns the box, its lines' baselines and whether
// it fits whole (only not when the canvas is smaller than the label).
function placeLabel(x, y, lines, side) {
  const k = dpr();
  const lineH = 13 * k;
  const w = Math.max(...lines.map((l) => ctx.measureText(l).width));
  const h = lineH * lines.length;
  const m = 2 * k;
  let left = side === "left" ? x - 10 * k - w : side === "above" ? x - w / 2 : x + 10 * k;
  if (left + w > canvas.width - m) left = side === "above" ? canvas.width - m - w : x - 10 * k - w;
  if (left < m) left = Math.min(m, canvas.width - m - w);
  let top = side === "above" ? y - 14 * k - h : y - 11 * k;
  if (top + h > canvas.height - m) top = canvas.height - m - h;
  if (top < m) top = m;
  const whole = left >= 0 && top >= 0 && left + w <= canvas.width && top + h <= canvas.height;
  return { left, top, w, h, whole, base: lines.map((_, i) => top + lineH * (i + 0.78)) };
}

function overlaps(a, b) {
  return a.left < b.left + b.w && b.left < a.left + a.w && a.top < b.top + b.h && b.top < a.top + a.h;
}

// placeLabel, tried beside the point to the right, the left, and a label's height above or
// below, keeping the first that covers none of the `taken` boxes (else the first tried); the
// box is added to `taken`. Aircraft flying together (a formation, a glider on tow) keep
// readable labels.
function placeFree(x, y, lines, taken) {
  const h = 13 * dpr() * lines.length;
  let first = null;
  for (const [side, dy] of [["right", 0], ["left", 0], ["right", h], ["right", -h], ["left", h], ["left", -h]]) {
    const box = placeLabel(x, y + dy, lines, side);
    first ??= box;
    if (!taken.some((t) => overlaps(t, box))) {
      taken.push(box);
      return box;
    }
  }
  taken.push(first);
  return first;
}

function inCanvas(x, y) {
  return x >= 0 && x <= canvas.width && y >= 0 && y <= canvas.height;
}

// The aircraft's symbol; its label when it is in view, clear of the `taken` label boxes where
// it can be. Returns whether the label is whole.
function drawAircraft(a, taken) {
  const [x, y] = screen(a.lat, a.lon);
  const k = dpr();
  ctx.save();
  ctx.translate(x, y);
  ctx.rotate((((a.track_deg ?? 0) * Math.PI) / 180));
  ctx.fillStyle = TIER_COLOUR[a.tier] || TIER_COLOUR.none;
  ctx.strokeStyle = "#0d1620";
  ctx.lineWidth = 1;
  const s = 7 * k;
  ctx.beginPath();
  ctx.moveTo(0, -s * 1.3);
  ctx.lineTo(s * 0.8, s);
  ctx.lineTo(0, s * 0.45);
  ctx.lineTo(-s * 0.8, s);
  ctx.closePath();
  ctx.fill();
  ctx.stroke();
  ctx.restore();
  if (!inCanvas(x, y)) return true;
  const alt = Math.round(a.alt_ft / 100).toString().padStart(3, "0");
  const vr = a.vr_fpm == null ? "" : a.vr_fpm > 300 ? "↑" : a.vr_fpm < -300 ? "↓" : "";
  const gs = a.gs_kt == null ? "" : ` ${Math.round(a.gs_kt)}kt`;
  ctx.font = `${11 * k}px system-ui, sans-serif`;
  const lines = [(a.callsign || a.id).trim(), `${alt}${vr}${gs}`];
  const box = placeFree(x, y, lines, taken);
  ctx.fillStyle = TIER_COLOUR[a.tier] || TIER_COLOUR.none;
  ctx.fillText(lines[0], box.left, box.base[0]);
  ctx.fillStyle = "#9fb2c5";
  ctx.fillText(lines[1], box.left, box.base[1]);
  return box.whole;
}

function drawAlerts(u, byId) {
  ctx.font = `${11 * dpr()}px system-ui, sans-serif`;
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
    if (!inCanvas(at[0], at[1])) continue;
    // A pair already inside the volume has no loss to come: it is one now.
    const text = al.inside_now ? "inside the volume now"
      : `p ${al.probability.toFixed(2)} · loss in ${Math.round(al.first_loss_s)} s`;
    // Above the circle: the pair's own labels are beside the aircraft, often on either side.
    const box = placeLabel(at[0], at[1], [text], "above");
    ctx.fillStyle = ctx.strokeStyle;
    ctx.fillText(text, box.left, box.base[0]);
  }
}

// Where the ray from the canvas's middle towards (x, y) leaves the canvas, `inset` inside it,
// then drawn back towards the middle until it is clear of the panels.
function edgePoint(x, y, inset, panels) {
  const [cx, cy] = [canvas.width / 2, canvas.height / 2];
  const [dx, dy] = [x - cx, y - cy];
  const t = Math.min(Math.abs((cx - inset) / (dx || 1e-9)), Math.abs((cy - inset) / (dy || 1e-9)));
  for (let f = 1; f > 0.05; f -= 0.02) {
    const p = [cx + dx * t * f, cy + dy * t * f];
    if (!panels.some((r) => p[0] > r.left - inset && p[0] < r.right + inset &&
        p[1] > r.top - inset && p[1] < r.bottom + inset)) return p;
  }
  return [cx + dx * t, cy + dy * t];
}

// Marks at the edge what lies outside the view: every alerted pair with neither aircraft in
// view (one mark, the tier's colour, towards the pair's middle), and every other aircraft out
// of view. Each says its bearing and distance from the middle of the view; marks that would
// cover one another are one, labelled "+N"; labels that would are left out, their marks kept.
function drawEdgeMarkers(u, byId, inView) {
  const k = dpr();
  const panels = ["status", "alerts", "legend", "zoom"].map((id) => {
    const r = document.getElementById(id).getBoundingClientRect();
    return { left: r.left * k, top: r.top * k, right: r.right * k, bottom: r.bottom * k };
  });
  const centre = [view.lat, view.lon];
  const want = [];
  const paired = new Set();
  const sorted = [...u.alerts].sort((x, y) => TIER_RANK[y.tier] - TIER_RANK[x.tier]);
  for (const al of sorted) {
    const a = byId.get(al.a);
    const b = byId.get(al.b);
    if (!a || !b || inView.has(al.a) || inView.has(al.b)) continue;
    const mid = [(a.lat + b.lat) / 2, (a.lon + b.lon) / 2];
    want.push({ pos: mid, ids: [al.a, al.b], colour: TIER_COLOUR[al.tier] || TIER_COLOUR.advisory,
      name: `${al.a} ↔ ${al.b}`, rank: 1 + TIER_RANK[al.tier] });
    paired.add(al.a);
    paired.add(al.b);
  }
  for (const a of u.aircraft) {
    if (inView.has(a.id) || paired.has(a.id)) continue;
    want.push({ pos: [a.lat, a.lon], ids: [a.id], colour: TIER_COLOUR[a.tier] || TIER_COLOUR.none,
      name: (a.callsign || a.id).trim(), rank: TIER_RANK[a.tier] || 0 });
  }
  // Alerts first, then the nearest: those keep their labels where labels would collide.
  for (const w of want) w.range = rangeBearing(centre, w.pos);
  want.sort((x, y) => (y.rank - x.rank) || (x.range[0] - y.range[0]));
  // Marks that would cover one another are one mark, labelled with the first and a count.
  const groups = [];
  for (const w of want) {
    const [x, y] = screen(w.pos[0], w.pos[1]);
    const [ex, ey] = edgePoint(x, y, 14 * k, panels);
    const g = groups.find((g) => Math.hypot(g.x - ex, g.y - ey) < 20 * k);
    if (g) {
      g.more.push(w);
    } else {
      groups.push({ x: ex, y: ey, ang: Math.atan2(y - ey, x - ex), w, more: [] });
    }
  }
  ctx.font = `${11 * k}px system-ui, sans-serif`;
  const boxes = [];
  markers = [];
  for (const { x: ex, y: ey, ang, w, more } of groups) {
    ctx.save();
    ctx.translate(ex, ey);
    ctx.rotate(ang);
    ctx.fillStyle = w.colour;
    ctx.strokeStyle = "#0d1620";
    ctx.beginPath();
    ctx.moveTo(10 * k, 0);
    ctx.lineTo(-4 * k, -7 * k);
    ctx.lineTo(-4 * k, 7 * k);
    ctx.closePath();
    ctx.fill();
    ctx.stroke();
    ctx.restore();
    markers.push({ x: ex, y: ey, ids: [w, ...more].flatMap((m) => m.ids) });
    const [d, brg] = w.range;
    const lines = [w.name + (more.length ? ` +${more.length}` : ""),
      `${Math.round(brg).toString().padStart(3, "0")}° ${(d / NM_M).toFixed(1)} NM`];
    // The label on the side towards the middle.
    const box = placeLabel(ex, ey, lines, ex > canvas.width / 2 ? "left" : "right");
    if (boxes.some((b) => overlaps(b, box))) continue;
    boxes.push(box);
    ctx.fillStyle = w.colour;
    ctx.fillText(lines[0], box.left, box.base[0]);
    ctx.fillStyle = "#9fb2c5";
    ctx.fillText(lines[1], box.left, box.base[1]);
  }
  return want.map((w) => w.ids.join("+"));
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
    d.dataset.pair = `${al.a}+${al.b}`;
    d.title = "show this pair on the map";
    d.tabIndex = 0;
    const tier = al.tier === "none" ? "alert" : al.tier;
    d.textContent = `${tier.toUpperCase()} ${al.a} ↔ ${al.b}: ` + (al.inside_now
      ? "inside the volume now"
      : `p ${al.probability.toFixed(2)}, first loss in ${Math.round(al.first_loss_s)} s`);
    d.onclick = () => showIds([al.a, al.b], al.at);
    d.onkeydown = (e) => { if (e.key === "Enter") showIds([al.a, al.b], al.at); };
    return d;
  }));
  if (sorted.length > 50) {
    const d = document.createElement("div");
    d.className = "alert";
    d.textContent = `and ${sorted.length - 50} more`;
    list.appendChild(d);
  }
}

// Centres the view on these aircraft (and `at`, where an alert's pair first loses separation),
// zoomed to show them; the view then stays there (no auto-fit) until "fit".
function showIds(ids, at) {
  if (!latest) return;
  const pts = latest.aircraft.filter((a) => ids.includes(a.id)).map((a) => [a.lat, a.lon]);
  if (at) pts.push(at);
  if (pts.length === 0) return;
  const mid = [pts.reduce((s, p) => s + p[0], 0) / pts.length,
    pts.reduce((s, p) => s + p[1], 0) / pts.length];
  setAutoFit(false);
  view = fitted(pts, mid, NM_M);
  body.dataset.shown = ids.join("+");
  queueDraw();
}

function draw() {
  ctx.fillStyle = "#0d1620";
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  if (!latest || !view) return;
  const u = latest;
  if (u.tiles) drawTiles(u.tiles);
  const taken = []; // label boxes drawn
  drawField(u.field, taken);
  const byId = new Map(u.aircraft.map((a) => [a.id, a]));
  const inView = new Set(u.aircraft.filter((a) => inCanvas(...screen(a.lat, a.lon))).map((a) => a.id));
  for (const a of u.aircraft) drawTrail(a);
  for (const a of u.aircraft) drawModes(a);
  drawAlerts(u, byId);
  let cut = 0;
  for (const a of u.aircraft) if (!drawAircraft(a, taken)) cut++;
  const edge = drawEdgeMarkers(u, byId, inView);
  body.dataset.aircraft = String(u.aircraft.length);
  body.dataset.alerts = String(u.alerts.length);
  // The alerts inside the volume now, and those the list says so of (the page's check).
  body.dataset.insideNow = String(u.alerts.filter((al) => al.inside_now).length);
  body.dataset.insideListed = String([...document.querySelectorAll("#alert-list .alert")]
    .filter((el) => el.textContent.includes("inside the volume now")).length);
  body.dataset.inView = String(inView.size);
  body.dataset.labelsCut = String(cut);
  body.dataset.edge = edge.join(" ");
  body.dataset.time = String(u.time_s);
  if (body.dataset.status !== "disconnected" && body.dataset.status !== "stale") setStatus("live");
}

function onUpdate(u) {
  latest = u;
  if (!view || autoFit) fitTraffic(u, !view);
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

// Zoom about the cursor; drag to pan. Either ends the auto-fit: the user chose a view.
canvas.addEventListener("wheel", (e) => {
  if (!view) return;
  e.preventDefault();
  setAutoFit(false);
  zoomAt(e.deltaY < 0 ? 0.25 : -0.25, e.offsetX * dpr(), e.offsetY * dpr());
}, { passive: false });

function zoomAt(dz, sx, sy) {
  const c = world(view.lat, view.lon, view.zoom);
  const px = c[0] + sx - canvas.width / 2;
  const py = c[1] + sy - canvas.height / 2;
  const z = Math.max(MIN_ZOOM, Math.min(MAX_ZOOM, view.zoom + dz));
  const k = Math.pow(2, z - view.zoom);
  const nc = [px * k - (sx - canvas.width / 2), py * k - (sy - canvas.height / 2)];
  setCentre(nc, z);
}

function setCentre(p, z) {
  const [lat, lon] = fromWorld(p, z);
  view = { lat, lon, zoom: z };
  queueDraw();
}

// A press that moves less than a few pixels is a click (on an edge marker: show what it marks),
// not a pan.
let drag = null;
canvas.addEventListener("mousedown", (e) => {
  drag = { last: [e.clientX, e.clientY], start: [e.clientX, e.clientY], moved: false };
  canvas.classList.add("dragging");
});
window.addEventListener("mouseup", (e) => {
  if (drag && !drag.moved) {
    const [x, y] = [e.offsetX * dpr(), e.offsetY * dpr()];
    const hit = markers.find((m) => Math.hypot(m.x - x, m.y - y) < 16 * dpr());
    if (hit && e.target === canvas) showIds(hit.ids);
  }
  drag = null;
  canvas.classList.remove("dragging");
});
window.addEventListener("mousemove", (e) => {
  if (!drag || !view) return;
  if (!drag.moved && Math.hypot(e.clientX - drag.start[0], e.clientY - drag.start[1]) < 4) return;
  if (!drag.moved) setAutoFit(false);
  drag.moved = true;
  const c = world(view.lat, view.lon, view.zoom);
  setCentre([c[0] - (e.clientX - drag.last[0]) * dpr(), c[1] - (e.clientY - drag.last[1]) * dpr()],
    view.zoom);
  drag.last = [e.clientX, e.clientY];
});
document.getElementById("zin").onclick = () => {
  if (!view) return;
  setAutoFit(false);
  zoomAt(0.5, canvas.width / 2, canvas.height / 2);
};
document.getElementById("zout").onclick = () => {
  if (!view) return;
  setAutoFit(false);
  zoomAt(-0.5, canvas.width / 2, canvas.height / 2);
};
document.getElementById("fit").onclick = () => {
  setAutoFit(true);
  delete body.dataset.shown;
  if (latest) fitTraffic(latest, true);
  queueDraw();
};
window.addEventListener("resize", resize);
setAutoFit(true);
resize();
connect();
