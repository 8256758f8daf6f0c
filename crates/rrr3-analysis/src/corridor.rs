//! The orientation corridor: can *any* orientation profile take the path through without
//! meeting `S = 0`, and with what margin?
//!
//! For a path `pc(s)` (s: distance along the path) the best achievable margin is
//!
//! ```text
//! m* = max over profiles α(s) of  min over s of |S(pc(s), α(s))|
//! ```
//!
//! subject to `α(0) = α_start`, `|dα/ds| ≤ ρ`, every pose reachable in the working mode, S
//! keeping its start sign, and (optionally) `α ∈ [lo, hi]`; without a range α is periodic, so
//! a profile may turn through ±π. On a grid of `Ns` path samples × `Nα` orientations per turn
//! (anchored at `α_start`), the slope bound lets α move by at most
//! `w = ⌊ρ·Δs/Δα⌋` cells between neighbouring samples, and the bottleneck (max–min) dynamic
//! programme
//!
//! ```text
//! V[0][j] = |S[0][j]| for j = j_start, −∞ otherwise
//! V[i][j] = min(|S[i][j]|, max_{|j'−j| ≤ w} V[i−1][j'])
//! ```
//!
//! gives `m* = max_j V[Ns−1][j]` in `O(Ns·Nα)` with a sliding-window maximum (a monotone
//! deque). Blocked cells (unreachable, or S of the other sign) are `−∞`. Back-tracking the
//! argmax gives one optimal profile; a second pass, restricted to the cells with
//! `|S| ≥ m*`, maximises the sum of `|S|` along the profile, so that away from the
//! bottleneck the profile follows the ridge of `|S|` instead of an arbitrary tie.
//!
//! The grid margin is a discrete estimate: [`corridor`] solves again at twice the resolution
//! in both directions and says whether the two agree to [`CONVERGED_TOL`].

use rrr3_control::{AlphaPlan, Reference};
use rrr3_geometry::{Manipulator, Pose, WorkingMode};

use crate::AnalysisError;
use crate::atlas::SField;
use crate::path::{PathPoint, path_distance_at, path_points_uniform};

/// Two grid margins that differ by at most this are called converged.
pub const CONVERGED_TOL: f64 = 0.005;

/// Default `ρ`, rad per metre of path.
pub const DEFAULT_MAX_TURN_RAD_PER_M: f64 = 30.0;

/// What a corridor is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorridorOptions {
    /// The start orientation α(0), radians.
    pub start_alpha_rad: f64,
    /// `ρ`: the largest `|dα/ds|`, rad/m.
    pub max_turn_rad_per_m: f64,
    /// Optional confinement `[lo, hi]` of α (radians, unwrapped); `None`: periodic.
    pub alpha_range_rad: Option<(f64, f64)>,
    /// Path samples `Ns` (≥ 2).
    pub path_samples: usize,
    /// Orientation samples per turn `Nα` (≥ 8).
    pub alpha_samples: usize,
}

impl CorridorOptions {
    /// The defaults (ρ = 30 rad/m, 400 × 720, α free) from a start orientation.
    pub fn new(start_alpha_rad: f64) -> Self {
        Self {
            start_alpha_rad,
            max_turn_rad_per_m: DEFAULT_MAX_TURN_RAD_PER_M,
            alpha_range_rad: None,
            path_samples: 400,
            alpha_samples: 720,
        }
    }

    fn validate(&self) -> Result<(), AnalysisError> {
        let bad = |what: &'static str, value: f64, allowed: &'static str| {
            Err(AnalysisError::OutOfRange {
                what,
                value,
                allowed,
            })
        };
        if !self.start_alpha_rad.is_finite() {
            return bad("start alpha", self.start_alpha_rad, "a finite angle");
        }
        if !(self.max_turn_rad_per_m.is_finite() && self.max_turn_rad_per_m > 0.0) {
            return bad(
                "max_turn_rad_per_m",
                self.max_turn_rad_per_m,
                "a finite number > 0 (rad/m)",
            );
        }
        if !(2..=8000).contains(&self.path_samples) {
            return bad("path_samples", self.path_samples as f64, "2 ..= 8000");
        }
        if !(8..=16000).contains(&self.alpha_samples) {
            return bad("alpha_samples", self.alpha_samples as f64, "8 ..= 16000");
        }
        if let Some((lo, hi)) = self.alpha_range_rad {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return bad("alpha_range_rad width", hi - lo, "finite lo < hi");
            }
            if !(lo <= self.start_alpha_rad && self.start_alpha_rad <= hi) {
                return bad(
                    "start alpha",
                    self.start_alpha_rad,
                    "inside alpha_range_rad",
                );
            }
        }
        Ok(())
    }
}

