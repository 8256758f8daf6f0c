//! The finished maps that figures draw: each grid with its `S = 0` curves, in the units the
//! figure's axes use, and the path data drawn beside them.
//!
//! A figure crate draws these values as they are; every number in them is computed here,
//! from the functions of [`atlas`](crate::atlas), [`path`](crate::path) and
//! [`contour`](crate::contour).

use rrr3_control::Reference;
use rrr3_geometry::{Manipulator, WorkingMode};

use crate::AnalysisError;
use crate::atlas::{Grid, Region, SField, atlas_grid};
use crate::contour::{Polyline, contours};
use crate::path::{path_alpha_map, path_distance_at, path_points};

/// `S(x, y)` at one orientation and working mode with its `S = 0` curves: one contour
/// snapshot, one atlas panel or one animation frame's background.
#[derive(Debug, Clone, PartialEq)]
pub struct SnapshotMap {
    /// The working mode of the map.
    pub mode: WorkingMode,
    /// The orientation α of the map, radians.
    pub alpha_rad: f64,
    /// `S` at the grid's nodes (centroid positions, metres); `None`: unreachable.
    pub grid: Grid,
    /// The `S = 0` curves of [`grid`](Self::grid) (by [`contours`]), metres.
    pub zero: Vec<Polyline>,
}

/// `S(x, y)` at orientation `alpha_rad` in `mode` over `region` on a `resolution ×
/// resolution` grid of nodes ([`atlas_grid`]), with its `S = 0` curves.
///
/// # Errors
/// As [`atlas_grid`]: [`AnalysisError::EmptyRegion`], [`AnalysisError::OutOfRange`] for a
/// resolution outside `2..=MAX_RESOLUTION` or a non-finite α.
pub fn snapshot_map(
    m: &Manipulator,
    mode: WorkingMode,
    alpha_rad: f64,
    region: Region,
    resolution: usize,
) -> Result<SnapshotMap, AnalysisError> {
    let grid = atlas_grid(m, mode, alpha_rad, region, resolution, resolution)?;
    let zero = contours(&grid, 0.0);
    Ok(SnapshotMap {
        mode,
        alpha_rad,
        grid,
        zero,
    })
}

/// One [`snapshot_map`] per orientation of `alphas_rad`, in order, all over `region` in
/// `mode`.
///
/// # Errors
/// As [`snapshot_map`], for the first orientation that fails.
pub fn snapshot_maps(
    m: &Manipulator,
    mode: WorkingMode,
    alphas_rad: &[f64],
    region: Region,
    resolution: usize,
) -> Result<Vec<SnapshotMap>, AnalysisError> {
    alphas_rad
        .iter()
        .map(|&a| snapshot_map(m, mode, a, region, resolution))
        .collect()
}

/// One [`snapshot_map`] per working mode, in the order of [`WorkingMode::all`], all at
/// orientation `alpha_rad` over `region`.
///
/// # Errors
/// As [`snapshot_map`].
pub fn mode_maps(
    m: &Manipulator,
    alpha_rad: f64,
    region: Region,
    resolution: usize,
) -> Result<Vec<SnapshotMap>, AnalysisError> {
    WorkingMode::all()
        .into_iter()
        .map(|mode| snapshot_map(m, mode, alpha_rad, region, resolution))
        .collect()
}

/// The nodes and orientations of a [`path_map_degrees`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathMapSpec {
    /// Nodes along the path.
    pub n_path: usize,
    /// Nodes along α.
    pub n_alpha: usize,
    /// The orientations `(α_min, α_max)`, radians.
    pub alpha_range_rad: (f64, f64),
}

/// `S` over (distance along the path, α) as a grid whose y axis is in **degrees**, with its
/// `S = 0` curves in the same units: the map as a figure draws it.
#[derive(Debug, Clone, PartialEq)]
pub struct PathMapDegrees {
    /// x: distance along the path (m), y: orientation α (deg); the values as in
    /// [`PathAlphaMap`](crate::PathAlphaMap) (signed `S`, `None`: unreachable).
    pub grid_deg: Grid,
    /// The `S = 0` curves of [`grid_deg`](Self::grid_deg), in (m, deg).
    pub zero_deg: Vec<Polyline>,
}

