//! Benchmarks of the analysis layer (see `benches/README.md`).
//!
//! Group `analysis`: `atlas_grid_400x400_paper`, S(x, y) on a 400 × 400 grid over the paper
//! manipulator's workspace at α = 0.3196 rad (the paper's fig. 9b) in the paper's working
//! mode: 160 000 closed-form IK evaluations (the `OrientationIk` kernel), the unreachable
//! nodes marked `None`; and `zero_contour_400x400_paper`, the S = 0 curves of that grid by
//! marching squares; `corridor_paper`, the orientation corridor of the paper's circle on a
//! 400 × 720 grid (path samples × orientations per turn, ρ = 2/R) — 288 000 IK evaluations,
//! the bottleneck programme and its ridge-following second pass, and the back-tracking —
//! (target ≤ 20 ms); `corridor_paper_checked`, the same with the check at twice the
//! resolution that `rrr3 corridor` runs.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use rrr3::analysis::{Region, atlas_grid, contours};
use rrr3::geometry::{Manipulator, WorkingMode};

/// The orientation of the grid, rad (the paper's fig. 9b snapshot).
const ALPHA_RAD: f64 = 0.3196;
/// Grid nodes per side.
const N: usize = 400;

fn analysis(c: &mut Criterion) {
    let m = Manipulator::paper();
    let region = Region::workspace(&m);
    let mut g = c.benchmark_group("analysis");
    g.bench_function("atlas_grid_400x400_paper", |b| {
        b.iter(|| {
            atlas_grid(
                black_box(&m),
                WorkingMode::PAPER,
                black_box(ALPHA_RAD),
                black_box(region),
                N,
                N,
            )
        })
    });
    let grid = atlas_grid(&m, WorkingMode::PAPER, ALPHA_RAD, region, N, N).expect("a valid grid");
    g.bench_function("zero_contour_400x400_paper", |b| {
        b.iter(|| contours(black_box(&grid), 0.0))
    });
    let reference = rrr3::control::Reference::paper_circle();
    let mut opts = rrr3::analysis::CorridorOptions::new(0.0);
    opts.max_turn_rad_per_m = 2.0 / 0.07;
    g.bench_function("corridor_paper", |b| {
        b.iter(|| {
            rrr3::analysis::corridor_grid(
                black_box(&m),
                WorkingMode::PAPER,
                black_box(&reference),
                black_box(&opts),
            )
        })
    });
    g.sample_size(10);
    g.bench_function("corridor_paper_checked", |b| {
        b.iter(|| {
            rrr3::analysis::corridor(
                black_box(&m),
                WorkingMode::PAPER,
                black_box(&reference),
                black_box(&opts),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, analysis);
criterion_main!(benches);
