// The page: draws what rrr3's Rust layers (crates/rrr3-wasm) compute and drives them. No
// kinematics, dynamics or maps here: IK, S, det Jηφ, the joints, the |S| maps and their
// S = 0 curves, the run and the corridor all come from the WebAssembly module.
import init, { Session, workingModes, paperTemplate } from './pkg/rrr3_wasm.js';
import { plotSeries, colourOfAbsS } from './plot.js';

const $ = (id) => document.getElementById(id);
const MAP_N = 200;

const state = {
  session: null,      // the current scenario (a Session)
  mode: '+-+',        // the working mode shown
  pose: null,         // { x, y, alpha } the platform is at
  ik: null,           // the eight modes' IK at the pose (parsed JSON)
  map: null,          // { nx, ny, region, values, zero, maxAbs, alpha, mode }
  mapImage: null,     // the map as a canvas of nx × ny pixels
  path: null,         // Float64Array x0, y0, …
  mech: null,         // the mechanism (parsed JSON)
  view: null,         // world → canvas transform
  run: null,          // the last run's result from the worker
  frame: null,        // the record index the scrubber is at (null: the live pose)
  corridor: null,     // the last corridor from the worker
  refused: null,      // { x, y, alpha, message } of the last refused pose
};

// ---------------------------------------------------------------------------------------
// The worker
const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
let nextId = 1;
const pending = new Map();
worker.onmessage = (ev) => {
  const { id, ok, result, error } = ev.data;
  const p = pending.get(id);
  pending.delete(id);
  if (ok) p.resolve(result); else p.reject(new Error(error));
};
function ask(cmd, payload) {
  const id = nextId++;
  return new Promise((resolve, reject) => {
    pending.set(id, { resolve, reject });
    worker.postMessage({ id, cmd, ...payload });
  });
}

// ---------------------------------------------------------------------------------------
// Formatting (display only; the full values are in each cell's data-value)
const fmt = (v, d = 5) => (Number.isFinite(v) ? v.toFixed(d) : String(v));
const fmtE = (v) => (Number.isFinite(v) ? v.toExponential(4) : String(v));
const DEG = 180 / Math.PI;
function setCell(id, text, value) {
  const el = $(id);
  el.textContent = text;
  el.dataset.value = JSON.stringify(value);
}

// ---------------------------------------------------------------------------------------
// The view: world (m) ↔ canvas (px), fitted to the workspace region and the base
function fitView() {
  const c = $('view');
  const [x0, x1, y0, y1] = state.session.workspaceRegion();
  const bx = state.mech.base_m.map((b) => b[0]);
  const by = state.mech.base_m.map((b) => b[1]);
  const xmin = Math.min(x0, ...bx) - 0.03, xmax = Math.max(x1, ...bx) + 0.03;
  const ymin = Math.min(y0, ...by) - 0.03, ymax = Math.max(y1, ...by) + 0.03;
  const scale = Math.min(c.width / (xmax - xmin), c.height / (ymax - ymin));
  const ox = (c.width - scale * (xmax - xmin)) / 2, oy = (c.height - scale * (ymax - ymin)) / 2;
  state.view = {
    scale,
    toPx: (x, y) => [ox + (x - xmin) * scale, c.height - oy - (y - ymin) * scale],
    toWorld: (px, py) => [xmin + (px - ox) / scale, ymin + (c.height - oy - py) / scale],
  };
}

// ---------------------------------------------------------------------------------------
// The |S|(x, y) map at the current α
/** The α shown: the replayed record's, or the live pose's. */
function shownAlpha() {
  return state.frame !== null && state.run ? state.run.columns.alpha_rad[state.frame] : state.pose.alpha;
}