/// [`path_alpha_map`] of `spec`, turned into a grid over (distance in m, α in degrees), and
/// its `S = 0` curves, contoured in those units.
///
/// # Errors
/// As [`path_alpha_map`]: [`AnalysisError::OutOfRange`] for a resolution outside
/// `2..=MAX_RESOLUTION` or a bad α range.
pub fn path_map_degrees(
    m: &Manipulator,
    mode: WorkingMode,
    reference: &Reference,
    spec: &PathMapSpec,
) -> Result<PathMapDegrees, AnalysisError> {
    let map = path_alpha_map(
        m,
        mode,
        reference,
        spec.n_path,
        spec.n_alpha,
        spec.alpha_range_rad,
    )?;
    let mut grid_deg = map.as_grid();
    grid_deg.region.y_min = grid_deg.region.y_min.to_degrees();
    grid_deg.region.y_max = grid_deg.region.y_max.to_degrees();
    let zero_deg = contours(&grid_deg, 0.0);
    Ok(PathMapDegrees { grid_deg, zero_deg })
}

/// The geometric path of `reference` as a polyline of `(x, y)` in metres, sampled as by
/// [`path_points`] with `n` points.
pub fn path_polyline(reference: &Reference, n: usize) -> Polyline {
    path_points(reference, n)
        .iter()
        .map(|p| (p.xy[0], p.xy[1]))
        .collect()
}

/// [`path_distance_at`] at each of `times_s`, in order: where along the path (metres) the
/// reference is at those instants.
pub fn path_distances_at(
    reference: &Reference,
    times_s: impl IntoIterator<Item = f64>,
) -> Vec<f64> {
    times_s
        .into_iter()
        .map(|t| path_distance_at(reference, t))
        .collect()
}

/// `S` along the reference at a fixed orientation: `(t, S)` at the reference point of each
/// of the `samples + 1` instants `t = duration_s · k / samples` (`k = 0..=samples`), by IK
/// in `mode` at `alpha_rad`, cut into pieces where the point is reachable (an unreachable
/// instant ends a piece; no piece is empty). `samples = 0` is the one instant `t = 0`.
pub fn fixed_orientation_s(
    m: &Manipulator,
    mode: WorkingMode,
    reference: &Reference,
    alpha_rad: f64,
    duration_s: f64,
    samples: usize,
) -> Vec<Polyline> {
    let field = SField::new(m, mode, alpha_rad);
    let n = samples.max(1);
    let mut pieces: Vec<Polyline> = vec![Vec::new()];
    for k in 0..=samples {
        let t = duration_s * k as f64 / n as f64;
        let r = reference.at(t).r;
        match field.at(r.x, r.y) {
            Some(s) => pieces.last_mut().map_or((), |l| l.push((t, s))),
            None => {
                if pieces.last().is_some_and(|l| !l.is_empty()) {
                    pieces.push(Vec::new());
                }
            }
        }
    }
    pieces.retain(|l| !l.is_empty());
    pieces
}

/// What the figures of one run need computed: the snapshot orientations, the path map's
/// nodes and orientations, the instants of the run's (and its baseline's) records. A
/// figure crate fills it from the records (which records a snapshot shows is its choice);
/// [`run_maps`] computes it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunMapSpec {
    /// The orientation of each contour snapshot, radians, in order.
    pub snapshot_alphas_rad: Vec<f64>,
    /// The snapshots cover [`Region::workspace`] grown to this width/height (for equal axes).
    pub snapshot_aspect: f64,
    /// Grid nodes per side of the snapshots.
    pub snapshot_resolution: usize,
    /// Points of the path's polyline ([`path_polyline`]).
    pub path_samples: usize,
    /// The fixed orientation that [`fixed_orientation_s`] holds, radians (a run's start α).
    pub fixed_alpha_rad: f64,
    /// The time span of [`fixed_orientation_s`], seconds.
    pub duration_s: f64,
    /// Samples of [`fixed_orientation_s`].
    pub fixed_samples: usize,
    /// The (distance, α) map; `None`: not wanted.
    pub path_map: Option<PathMapSpec>,
    /// The instants of the run's records, seconds (for [`RunMaps::run_distance_m`]).
    pub run_times_s: Vec<f64>,
    /// The instants of the baseline's records, seconds (empty without a baseline).
    pub baseline_times_s: Vec<f64>,
}

