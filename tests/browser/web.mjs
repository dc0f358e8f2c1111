// The web page end to end in headless Chromium (WebGPU on SwiftShader): serves the repository
// root on 127.0.0.1, opens /web/index.html (built by scripts/build-web.sh), waits for the page's
// own result (data-status), then checks that its forecast matches EXPECTED (`ascent predict
// --backend cpu --format json` on the same scene) to 1e-4 km, and that the drawing is not blank.
//
//   node web.mjs --expected FILE [--frame-case N FILE] [--screenshot OUT.png]
//                [--chromium PATH] [--timeout-s N]
//
// --frame-case N FILE also loads ?frame=N and compares with FILE (`ascent predict --frame N`).
// The page's error contract is checked too: ?scene= a missing file must end in "error: ...".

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
  const a = { expected: null, frameCase: null, screenshot: null, chromium: process.env.CHROMIUM || "/usr/bin/chromium", timeoutS: 300 };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    if (k === "--expected") a.expected = argv[++i];
    else if (k === "--frame-case") a.frameCase = { frame: argv[++i], file: argv[++i] };
    else if (k === "--screenshot") a.screenshot = argv[++i];
    else if (k === "--chromium") a.chromium = argv[++i];
    else if (k === "--timeout-s") a.timeoutS = Number(argv[++i]);
    else throw new Error(`unexpected argument ${k}`);
  }
  if (!a.expected) throw new Error("usage: node web.mjs --expected FILE [--frame-case N FILE] [--screenshot OUT.png]");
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

// Loads the page with `query` and waits for its own result; returns [status, info text].
async function load(page, port, left, query) {
  await page.goto(`http://127.0.0.1:${port}/web/index.html${query}`, { timeout: 60000, waitUntil: "domcontentloaded" });
  await page.waitForFunction(
    () => { const s = document.body && document.body.dataset.status; return s === "done" || (s || "").startsWith("error"); },
    { timeout: left(), polling: 250 },
  );
  const status = await page.evaluate(() => document.body.dataset.status);
  const infoText = await page.evaluate(() => document.getElementById("info").textContent);
  console.log(`page${query}: ${infoText}`);
  return status;
}

// The page's forecast against `want`; true when within the tolerances.
async function matches(page, want, what) {
  const got = JSON.parse(await page.evaluate(() => document.getElementById("forecast").textContent));
  const { pos, prob } = compare(got, want);
  console.log(`${what}: ${got.aircraft.length} aircraft at frame ${got.frame}, max |Δposition| ${pos.toExponential(2)} km, max |Δprobability| ${prob.toExponential(2)}`);
  return got.frame === want.frame && pos <= POSITION_TOL_KM && prob <= PROBABILITY_TOL;
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const want = JSON.parse(readFileSync(args.expected, "utf8"));
  const opts = { chromium: args.chromium, timeoutS: args.timeoutS, resolve: underRoot };
  return withChromium(opts, async (page, port, left) => {
    await page.setViewport({ width: 960, height: 1100 });
    const status = await load(page, port, left, "");
    if (status !== "done") {
      console.log(`FAIL: the page says ${status}`);
      return 1;
    }
    let ok = await matches(page, want, "forecast vs the CLI's native CPU backend");
    const ink = await page.evaluate(() => {
      const c = document.getElementById("map");
      const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (d[i] !== 255 || d[i + 1] !== 255 || d[i + 2] !== 255) n++;
      return n;
    });
    console.log(`drawing: ${ink} pixels differ from the white background`);
    ok = ok && ink >= MIN_INK_PIXELS;
    if (args.screenshot) {
      await page.screenshot({ path: args.screenshot, fullPage: false });
      console.log(`screenshot: ${args.screenshot}`);
    }
    if (args.frameCase) {
      const q = `?frame=${args.frameCase.frame}`;
      const fw = JSON.parse(readFileSync(args.frameCase.file, "utf8"));
      ok = (await load(page, port, left, q)) === "done" && (await matches(page, fw, `${q} vs the CLI`)) && ok;
    }
    const bad = await load(page, port, left, "?scene=/no/such/scene.txt");
    const errorOk = bad.startsWith("error: ") && bad.includes("404");
    console.log(errorOk ? `a missing scene ends in: ${bad}` : `FAIL: a missing scene ended in: ${bad}`);
    ok = ok && errorOk;
    console.log(ok ? "PASS" : `FAIL: positions within ${POSITION_TOL_KM} km, probabilities within ${PROBABILITY_TOL}, ${MIN_INK_PIXELS} drawn pixels and the error contract are required`);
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
