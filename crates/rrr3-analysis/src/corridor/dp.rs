//! The corridor's dynamic programmes: a sliding-window maximum in O(1) per cell whatever the
//! window (van Herk / Gil–Werman), the bottleneck (max–min) pass, and the pass with
//! back-pointers that yields a profile.

/// `max(a, b)` for values that are never NaN (finite or `−∞`): the `a > b ? a : b` form
/// is one `maxsd`, where `f64::max` also handles NaN.
#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// `min(a, b)` for values that are never NaN: one `minsd`.
#[inline(always)]
pub(crate) fn fmin(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// Reused buffers of the window maximum.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    ext: Vec<f64>,
    g: Vec<f64>,
    h: Vec<f64>,
}

/// `prev` extended by `w` cells on each side (wrapped if `periodic`, else `−∞`), so that
/// the window `[j − w, j + w]` of column `j` is `ext[j ..= j + 2w]`.
fn extend(prev: &[f64], w: usize, periodic: bool, ext: &mut Vec<f64>) {
    let n = prev.len();
    ext.clear();
    ext.reserve(n + 2 * w);
    if periodic {
        // w < n here (a whole-row window is handled before): one wrap each side.
        ext.extend_from_slice(&prev[n - w..]);
        ext.extend_from_slice(prev);
        ext.extend_from_slice(&prev[..w]);
    } else {
        ext.resize(w, f64::NEG_INFINITY);
        ext.extend_from_slice(prev);
        ext.resize(n + 2 * w, f64::NEG_INFINITY);
    }
}

/// Whether the window `[j − w, j + w]` covers the whole periodic row (then it is one
/// maximum).
#[inline]
fn whole_row(n: usize, w: usize, periodic: bool) -> bool {
    periodic && 2 * w + 1 >= n
}

/// Sliding-window maximum of `prev` over `[j − w, j + w]` (circular if `periodic`) into
/// `out`. Van Herk / Gil–Werman: blocks of `k = 2w + 1` cells, a running maximum forward
/// (`g`) and backward (`h`) within each block; every window spans at most two blocks, so its
/// maximum is `max(h[j], g[j + 2w])`. Three comparisons per cell for any `w`.
pub(crate) fn window_max(prev: &[f64], w: usize, periodic: bool, out: &mut [f64], s: &mut Scratch) {
    let n = prev.len();
    if w == 0 {
        out.copy_from_slice(prev);
        return;
    }
    if whole_row(n, w, periodic) {
        let m = prev.iter().copied().fold(f64::NEG_INFINITY, fmax);
        out.fill(m);
        return;
    }
    extend(prev, w, periodic, &mut s.ext);
    let (ext, k) = (&s.ext[..], 2 * w + 1);
    let m = ext.len();
    s.g.resize(m, 0.0);
    s.h.resize(m, 0.0);
    let (g, h) = (&mut s.g[..m], &mut s.h[..m]);
    for ((gb, hb), eb) in g.chunks_mut(k).zip(h.chunks_mut(k)).zip(ext.chunks(k)) {
        let mut acc = f64::NEG_INFINITY;
        for (gp, &e) in gb.iter_mut().zip(eb) {
            acc = fmax(e, acc);
            *gp = acc;
        }
        let mut acc = f64::NEG_INFINITY;
        for (hp, &e) in hb.iter_mut().zip(eb).rev() {
            acc = fmax(e, acc);
            *hp = acc;
        }
    }
    let (g, h, out) = (&g[2 * w..2 * w + n], &h[..n], &mut out[..n]);
    for j in 0..n {
        out[j] = fmax(h[j], g[j]);
    }
}

