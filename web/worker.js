// The page's Web Worker: a whole run, or the corridor, computed by rrr3's Rust layers off the
// main thread, so that the page stays responsive. It converts and forwards; it computes
// nothing itself.
import init, { Session } from './pkg/rrr3_wasm.js';

const ready = init({ module_or_path: new URL('./pkg/rrr3_wasm_bg.wasm', import.meta.url) });

// The columns the page plots and replays (names of timeseries.csv).
const COLUMNS = [
  't_s', 'theta1_rad', 'theta2_rad', 'theta3_rad', 'phi1_rad', 'phi2_rad', 'phi3_rad',
  'alpha_rad', 'x_m', 'y_m', 'xd_m', 'yd_m', 's', 'det_j_eta_phi', 'tau1_nm', 'tau2_nm', 'tau3_nm',
];

function run(toml) {
  const session = Session.fromToml(toml);
  const t0 = performance.now();
  const out = session.run();
  const wallMs = performance.now() - t0;
  const columns = {};
  for (const c of COLUMNS) columns[c] = out.column(c);
  const result = {
    summary: out.summary,
    columns,
    errorNorm: out.errorNormM,
    distance: out.distanceM,
    csv: out.csv(),
    wallMs,
  };
  out.free();
  session.free();
  const transfer = [...Object.values(columns), result.errorNorm, result.distance].map((a) => a.buffer);
  return [result, transfer];
}

function corridor(toml, runAlpha) {
  const session = Session.fromToml(toml);
  const t0 = performance.now();
  const c = session.corridor(runAlpha ?? new Float64Array(0));
  const result = {
    info: c.info, values: c.values, nx: c.nx, ny: c.ny, region: c.region, zero: c.zeroCurves,
    wallMs: performance.now() - t0,
  };
  c.free();
  session.free();
  return [result, [result.values.buffer, result.zero.buffer]];
}

self.onmessage = async (ev) => {
  const { id, cmd, toml, runAlpha } = ev.data;
  try {
    await ready;
    const [result, transfer] = cmd === 'run' ? run(toml) : corridor(toml, runAlpha);
    self.postMessage({ id, ok: true, result }, transfer);
  } catch (e) {
    self.postMessage({ id, ok: false, error: String(e?.message ?? e) });
  }
};
