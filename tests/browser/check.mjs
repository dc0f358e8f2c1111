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

import { existsSync } from "node:fs";
import { join, normalize, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import { withChromium } from "./harness.mjs";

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
  return args;
}

// Serves page.html and page.js from this folder, and /dump/* from the dump folder; nothing else.
function resolver(dumpDir) {
  return (pathname) => {
    if (pathname === "/" || pathname === "/page.html") return join(here, "page.html");
    if (pathname === "/page.js") return join(here, "page.js");
    if (pathname.startsWith("/dump/")) {
      const rel = normalize(pathname.slice("/dump/".length));
      if (!rel.startsWith("..") && !rel.includes("/")) return join(dumpDir, rel);
    }
    return null;
  };
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const opts = { chromium: args.chromium, timeoutS: args.timeoutS, resolve: resolver(args.dir) };
  return withChromium(opts, async (page, port, left) => {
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
  });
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
