// Runs the engine (web/pkg, built by scripts/build-web.sh) on the browser's WebGPU adapter and
// draws every aircraft's history and predicted modes. See index.html for the page's contract.

import init, { forecast } from "./pkg/ascent.js";

const params = new URLSearchParams(location.search);
const sceneUrl = params.get("scene") || "../examples/kbtp-sample.txt";
const frame = params.has("frame") ? Number(params.get("frame")) : undefined;
const RUNWAY = [[0, 0], [1.4595, 0]]; // KBTP runway 08 and 26 thresholds, km (docs/MODEL.md)
const COLORS = ["#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2"];

const info = document.getElementById("info");

// The adapter's vendor and architecture as the browser tells them (wgpu gets no name on the web).
async function adapterLabel() {
  const a = await navigator.gpu.requestAdapter({ powerPreference: "high-performance" });
  const i = a && a.info;
  if (!i) return undefined;
  return [i.vendor, i.architecture, i.device, i.description].filter((s) => s).join(" ") || undefined;
}

let label;

async function run(sceneText, name) {
  document.body.dataset.status = "running";
  info.textContent = `forecasting ${name}…`;
  const result = JSON.parse(await forecast(sceneText, frame, label));
  draw(result);
  const f = result.forecast;
  document.getElementById("forecast").textContent = JSON.stringify(f, null, 2);
  info.textContent = `${name}, frame ${f.frame}: ${f.aircraft.length} aircraft forecast, ` +
    `${f.skipped.length} skipped · adapter: ${result.adapter} · latency ${result.latency_ms.toFixed(2)} ms ` +
    `(one warm call: upload, forward pass, readback)`;
  document.body.dataset.status = "done";
}

function draw(result) {
  const canvas = document.getElementById("map");
  const ctx = canvas.getContext("2d");
  const f = result.forecast;
  const pts = [...RUNWAY];
  for (const h of Object.values(result.histories)) for (const p of h) pts.push(p);
  for (const a of f.aircraft) for (const m of a.modes) for (const p of m.points) pts.push([p[1], p[2]]);
  let [x0, x1, y0, y1] = [Infinity, -Infinity, Infinity, -Infinity];
  for (const [x, y] of pts) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); }
  const pad = 30;
  const scale = Math.min((canvas.width - 2 * pad) / Math.max(x1 - x0, 0.1), (canvas.height - 2 * pad) / Math.max(y1 - y0, 0.1));
  // Scene frame: x along the runway, y to its left (up on the screen).
  const sx = (x) => pad + (x - x0) * scale;
  const sy = (y) => canvas.height - pad - (y - y0) * scale;
  ctx.fillStyle = "#ffffff";
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.strokeStyle = "#888"; ctx.lineWidth = 6; ctx.globalAlpha = 1;
  ctx.beginPath(); ctx.moveTo(sx(RUNWAY[0][0]), sy(RUNWAY[0][1])); ctx.lineTo(sx(RUNWAY[1][0]), sy(RUNWAY[1][1])); ctx.stroke();
  // 1 km scale bar.
  ctx.lineWidth = 2; ctx.strokeStyle = "#444";
  ctx.beginPath(); ctx.moveTo(pad, canvas.height - 10); ctx.lineTo(pad + scale, canvas.height - 10); ctx.stroke();
  ctx.fillStyle = "#444"; ctx.font = "12px system-ui"; ctx.fillText("1 km", pad + scale + 4, canvas.height - 6);
  f.aircraft.forEach((a, i) => {
    const color = COLORS[i % COLORS.length];
    for (const m of a.modes) {
      ctx.globalAlpha = 0.2 + 0.8 * m.probability;
      ctx.lineWidth = 1 + 5 * m.probability;
      ctx.strokeStyle = color;
      ctx.beginPath();
      ctx.moveTo(sx(a.position[0]), sy(a.position[1]));
      for (const p of m.points) ctx.lineTo(sx(p[1]), sy(p[2]));
      ctx.stroke();
    }
    ctx.globalAlpha = 1; ctx.strokeStyle = "#000"; ctx.lineWidth = 2;
    const h = result.histories[a.id] || [];
    ctx.beginPath();
    h.forEach((p, j) => (j ? ctx.lineTo(sx(p[0]), sy(p[1])) : ctx.moveTo(sx(p[0]), sy(p[1]))));
    ctx.stroke();
    ctx.fillStyle = "#000";
    ctx.beginPath(); ctx.arc(sx(a.position[0]), sy(a.position[1]), 4, 0, 2 * Math.PI); ctx.fill();
    ctx.fillText(a.id, sx(a.position[0]) + 6, sy(a.position[1]) - 6);
  });
  ctx.globalAlpha = 1;
}

function fail(e) {
  const msg = e && e.message ? e.message : String(e);
  info.textContent = `error: ${msg}`;
  document.body.dataset.status = `error: ${msg}`;
}

const drop = document.getElementById("drop");
drop.addEventListener("dragover", (e) => { e.preventDefault(); drop.classList.add("over"); });
drop.addEventListener("dragleave", () => drop.classList.remove("over"));
drop.addEventListener("drop", async (e) => {
  e.preventDefault();
  drop.classList.remove("over");
  const file = e.dataTransfer.files[0];
  if (file) run(await file.text(), file.name).catch(fail);
});

(async () => {
  if (!navigator.gpu) throw new Error("this browser has no WebGPU (navigator.gpu is missing)");
  await init();
  label = await adapterLabel();
  const res = await fetch(sceneUrl);
  if (!res.ok) throw new Error(`cannot load ${sceneUrl}: HTTP ${res.status}`);
  await run(await res.text(), sceneUrl);
})().catch(fail);