/// One point of a profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorridorSample {
    /// Distance along the path, metres.
    pub s_m: f64,
    /// Time at which the reference reaches it, seconds.
    pub t_s: f64,
    /// Centroid x, metres.
    pub x_m: f64,
    /// Centroid y, metres.
    pub y_m: f64,
    /// Orientation, radians (unwrapped along the profile).
    pub alpha_rad: f64,
    /// `|S|` there (0 where blocked).
    pub abs_s: f64,
}

/// The answer at one grid resolution.
#[derive(Debug, Clone, PartialEq)]
pub struct CorridorGrid {
    /// Whether a profile exists (`margin > 0`).
    pub feasible: bool,
    /// `m*` on this grid (0 if infeasible).
    pub margin: f64,
    /// Where the optimal profile is tightest; if infeasible, the first path sample that no
    /// admissible profile reaches (with the α of the best profile one sample before).
    pub bottleneck: CorridorSample,
    /// The profile: optimal (and ridge-following) if feasible; else the best profile up to
    /// the blockage.
    pub profile: Vec<CorridorSample>,
    /// `min |S|` along the path with α held at the start value, or 0 where that leaves the
    /// reachable region or changes the sign of S.
    pub fixed_orientation_min_abs_s: f64,
    /// `[Ns, Nα]`.
    pub grid: [usize; 2],
    /// Cells α may move between neighbouring samples (`w`).
    pub window_cells: usize,
    /// `ρ`, rad/m.
    pub max_turn_rad_per_m: f64,
    /// The sign of S at the start.
    pub start_sign: f64,
}

/// The full answer: the grid solution and its check at twice the resolution.
#[derive(Debug, Clone, PartialEq)]
pub struct Corridor {
    /// The solution at the requested grid.
    pub coarse: CorridorGrid,
    /// `m*` at twice the resolution (`2·Ns − 1` samples, `2·Nα` orientations).
    pub margin_fine: f64,
    /// Whether the two margins agree to [`CONVERGED_TOL`] (and both grids agree on
    /// feasibility).
    pub converged: bool,
    /// `ρ`, rad/m.
    pub max_turn_rad_per_m: f64,
}

impl Corridor {
    /// Whether a corridor exists (on the requested grid).
    pub fn feasible(&self) -> bool {
        self.coarse.feasible
    }
    /// `m*` on the requested grid.
    pub fn margin(&self) -> f64 {
        self.coarse.margin
    }
}

/// `|S|` on the grid, with blocked cells as `−∞`: `values[i * na + j]` at path sample `i`
/// and orientation `α_start + (j + j0)·Δα`.
struct ValueGrid {
    values: Vec<f64>,
    ns: usize,
    na: usize,
    /// Index of the start orientation.
    j_start: usize,
    /// α of column 0, radians (unwrapped).
    alpha0: f64,
    dalpha: f64,
    periodic: bool,
}

impl ValueGrid {
    fn build(
        m: &Manipulator,
        mode: WorkingMode,
        points: &[PathPoint],
        opts: &CorridorOptions,
        n_turn: usize,
    ) -> (Self, f64) {
        let dalpha = std::f64::consts::TAU / n_turn as f64;
        let a_start = opts.start_alpha_rad;
        let (periodic, j_lo, na) = match opts.alpha_range_rad {
            None => (true, 0i64, n_turn),
            Some((lo, hi)) => {
                let j_lo = ((lo - a_start) / dalpha - 1e-9).ceil() as i64;
                let j_hi = ((hi - a_start) / dalpha + 1e-9).floor() as i64;
                (false, j_lo, (j_hi - j_lo + 1).max(1) as usize)
            }
        };
        let alpha0 = a_start + j_lo as f64 * dalpha;
        let j_start = (-j_lo) as usize;
        let ns = points.len();
        // The start sign: S at the first point and the start orientation.
        let sign = SField::new(m, mode, a_start)
            .at(points[0].xy[0], points[0].xy[1])
            .map_or(0.0, f64::signum);
        let mut values = vec![f64::NEG_INFINITY; ns * na];
        if sign != 0.0 {
            for j in 0..na {
                let f = SField::new(m, mode, alpha0 + j as f64 * dalpha);
                for (i, p) in points.iter().enumerate() {
                    if let Some(s) = f.at(p.xy[0], p.xy[1])
                        && s * sign > 0.0
                    {
                        values[i * na + j] = s.abs();
                    }
                }
            }
        }
        (
            Self {
                values,
                ns,
                na,
                j_start,
                alpha0,
                dalpha,
                periodic,
            },
            sign,
        )
    }

