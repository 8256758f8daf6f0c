//! Benchmarks of the simulation layer on the paper's scenario (see `benches/README.md`).
//!
//! Group `sim`:
//! - `closed_loop_step_rk4`: one RK4 step of the paper's closed loop, replicated from the
//!   public API exactly as `Simulation::run` takes it: four evaluations, each
//!   [`Model::evaluate_from`] (branch-following FK predicted from the step's start, the
//!   velocity set, the reduced model), the singularity check, the task-priority law
//!   ([`Controller::compute`]) and [`Reduced::forward`]; the
//!   fourth evaluation is at the step's end (the next step's first stage, as in the runner).
//!   The state is the paper run's at t = 0.5 s (moving, |S| ≈ 1.36). The setup checks the
//!   replica against the runner: one step from the paper's start gives the runner's record.
//! - `paper_scenario`: the whole 2.5 s paper run at dt = 1e-4 s (25 000 steps, 100 000
//!   evaluations, every step recorded) with [`Simulation::run`], the scenario built once.
//! - `sweep_100`: the issue-13 sweep target, 100 paper runs at dt = 1e-3 s
//!   (`controller.k_nm` = 0, 10, …, 990) with [`run_grid`] on all cores, no files: each
//!   iteration sets the keys, builds the 100 simulations and runs them with work stealing.
//!
//! [`run_grid`]: rrr3::sim::run_grid
//! [`Model::evaluate_from`]: rrr3::dynamics::Model::evaluate_from
//! [`Controller::compute`]: rrr3::control::Controller::compute
//! [`Reduced::forward`]: rrr3::dynamics::Reduced::forward

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use rrr3::control::ControlInput;
use rrr3::dynamics::StepEval;
use rrr3::sim::{
    Grid, GridAxis, Integrator, Scenario, Shard, Simulation, State, StopReason, run_grid,
};
use rrr3::velocity::Kinematics;

/// Time of the paper run at which the step is measured, seconds.
const STEP_AT_S: f64 = 0.5;

/// One evaluation of the closed loop's derivative at `(t, y)`, FK predicted from `hint`.
/// `inner` marks an inner RK4 stage, whose FK rotates the step start's trig (as the runner's).
fn stage(sim: &Simulation, t: f64, y: &State, hint: &Kinematics, inner: bool) -> (StepEval, State) {
    let theta = Vector3::new(y[0], y[1], y[2]);
    let theta_dot = Vector3::new(y[3], y[4], y[5]);
    let s = &sim.settings;
    let mut branch = s.branch;
    branch.incremental_trig = inner;
    let eval = sim
        .model
        .evaluate_from(hint, &theta, &theta_dot, s.potential, &branch)
        .expect("regular configuration");
    assert!(
        eval.vel.kin.s.abs() >= s.s_stop,
        "away from the singularity"
    );
    let input = ControlInput {
        model: &sim.model,
        eval: &eval,
        theta_dot: &theta_dot,
        reference: sim.reference.at(t),
        t_s: t,
    };
    let ctrl = sim.controller.compute(&input).expect("regular task");
    let acc = eval.reduced.forward(&ctrl.tau).expect("regular model");
    let deriv = State::from_column_slice(&[
        theta_dot[0],
        theta_dot[1],
        theta_dot[2],
        acc[0],
        acc[1],
        acc[2],
        ctrl.tau.dot(&theta_dot),
    ]);
    (eval, deriv)
}

/// One RK4 step from `(t, y)` whose first stage `k1` was evaluated at `q0`: three more
/// stages and the evaluation at the end (the next step's `k1`).
fn rk4_step(
    sim: &Simulation,
    dt: f64,
    t: f64,
    y: &State,
    q0: &Kinematics,
    k1: &State,
) -> (State, StepEval, State) {
    let (_, k2) = stage(sim, t + 0.5 * dt, &(y + k1 * (0.5 * dt)), q0, true);
    let (_, k3) = stage(sim, t + 0.5 * dt, &(y + k2 * (0.5 * dt)), q0, true);
    let (_, k4) = stage(sim, t + dt, &(y + k3 * dt), q0, true);
    let y1 = y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
    // The step's end: predicted from the step start, with fresh sin_cos (as the runner).
    let (e1, k1_next) = stage(sim, t + dt, &y1, q0, false);
    (y1, e1, k1_next)
}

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

    // The replica against the runner: one step from the start.
    let y0 = state_of(&sim.start.theta, &sim.theta_dot0, 0.0);
    let kin0 = Kinematics::new(sim.model.manipulator(), &sim.start).expect("regular start");
    let (ev0, k1) = stage(&sim, 0.0, &y0, &kin0, false);
    let (y1, _, _) = rk4_step(&sim, dt, 0.0, &y0, &ev0.vel.kin, &k1);
    let mut one = sc.clone();
    one.run.duration_s = dt;
    let rec = one.build(Path::new(".")).expect("builds").run().records[1];
    assert_eq!(
        rec.config.theta,
        Vector3::new(y1[0], y1[1], y1[2]),
        "replica = runner"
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
    let (ev, k1) = stage(&sim, last.t_s, &y, &q, false);
    let q = ev.vel.kin;

    let mut g = c.benchmark_group("sim");
    g.bench_function("closed_loop_step_rk4", |b| {
        b.iter(|| {
            rk4_step(
                &sim,
                dt,
                black_box(last.t_s),
                black_box(&y),
                black_box(&q),
                black_box(&k1),
            )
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
