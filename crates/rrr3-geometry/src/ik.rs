//! Inverse kinematics in closed form (`docs/model.md` §2.2).

use nalgebra::Vector3;

use crate::{Configuration, GeometryError, Manipulator, Pose, Trig, WorkingMode};

/// Slack allowed at the boundary of a leg's annulus before a pose is called unreachable
/// (metres); inside it the elbow angle is clamped to 0 or π (a type-I singular leg).
pub const REACH_SLACK_M: f64 = 1e-12;

/// The offsets `R(α)·(v_i − g)` from the centroid to the platform vertices `p1, p2, p3` at
/// orientation `α` (radians).
pub fn vertex_offsets(m: &Manipulator, alpha_rad: f64) -> [[f64; 2]; 3] {
    let (s, c) = alpha_rad.sin_cos();
    offsets(m, c, s)
}

/// [`vertex_offsets`] from `cos α`, `sin α`.
#[inline]
fn offsets(m: &Manipulator, c: f64, s: f64) -> [[f64; 2]; 3] {
    let g = m.centroid_local();
    std::array::from_fn(|i| {
        let v = m.vertex(i);
        let d = [v[0] - g[0], v[1] - g[1]];
        [c * d[0] - s * d[1], s * d[0] + c * d[1]]
    })
}

/// The platform vertices `p1, p2, p3` of a pose (centroid + orientation).
pub fn platform_vertices(m: &Manipulator, pose: &Pose) -> [[f64; 2]; 3] {
    vertex_offsets(m, pose.alpha_rad).map(|o| [pose.x_m + o[0], pose.y_m + o[1]])
}

/// What one leg needs for IK at a fixed orientation.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LegIk {
    /// Base pivot `b_i`.
    base: [f64; 2],
    /// Offset `R(α)(v_i − g)` from the centroid to the vertex `p_i`.
    offset: [f64; 2],
    /// Active length `l_i`.
    l: f64,
    /// Passive length `r_i`.
    r: f64,
    /// `m_i = ±1`, the leg's working-mode sign.
    sign: f64,
}

/// Closed-form inverse kinematics at one orientation and working mode, without angles: the
/// one IK kernel of the workspace ([`inverse_kinematics`], the singularity maps and the
/// simulation's reachability check all go through it).
///
/// Built once per (manipulator, working mode, α), it holds the vertex offsets
/// `R(α)(v_i − g)`; [`OrientationIk::trig_at`] then solves every leg at a centroid `(x, y)`
/// with square roots and divisions only. With `d = p_i − b_i`,
/// `cos γ = (l² + |d|² − r²)/(2 l |d|)`, `sin γ = m_i·√(1 − cos² γ)`, the active link's
/// direction is `e(θ_i) = R(−γ)·d/|d|` (`docs/model.md` §2.2: `θ_i = atan2(d) − m_i·acos(cos γ)`), and
/// the passive link's is the unit vector of `d − l e(θ_i)`.
///
/// ```
/// use rrr3_geometry::{closure, Manipulator, OrientationIk, WorkingMode};
/// let m = Manipulator::paper();
/// let ik = OrientationIk::new(&m, WorkingMode::PAPER, 0.0);
/// let t = ik.trig_at(0.23, 0.20)?; // the paper's start pose
/// assert!(closure::singularity_s(&t) > 1.0);
/// assert!(ik.trig_at(2.0, 0.0).is_err()); // out of reach
/// # Ok::<(), rrr3_geometry::GeometryError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct OrientationIk {
    legs: [LegIk; 3],
    alpha_rad: f64,
    /// `(cos α, sin α)`.
    e_alpha: [f64; 2],
}

impl OrientationIk {
    /// The kernel at orientation `alpha_rad` in `mode`. A non-finite α is accepted here and
    /// reported by every [`OrientationIk::trig_at`] as [`GeometryError::NonFiniteInput`].
    pub fn new(m: &Manipulator, mode: WorkingMode, alpha_rad: f64) -> Self {
        let (s, c) = alpha_rad.sin_cos();
        let off = offsets(m, c, s);
        Self {
            legs: std::array::from_fn(|i| LegIk {
                base: m.base(i),
                offset: off[i],
                l: m.l(i),
                r: m.r(i),
                sign: mode.0[i].value(),
            }),
            alpha_rad,
            e_alpha: [c, s],
        }
    }

    /// The orientation α, radians.
    #[inline]
    pub fn alpha_rad(&self) -> f64 {
        self.alpha_rad
    }

    /// The offsets `R(α)(v_i − g)` from the centroid to the vertices, metres.
    #[inline]
    pub fn vertex_offsets(&self) -> [[f64; 2]; 3] {
        self.legs.map(|l| l.offset)
    }

