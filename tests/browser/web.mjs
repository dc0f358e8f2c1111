// The web page end to end in headless Chromium (WebGPU on SwiftShader): serves the repository
// root on 127.0.0.1, opens /web/index.html (built by scripts/build-web.sh), waits for the page's
// own result (data-status), then checks that its forecast matches EXPECTED (`ascent predict
// --backend cpu --format json` on the same scene) to 1e-4 km, and that the drawing is not blank.
//
//   node web.mjs --expected FILE [--query "?scene=...&frame=N"] [--screenshot OUT.png]
//                [--chromium PATH] [--timeout-s N]

import { readFileSync } from "node:fs";
import { join, normalize, dirname, resolve as resolvePath } from "node:path";
import { fileURLToPath } from "node:url";
import { withChromium } from "./harness.mjs";

const root = resolvePath(dirname(fileURLToPath(import.meta.url)), "..", "..");
const POSITION_TOL_KM = 1e-4;
const PROBABILITY_TOL = 1e-5;
// Pixels that must differ from the background for the drawing to count as drawn.
const MIN_INK_PIXELS = 2000;

function parseArgs(argv) {
  const a = { expected: null, query: "", screenshot: null, chromium: process.env.CHROMIUM || "/usr/bin/chromium", timeoutS: 300 };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    if (k === "--expected") a.expected = argv[++i];
    else if (k === "--query") a.query = argv[++i];
    else if (k === "--screenshot") a.screenshot = argv[++i];
    else if (k === "--chromium") a.chromium = argv[++i];
    else if (k === "--timeout-s") a.timeoutS = Number(argv[++i]);
    else throw new Error(`unexpected argument ${k}`);
  }
  if (!a.expected) throw new Error("usage: node web.mjs --expected FILE [--query Q] [--screenshot OUT.png]");
  return a;
}

// Files under the repository root only.
function underRoot(pathname) {
  const rel = normalize(pathname).replace(/^\/+/, "");
  if (rel.startsWith("..")) return null;
  return join(root, rel);
}

// Worst differences between two forecasts of the `ascent predict --format json` schema; throws
// on a structural mismatch (other aircraft, modes or steps).
function compare(got, want) {
  const ids = (f) => f.aircraft.map((a) => a.id).join(",");
  if (ids(got) !== ids(want)) throw new Error(`aircraft differ: page [${ids(got)}], CLI [${ids(want)}]`);
  const skipped = (f) => f.skipped.map((s) => s.id).join(",");
  if (skipped(got) !== skipped(want)) throw new Error(`skipped aircraft differ: page [${skipped(got)}], CLI [${skipped(want)}]`);
  let pos = 0;
  let prob = 0;
  got.aircraft.forEach((a, i) => {
    const b = want.aircraft[i];
    const byMode = (x) => [...x.modes].sort((p, q) => p.mode - q.mode);
    const [ma, mb] = [byMode(a), byMode(b)];
    if (ma.length !== mb.length) throw new Error(`aircraft ${a.id}: ${ma.length} modes, CLI ${mb.length}`);
    ma.forEach((m, k) => {
      prob = Math.max(prob, Math.abs(m.probability - mb[k].probability));
      if (m.points.length !== mb[k].points.length) throw new Error(`aircraft ${a.id} mode ${m.mode}: step counts differ`);
      m.points.forEach((p, j) => {
        for (let c = 1; c < 4; c++) pos = Math.max(pos, Math.abs(p[c] - mb[k].points[j][c]));
      });
    });
  });
  return { pos, prob };
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const want = JSON.parse(readFileSync(args.expected, "utf8"));
  const opts = { chromium: args.chromium, timeoutS: args.timeoutS, resolve: underRoot };
  return withChromium(opts, async (page, port, left) => {
    await page.setViewport({ width: 960, height: 1100 });
    await page.goto(`http://127.0.0.1:${port}/web/index.html${args.query}`, { timeout: 60000, waitUntil: "domcontentloaded" });
    await page.waitForFunction(
      () => { const s = document.body && document.body.dataset.status; return s === "done" || (s || "").startsWith("error"); },
      { timeout: left(), polling: 250 },
    );
    const status = await page.evaluate(() => document.body.dataset.status);
    const infoText = await page.evaluate(() => document.getElementById("info").textContent);
    console.log(`page: ${infoText}`);
    if (status !== "done") {
      console.log(`FAIL: the page says ${status}`);
      return 1;
    }
    const got = JSON.parse(await page.evaluate(() => document.getElementById("forecast").textContent));
    const { pos, prob } = compare(got, want);
    console.log(`forecast vs the CLI's native CPU backend: ${got.aircraft.length} aircraft, max |Δposition| ${pos.toExponential(2)} km, max |Δprobability| ${prob.toExponential(2)}`);
    const ink = await page.evaluate(() => {
      const c = document.getElementById("map");
      const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i] !== 255 || d[i + 1] !== 255 || d[i + 2] !== 255) n++;
      return n;
    });
    console.log(`drawing: ${ink} pixels differ from the white background`);
    if (args.screenshot) {
      await page.screenshot({ path: args.screenshot, fullPage: false });
      console.log(`screenshot: ${args.screenshot}`);
    }
    const ok = pos <= POSITION_TOL_KM && prob <= PROBABILITY_TOL && ink >= MIN_INK_PIXELS;
    console.log(ok ? "PASS" : `FAIL: positions within ${POSITION_TOL_KM} km, probabilities within ${PROBABILITY_TOL} and ${MIN_INK_PIXELS} drawn pixels are required`);
    return ok ? 0 : 1;
  });
}

main().then(
  (code) => process.exit(code),
  (e) => {
    console.error(`FAIL: ${e.message}`);
    process.exit(2);
  },
);
