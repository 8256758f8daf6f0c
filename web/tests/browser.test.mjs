// The page in a real browser (Debian's chromium, headless), compared with the native `rrr3`:
// the numbers the page shows must be the ones the command prints. Run by `node --test`
// (web/tests/run.sh builds nothing; web/build.sh and `cargo build -p rrr3-cli` come first).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdir, writeFile, mkdtemp, rm } from 'node:fs/promises';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import { serve, browser, openPage, rrr3, nativeSummary, value, SCREENS } from './harness.mjs';

let server, chrome;
before(async () => {
  server = await serve();
  chrome = await browser();
  await mkdir(SCREENS, { recursive: true });
});
after(async () => {
  await chrome?.close();
  await server?.close();
});

/** `a` equals `b` to `rel` relative to the larger of |a|, |b| and `scale`. */
function close(a, b, rel, what, scale = 0) {
  const tol = rel * Math.max(Math.abs(a), Math.abs(b), scale, 1e-300);
  console.log(`# ${what}: page ${a}, rrr3 ${b}, relative difference ${Math.abs(a - b) / Math.max(Math.abs(a), Math.abs(b), 1e-300)}`);
  assert.ok(Math.abs(a - b) <= tol, `${what}: page ${a} vs rrr3 ${b} (|Δ| = ${Math.abs(a - b)}, allowed ${tol})`);
}

/** `rrr3 ik --pose X,Y,A --mode M --json` (null when the mode cannot reach the pose). */
function nativeIk(x, y, a, mode) {
  const r = rrr3(['ik', `--pose=${x},${y},${a}`, `--mode=${mode}`, '--json']);
  return r.status === 0 ? JSON.parse(r.stdout) : null;
}

const SUMMARY_FIELDS = ['t_end_s', 's_min_abs', 'alpha_min_rad', 'alpha_max_rad', 'e_max_m'];
// The tracking error of a run that tracks exactly is rounding (3e-14 m in the paper's run), and
// the last bits of wasm's libm and glibc's differ: e_max_m is compared to 1e-9 relative to
// the larger of itself and the path's radius (0.07 m), i.e. to 7e-11 m, not to 1e-23 m.
const SCALE = { e_max_m: 0.07 };

async function runOnPage(page) {
  await page.evaluate(() => { delete document.getElementById('run-status').dataset.status; });
  await page.click('#run');
  await page.waitForSelector('#run-status[data-status]', { timeout: 120_000 });
  const out = {};
  for (const k of ['status', 'stop_reason', 'stop_detail', ...SUMMARY_FIELDS]) out[k] = await value(page, `summary-${k}`);
  return out;
}

function compareSummary(page, native, what) {
  assert.equal(page.status, native.status, `${what}: status`);
  assert.equal(page.stop_reason, native.stop_reason, `${what}: stop_reason`);
  for (const k of SUMMARY_FIELDS) close(page[k], native[k], 1e-9, `${what}: ${k}`, SCALE[k] ?? 0);
}

test('the page loads with no console error or warning', async () => {
  const { page, messages } = await openPage(chrome.context, server.url);
  await page.waitForTimeout(500);
  await page.screenshot({ path: join(SCREENS, 'start.png'), fullPage: true });
  const bad = messages.filter((m) => ['error', 'warning', 'pageerror'].includes(m.type));
  assert.deepEqual(bad, [], `console: ${JSON.stringify(bad)}`);
  assert.match(await page.textContent('#load-status'), /Ready/);
  await page.close();
});

test('dragging the platform shows the S that `rrr3 ik` prints', async () => {
  const { page } = await openPage(chrome.context, server.url);
  const box = await page.locator('#view').boundingBox();
  const cx = Number(await page.getAttribute('#view', 'data-cx'));
  const cy = Number(await page.getAttribute('#view', 'data-cy'));
  const x0 = await value(page, 'pose-x');
  await page.mouse.move(box.x + cx, box.y + cy);
  await page.mouse.down();
  for (let k = 1; k <= 10; k++) await page.mouse.move(box.x + cx + 6 * k, box.y + cy - 4 * k);
  await page.mouse.up();
  const [x, y, a] = [await value(page, 'pose-x'), await value(page, 'pose-y'), await value(page, 'pose-alpha')];
  assert.ok(x > x0 + 0.01, `the drag moved the platform: x ${x0} -> ${x}`);
  const mode = await page.evaluate(() => window.rrr3.state.mode);
  const native = nativeIk(x, y, a, mode);
  assert.ok(native, `rrr3 ik reaches (${x}, ${y}, ${a}) in ${mode}`);
  close(await value(page, 's-value'), native.s, 1e-12, 'S');
  close(await value(page, 'det-value'), native.det_j_eta_phi, 1e-12, 'det Jηφ');
  // An unreachable pose is refused: the platform stays where it was.
  await page.mouse.move(box.x + cx + 60, box.y + cy - 40);
  await page.mouse.down();
  await page.mouse.move(box.x + 5, box.y + 5);
  await page.mouse.up();
  assert.equal(await page.getAttribute('#refusal', 'data-refused'), 'true');
  assert.match(await page.textContent('#refusal'), /Refused/);
  assert.equal(await value(page, 'pose-x'), x);
  assert.equal(await value(page, 'pose-y'), y);
  await page.close();
});