    /// Cosines and sines of every angle of the IK solution with the centroid at `(x_m, y_m)`:
    /// θ1..3, φ1..3, α in [`Trig`]'s order.
    ///
    /// # Errors
    /// [`GeometryError::NonFiniteInput`] for a NaN or infinite `x_m`, `y_m` or α (checked in
    /// that order); [`GeometryError::Unreachable`] naming the first leg whose vertex lies
    /// outside its annulus `[|l − r|, l + r]` by more than [`REACH_SLACK_M`], or on its base
    /// pivot, and by how much.
    #[inline]
    pub fn trig_at(&self, x_m: f64, y_m: f64) -> Result<Trig, GeometryError> {
        if !(x_m.is_finite() && y_m.is_finite() && self.alpha_rad.is_finite()) {
            return Err(self.non_finite(x_m, y_m));
        }
        let mut t = Trig {
            c: [0.0; 7],
            s: [0.0; 7],
        };
        [t.c[6], t.s[6]] = self.e_alpha;
        for (i, leg) in self.legs.iter().enumerate() {
            let p = [x_m + leg.offset[0], y_m + leg.offset[1]];
            let d = [p[0] - leg.base[0], p[1] - leg.base[1]];
            let dist2 = d[0] * d[0] + d[1] * d[1];
            let dist = dist2.sqrt();
            let (l, r) = (leg.l, leg.r);
            let (lo, hi) = ((l - r).abs(), l + r);
            if !(dist >= lo - REACH_SLACK_M && dist <= hi + REACH_SLACK_M) || dist == 0.0 {
                return Err(unreachable(i, d, lo, hi));
            }
            let cg = ((l * l + dist2 - r * r) / (2.0 * l * dist)).clamp(-1.0, 1.0);
            // (1 − c)(1 + c) rather than 1 − c²: exact subtraction near a stretched or
            // folded leg, where c → ±1.
            let sg = leg.sign * ((1.0 - cg) * (1.0 + cg)).sqrt();
            let dh = [d[0] / dist, d[1] / dist];
            // e(θ) = R(−m γ)·d̂
            let et = [cg * dh[0] + sg * dh[1], cg * dh[1] - sg * dh[0]];
            let w = [d[0] - l * et[0], d[1] - l * et[1]];
            let n = (w[0] * w[0] + w[1] * w[1]).sqrt();
            // |w| = r > 0 to rounding; the guard keeps a degenerate leg finite (φ = 0, as
            // atan2(0, 0) gives).
            let u = if n > 0.0 {
                [w[0] / n, w[1] / n]
            } else {
                [1.0, 0.0]
            };
            [t.c[i], t.s[i]] = et;
            [t.c[3 + i], t.s[3 + i]] = u;
        }
        Ok(t)
    }

    #[cold]
    #[inline(never)]
    fn non_finite(&self, x_m: f64, y_m: f64) -> GeometryError {
        let (what, value) = if !x_m.is_finite() {
            ("x_m", x_m)
        } else if !y_m.is_finite() {
            ("y_m", y_m)
        } else {
            ("alpha_rad", self.alpha_rad)
        };
        GeometryError::NonFiniteInput { what, value }
    }
}

/// The error of leg `i` (0-based) with `d = p_i − b_i` out of its annulus `[lo, hi]`; the
/// distance by `hypot`, which does not overflow where `|d|²` would.
#[cold]
#[inline(never)]
fn unreachable(i: usize, d: [f64; 2], lo: f64, hi: f64) -> GeometryError {
    let dist = d[0].hypot(d[1]);
    let excess = if dist < lo { lo - dist } else { dist - hi };
    GeometryError::Unreachable {
        leg: i + 1,
        distance_m: dist,
        min_m: lo,
        max_m: hi,
        excess_m: excess,
    }
}

