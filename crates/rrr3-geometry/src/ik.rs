//! Inverse kinematics in closed form (SPEC §4).

use nalgebra::Vector3;

use crate::{Configuration, GeometryError, Manipulator, Pose, WorkingMode};

/// Slack allowed at the boundary of a leg's annulus before a pose is called unreachable
/// (metres); inside it the elbow angle is clamped to 0 or π (a type-I singular leg).
pub const REACH_SLACK_M: f64 = 1e-12;

/// The platform vertices `p1, p2, p3` of a pose (centroid + orientation).
pub fn platform_vertices(m: &Manipulator, pose: &Pose) -> [[f64; 2]; 3] {
    let (s, c) = pose.alpha_rad.sin_cos();
    let g = m.centroid_local();
    let mut out = [[0.0; 2]; 3];
    for (i, o) in out.iter_mut().enumerate() {
        let v = m.vertex(i);
        let d = [v[0] - g[0], v[1] - g[1]];
        *o = [
            pose.x_m + c * d[0] - s * d[1],
            pose.y_m + s * d[0] + c * d[1],
        ];
    }
    out
}

/// Inverse kinematics of one pose in one working mode:
/// `θ_i = atan2(d) − m_i·acos((l² + |d|² − r²)/(2 l |d|))`, `d = p_i − b_i`,
/// then `φ_i` from `p_i − b_i − l e(θ_i)`.
///
/// # Errors
/// [`GeometryError::Unreachable`] naming the first leg whose vertex lies outside its annulus
/// `[|l − r|, l + r]` and by how much; [`GeometryError::NonFiniteInput`] for NaN input.
pub fn inverse_kinematics(
    m: &Manipulator,
    pose: &Pose,
    mode: WorkingMode,
) -> Result<Configuration, GeometryError> {
    for (what, v) in [
        ("x_m", pose.x_m),
        ("y_m", pose.y_m),
        ("alpha_rad", pose.alpha_rad),
    ] {
        if !v.is_finite() {
            return Err(GeometryError::NonFiniteInput { what, value: v });
        }
    }
    let p = platform_vertices(m, pose);
    let mut theta = Vector3::zeros();
    let mut phi = Vector3::zeros();
    for i in 0..3 {
        let b = m.base(i);
        let d = [p[i][0] - b[0], p[i][1] - b[1]];
        let dist = d[0].hypot(d[1]);
        let (l, r) = (m.l(i), m.r(i));
        let (lo, hi) = ((l - r).abs(), l + r);
        if dist < lo - REACH_SLACK_M || dist > hi + REACH_SLACK_M || dist == 0.0 {
            let excess = if dist < lo { lo - dist } else { dist - hi };
            return Err(GeometryError::Unreachable {
                leg: i + 1,
                distance_m: dist,
                min_m: lo,
                max_m: hi,
                excess_m: excess,
            });
        }
        let cos_gamma = ((l * l + dist * dist - r * r) / (2.0 * l * dist)).clamp(-1.0, 1.0);
        let th = d[1].atan2(d[0]) - mode.0[i].value() * cos_gamma.acos();
        let (st, ct) = th.sin_cos();
        let e = [d[0] - l * ct, d[1] - l * st];
        theta[i] = crate::wrap_angle(th);
        phi[i] = e[1].atan2(e[0]);
    }
    Ok(Configuration {
        theta,
        phi,
        alpha: pose.alpha_rad,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Trig, closure};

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
