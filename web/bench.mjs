// Figures for docs/web.md (printed, not asserted): the paper's run in the browser against the
// native CLI's integration time, the 200 × 200 |S| map, and the size of the wasm module.
//   node web/bench.mjs          (after web/build.sh; RRR3_BENCH_CLI: the native rrr3 to time,
//                                default target/release/rrr3 if built, else target/debug/rrr3)
import { stat, mkdtemp, rm, readFile } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { tmpdir, cpus } from 'node:os';
import { spawnSync } from 'node:child_process';
import { serve, browser, openPage, ROOT, DIST } from './tests/harness.mjs';

const REPEAT = Number(process.env.REPEAT ?? 5);
const release = resolve(ROOT, 'target/release/rrr3');
const cli = resolve(ROOT, process.env.RRR3_BENCH_CLI ?? (existsSync(release) ? 'target/release/rrr3' : 'target/debug/rrr3'));
const stats = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  return { min: s[0], median: s[Math.floor(s.length / 2)], max: s[s.length - 1] };
};

async function nativeRun() {
  const dir = await mkdtemp(join(tmpdir(), 'rrr3-bench-'));
  try {
    const r = spawnSync(cli, ['run', '--no-plots', '--quiet', '--out', dir], { encoding: 'utf8' });
    if (r.status !== 0) throw new Error(`${cli} run failed: ${r.stderr}`);
    return JSON.parse(await readFile(join(dir, 'summary.json'), 'utf8')).wall_time_s * 1000;
  } finally {
    await rm(dir, { recursive: true, force: true });
  }
}

const server = await serve();
const chrome = await browser();
try {
  const { page } = await openPage(chrome.context, server.url);
  const native = [], web = [];
  // interleaved, in one sitting
  for (let k = 0; k < REPEAT; k++) {
    native.push(await nativeRun());
    web.push(await page.evaluate(async () => {
      const r = await window.rrr3.ask('run', { toml: window.rrr3.state.session.toToml() });
      return r.wallMs;
    }));
  }
  const map = await page.evaluate(() => {
    const { state } = window.rrr3;
    const compute = [], withImage = [];
    for (let k = 0; k < 40; k++) {
      const alpha = (k - 20) * Math.PI / 180;
      let t0 = performance.now();
      const m = state.session.sMap(alpha, 200, state.mode);
      const values = m.values, zero = m.zeroCurves;
      compute.push(performance.now() - t0);
      m.free();
      if (values.length !== 40000 || zero.length === 0) throw new Error('unexpected map');
      state.pose.alpha = alpha;
      t0 = performance.now();
      window.rrr3.computeMap();
      withImage.push(performance.now() - t0);
    }
    return { compute, withImage };
  });
  const wasm = (await stat(join(DIST, 'pkg', 'rrr3_wasm_bg.wasm'))).size;
  const raw = (await stat(join(ROOT, 'target/wasm32-unknown-unknown/wasm/rrr3_wasm.wasm'))).size;
  const optimised = existsSync(join(ROOT, 'web/node_modules/.bin/wasm-opt'));
  const n = stats(native), w = stats(web), mc = stats(map.compute), mi = stats(map.withImage);
  const version = await chrome.context.browser()?.version?.() ?? 'chromium';
  console.log(`machine: ${cpus().length} × ${cpus()[0].model}; ${version}; native: ${cli.replace(`${ROOT}/`, '')}`);
  console.log(`paper run (2.5 s, RK4 1e-4 s, 25,000 steps), ${REPEAT} each, interleaved:`);
  console.log(`  native integration (summary.json wall_time_s): min ${n.min.toFixed(1)} ms, median ${n.median.toFixed(1)} ms`);
  console.log(`  browser (Web Worker, Session.run incl. build and summary): min ${w.min.toFixed(1)} ms, median ${w.median.toFixed(1)} ms; the first, before the engine's optimising tier: ${web[0].toFixed(1)} ms`);
  console.log(`  ratio browser / native (medians): ${(w.median / n.median).toFixed(2)} (target <= 2)`);
  console.log(`|S|(x, y) map 200 x 200 with S = 0 curves (Session.sMap), 40 orientations:`);
  console.log(`  compute: median ${mc.median.toFixed(1)} ms, max ${mc.max.toFixed(1)} ms (target <= 30)`);
  console.log(`  compute + colour image (the page's computeMap): median ${mi.median.toFixed(1)} ms, max ${mi.max.toFixed(1)} ms`);
  console.log(`wasm module: ${(wasm / 1e6).toFixed(3)} MB ${optimised ? 'after wasm-opt -O3 (npm binaryen)' : '(no wasm-opt)'}; ${(raw / 1e6).toFixed(3)} MB from cargo before wasm-bindgen (target <= 1.5 MB)`);
  await page.close();
} finally {
  await chrome.close();
  await server.close();
}
