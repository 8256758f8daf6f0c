//! The corridor: the dynamic programme against brute force, a synthetic bottleneck, the
//! paper's circle, and an infeasible path.

use rrr3_analysis::corridor::{
    CorridorOptions, bottleneck_profile, corridor, corridor_grid, plan_from_profile,
};
use rrr3_control::{Primitive, Reference, Segment, TimeScaling};
use rrr3_geometry::{Manipulator, WorkingMode};

/// A small deterministic generator (xorshift) for the brute-force grids.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Max over every slope-bounded profile of its min value, by enumeration.
fn brute(values: &[f64], ns: usize, na: usize, j0: usize, w: usize, periodic: bool) -> f64 {
    fn rec(
        v: &[f64],
        ns: usize,
        na: usize,
        i: usize,
        j: i64,
        w: i64,
        periodic: bool,
        acc: f64,
    ) -> f64 {
        let jj = if periodic {
            j.rem_euclid(na as i64)
        } else if (0..na as i64).contains(&j) {
            j
        } else {
            return f64::NEG_INFINITY;
        } as usize;
        let acc = acc.min(v[i * na + jj]);
        if i + 1 == ns {
            return acc;
        }
        (-w..=w)
            .map(|d| rec(v, ns, na, i + 1, j + d, w, periodic, acc))
            .fold(f64::NEG_INFINITY, f64::max)
    }
    rec(
        values,
        ns,
        na,
        0,
        j0 as i64,
        w as i64,
        periodic,
        f64::INFINITY,
    )
}

#[test]
fn dp_margin_equals_brute_force_over_all_slope_bounded_profiles() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut cases = 0;
    for trial in 0..600 {
        let ns = 2 + trial % 5;
        let na = 3 + (trial / 5) % 7;
        let w = trial % 3;
        let periodic = trial % 2 == 0;
        let j0 = (trial * 7) % na;
        let values: Vec<f64> = (0..ns * na)
            .map(|_| {
                let u = rng.next();
                if u < 0.25 { f64::NEG_INFINITY } else { u }
            })
            .collect();
        let want = brute(&values, ns, na, j0, w, periodic);
        match bottleneck_profile(&values, ns, na, j0, w, periodic) {
            Ok((m, cols)) => {
                // Same value (both are a min and max over the same finite set of numbers).
                assert_eq!(m, want, "trial {trial}");
                // The profile is admissible and attains it.
                assert_eq!(cols.len(), ns);
                assert_eq!(cols[0], j0 as i64);
                let mut mn = f64::INFINITY;
                for i in 0..ns {
                    if i > 0 {
                        assert!((cols[i] - cols[i - 1]).unsigned_abs() as usize <= w);
                    }
                    let j = if periodic {
                        cols[i].rem_euclid(na as i64) as usize
                    } else {
                        cols[i] as usize
                    };
                    mn = mn.min(values[i * na + j]);
                }
                assert_eq!(mn, m, "trial {trial}");
                cases += 1;
            }
            Err(_) => assert_eq!(want, f64::NEG_INFINITY, "trial {trial}"),
        }
    }
    assert!(cases > 100, "too few feasible cases: {cases}");
    // Wide windows (w > 12) take the monotone-deque path; whole-row windows the shortcut.
    for trial in 0..60 {
        let ns = 2 + trial % 2;
        let na = 28 + trial % 13;
        let w = 13 + trial % 3;
        let periodic = trial % 2 == 1 || trial % 5 == 0;
        let j0 = (trial * 11) % na;
        let values: Vec<f64> = (0..ns * na)
            .map(|_| {
                let u = rng.next();
                if u < 0.3 { f64::NEG_INFINITY } else { u }
            })
            .collect();
        let want = brute(&values, ns, na, j0, w, periodic);
        match bottleneck_profile(&values, ns, na, j0, w, periodic) {
            Ok((m, _)) => assert_eq!(m, want, "wide trial {trial}"),
            Err(_) => assert_eq!(want, f64::NEG_INFINITY, "wide trial {trial}"),
        }
    }
}

