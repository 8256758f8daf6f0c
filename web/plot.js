// Drawing helpers: a colour scale and line plots on a canvas. Axis ticks and pixel positions
// are the only arithmetic here; the data come from the WebAssembly module.

/** |S| scaled to [0, 1] → an RGB triple, light (near singular) to dark blue (far). */
export function colourOfAbsS(u) {
  const t = Math.min(1, Math.max(0, u)) ** 0.6;
  const a = [246, 248, 252], b = [38, 84, 156];
  return [0, 1, 2].map((k) => Math.round(a[k] + (b[k] - a[k]) * t));
}

function niceStep(span, n) {
  const raw = span / n;
  const p = 10 ** Math.floor(Math.log10(raw));
  const m = raw / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

/**
 * Plots `series` ({ y, scale?, colour, label? }) against `x` on `canvas`, with a vertical
 * cursor at x = `cursor` (or none).
 */
export function plotSeries(canvas, { title, x, series, cursor, xlabel }) {
  const g = canvas.getContext('2d');
  const W = canvas.width, H = canvas.height;
  const L = 56, R = 10, T = 22, B = 30;
  g.clearRect(0, 0, W, H);
  g.font = '12px system-ui';
  g.fillStyle = '#1d2330';
  g.fillText(title, L, 14);
  if (!x || x.length === 0 || series.length === 0) {
    g.fillStyle = '#5d6675';
    g.fillText('Press Run.', L, T + 30);
    g.strokeStyle = '#d4d8df'; g.strokeRect(L, T, W - L - R, H - T - B);
    return;
  }
  let x0 = x[0], x1 = x[x.length - 1];
  if (x1 <= x0) x1 = x0 + 1;
  let y0 = Infinity, y1 = -Infinity;
  for (const s of series) for (const v of s.y) {
    const u = v * (s.scale ?? 1);
    if (Number.isFinite(u)) { y0 = Math.min(y0, u); y1 = Math.max(y1, u); }
  }
  if (!(y1 > y0)) { y0 -= 1; y1 += 1; }
  const pad = 0.05 * (y1 - y0); y0 -= pad; y1 += pad;
  const w = W - L - R, h = H - T - B;
  const X = (v) => L + (v - x0) / (x1 - x0) * w;
  const Y = (v) => T + h - (v - y0) / (y1 - y0) * h;
  g.strokeStyle = '#e3e6eb'; g.fillStyle = '#5d6675';
  const ys = niceStep(y1 - y0, 4);
  for (let v = Math.ceil(y0 / ys) * ys; v <= y1; v += ys) {
    g.beginPath(); g.moveTo(L, Y(v)); g.lineTo(L + w, Y(v)); g.stroke();
    g.fillText(Math.abs(v) < 1e-12 ? '0' : Number(v.toPrecision(3)).toString(), 4, Y(v) + 4);
  }
  const xs = niceStep(x1 - x0, 5);
  for (let v = Math.ceil(x0 / xs) * xs; v <= x1 + 1e-12; v += xs) {
    g.beginPath(); g.moveTo(X(v), T); g.lineTo(X(v), T + h); g.stroke();
    g.fillText(Number(v.toPrecision(3)).toString(), X(v) - 8, T + h + 14);
  }
  g.fillText(xlabel, L + w - 24, H - 2);
  if (y0 < 0 && y1 > 0) { g.strokeStyle = '#9aa3b0'; g.beginPath(); g.moveTo(L, Y(0)); g.lineTo(L + w, Y(0)); g.stroke(); }
  series.forEach((s, k) => {
    g.strokeStyle = s.colour; g.lineWidth = 1.5; g.beginPath();
    const sc = s.scale ?? 1;
    for (let i = 0; i < s.y.length; i++) {
      const px = X(x[i]), py = Y(s.y[i] * sc);
      if (i) g.lineTo(px, py); else g.moveTo(px, py);
    }
    g.stroke();
    if (s.label) { g.fillStyle = s.colour; g.fillText(s.label, L + w - 30 * (series.length - k), 14); }
  });
  g.lineWidth = 1;
  g.strokeStyle = '#1d2330'; g.strokeRect(L, T, w, h);
  if (cursor !== null && cursor !== undefined) {
    g.strokeStyle = '#111'; g.setLineDash([4, 3]);
    g.beginPath(); g.moveTo(X(cursor), T); g.lineTo(X(cursor), T + h); g.stroke();
    g.setLineDash([]);
  }
}