test('the mode picker moves the legs to the angles `rrr3 ik` gives', async () => {
  const { page } = await openPage(chrome.context, server.url);
  const [x, y, a] = [await value(page, 'pose-x'), await value(page, 'pose-y'), await value(page, 'pose-alpha')];
  const modes = await page.evaluate(() => [...document.querySelectorAll('input[name=mode]')].map((e) => e.value));
  assert.equal(modes.length, 8);
  let reached = 0;
  for (const mode of modes) {
    const before = await page.evaluate(() => window.rrr3.state.mode);
    await page.click(`input[name=mode][value="${mode}"]`);
    const native = nativeIk(x, y, a, mode);
    if (native === null) {
      assert.equal(await page.getAttribute('#refusal', 'data-refused'), 'true', `${mode} refused`);
      assert.equal(await page.evaluate(() => window.rrr3.state.mode), before, `${mode}: the mode stays`);
      continue;
    }
    reached++;
    assert.equal(await page.evaluate(() => window.rrr3.state.mode), mode);
    const theta = await value(page, 'theta');
    const phi = await value(page, 'phi');
    for (let i = 0; i < 3; i++) {
      close(theta[i], native.theta_rad[i], 1e-12, `${mode} θ${i + 1}`);
      close(phi[i], native.phi_rad[i], 1e-12, `${mode} φ${i + 1}`);
    }
    close(await value(page, 's-value'), native.s, 1e-12, `${mode} S`);
    // the drawn legs are that mode's: the elbows the page drew from come from the same IK
    const drawn = await page.evaluate(() => window.rrr3.state.ik.find((e) => e.mode === window.rrr3.state.mode).theta_rad);
    assert.deepEqual(drawn, theta);
  }
  assert.ok(reached >= 2, `at least two modes reach the start pose (${reached})`);
  await page.close();
});

test('Run gives the native summary: paper, servo, and a failing run (k = 0)', async () => {
  const { page } = await openPage(chrome.context, server.url);
  compareSummary(await runOnPage(page), await nativeSummary(), 'paper');
  await page.screenshot({ path: join(SCREENS, 'run.png'), fullPage: true });
  await page.click('#corridor-btn');
  await page.waitForSelector('#corridor-info[data-feasible]', { timeout: 300_000 });
  await page.locator('#corridor-view').scrollIntoViewIfNeeded();
  await page.screenshot({ path: join(SCREENS, 'corridor.png'), fullPage: true });

  await page.selectOption('#controller', 'servo');
  compareSummary(await runOnPage(page), await nativeSummary(['--controller', 'servo']), 'servo');

  await page.selectOption('#controller', 'paper');
  await page.fill('#k-num', '0');
  await page.dispatchEvent('#k-num', 'change');
  const failed = await runOnPage(page);
  const native = await nativeSummary(['--k', '0']);
  assert.equal(native.status, 'failed', 'the k = 0 run fails natively');
  compareSummary(failed, native, 'k = 0');
  assert.equal(await page.getAttribute('#run-status', 'data-status'), 'failed');
  const shown = await page.textContent('#run-status');
  assert.ok(shown.includes(native.stop_reason), `the stop reason is shown: ${shown}`);
  assert.ok(shown.includes(native.t_end_s.toFixed(4)), `the stop time is shown: ${shown}`);
  await page.close();
});

test('a bad TOML key shows its key path, as the CLI does', async () => {
  const bad = '[controller]\nkind = "paper"\nk_nmm = 100.0\n';
  const dir = await mkdtemp(join(tmpdir(), 'rrr3-bad-'));
  let cli;
  try {
    await writeFile(join(dir, 'bad.toml'), bad);
    cli = rrr3(['run', '--config', join(dir, 'bad.toml'), '--no-plots', '--out', join(dir, 'out')]);
  } finally {
    await rm(dir, { recursive: true, force: true });
  }
  assert.notEqual(cli.status, 0);
  assert.ok(cli.stderr.includes('controller.k_nmm'), `the CLI names the key: ${cli.stderr}`);
  const { page } = await openPage(chrome.context, server.url);
  await page.fill('#toml', bad);
  await page.click('#apply-toml');
  const shown = await page.textContent('#toml-error');
  assert.ok(shown.includes('controller.k_nmm'), `the page names the key: ${shown}`);
  // the same message as the CLI's (its last line after "Error: ")
  assert.ok(cli.stderr.includes(shown.trim()), `page: ${shown}\ncli: ${cli.stderr}`);
  await page.close();
});

test('the URL round-trips a scenario and the view', async () => {
  const { page } = await openPage(chrome.context, server.url);
  await page.selectOption('#controller', 'barrier');
  await page.fill('#k-num', '77.5');
  await page.dispatchEvent('#k-num', 'change');
  await page.click('input[name=mode][value="+-+"]');
  const toml = await page.evaluate(() => window.rrr3.state.session.toToml());
  assert.match(toml, /kind = "barrier"/);
  const pose = await page.evaluate(() => window.rrr3.state.pose);
  await page.waitForTimeout(400);
  const url = page.url();
  await page.close();
  const { page: again } = await openPage(chrome.context, url);
  assert.equal(await again.evaluate(() => window.rrr3.state.session.toToml()), toml);
  assert.equal(await again.inputValue('#controller'), 'barrier');
  assert.equal(Number(await again.inputValue('#k-num')), 77.5);
  assert.deepEqual(await again.evaluate(() => window.rrr3.state.pose), pose);
  await again.close();
});
