//! The design search against brute force: the 2-variable problem of `docs/design.md` (the
//! paper's circle, platform side a and passive length r, each within ±30 % of the paper's),
//! at the scenario's own corridor grid.
//!
//! `cargo run --release --example design_optimum`
//!
//! It scores every point of a 41 × 41 grid over the bounds with `Problem::evaluate` (the
//! score the search uses), runs the search with a budget of 400 designs (seed 7), and prints
//! a Markdown table of both: what `docs/design.sh` puts into `docs/design.md`. The same
//! comparison, on a coarse corridor grid, is the test
//! `the_search_finds_the_brute_force_best_within_400_designs` of `crates/rrr3-cli`.

use std::sync::atomic::{AtomicUsize, Ordering};

use rrr3::design::{Problem, SearchOptions, Task, Threads, Var, search};
use rrr3::sim::Scenario;

/// The paper's a = 0.135 m and r = 1/6 m, ±30 %.
const A: (f64, f64) = (0.0945, 0.1755);
const R: (f64, f64) = (0.116_666_666_666_666_67, 0.216_666_666_666_666_67);
const N: usize = 41;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let problem = Problem::new(
        vec![Task::new("paper-circle", Scenario::paper(), ".")],
        vec![
            Var::new("manipulator.platform_side_m", A.0, A.1)?,
            Var::new("manipulator.passive_length_m", R.0, R.1)?,
        ],
        vec![],
        None,
    )?;
    let at = |k: usize, (lo, hi): (f64, f64)| lo + (hi - lo) * k as f64 / (N - 1) as f64;
    let next = AtomicUsize::new(0);
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let t0 = std::time::Instant::now();
    let grid_best = std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut best = (0.0f64, [0.0; 2]);
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        if k >= N * N {
                            break best;
                        }
                        let x = [at(k / N, A), at(k % N, R)];
                        let e = problem.evaluate(k, &x, None);
                        if e.margin > best.0 {
                            best = (e.margin, x);
                        }
                    }
                })
            })
            .collect();
        workers
            .into_iter()
            .filter_map(|w| w.join().ok())
            .fold((0.0, [0.0; 2]), |a, b| if b.0 > a.0 { b } else { a })
    });
    let grid_s = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let run = search(
        &problem,
        &SearchOptions {
            budget: 400,
            seed: 7,
            particles: 0,
        },
        &Threads::new(0),
    )?;
    let search_s = t1.elapsed().as_secs_f64();
    let best = run
        .best()
        .ok_or("the search found no design with a corridor")?;
    println!("| | designs | a (m) | r (m) | margin m* | wall (s) |");
    println!("|---|---|---|---|---|---|");
    println!(
        "| paper's robot | 1 | 0.135 | 0.16667 | {:.4} | |",
        run.baseline.margin
    );
    println!(
        "| {N} × {N} grid | {} | {:.5} | {:.5} | {:.4} | {grid_s:.1} |",
        N * N,
        grid_best.1[0],
        grid_best.1[1],
        grid_best.0
    );
    println!(
        "| search (seed 7) | {} | {:.5} | {:.5} | {:.4} | {search_s:.1} |",
        run.evaluations.len(),
        best.values[0],
        best.values[1],
        best.margin
    );
    println!();
    println!(
        "The search's best is {:.4} × the grid's (target ≥ 0.99), with {:.0} % of its designs.",
        best.margin / grid_best.0,
        100.0 * run.evaluations.len() as f64 / (N * N) as f64
    );
    Ok(())
}
