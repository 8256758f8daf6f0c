//! Benchmarks of the analysis layer (see `benches/README.md`).
//!
//! Group `analysis`: `atlas_grid_400x400_paper`, S(x, y) on a 400 × 400 grid over the paper
//! manipulator's workspace at α = 0.3196 rad (the paper's fig. 9b) in the paper's working
//! mode: 160 000 closed-form IK evaluations (the `OrientationIk` kernel), the unreachable
//! nodes marked `None`; and `zero_contour_400x400_paper`, the S = 0 curves of that grid by
//! marching squares.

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
    g.finish();
}

criterion_group!(benches, analysis);
criterion_main!(benches);
