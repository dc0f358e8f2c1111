// What the browser checks share: a static server on 127.0.0.1 (a free port), headless Chromium
// with WebGPU on SwiftShader and a fresh profile, one deadline for the whole check, and cleanup
// of the browser, the server and the profile on every way out.

import { createServer } from "node:http";
import { mkdtempSync, readFileSync, rmSync, existsSync, statSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, extname } from "node:path";
import puppeteer from "puppeteer-core";

export const CHROMIUM_FLAGS = [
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

const TYPES = {
  ".html": "text/html",
  ".js": "text/javascript",
  ".mjs": "text/javascript",
  ".json": "application/json",
  ".wgsl": "text/plain",
  ".txt": "text/plain",
  ".wasm": "application/wasm",
  ".png": "image/png",
};

// Serves the file `resolve(pathname)` names (null: 404).
export function serve(resolve) {
  const server = createServer((req, res) => {
    const url = new URL(req.url, "http://127.0.0.1");
    if (url.pathname === "/favicon.ico") {
      res.writeHead(204).end();
      return;
    }
    const file = resolve(decodeURIComponent(url.pathname));
    if (!file || !existsSync(file) || !statSync(file).isFile()) {
      res.writeHead(404).end();
      return;
    }
    res.writeHead(200, { "content-type": TYPES[extname(file)] || "application/octet-stream", "cache-control": "no-store" });
    res.end(readFileSync(file));
  });
  return new Promise((resolvePromise, reject) => {
    server.once("error", reject);
    server.listen(0, "127.0.0.1", () => resolvePromise(server));
  });
}

// Runs `work(page, port, left)` on a page of headless Chromium against a server for `resolve`,
// all within `timeoutS`; returns what `work` returns. `left()` is the time still allowed, in ms.
export async function withChromium({ chromium, timeoutS, resolve }, work) {
  if (!existsSync(chromium)) {
    throw new Error(`no Chromium at ${chromium}: apt-get install chromium, or pass --chromium PATH`);
  }
  const deadline = Date.now() + timeoutS * 1000;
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
    console.error(`FAIL: the check did not finish within ${timeoutS} s`);
    await cleanup();
    process.exit(2);
  }, timeoutS * 1000 + 10000);
  try {
    server = await serve(resolve);
    const port = server.address().port;
    browser = await puppeteer.launch({
      executablePath: chromium,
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
    return await work(page, port, left);
  } finally {
    clearTimeout(watchdog);
    await cleanup();
  }
}
