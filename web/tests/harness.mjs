// What the browser tests and web/bench.mjs share: a static server for web/dist, Debian's
// chromium driven by playwright-core (nothing downloaded), and the native `rrr3` binary.
import { createServer } from 'node:http';
import { readFile, mkdtemp, rm } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, extname, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { execFileSync, spawnSync } from 'node:child_process';
import { chromium } from 'playwright-core';

export const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
export const DIST = join(ROOT, 'web', 'dist');
export const SCREENS = join(ROOT, 'target', 'web-screens');
/** The native command the page is compared with; RRR3_CLI overrides (a path from ROOT). */
export const CLI = resolve(ROOT, process.env.RRR3_CLI ?? 'target/debug/rrr3');
export const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8', '.wasm': 'application/wasm', '.png': 'image/png',
};

/** Serves web/dist on 127.0.0.1 at a free port. */
export async function serve() {
  if (!existsSync(join(DIST, 'index.html'))) throw new Error(`${DIST} has no index.html: run web/build.sh`);
  const server = createServer(async (req, res) => {
    const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    const file = join(DIST, path.endsWith('/') ? `${path}index.html` : path);
    if (!file.startsWith(DIST)) { res.writeHead(403).end(); return; }
    try {
      const body = await readFile(file);
      res.writeHead(200, { 'content-type': TYPES[extname(file)] ?? 'application/octet-stream', 'cache-control': 'no-store' });
      res.end(body);
    } catch {
      res.writeHead(404).end('not found');
    }
  });
  await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
  return { url: `http://127.0.0.1:${server.address().port}/`, close: () => new Promise((ok) => server.close(ok)) };
}

/** Debian's chromium, headless, with a fresh profile; `close()` removes the profile. */
export async function browser() {
  if (!existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} is missing: apt-get install -y chromium`);
  const profile = await mkdtemp(join(tmpdir(), 'rrr3-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1280, height: 1000 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'],
  });
  return { context, close: async () => { await context.close(); await rm(profile, { recursive: true, force: true }); } };
}

/** Runs the native `rrr3` with `args`; returns { status, stdout, stderr }. */
export function rrr3(args) {
  if (!existsSync(CLI)) throw new Error(`${CLI} is missing: cargo build -p rrr3-cli (or set RRR3_CLI)`);
  const r = spawnSync(CLI, args, { encoding: 'utf8', cwd: ROOT });
  return { status: r.status, stdout: r.stdout, stderr: r.stderr };
}

/** `rrr3 run --no-plots --quiet --out DIR ...args` → DIR/summary.json, parsed. */
export async function nativeSummary(args = []) {
  const dir = await mkdtemp(join(tmpdir(), 'rrr3-run-'));
  try {
    rrr3(['run', '--no-plots', '--quiet', '--out', dir, ...args]);
    return JSON.parse(await readFile(join(dir, 'summary.json'), 'utf8'));
  } finally {
    await rm(dir, { recursive: true, force: true });
  }
}

/** Opens the page and waits until the module is loaded; returns the page and its console. */
export async function openPage(context, url) {
  const page = await context.newPage();
  const messages = [];
  page.on('console', (m) => messages.push({ type: m.type(), text: m.text() }));
  page.on('pageerror', (e) => messages.push({ type: 'pageerror', text: String(e) }));
  await page.goto(url);
  await page.waitForSelector('body[data-ready=true]', { timeout: 60_000 });
  return { page, messages };
}

export const value = async (page, id) => JSON.parse(await page.getAttribute(`#${id}`, 'data-value'));

export { execFileSync };