/// The column of the window `[j − w, j + w]` of `prev` (circular if `periodic`) holding its
/// maximum, as the signed offset from `j`, preferring the smallest turn (0, −1, +1, −2, …).
/// O(w): for back-tracking one cell.
fn window_argmax_at(prev: &[f64], j: usize, w: usize, periodic: bool) -> i64 {
    let n = prev.len() as i64;
    let reach = if whole_row(prev.len(), w, periodic) {
        n / 2
    } else {
        w as i64
    };
    let (mut best, mut at) = (f64::NEG_INFINITY, 0i64);
    for a in 0..=reach {
        for d in if a == 0 { [0, 0] } else { [-a, a] } {
            let k = j as i64 + d;
            let v = if periodic {
                prev[k.rem_euclid(n) as usize]
            } else if (0..n).contains(&k) {
                prev[k as usize]
            } else {
                continue;
            };
            if v > best {
                (best, at) = (v, d);
            }
        }
    }
    at
}

/// The first column of the largest value (`(0, −∞)` for an empty or all-`−∞` row).
pub(crate) fn argmax(v: &[f64]) -> (usize, f64) {
    v.iter().copied().enumerate().fold(
        (0, f64::NEG_INFINITY),
        |a, (j, x)| if x > a.1 { (j, x) } else { a },
    )
}

/// The columns of a row that may be live: a circular span `start .. start + len` (mod `n`)
/// if periodic, else `start .. start + len` within the row. Every live cell lies inside; dead
/// cells inside are evaluated too (their `min` with `best = −∞` keeps them dead).
#[derive(Debug, Clone, Copy)]
struct Span {
    start: usize,
    len: usize,
}

impl Span {
    /// Grown by `w` cells each side: the cells whose window reaches into this span.
    fn dilated(self, w: usize, n: usize, periodic: bool) -> Span {
        if periodic {
            if self.len + 2 * w >= n {
                Span { start: 0, len: n }
            } else {
                Span {
                    start: (self.start + n - w % n) % n,
                    len: self.len + 2 * w,
                }
            }
        } else {
            let lo = self.start.saturating_sub(w);
            let hi = (self.start + self.len + w).min(n);
            Span {
                start: lo,
                len: hi - lo,
            }
        }
    }

    /// The one or two column ranges it covers.
    fn runs(self, n: usize, runs: &mut Vec<(usize, usize)>) {
        runs.clear();
        let end = self.start + self.len;
        if end <= n {
            runs.push((self.start, end));
        } else {
            runs.push((self.start, n));
            runs.push((0, end - n));
        }
    }

    /// Shrunk from both ends to the first and last cell of `row` that is live (`len = 0`:
    /// none): two short scans, as the ends are usually live.
    fn tightened(mut self, row: &[f64]) -> Span {
        let n = row.len();
        while self.len > 0 && row[self.start] == f64::NEG_INFINITY {
            self.start = (self.start + 1) % n;
            self.len -= 1;
        }
        while self.len > 0 && row[(self.start + self.len - 1) % n] == f64::NEG_INFINITY {
            self.len -= 1;
        }
        self
    }
}

/// How a value-only bottleneck pass ended.
pub(crate) struct Bottleneck {
    /// `m*`, or the first row that no admissible profile reaches.
    pub(crate) outcome: Result<f64, usize>,
}

