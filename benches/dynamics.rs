//! Benchmarks of the dynamics layer and of the per-step hot path (see `benches/README.md`).
//!
//! Group `dynamics`: the reduced model body by body (`dynamics_reduced`), the multiplier form
//! as one 11×11 KKT solve (`dynamics_multipliers`), and the reduced model through the 7×7
//! matrices (`dynamics_full_7x7`, for comparison), all from a solved `Kinematics` + `Rates` at
//! the paper's start pose with θ̇ = (0.3, −0.2, 0.5) rad/s.
//!
//! Group `step`: `step_fk_dynamics`, one step of the simulation's hot path without the control
//! law: [`Model::evaluate`] (branch-following FK from the start configuration to θ + Δθ, the
//! velocity set, the reduced model) followed by [`Reduced::forward`](rrr3::dynamics::Reduced);
//! and `step_fk_dynamics_from`, the same through [`Model::evaluate_from_into`], the form the
//! simulation's integrator calls (FK predicted from the step start's factored Jacobians, FK's
//! cosines and sines reused by the velocity layer, the evaluation built in place).

mod common;

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use rrr3::dynamics::Model;
use rrr3::velocity::Kinematics;

use common::{TAU, THETA_DOT};

fn dynamics(c: &mut Criterion) {
    let (m, q0) = rrr3::reference::paper_start();
    let model = Model::new(m.clone());
    let kin = Kinematics::new(&m, &q0).expect("regular start");
    let rates = kin.rates(&m, &Vector3::from(THETA_DOT));
    let tau = Vector3::from(TAU);

    let mut g = c.benchmark_group("dynamics");
    g.bench_function("dynamics_reduced", |b| {
        b.iter(|| model.reduced(black_box(&kin), black_box(&rates)))
    });
    g.bench_function("dynamics_multipliers", |b| {
        b.iter(|| model.multipliers(black_box(&kin), black_box(&rates), black_box(&tau)))
    });
    g.bench_function("dynamics_full_7x7", |b| {
        b.iter(|| model.reduced_from_full(black_box(&kin), black_box(&rates)))
    });
    g.finish();
}

fn step(c: &mut Criterion) {
    let mut case = common::Step::new();
    let mut g = c.benchmark_group("step");
    g.bench_function("step_fk_dynamics", |b| b.iter(|| case.step_fk_dynamics()));
    g.bench_function("step_fk_dynamics_from", |b| {
        b.iter(|| case.step_fk_dynamics_from())
    });
    g.finish();
}

criterion_group!(benches, dynamics, step);
criterion_main!(benches);