function computeMap() {
  const { session, mode } = state;
  const alpha = shownAlpha();
  const t0 = performance.now();
  const m = session.sMap(alpha, MAP_N, mode);
  const map = {
    nx: m.nx, ny: m.ny, region: m.region, values: m.values, zero: m.zeroCurves,
    maxAbs: m.maxAbs, alpha, mode, ms: performance.now() - t0,
  };
  m.free();
  state.map = map;
  const img = document.createElement('canvas');
  img.width = map.nx; img.height = map.ny;
  const g = img.getContext('2d');
  const data = g.createImageData(map.nx, map.ny);
  for (let j = 0; j < map.ny; j++) {
    for (let i = 0; i < map.nx; i++) {
      const v = map.values[j * map.nx + i];
      const k = ((map.ny - 1 - j) * map.nx + i) * 4;   // image rows from the top
      if (Number.isNaN(v)) { data.data[k + 3] = 0; continue; }
      const [r, gg, b] = colourOfAbsS(Math.abs(v) / (map.maxAbs || 1));
      data.data[k] = r; data.data[k + 1] = gg; data.data[k + 2] = b; data.data[k + 3] = 255;
    }
  }
  g.putImageData(data, 0, 0);
  state.mapImage = img;
  $('view').dataset.mapMs = String(map.ms);
}

let mapQueued = false;
function requestMap() {
  if (mapQueued) return;
  mapQueued = true;
  requestAnimationFrame(() => { mapQueued = false; computeMap(); draw(); });
}

// ---------------------------------------------------------------------------------------
// Drawing
function polyline(g, pts, close = false) {
  g.beginPath();
  pts.forEach(([x, y], k) => { const [px, py] = state.view.toPx(x, y); if (k) g.lineTo(px, py); else g.moveTo(px, py); });
  if (close) g.closePath();
}

function drawLegs(g, base, elbows, vertices, platform, style) {
  g.save();
  g.strokeStyle = style.colour; g.lineWidth = style.width; g.globalAlpha = style.alpha;
  for (let i = 0; i < 3; i++) {
    polyline(g, [base[i], elbows[i], vertices[i]]);
    g.stroke();
  }
  if (platform) {
    polyline(g, platform, true);
    g.fillStyle = style.fill; g.fill(); g.stroke();
  }
  if (style.joints) {
    for (const p of [...base, ...elbows, ...vertices]) {
      const [px, py] = state.view.toPx(p[0], p[1]);
      g.beginPath(); g.arc(px, py, 3.5, 0, 2 * Math.PI); g.fillStyle = '#fff'; g.fill(); g.stroke();
    }
  }
  g.restore();
}

