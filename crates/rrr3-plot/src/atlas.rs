//! The singularity atlas: `S` over the workspace at one orientation, and `|S|` over (path
//! position, α) for a path.
//!
//! Each grid node is one closed-form inverse kinematics (SPEC §4) in the given working mode,
//! written without angles: with `d = p_i − b_i`, the active link's direction is `d̂` turned
//! by `−m_i·γ`, `cos γ = (l² + |d|² − r²)/(2 l |d|)`, and the passive link's direction is the
//! unit vector from the elbow to `p_i`. `S` (eq. 37) is then a sum of two products of cross
//! products of unit vectors. A node whose pose is out of reach of some leg is `None`, never
//! `S = 0`.

use rrr3_control::Reference;
use rrr3_geometry::{Manipulator, Pose, REACH_SLACK_M, TWO_PI_3, WorkingMode};

use crate::PlotError;

/// A rectangle of the plane, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Left edge.
    pub x_min: f64,
    /// Right edge.
    pub x_max: f64,
    /// Bottom edge.
    pub y_min: f64,
    /// Top edge.
    pub y_max: f64,
}

impl Region {
    /// Checks that the region is finite and not empty.
    ///
    /// # Errors
    /// [`PlotError::EmptyRegion`].
    pub fn validate(&self) -> Result<(), PlotError> {
        let ok = [self.x_min, self.x_max, self.y_min, self.y_max]
            .iter()
            .all(|v| v.is_finite())
            && self.x_min < self.x_max
            && self.y_min < self.y_max;
        if ok {
            Ok(())
        } else {
            Err(PlotError::EmptyRegion {
                x_min: self.x_min,
                x_max: self.x_max,
                y_min: self.y_min,
                y_max: self.y_max,
            })
        }
    }

    /// The smallest region holding both.
    pub fn union(&self, o: &Region) -> Region {
        Region {
            x_min: self.x_min.min(o.x_min),
            x_max: self.x_max.max(o.x_max),
            y_min: self.y_min.min(o.y_min),
            y_max: self.y_max.max(o.y_max),
        }
    }

    /// Grown by `fraction` of its size on every side.
    pub fn grown(&self, fraction: f64) -> Region {
        let dx = (self.x_max - self.x_min) * fraction;
        let dy = (self.y_max - self.y_min) * fraction;
        Region {
            x_min: self.x_min - dx,
            x_max: self.x_max + dx,
            y_min: self.y_min - dy,
            y_max: self.y_max + dy,
        }
    }

    /// Grown on the shorter side so that `width/height` equals `aspect` (for equal axes).
    pub fn with_aspect(&self, aspect: f64) -> Region {
        let (w, h) = (self.x_max - self.x_min, self.y_max - self.y_min);
        let (cx, cy) = (
            0.5 * (self.x_min + self.x_max),
            0.5 * (self.y_min + self.y_max),
        );
        let (w, h) = if w / h < aspect {
            (h * aspect, h)
        } else {
            (w, w / aspect)
        };
        Region {
            x_min: cx - 0.5 * w,
            x_max: cx + 0.5 * w,
            y_min: cy - 0.5 * h,
            y_max: cy + 0.5 * h,
        }
    }

    /// A region holding every centroid position the manipulator can reach at any
    /// orientation: the union over α (every 5°) of the bounding boxes of the intersection of
    /// the three discs `|c + R(α)(v_i − g) − b_i| ≤ l_i + r_i`, grown by 4 %.
    pub fn workspace(m: &Manipulator) -> Region {
        let g = m.centroid_local();
        let mut out: Option<Region> = None;
        for k in 0..72 {
            let alpha = (k as f64).to_radians() * 5.0;
            let (s, c) = alpha.sin_cos();
            let mut r = Region {
                x_min: f64::NEG_INFINITY,
                x_max: f64::INFINITY,
                y_min: f64::NEG_INFINITY,
                y_max: f64::INFINITY,
            };
            for i in 0..3 {
                let v = m.vertex(i);
                let d = [v[0] - g[0], v[1] - g[1]];
                let off = [c * d[0] - s * d[1], s * d[0] + c * d[1]];
                let b = m.base(i);
                let reach = m.l(i) + m.r(i);
                let (cx, cy) = (b[0] - off[0], b[1] - off[1]);
                r.x_min = r.x_min.max(cx - reach);
                r.x_max = r.x_max.min(cx + reach);
                r.y_min = r.y_min.max(cy - reach);
                r.y_max = r.y_max.min(cy + reach);
            }
            if r.x_min < r.x_max && r.y_min < r.y_max {
                out = Some(match out {
                    Some(o) => o.union(&r),
                    None => r,
                });
            }
        }
        // A manipulator that reaches nowhere still gets a region to draw: its base.
        let base = || {
            let xs = [m.base(0)[0], m.base(1)[0], m.base(2)[0]];
            let ys = [m.base(0)[1], m.base(1)[1], m.base(2)[1]];
            Region {
                x_min: xs.iter().cloned().fold(f64::INFINITY, f64::min),
                x_max: xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
                y_min: ys.iter().cloned().fold(f64::INFINITY, f64::min),
                y_max: ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            }
        };
        out.unwrap_or_else(base).grown(0.04)
    }
}