/// The bottleneck programme `V[i][j] = min(|S[i][j]|, max_{|j'−j| ≤ w} V[i−1][j'])`,
/// `V[0][j_start] = |S[0][j_start]|`, values only, row by row: `row(i, runs, out)` fills the
/// columns of `runs` of row `i` (every other column of `out` is `−∞` and stays so). Only the
/// span from the first to the last cell some admissible profile can reach is asked for.
pub(crate) fn bottleneck_rows(
    ns: usize,
    na: usize,
    j_start: usize,
    w: usize,
    periodic: bool,
    mut row: impl FnMut(usize, &[(usize, usize)], &mut [f64]),
) -> Bottleneck {
    let mut s = Scratch::default();
    let mut runs = vec![(j_start, j_start + 1)];
    let mut vals = vec![f64::NEG_INFINITY; na];
    row(0, &runs, &mut vals);
    let mut cur = vec![f64::NEG_INFINITY; na];
    cur[j_start] = vals[j_start];
    if cur[j_start] == f64::NEG_INFINITY {
        return Bottleneck { outcome: Err(0) };
    }
    // The span of the live cells of `cur`: the next row's live cells are within w of it.
    let mut span = Span {
        start: j_start,
        len: 1,
    };
    let mut best = vec![f64::NEG_INFINITY; na];
    for i in 1..ns {
        window_max(&cur, w, periodic, &mut best, &mut s);
        span = span.dilated(w, na, periodic);
        span.runs(na, &mut runs);
        vals.fill(f64::NEG_INFINITY);
        row(i, &runs, &mut vals);
        for ((c, &v), &b) in cur.iter_mut().zip(&vals).zip(&best) {
            *c = fmin(v, b);
        }
        span = span.tightened(&cur);
        if span.len == 0 {
            return Bottleneck { outcome: Err(i) };
        }
    }
    Bottleneck {
        outcome: Ok(cur.iter().copied().fold(f64::NEG_INFINITY, fmax)),
    }
}

/// The result of a programme over a stored value grid: every live row's scores, from which
/// a profile is back-tracked.
pub(crate) struct DpResult {
    /// Best final score and its column, or the first dead row.
    pub(crate) outcome: Result<(f64, usize), usize>,
    /// `scores[i * na + j]` for the rows up to `last_live_row`.
    scores: Vec<f64>,
    na: usize,
    window: (usize, bool),
    /// The last live row.
    pub(crate) last_live_row: usize,
}

/// The programme over `ns × na` stored values with start column `j_start`:
/// `combine(value, best_predecessor)` gives a cell's score (`−∞`: dead); the start cell's
/// predecessor score is `init`; `combine(v, −∞)` must be `−∞`. The window maximum is the
/// value-only one; the profile is
/// found afterwards by [`DpResult::backtrack`], which searches one window per row.
pub(crate) fn dp(
    values: &[f64],
    (ns, na): (usize, usize),
    j_start: usize,
    window: (usize, bool),
    init: f64,
    combine: impl Fn(f64, f64) -> f64,
) -> DpResult {
    let (w, periodic) = window;
    let mut scores = vec![f64::NEG_INFINITY; ns * na];
    scores[j_start] = combine(values[j_start], init);
    let mut r = DpResult {
        outcome: Err(0),
        scores: Vec::new(),
        na,
        window,
        last_live_row: 0,
    };
    if scores[j_start] == f64::NEG_INFINITY {
        r.scores = scores;
        return r;
    }
    let mut s = Scratch::default();
    let mut best = vec![0.0; na];
    for i in 1..ns {
        let (done, rest) = scores.split_at_mut(i * na);
        window_max(&done[(i - 1) * na..], w, periodic, &mut best, &mut s);
        let row = &values[i * na..(i + 1) * na];
        let mut top = f64::NEG_INFINITY;
        // `combine(v, −∞) = −∞` for both semirings (min, and a sum over finite values), so
        // a dead predecessor needs no test.
        for ((o, &v), &b) in rest[..na].iter_mut().zip(row).zip(&best) {
            *o = combine(v, b);
            top = fmax(top, *o);
        }
        if top == f64::NEG_INFINITY {
            r.outcome = Err(i);
            r.last_live_row = i - 1;
            r.scores = scores;
            return r;
        }
    }
    let (jm, vm) = argmax(&scores[(ns - 1) * na..]);
    r.outcome = Ok((vm, jm));
    r.last_live_row = ns - 1;
    r.scores = scores;
    r
}

impl DpResult {
    /// The scores of row `i`.
    pub(crate) fn row(&self, i: usize) -> &[f64] {
        &self.scores[i * self.na..(i + 1) * self.na]
    }