function draw() {
  const c = $('view');
  const g = c.getContext('2d');
  g.clearRect(0, 0, c.width, c.height);
  const { map, view, mech } = state;
  // the map over its region
  if (map && state.mapImage) {
    const [x0, x1, y0, y1] = map.region;
    const [px0, py1] = view.toPx(x0, y1);
    const [px1, py0] = view.toPx(x1, y0);
    g.imageSmoothingEnabled = true;
    g.drawImage(state.mapImage, px0, py1, px1 - px0, py0 - py1);
    g.save(); g.strokeStyle = '#d62728'; g.lineWidth = 1.6;
    let open = false;
    g.beginPath();
    for (let k = 0; k < map.zero.length; k += 2) {
      const x = map.zero[k], y = map.zero[k + 1];
      if (Number.isNaN(x)) { open = false; continue; }
      const [px, py] = view.toPx(x, y);
      if (open) g.lineTo(px, py); else { g.moveTo(px, py); open = true; }
    }
    g.stroke(); g.restore();
  }
  // the task path
  if (state.path) {
    const pts = [];
    for (let k = 0; k < state.path.length; k += 2) pts.push([state.path[k], state.path[k + 1]]);
    g.save(); g.strokeStyle = '#2a9d4b'; g.lineWidth = 2; g.setLineDash([6, 4]);
    polyline(g, pts); g.stroke(); g.restore();
  }
  // the base triangle
  g.save(); g.strokeStyle = '#9aa3b0'; g.setLineDash([3, 3]);
  polyline(g, mech.base_m, true); g.stroke(); g.restore();
  for (const b of mech.base_m) {
    const [px, py] = view.toPx(b[0], b[1]);
    g.fillStyle = '#1d2330'; g.fillRect(px - 6, py - 6, 12, 12);
  }
  // the mechanism: a run's frame, or the live pose in every mode
  if (state.frame !== null && state.run) {
    const cols = state.run.columns, i = state.frame;
    const q = ['theta1_rad', 'theta2_rad', 'theta3_rad', 'phi1_rad', 'phi2_rad', 'phi3_rad', 'alpha_rad'].map((n) => cols[n][i]);
    const j = state.session.joints(Float64Array.from(q));
    const el = [[j[0], j[1]], [j[2], j[3]], [j[4], j[5]]];
    const vx = [[j[6], j[7]], [j[8], j[9]], [j[10], j[11]]];
    drawLegs(g, mech.base_m, el, vx, vx, { colour: '#1d2330', width: 3, alpha: 1, fill: 'rgba(31,95,191,0.35)', joints: true });
    const [px, py] = view.toPx(cols.x_m[i], cols.y_m[i]);
    g.beginPath(); g.arc(px, py, 4, 0, 2 * Math.PI); g.fillStyle = '#1f5fbf'; g.fill();
    const [dx, dy] = view.toPx(cols.xd_m[i], cols.yd_m[i]);
    g.beginPath(); g.arc(dx, dy, 4, 0, 2 * Math.PI); g.strokeStyle = '#2a9d4b'; g.lineWidth = 2; g.stroke();
  } else if (state.ik) {
    for (const e of state.ik) {
      if (!e.ok || e.mode === state.mode) continue;
      drawLegs(g, mech.base_m, e.elbows_m, e.vertices_m, null, { colour: '#6b7585', width: 1.5, alpha: 0.35 });
    }
    const cur = state.ik.find((e) => e.mode === state.mode);
    if (cur && cur.ok) {
      drawLegs(g, mech.base_m, cur.elbows_m, cur.vertices_m, cur.platform_m, { colour: '#1d2330', width: 3, alpha: 1, fill: 'rgba(31,95,191,0.35)', joints: true });
    }
    const [px, py] = view.toPx(state.pose.x, state.pose.y);
    g.beginPath(); g.arc(px, py, 5, 0, 2 * Math.PI); g.fillStyle = '#1f5fbf'; g.fill();
    c.dataset.cx = String(px * c.clientWidth / c.width);
    c.dataset.cy = String(py * c.clientHeight / c.height);
  }
  // a refused pose: a red cross where the platform was asked to go
  if (state.refused && state.frame === null) {
    const [px, py] = view.toPx(state.refused.x, state.refused.y);
    g.save(); g.strokeStyle = '#b3261e'; g.lineWidth = 3;
    g.beginPath(); g.moveTo(px - 8, py - 8); g.lineTo(px + 8, py + 8); g.moveTo(px + 8, py - 8); g.lineTo(px - 8, py + 8); g.stroke();
    g.restore();
  }
  // scale bar
  const [sx, sy] = [20, c.height - 20];
  g.save(); g.strokeStyle = '#1d2330'; g.lineWidth = 2;
  g.beginPath(); g.moveTo(sx, sy); g.lineTo(sx + 0.1 * view.scale, sy); g.stroke();
  g.fillStyle = '#1d2330'; g.font = '12px system-ui'; g.fillText('0.1 m', sx, sy - 6);
  const replay = state.frame !== null && state.run;
  g.fillText(replay
    ? `replay: t = ${fmt(state.run.columns.t_s[state.frame], 3)} s, α = ${fmt(shownAlpha() * DEG, 1)}°, mode ${state.mode} (drag to leave)`
    : `α = ${fmt(state.pose.alpha * DEG, 1)}°, mode ${state.mode}`, sx, 18);
  g.restore();
}

