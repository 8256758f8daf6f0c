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
//! a profile may turn through ±π.
//!
//! **The grid is chosen from ρ.** The path is sampled at `Ns` points evenly in distance
//! (`Δs = L/(Ns − 1)`). A profile may move `w` orientation cells per path step, and the cell
//! is sized from the slope bound, `Δα = ρ·Δs/w`, so that the bound the grid applies,
//! `w·Δα/Δs`, *is* ρ: `w = max(MIN_WINDOW_CELLS, ⌈ρ·Δs/Δα_max⌉)` with
//! `Δα_max = 2π/alpha_samples`, the coarsest cell allowed. Where ρ·L covers a whole turn, α is
//! periodic and `Δα` is shrunk to the nearest divisor of 2π (the bound applied is then at most
//! `1/alpha_samples` below ρ); otherwise the grid holds only the orientations a profile can
//! reach, `|α − α_start| ≤ ρ·L` (intersected with `[lo, hi]`), which keeps it small however
//! slow the turn: at most `Ns × (2·w·(Ns − 1) + 1)` cells.
//!
//! The bottleneck (max–min) dynamic programme
//!
//! ```text
//! V[0][j] = |S[0][j]| for j = j_start, −∞ otherwise
//! V[i][j] = min(|S[i][j]|, max_{|j'−j| ≤ w} V[i−1][j'])
//! ```
//!
//! gives `m*` in `O(Ns·Nα)` with a sliding-window maximum in O(1) per cell whatever `w`
//! (van Herk / Gil–Werman), and `|S|` is evaluated only at the cells some admissible profile
//! reaches, a row at a time by [`AlphaColumn`], which shares a path point's terms over all
//! orientations. Blocked cells (unreachable, or S of the other sign) are `−∞`. A second pass,
//! restricted to the cells with `|S| ≥ m*`, maximises the sum of `|S|` along the profile and
//! keeps back-pointers: its profile attains `m*` and, away from the bottleneck, follows the
//! ridge of `|S|` instead of an arbitrary tie. The reported margin is the minimum of `|S|`
//! evaluated by IK at the reported profile's own nodes.
//!
//! **The check.** [`corridor`] solves again on a grid that differs in every discretisation:
//! half the orientation cell, one more cell per step (another slope quantisation), and the
//! path spacing that then makes the applied bound ρ again (about `2w/(w + 1)` times as many
//! path samples). It reports `converged` when the two margins agree to [`CONVERGED_TOL`].
//! The check runs the value pass only, a row at a time, so its memory is two rows.

mod dp;
mod plan;

pub use dp::{bottleneck_margin, bottleneck_profile};
pub use plan::{PLAN_CHECK_POINTS, PLAN_KNOTS, PlanInfo, abs_s_with_sign, plan_from_profile};

use std::f64::consts::TAU;

use rrr3_control::Reference;
use rrr3_geometry::{Manipulator, WorkingMode};

use crate::AnalysisError;
use crate::atlas::SField;
use crate::column::AlphaColumn;
use crate::path::{PathPoint, path_distance_at, path_points_uniform};

/// Two grid margins that differ by at most this are called converged.
pub const CONVERGED_TOL: f64 = 0.005;

/// Default `ρ`, rad per metre of path.
pub const DEFAULT_MAX_TURN_RAD_PER_M: f64 = 30.0;

/// The fewest orientation cells a profile may move per path step (`w`): the slopes a grid
/// profile can take are the multiples of `ρ/w`.
pub const MIN_WINDOW_CELLS: usize = 4;

/// The largest grid [`corridor_grid`] builds, in cells (`Ns × Nα`): 16 bytes a cell (`|S|`
/// and the second pass's score), so at most 160 MB. The defaults (400 path samples, 720
/// orientations) build at most 400 × 3193 cells (15 MB), at the slowest turns.
pub const MAX_GRID_CELLS: usize = 10_000_000;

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
    /// The coarsest orientation cell, as cells per turn (`Δα ≤ 2π/alpha_samples`, ≥ 64);
    /// the cell used is sized from ρ (see the module docs).
    pub alpha_samples: usize,
}