/// Evaluates `S` at poses of one orientation and working mode, with the per-α work
/// (vertex offsets) done once.
#[derive(Debug, Clone)]
pub struct SField<'a> {
    m: &'a Manipulator,
    mode: [f64; 3],
    alpha: f64,
    offset: [[f64; 2]; 3],
    e_alpha: [f64; 2],
    e_alpha_2pi3: [f64; 2],
}

#[inline]
fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

impl<'a> SField<'a> {
    /// The field at orientation `alpha` (radians) in `mode`.
    pub fn new(m: &'a Manipulator, mode: WorkingMode, alpha: f64) -> Self {
        let g = m.centroid_local();
        let (s, c) = alpha.sin_cos();
        let offset = std::array::from_fn(|i| {
            let v = m.vertex(i);
            let d = [v[0] - g[0], v[1] - g[1]];
            [c * d[0] - s * d[1], s * d[0] + c * d[1]]
        });
        let (s2, c2) = (alpha + TWO_PI_3).sin_cos();
        Self {
            m,
            mode: mode.0.map(|s| s.value()),
            alpha,
            offset,
            e_alpha: [c, s],
            e_alpha_2pi3: [c2, s2],
        }
    }

    /// The orientation, radians.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// `S` at centroid `(x, y)`, or `None` if some leg cannot reach its vertex (the same
    /// test and slack as [`rrr3_geometry::inverse_kinematics`]).
    #[inline]
    pub fn at(&self, x: f64, y: f64) -> Option<f64> {
        let mut u = [[0.0; 2]; 3];
        for i in 0..3 {
            let b = self.m.base(i);
            let p = [x + self.offset[i][0], y + self.offset[i][1]];
            let d = [p[0] - b[0], p[1] - b[1]];
            let dist2 = d[0] * d[0] + d[1] * d[1];
            let dist = dist2.sqrt();
            let (l, r) = (self.m.l(i), self.m.r(i));
            if !(dist >= (l - r).abs() - REACH_SLACK_M && dist <= l + r + REACH_SLACK_M)
                || dist == 0.0
            {
                return None;
            }
            let cg = ((l * l + dist2 - r * r) / (2.0 * l * dist)).clamp(-1.0, 1.0);
            let sg = self.mode[i] * (1.0 - cg * cg).max(0.0).sqrt();
            let dh = [d[0] / dist, d[1] / dist];
            // e(θ) = R(−m γ)·d̂
            let et = [cg * dh[0] + sg * dh[1], cg * dh[1] - sg * dh[0]];
            let w = [d[0] - l * et[0], d[1] - l * et[1]];
            let n = w[0].hypot(w[1]);
            if n == 0.0 {
                return None;
            }
            u[i] = [w[0] / n, w[1] / n];
        }
        // S = sin(φ1 − α) sin(φ2 − φ3) + sin(φ1 − φ2) sin(α + 2π/3 − φ3)
        Some(
            cross(self.e_alpha, u[0]) * cross(u[2], u[1])
                + cross(u[1], u[0]) * cross(u[2], self.e_alpha_2pi3),
        )
    }
}

/// `S` at a pose in a working mode by the geometry crate (IK, then eq. 37); `None` if out
/// of reach. The reference that [`SField::at`] is tested against.
pub fn s_by_ik(m: &Manipulator, mode: WorkingMode, pose: &Pose) -> Option<f64> {
    let q = rrr3_geometry::inverse_kinematics(m, pose, mode).ok()?;
    Some(rrr3_geometry::closure::singularity_s(
        &rrr3_geometry::Trig::new(&q),
    ))
}

