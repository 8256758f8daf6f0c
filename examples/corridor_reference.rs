//! The corridor's accuracy: the margin at the default grid against a reference solved on a
//! much finer grid, at every turn rate of `docs/avoidance.md` §1.1.
//!
//! `cargo run --release --example corridor_reference [OUT_DOC]`
//!
//! For the paper's circle in three working modes and ρ ∈ {1, 2, 3, 5, 8, 15, 30, 100} rad/m it
//! solves the corridor at the defaults (400 path samples, cells of at most 0.5°, with its
//! check) and the margin alone on a grid six times finer in both directions (2400 path
//! samples, cells of at most 1/12°, by `corridor_margin`, which keeps two rows). It writes
//! `docs/corridor_reference.csv` (which a test reads, to check three rows without the
//! minute of the fine solves) and the generated block `corridor_reference` of
//! `docs/avoidance.md`. Nothing in that table is typed by hand.

mod common;

use common::replace_block;

use std::fmt::Write as _;
use std::path::PathBuf;

use rrr3::analysis::corridor::{CorridorOptions, corridor, corridor_margin};
use rrr3::control::Reference;
use rrr3::geometry::{Manipulator, WorkingMode};

/// The turn rates, rad/m.
const RHOS: [f64; 8] = [1.0, 2.0, 3.0, 5.0, 8.0, 15.0, 30.0, 100.0];
/// The reference grid: path samples and the coarsest cell (per turn).
const REF_PATH_SAMPLES: usize = 2400;
const REF_ALPHA_SAMPLES: usize = 4320;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let doc_path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("docs/avoidance.md"));
    let csv_path = doc_path.with_file_name("corridor_reference.csv");
    let m = Manipulator::paper();
    let r = Reference::paper_circle();
    let modes: [WorkingMode; 3] = ["+-+".parse()?, "+++".parse()?, "-++".parse()?];
    let mut csv = String::from(
        "mode,rho_rad_per_m,margin,margin_check,converged,effective_rho_rad_per_m,grid_path,grid_alpha,window_cells,fixed_orientation,margin_reference\n",
    );
    let mut table = String::from(
        "| mode | ρ (rad/m) | applied ρ | grid (w) | m* default | m* check | converged | m* reference (2400 × ≤ 1/12°) | default − reference | fixed α |\n|---|---:|---:|---|---:|---:|:---:|---:|---:|---:|\n",
    );
    let mut worst: f64 = 0.0;
    for mode in modes {
        for rho in RHOS {
            let mut o = CorridorOptions::new(0.0);
            o.max_turn_rad_per_m = rho;
            let t0 = std::time::Instant::now();
            let c = corridor(&m, mode, &r, &o)?;
            let mut fine = o;
            fine.path_samples = REF_PATH_SAMPLES;
            fine.alpha_samples = REF_ALPHA_SAMPLES;
            let t1 = std::time::Instant::now();
            let reference = corridor_margin(&m, mode, &r, &fine)?;
            eprintln!(
                "{mode} ρ {rho:>5}: m* {:.5} (check {:.5}), reference {reference:.5}  [{:.2} s, {:.2} s]",
                c.margin(),
                c.margin_fine,
                (t1 - t0).as_secs_f64(),
                t1.elapsed().as_secs_f64()
            );
            let g = &c.coarse;
            let diff = c.margin() - reference;
            worst = worst.max(diff.abs());
            writeln!(
                csv,
                "{mode},{rho},{},{},{},{},{},{},{},{},{reference}",
                c.margin(),
                c.margin_fine,
                c.converged,
                g.spec.effective_max_turn_rad_per_m,
                g.grid[0],
                g.grid[1],
                g.window_cells,
                g.fixed_orientation_min_abs_s,
            )?;
            writeln!(
                table,
                "| `{mode}` | {rho} | {:.3} | {} × {} ({}) | {:.4} | {:.4} | {} | {reference:.4} | {diff:+.4} | {:.4} |",
                g.spec.effective_max_turn_rad_per_m,
                g.grid[0],
                g.grid[1],
                g.window_cells,
                c.margin(),
                c.margin_fine,
                if c.converged { "yes" } else { "no" },
                g.fixed_orientation_min_abs_s,
            )?;
        }
    }
    writeln!(
        table,
        "\nLargest |default − reference|: {worst:.4} (the target: 0.005)."
    )?;
    std::fs::write(&csv_path, csv)?;
    let doc = std::fs::read_to_string(&doc_path)?;
    std::fs::write(&doc_path, replace_block(&doc, "corridor_reference", &table))?;
    eprintln!(
        "wrote {} and the block corridor_reference of {}",
        csv_path.display(),
        doc_path.display()
    );
    Ok(())
}
