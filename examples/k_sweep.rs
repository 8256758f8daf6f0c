//! The paper's scheme over a range of the avoidance gain k, with and without null-space
//! damping: where does it work?
//!
//! `cargo run --release --example k_sweep [K_MIN K_MAX STEP [DAMPING]]`

use std::path::Path;

use rrr3::sim::{Grid, GridAxis, Scenario, Shard, run_grid};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse::<f64>())
        .collect::<Result<_, _>>()?;
    let (lo, hi, step) = match args.as_slice() {
        [lo, hi, step, ..] => (*lo, *hi, *step),
        _ => (0.0, 200.0, 5.0),
    };
    let damping = args.get(3).copied().unwrap_or(0.0);
    let n = ((hi - lo) / step).round() as usize;
    let ks: Vec<f64> = (0..=n).map(|i| lo + step * i as f64).collect();
    let mut sc = Scenario::paper();
    sc.controller.null_damping_per_s = Some(damping);
    let grid = Grid::new(vec![GridAxis::floats("controller.k_nm", &ks)])?;
    let rows = run_grid(&sc, Path::new("."), &grid, Shard::ALL, 0)?;
    println!("null-space damping {damping} 1/s");
    println!(
        "{:>8} {:>12} {:>8} {:>10} {:>10} {:>10} {:>10}",
        "k N·m", "status", "t_end", "min|S|", "α min °", "α max °", "max|τ| N·m"
    );
    for (r, k) in rows.iter().zip(&ks) {
        let s = &r.summary;
        println!(
            "{:>8.1} {:>12} {:>8.3} {:>10.3e} {:>10.1} {:>10.1} {:>10.3}",
            k,
            s.stop_reason,
            s.stats.t_end_s,
            s.stats.s_min_abs,
            s.stats.alpha_min_rad.to_degrees(),
            s.stats.alpha_max_rad.to_degrees(),
            r.tau_max_abs_nm
        );
    }
    Ok(())
}