/// Values on a regular grid of nodes: `nx × ny`, row-major from the bottom-left node.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Region spanned by the nodes (the first and last nodes lie on its edges).
    pub region: Region,
    /// Nodes along x (≥ 2).
    pub nx: usize,
    /// Nodes along y (≥ 2).
    pub ny: usize,
    /// `values[j * nx + i]` at node `(x_i, y_j)`; `None`: unreachable.
    pub values: Vec<Option<f64>>,
}

impl Grid {
    /// x of node column `i`.
    #[inline]
    pub fn x(&self, i: usize) -> f64 {
        let r = &self.region;
        r.x_min + (r.x_max - r.x_min) * i as f64 / (self.nx - 1) as f64
    }
    /// y of node row `j`.
    #[inline]
    pub fn y(&self, j: usize) -> f64 {
        let r = &self.region;
        r.y_min + (r.y_max - r.y_min) * j as f64 / (self.ny - 1) as f64
    }
    /// The value at node `(i, j)`.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> Option<f64> {
        self.values[j * self.nx + i]
    }
    /// Largest `|value|` over the reachable nodes (0 if none).
    pub fn max_abs(&self) -> f64 {
        self.values
            .iter()
            .flatten()
            .fold(0.0, |a, v| a.max(v.abs()))
    }
    /// Fraction of nodes that are reachable.
    pub fn reachable_fraction(&self) -> f64 {
        self.values.iter().filter(|v| v.is_some()).count() as f64 / self.values.len() as f64
    }
}

/// Largest grid side accepted (a 4000 × 4000 grid is 16 M IK evaluations, ~1 s).
pub const MAX_RESOLUTION: usize = 4000;

fn check_resolution(what: &'static str, n: usize) -> Result<(), PlotError> {
    if (2..=MAX_RESOLUTION).contains(&n) {
        Ok(())
    } else {
        Err(PlotError::OutOfRange {
            what,
            value: n as f64,
            allowed: "2 ..= 4000 nodes",
        })
    }
}

/// `S(x, y)` at orientation `alpha` in `mode` over `region` on an `nx × ny` grid of nodes.
///
/// # Errors
/// [`PlotError::EmptyRegion`], [`PlotError::OutOfRange`] for a resolution outside
/// `2..=MAX_RESOLUTION`, [`PlotError::OutOfRange`] for a non-finite α.
pub fn atlas_grid(
    m: &Manipulator,
    mode: WorkingMode,
    alpha: f64,
    region: Region,
    nx: usize,
    ny: usize,
) -> Result<Grid, PlotError> {
    region.validate()?;
    check_resolution("resolution (x)", nx)?;
    check_resolution("resolution (y)", ny)?;
    if !alpha.is_finite() {
        return Err(PlotError::OutOfRange {
            what: "alpha",
            value: alpha,
            allowed: "a finite angle in radians",
        });
    }
    let field = SField::new(m, mode, alpha);
    let mut g = Grid {
        region,
        nx,
        ny,
        values: Vec::with_capacity(nx * ny),
    };
    let xs: Vec<f64> = (0..nx).map(|i| g.x(i)).collect();
    for j in 0..ny {
        let y = g.y(j);
        g.values.extend(xs.iter().map(|&x| field.at(x, y)));
    }
    Ok(g)
}

/// A point of a reference path with its distance along the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Distance along the path from its start, metres.
    pub distance_m: f64,
    /// The point, metres.
    pub xy: [f64; 2],
}

/// The geometric path of a reference, sampled at `n` points evenly in each segment's
/// parameter (for lines and arcs, evenly in length).
pub fn path_points(reference: &Reference, n: usize) -> Vec<PathPoint> {
    let segs = reference.segments();
    let total: f64 = segs.iter().map(|s| s.path.length()).sum();
    let mut out = Vec::with_capacity(n + segs.len());
    let mut before = 0.0;
    for seg in segs {
        let len = seg.path.length();
        let k = ((n as f64 * len / total.max(1e-300)).ceil() as usize).max(2);
        for j in 0..=k {
            let s = j as f64 / k as f64;
            let (p, _, _) = seg.path.eval(s);
            out.push(PathPoint {
                distance_m: before + s * len,
                xy: p,
            });
        }
        before += len;
    }
    out
}

