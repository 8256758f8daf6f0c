//! Prints the tables of `docs/reproduction.md`: the paper's scenario under each controller,
//! and the paper's snapshot points beside ours.
//!
//! `cargo run --release --example reproduction`

use std::path::Path;

use rrr3::sim::{ControllerKind, Outcome, PotentialKind, RunResult, Scenario, Summary};

fn row(label: &str, run: &RunResult) -> String {
    let s = Summary::of(run);
    let tau = (0..3)
        .map(|j| {
            format!(
                "[{:+.3}, {:+.3}]",
                s.stats.tau_min_nm[j], s.stats.tau_max_nm[j]
            )
        })
        .collect::<Vec<_>>()
        .join(" ");
    format!(
        "| {label} | {} | {:.4} | {:.3e} at {:.3} s | [{:.1}, {:.1}] | {tau} | {:.2e} | {:.1e} | {:.1e} |",
        if s.status == Outcome::Completed {
            "completed".to_string()
        } else {
            s.stop_detail.clone()
        },
        s.stats.t_end_s,
        s.stats.s_min_abs,
        s.stats.t_s_min_abs_s,
        s.stats.alpha_min_rad.to_degrees(),
        s.stats.alpha_max_rad.to_degrees(),
        s.stats.e_max_m,
        s.stats.loop_residual_max,
        s.stats.energy_residual_j,
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(".");
    let mut cases: Vec<(String, Scenario)> = Vec::new();
    let paper = Scenario::paper();
    cases.push((
        "paper (k = 115 N·m, P = \\|det Jηφ\\|)".into(),
        paper.clone(),
    ));
    let mut sc = paper.clone();
    sc.controller.k_nm = 0.0;
    cases.push(("paper law with k = 0".into(), sc));
    let mut sc = paper.clone();
    sc.controller.kind = ControllerKind::NoAvoidance;
    cases.push(("no-avoidance (minimum norm)".into(), sc));
    let mut sc = paper.clone();
    sc.controller.kind = ControllerKind::FixedOrientation;
    cases.push(("fixed-orientation (α = 0)".into(), sc));
    let mut sc = paper.clone();
    sc.controller.potential = PotentialKind::S;
    cases.push(("paper, P = \\|S\\| (eq. 38 as printed)".into(), sc));
    let mut sc = paper.clone();
    sc.run.control_rate_hz = 1000.0;
    cases.push(("paper, 1 kHz zero-order hold".into(), sc));
    let mut sc = paper.clone();
    sc.plant.platform_mass_scale = 1.2;
    cases.push(("paper, plant platform 20 % heavier".into(), sc));
    let mut sc = paper.clone();
    sc.controller.null_damping_per_s = Some(5.0);
    cases.push((
        "paper + null-space damping 5 /s (beyond the paper)".into(),
        sc,
    ));

    println!(
        "| run | outcome | t_end s | min \\|S\\| | α range ° | τ1, τ2, τ3 range N·m | max \\|e\\| m | max \\|η\\| m | energy residual J |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut paper_run = None;
    for (label, sc) in &cases {
        let run = sc.build(dir)?.run();
        println!("{}", row(label, &run));
        if paper_run.is_none() {
            paper_run = Some(run);
        }
    }
    let run = paper_run.expect("the paper case ran");
    println!();
    println!("| paper snapshot (x, y, α) | nearest point on our run: t s | (x, y) m | α rad |");
    println!("|---|---|---|---|");
    let snaps = [
        (0.2325, 0.2300, -0.0033),
        (0.2611, 0.2560, 0.3196),
        (0.2992, 0.2670, 0.7244),
        (0.3700, 0.2420, 0.7050),
        (0.2852, 0.1350, -1.0207),
    ];
    let t_path = std::f64::consts::TAU * 0.07 / 0.2;
    for (x, y, a) in snaps {
        let best = run
            .records
            .iter()
            .filter(|r| r.t_s <= t_path)
            .min_by(|p, q| {
                let d = |r: &rrr3::sim::Record| (r.position_m[0] - x).hypot(r.position_m[1] - y);
                d(p).total_cmp(&d(q))
            })
            .expect("records exist");
        println!(
            "| ({x:.4}, {y:.4}, {a:+.4}) | {:.4} | ({:.4}, {:.4}) | {:+.4} |",
            best.t_s, best.position_m[0], best.position_m[1], best.config.alpha
        );
    }
    Ok(())
}
