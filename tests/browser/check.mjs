// Compiles every WGSL module and compute pipeline of a dump (`cargo run --example dump_wgsl --
// DIR`) with Chromium's WebGPU (Dawn and its WGSL compiler Tint, on SwiftShader), a second
// compiler next to naga: Tint enforces WGSL's uniformity analysis and WebGPU's limits, which
// naga and wgpu do not fully check. Any error or warning fails.
//
//   node check.mjs DIR [--chromium PATH] [--timeout-s N] [--expect-fail TEXT]
//
// --expect-fail TEXT turns the check on itself: it passes only if the dump fails and TEXT is in
// the report (known-bad/ holds such a dump, so CI proves the check can fail).
//
// A tiny HTTP server on 127.0.0.1 (a free port) serves page.html, page.js and DIR; Chromium
// opens the page headless, the page does the work and sets document.body.dataset.status to
// "pass" or "fail" with its report in window.checkReport. Everything is bounded in time, and the
// browser and server are closed on every way out.

import { createServer } from "node:http";
import { mkdtempSync, readFileSync, rmSync, existsSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, normalize, extname, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import puppeteer from "puppeteer-core";

const here = dirname(fileURLToPath(import.meta.url));

function parseArgs(argv) {
  const args = { dir: null, chromium: process.env.CHROMIUM || "/usr/bin/chromium", timeoutS: 600, expectFail: null };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === "--chromium") args.chromium = argv[++i];
    else if (a === "--timeout-s") args.timeoutS = Number(argv[++i]);
    else if (a === "--expect-fail") args.expectFail = argv[++i];
    else if (!args.dir) args.dir = a;
    else throw new Error(`unexpected argument ${a}`);
  }
  if (!args.dir) throw new Error("usage: node check.mjs DIR [--chromium PATH] [--timeout-s N] [--expect-fail TEXT]");
  if (!existsSync(join(args.dir, "pipelines.json"))) {
    throw new Error(`${args.dir}/pipelines.json is missing: run cargo run --example dump_wgsl -- ${args.dir}`);
  }
  if (!existsSync(args.chromium)) {
    throw new Error(`no Chromium at ${args.chromium}: apt-get install chromium, or pass --chromium PATH`);
  }
  return args;
}

const TYPES = { ".html": "text/html", ".js": "text/javascript", ".json": "application/json", ".wgsl": "text/plain" };

// Serves page.html and page.js from this folder, and /dump/* from the dump folder; nothing else.
function serve(dumpDir) {
  const server = createServer((req, res) => {
    const url = new URL(req.url, "http://127.0.0.1");
    let file = null;
    if (url.pathname === "/favicon.ico") {
      res.writeHead(204).end();
      return;
    }
    if (url.pathname === "/" || url.pathname === "/page.html") file = join(here, "page.html");
    else if (url.pathname === "/page.js") file = join(here, "page.js");
    else if (url.pathname.startsWith("/dump/")) {
      const rel = normalize(decodeURIComponent(url.pathname.slice("/dump/".length)));
      if (!rel.startsWith("..") && !rel.includes("/")) file = join(dumpDir, rel);
    }
    if (!file || !existsSync(file)) {
      res.writeHead(404).end();
      return;
    }
    res.writeHead(200, { "content-type": TYPES[extname(file)] || "application/octet-stream", "cache-control": "no-store" });
    res.end(readFileSync(file));
  });
  return new Promise((resolve, reject) => {
    server.once("error", reject);
    server.listen(0, "127.0.0.1", () => resolve(server));
  });
}

const CHROMIUM_FLAGS = [
  "--headless=new",
  "--no-sandbox",
  "--enable-unsafe-webgpu",
  "--enable-features=Vulkan",
  "--use-vulkan=swiftshader",
  "--use-webgpu-adapter=swiftshader",
  "--disable-gpu-sandbox",
  "--no-first-run",
  "--disable-background-networking",
  "--disable-component-update",
  "--disable-sync",
  "--disable-quic",
];

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const deadline = Date.now() + args.timeoutS * 1000;
  const left = () => Math.max(1000, deadline - Date.now());
  const profile = mkdtempSync(join(tmpdir(), "ascent-chromium-"));
  let server = null;
  let browser = null;
  const cleanup = async () => {
    if (browser) {
      const proc = browser.process();
      await Promise.race([browser.close().catch(() => {}), new Promise((r) => setTimeout(r, 5000))]);
      if (proc && proc.exitCode === null) proc.kill("SIGKILL");
      browser = null;
    }
    if (server) {
      server.closeAllConnections?.();
      server.close();
      server = null;
    }
    rmSync(profile, { recursive: true, force: true });
  };
  // A hung browser must not hang CI: the whole check has one deadline.
  const watchdog = setTimeout(async () => {
    console.error(`FAIL: the check did not finish within ${args.timeoutS} s`);
    await cleanup();
    process.exit(2);
  }, args.timeoutS * 1000 + 10000);
  try {
    server = await serve(args.dir);
    const port = server.address().port;
    browser = await puppeteer.launch({
      executablePath: args.chromium,
      headless: true,
      args: [...CHROMIUM_FLAGS, `--user-data-dir=${profile}`],
      timeout: 60000,
      protocolTimeout: left(),
    });
    const page = await browser.newPage();
    page.on("console", (m) => {
      if (m.type() === "error") console.error(`page: ${m.text()}`);
    });
    page.on("pageerror", (e) => console.error(`page error: ${e.message}`));
    await page.goto(`http://127.0.0.1:${port}/page.html`, { timeout: 60000, waitUntil: "domcontentloaded" });
    await page.waitForFunction(
      () => ["pass", "fail"].includes(document.body && document.body.dataset.status),
      { timeout: left(), polling: 500 },
    );
    const report = await page.evaluate(() => window.checkReport);
    print(report, args.expectFail !== null);
    if (args.expectFail !== null) {
      const found = report.status === "fail" && report.log.some((l) => l.includes(args.expectFail));
      console.log(found ? `as expected, the check failed with: ${args.expectFail}` : `FAIL: expected a failure mentioning: ${args.expectFail}`);
      return found ? 0 : 1;
    }
    return report.status === "pass" ? 0 : 1;
  } finally {
    clearTimeout(watchdog);
    await cleanup();
  }
}

function print(r, failureExpected) {
  console.log(`adapter: ${r.adapter || "(none)"}`);
  for (const line of r.log) console.log(line);
  console.log(
    `checked ${r.modulesChecked} shader modules and ${r.pipelinesChecked} of ${r.pipelinesTotal} compute pipelines with Chromium's WebGPU: ${r.problems} problem(s)`,
  );
  console.log(r.status === "pass" ? "PASS" : failureExpected ? "failed (expected)" : "FAIL");
}

main().then(
  (code) => process.exit(code),
  (e) => {
    console.error(`FAIL: ${e.message}`);
    process.exit(2);
  },
);