// ---------------------------------------------------------------------------------------
// The pose: IK in every mode; an unreachable pose is refused (the platform stays)
function showPose() {
  const cur = state.ik.find((e) => e.mode === state.mode);
  setCell('pose-x', `${fmt(state.pose.x, 4)} m`, state.pose.x);
  setCell('pose-y', `${fmt(state.pose.y, 4)} m`, state.pose.y);
  setCell('pose-alpha', `${fmt(state.pose.alpha * DEG, 2)}°`, state.pose.alpha);
  setCell('theta', cur.theta_rad.map((v) => fmt(v, 4)).join(', ') + ' rad', cur.theta_rad);
  setCell('phi', cur.phi_rad.map((v) => fmt(v, 4)).join(', ') + ' rad', cur.phi_rad);
  setCell('s-value', fmtE(cur.s), cur.s);
  setCell('det-value', fmtE(cur.det_j_eta_phi), cur.det_j_eta_phi);
  $('alpha').value = String(state.pose.alpha * DEG);
  $('alpha-out').textContent = `${fmt(state.pose.alpha * DEG, 1)}°`;
  for (const e of state.ik) {
    const input = document.querySelector(`input[name=mode][value="${e.mode}"]`);
    input.checked = e.mode === state.mode;
    input.parentElement.title = e.ok ? `S = ${fmtE(e.s)}` : e.error;
    input.parentElement.style.opacity = e.ok ? '1' : '0.45';
  }
}

/** Moves the platform to (x, y, α) in the current mode if it can; returns whether it did. */
function tryPose(x, y, alpha, mode = state.mode) {
  const ik = JSON.parse(state.session.ik(x, y, alpha));
  const cur = ik.find((e) => e.mode === mode);
  if (!cur.ok) {
    state.refused = { x, y, alpha, message: cur.error };
    $('refusal').textContent = `Refused: (${fmt(x, 4)}, ${fmt(y, 4)}) m at α = ${fmt(alpha * DEG, 1)}° is out of reach in mode ${mode}: ${cur.error}`;
    $('refusal').dataset.refused = 'true';
    draw();
    return false;
  }
  const alphaChanged = !state.map || alpha !== state.map.alpha || mode !== state.map.mode;
  state.refused = null;
  $('refusal').textContent = '';
  $('refusal').dataset.refused = 'false';
  state.pose = { x, y, alpha };
  state.mode = mode;
  state.ik = ik;
  state.frame = null;
  showPose();
  if (alphaChanged || !state.map) requestMap(); else draw();
  return true;
}

// ---------------------------------------------------------------------------------------
// The scenario and the URL
function setSession(session, { keepText = false, resetPose = true } = {}) {
  if (state.session) state.session.free();
  state.session = session;
  state.mech = JSON.parse(session.mechanism());
  state.path = session.pathPolyline(400);
  if (!keepText) $('toml').value = session.toToml();
  $('toml-error').textContent = '';
  $('controller').value = JSON.parse(session.get('controller.kind'));
  const k = JSON.parse(session.get('controller.k_nm'));
  $('k').value = String(k); $('k-num').value = String(k);
  const speed = JSON.parse(session.get('path.mean_speed_m_s'));
  $('speed').value = String(speed ?? ''); $('speed-num').value = speed === null ? '' : String(speed);
  $('speed').disabled = $('speed-num').disabled = speed === null;
  fitView();
  if (resetPose) {
    const [x, y, a] = state.mech.start;
    if (!state.pose) state.pose = { x, y, alpha: a };
    if (!tryPose(x, y, a, session.workingMode)) {
      // the start is not reachable: show the refusal, keep a pose to draw around
      state.pose = { x, y, alpha: a };
    }
  } else {
    tryPose(state.pose.x, state.pose.y, state.pose.alpha, state.mode);
  }
  state.run = null; state.frame = null; state.corridor = null;
  $('dl-csv').disabled = true;
  $('scrub').disabled = true;
  $('run-status').textContent = ''; $('run-status').className = '';
  $('summary').innerHTML = '';
  drawPlots(); drawCorridor();
  updateUrl();
}

function updateUrl() {
  const p = new URLSearchParams();
  p.set('mode', state.mode);
  if (state.pose) { p.set('x', String(state.pose.x)); p.set('y', String(state.pose.y)); p.set('alpha', String(state.pose.alpha)); }
  p.set('scenario', state.session.toToml());
  const url = `${location.pathname}#${p.toString()}`;
  history.replaceState(null, '', url);
  $('permalink').href = url;
}
let urlTimer = null;
function updateUrlSoon() { clearTimeout(urlTimer); urlTimer = setTimeout(updateUrl, 250); }

