//! The instruction counter behind `benches/instructions.sh`: runs one bench case of
//! `benches/common` `N` times inside [`measured`], which the script counts with
//! `valgrind --tool=callgrind --toggle-collect='*measured*'` (setup excluded). Instruction
//! counts repeat exactly for the same binary and input, so they judge a change on a shared,
//! noisy machine where wall times do not.
//!
//! `cargo bench` runs this target too, with criterion's flags; without `--case` it only says
//! how to use it.

mod common;

use std::hint::black_box;

/// Runs `f` `n` times: the only code callgrind counts.
#[inline(never)]
fn measured<R>(n: usize, f: &mut dyn FnMut() -> R) {
    for _ in 0..n {
        black_box(f());
    }
}

fn run(case: &str, n: usize) -> Result<(), String> {
    // Every case is warmed once outside `measured` (lazy statics, first-touch costs).
    macro_rules! go {
        ($setup:expr, $call:ident) => {{
            #[allow(unused_mut, reason = "only some cases take `&mut self`")]
            let mut c = $setup;
            black_box(c.$call());
            measured(n, &mut || c.$call());
        }};
    }
    match case {
        "geometry/fk_branch_follow" => go!(common::Geometry::new(), fk_branch_follow),
        "geometry/fk_all_modes" => go!(common::Geometry::new(), fk_all_modes),
        "velocity/velocity_all" => go!(common::Velocity::new(), velocity_all),
        "step/step_fk_dynamics" => go!(common::Step::new(), step_fk_dynamics),
        "step/step_fk_dynamics_from" => go!(common::Step::new(), step_fk_dynamics_from),
        "sim/closed_loop_step_rk4" => go!(common::ClosedLoop::new(), closed_loop_step_rk4),
        "sim/paper_scenario" => go!(common::ClosedLoop::new(), paper_scenario),
        "sim/sweep_100" => go!(common::Sweep::new(), sweep_100),
        "analysis/corridor_paper" => go!(common::CorridorCase::new(), corridor_paper),
        "analysis/corridor_paper_checked" => {
            go!(common::CorridorCase::new(), corridor_paper_checked)
        }
        "analysis/corridor_margin_paper" => {
            go!(common::CorridorCase::new(), corridor_margin_paper)
        }
        _ => return Err(format!("unknown case {case:?}")),
    }
    Ok(())
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(i) = args.iter().position(|a| a == "--case") else {
        // `cargo bench` (criterion's flags, a filter): nothing to time here.
        println!("instructions: counted by benches/instructions.sh (valgrind), not timed");
        return;
    };
    let case = args.get(i + 1).map(String::as_str).unwrap_or("");
    let n: usize = args.get(i + 2).and_then(|s| s.parse().ok()).unwrap_or(1);
    if let Err(e) = run(case, n) {
        eprintln!("instructions: {e}");
        std::process::exit(2);
    }
}