    #[inline]
    fn row(&self, i: usize) -> &[f64] {
        &self.values[i * self.na..(i + 1) * self.na]
    }
}

/// The result of one dynamic programme over a value grid.
pub(crate) struct DpResult {
    /// Best final score and its column, or the first dead row.
    pub(crate) outcome: Result<(f64, usize), usize>,
    /// `from[i * na + j]`: signed column offset `j' − j` of the predecessor of `(i, j)`.
    from: Vec<i32>,
    /// The last row's (or the last live row's) scores.
    last_live: Vec<f64>,
    last_live_row: usize,
}

/// Sliding-window maximum of `prev` with window `[j − w, j + w]` (circular if `periodic`):
/// writes the maximum and the signed offset of its argmax.
pub(crate) fn window_max(
    prev: &[f64],
    w: usize,
    periodic: bool,
    out: &mut [f64],
    arg: &mut [i32],
    ext: &mut Vec<f64>,
) {
    let n = prev.len();
    if periodic && 2 * w + 1 >= n {
        // The window is the whole row: one maximum, reached by the shortest offset.
        let (jm, vm) =
            prev.iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |a, (j, v)| if v > a.1 { (j, v) } else { a },
                );
        for j in 0..n {
            out[j] = vm;
            let mut d = (jm as i64 - j as i64).rem_euclid(n as i64);
            if d > n as i64 / 2 {
                d -= n as i64;
            }
            arg[j] = d as i32;
        }
        return;
    }
    // The row extended by w cells on each side (wrapped, or −∞ past a non-periodic edge), so
    // that the window of column j is ext[j .. j + 2w].
    ext.clear();
    ext.extend((0..n + 2 * w).map(|k| {
        let k = k as i64 - w as i64;
        if periodic {
            prev[k.rem_euclid(n as i64) as usize]
        } else if (0..n as i64).contains(&k) {
            prev[k as usize]
        } else {
            f64::NEG_INFINITY
        }
    }));
    if w <= DIRECT_SCAN_MAX_WINDOW {
        // Small windows (the usual case: w = 3 at the default grid): scan them, preferring
        // the smallest turn among equal maxima so that profiles stay straight where they can.
        for j in 0..n {
            let win = &ext[j..=j + 2 * w];
            let (mut bd, mut bv) = (0i32, win[w]);
            for d in 1..=w {
                for (off, v) in [(d as i32, win[w + d]), (-(d as i32), win[w - d])] {
                    if v > bv {
                        (bd, bv) = (off, v);
                    }
                }
            }
            out[j] = bv;
            arg[j] = bd;
        }
        return;
    }
    // Large windows: a monotone deque of positions in ext with decreasing values.
    let mut dq: std::collections::VecDeque<usize> =
        std::collections::VecDeque::with_capacity(2 * w + 2);
    for k in 0..n + 2 * w {
        let v = ext[k];
        while dq.back().is_some_and(|&b| ext[b] <= v) {
            dq.pop_back();
        }
        dq.push_back(k);
        if k >= 2 * w {
            let j = k - 2 * w;
            while dq.front().is_some_and(|&f| f < j) {
                dq.pop_front();
            }
            let f = *dq.front().unwrap_or(&(j + w));
            out[j] = ext[f];
            arg[j] = f as i32 - (j + w) as i32;
        }
    }
}

/// Windows up to this many cells each side are scanned directly; wider ones use the deque.
const DIRECT_SCAN_MAX_WINDOW: usize = 12;