impl CorridorOptions {
    /// The defaults (ρ = 30 rad/m, 400 path samples, cells of at most 0.5°, α free) from a
    /// start orientation.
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
        if !(64..=16000).contains(&self.alpha_samples) {
            return bad("alpha_samples", self.alpha_samples as f64, "64 ..= 16000");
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

/// The grid a solve used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSpec {
    /// Path samples `Ns`.
    pub path_samples: usize,
    /// Path spacing `Δs`, metres.
    pub path_step_m: f64,
    /// Orientation columns `Nα` (one turn if periodic, else the reachable band).
    pub alpha_columns: usize,
    /// Orientation cell `Δα`, radians.
    pub alpha_step_rad: f64,
    /// Whether the columns are one periodic turn.
    pub periodic: bool,
    /// Cells α may move between neighbouring samples (`w`).
    pub window_cells: usize,
    /// The slope bound the grid applies, `w·Δα/Δs`, rad/m (the requested ρ where the path
    /// has no length).
    pub effective_max_turn_rad_per_m: f64,
    /// The column of the start orientation.
    pub start_column: usize,
}

impl GridSpec {
    /// The orientation `k` cells from the start, radians (`k` unwrapped).
    #[inline]
    pub fn alpha_at(&self, start_alpha_rad: f64, k: i64) -> f64 {
        start_alpha_rad + k as f64 * self.alpha_step_rad
    }

    /// Cells in the grid.
    pub fn cells(&self) -> usize {
        self.path_samples * self.alpha_columns
    }

    /// The grid for `ns` path samples over a path of length `total`, cells of at most
    /// `dalpha_max` and at least `w_min` cells per step; `capped`: refused over
    /// [`MAX_GRID_CELLS`].
    fn new(
        opts: &CorridorOptions,
        total_m: f64,
        ns: usize,
        dalpha_max: f64,
        (w_min, capped): (usize, bool),
    ) -> Result<Self, AnalysisError> {
        let rho = opts.max_turn_rad_per_m;
        let ds = total_m / (ns - 1) as f64;
        if !(ds > 0.0) {
            // A path without length: the orientation cannot change; one column.
            return Ok(Self {
                path_samples: ns,
                path_step_m: 0.0,
                alpha_columns: 1,
                alpha_step_rad: dalpha_max,
                periodic: false,
                window_cells: 0,
                effective_max_turn_rad_per_m: rho,
                start_column: 0,
            });
        }
        let x = rho * ds / dalpha_max;
        if !(x.is_finite() && x < 1e9) {
            return Err(AnalysisError::OutOfRange {
                what: "max_turn_rad_per_m × path step / orientation cell",
                value: x,
                allowed: "below 1e9 (a finite slope bound and path)",
            });
        }
        let w = w_min.max((x - 1e-9).ceil() as usize).max(1);
        let dalpha = rho * ds / w as f64;
        if capped {
            Self::with_window(opts, ns, ds, w, dalpha)
        } else {
            Ok(Self::layout(opts, ns, ds, w, dalpha))
        }
    }

    /// The grid with `w` cells per step of `dalpha` each (periodic if the cone of reachable
    /// orientations covers a turn and α is free).
    fn with_window(
        opts: &CorridorOptions,
        ns: usize,
        ds: f64,
        w: usize,
        dalpha: f64,
    ) -> Result<Self, AnalysisError> {
        let spec = Self::layout(opts, ns, ds, w, dalpha);
        if spec.cells() > MAX_GRID_CELLS {
            return Err(AnalysisError::OutOfRange {
                what: "corridor grid cells (path samples × orientation columns)",
                value: spec.cells() as f64,
                allowed: "at most 10,000,000 (fewer path_samples or alpha_samples, or a narrower alpha_range_rad)",
            });
        }
        Ok(spec)
    }