    /// Columns of the profile ending at `(row, col)`, unwrapped (integers, starting at
    /// `j_start`): each cell's predecessor is a maximiser of the previous row's scores in its
    /// window, the smallest turn among equals.
    pub(crate) fn backtrack(&self, row: usize, col: usize, j_start: usize) -> Vec<i64> {
        let (w, periodic) = self.window;
        let na = self.na as i64;
        let mut u = vec![0i64; row + 1];
        let mut j = col as i64;
        u[row] = j;
        for i in (1..=row).rev() {
            let jj = j.rem_euclid(na) as usize;
            j += window_argmax_at(self.row(i - 1), jj, w, periodic);
            u[i - 1] = j;
        }
        // Row 0 is the start column modulo a whole number of turns: shift the turns away.
        let shift = u[0] - j_start as i64;
        u.iter_mut().for_each(|x| *x -= shift);
        u
    }
}

/// The bottleneck margin of a value grid and one optimal profile's columns (unwrapped,
/// starting at `j_start`), or the first path sample that no admissible profile reaches.
/// `values[i * na + j]` (`−∞`: blocked); `w`: cells α may move per sample.
pub fn bottleneck_profile(
    values: &[f64],
    ns: usize,
    na: usize,
    j_start: usize,
    w: usize,
    periodic: bool,
) -> Result<(f64, Vec<i64>), usize> {
    let r = dp(
        values,
        (ns, na),
        j_start,
        (w, periodic),
        f64::INFINITY,
        fmin,
    );
    match r.outcome {
        Ok((v, col)) => Ok((v, r.backtrack(ns - 1, col, j_start))),
        Err(row) => Err(row),
    }
}

/// The bottleneck margin of a value grid by the value-only pass (the one the corridor's
/// check runs), or the first dead row: for testing it against [`bottleneck_profile`].
pub fn bottleneck_margin(
    values: &[f64],
    ns: usize,
    na: usize,
    j_start: usize,
    w: usize,
    periodic: bool,
) -> Result<f64, usize> {
    bottleneck_rows(ns, na, j_start, w, periodic, |i, runs, out| {
        for &(a, b) in runs {
            out[a..b].copy_from_slice(&values[i * na + a..i * na + b]);
        }
    })
    .outcome
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The window maximum by a direct scan, the reference.
    fn direct(prev: &[f64], w: usize, periodic: bool) -> Vec<f64> {
        let n = prev.len() as i64;
        (0..n)
            .map(|j| {
                (-(w as i64)..=w as i64)
                    .filter_map(|d| {
                        let k = j + d;
                        if periodic {
                            Some(prev[k.rem_euclid(n) as usize])
                        } else if (0..n).contains(&k) {
                            Some(prev[k as usize])
                        } else {
                            None
                        }
                    })
                    .fold(f64::NEG_INFINITY, f64::max)
            })
            .collect()
    }

    #[test]
    fn van_herk_equals_a_direct_scan_for_every_window() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut s = Scratch::default();
        for n in 1..40 {
            for w in 0..(n + 3) {
                for periodic in [false, true] {
                    let prev: Vec<f64> = (0..n)
                        .map(|_| {
                            let u = rnd();
                            if u < 0.2 {
                                f64::NEG_INFINITY
                            } else {
                                (u * 8.0).floor()
                            }
                        })
                        .collect();
                    let want = direct(&prev, w, periodic);
                    let mut out = vec![0.0; n];
                    window_max(&prev, w, periodic, &mut out, &mut s);
                    assert_eq!(out, want, "n {n} w {w} periodic {periodic}");
                    for j in 0..n {
                        let d = window_argmax_at(&prev, j, w, periodic);
                        assert!(d.unsigned_abs() as usize <= w, "offset {d} beyond w {w}");
                        if want[j] > f64::NEG_INFINITY {
                            let k = j as i64 + d;
                            let v = if periodic {
                                prev[k.rem_euclid(n as i64) as usize]
                            } else {
                                assert!((0..n as i64).contains(&k), "offset out of the row");
                                prev[k as usize]
                            };
                            assert_eq!(v, want[j], "the offset points at the maximum");
                        }
                    }
                }
            }
        }
    }
}
