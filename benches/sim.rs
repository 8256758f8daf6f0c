//! Benchmarks of the simulation layer on the paper's scenario (see `benches/README.md`).
//!
//! Group `sim`:
//! - `closed_loop_step_rk4`: one RK4 step of the paper's closed loop, the runner's own
//!   [`Simulation::step`]: four evaluations, each [`Model::evaluate_from`]
//!   (branch-following FK predicted from the step's start, the velocity set, the reduced
//!   model), the singularity check, the task-priority law ([`Controller::compute`]) and
//!   [`Reduced::forward`]; the fourth evaluation is at the step's end (the next step's first
//!   stage). The state is the paper run's at t = 0.5 s (moving, |S| ≈ 1.36). The setup
//!   checks the step against the run: one step from the paper's start gives, bit for bit,
//!   the run's record.
//! - `paper_scenario`: the whole 2.5 s paper run at dt = 1e-4 s (25 000 steps, 100 000
//!   evaluations, every step recorded) with [`Simulation::run`], the scenario built once.
//! - `sweep_100`: the issue-13 sweep target, 100 paper runs at dt = 1e-3 s
//!   (`controller.k_nm` = 0, 10, …, 990) with [`run_grid`] on all cores, no files: each
//!   iteration sets the keys, builds the 100 simulations and runs them with work stealing.
//!
//! [`run_grid`]: rrr3::sim::run_grid
//! [`Simulation::step`]: rrr3::sim::Simulation::step
//! [`Model::evaluate_from`]: rrr3::dynamics::Model::evaluate_from
//! [`Controller::compute`]: rrr3::control::Controller::compute
//! [`Reduced::forward`]: rrr3::dynamics::Reduced::forward

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use rrr3::sim::{Grid, GridAxis, Integrator, Scenario, Shard, State, StopReason, run_grid};
use rrr3::velocity::Kinematics;

/// Time of the paper run at which the step is measured, seconds.
const STEP_AT_S: f64 = 0.5;

fn state_of(theta: &Vector3<f64>, theta_dot: &Vector3<f64>, work_j: f64) -> State {
    State::from_column_slice(&[
        theta[0],
        theta[1],
        theta[2],
        theta_dot[0],
        theta_dot[1],
        theta_dot[2],
        work_j,
    ])
}

fn sim_benches(c: &mut Criterion) {
    let sc = Scenario::paper();
    let sim = sc
        .build(Path::new("."))
        .expect("the paper's scenario builds");
    let Integrator::Rk4 { dt_s: dt } = sim.settings.integrator else {
        panic!("the paper's scenario integrates with RK4");
    };

    // The public step against the run: one step from the start gives the run's record.
    let y0 = state_of(&sim.start.theta, &sim.theta_dot0, 0.0);
    let kin0 = Kinematics::new(sim.model.manipulator(), &sim.start).expect("regular start");
    let first = sim.evaluate(0.0, &y0, &kin0).expect("regular start");
    let (y1, _) = sim.step(0.0, dt, &y0, &first).expect("a regular step");
    let mut one = sc.clone();
    one.run.duration_s = dt;
    let rec = one.build(Path::new(".")).expect("builds").run().records[1];
    assert_eq!(
        rec.config.theta,
        Vector3::new(y1[0], y1[1], y1[2]),
        "Simulation::step = Simulation::run"
    );
    assert_eq!(rec.work_j, y1[6]);

    // The state at STEP_AT_S of the paper's run.
    let mut part = sc.clone();
    part.run.duration_s = STEP_AT_S;
    let run = part.build(Path::new(".")).expect("builds").run();
    assert_eq!(run.stop, StopReason::Completed);
    let last = run.records.last().expect("records");
    let y = state_of(&last.config.theta, &last.theta_dot, last.work_j);
    let q = Kinematics::new(sim.model.manipulator(), &last.config).expect("regular");
    let start = sim.evaluate(last.t_s, &y, &q).expect("regular");

    let mut g = c.benchmark_group("sim");
    g.bench_function("closed_loop_step_rk4", |b| {
        b.iter(|| {
            sim.step(black_box(last.t_s), dt, black_box(&y), black_box(&start))
                .expect("a regular step")
        })
    });
    // ~0.14 s per run: 10 samples of ~6 runs each.
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("paper_scenario", |b| {
        b.iter(|| {
            let r = black_box(&sim).run();
            assert_eq!(r.stop, StopReason::Completed);
            r
        })
    });
    // 100 runs of ≤ 2 500 steps each: ~0.3–0.5 s per iteration on 2 cores.
    let k: Vec<f64> = (0..100).map(|i| 10.0 * i as f64).collect();
    let grid = Grid::new(vec![
        GridAxis::floats("controller.k_nm", &k),
        GridAxis::floats("integrator.dt_s", &[1e-3]),
    ])
    .expect("a valid grid");
    let base = Scenario::paper();
    let rows = run_grid(&base, Path::new("."), &grid, Shard::ALL, 0).expect("runs");
    assert_eq!(rows.len(), 100);
    g.bench_function("sweep_100", |b| {
        b.iter(|| {
            run_grid(
                black_box(&base),
                Path::new("."),
                black_box(&grid),
                Shard::ALL,
                0,
            )
            .expect("runs")
        })
    });
    g.finish();
}

criterion_group!(benches, sim_benches);
criterion_main!(benches);