/// Inverse kinematics of one pose in one working mode:
/// `θ_i = atan2(d) − m_i·acos((l² + |d|² − r²)/(2 l |d|))`, `d = p_i − b_i`,
/// then `φ_i` from `p_i − b_i − l e(θ_i)`. The [`OrientationIk`] kernel, then `atan2` of each
/// angle; θ is wrapped to `(−π, π]`.
///
/// # Errors
/// [`GeometryError::Unreachable`] naming the first leg whose vertex lies outside its annulus
/// `[|l − r|, l + r]` and by how much; [`GeometryError::NonFiniteInput`] for NaN input.
pub fn inverse_kinematics(
    m: &Manipulator,
    pose: &Pose,
    mode: WorkingMode,
) -> Result<Configuration, GeometryError> {
    let t = OrientationIk::new(m, mode, pose.alpha_rad).trig_at(pose.x_m, pose.y_m)?;
    let angle = |k: usize| t.s[k].atan2(t.c[k]);
    Ok(Configuration {
        theta: Vector3::new(
            crate::wrap_angle(angle(0)),
            crate::wrap_angle(angle(1)),
            crate::wrap_angle(angle(2)),
        ),
        phi: Vector3::new(angle(3), angle(4), angle(5)),
        alpha: pose.alpha_rad,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closure;

    #[test]
    fn paper_start_pose_closes_the_loop_in_every_mode() {
        let m = Manipulator::paper();
        let pose = Pose {
            x_m: 0.23,
            y_m: 0.20,
            alpha_rad: 0.0,
        };
        for mode in WorkingMode::all() {
            let q = inverse_kinematics(&m, &pose, mode).unwrap();
            assert!(closure::loop_residual(&m, &q) < 1e-15, "{mode}");
            assert_eq!(WorkingMode::of(&q), mode);
            let pc = closure::centroid(&m, &Trig::new(&q));
            assert!((pc[0] - 0.23).abs() < 1e-15 && (pc[1] - 0.20).abs() < 1e-15);
        }
    }

    /// The kernel's cos/sin equal the angle formula of `docs/model.md` §2.2,
    /// `θ_i = atan2(d) − m_i·acos(cos γ)`, `φ_i = atan2(d − l e(θ_i))`, over a grid of
    /// centroids, orientations and all eight modes.
    #[test]
    fn kernel_equals_the_angle_formula() {
        let m = Manipulator::paper();
        let mut checked = 0;
        for mode in WorkingMode::all() {
            for ka in 0..12 {
                let alpha = -3.0 + 0.5 * ka as f64;
                let ik = OrientationIk::new(&m, mode, alpha);
                for kx in 0..40 {
                    for ky in 0..40 {
                        let (x, y) = (0.05 + 0.01 * kx as f64, 0.01 * ky as f64);
                        let Ok(t) = ik.trig_at(x, y) else { continue };
                        let off = ik.vertex_offsets();
                        let mut sin_gamma = f64::INFINITY;
                        let mut err: f64 = 0.0;
                        for i in 0..3 {
                            let b = m.base(i);
                            let d = [x + off[i][0] - b[0], y + off[i][1] - b[1]];
                            let dist = d[0].hypot(d[1]);
                            let (l, r) = (m.l(i), m.r(i));
                            let cg =
                                ((l * l + dist * dist - r * r) / (2.0 * l * dist)).clamp(-1.0, 1.0);
                            let th = d[1].atan2(d[0]) - mode.0[i].value() * cg.acos();
                            let (st, ct) = th.sin_cos();
                            let ph = (d[1] - l * st).atan2(d[0] - l * ct);
                            let (sp, cp) = ph.sin_cos();
                            sin_gamma = sin_gamma.min((1.0 - cg * cg).max(0.0).sqrt());
                            for (a, b) in [(t.c[i], ct), (t.s[i], st), (t.c[3 + i], cp)] {
                                err = err.max((a - b).abs());
                            }
                            err = err.max((t.s[3 + i] - sp).abs());
                        }
                        // Rounding of O(1) values, amplified near a stretched or folded leg,
                        // where the elbow angle has slope 1/sin γ in cos γ.
                        let tol = 64.0 * f64::EPSILON / sin_gamma.max(1e-6);
                        assert!(err <= tol, "{mode} α={alpha} ({x}, {y}): {err:e} > {tol:e}");
                        assert_eq!(WorkingMode::of_trig(&t), mode);
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 10_000, "{checked}");
    }

    #[test]
    fn non_finite_input_is_named() {
        let m = Manipulator::paper();
        let ik = OrientationIk::new(&m, WorkingMode::PAPER, 0.0);
        for (x, y, what) in [(f64::NAN, 0.2, "x_m"), (0.23, f64::INFINITY, "y_m")] {
            assert!(matches!(
                ik.trig_at(x, y),
                Err(GeometryError::NonFiniteInput { what: w, .. }) if w == what
            ));
        }
        let bad_alpha = OrientationIk::new(&m, WorkingMode::PAPER, f64::NAN);
        assert!(matches!(
            bad_alpha.trig_at(0.23, 0.2),
            Err(GeometryError::NonFiniteInput {
                what: "alpha_rad",
                ..
            })
        ));
        // Far enough out that |d|² overflows: the error still carries the finite distance.
        match ik.trig_at(1e200, 0.0) {
            Err(GeometryError::Unreachable { distance_m, .. }) => {
                assert!(distance_m.is_finite() && distance_m > 9e199);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn unreachable_pose_names_the_leg_and_distance() {
        let m = Manipulator::paper();
        let pose = Pose {
            x_m: 2.0,
            y_m: 0.0,
            alpha_rad: 0.0,
        };
        match inverse_kinematics(&m, &pose, WorkingMode::PAPER) {
            Err(GeometryError::Unreachable { leg, excess_m, .. }) => {
                assert_eq!(leg, 1);
                assert!(excess_m > 1.0);
            }
            other => panic!("{other:?}"),
        }
    }
}
