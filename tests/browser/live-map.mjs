// The live map of `ascent watch --http` in headless Chromium (scripts/check-live-map.sh runs
// it against a replay): opens the page, waits for the page's own contract (<body data-status>
// "live", then at least --min-aircraft aircraft and --min-alerts alerts drawn), checks that the
// canvas holds more than the background, and prints what the page drew as one JSON line
// ({"samples": [{time, aircraft, alerts}, ...]}), for the script to compare with the JSONL of
// the same updates. --screenshot PATH saves the page once an alert is drawn (with
// --screenshot-at T, at the first update from feed time T on that has them); --hold-s N keeps
// it open N s more, reading its state every 10 s.
//
// --check-view: the view's contract too (the replay must have traffic far out and alerts). At
// every sampled update, while the view follows the traffic, every forecast aircraft is inside
// the canvas with its label whole; after the user drags the map away, whatever left the view
// is marked at the edge (an alerted pair as one mark); clicking an alert in the list shows its
// pair; "fit" brings every aircraft back into view. --shots DIR saves the page at each step.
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
    else if (k === "--min-inside") a.minInside = Number(argv[++i]);
    else if (k === "--hold-s") a.holdS = Number(argv[++i]);
    else if (k === "--check-view") a.checkView = true;
    else if (k === "--screenshot-at") a.screenshotAt = Number(argv[++i]);
    else if (k === "--shots") a.shots = argv[++i];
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
    let shot = null; // the feed time of the update saved, when known
    if (a.screenshot && a.screenshotAt) {
      await page.waitForFunction(
        (at, minAlerts) => Number(document.body.dataset.time) >= at &&
          Number(document.body.dataset.alerts) >= minAlerts,
        { timeout: left(), polling: 20 }, a.screenshotAt, a.minAlerts);
      shot = await page.evaluate(() => Number(document.body.dataset.time));
      await page.screenshot({ path: a.screenshot });
      // The update saved is the one read before, unless another came meanwhile.
      if (await page.evaluate(() => Number(document.body.dataset.time)) !== shot) shot = null;
    } else if (a.screenshot) {
      // A few updates on, so the alert's tier has been raised (2 of 4 updates) and trails grown.
      await new Promise((r) => setTimeout(r, 2500));
      await page.screenshot({ path: a.screenshot });
    }
    // Several updates as the page drew them, each to be found in the JSONL.
    const samples = [];
    let last = null;
    while (samples.length < a.samples) {
      const s = await page.evaluate(sampled);
      if (s.status !== "live") break; // the replay ended: the stream is down
      if (s.time !== last) {
        samples.push(s);
        last = s.time;
      }
      await new Promise((r) => setTimeout(r, 150));
    }
    // --min-inside N: also an update with at least N pairs inside the volume now, as drawn.
    if (a.minInside) {
      await page.waitForFunction(
        (n) => Number(document.body.dataset.insideNow) >= n, { timeout: left(), polling: 20 },
        a.minInside);
      samples.push(await page.evaluate(sampled));
    }
    const view = a.checkView ? await checkView(page, left, a.shots) : null;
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
    return { drawn, samples, shot, view, hold };
  });
console.log(JSON.stringify(result));

// One update as the page drew it: the counts the script compares with the JSONL.
function sampled() {
  const d = document.body.dataset;
  return { status: d.status, time: Number(d.time), aircraft: Number(d.aircraft),
    alerts: Number(d.alerts), inView: Number(d.inView), labelsCut: Number(d.labelsCut),
    autoFit: d.autoFit, insideNow: Number(d.insideNow), insideListed: Number(d.insideListed) };
}

// The page's view contract, as read after one draw.
function state() {
  const d = document.body.dataset;
  return { time: Number(d.time), aircraft: Number(d.aircraft), alerts: Number(d.alerts),
    inView: Number(d.inView), labelsCut: Number(d.labelsCut), autoFit: d.autoFit,
    edge: d.edge ? d.edge.split(" ") : [], shown: d.shown ?? null, ringsNm: Number(d.ringsNm) };
}

// Every aircraft not in view is marked at the edge, alone or in its pair's mark.
function allMarked(s, where) {
  const marked = s.edge.flatMap((e) => e.split("+")).length;
  if (marked !== s.aircraft - s.inView) {
    throw new Error(`${where}: ${s.aircraft - s.inView} aircraft out of view but ${marked} marked: ${JSON.stringify(s)}`);
  }
}

async function checkView(page, left, shots) {
  const shot = async (name) => shots && page.screenshot({ path: `${shots}/${name}.png` });
  const afterDraw = () => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
  const first = await page.evaluate(state);
  await shot("1-first");
  if (first.autoFit !== "on" || first.inView !== first.aircraft || first.labelsCut !== 0) {
    throw new Error(`first view: not every aircraft in view with its label whole: ${JSON.stringify(first)}`);
  }
  // The user drags the map twice, far from the traffic: the view stays where it was put.
  for (let i = 0; i < 2; i++) {
    await page.mouse.move(1000, 650);
    await page.mouse.down();
    for (let k = 1; k <= 10; k++) await page.mouse.move(1000 - 90 * k, 650 - 50 * k);
    await page.mouse.up();
  }
  // An alerted pair out of view, marked as one (the replay's encounters come every few updates).
  await page.waitForFunction(() => (document.body.dataset.edge || "").includes("+"),
    { timeout: left(), polling: 100 });
  const panned = await page.evaluate(state);
  await shot("2-panned");
  if (panned.autoFit !== "off" || panned.inView === panned.aircraft) {
    throw new Error(`after the drag: the view still follows or shows everything: ${JSON.stringify(panned)}`);
  }
  allMarked(panned, "after the drag");
  // The alert list's first alert, clicked: its pair in view, not marked. (Read at the next
  // draw; the view stays put whatever update comes between.)
  const pair = await page.evaluate(() => {
    const el = document.querySelector("#alert-list .alert[data-pair]");
    el?.click();
    return el ? el.dataset.pair : null;
  });
  await page.evaluate(afterDraw);
  const shown = { pair, ...(await page.evaluate(state)) };
  await shot("3-alert-shown");
  if (pair) {
    const [pa, pb] = pair.split("+");
    const marked = shown.edge.flatMap((e) => e.split("+"));
    if (shown.shown !== pair || marked.includes(pa) || marked.includes(pb)) {
      throw new Error(`the alert clicked: its pair is not shown: ${JSON.stringify(shown)}`);
    }
    allMarked(shown, "the alert clicked");
  }
  // "fit": every aircraft in view again, and followed.
  await page.click("#fit");
  await page.evaluate(afterDraw);
  const fitted = await page.evaluate(state);
  await shot("4-fit");
  if (fitted.autoFit !== "on" || fitted.inView !== fitted.aircraft || fitted.labelsCut !== 0 ||
      fitted.edge.length !== 0) {
    throw new Error(`after "fit": not every aircraft in view: ${JSON.stringify(fitted)}`);
  }
  return { first, panned, shown, fitted };
}
