//! Benchmarks of the geometry and velocity layers (see `benches/README.md`).
//!
//! Group `geometry`: `fk_branch_follow`, one branch-following FK step from the paper's start
//! configuration to θ + Δθ with a seeded Δθ of about 1e-4 rad per joint (one 1e-4 s
//! simulation step at ~1 rad/s); `fk_branch_follow_predicted`, the same step through
//! `follow_branch_with` with the start's Jφθ supplied (as the simulation's integrator does);
//! `fk_all_modes`, every assembly mode at the start θ; and `ik_paper_pose`, closed-form IK of
//! the paper's start pose in mode `+-+`.
//!
//! Group `velocity`: `velocity_all`, the whole velocity set the controller needs
//! ([`VelocitySet::new`]: Jφθ, Jqθ, q̇, J̇qθ·θ̇, J1, J̇1·θ̇, ∂P/∂θ) at the start configuration
//! with θ̇ = (0.3, −0.2, 0.5) rad/s.

mod common;

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rrr3::geometry::{WorkingMode, follow_branch_with, inverse_kinematics};
use rrr3::velocity::Kinematics;

fn geometry(c: &mut Criterion) {
    // The case is what it claims (asserted by its setup): one step that converges without
    // halving, and two assembly modes at the start θ.
    let case = common::Geometry::new();
    let mut g = c.benchmark_group("geometry");
    g.bench_function("fk_branch_follow", |b| b.iter(|| case.fk_branch_follow()));
    // The simulation's hot path: the same step with the start's Jφθ, S and mode supplied.
    let kin = Kinematics::new(&case.m, &case.q).expect("the start is regular");
    g.bench_function("fk_branch_follow_predicted", |b| {
        b.iter(|| {
            follow_branch_with(
                black_box(&case.m),
                black_box(&case.q),
                black_box(kin.predictor()),
                black_box(&case.theta),
                black_box(&case.opts),
            )
        })
    });
    g.bench_function("fk_all_modes", |b| b.iter(|| case.fk_all_modes()));
    let pose = rrr3::reference::PAPER_START_POSE;
    g.bench_function("ik_paper_pose", |b| {
        b.iter(|| inverse_kinematics(black_box(&case.m), black_box(&pose), WorkingMode::PAPER))
    });
    g.finish();
}

fn velocity(c: &mut Criterion) {
    let case = common::Velocity::new();
    let mut g = c.benchmark_group("velocity");
    g.bench_function("velocity_all", |b| b.iter(|| case.velocity_all()));
    g.finish();
}

criterion_group!(benches, geometry, velocity);
criterion_main!(benches);