/// The dynamic programme over `ns × na` values with start column `j_start`:
/// `combine(value, best_predecessor)` gives a cell's score (`−∞`: dead); the start cell's
/// predecessor score is `init`.
#[allow(
    clippy::too_many_arguments,
    reason = "internal: the grid and the semiring"
)]
pub(crate) fn dp(
    values: &[f64],
    ns: usize,
    na: usize,
    j_start: usize,
    w: usize,
    periodic: bool,
    init: f64,
    combine: impl Fn(f64, f64) -> f64,
) -> DpResult {
    let mut from = vec![0i32; ns * na];
    let mut cur = vec![f64::NEG_INFINITY; na];
    cur[j_start] = combine(values[j_start], init);
    if cur[j_start] == f64::NEG_INFINITY {
        return DpResult {
            outcome: Err(0),
            from,
            last_live: cur,
            last_live_row: 0,
        };
    }
    let mut best = vec![0.0; na];
    let mut next = vec![0.0; na];
    let mut ext = Vec::with_capacity(na + 2 * w);
    for i in 1..ns {
        window_max(
            &cur,
            w,
            periodic,
            &mut best,
            &mut from[i * na..(i + 1) * na],
            &mut ext,
        );
        let row = &values[i * na..(i + 1) * na];
        let mut alive = false;
        for j in 0..na {
            next[j] = if best[j] == f64::NEG_INFINITY {
                f64::NEG_INFINITY
            } else {
                combine(row[j], best[j])
            };
            alive |= next[j] > f64::NEG_INFINITY;
        }
        if !alive {
            return DpResult {
                outcome: Err(i),
                from,
                last_live: cur,
                last_live_row: i - 1,
            };
        }
        std::mem::swap(&mut cur, &mut next);
    }
    let (jm, vm) = argmax(&cur);
    DpResult {
        outcome: Ok((vm, jm)),
        from,
        last_live: cur,
        last_live_row: ns - 1,
    }
}

fn argmax(v: &[f64]) -> (usize, f64) {
    v.iter().copied().enumerate().fold(
        (0, f64::NEG_INFINITY),
        |a, (j, x)| if x > a.1 { (j, x) } else { a },
    )
}

