//! Tests of the analysis layer: atlas values against the geometry crate's IK and S,
//! unreachable nodes, contours, the path map, and typed errors for bad input.

use rrr3_analysis::{
    AnalysisError, Grid, Region, SField, atlas_grid, contours, path_alpha_map, s_by_ik,
};
use rrr3_geometry::{Manipulator, Pose, WorkingMode};

#[test]
fn atlas_values_equal_s_from_the_geometry_crate_and_unreachable_is_none() {
    let m = Manipulator::paper();
    let region = Region::workspace(&m);
    let mut reachable = 0;
    let mut unreachable = 0;
    for mode in WorkingMode::all() {
        for alpha in [-2.0, -0.7, 0.0, 0.3196, 1.2, 3.0] {
            let g = atlas_grid(&m, mode, alpha, region, 41, 37).unwrap();
            for j in 0..g.ny {
                for i in 0..g.nx {
                    let pose = Pose {
                        x_m: g.x(i),
                        y_m: g.y(j),
                        alpha_rad: alpha,
                    };
                    match (g.get(i, j), s_by_ik(&m, mode, &pose)) {
                        (Some(a), Some(b)) => {
                            // Both are closed-form and differ by rounding, amplified near a
                            // stretched or folded leg where acos has slope 1/sin γ.
                            let q = rrr3_geometry::inverse_kinematics(&m, &pose, mode).unwrap();
                            let sin_g = rrr3_geometry::closure::type_i_measure(
                                &rrr3_geometry::Trig::new(&q),
                            );
                            let tol = 64.0 * f64::EPSILON / sin_g.max(1e-6);
                            assert!(
                                (a - b).abs() <= tol,
                                "{mode} {alpha} {i} {j}: {a} vs {b} (tol {tol:e})"
                            );
                            reachable += 1;
                        }
                        (None, None) => unreachable += 1,
                        (a, b) => panic!("{mode} α={alpha} ({i}, {j}): atlas {a:?}, IK {b:?}"),
                    }
                }
            }
        }
    }
    assert!(
        reachable > 1000 && unreachable > 1000,
        "{reachable} {unreachable}"
    );
}

#[test]
fn the_paper_start_is_reachable_and_far_from_singular_at_alpha_zero() {
    let m = Manipulator::paper();
    let s = SField::new(&m, WorkingMode::PAPER, 0.0)
        .at(0.23, 0.20)
        .unwrap();
    let pose = Pose {
        x_m: 0.23,
        y_m: 0.20,
        alpha_rad: 0.0,
    };
    assert!((s - s_by_ik(&m, WorkingMode::PAPER, &pose).unwrap()).abs() < 1e-14);
    // far outside the base: None, not S = 0
    assert_eq!(SField::new(&m, WorkingMode::PAPER, 0.0).at(2.0, 2.0), None);
}

#[test]
fn contours_of_a_plane_are_one_straight_line_and_skip_unreachable_cells() {
    let region = Region {
        x_min: 0.0,
        x_max: 1.0,
        y_min: 0.0,
        y_max: 1.0,
    };
    let (nx, ny) = (21, 11);
    let mut g = Grid {
        region,
        nx,
        ny,
        values: vec![None; nx * ny],
    };
    for j in 0..ny {
        for i in 0..nx {
            let x = g.x(i);
            g.values[j * nx + i] = Some(x - 0.33);
        }
    }
    let lines = contours(&g, 0.0);
    assert_eq!(lines.len(), 1);
    assert_eq!(lines[0].len(), ny);
    assert!(lines[0].iter().all(|p| (p.0 - 0.33).abs() < 1e-12));
    // Knock out the top half: the line stops at the unreachable edge.
    for j in 6..ny {
        for i in 0..nx {
            g.values[j * nx + i] = None;
        }
    }
    let lines = contours(&g, 0.0);
    assert_eq!(lines.len(), 1);
    assert!(lines[0].iter().all(|p| p.1 <= g.y(5) + 1e-12));
    // A hand-built grid without cells, or whose values do not fill it, has no curves.
    for (nx, ny, len) in [(0, 0, 0), (1, 5, 5), (5, 1, 5), (4, 4, 15)] {
        let bad = Grid {
            region,
            nx,
            ny,
            values: vec![Some(1.0); len],
        };
        assert!(contours(&bad, 0.0).is_empty(), "{nx} × {ny}, {len} values");
    }
}

#[test]
fn bad_atlas_inputs_are_typed_errors() {
    let m = Manipulator::paper();
    let r = Region::workspace(&m);
    assert!(matches!(
        atlas_grid(&m, WorkingMode::PAPER, 0.0, r, 1, 10),
        Err(AnalysisError::OutOfRange { .. })
    ));
    assert!(matches!(
        atlas_grid(&m, WorkingMode::PAPER, f64::NAN, r, 10, 10),
        Err(AnalysisError::OutOfRange { .. })
    ));
    let empty = Region {
        x_min: 1.0,
        x_max: 0.0,
        y_min: 0.0,
        y_max: 1.0,
    };
    assert!(matches!(
        atlas_grid(&m, WorkingMode::PAPER, 0.0, empty, 10, 10),
        Err(AnalysisError::EmptyRegion { .. })
    ));
    let reference = rrr3_control::Reference::paper_circle();
    assert!(path_alpha_map(&m, WorkingMode::PAPER, &reference, 10, 10, (1.0, -1.0)).is_err());
}