function changeKey(key, value) {
  try {
    const next = state.session.withSet(key, value);
    setSession(next, { resetPose: false });
  } catch (e) {
    $('toml-error').textContent = String(e.message ?? e);
  }
}

function download(name, text, type) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

// ---------------------------------------------------------------------------------------
// Run, replay, plots
const PLOTS = [
  ['plot-alpha', 'α(t), deg', (r) => [{ y: r.columns.alpha_rad, scale: DEG, colour: '#1f5fbf' }]],
  ['plot-s', 'S(t)', (r) => [{ y: r.columns.s, colour: '#d62728' }]],
  ['plot-tau', 'τ(t), N·m', (r) => [
    { y: r.columns.tau1_nm, colour: '#1f5fbf', label: 'τ1' },
    { y: r.columns.tau2_nm, colour: '#e07b00', label: 'τ2' },
    { y: r.columns.tau3_nm, colour: '#2a9d4b', label: 'τ3' }]],
  ['plot-e', 'tracking error |e|(t), mm', (r) => [{ y: r.errorNorm, scale: 1000, colour: '#6b3fa0' }]],
];

function drawPlots() {
  for (const [id, title, series] of PLOTS) {
    const r = state.run;
    plotSeries($(id), {
      title,
      x: r ? r.columns.t_s : null,
      series: r ? series(r) : [],
      cursor: r && state.frame !== null ? r.columns.t_s[state.frame] : null,
      xlabel: 't, s',
    });
  }
}

function showSummary(s) {
  const rows = [
    ['status', s.status], ['stop_reason', s.stop_reason], ['stop_detail', s.stop_detail],
    ['t_end_s', s.t_end_s], ['s_min_abs', s.s_min_abs], ['t_s_min_abs_s', s.t_s_min_abs_s],
    ['alpha_min_rad', s.alpha_min_rad], ['alpha_max_rad', s.alpha_max_rad], ['e_max_m', s.e_max_m],
    ['steps', s.steps], ['records', s.records],
  ];
  const t = $('summary');
  t.innerHTML = '';
  for (const [k, v] of rows) {
    const tr = document.createElement('tr');
    const th = document.createElement('th'); th.textContent = k;
    const td = document.createElement('td'); td.id = `summary-${k}`;
    td.textContent = typeof v === 'number' ? (Number.isInteger(v) ? String(v) : v.toPrecision(6)) : String(v);
    td.dataset.value = JSON.stringify(v);
    tr.append(th, td); t.append(tr);
  }
}

async function doRun() {
  const toml = state.session.toToml();
  $('run').disabled = true;
  $('run-status').className = '';
  $('run-status').textContent = 'running in a Web Worker…';
  try {
    const r = await ask('run', { toml });
    r.summaryObj = JSON.parse(r.summary);
    state.run = r;
    const s = r.summaryObj;
    const el = $('run-status');
    el.className = s.status;
    el.dataset.status = s.status;
    el.textContent = s.status === 'completed'
      ? `completed: ${fmt(s.t_end_s, 4)} s in ${fmt(r.wallMs / 1000, 3)} s wall`
      : `failed at t = ${fmt(s.t_end_s, 4)} s: ${s.stop_reason} — ${s.stop_detail}`;
    showSummary(s);
    const n = r.columns.t_s.length;
    $('scrub').max = String(Math.max(0, n - 1));
    $('scrub').disabled = n === 0;
    $('scrub').value = String(Math.max(0, n - 1));
    state.frame = n ? n - 1 : null;
    $('dl-csv').disabled = false;
    updateScrub();
    if (state.corridor) await doCorridor();
  } catch (e) {
    $('run-status').className = 'failed';
    $('run-status').textContent = `cannot run: ${e.message}`;
  } finally {
    $('run').disabled = false;
  }
}