impl DpResult {
    /// Columns of the profile ending at `(row, col)`, unwrapped (integers, start at
    /// `j_start`).
    pub(crate) fn backtrack(&self, row: usize, col: usize, na: usize, j_start: usize) -> Vec<i64> {
        let mut u = vec![0i64; row + 1];
        let mut j = col as i64;
        u[row] = j;
        for i in (1..=row).rev() {
            let d = self.from[i * na + j.rem_euclid(na as i64) as usize] as i64;
            j += d;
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
        ns,
        na,
        j_start,
        w,
        periodic,
        f64::INFINITY,
        f64::min,
    );
    match r.outcome {
        Ok((v, col)) => Ok((v, r.backtrack(ns - 1, col, na, j_start))),
        Err(row) => Err(row),
    }
}

/// Time at which the reference reaches distance `d` (bisection on the monotone time law).
fn time_at_distance(reference: &Reference, d: f64) -> f64 {
    let t_end = reference.duration_s();
    let (mut lo, mut hi) = (0.0, t_end);
    if path_distance_at(reference, 0.0) >= d {
        return 0.0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if path_distance_at(reference, mid) < d {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The corridor at one grid resolution.
///
/// # Errors
/// [`AnalysisError::OutOfRange`] for bad options.
pub fn corridor_grid(
    m: &Manipulator,
    mode: WorkingMode,
    reference: &Reference,
    opts: &CorridorOptions,
) -> Result<CorridorGrid, AnalysisError> {
    opts.validate()?;
    let points = path_points_uniform(reference, opts.path_samples);
    let (g, sign) = ValueGrid::build(m, mode, &points, opts, opts.alpha_samples);
    let total = points.last().map_or(0.0, |p| p.distance_m);
    let ds = total / (g.ns - 1) as f64;
    let w = ((opts.max_turn_rad_per_m * ds / g.dalpha) + 1e-9).floor() as usize;
    let w = w.min(g.na);
    let sample = |i: usize, u: i64| -> CorridorSample {
        let p = points[i];
        let j = if g.periodic {
            u.rem_euclid(g.na as i64) as usize
        } else {
            u.clamp(0, g.na as i64 - 1) as usize
        };
        let v = g.row(i)[j];
        CorridorSample {
            s_m: p.distance_m,
            t_s: time_at_distance(reference, p.distance_m),
            x_m: p.xy[0],
            y_m: p.xy[1],
            alpha_rad: g.alpha0 + u as f64 * g.dalpha,
            abs_s: if v.is_finite() { v } else { 0.0 },
        }
    };
    let fixed = {
        let col = (0..g.ns).map(|i| g.row(i)[g.j_start]);
        let mn = col.fold(f64::INFINITY, f64::min);
        if mn.is_finite() { mn } else { 0.0 }
    };
    let first = dp(
        &g.values,
        g.ns,
        g.na,
        g.j_start,
        w,
        g.periodic,
        f64::INFINITY,
        f64::min,
    );
    let (feasible, margin, profile, bottleneck) = match first.outcome {
        Ok((mstar, _)) if mstar > 0.0 => {
            // Second pass: the ridge-following profile among those that keep |S| ≥ m*.
            let thr = mstar * (1.0 - 1e-12);
            let second = dp(
                &g.values,
                g.ns,
                g.na,
                g.j_start,
                w,
                g.periodic,
                0.0,
                |v, best| {
                    if v >= thr {
                        v + best
                    } else {
                        f64::NEG_INFINITY
                    }
                },
            );
            let (res, col) = match second.outcome {
                Ok((_, col)) => (&second, col),
                // Cannot happen (the first pass's profile is admissible); fall back to it.
                Err(_) => (&first, first.outcome.map_or(0, |(_, c)| c)),
            };
            let u = res.backtrack(g.ns - 1, col, g.na, g.j_start);
            let profile: Vec<CorridorSample> =
                u.iter().enumerate().map(|(i, &u)| sample(i, u)).collect();
            let b = *profile
                .iter()
                .min_by(|a, b| a.abs_s.total_cmp(&b.abs_s))
                .unwrap_or(&profile[0]);
            (true, mstar, profile, b)
        }
        _ => {
            let (dead_row, last_row) = match first.outcome {
                Err(r) => (r, first.last_live_row),
                Ok(_) => (g.ns - 1, g.ns - 1),
            };
            let (col, _) = argmax(&first.last_live);
            let profile: Vec<CorridorSample> = if dead_row == 0 {
                Vec::new()
            } else {
                first
                    .backtrack(last_row, col, g.na, g.j_start)
                    .iter()
                    .enumerate()
                    .map(|(i, &u)| sample(i, u))
                    .collect()
            };
            let alpha_u = if dead_row == 0 {
                g.j_start as i64
            } else {
                first.backtrack(last_row, col, g.na, g.j_start)[last_row]
            };
            let mut b = sample(dead_row, alpha_u);
            b.abs_s = 0.0;
            (false, 0.0, profile, b)
        }
    };
    Ok(CorridorGrid {
        feasible,
        margin,
        bottleneck,
        profile,
        fixed_orientation_min_abs_s: fixed,
        grid: [g.ns, opts.alpha_samples],
        window_cells: w,
        max_turn_rad_per_m: opts.max_turn_rad_per_m,
        start_sign: sign,
    })
}

/// The corridor at the requested grid, checked at twice its resolution.
///
/// # Errors
/// [`AnalysisError::OutOfRange`] for bad options.
pub fn corridor(
    m: &Manipulator,
    mode: WorkingMode,
    reference: &Reference,
    opts: &CorridorOptions,
) -> Result<Corridor, AnalysisError> {
    let coarse = corridor_grid(m, mode, reference, opts)?;
    let fine_opts = CorridorOptions {
        path_samples: 2 * opts.path_samples - 1,
        alpha_samples: 2 * opts.alpha_samples,
        ..*opts
    };
    let fine = corridor_grid(m, mode, reference, &fine_opts)?;
    Ok(Corridor {
        converged: coarse.feasible == fine.feasible
            && (coarse.margin - fine.margin).abs() <= CONVERGED_TOL,
        margin_fine: fine.margin,
        coarse,
        max_turn_rad_per_m: opts.max_turn_rad_per_m,
    })
}

/// How a profile was turned into a smooth plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanInfo {
    /// Gaussian smoothing width used, in plan knots (0: none).
    pub smoothing_knots: f64,
    /// `min |S|` along the smooth plan, checked by IK at [`PLAN_CHECK_POINTS`] instants
    /// (0 if some instant is unreachable or has the other sign of S).
    pub min_abs_s: f64,
    /// Where that minimum is, seconds.
    pub t_min_s: f64,
}

/// Knots of a plan over the motion.
pub const PLAN_KNOTS: usize = 240;
/// Instants at which a plan's |S| is checked.
pub const PLAN_CHECK_POINTS: usize = 2000;

/// A C²-smooth orientation plan α(t) from a feasible corridor profile: the profile is mapped
/// to time by the path's time law at [`PLAN_KNOTS`] instants, smoothed by a Gaussian (odd
/// reflection at the ends, so α(0) stays the start orientation), and interpolated by
/// [`AlphaPlan`]'s clamped cubic spline. |S| is then checked along the smooth plan (not
/// assumed): the widest smoothing whose plan keeps `min |S| ≥ 0.95·m*` is taken, else the
/// plan with the largest min |S|.
///
/// # Errors
/// [`AnalysisError::NoProfile`] for an empty profile; a plan error from the control layer.
pub fn plan_from_profile(
    m: &Manipulator,
    mode: WorkingMode,
    reference: &Reference,
    grid: &CorridorGrid,
) -> Result<(AlphaPlan, PlanInfo), AnalysisError> {
    let prof = &grid.profile;
    if prof.len() < 2 {
        return Err(AnalysisError::NoProfile);
    }
    let t_end = reference.duration_s();
    let n = PLAN_KNOTS;
    let times: Vec<f64> = (0..n).map(|k| t_end * k as f64 / (n - 1) as f64).collect();
    // α at each knot: the profile (piecewise linear in distance) at the reference's distance.
    let raw: Vec<f64> = times
        .iter()
        .map(|&t| {
            let d = path_distance_at(reference, t);
            let k = prof
                .partition_point(|p| p.s_m <= d)
                .clamp(1, prof.len() - 1);
            let (a, b) = (prof[k - 1], prof[k]);
            let w = if b.s_m > a.s_m {
                ((d - a.s_m) / (b.s_m - a.s_m)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            a.alpha_rad + w * (b.alpha_rad - a.alpha_rad)
        })
        .collect();
    let check = |plan: &AlphaPlan| -> (f64, f64) {
        let mut worst = (f64::INFINITY, 0.0);
        for k in 0..=PLAN_CHECK_POINTS {
            let t = t_end * k as f64 / PLAN_CHECK_POINTS as f64;
            let r = reference.at(t).r;
            let a = plan.at(t).alpha_rad;
            let v = SField::new(m, mode, a)
                .at(r[0], r[1])
                .filter(|s| s * grid.start_sign > 0.0)
                .map_or(0.0, f64::abs);
            if v < worst.0 {
                worst = (v, t);
            }
        }
        worst
    };
    let mut best: Option<(AlphaPlan, PlanInfo)> = None;
    for sigma in [12.0, 8.0, 5.0, 3.0, 2.0, 1.0, 0.0] {
        let smooth = gaussian_odd(&raw, sigma);
        let plan = AlphaPlan::new(&times, &smooth)?;
        let (min_abs_s, t_min_s) = check(&plan);
        let info = PlanInfo {
            smoothing_knots: sigma,
            min_abs_s,
            t_min_s,
        };
        if min_abs_s >= 0.95 * grid.margin {
            return Ok((plan, info));
        }
        if best.as_ref().is_none_or(|b| min_abs_s > b.1.min_abs_s) {
            best = Some((plan, info));
        }
    }
    best.ok_or(AnalysisError::NoProfile)
}

/// Gaussian smoothing of width `sigma` samples with odd reflection at both ends (the end
/// values are kept exactly).
fn gaussian_odd(x: &[f64], sigma: f64) -> Vec<f64> {
    let n = x.len() as i64;
    if sigma <= 0.0 || n < 3 {
        return x.to_vec();
    }
    let r = (3.0 * sigma).ceil() as i64;
    let kernel: Vec<f64> = (-r..=r)
        .map(|k| (-0.5 * (k as f64 / sigma).powi(2)).exp())
        .collect();
    let norm: f64 = kernel.iter().sum();
    let at = |k: i64| -> f64 {
        if k < 0 {
            2.0 * x[0] - x[(-k).min(n - 1) as usize]
        } else if k >= n {
            2.0 * x[(n - 1) as usize] - x[(2 * (n - 1) - k).max(0) as usize]
        } else {
            x[k as usize]
        }
    };
    (0..n)
        .map(|i| {
            (-r..=r)
                .zip(&kernel)
                .map(|(k, w)| w * at(i + k))
                .sum::<f64>()
                / norm
        })
        .collect()
}

/// `|S|` at a pose in a mode with the given sign, for checking plans and runs (0 if the pose
/// is unreachable or S has the other sign).
pub fn abs_s_with_sign(m: &Manipulator, mode: WorkingMode, pose: &Pose, sign: f64) -> f64 {
    SField::new(m, mode, pose.alpha_rad)
        .at(pose.x_m, pose.y_m)
        .filter(|s| s * sign > 0.0)
        .map_or(0.0, f64::abs)
}