#[test]
fn dp_finds_a_known_bottleneck_on_a_synthetic_map() {
    // 60 path samples × 90 orientations, periodic. |S| = 1 everywhere except a wall at
    // sample 30 that is blocked but for one gap at column 70 of height 0.3, and a dip to
    // 0.5 at sample 10 on every column but 0..5. The start column is 2: the profile must
    // travel 22 columns (wrapping through 0) in 30 samples at w = 1 to reach the gap.
    let (ns, na) = (60, 90);
    let mut v = vec![1.0; ns * na];
    for j in 0..na {
        v[30 * na + j] = f64::NEG_INFINITY;
        if j >= 5 {
            v[10 * na + j] = 0.5;
        }
    }
    v[30 * na + 70] = 0.3;
    let (m, cols) = bottleneck_profile(&v, ns, na, 2, 1, true).unwrap();
    assert_eq!(m, 0.3);
    assert_eq!(cols[30].rem_euclid(na as i64), 70);
    // Going the short way round (through column 0) is the only way: 2 → −20 ≡ 70.
    assert_eq!(cols[30], -20);
    // Without wrap-around the gap is 68 columns away: out of reach in 30 samples.
    assert_eq!(bottleneck_profile(&v, ns, na, 2, 1, false), Err(30));
    // With a wider window the far way round is possible too; the gap is still the bottleneck.
    let (m2, _) = bottleneck_profile(&v, ns, na, 2, 3, false).unwrap();
    assert_eq!(m2, 0.3);
}

fn paper_circle() -> Reference {
    Reference::paper_circle()
}

#[test]
fn paper_circle_margin_matches_the_target_and_beats_a_fixed_orientation() {
    let m = Manipulator::paper();
    let mut opts = CorridorOptions::new(0.0);
    opts.max_turn_rad_per_m = 2.0 / 0.07;
    let c = corridor(&m, WorkingMode::PAPER, &paper_circle(), &opts).unwrap();
    assert!(c.feasible());
    // The target, from an independent implementation: m* = 0.637 ± 0.005, against
    // 0.629 for α held at 0.
    assert!((c.margin() - 0.637).abs() <= 0.005, "m* = {}", c.margin());
    let fixed = c.coarse.fixed_orientation_min_abs_s;
    assert!((fixed - 0.629).abs() <= 0.005, "fixed = {fixed}");
    assert!(c.margin() >= fixed);
    assert!(c.converged, "{} vs {}", c.margin(), c.margin_fine);
    // The profile obeys its constraints.
    let p = &c.coarse.profile;
    assert_eq!(p[0].alpha_rad, 0.0);
    for w in p.windows(2) {
        let slope = (w[1].alpha_rad - w[0].alpha_rad).abs() / (w[1].s_m - w[0].s_m);
        assert!(slope <= opts.max_turn_rad_per_m * (1.0 + 1e-9));
    }
    let min = p.iter().map(|s| s.abs_s).fold(f64::INFINITY, f64::min);
    assert_eq!(min, c.margin());
    assert_eq!(c.coarse.bottleneck.abs_s, c.margin());
    // A smooth plan keeps most of the margin (checked along the plan, by IK).
    let (_, info) = plan_from_profile(&m, WorkingMode::PAPER, &paper_circle(), &c.coarse).unwrap();
    assert!(info.min_abs_s >= 0.9 * c.margin(), "{info:?}");
}

#[test]
fn a_path_out_of_reach_is_infeasible_and_says_where() {
    // A line from the paper's start point to far outside the workspace.
    let r = Reference::new(vec![Segment {
        path: Primitive::Line {
            from: [0.23, 0.20],
            to: [0.23, 0.90],
        },
        scaling: TimeScaling::Cubic,
        duration_s: 2.0,
    }])
    .unwrap();
    let m = Manipulator::paper();
    let g = corridor_grid(&m, WorkingMode::PAPER, &r, &CorridorOptions::new(0.0)).unwrap();
    assert!(!g.feasible);
    assert_eq!(g.margin, 0.0);
    let b = g.bottleneck;
    // Blocked somewhere along the line, after the start and before the end.
    assert!(b.s_m > 0.0 && b.s_m < 0.7, "{b:?}");
    assert!((b.x_m - 0.23).abs() < 1e-12 && b.y_m > 0.2);
    assert!(b.t_s > 0.0 && b.t_s < 2.0);
    // The end of the line is out of reach at every α (so no corridor can exist).
    for k in 0..72 {
        let alpha = k as f64 * 5f64.to_radians();
        let y = 0.8;
        assert!(
            rrr3_analysis::atlas::SField::new(&m, WorkingMode::PAPER, alpha)
                .at(0.23, y)
                .is_none()
        );
    }
}

#[test]
fn bad_options_are_typed_errors() {
    let m = Manipulator::paper();
    let r = paper_circle();
    let mut o = CorridorOptions::new(0.0);
    o.max_turn_rad_per_m = -1.0;
    assert!(corridor_grid(&m, WorkingMode::PAPER, &r, &o).is_err());
    let mut o = CorridorOptions::new(0.0);
    o.alpha_range_rad = Some((0.5, 1.0));
    assert!(corridor_grid(&m, WorkingMode::PAPER, &r, &o).is_err());
    let mut o = CorridorOptions::new(f64::NAN);
    o.path_samples = 1;
    assert!(corridor_grid(&m, WorkingMode::PAPER, &r, &o).is_err());
}
