//! `rrr3 fk`: every assembly mode for given active angles.

use std::path::Path;

use anyhow::Result;
use nalgebra::Vector3;
use rrr3_geometry::{Manipulator, forward_kinematics_all};
use serde_json::json;

use crate::common::*;

pub(crate) fn cmd_fk(theta: &str, deg: bool, json_out: bool, config: Option<&Path>) -> Result<()> {
    let (sc, _) = load_scenario(config)?;
    let m: Manipulator = sc.manipulator()?;
    let mut th = parse_triple(theta, "--theta")?;
    if deg {
        th.iter_mut().for_each(|v| *v = v.to_radians());
    }
    let (sols, info) = forward_kinematics_all(&m, &Vector3::from(th))?;
    if json_out {
        let v: Vec<_> = sols
            .iter()
            .map(|s| {
                json!({
                    "phi_rad": [s.config.phi[0], s.config.phi[1], s.config.phi[2]],
                    "alpha_rad": s.config.alpha,
                    "x_m": s.centroid_m[0],
                    "y_m": s.centroid_m[1],
                    "modes": s.mode.to_string(),
                    "s": s.s,
                    "residual": s.residual,
                })
            })
            .collect();
        let out = json!({
            "theta_rad": th,
            "solutions": v,
            "polynomial_degree": info.degree,
            "alpha_shift_rad": info.alpha_shift_rad,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        let u = if deg { "deg" } else { "rad" };
        println!(
            "FK of θ = ({:.6}, {:.6}, {:.6}) {u}: {} real assembly mode(s) (degree-{} polynomial)",
            angle_out(th[0], deg),
            angle_out(th[1], deg),
            angle_out(th[2], deg),
            sols.len(),
            info.degree
        );
        if !sols.is_empty() {
            println!(
                "{:>2} {:<5} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>11} {:>9}",
                "#",
                "mode",
                "x m",
                "y m",
                format!("α {u}"),
                format!("φ1 {u}"),
                format!("φ2 {u}"),
                format!("φ3 {u}"),
                "S",
                "|η|"
            );
        }
        for (i, s) in sols.iter().enumerate() {
            println!(
                "{:>2} {:<5} {:>10.6} {:>10.6} {:>10.5} {:>10.5} {:>10.5} {:>10.5} {:>11.4e} {:>9.1e}",
                i + 1,
                s.mode.to_string(),
                s.centroid_m[0],
                s.centroid_m[1],
                angle_out(s.config.alpha, deg),
                angle_out(s.config.phi[0], deg),
                angle_out(s.config.phi[1], deg),
                angle_out(s.config.phi[2], deg),
                s.s,
                s.residual
            );
        }
    }
    Ok(())
}
