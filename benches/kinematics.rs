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

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use rrr3::geometry::{
    BranchOptions, PotentialScale, WorkingMode, follow_branch, follow_branch_with,
    forward_kinematics_all, inverse_kinematics,
};
use rrr3::velocity::{Kinematics, PointChain, VelocitySet};

/// Active rates of the velocity case, rad/s.
const THETA_DOT: [f64; 3] = [0.3, -0.2, 0.5];
/// Seed of the branch-following step's Δθ.
const SEED: u64 = 0x4B1_5EED;
/// Size of the step's Δθ per component, rad (1e-4 s at ~1 rad/s).
const DTHETA_RAD: f64 = 1e-4;

fn geometry(c: &mut Criterion) {
    let (m, q) = rrr3::reference::paper_start();
    let theta = q.theta + rrr3::reference::seeded_dtheta(SEED, DTHETA_RAD);
    let opts = BranchOptions::default();
    // The case must be what it claims: one step that converges without halving.
    let (_, info) = follow_branch(&m, &q, &theta, &opts).expect("a 1e-4 rad step follows");
    assert_eq!(info.halvings, 0);
    let (sols, _) = forward_kinematics_all(&m, &q.theta).expect("FK at the start θ");
    assert_eq!(sols.len(), 2);

    let mut g = c.benchmark_group("geometry");
    g.bench_function("fk_branch_follow", |b| {
        b.iter(|| {
            follow_branch(
                black_box(&m),
                black_box(&q),
                black_box(&theta),
                black_box(&opts),
            )
        })
    });
    // The simulation's hot path: the same step with the start's Jφθ, S and mode supplied.
    let kin = Kinematics::new(&m, &q).expect("the start is regular");
    g.bench_function("fk_branch_follow_predicted", |b| {
        b.iter(|| {
            follow_branch_with(
                black_box(&m),
                black_box(&q),
                black_box(kin.predictor()),
                black_box(&theta),
                black_box(&opts),
            )
        })
    });
    g.bench_function("fk_all_modes", |b| {
        b.iter(|| forward_kinematics_all(black_box(&m), black_box(&q.theta)))
    });
    let pose = rrr3::reference::PAPER_START_POSE;
    g.bench_function("ik_paper_pose", |b| {
        b.iter(|| inverse_kinematics(black_box(&m), black_box(&pose), WorkingMode::PAPER))
    });
    g.finish();
}

fn velocity(c: &mut Criterion) {
    let (m, q) = rrr3::reference::paper_start();
    let centroid = PointChain::centroid(&m);
    let theta_dot = Vector3::from(THETA_DOT);
    let scale = PotentialScale::DetJEtaPhi;
    VelocitySet::new(&m, &centroid, &q, &theta_dot, scale).expect("the start is regular");

    let mut g = c.benchmark_group("velocity");
    g.bench_function("velocity_all", |b| {
        b.iter(|| {
            VelocitySet::new(
                black_box(&m),
                black_box(&centroid),
                black_box(&q),
                black_box(&theta_dot),
                black_box(scale),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, geometry, velocity);
criterion_main!(benches);
