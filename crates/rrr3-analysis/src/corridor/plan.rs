//! From a corridor profile to a smooth orientation plan α(t), checked by IK along the plan.

use rrr3_control::{AlphaPlan, Reference};
use rrr3_geometry::{Manipulator, Pose, WorkingMode};

use super::CorridorGrid;
use crate::AnalysisError;
use crate::atlas::SField;
use crate::path::path_distance_at;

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