/// Distance along the path of the reference point at time `t` (the held end after the
/// motion, the start before it).
pub fn path_distance_at(reference: &Reference, t: f64) -> f64 {
    let mut start = 0.0;
    let mut before = 0.0;
    let segs = reference.segments();
    for (k, seg) in segs.iter().enumerate() {
        let len = seg.path.length();
        if t < start + seg.duration_s || k + 1 == segs.len() {
            let u = ((t - start) / seg.duration_s).clamp(0.0, 1.0);
            let (s, _, _) = seg.scaling.eval(u);
            return before + s * len;
        }
        start += seg.duration_s;
        before += len;
    }
    before
}

/// `S` over (distance along the path, α): the map that shows where a fixed orientation meets
/// a singularity. Rows are orientations, columns path points.
#[derive(Debug, Clone, PartialEq)]
pub struct PathAlphaMap {
    /// The path points (columns).
    pub points: Vec<PathPoint>,
    /// The orientations (rows), radians, increasing.
    pub alphas_rad: Vec<f64>,
    /// `values[row * points.len() + col]` (signed S); `None`: unreachable.
    pub values: Vec<Option<f64>>,
}

impl PathAlphaMap {
    /// The map as a [`Grid`] over (distance in m, α in rad) for contouring.
    pub fn as_grid(&self) -> Grid {
        let d0 = self.points.first().map_or(0.0, |p| p.distance_m);
        let d1 = self.points.last().map_or(1.0, |p| p.distance_m);
        Grid {
            region: Region {
                x_min: d0,
                x_max: if d1 > d0 { d1 } else { d0 + 1.0 },
                y_min: self.alphas_rad[0],
                y_max: *self.alphas_rad.last().unwrap_or(&1.0),
            },
            nx: self.points.len(),
            ny: self.alphas_rad.len(),
            values: self.values.clone(),
        }
    }
}

