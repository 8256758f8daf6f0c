//! The singularity atlas: `S` over the workspace at one orientation.
//!
//! Each grid node is one closed-form inverse kinematics (`docs/model.md` §2.2) in the given working mode,
//! through the geometry crate's angle-free kernel [`OrientationIk`], built once per α: with
//! `d = p_i − b_i`, the active link's direction is `d̂` turned by `−m_i·γ`,
//! `cos γ = (l² + |d|² − r²)/(2 l |d|)`, and the passive link's direction is the unit vector
//! from the elbow to `p_i`. `S` (eq. 37) then follows from those cosines and sines. A node
//! whose pose is out of reach of some leg is `None`, never `S = 0`.

use rrr3_geometry::{Manipulator, OrientationIk, Pose, Trig, WorkingMode, closure, vertex_offsets};

use crate::AnalysisError;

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
    /// [`AnalysisError::EmptyRegion`].
    pub fn validate(&self) -> Result<(), AnalysisError> {
        let ok = [self.x_min, self.x_max, self.y_min, self.y_max]
            .iter()
            .all(|v| v.is_finite())
            && self.x_min < self.x_max
            && self.y_min < self.y_max;
        if ok {
            Ok(())
        } else {
            Err(AnalysisError::EmptyRegion {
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
        let mut out: Option<Region> = None;
        for k in 0..72 {
            let alpha = (k as f64).to_radians() * 5.0;
            let offsets = vertex_offsets(m, alpha);
            let mut r = Region {
                x_min: f64::NEG_INFINITY,
                x_max: f64::INFINITY,
                y_min: f64::NEG_INFINITY,
                y_max: f64::INFINITY,
            };
            for (i, off) in offsets.iter().enumerate() {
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
/// (vertex offsets) done once: the geometry crate's IK kernel [`OrientationIk`], then eq. 37
/// ([`closure::singularity_s`]) on the cos/sin it returns.
#[derive(Debug, Clone)]
pub struct SField {
    ik: OrientationIk,
}

impl SField {
    /// The field at orientation `alpha` (radians) in `mode`.
    pub fn new(m: &Manipulator, mode: WorkingMode, alpha: f64) -> Self {
        Self {
            ik: OrientationIk::new(m, mode, alpha),
        }
    }

    /// The orientation, radians.
    pub fn alpha(&self) -> f64 {
        self.ik.alpha_rad()
    }

    /// `S` at centroid `(x, y)`, or `None` if some leg cannot reach its vertex or an input
    /// is not finite (the kernel of [`rrr3_geometry::inverse_kinematics`], same test and
    /// slack).
    #[inline]
    pub fn at(&self, x: f64, y: f64) -> Option<f64> {
        self.ik
            .trig_at(x, y)
            .ok()
            .map(|t| closure::singularity_s(&t))
    }
}

/// `S` at a pose in a working mode by the geometry crate (IK, then eq. 37); `None` if out
/// of reach. Goes through the angles (IK, then their `sin_cos`): the reference that
/// [`SField::at`] is tested against.
pub fn s_by_ik(m: &Manipulator, mode: WorkingMode, pose: &Pose) -> Option<f64> {
    let q = rrr3_geometry::inverse_kinematics(m, pose, mode).ok()?;
    Some(closure::singularity_s(&Trig::new(&q)))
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

pub(crate) fn check_resolution(what: &'static str, n: usize) -> Result<(), AnalysisError> {
    if (2..=MAX_RESOLUTION).contains(&n) {
        Ok(())
    } else {
        Err(AnalysisError::OutOfRange {
            what,
            value: n as f64,
            allowed: "2 ..= 4000 nodes",
        })
    }
}

/// `S(x, y)` at orientation `alpha` in `mode` over `region` on an `nx × ny` grid of nodes.
///
/// # Errors
/// [`AnalysisError::EmptyRegion`], [`AnalysisError::OutOfRange`] for a resolution outside
/// `2..=MAX_RESOLUTION`, [`AnalysisError::OutOfRange`] for a non-finite α.
pub fn atlas_grid(
    m: &Manipulator,
    mode: WorkingMode,
    alpha: f64,
    region: Region,
    nx: usize,
    ny: usize,
) -> Result<Grid, AnalysisError> {
    region.validate()?;
    check_resolution("resolution (x)", nx)?;
    check_resolution("resolution (y)", ny)?;
    if !alpha.is_finite() {
        return Err(AnalysisError::OutOfRange {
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
