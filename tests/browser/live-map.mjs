// The live map of `ascent watch --http` in headless Chromium (scripts/check-live-map.sh runs
// it against a replay): opens the page, waits for the page's own contract (<body data-status>
// "live", then at least --min-aircraft aircraft and --min-alerts alerts drawn), checks that the
// canvas holds more than the background, and prints what the page drew as one JSON line
// ({"samples": [{time, aircraft, alerts}, ...]}), for the script to compare with the JSONL of
// the same updates. --screenshot PATH saves the page once an alert is drawn; --hold-s N keeps
// it open N s more, reading its state every 10 s.
import { withChromium } from "./harness.mjs";

function parseArgs(argv) {
  const a = { chromium: "/usr/bin/chromium", timeoutS: 120, minAircraft: 1, minAlerts: 0, samples: 5, holdS: 0 };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    if (k === "--url") a.url = argv[++i];
    else if (k === "--screenshot") a.screenshot = argv[++i];
    else if (k === "--chromium") a.chromium = argv[++i];
    else if (k === "--timeout-s") a.timeoutS = Number(argv[++i]);
    else if (k === "--min-aircraft") a.minAircraft = Number(argv[++i]);
    else if (k === "--min-alerts") a.minAlerts = Number(argv[++i]);
    else if (k === "--samples") a.samples = Number(argv[++i]);
    else if (k === "--hold-s") a.holdS = Number(argv[++i]);
    else throw new Error(`unexpected argument ${k}`);
  }
  if (!a.url) throw new Error("--url http://HOST:PORT/ is required");
  return a;
}

const a = parseArgs(process.argv.slice(2));
const result = await withChromium({ chromium: a.chromium, timeoutS: a.timeoutS, resolve: () => null },
  async (page, _port, left) => {
    await page.setViewport({ width: 1280, height: 800 });
    await page.goto(a.url, { waitUntil: "domcontentloaded", timeout: left() });
    await page.waitForFunction(() => document.body.dataset.status === "live", { timeout: left(), polling: 100 });
    await page.waitForFunction(
      (minAircraft, minAlerts) => document.body.dataset.status === "live" &&
        Number(document.body.dataset.aircraft) >= minAircraft &&
        Number(document.body.dataset.alerts) >= minAlerts,
      { timeout: left(), polling: 100 }, a.minAircraft, a.minAlerts);
    // Something beyond the background colour is drawn (rings, runway, aircraft).
    const drawn = await page.evaluate(() => {
      const c = document.getElementById("map");
      const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 0; i < d.length; i += 4) {
        if (Math.abs(d[i] - 13) + Math.abs(d[i + 1] - 22) + Math.abs(d[i + 2] - 32) > 30) n++;
      }
      return n;
    });
    if (drawn < 500) throw new Error(`the canvas is nearly empty: ${drawn} pixels drawn`);
    if (a.screenshot) {
      // A few updates on, so the alert's tier has been raised (2 of 4 updates) and trails grown.
      await new Promise((r) => setTimeout(r, 2500));
      await page.screenshot({ path: a.screenshot });
    }
    // Several updates as the page drew them, each to be found in the JSONL.
    const samples = [];
    let last = null;
    while (samples.length < a.samples) {
      const s = await page.evaluate(() => ({
        status: document.body.dataset.status,
        time: Number(document.body.dataset.time),
        aircraft: Number(document.body.dataset.aircraft),
        alerts: Number(document.body.dataset.alerts),
      }));
      if (s.status !== "live") break; // the replay ended: the stream is down
      if (s.time !== last) {
        samples.push(s);
        last = s.time;
      }
      await new Promise((r) => setTimeout(r, 150));
    }
    // --hold-s: the page stays open (scripts/soak-cockpit.py), its state read every 10 s.
    const hold = { reads: 0, live: 0, statuses: {}, maxAircraft: 0, maxAlerts: 0, lastTime: null };
    const until = Date.now() + a.holdS * 1000;
    while (Date.now() < until) {
      await new Promise((r) => setTimeout(r, Math.min(10000, Math.max(0, until - Date.now()))));
      const s = await page.evaluate(() => ({ ...document.body.dataset }));
      hold.reads++;
      hold.statuses[s.status] = (hold.statuses[s.status] || 0) + 1;
      if (s.status === "live") hold.live++;
      hold.maxAircraft = Math.max(hold.maxAircraft, Number(s.aircraft));
      hold.maxAlerts = Math.max(hold.maxAlerts, Number(s.alerts));
      hold.lastTime = Number(s.time);
    }
    return { drawn, samples, hold };
  });
console.log(JSON.stringify(result));