    /// [`GridSpec::with_window`] without the bound on its size.
    fn layout(opts: &CorridorOptions, ns: usize, ds: f64, w: usize, dalpha: f64) -> Self {
        // Cells a profile can move from the start over the whole path.
        let reach = w as i64 * (ns as i64 - 1);
        let (periodic, j_lo, j_hi, dalpha) = match opts.alpha_range_rad {
            None if (2 * reach + 1) as f64 * dalpha >= TAU => {
                let na = (TAU / dalpha - 1e-9).ceil();
                (true, 0, na as i64 - 1, TAU / na)
            }
            None => (false, -reach, reach, dalpha),
            Some((lo, hi)) => {
                let a = opts.start_alpha_rad;
                let j_lo = ((lo - a) / dalpha - 1e-9).ceil() as i64;
                let j_hi = ((hi - a) / dalpha + 1e-9).floor() as i64;
                (
                    false,
                    j_lo.max(-reach).min(0),
                    j_hi.min(reach).max(0),
                    dalpha,
                )
            }
        };
        let na = (j_hi - j_lo + 1) as usize;
        Self {
            path_samples: ns,
            path_step_m: ds,
            alpha_columns: na,
            alpha_step_rad: dalpha,
            periodic,
            window_cells: w,
            effective_max_turn_rad_per_m: w as f64 * dalpha / ds,
            start_column: (-j_lo) as usize,
        }
    }

    /// The check's grid: half the orientation cell, `w + 1` cells per step, and the path
    /// spacing that makes the applied bound ρ again (never above it).
    fn refined(&self, opts: &CorridorOptions, total_m: f64) -> Self {
        if self.window_cells == 0 {
            return Self {
                path_samples: 2 * self.path_samples - 1,
                ..*self
            };
        }
        let rho = opts.max_turn_rad_per_m;
        let w = self.window_cells + 1;
        let dalpha = 0.5 * self.alpha_step_rad;
        // Δs ≥ w·Δα/ρ keeps w·Δα/Δs ≤ ρ; the most samples that allows.
        let steps = ((total_m * rho / (w as f64 * dalpha)) * (1.0 + 1e-12)).floor();
        let steps = (steps as usize).max(self.path_samples);
        let ds = total_m / steps as f64;
        // The check runs the row pass only: its size is not bounded by MAX_GRID_CELLS.
        Self::layout(opts, steps + 1, ds, w, dalpha)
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
    /// `|S|` there by IK (0 where blocked).
    pub abs_s: f64,
}

/// The answer at one grid resolution.
#[derive(Debug, Clone, PartialEq)]
pub struct CorridorGrid {
    /// Whether a profile exists (`margin > 0`).
    pub feasible: bool,
    /// `m*`: the smallest `|S|`, by IK, at the nodes of [`CorridorGrid::profile`] (0 if
    /// infeasible).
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
    /// `[Ns, Nα]`: path samples and orientation columns.
    pub grid: [usize; 2],
    /// Cells α may move between neighbouring samples (`w`).
    pub window_cells: usize,
    /// `ρ` as asked, rad/m.
    pub max_turn_rad_per_m: f64,
    /// The grid in full, with the slope bound it applies.
    pub spec: GridSpec,
    /// The sign of S at the start.
    pub start_sign: f64,
}

impl CorridorGrid {
    /// The slope bound the grid applies, `w·Δα/Δs`, rad/m.
    pub fn effective_max_turn_rad_per_m(&self) -> f64 {
        self.spec.effective_max_turn_rad_per_m
    }
}

/// The full answer: the grid solution and its check on a finer, different grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Corridor {
    /// The solution at the requested grid.
    pub coarse: CorridorGrid,
    /// `m*` on the check's grid.
    pub margin_fine: f64,
    /// The check's grid.
    pub fine: GridSpec,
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

/// A grid's path points, orientations and the sign of S at the start.
struct Layout {
    spec: GridSpec,
    points: Vec<PathPoint>,
    column: AlphaColumn,
    sign: f64,
}

impl Layout {
    fn new(
        m: &Manipulator,
        mode: WorkingMode,
        reference: &Reference,
        opts: &CorridorOptions,
        spec: GridSpec,
    ) -> Self {
        let points = path_points_uniform(reference, spec.path_samples);
        let j0 = spec.start_column as i64;
        let alphas: Vec<f64> = (0..spec.alpha_columns as i64)
            .map(|j| spec.alpha_at(opts.start_alpha_rad, j - j0))
            .collect();
        let sign = SField::new(m, mode, opts.start_alpha_rad)
            .at(points[0].xy[0], points[0].xy[1])
            .map_or(0.0, f64::signum);
        Self {
            spec,
            points,
            column: AlphaColumn::new(m, mode, &alphas),
            sign,
        }
    }