/** The readouts at the replayed record: what the run's CSV row holds. */
function showFrame() {
  const c = state.run.columns, i = state.frame;
  const th = [c.theta1_rad[i], c.theta2_rad[i], c.theta3_rad[i]];
  const ph = [c.phi1_rad[i], c.phi2_rad[i], c.phi3_rad[i]];
  setCell('pose-x', `${fmt(c.x_m[i], 4)} m`, c.x_m[i]);
  setCell('pose-y', `${fmt(c.y_m[i], 4)} m`, c.y_m[i]);
  setCell('pose-alpha', `${fmt(c.alpha_rad[i] * DEG, 2)}°`, c.alpha_rad[i]);
  setCell('theta', th.map((v) => fmt(v, 4)).join(', ') + ' rad', th);
  setCell('phi', ph.map((v) => fmt(v, 4)).join(', ') + ' rad', ph);
  setCell('s-value', fmtE(c.s[i]), c.s[i]);
  setCell('det-value', fmtE(c.det_j_eta_phi[i]), c.det_j_eta_phi[i]);
  $('alpha').value = String(c.alpha_rad[i] * DEG);
  $('alpha-out').textContent = `${fmt(c.alpha_rad[i] * DEG, 1)}°`;
}

function updateScrub() {
  if (!state.run) return;
  state.frame = Number($('scrub').value);
  $('scrub-out').textContent = `${fmt(state.run.columns.t_s[state.frame] ?? 0, 3)} s`;
  showFrame();
  requestMap();
  drawPlots(); drawCorridor();
}

// ---------------------------------------------------------------------------------------
// The corridor
async function doCorridor() {
  $('corridor-btn').disabled = true;
  $('corridor-status').textContent = 'computing in the Web Worker…';
  try {
    const runAlpha = state.run ? state.run.columns.alpha_rad.slice() : new Float64Array(0);
    const c = await ask('corridor', { toml: state.session.toToml(), runAlpha });
    c.infoObj = JSON.parse(c.info);
    state.corridor = c;
    const i = c.infoObj;
    $('corridor-status').textContent = `${fmt(c.wallMs / 1000, 2)} s`;
    $('corridor-info').textContent = i.feasible
      ? `A corridor exists: margin m* = ${fmt(i.margin, 4)} on ${i.grid[0]} × ${i.grid[1]} (${fmt(i.margin_fine, 4)} on the finer grid, ${i.converged ? 'converged' : 'NOT converged'}); bottleneck at s = ${fmt(i.bottleneck.s_m, 4)} m, α = ${fmt(i.bottleneck.alpha_rad * DEG, 1)}°. Fixed α: min |S| = ${fmt(i.fixed_orientation_min_abs_s, 4)}.`
      : `No corridor: blocked at s = ${fmt(i.bottleneck.s_m, 4)} m (t = ${fmt(i.bottleneck.t_s, 3)} s). Fixed α: min |S| = ${fmt(i.fixed_orientation_min_abs_s, 4)}.`;
    $('corridor-info').dataset.feasible = String(i.feasible);
    drawCorridor();
  } catch (e) {
    $('corridor-status').textContent = `cannot compute the corridor: ${e.message}`;
  } finally {
    $('corridor-btn').disabled = false;
  }
}

