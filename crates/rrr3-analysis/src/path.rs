//! A reference path sampled by distance, and `S` over (distance along the path, α): the map
//! that shows where a fixed orientation meets a singularity and which orientations pass.

use rrr3_control::Reference;
use rrr3_geometry::{Manipulator, WorkingMode};

use crate::AnalysisError;
use crate::atlas::{Grid, Region, SField, check_resolution};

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
                y_min: self.alphas_rad.first().copied().unwrap_or(0.0),
                y_max: *self.alphas_rad.last().unwrap_or(&1.0),
            },
            nx: self.points.len(),
            ny: self.alphas_rad.len(),
            values: self.values.clone(),
        }
    }
}

/// `n ≥ 2` points of the reference path evenly in distance along it, the first at its start
/// and the last at its end. "Distance" is each segment's parameter times its length, as in
/// [`path_distance_at`] (exact arc length for lines and arcs, the spline parameter scaled to
/// the chord-length estimate for splines); each point is the path evaluated there, not an
/// interpolation.
pub fn path_points_uniform(reference: &Reference, n: usize) -> Vec<PathPoint> {
    let segs = reference.segments();
    let lens: Vec<f64> = segs.iter().map(|s| s.path.length()).collect();
    let total: f64 = lens.iter().sum();
    let n = n.max(2);
    let mut out = Vec::with_capacity(n);
    let (mut k, mut before) = (0, 0.0);
    for c in 0..n {
        let d = total * c as f64 / (n - 1) as f64;
        while k + 1 < segs.len() && d > before + lens[k] {
            before += lens[k];
            k += 1;
        }
        let u = if lens[k] > 0.0 {
            ((d - before) / lens[k]).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (p, _, _) = segs[k].path.eval(u);
        out.push(PathPoint {
            distance_m: d,
            xy: p,
        });
    }
    out
}

/// `S` at `n_path` points of the reference path and `n_alpha` orientations evenly in
/// `[alpha_min, alpha_max]` (radians).
///
/// # Errors
/// [`AnalysisError::OutOfRange`] for a resolution outside `2..=MAX_RESOLUTION` or a bad α range.
pub fn path_alpha_map(
    m: &Manipulator,
    mode: WorkingMode,
    reference: &Reference,
    n_path: usize,
    n_alpha: usize,
    alpha_range: (f64, f64),
) -> Result<PathAlphaMap, AnalysisError> {
    check_resolution("resolution (path)", n_path)?;
    check_resolution("resolution (alpha)", n_alpha)?;
    let (a0, a1) = alpha_range;
    if !(a0.is_finite() && a1.is_finite() && a0 < a1) {
        return Err(AnalysisError::OutOfRange {
            what: "alpha range width",
            value: a1 - a0,
            allowed: "a finite range with alpha_min < alpha_max",
        });
    }
    let points = path_points_uniform(reference, n_path);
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