    /// The value-only bottleneck pass; `keep(i, row)` sees every row it computes.
    fn bottleneck(&self, mut keep: impl FnMut(usize, &[f64])) -> Result<f64, usize> {
        let s = &self.spec;
        if self.sign == 0.0 {
            return Err(0);
        }
        dp::bottleneck_rows(
            s.path_samples,
            s.alpha_columns,
            s.start_column,
            s.window_cells,
            s.periodic,
            |i, runs, out| {
                let p = self.points[i].xy;
                for &(a, b) in runs {
                    self.column
                        .abs_s_signed(p[0], p[1], self.sign, a..b, &mut out[a..b]);
                }
                keep(i, out);
            },
        )
        .outcome
    }
}

/// Total length of the reference path, metres.
fn path_length(reference: &Reference) -> f64 {
    reference.segments().iter().map(|s| s.path.length()).sum()
}

/// Time at which the reference reaches distance `d`: the root of the monotone
/// `path_distance_at(t) − d` by the Illinois variant of regula falsi (bracketing, so it
/// cannot leave `[0, T]`; about ten evaluations where bisection took sixty), to a bracket of
/// four ulps of `T` or a residual of `1e-15` m.
fn time_at_distance(reference: &Reference, d: f64) -> f64 {
    let t_end = reference.duration_s();
    let f = |t: f64| path_distance_at(reference, t) - d;
    let (mut a, mut b) = (0.0, t_end);
    let (mut fa, mut fb) = (f(a), f(b));
    if fa >= 0.0 {
        return 0.0;
    }
    if fb <= 0.0 {
        return t_end;
    }
    let mut side = 0i8;
    for _ in 0..100 {
        if b - a <= 4.0 * f64::EPSILON * t_end {
            break;
        }
        let c = (a * fb - b * fa) / (fb - fa);
        // Rounding can put the secant point on (or past) an end: bisect instead.
        let c = if c > a && c < b { c } else { 0.5 * (a + b) };
        let fc = f(c);
        if fc.abs() <= 1e-15 {
            return c;
        }
        if fc > 0.0 {
            (b, fb) = (c, fc);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            (a, fa) = (c, fc);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
    }
    b
}

/// The grid of a corridor solve at `opts` (no solve): what [`corridor_grid`] would build.
///
/// # Errors
/// [`AnalysisError::OutOfRange`] for bad options or a grid over [`MAX_GRID_CELLS`].
pub fn grid_spec(reference: &Reference, opts: &CorridorOptions) -> Result<GridSpec, AnalysisError> {
    opts.validate()?;
    GridSpec::new(
        opts,
        path_length(reference),
        opts.path_samples,
        TAU / opts.alpha_samples as f64,
        (MIN_WINDOW_CELLS, true),
    )
}

/// The grid of [`corridor_grid`] at `opts` and the grid of [`corridor`]'s check, without
/// solving.
///
/// # Errors
/// [`AnalysisError::OutOfRange`] for bad options or a grid over [`MAX_GRID_CELLS`].
pub fn grid_specs(
    reference: &Reference,
    opts: &CorridorOptions,
) -> Result<(GridSpec, GridSpec), AnalysisError> {
    let grid = grid_spec(reference, opts)?;
    Ok((grid, grid.refined(opts, path_length(reference))))
}

/// `m*` alone at `opts` (0 if no profile passes): the value pass of [`corridor_grid`], a row
/// at a time, so that memory is a few rows whatever the grid (no [`MAX_GRID_CELLS`] bound)
/// and there is no profile to back-track. It is the grid's own value, which the margin
/// [`corridor_grid`] reports (the profile's, by IK) equals to rounding.
///
/// # Errors
/// [`AnalysisError::OutOfRange`] for bad options.
pub fn corridor_margin(
    m: &Manipulator,
    mode: WorkingMode,
    reference: &Reference,
    opts: &CorridorOptions,
) -> Result<f64, AnalysisError> {
    opts.validate()?;
    let total = path_length(reference);
    let ns = opts.path_samples;
    // The row pass stores no grid: no bound on its size.
    let spec = GridSpec::new(
        opts,
        total,
        ns,
        TAU / opts.alpha_samples as f64,
        (MIN_WINDOW_CELLS, false),
    )?;
    Ok(fine_margin(m, mode, reference, opts, spec))
}

/// The corridor at one grid resolution.
///
/// # Errors
/// [`AnalysisError::OutOfRange`] for bad options or a grid over [`MAX_GRID_CELLS`].
pub fn corridor_grid(
    m: &Manipulator,
    mode: WorkingMode,
    reference: &Reference,
    opts: &CorridorOptions,
) -> Result<CorridorGrid, AnalysisError> {
    let spec = grid_spec(reference, opts)?;
    let lay = Layout::new(m, mode, reference, opts, spec);
    let (ns, na, j0) = (spec.path_samples, spec.alpha_columns, spec.start_column);
    let mut values = vec![f64::NEG_INFINITY; ns * na];
    let first = lay.bottleneck(|i, row| values[i * na..(i + 1) * na].copy_from_slice(row));
    let fixed = {
        let mn = (0..ns)
            .map(|i| values[i * na + j0])
            .fold(f64::INFINITY, f64::min);
        if mn.is_finite() { mn } else { 0.0 }
    };
    let grid = Profiles {
        m,
        mode,
        reference,
        start_alpha_rad: opts.start_alpha_rad,
        lay: &lay,
        values: &values,
    };
    let found = match first {
        Ok(mstar) if mstar > 0.0 => grid.ridge(mstar),
        Ok(_) => grid.up_to_blockage(ns - 1),
        Err(dead_row) => grid.up_to_blockage(dead_row),
    };
    Ok(CorridorGrid {
        feasible: found.feasible,
        margin: found.margin,
        bottleneck: found.bottleneck,
        profile: found.profile,
        fixed_orientation_min_abs_s: fixed,
        grid: [ns, na],
        window_cells: spec.window_cells,
        max_turn_rad_per_m: opts.max_turn_rad_per_m,
        spec,
        start_sign: lay.sign,
    })
}

/// The profile [`corridor_grid`] reports, its tightest point, and whether it passes.
struct Found {
    feasible: bool,
    margin: f64,
    profile: Vec<CorridorSample>,
    bottleneck: CorridorSample,
}

/// A corridor grid's values after the first (bottleneck) pass, and what turns its nodes
/// back into poses on the path: the second passes of [`corridor_grid`].
struct Profiles<'a> {
    m: &'a Manipulator,
    mode: WorkingMode,
    reference: &'a Reference,
    start_alpha_rad: f64,
    lay: &'a Layout,
    /// `|S|` (signed to the start's side) of every node, row-major, `NEG_INFINITY` where the
    /// first pass did not compute it.
    values: &'a [f64],
}

impl Profiles<'_> {
    /// The node of row `i` and column `u` as a sample on the path (its `|S|` left 0).
    fn sample(&self, i: usize, u: i64) -> CorridorSample {
        let spec = &self.lay.spec;
        let p = self.lay.points[i];
        let alpha = spec.alpha_at(self.start_alpha_rad, u - spec.start_column as i64);
        CorridorSample {
            s_m: p.distance_m,
            t_s: time_at_distance(self.reference, p.distance_m),
            x_m: p.xy[0],
            y_m: p.xy[1],
            alpha_rad: alpha,
            abs_s: 0.0,
        }
    }