function drawCorridor() {
  const c = $('corridor');
  const g = c.getContext('2d');
  g.clearRect(0, 0, c.width, c.height);
  const cor = state.corridor;
  const L = 60, R = 150, T = 14, B = 40;
  const w = c.width - L - R, h = c.height - T - B;
  g.font = '12px system-ui'; g.fillStyle = '#5d6675';
  if (!cor) { g.fillText('Press “Compute the corridor”.', L, T + 20); return; }
  const [s0, s1, a0, a1] = cor.region;
  const X = (s) => L + (s - s0) / (s1 - s0) * w;
  const Y = (a) => T + h - (a - a0) / (a1 - a0) * h;
  let max = 0;
  for (const v of cor.values) if (!Number.isNaN(v)) max = Math.max(max, Math.abs(v));
  const img = document.createElement('canvas');
  img.width = cor.nx; img.height = cor.ny;
  const ig = img.getContext('2d');
  const data = ig.createImageData(cor.nx, cor.ny);
  for (let j = 0; j < cor.ny; j++) for (let i = 0; i < cor.nx; i++) {
    const v = cor.values[j * cor.nx + i];
    const k = ((cor.ny - 1 - j) * cor.nx + i) * 4;
    if (Number.isNaN(v)) { data.data[k + 3] = 0; continue; }
    const [r, gg, b] = colourOfAbsS(Math.abs(v) / (max || 1));
    data.data[k] = r; data.data[k + 1] = gg; data.data[k + 2] = b; data.data[k + 3] = 255;
  }
  ig.putImageData(data, 0, 0);
  g.fillStyle = '#eceef2'; g.fillRect(L, T, w, h);
  g.drawImage(img, L, T, w, h);
  const line = (xs, ys, colour, width, dash = []) => {
    g.save(); g.strokeStyle = colour; g.lineWidth = width; g.setLineDash(dash); g.beginPath();
    let open = false;
    for (let k = 0; k < xs.length; k++) {
      if (Number.isNaN(xs[k]) || Number.isNaN(ys[k])) { open = false; continue; }
      if (open) g.lineTo(X(xs[k]), Y(ys[k])); else { g.moveTo(X(xs[k]), Y(ys[k])); open = true; }
    }
    g.stroke(); g.restore();
  };
  const zx = [], zy = [];
  for (let k = 0; k < cor.zero.length; k += 2) { zx.push(cor.zero[k]); zy.push(cor.zero[k + 1]); }
  line(zx, zy, '#d62728', 1.4);
  const p = cor.infoObj.profile;
  line(p.s_m, p.alpha_rad.map((a) => a * DEG), '#ffffff', 4);
  line(p.s_m, p.alpha_rad.map((a) => a * DEG), '#111111', 2);
  if (state.run) {
    const d = state.run.distance, al = state.run.columns.alpha_rad;
    line(Array.from(d), Array.from(al, (a) => a * DEG), '#e07b00', 2, [6, 3]);
    if (state.frame !== null) {
      g.beginPath(); g.arc(X(d[state.frame]), Y(al[state.frame] * DEG), 5, 0, 2 * Math.PI);
      g.fillStyle = '#e07b00'; g.fill();
    }
  }
  // axes
  g.strokeStyle = '#1d2330'; g.strokeRect(L, T, w, h);
  g.fillStyle = '#1d2330';
  for (let k = 0; k <= 5; k++) {
    const s = s0 + (s1 - s0) * k / 5;
    g.fillText(s.toFixed(3), X(s) - 14, T + h + 16);
  }
  const step = (a1 - a0) > 300 ? 90 : 45;
  for (let a = Math.ceil(a0 / step) * step; a <= a1; a += step) {
    g.fillText(`${a}°`, L - 40, Y(a) + 4);
    g.beginPath(); g.moveTo(L - 4, Y(a)); g.lineTo(L, Y(a)); g.stroke();
  }
  g.fillText('distance along the path, m', L + w / 2 - 70, c.height - 6);
  const key = [['#111111', 'optimal profile'], ['#e07b00', 'the run’s α'], ['#d62728', 'S = 0']];
  key.forEach(([col, label], k) => {
    g.fillStyle = col; g.fillRect(L + w + 12, T + 10 + 18 * k, 16, 3);
    g.fillStyle = '#1d2330'; g.fillText(label, L + w + 34, T + 14 + 18 * k);
  });
  g.fillText('|S| (darker: larger)', L + w + 12, T + 80);
}

