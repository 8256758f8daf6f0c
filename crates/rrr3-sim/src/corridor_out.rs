//! The corridor's file contracts: the JSON that `rrr3 corridor --json` prints and Python's
//! `rrr3.corridor` returns, and `corridor.csv`, the profile. One owner, so that the CLI and
//! the Python package cannot drift apart.

use std::io::Write as _;
use std::path::Path;

use rrr3_analysis::{Corridor, CorridorGrid};
use serde_json::json;

use crate::SimError;

/// The columns of `corridor.csv`, one row per node of the profile.
pub const CORRIDOR_CSV_COLUMNS: [&str; 6] = ["s_m", "t_s", "x_m", "y_m", "alpha_rad", "abs_s"];

/// The corridor as JSON (`rrr3 corridor --json`): feasibility, the margin (the profile's,
/// by IK), the bottleneck, the fixed-orientation margin, both grids with the slope bound each
/// applies beside the one asked for, and whether they agree.
pub fn corridor_json(c: &Corridor) -> serde_json::Value {
    let g = &c.coarse;
    let b = g.bottleneck;
    json!({
        "feasible": g.feasible,
        "margin": g.margin,
        "bottleneck": {
            "s_m": b.s_m,
            "t_s": b.t_s,
            "x_m": b.x_m,
            "y_m": b.y_m,
            "alpha_rad": b.alpha_rad,
        },
        "fixed_orientation_min_abs_s": g.fixed_orientation_min_abs_s,
        "grid": g.grid,
        "max_turn_rad_per_m": c.max_turn_rad_per_m,
        "effective_max_turn_rad_per_m": g.spec.effective_max_turn_rad_per_m,
        "alpha_step_rad": g.spec.alpha_step_rad,
        "path_step_m": g.spec.path_step_m,
        "periodic": g.spec.periodic,
        "converged": c.converged,
        "margin_fine": c.margin_fine,
        "grid_fine": [c.fine.path_samples, c.fine.alpha_columns],
        "window_cells": g.window_cells,
        "window_cells_fine": c.fine.window_cells,
        "effective_max_turn_fine_rad_per_m": c.fine.effective_max_turn_rad_per_m,
        "start_sign_of_s": g.start_sign,
    })
}

/// Writes `corridor.csv`: [`CORRIDOR_CSV_COLUMNS`], one row per node of the profile, in the
/// shortest round-trip form.
///
/// # Errors
/// [`SimError::Io`] naming the file.
pub fn write_corridor_csv(path: &Path, g: &CorridorGrid) -> Result<(), SimError> {
    let io = |e: std::io::Error| SimError::Io {
        path: path.display().to_string(),
        source: e,
    };
    let f = std::fs::File::create(path).map_err(io)?;
    let mut w = std::io::BufWriter::new(f);
    writeln!(w, "{}", CORRIDOR_CSV_COLUMNS.join(",")).map_err(io)?;
    let mut buf = ryu::Buffer::new();
    let mut line = String::with_capacity(6 * 24);
    for p in &g.profile {
        line.clear();
        for (k, v) in [p.s_m, p.t_s, p.x_m, p.y_m, p.alpha_rad, p.abs_s]
            .iter()
            .enumerate()
        {
            if k > 0 {
                line.push(',');
            }
            line.push_str(buf.format_finite(if v.is_finite() { *v } else { 0.0 }));
        }
        writeln!(w, "{line}").map_err(io)?;
    }
    w.flush().map_err(io)
}