    /// The sample with its `|S|` by IK (0 on the other side of S = 0 from the start).
    fn by_ik(&self, mut c: CorridorSample) -> CorridorSample {
        let pose = rrr3_geometry::Pose {
            x_m: c.x_m,
            y_m: c.y_m,
            alpha_rad: c.alpha_rad,
        };
        c.abs_s = abs_s_with_sign(self.m, self.mode, &pose, self.lay.sign);
        c
    }

    /// The nodes of a back-tracked profile as samples by IK.
    fn samples(&self, columns: &[i64]) -> Vec<CorridorSample> {
        columns
            .iter()
            .enumerate()
            .map(|(i, &u)| self.by_ik(self.sample(i, u)))
            .collect()
    }

    /// A corridor of bottleneck `mstar > 0` exists. Second pass: among the profiles that
    /// keep |S| ≥ m*, the one with the largest sum of |S| (the ridge), with back-pointers.
    fn ridge(&self, mstar: f64) -> Found {
        let spec = &self.lay.spec;
        let (ns, na, j0) = (spec.path_samples, spec.alpha_columns, spec.start_column);
        let window = (spec.window_cells, spec.periodic);
        let second = dp::dp(self.values, (ns, na), j0, window, 0.0, |v, best| {
            let sum = v + best;
            if v >= mstar { sum } else { f64::NEG_INFINITY }
        });
        let Ok((_, col)) = second.outcome else {
            unreachable!("the first pass's optimal profile keeps |S| ≥ m*")
        };
        let profile = self.samples(&second.backtrack(ns - 1, col, j0));
        let b = *profile
            .iter()
            .min_by(|a, b| a.abs_s.total_cmp(&b.abs_s))
            .unwrap_or(&profile[0]);
        Found {
            feasible: b.abs_s > 0.0,
            margin: b.abs_s,
            profile,
            bottleneck: b,
        }
    }