/// Everything a run's figures draw that is not a record: computed by [`run_maps`].
#[derive(Debug, Clone, PartialEq)]
pub struct RunMaps {
    /// The reference path, `(x, y)` in metres.
    pub path: Polyline,
    /// One contour snapshot per [`RunMapSpec::snapshot_alphas_rad`], in order.
    pub snapshots: Vec<SnapshotMap>,
    /// `S` along the reference at the fixed orientation, `(t, S)` pieces.
    pub fixed_s: Vec<Polyline>,
    /// The (distance, α) map, if asked for.
    pub path_map: Option<PathMapDegrees>,
    /// Distance along the path at each run record's instant, metres.
    pub run_distance_m: Vec<f64>,
    /// Distance along the path at each baseline record's instant, metres.
    pub baseline_distance_m: Vec<f64>,
}

/// The maps of `spec` for a run of `m` in `mode` along `reference`.
///
/// # Errors
/// As [`snapshot_map`] (the first snapshot that fails) and [`path_map_degrees`].
pub fn run_maps(
    m: &Manipulator,
    mode: WorkingMode,
    reference: &Reference,
    spec: &RunMapSpec,
) -> Result<RunMaps, AnalysisError> {
    let region = Region::workspace(m).with_aspect(spec.snapshot_aspect);
    let snapshots = snapshot_maps(
        m,
        mode,
        &spec.snapshot_alphas_rad,
        region,
        spec.snapshot_resolution,
    )?;
    let path_map = spec
        .path_map
        .map(|p| path_map_degrees(m, mode, reference, &p))
        .transpose()?;
    Ok(RunMaps {
        path: path_polyline(reference, spec.path_samples),
        snapshots,
        fixed_s: fixed_orientation_s(
            m,
            mode,
            reference,
            spec.fixed_alpha_rad,
            spec.duration_s,
            spec.fixed_samples,
        ),
        path_map,
        run_distance_m: path_distances_at(reference, spec.run_times_s.iter().copied()),
        baseline_distance_m: path_distances_at(reference, spec.baseline_times_s.iter().copied()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::atlas::s_by_ik;
    use rrr3_geometry::Pose;

    /// A region around the paper's circle (centre (0.30, 0.20) m, radius 0.07 m).
    const AROUND_CIRCLE: Region = Region {
        x_min: 0.15,
        x_max: 0.45,
        y_min: 0.05,
        y_max: 0.35,
    };

    /// Whether the nodes of the cell (or the cells sharing the edge) that hold `(x, y)` have
    /// values on both sides of 0: a zero curve crosses only cells where S changes sign.
    fn sign_changes_at(g: &Grid, (x, y): (f64, f64)) -> bool {
        let r = g.region;
        let fi = (x - r.x_min) / (r.x_max - r.x_min) * (g.nx - 1) as f64;
        let fj = (y - r.y_min) / (r.y_max - r.y_min) * (g.ny - 1) as f64;
        let span = |f: f64, n: usize| {
            let lo = ((f - 1e-9).floor().max(0.0) as usize).min(n - 1);
            let hi = ((f + 1e-9).ceil().max(0.0) as usize).min(n - 1);
            lo..=hi
        };
        let vals: Vec<f64> = span(fj, g.ny)
            .flat_map(|j| span(fi, g.nx).map(move |i| (i, j)))
            .filter_map(|(i, j)| g.get(i, j))
            .collect();
        let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        lo <= 0.0 && 0.0 <= hi
    }

    #[test]
    fn a_snapshot_has_the_sign_of_s_by_ik_at_its_nodes_and_zero_curves_where_s_changes_sign() {
        let m = Manipulator::paper();
        let alphas = [0.0, 0.3196, 0.7244];
        let maps = snapshot_maps(&m, WorkingMode::PAPER, &alphas, AROUND_CIRCLE, 61).unwrap();
        assert_eq!(maps.len(), alphas.len());
        let mut crossings = 0;
        for (map, &alpha) in maps.iter().zip(&alphas) {
            assert_eq!((map.mode, map.alpha_rad), (WorkingMode::PAPER, alpha));
            let g = &map.grid;
            for (i, j) in [(10, 10), (30, 30), (45, 20), (20, 50)] {
                let pose = Pose {
                    x_m: g.x(i),
                    y_m: g.y(j),
                    alpha_rad: alpha,
                };
                match (g.get(i, j), s_by_ik(&m, WorkingMode::PAPER, &pose)) {
                    (Some(a), Some(b)) => assert_eq!(a.signum(), b.signum(), "{alpha} {i} {j}"),
                    (a, b) => assert_eq!(a.is_some(), b.is_some(), "{alpha} {i} {j}"),
                }
            }
            for p in map.zero.iter().flatten() {
                assert!(sign_changes_at(g, *p), "α = {alpha}: {p:?}");
                crossings += 1;
            }
        }
        assert!(crossings > 0, "some snapshot meets S = 0 near the circle");
        // the start of the paper's circle at α = 0: far from singular, S > 0
        let g = &maps[0].grid;
        let (i, j) = (
            ((0.23 - g.region.x_min) / (g.region.x_max - g.region.x_min) * 60.0).round() as usize,
            ((0.20 - g.region.y_min) / (g.region.y_max - g.region.y_min) * 60.0).round() as usize,
        );
        assert!(g.get(i, j).is_some_and(|s| s > 1.0));
    }

    #[test]
    fn mode_maps_are_the_eight_modes_in_order_each_its_own_s() {
        let m = Manipulator::paper();
        let maps = mode_maps(&m, 0.3, AROUND_CIRCLE, 21).unwrap();
        let modes: Vec<WorkingMode> = maps.iter().map(|s| s.mode).collect();
        assert_eq!(modes, WorkingMode::all().to_vec());
        for map in &maps {
            let g = &map.grid;
            for (i, j) in [(5, 5), (10, 10), (15, 8)] {
                let pose = Pose {
                    x_m: g.x(i),
                    y_m: g.y(j),
                    alpha_rad: 0.3,
                };
                let by_ik = s_by_ik(&m, map.mode, &pose);
                assert_eq!(g.get(i, j).map(f64::signum), by_ik.map(f64::signum));
            }
        }
        // the modes differ (S changes with the elbows)
        assert_ne!(maps[0].grid.values, maps[7].grid.values);
        assert!(matches!(
            mode_maps(&m, f64::NAN, AROUND_CIRCLE, 21),
            Err(AnalysisError::OutOfRange { what: "alpha", .. })
        ));
    }

    #[test]
    fn the_path_map_in_degrees_is_the_path_map_with_its_zero_curves_in_degrees() {
        let m = Manipulator::paper();
        let reference = Reference::paper_circle();
        let spec = PathMapSpec {
            n_path: 90,
            n_alpha: 120,
            alpha_range_rad: (-std::f64::consts::PI, std::f64::consts::PI),
        };
        let d = path_map_degrees(&m, WorkingMode::PAPER, &reference, &spec).unwrap();
        let map = path_alpha_map(
            &m,
            WorkingMode::PAPER,
            &reference,
            90,
            120,
            spec.alpha_range_rad,
        )
        .unwrap();
        assert_eq!(d.grid_deg.values, map.values);
        assert_eq!((d.grid_deg.nx, d.grid_deg.ny), (90, 120));
        assert!((d.grid_deg.region.y_min + 180.0).abs() < 1e-12);
        assert!((d.grid_deg.region.y_max - 180.0).abs() < 1e-12);
        // a fixed orientation meets S = 0 somewhere on [-180°, 180°]: curves exist, in degrees
        assert!(!d.zero_deg.is_empty());
        for p in d.zero_deg.iter().flatten() {
            assert!((-180.0..=180.0).contains(&p.1), "{p:?}");
            assert!(sign_changes_at(&d.grid_deg, *p), "{p:?}");
        }
        let bad = PathMapSpec {
            alpha_range_rad: (1.0, 1.0),
            ..spec
        };
        assert!(matches!(
            path_map_degrees(&m, WorkingMode::PAPER, &reference, &bad),
            Err(AnalysisError::OutOfRange { .. })
        ));
    }

    #[test]
    fn path_distances_grow_along_the_circle_from_zero_to_its_length() {
        let reference = Reference::paper_circle();
        let times: Vec<f64> = (0..=100).map(|k| 0.025 * k as f64).collect();
        let d = path_distances_at(&reference, times.iter().copied());
        assert_eq!(d.len(), times.len());
        assert!(d.windows(2).all(|w| w[1] >= w[0]));
        assert_eq!(d[0], 0.0);
        let length = 2.0 * std::f64::consts::PI * 0.07;
        assert!((d[100] - length).abs() < 1e-9 * length, "{}", d[100]);
        let poly = path_polyline(&reference, 720);
        assert!(poly.len() >= 720);
        for &(x, y) in &poly {
            assert!(((x - 0.30).hypot(y - 0.20) - 0.07).abs() < 1e-12);
        }
    }

    #[test]
    fn s_at_a_fixed_orientation_is_s_by_ik_at_the_reference_point() {
        let m = Manipulator::paper();
        let reference = Reference::paper_circle();
        let pieces = fixed_orientation_s(&m, WorkingMode::PAPER, &reference, 0.0, 2.5, 200);
        assert!(!pieces.is_empty() && pieces.iter().all(|p| !p.is_empty()));
        let n: usize = pieces.iter().map(Vec::len).sum();
        assert!(n <= 201);
        let ts: Vec<f64> = pieces.iter().flatten().map(|p| p.0).collect();
        assert!(ts.windows(2).all(|w| w[1] > w[0]));
        for &(t, s) in pieces.iter().flatten() {
            let r = reference.at(t).r;
            let pose = Pose {
                x_m: r.x,
                y_m: r.y,
                alpha_rad: 0.0,
            };
            let b = s_by_ik(&m, WorkingMode::PAPER, &pose).unwrap();
            assert!(
                (s - b).abs() <= 1e-9 * (1.0 + b.abs()),
                "t = {t}: {s} vs {b}"
            );
        }
    }

    #[test]
    fn run_maps_hold_one_snapshot_per_orientation_and_one_distance_per_record() {
        let m = Manipulator::paper();
        let reference = Reference::paper_circle();
        let spec = RunMapSpec {
            snapshot_alphas_rad: vec![0.0, 0.5],
            snapshot_aspect: 1.5,
            snapshot_resolution: 30,
            path_samples: 100,
            fixed_alpha_rad: 0.0,
            duration_s: 2.5,
            fixed_samples: 50,
            path_map: Some(PathMapSpec {
                n_path: 20,
                n_alpha: 30,
                alpha_range_rad: (-1.0, 1.0),
            }),
            run_times_s: vec![0.0, 0.5, 1.0],
            baseline_times_s: vec![],
        };
        let maps = run_maps(&m, WorkingMode::PAPER, &reference, &spec).unwrap();
        assert_eq!(maps.snapshots.len(), 2);
        assert_eq!(maps.snapshots[1].alpha_rad, 0.5);
        let r = maps.snapshots[0].grid.region;
        assert!(((r.x_max - r.x_min) / (r.y_max - r.y_min) - 1.5).abs() < 1e-12);
        assert_eq!(maps.run_distance_m.len(), 3);
        assert!(maps.baseline_distance_m.is_empty());
        assert!(maps.run_distance_m[2] > maps.run_distance_m[1]);
        assert_eq!(maps.path_map.as_ref().map(|p| p.grid_deg.nx), Some(20));
        let bad = RunMapSpec {
            snapshot_resolution: 1,
            ..spec
        };
        assert!(matches!(
            run_maps(&m, WorkingMode::PAPER, &reference, &bad),
            Err(AnalysisError::OutOfRange { .. })
        ));
    }
}
