//! The orientation servo: a reactive law that turns the platform toward the nearest ridge of
//! `|S|` on the fibre of the current centroid, with the tracking task untouched.

use nalgebra::Vector3;
use rrr3_geometry::{Manipulator, OrientationIk, WorkingMode, closure};

use crate::controller::{Tracking, tracking_acceleration};
use crate::{ControlError, ControlInput, ControlOutput, Controller, Gains};

/// Where the uphill walk on one fibre ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ridge {
    /// The orientation of the nearest local maximum of `|S|`, radians (parabola-refined).
    pub alpha_rad: f64,
    /// `|S|` at the best grid point of the walk.
    pub abs_s: f64,
    /// Grid steps walked from the start orientation (signed: + is counter-clockwise).
    pub steps: i64,
}

/// The nearest local maximum of `|S|` over α at centroid `xy`, walking uphill from `alpha`
/// on a grid of `n_scan` orientations per turn. Only orientations reachable in `mode` whose S
/// has the sign `sign` count; the walk stops at the first that is not, or at the first
/// local maximum, so it never crosses a low-|S| valley toward a higher but farther ridge.
/// `None` if `alpha` itself is not such an orientation.
pub fn nearest_ridge(
    m: &Manipulator,
    mode: WorkingMode,
    xy: [f64; 2],
    alpha: f64,
    sign: f64,
    n_scan: usize,
) -> Option<Ridge> {
    let h = std::f64::consts::TAU / n_scan.max(8) as f64;
    // The workspace's IK kernel: the cos/sin of every angle straight from the pose, with no
    // angles (and no sin_cos of them) in between.
    let f = |a: f64| -> Option<f64> {
        let t = OrientationIk::new(m, mode, a).trig_at(xy[0], xy[1]).ok()?;
        let s = closure::singularity_s(&t);
        (s * sign > 0.0).then_some(s.abs())
    };
    let f0 = f(alpha)?;
    let fp = f(alpha + h);
    let fm = f(alpha - h);
    let up = |v: Option<f64>| v.is_some_and(|v| v > f0);
    let dir = if up(fp) && (fm.is_none() || fp >= fm) {
        1.0
    } else if up(fm) {
        -1.0
    } else {
        // Already at a maximum of the grid: refine with the two neighbours.
        let delta = parabola(fm, f0, fp);
        return Some(Ridge {
            alpha_rad: alpha + h * delta,
            abs_s: f0,
            steps: 0,
        });
    };
    let (mut before, mut cur) = (Some(f0), if dir > 0.0 { fp } else { fm }.unwrap_or(f0));
    let mut j: i64 = 1;
    let after = loop {
        let next = f(alpha + dir * h * (j + 1) as f64);
        match next {
            Some(v) if v > cur && (j as usize) < n_scan / 2 => {
                before = Some(cur);
                cur = v;
                j += 1;
            }
            _ => break next,
        }
    };
    let delta = parabola(before, cur, after);
    Some(Ridge {
        alpha_rad: alpha + dir * h * (j as f64 + delta),
        abs_s: cur,
        steps: (dir as i64) * j,
    })
}

/// Offset (in grid steps, within ±½) of the vertex of the parabola through three equally
/// spaced samples around a maximum; 0 if a neighbour is missing or the samples are not
/// concave.
fn parabola(before: Option<f64>, at: f64, after: Option<f64>) -> f64 {
    match (before, after) {
        (Some(a), Some(c)) => {
            let den = a - 2.0 * at + c;
            if den < 0.0 {
                (0.5 * (a - c) / den).clamp(-0.5, 0.5)
            } else {
                0.0
            }
        }
        _ => 0.0,
    }
}

/// The orientation servo (beyond the paper; reactive, no look-ahead).
///
/// At the current centroid it finds α* = the nearest local maximum of `|S|` over α
/// ([`nearest_ridge`]) and commands
/// `α̈cmd = Kd·(sat(Ka·wrap(α* − α), α̇max) − α̇)`, imposed exactly through the unit null
/// vector `n` of J1: `θ̈ = J1#·h1 + n·σ`, `σ = (α̈cmd − Jα·J1#·h1 − [J̇qθ·θ̇]α) / (Jα·n)`.
/// Tracking is untouched (`J1·n = 0`). Gains follow the avoidance gain k:
/// `Ka = k/10` 1/s, `Kd = 4·Ka` 1/s; `k = 0` freezes α (α̈ = 0).
///
/// τs is reported as the torque of the orientation task, `Mθ·n·σ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servo {
    /// Tracking gains.
    pub gains: Gains,
    /// The gain k, N·m, from which `Ka = k/10` and `Kd = 4·Ka` follow (1/s; the number of
    /// k is used, so the same k runs every controller of a study).
    pub k_nm: f64,
    /// Largest commanded α̇, rad/s (5 in the presets).
    pub alpha_rate_max_rad_s: f64,
    /// Orientations per turn of the fibre scan (720 in the presets: a 0.5° grid).
    pub scan_points: usize,
}

impl Servo {
    /// `Ka = k/10`, 1/s.
    pub fn ka(&self) -> f64 {
        self.k_nm / 10.0
    }
    /// `Kd = 4·Ka`, 1/s.
    pub fn kd(&self) -> f64 {
        4.0 * self.ka()
    }
}

impl Controller for Servo {
    fn name(&self) -> &'static str {
        "servo"
    }
    fn compute(&self, input: &ControlInput<'_>) -> Result<ControlOutput, ControlError> {
        let vel = &input.eval.vel;
        let Tracking {
            j1,
            acc: acc_t,
            e,
            ed,
            ..
        } = tracking_acceleration(input, &self.gains)?;
        // Unit null vector of J1 (the cross product of its rows).
        let (r0, r1) = (j1.row(0).transpose(), j1.row(1).transpose());
        let n = r0.cross(&r1);
        let n_norm = n.norm();
        let singular = || ControlError::TaskSingular {
            det: n_norm,
            s_value: vel.kin.s(),
        };
        if !(n_norm > 0.0) {
            return Err(singular());
        }
        let n = n / n_norm;
        let j_alpha = vel.kin.j_phi_theta().row(3);
        let jan = (j_alpha * n)[0];
        if !(jan.abs() > 1e-12 * j_alpha.norm()) {
            return Err(singular());
        }
        let alpha = input.eval.config.alpha;
        let alpha_dot = (j_alpha * input.theta_dot)[0];
        let alpha_ddot_cmd = if self.k_nm > 0.0 {
            let pc = input.model.centroid().position(vel.kin.trig());
            let mode = WorkingMode::of_trig(vel.kin.trig());
            let target = nearest_ridge(
                input.model.manipulator(),
                mode,
                pc,
                alpha,
                vel.kin.s().signum(),
                self.scan_points,
            )
            .map_or(alpha, |r| r.alpha_rad);
            let rate_cmd = (self.ka() * rrr3_geometry::wrap_angle(target - alpha))
                .clamp(-self.alpha_rate_max_rad_s, self.alpha_rate_max_rad_s);
            self.kd() * (rate_cmd - alpha_dot)
        } else {
            0.0
        };
        let bias_alpha = vel.rates.jdot_q_theta_theta_dot[6];
        let sigma = (alpha_ddot_cmd - (j_alpha * acc_t)[0] - bias_alpha) / jan;
        let extra: Vector3<f64> = n * sigma;
        let theta_ddot = acc_t + extra;
        let red = &input.eval.reduced;
        Ok(ControlOutput {
            tau: red.inverse(&theta_ddot),
            tau_s: red.m_theta() * extra,
            theta_ddot,
            error: e,
            error_rate: ed,
        })
    }
}