    /// No corridor: no admissible profile reaches row `dead_row`. The best profile up to
    /// the blockage (the bottleneck pass with back-pointers over the rows before it), and
    /// the blocked row at its last α as the bottleneck.
    fn up_to_blockage(&self, dead_row: usize) -> Found {
        let spec = &self.lay.spec;
        let (na, j0) = (spec.alpha_columns, spec.start_column);
        let window = (spec.window_cells, spec.periodic);
        let (profile, alpha_u) = if dead_row == 0 {
            (Vec::new(), j0 as i64)
        } else {
            let r = dp::dp(
                &self.values[..dead_row * na],
                (dead_row, na),
                j0,
                window,
                f64::INFINITY,
                dp::fmin,
            );
            let col = match r.outcome {
                Ok((_, col)) => col,
                Err(_) => dp::argmax(r.row(r.last_live_row)).0,
            };
            let u = r.backtrack(r.last_live_row, col, j0);
            let last = *u.last().unwrap_or(&(j0 as i64));
            (self.samples(&u), last)
        };
        Found {
            feasible: false,
            margin: 0.0,
            profile,
            bottleneck: self.sample(dead_row, alpha_u),
        }
    }
}

/// `m*` on the check's grid for `coarse`'s options (value pass only; 0 if infeasible).
fn fine_margin(
    m: &Manipulator,
    mode: WorkingMode,
    reference: &Reference,
    opts: &CorridorOptions,
    fine: GridSpec,
) -> f64 {
    let lay = Layout::new(m, mode, reference, opts, fine);
    match lay.bottleneck(|_, _| {}) {
        Ok(v) if v > 0.0 => v,
        _ => 0.0,
    }
}

/// The corridor at the requested grid, checked on a finer grid that differs in path
/// spacing, orientation cell and slope quantisation (see the module docs).
///
/// # Errors
/// [`AnalysisError::OutOfRange`] for bad options or a grid over [`MAX_GRID_CELLS`].
pub fn corridor(
    m: &Manipulator,
    mode: WorkingMode,
    reference: &Reference,
    opts: &CorridorOptions,
) -> Result<Corridor, AnalysisError> {
    let coarse = corridor_grid(m, mode, reference, opts)?;
    let fine = coarse.spec.refined(opts, path_length(reference));
    let margin_fine = fine_margin(m, mode, reference, opts, fine);
    Ok(Corridor {
        converged: coarse.feasible == (margin_fine > 0.0)
            && (coarse.margin - margin_fine).abs() <= CONVERGED_TOL,
        margin_fine,
        fine,
        coarse,
        max_turn_rad_per_m: opts.max_turn_rad_per_m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_at_distance_inverts_the_time_law() {
        let r = Reference::paper_circle();
        let t_end = r.duration_s();
        for k in 0..=200 {
            let t = t_end * k as f64 / 200.0;
            let d = path_distance_at(&r, t);
            let back = time_at_distance(&r, d);
            // The cubic time law is flat at both ends (ds/dt = 0), where distance pins time
            // down only to about √(1e-15/s̈); elsewhere to rounding.
            let tol = if (5..=195).contains(&k) { 1e-11 } else { 1e-6 };
            assert!((back - t).abs() <= tol * t_end, "t {t}: {back}");
            assert!((path_distance_at(&r, back) - d).abs() <= 1e-14, "t {t}");
        }
    }
}
