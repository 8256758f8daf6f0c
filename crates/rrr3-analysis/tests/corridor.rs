//! The corridor: the dynamic programme against brute force, a synthetic bottleneck, the
//! paper's circle, and an infeasible path.

use rrr3_analysis::corridor::{
    CONVERGED_TOL, CorridorOptions, bottleneck_profile, corridor, corridor_grid, plan_from_profile,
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

// ---- The slope bound at any turn rate (the grid is sized from ρ) ----

use proptest::prelude::*;
use rrr3_analysis::corridor::{
    MAX_GRID_CELLS, bottleneck_margin, corridor_margin, grid_spec, grid_specs,
};

/// ρ over the range the corridor promises to honour, rad/m.
const RHO_MIN: f64 = 0.5;
const RHO_MAX: f64 = 200.0;

/// A straight line of length `len` (the corridor's grid depends on the path only through
/// its length).
fn line(len: f64) -> Reference {
    Reference::new(vec![Segment {
        path: Primitive::Line {
            from: [0.2, 0.2],
            to: [0.2 + len, 0.2],
        },
        scaling: TimeScaling::Cubic,
        duration_s: 1.0,
    }])
    .unwrap()
}

fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// The bound the grid applies, `w·Δα/Δs`, lies in [0.98 ρ, ρ] for every ρ from 0.5 to
    /// 200 rad/m on any path length, at the defaults and on the check's grid, and the
    /// stored grid stays within its memory bound.
    #[test]
    fn the_applied_slope_bound_is_rho_within_two_percent(
        rho in log_uniform(RHO_MIN, RHO_MAX),
        len in log_uniform(1e-3, 20.0),
        alpha in -3.0f64..3.0,
    ) {
        let mut o = CorridorOptions::new(alpha);
        o.max_turn_rad_per_m = rho;
        let (g, f) = grid_specs(&line(len), &o).unwrap();
        for (what, s) in [("grid", g), ("check", f)] {
            let eff = s.effective_max_turn_rad_per_m;
            prop_assert!(eff <= rho * (1.0 + 1e-12) && eff >= 0.98 * rho,
                "{what}: ρ {rho}, L {len}: applied {eff} ({s:?})");
            prop_assert!(s.window_cells >= 4, "{what}: {s:?}");
        }
        // The check differs in every discretisation.
        prop_assert!(f.path_step_m < g.path_step_m);
        prop_assert!(f.alpha_step_rad < g.alpha_step_rad);
        prop_assert_ne!(f.window_cells, g.window_cells);
        // At the defaults the stored grid is at most 400 × 3193 cells.
        prop_assert!(g.cells() <= 400 * 3193 && g.cells() <= MAX_GRID_CELLS, "{g:?}");
    }

    /// On random synthetic maps over the grid that a random ρ builds (slow and fast, periodic
    /// and not), the programme's margin equals the brute-force maximum over every
    /// slope-bounded profile of the same grid, by both passes.
    #[test]
    fn the_margin_is_the_brute_force_optimum_over_slope_bounded_profiles(
        rho in log_uniform(RHO_MIN, RHO_MAX),
        len in log_uniform(0.01, 0.5),
        ns in 2usize..5,
        alpha_samples in prop::sample::select(vec![64usize, 90, 200]),
        seed in any::<u64>(),
    ) {
        let mut o = CorridorOptions::new(0.1);
        o.max_turn_rad_per_m = rho;
        o.path_samples = ns;
        o.alpha_samples = alpha_samples;
        let g = grid_spec(&line(len), &o).unwrap();
        // Brute force is (2w + 1)^(Ns − 1) profiles: keep it small.
        prop_assume!((2 * g.window_cells + 1).pow(ns as u32 - 1) <= 200_000);
        let (na, w, j0) = (g.alpha_columns, g.window_cells, g.start_column);
        let mut rng = Rng(seed | 1);
        let values: Vec<f64> = (0..ns * na)
            .map(|_| {
                let u = rng.next();
                if u < 0.3 { f64::NEG_INFINITY } else { u }
            })
            .collect();
        let want = brute(&values, ns, na, j0, w, g.periodic);
        let by_value = bottleneck_margin(&values, ns, na, j0, w, g.periodic);
        match bottleneck_profile(&values, ns, na, j0, w, g.periodic) {
            Ok((m, cols)) => {
                prop_assert_eq!(m, want);
                prop_assert_eq!(by_value, Ok(m));
                prop_assert_eq!(cols[0], j0 as i64);
                for k in cols.windows(2) {
                    prop_assert!((k[1] - k[0]).unsigned_abs() as usize <= w);
                }
            }
            Err(row) => {
                prop_assert_eq!(want, f64::NEG_INFINITY);
                prop_assert_eq!(by_value, Err(row));
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// The reported profile starts at the start orientation, obeys |Δα| ≤ ρ·Δs between
    /// consecutive nodes, and its smallest |S| by IK at its own nodes is the reported margin;
    /// the margin is never below the fixed orientation's.
    #[test]
    fn the_profile_obeys_the_bound_and_its_ik_margin_is_the_margin(
        rho in log_uniform(RHO_MIN, RHO_MAX),
        mode_index in 0usize..8,
        start in -0.3f64..0.3,
    ) {
        let m = Manipulator::paper();
        let mode = WorkingMode::all()[mode_index];
        let mut o = CorridorOptions::new(start);
        o.max_turn_rad_per_m = rho;
        o.path_samples = 200;
        let g = corridor_grid(&m, mode, &paper_circle(), &o).unwrap();
        prop_assume!(g.feasible);
        let p = &g.profile;
        prop_assert_eq!(p.len(), 200);
        prop_assert_eq!(p[0].alpha_rad, start);
        for k in p.windows(2) {
            let turn = (k[1].alpha_rad - k[0].alpha_rad).abs();
            prop_assert!(turn <= rho * (k[1].s_m - k[0].s_m) * (1.0 + 1e-9) + 1e-12,
                "turn {turn} over {}", k[1].s_m - k[0].s_m);
        }
        let by_ik = p
            .iter()
            .map(|q| {
                let pose = rrr3_geometry::Pose { x_m: q.x_m, y_m: q.y_m, alpha_rad: q.alpha_rad };
                rrr3_analysis::corridor::abs_s_with_sign(&m, mode, &pose, g.start_sign)
            })
            .fold(f64::INFINITY, f64::min);
        prop_assert_eq!(by_ik, g.margin);
        prop_assert!(g.margin >= g.fixed_orientation_min_abs_s);
        // The row pass gives the same margin to rounding.
        let alone = corridor_margin(&m, mode, &paper_circle(), &o).unwrap();
        prop_assert!((alone - g.margin).abs() <= 1e-12, "{alone} vs {}", g.margin);
    }
}

/// The old grid fixed `Δα = 2π/720` and moved `w = ⌊ρ·Δs/Δα⌋` cells per sample; at
/// ρ = 3 rad/m on the paper's circle that is 0 on the 400 × 720 grid and on its 799 × 1440
/// check alike, so the old check compared the fixed orientation with itself and said
/// `converged` at m* = 0.6293. A slow turn does better than that by more than the tolerance:
/// the new grid applies ρ, finds it, and its check (another Δs, Δα and w) agrees.
#[test]
fn the_old_check_said_converged_wrongly_at_a_slow_turn_and_the_new_one_does_not() {
    let m = Manipulator::paper();
    let r = paper_circle();
    let len = 2.0 * std::f64::consts::PI * 0.07;
    let old_w = |ns: usize, na: usize| {
        let ds = len / (ns - 1) as f64;
        (3.0 * ds / (std::f64::consts::TAU / na as f64) + 1e-9).floor() as usize
    };
    assert_eq!((old_w(400, 720), old_w(799, 1440)), (0, 0));
    let mut o = CorridorOptions::new(0.0);
    o.max_turn_rad_per_m = 3.0;
    let c = corridor(&m, WorkingMode::PAPER, &r, &o).unwrap();
    let fixed = c.coarse.fixed_orientation_min_abs_s;
    // What the old check called converged (w = 0: α held) is wrong by more than its
    // tolerance.
    assert!(
        c.margin() - fixed > CONVERGED_TOL,
        "{} vs {fixed}",
        c.margin()
    );
    // The new check compares two grids that differ in every discretisation, and they agree.
    assert_ne!(c.fine.window_cells, c.coarse.window_cells);
    assert!(c.fine.path_step_m < c.coarse.spec.path_step_m);
    assert!(c.fine.alpha_step_rad < c.coarse.spec.alpha_step_rad);
    assert!(c.converged, "{} vs {}", c.margin(), c.margin_fine);
    let eff = c.coarse.effective_max_turn_rad_per_m();
    assert!((0.98 * 3.0..=3.0).contains(&eff), "{eff}");
}

/// A grid too coarse to converge says so: 8 path samples on the paper's circle step over
/// the bottleneck (m* = 0.719 against about 0.637), and the check's grid (14 samples) sees
/// 0.645.
#[test]
fn a_grid_too_coarse_is_not_called_converged() {
    let m = Manipulator::paper();
    let mut o = CorridorOptions::new(0.0);
    o.path_samples = 8;
    o.alpha_samples = 64;
    let c = corridor(&m, WorkingMode::PAPER, &paper_circle(), &o).unwrap();
    assert!(
        (c.margin() - c.margin_fine).abs() > CONVERGED_TOL && !c.converged,
        "{} vs {}",
        c.margin(),
        c.margin_fine
    );
}