/// `S` at `n_path` points of the reference path and `n_alpha` orientations evenly in
/// `[alpha_min, alpha_max]` (radians).
///
/// # Errors
/// [`PlotError::OutOfRange`] for a resolution outside `2..=MAX_RESOLUTION` or a bad α range.
pub fn path_alpha_map(
    m: &Manipulator,
    mode: WorkingMode,
    reference: &Reference,
    n_path: usize,
    n_alpha: usize,
    alpha_range: (f64, f64),
) -> Result<PathAlphaMap, PlotError> {
    check_resolution("resolution (path)", n_path)?;
    check_resolution("resolution (alpha)", n_alpha)?;
    let (a0, a1) = alpha_range;
    if !(a0.is_finite() && a1.is_finite() && a0 < a1) {
        return Err(PlotError::OutOfRange {
            what: "alpha range width",
            value: a1 - a0,
            allowed: "a finite range with alpha_min < alpha_max",
        });
    }
    // Evenly in distance: resample the path's points at n_path distances.
    let fine = path_points(reference, n_path * 4);
    let total = fine.last().map_or(0.0, |p| p.distance_m);
    let mut points = Vec::with_capacity(n_path);
    let mut k = 0;
    for c in 0..n_path {
        let d = total * c as f64 / (n_path - 1) as f64;
        while k + 2 < fine.len() && fine[k + 1].distance_m < d {
            k += 1;
        }
        let (p, q) = (fine[k], fine[(k + 1).min(fine.len() - 1)]);
        let w = if q.distance_m > p.distance_m {
            ((d - p.distance_m) / (q.distance_m - p.distance_m)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        points.push(PathPoint {
            distance_m: d,
            xy: [
                p.xy[0] + w * (q.xy[0] - p.xy[0]),
                p.xy[1] + w * (q.xy[1] - p.xy[1]),
            ],
        });
    }
    let alphas_rad: Vec<f64> = (0..n_alpha)
        .map(|r| a0 + (a1 - a0) * r as f64 / (n_alpha - 1) as f64)
        .collect();
    let mut values = Vec::with_capacity(n_path * n_alpha);
    for &a in &alphas_rad {
        let f = SField::new(m, mode, a);
        values.extend(points.iter().map(|p| f.at(p.xy[0], p.xy[1])));
    }
    Ok(PathAlphaMap {
        points,
        alphas_rad,
        values,
    })
}

/// A curve as a list of points.
pub type Polyline = Vec<(f64, f64)>;

/// The level-`level` curves of a grid by marching squares, as polylines in the grid's
/// coordinates. Cells with an unreachable corner are skipped, so a curve stops at the edge
/// of the reachable region. Saddle cells are resolved by the cell-centre average.
pub fn contours(grid: &Grid, level: f64) -> Vec<Polyline> {
    let (nx, ny) = (grid.nx, grid.ny);
    // Edge ids: horizontal edge from node (i, j) to (i+1, j) is 2·(j·nx + i); vertical edge
    // from (i, j) to (i, j+1) is 2·(j·nx + i) + 1.
    let h = |i: usize, j: usize| 2 * (j * nx + i);
    let v = |i: usize, j: usize| 2 * (j * nx + i) + 1;
    let point_on = |e: usize| -> (f64, f64) {
        let node = e / 2;
        let (i, j) = (node % nx, node / nx);
        let (i2, j2) = if e % 2 == 0 { (i + 1, j) } else { (i, j + 1) };
        let (a, b) = (
            grid.get(i, j).unwrap_or(level),
            grid.get(i2, j2).unwrap_or(level),
        );
        let w = if a != b {
            ((level - a) / (b - a)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        (
            grid.x(i) + w * (grid.x(i2) - grid.x(i)),
            grid.y(j) + w * (grid.y(j2) - grid.y(j)),
        )
    };
    let mut segs: Vec<(usize, usize)> = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let c = [
                grid.get(i, j),
                grid.get(i + 1, j),
                grid.get(i + 1, j + 1),
                grid.get(i, j + 1),
            ];
            let [Some(a), Some(b), Some(cc), Some(d)] = c else {
                continue;
            };
            let above = |x: f64| x > level;
            let case = (above(a) as u8)
                | ((above(b) as u8) << 1)
                | ((above(cc) as u8) << 2)
                | ((above(d) as u8) << 3);
            let (bottom, right, top, left) = (h(i, j), v(i + 1, j), h(i, j + 1), v(i, j));
            let centre_above = above(0.25 * (a + b + cc + d));
            match case {
                0 | 15 => {}
                1 | 14 => segs.push((left, bottom)),
                2 | 13 => segs.push((bottom, right)),
                3 | 12 => segs.push((left, right)),
                4 | 11 => segs.push((right, top)),
                6 | 9 => segs.push((bottom, top)),
                7 | 8 => segs.push((left, top)),
                5 => {
                    // a and cc above
                    if centre_above {
                        segs.push((left, top));
                        segs.push((bottom, right));
                    } else {
                        segs.push((left, bottom));
                        segs.push((right, top));
                    }
                }
                10 => {
                    // b and d above
                    if centre_above {
                        segs.push((left, bottom));
                        segs.push((right, top));
                    } else {
                        segs.push((left, top));
                        segs.push((bottom, right));
                    }
                }
                _ => {}
            }
        }
    }
    chain(&segs, point_on)
}

/// Joins segments that share edge points into polylines.
fn chain(segs: &[(usize, usize)], point_on: impl Fn(usize) -> (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    use std::collections::HashMap;
    let mut at: HashMap<usize, Vec<usize>> = HashMap::with_capacity(segs.len() * 2);
    for (k, &(a, b)) in segs.iter().enumerate() {
        at.entry(a).or_default().push(k);
        at.entry(b).or_default().push(k);
    }
    let mut used = vec![false; segs.len()];
    let mut out = Vec::new();
    let other = |k: usize, e: usize| if segs[k].0 == e { segs[k].1 } else { segs[k].0 };
    let next_from = |e: usize, used: &[bool]| {
        at.get(&e)
            .and_then(|l| l.iter().copied().find(|&k| !used[k]))
    };
    for start in 0..segs.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let mut line = std::collections::VecDeque::new();
        let (a, b) = segs[start];
        line.push_back(a);
        line.push_back(b);
        // forward from b
        let mut e = b;
        while let Some(k) = next_from(e, &used) {
            used[k] = true;
            e = other(k, e);
            line.push_back(e);
        }
        // backward from a
        let mut e = a;
        while let Some(k) = next_from(e, &used) {
            used[k] = true;
            e = other(k, e);
            line.push_front(e);
        }
        out.push(line.into_iter().map(&point_on).collect());
    }
    out
}
