//! Benchmarks of the simulation layer on the paper's scenario (see `benches/README.md`).
//!
//! Group `sim`:
//! - `closed_loop_step_rk4`: one RK4 step of the paper's closed loop, the runner's own
//!   [`Simulation::step`]: four evaluations, each [`Model::evaluate_from_into`]
//!   (branch-following FK predicted from the step's start, the velocity set, the reduced
//!   model), the singularity check, the task-priority law ([`Controller::compute`]) and
//!   [`Reduced::forward`]; the fourth evaluation is at the step's end (the next step's first
//!   stage). The state is the paper run's at t = 0.5 s (moving, |S| ≈ 1.36). That the step
//!   is the run's own, bit for bit, is a test (`tests/sim.rs`), not part of the bench.
//! - `paper_scenario`: the whole 2.5 s paper run at dt = 1e-4 s (25 000 steps, 100 000
//!   evaluations, every step recorded) with [`Simulation::run`], the scenario built once.
//! - `sweep_100`: the issue-13 sweep target, 100 paper runs at dt = 1e-3 s
//!   (`controller.k_nm` = 0, 10, …, 990) with [`run_grid`] on all cores, no files: each
//!   iteration sets the keys, builds the 100 simulations and runs them with work stealing.
//!
//! [`run_grid`]: rrr3::sim::run_grid
//! [`Simulation::step`]: rrr3::sim::Simulation::step
//! [`Model::evaluate_from_into`]: rrr3::dynamics::Model::evaluate_from_into
//! [`Controller::compute`]: rrr3::control::Controller::compute
//! [`Reduced::forward`]: rrr3::dynamics::Reduced::forward

mod common;

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};

fn sim_benches(c: &mut Criterion) {
    let mut cl = common::ClosedLoop::new();
    let mut g = c.benchmark_group("sim");
    g.bench_function("closed_loop_step_rk4", |b| {
        b.iter(|| cl.closed_loop_step_rk4())
    });
    // ~0.14 s per run: 10 samples of ~6 runs each.
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("paper_scenario", |b| b.iter(|| cl.paper_scenario()));
    // 100 runs of ≤ 2 500 steps each: ~0.3–0.5 s per iteration on 2 cores.
    let sweep = common::Sweep::new();
    g.bench_function("sweep_100", |b| b.iter(|| sweep.sweep_100()));
    g.finish();
}

criterion_group!(benches, sim_benches);
criterion_main!(benches);