// ---------------------------------------------------------------------------------------
// Input
function setupInput() {
  const c = $('view');
  let dragging = false;
  const world = (ev) => {
    const r = c.getBoundingClientRect();
    return state.view.toWorld((ev.clientX - r.left) * c.width / r.width, (ev.clientY - r.top) * c.height / r.height);
  };
  c.addEventListener('pointerdown', (ev) => {
    dragging = true; c.classList.add('dragging'); c.setPointerCapture(ev.pointerId);
    const [x, y] = world(ev);
    tryPose(x, y, state.pose.alpha);
  });
  c.addEventListener('pointermove', (ev) => {
    if (!dragging) return;
    const [x, y] = world(ev);
    tryPose(x, y, state.pose.alpha);
  });
  const end = () => { if (dragging) { dragging = false; c.classList.remove('dragging'); updateUrlSoon(); } };
  c.addEventListener('pointerup', end);
  c.addEventListener('pointercancel', end);
  c.addEventListener('wheel', (ev) => {
    ev.preventDefault();
    const step = (ev.deltaY > 0 ? -1 : 1) * (ev.shiftKey ? 5 : 1) * Math.PI / 180;
    tryPose(state.pose.x, state.pose.y, state.pose.alpha + step);
    updateUrlSoon();
  }, { passive: false });
  $('alpha').addEventListener('input', () => {
    tryPose(state.pose.x, state.pose.y, Number($('alpha').value) / DEG);
    updateUrlSoon();
  });
  const modes = $('modes');
  for (const m of workingModes()) {
    const label = document.createElement('label');
    const input = document.createElement('input');
    input.type = 'radio'; input.name = 'mode'; input.value = m; input.id = `mode-${m}`;
    input.addEventListener('change', () => {
      if (!tryPose(state.pose.x, state.pose.y, state.pose.alpha, m)) {
        document.querySelector(`input[name=mode][value="${state.mode}"]`).checked = true;
      }
      updateUrlSoon();
    });
    label.append(input, ` ${m}`);
    modes.append(label);
  }
  $('apply-toml').addEventListener('click', () => {
    try { setSession(Session.fromToml($('toml').value), { keepText: true }); } catch (e) { $('toml-error').textContent = String(e.message ?? e); }
  });
  $('upload').addEventListener('change', async () => {
    const f = $('upload').files[0];
    if (!f) return;
    $('toml').value = await f.text();
    $('apply-toml').click();
  });
  $('paper').addEventListener('click', () => { $('toml').value = paperTemplate(); $('apply-toml').click(); });
  $('controller').addEventListener('change', () => changeKey('controller.kind', JSON.stringify($('controller').value)));
  const number = (v) => { const n = Number(v); return Number.isInteger(n) ? n.toFixed(1) : String(n); };
  $('k').addEventListener('change', () => changeKey('controller.k_nm', number($('k').value)));
  $('k-num').addEventListener('change', () => changeKey('controller.k_nm', number($('k-num').value)));
  $('speed').addEventListener('change', () => changeKey('path.mean_speed_m_s', number($('speed').value)));
  $('speed-num').addEventListener('change', () => changeKey('path.mean_speed_m_s', number($('speed-num').value)));
  $('run').addEventListener('click', doRun);
  $('scrub').addEventListener('input', updateScrub);
  $('corridor-btn').addEventListener('click', doCorridor);
  $('dl-toml').addEventListener('click', () => download('scenario.toml', state.session.toToml(), 'application/toml'));
  $('dl-csv').addEventListener('click', () => state.run && download('timeseries.csv', state.run.csv, 'text/csv'));
}

// ---------------------------------------------------------------------------------------
async function main() {
  await init({ module_or_path: new URL('./pkg/rrr3_wasm_bg.wasm', import.meta.url) });
  setupInput();
  const p = new URLSearchParams(location.hash.slice(1));
  let session = null;
  if (p.has('scenario')) {
    try { session = Session.fromToml(p.get('scenario')); } catch (e) { $('toml-error').textContent = `The link's scenario: ${e.message ?? e}`; }
  }
  const fromLink = session !== null;
  if (!session) { session = Session.paper(); }
  setSession(session);
  if (!fromLink) $('toml').value = paperTemplate();
  if (fromLink && p.has('x')) {
    tryPose(Number(p.get('x')), Number(p.get('y')), Number(p.get('alpha')), p.get('mode') || state.mode);
  }
  document.querySelector(`input[name=mode][value="${state.mode}"]`).checked = true;
  updateUrl();
  $('run').disabled = false;
  $('load-status').textContent = 'Ready: rrr3 compiled to WebAssembly.';
  document.body.dataset.ready = 'true';
  // for web/tests and web/bench.mjs: the module's objects (the page computes nothing itself)
  window.rrr3 = { state, ask, Session, tryPose, computeMap };
}

main().catch((e) => {
  $('load-status').textContent = `Could not start: ${e.message ?? e}`;
  $('load-status').classList.add('error');
});
