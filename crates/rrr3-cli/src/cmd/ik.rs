//! `rrr3 ik`: inverse kinematics of a pose in one or all working modes.

use std::path::Path;

use anyhow::{Result, anyhow};
use rrr3_geometry::{Pose, Trig, WorkingMode, closure, inverse_kinematics};
use serde_json::json;

use crate::common::*;

pub(crate) fn cmd_ik(
    pose: &str,
    modes: Option<&str>,
    deg: bool,
    json_out: bool,
    config: Option<&Path>,
) -> Result<()> {
    let (sc, _) = load_scenario(config)?;
    let m = sc.manipulator()?;
    let [x, y, a] = parse_triple(pose, "--pose")?;
    let alpha = if deg { a.to_radians() } else { a };
    let pose = Pose {
        x_m: x,
        y_m: y,
        alpha_rad: alpha,
    };
    let all = matches!(modes, Some("all"));
    let list: Vec<WorkingMode> = match modes {
        Some("all") => WorkingMode::all().to_vec(),
        Some(s) => vec![s.parse()?],
        None => vec![sc.manipulator.working_mode],
    };
    let mut items = Vec::new();
    for mode in list {
        let q = match inverse_kinematics(&m, &pose, mode) {
            Ok(q) => q,
            Err(e) if !all => return Err(e.into()),
            Err(e) => return Err(anyhow!("mode {mode}: {e}")),
        };
        let t = Trig::new(&q);
        let s = closure::singularity_s(&t);
        let det = closure::j_eta_phi(&m, &t).determinant();
        items.push((mode, q, s, det, closure::type_i_measure(&t)));
    }
    if json_out {
        let v: Vec<_> = items
            .iter()
            .map(|(mode, q, s, det, t1)| {
                json!({
                    "theta_rad": [q.theta[0], q.theta[1], q.theta[2]],
                    "phi_rad": [q.phi[0], q.phi[1], q.phi[2]],
                    "alpha_rad": q.alpha,
                    "modes": mode.to_string(),
                    "s": s,
                    "det_j_eta_phi": det,
                    "type_i_measure": t1,
                    "x_m": x,
                    "y_m": y,
                })
            })
            .collect();
        let out = if all { json!(v) } else { v[0].clone() };
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        let u = if deg { "deg" } else { "rad" };
        println!(
            "IK of (x, y, α) = ({x} m, {y} m, {} {u})",
            angle_out(alpha, deg)
        );
        println!(
            "{:<5} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>11} {:>12}",
            "mode",
            format!("θ1 {u}"),
            format!("θ2 {u}"),
            format!("θ3 {u}"),
            format!("φ1 {u}"),
            format!("φ2 {u}"),
            format!("φ3 {u}"),
            "S",
            "det Jηφ"
        );
        for (mode, q, s, det, _) in &items {
            println!(
                "{:<5} {:>10.5} {:>10.5} {:>10.5} {:>10.5} {:>10.5} {:>10.5} {:>11.4e} {:>12.4e}",
                mode.to_string(),
                angle_out(q.theta[0], deg),
                angle_out(q.theta[1], deg),
                angle_out(q.theta[2], deg),
                angle_out(q.phi[0], deg),
                angle_out(q.phi[1], deg),
                angle_out(q.phi[2], deg),
                s,
                det
            );
        }
    }
    Ok(())
}
