//! Benchmarks of the analysis layer (see `benches/README.md`).
//!
//! Group `analysis`: `atlas_grid_400x400_paper`, S(x, y) on a 400 × 400 grid over the paper
//! manipulator's workspace at α = 0.3196 rad (the paper's fig. 9b) in the paper's working
//! mode: 160 000 closed-form IK evaluations (the `OrientationIk` kernel), the unreachable
//! nodes marked `None`; and `zero_contour_400x400_paper`, the S = 0 curves of that grid by
//! marching squares; `corridor_paper`, the orientation corridor of the paper's circle at
//! ρ = 2/R on the default grid (400 path samples × 799 orientation cells of ρΔs/4, one
//! periodic turn): |S| at the cells a profile reaches, a path point at a time over a column
//! of orientations, the bottleneck pass, the ridge-following second pass, the back-tracking
//! and the profile by IK; `corridor_margin_paper`, the margin alone (the value pass, two
//! rows of memory: what a design study asks for); `corridor_paper_checked`, the solve with
//! the check on the finer, different grid (639 × 1598, w = 5) that `rrr3 corridor` runs.

mod common;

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
    let c = common::CorridorCase::new();
    g.bench_function("corridor_paper", |b| b.iter(|| c.corridor_paper()));
    g.bench_function("corridor_margin_paper", |b| {
        b.iter(|| c.corridor_margin_paper())
    });
    g.sample_size(10);
    g.bench_function("corridor_paper_checked", |b| {
        b.iter(|| c.corridor_paper_checked())
    });
    g.finish();
}

criterion_group!(benches, analysis);
criterion_main!(benches);
