//! `rrr3 ik`: inverse kinematics of a pose in one or all working modes.

use std::path::Path;

use anyhow::{Result, anyhow};
use rrr3_geometry::{Configuration, Pose, Trig, WorkingMode, closure, inverse_kinematics};
use serde_json::json;

use crate::common::*;

/// One working mode's solution and its measures.
struct Solved {
    mode: WorkingMode,
    q: Configuration,
    /// The singularity function S.
    s: f64,
    /// det Jηφ.
    det: f64,
    /// The type-I measure.
    type_i: f64,
}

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
        items.push(Solved {
            mode,
            q,
            s: closure::singularity_s(&t),
            det: closure::j_eta_phi(&m, &t).determinant(),
            type_i: closure::type_i_measure(&t),
        });
    }
    if json_out {
        print_json(&items, &pose, all)
    } else {
        print_table(&items, &pose, deg);
        Ok(())
    }
}

/// `--json`: one object, or (`--mode all`) an array of one per mode.
fn print_json(items: &[Solved], pose: &Pose, all: bool) -> Result<()> {
    let v: Vec<_> = items
        .iter()
        .map(|it| {
            let q = &it.q;
            json!({
                "theta_rad": [q.theta[0], q.theta[1], q.theta[2]],
                "phi_rad": [q.phi[0], q.phi[1], q.phi[2]],
                "alpha_rad": q.alpha,
                "modes": it.mode.to_string(),
                "s": it.s,
                "det_j_eta_phi": it.det,
                "type_i_measure": it.type_i,
                "x_m": pose.x_m,
                "y_m": pose.y_m,
            })
        })
        .collect();
    let out = if all { json!(v) } else { v[0].clone() };
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

/// The table: one row per mode, angles in radians or (`--deg`) degrees.
fn print_table(items: &[Solved], pose: &Pose, deg: bool) {
    let u = if deg { "deg" } else { "rad" };
    println!(
        "IK of (x, y, α) = ({} m, {} m, {} {u})",
        pose.x_m,
        pose.y_m,
        angle_out(pose.alpha_rad, deg)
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
    for it in items {
        let q = &it.q;
        println!(
            "{:<5} {:>10.5} {:>10.5} {:>10.5} {:>10.5} {:>10.5} {:>10.5} {:>11.4e} {:>12.4e}",
            it.mode.to_string(),
            angle_out(q.theta[0], deg),
            angle_out(q.theta[1], deg),
            angle_out(q.theta[2], deg),
            angle_out(q.phi[0], deg),
            angle_out(q.phi[1], deg),
            angle_out(q.phi[2], deg),
            it.s,
            it.det
        );
    }
}