/// The paper's circle: centre (0.30, 0.20) m, radius 0.07 m (`Reference::paper_circle`).
const CIRCLE_CENTRE_M: [f64; 2] = [0.30, 0.20];
/// Radius of the paper's circle, metres.
const CIRCLE_RADIUS_M: f64 = 0.07;

#[test]
fn path_map_is_s_at_evenly_spaced_points_of_the_path() {
    let m = Manipulator::paper();
    let reference = rrr3_control::Reference::paper_circle();
    let (n_path, n_alpha) = (90, 37);
    let map = path_alpha_map(
        &m,
        WorkingMode::PAPER,
        &reference,
        n_path,
        n_alpha,
        (-std::f64::consts::PI, std::f64::consts::PI),
    )
    .unwrap();
    assert_eq!(map.points.len(), n_path);
    assert_eq!(map.alphas_rad.len(), n_alpha);
    assert_eq!(map.values.len(), n_path * n_alpha);
    let length = std::f64::consts::TAU * CIRCLE_RADIUS_M;
    // The sampled length is that of the inscribed polygon of the fine sampling (4·n_path
    // points): short of the circle's by at most L·(Δφ)²/24 with Δφ = 2π/(4·n_path).
    let dphi = std::f64::consts::TAU / (4 * n_path) as f64;
    let chord_tol = length * dphi * dphi / 24.0 + 1e-15;
    let last = map.points.last().unwrap().distance_m;
    assert!((last - length).abs() <= chord_tol, "{last} vs {length}");
    for (c, p) in map.points.iter().enumerate() {
        // evenly spaced in distance
        let d = last * c as f64 / (n_path - 1) as f64;
        assert!((p.distance_m - d).abs() <= 4.0 * f64::EPSILON * length);
        // on the circle, to the chord's sagitta R·(1 − cos(Δφ/2)) ≤ R·Δφ²/8
        let r = (p.xy[0] - CIRCLE_CENTRE_M[0]).hypot(p.xy[1] - CIRCLE_CENTRE_M[1]);
        assert!(
            (r - CIRCLE_RADIUS_M).abs() <= CIRCLE_RADIUS_M * dphi * dphi / 8.0 + 1e-15,
            "{c}: radius {r}"
        );
    }
    let mut reachable = 0;
    for (row, &alpha) in map.alphas_rad.iter().enumerate() {
        for (col, p) in map.points.iter().enumerate() {
            let pose = Pose {
                x_m: p.xy[0],
                y_m: p.xy[1],
                alpha_rad: alpha,
            };
            match (
                map.values[row * n_path + col],
                s_by_ik(&m, WorkingMode::PAPER, &pose),
            ) {
                (Some(a), Some(b)) => {
                    // far from a folded or stretched leg on this path: plain rounding
                    assert!((a - b).abs() <= 1e-12, "{row} {col}: {a} vs {b}");
                    reachable += 1;
                }
                (None, None) => {}
                (a, b) => panic!("{row} {col}: map {a:?}, IK {b:?}"),
            }
        }
    }
    assert!(reachable > n_path * n_alpha / 4, "{reachable}");
    // as a grid over (distance, α)
    let g = map.as_grid();
    assert_eq!((g.nx, g.ny), (n_path, n_alpha));
    assert!((g.x(n_path - 1) - last).abs() <= 4.0 * f64::EPSILON * length);
    assert_eq!(g.get(3, 5), map.values[5 * n_path + 3]);
}

#[test]
fn path_distance_follows_the_time_law_and_holds_at_the_ends() {
    let reference = rrr3_control::Reference::paper_circle();
    let length = std::f64::consts::TAU * CIRCLE_RADIUS_M;
    let t_end = reference.duration_s();
    assert_eq!(rrr3_analysis::path_distance_at(&reference, -1.0), 0.0);
    assert_eq!(rrr3_analysis::path_distance_at(&reference, 0.0), 0.0);
    let end = rrr3_analysis::path_distance_at(&reference, t_end + 1.0);
    assert!((end - length).abs() <= 4.0 * f64::EPSILON * length);
    // non-decreasing in time
    let mut before = 0.0;
    for k in 0..=200 {
        let d = rrr3_analysis::path_distance_at(&reference, t_end * k as f64 / 200.0);
        assert!(d >= before, "{k}");
        before = d;
    }
}

#[test]
fn every_pose_reachable_at_a_sampled_orientation_lies_in_the_workspace_region() {
    let m = Manipulator::paper();
    let r = Region::workspace(&m);
    assert!(r.validate().is_ok());
    // A wide box around the base; Region::workspace is the union over α in 5° steps of the
    // bounding boxes of the three reach discs, so a pose reachable at such an α is inside.
    let mut inside = 0;
    for k in 0..72 {
        let alpha = (k as f64 * 5.0).to_radians();
        for mode in [WorkingMode::PAPER, WorkingMode::all()[0]] {
            let f = SField::new(&m, mode, alpha);
            for ix in 0..50 {
                for iy in 0..50 {
                    let (x, y) = (-0.2 + 0.016 * ix as f64, -0.2 + 0.016 * iy as f64);
                    if f.at(x, y).is_some() {
                        assert!(
                            r.x_min <= x && x <= r.x_max && r.y_min <= y && y <= r.y_max,
                            "({x}, {y}) at α = {alpha}"
                        );
                        inside += 1;
                    }
                }
            }
        }
    }
    assert!(inside > 1000, "{inside}");
}
