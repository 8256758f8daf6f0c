//! Tests of the plotting layer: the files the figures and the animation produce, and the
//! run data they read.

use std::path::PathBuf;

use rrr3_analysis::{
    Region, RunMaps, SnapshotMap, mode_maps, path_distances_at, path_map_degrees, path_polyline,
    run_maps, snapshot_map,
};
use rrr3_geometry::Manipulator;
use rrr3_plot::{
    ANIMATION_PATH_SAMPLES, ATLAS_MODES_ASPECT, ATLAS_XY_ASPECT, AnimationOptions, FigureFile,
    Formats, PATH_SAMPLES, PathTrace, PlotError, RunContext, RunData, RunFigureOptions, RunStatus,
    Snapshots, atlas_path_map_spec, write_animation, write_atlas_modes, write_atlas_path,
    write_atlas_xy, write_run_figures,
};
use rrr3_sim::{ControllerKind, Scenario};

/// A fresh, empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rrr3-plot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Width and height from a PNG's IHDR chunk (after checking the signature).
fn png_size(path: &std::path::Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    assert_eq!(&b[12..16], b"IHDR");
    let be = |k: usize| u32::from_be_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]);
    (be(16), be(20))
}

/// The SVG's text, after checking it opens with `<svg` of the stated size and closes.
fn svg_text(path: &std::path::Path, (w, h): (u32, u32)) -> String {
    let s = std::fs::read_to_string(path).unwrap();
    let open = s.find("<svg").expect("an <svg> element");
    let head = &s[open..s[open..].find('>').unwrap() + open];
    assert!(head.contains(&format!("width=\"{w}\"")), "{head}");
    assert!(head.contains(&format!("height=\"{h}\"")), "{head}");
    assert!(s.trim_end().ends_with("</svg>"));
    // XML-ish: balanced angle brackets.
    assert_eq!(s.matches('<').count(), s.matches('>').count());
    s
}

fn check_files(f: &FigureFile) -> String {
    let png = f.png.as_ref().expect("a PNG");
    assert_eq!(png_size(png), f.size_px, "{}", f.name);
    let svg = svg_text(f.svg.as_ref().expect("an SVG"), f.size_px);
    for label in &f.series {
        // plotters escapes nothing in these labels except XML's own characters
        let esc = label
            .replace('&', "&amp;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        assert!(
            svg.contains(&esc),
            "{}: series {label:?} not in the SVG",
            f.name
        );
    }
    svg
}

fn paper_run(kind: ControllerKind) -> (Scenario, RunData) {
    let mut sc = Scenario::paper();
    sc.controller.kind = kind;
    let sim = sc.build(std::path::Path::new(".")).unwrap();
    let run = sim.run();
    (sc, RunData::from_run(&run))
}

struct Parts {
    m: Manipulator,
    reference: rrr3_control::Reference,
}

fn parts(sc: &Scenario) -> Parts {
    Parts {
        m: sc.manipulator().unwrap(),
        reference: sc.reference(std::path::Path::new(".")).unwrap(),
    }
}

fn ctx<'a>(sc: &'a Scenario, p: &'a Parts) -> RunContext<'a> {
    RunContext {
        scenario_name: &sc.name,
        controller: "paper controller",
        run_label: "with avoidance",
        manipulator: &p.m,
        mode: sc.manipulator.working_mode,
        alpha0_rad: sc.start.alpha_rad,
        duration_s: sc.run.duration_s,
        compare_with_paper: true,
    }
}

/// The maps of the run figures, as the CLI computes them: the plot layer's spec, the
/// analysis layer's maps.
fn maps_of(
    c: &RunContext<'_>,
    p: &Parts,
    run: &RunData,
    base: Option<&RunData>,
    opts: &RunFigureOptions,
) -> RunMaps {
    let spec = opts.map_spec(c, run, base).unwrap();
    run_maps(c.manipulator, c.mode, &p.reference, &spec).unwrap()
}

/// An animation frame's background, as the CLI computes it.
fn background(
    c: &RunContext<'_>,
) -> impl FnMut(f64, Region, usize) -> Result<SnapshotMap, rrr3_analysis::AnalysisError> {
    let (m, mode) = (c.manipulator.clone(), c.mode);
    move |alpha, view, n| snapshot_map(&m, mode, alpha, view, n)
}

fn by_name<'a>(figs: &'a [FigureFile], name: &str) -> &'a FigureFile {
    figs.iter()
        .find(|f| f.name == name)
        .unwrap_or_else(|| panic!("no figure {name}"))
}

#[test]
fn a_csv_without_the_needed_columns_is_a_typed_error() {
    assert!(matches!(
        RunData::records_from_csv("t_s,x_m\n0,1\n", "x.csv"),
        Err(PlotError::Read(rrr3_sim::SimError::MissingColumn { .. }))
    ));
}

#[test]
fn csv_written_by_the_sim_reads_back() {
    let mut sc = Scenario::paper();
    sc.run.duration_s = 0.05;
    let run = sc.build(std::path::Path::new(".")).unwrap().run();
    let dir = scratch("csv");
    rrr3_sim::write_csv(&dir.join("timeseries.csv"), &run.records).unwrap();
    let text = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let back = RunData::records_from_csv(&text, "timeseries.csv").unwrap();
    assert_eq!(back.len(), run.records.len());
    for (a, b) in back.iter().zip(&run.records) {
        // written with at least 13 significant digits
        assert!((a.config.alpha - b.config.alpha).abs() <= 1e-12 * (1.0 + b.config.alpha.abs()));
        assert!((a.s - b.s).abs() <= 1e-12 * (1.0 + b.s.abs()));
        assert!((a.tau_s[2] - b.tau_s[2]).abs() <= 1e-12 * (1.0 + b.tau_s[2].abs()));
    }
    // Corrupt the first field of the first data row (line 2).
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    lines[1] = format!("abc{}", lines[1]);
    let bad = lines.join("\n");
    assert!(matches!(
        RunData::records_from_csv(&bad, "t"),
        Err(PlotError::Read(rrr3_sim::SimError::RunFile { line: 2, .. }))
    ));
}

#[test]
fn paper_run_figures_are_written_with_their_series_and_the_baseline_says_it_failed() {
    let (sc, run) = paper_run(ControllerKind::Paper);
    let (_, base) = paper_run(ControllerKind::NoAvoidance);
    assert!(!run.status.failed());
    assert!(
        base.status.failed(),
        "the no-avoidance run should meet a singularity"
    );
    let p = parts(&sc);
    let c = ctx(&sc, &p);
    let dir = scratch("paper");
    let opts = RunFigureOptions::paper();
    let maps = maps_of(&c, &p, &run, Some(&base), &opts);
    let figs = write_run_figures(&dir, &c, &run, Some(&base), &maps, &opts).unwrap();
    // figs. 4-8, six contour snapshots (fig. 2 and the paper's five), the path map
    assert_eq!(figs.len(), 5 + 6 + 1);
    for f in &figs {
        let svg = check_files(f);
        assert!(
            svg.contains("paper-circle"),
            "{}: the title names the scenario",
            f.name
        );
        assert!(!svg.contains("FAILED"), "{}", f.name);
    }
    assert_eq!(by_name(&figs, "fig04_path").series.len(), 3);
    assert_eq!(by_name(&figs, "fig05_errors").series.len(), 2);
    assert_eq!(
        by_name(&figs, "fig06_alpha").series.len(),
        2,
        "with the baseline overlaid"
    );
    assert_eq!(by_name(&figs, "fig07_s").series.len(), 3);
    assert_eq!(by_name(&figs, "fig08_torques").series.len(), 6);
    let s06 = std::fs::read_to_string(by_name(&figs, "fig06_alpha").svg.as_ref().unwrap()).unwrap();
    assert!(
        s06.contains("without avoidance (stopped at t ="),
        "the baseline's stop is in the legend"
    );
    for name in [
        "fig02_contours",
        "fig09a_contours",
        "fig09b_contours",
        "fig09c_contours",
        "fig10a_contours",
        "fig10b_contours",
    ] {
        let f = by_name(&figs, name);
        assert!(f.series.iter().any(|s| s.starts_with("S = 0")), "{name}");
        assert!(
            f.series.iter().any(|s| s.starts_with("unreachable")),
            "{name}"
        );
    }
    let map = by_name(&figs, "fig_path_alpha_map");
    assert!(map.series.iter().any(|s| s == "α taken by the controller"));

    // The failed run's own figures: what exists, and FAILED: <reason> in the titles.
    let bdir = scratch("baseline");
    let opts = RunFigureOptions {
        snapshots: Snapshots::Times(vec![0.5, 10.0]),
        ..RunFigureOptions::paper()
    };
    let bmaps = maps_of(&c, &p, &base, None, &opts);
    let bfigs = write_run_figures(&bdir, &c, &base, None, &bmaps, &opts).unwrap();
    assert_eq!(bfigs.len(), 5 + 2 + 1);
    for f in &bfigs {
        let svg = check_files(f);
        assert!(svg.contains("FAILED: singularity"), "{}", f.name);
    }
    assert_eq!(by_name(&bfigs, "fig06_alpha").series.len(), 1);
    assert!(
        by_name(&bfigs, "contours_t10.000s").png.is_some(),
        "a snapshot past the end shows the last record"
    );
    // Maps of another spec are refused, not drawn under the wrong titles.
    assert!(matches!(
        write_run_figures(&bdir, &c, &base, None, &maps, &opts),
        Err(PlotError::MapsDoNotMatch { .. })
    ));
    let bad = RunFigureOptions {
        snapshots: Snapshots::Times(vec![f64::NAN]),
        ..opts
    };
    assert!(matches!(
        bad.map_spec(&c, &base, None),
        Err(PlotError::OutOfRange { .. })
    ));
}

#[test]
fn an_empty_failed_run_still_renders_and_says_so() {
    let sc = Scenario::paper();
    let p = parts(&sc);
    let c = ctx(&sc, &p);
    let run = RunData {
        records: vec![],
        status: RunStatus::Failed {
            reason: "reference_out_of_reach".into(),
            detail: "reference out of reach at t = 0".into(),
        },
    };
    let dir = scratch("empty");
    let opts = RunFigureOptions::paper();
    let maps = maps_of(&c, &p, &run, None, &opts);
    let figs = write_run_figures(&dir, &c, &run, None, &maps, &opts).unwrap();
    assert_eq!(
        figs.len(),
        5 + 1 + 1,
        "figs. 4-8, fig. 2 at α0, the path map"
    );
    for f in &figs {
        let svg = check_files(f);
        assert!(svg.contains("FAILED: reference_out_of_reach"), "{}", f.name);
    }
    let svg = std::fs::read_to_string(by_name(&figs, "fig06_alpha").svg.as_ref().unwrap()).unwrap();
    assert!(svg.contains("no records"));
    let gif = dir.join("a.gif");
    let path = path_polyline(&p.reference, ANIMATION_PATH_SAMPLES);
    let info = write_animation(
        &gif,
        &c,
        &run,
        &path,
        &AnimationOptions {
            size_px: 120,
            frames: 4,
            ..AnimationOptions::readme()
        },
        &mut background(&c),
    )
    .unwrap();
    assert_eq!(info.frames, 1);
}

#[test]
fn atlas_figures_and_a_small_animation_are_valid_files() {
    let mut sc = Scenario::paper();
    sc.run.duration_s = 0.3;
    let p = parts(&sc);
    let c = ctx(&sc, &p);
    let dir = scratch("atlas");
    let region = Region::workspace(&p.m);
    let line = path_polyline(&p.reference, PATH_SAMPLES);
    let map = snapshot_map(&p.m, c.mode, 0.3, region.with_aspect(ATLAS_XY_ASPECT), 60).unwrap();
    let xy = write_atlas_xy(&dir, &c, &map, &line, Formats::BOTH).unwrap();
    check_files(&xy);
    assert_eq!(xy.series.len(), 3);
    assert_eq!(xy.name, "atlas_xy_17.2deg_pmp");
    let maps = mode_maps(&p.m, 0.3, region.with_aspect(ATLAS_MODES_ASPECT), 60).unwrap();
    let modes = write_atlas_modes(&dir, &c, &maps, &line, Formats::BOTH).unwrap();
    check_files(&modes);
    assert_eq!(modes.series.len(), 8);
    assert!(matches!(
        write_atlas_modes(&dir, &c, &[], &line, Formats::BOTH),
        Err(PlotError::OutOfRange { .. })
    ));
    let run = RunData::from_run(&sc.build(std::path::Path::new(".")).unwrap().run());
    let spec = atlas_path_map_spec(Some(&run), None, 50);
    let pmap = path_map_degrees(&p.m, c.mode, &p.reference, &spec).unwrap();
    let distance_m = path_distances_at(&p.reference, run.records.iter().map(|r| r.t_s));
    let trace = PathTrace {
        run: &run,
        distance_m: &distance_m,
    };
    let path = write_atlas_path(&dir, &c, &pmap, Some(trace), None, Formats::PNG).unwrap();
    assert!(path.svg.is_none());
    assert_eq!(png_size(path.png.as_ref().unwrap()), path.size_px);
    let short = PathTrace {
        run: &run,
        distance_m: &distance_m[1..],
    };
    assert!(matches!(
        write_atlas_path(&dir, &c, &pmap, Some(short), None, Formats::PNG),
        Err(PlotError::MapsDoNotMatch { .. })
    ));

    let gif = dir.join("run.gif");
    let o = AnimationOptions {
        size_px: 160,
        frames: 6,
        frame_delay_cs: 5,
        contour_resolution: 40,
    };
    let info = write_animation(&gif, &c, &run, &line, &o, &mut background(&c)).unwrap();
    let b = std::fs::read(&gif).unwrap();
    assert_eq!(&b[..6], b"GIF89a");
    assert_eq!(u16::from_le_bytes([b[6], b[7]]), 160);
    assert_eq!(u16::from_le_bytes([b[8], b[9]]), 160);
    assert_eq!(info.frames, 6);
    assert_eq!(info.bytes, b.len() as u64);
    let bad = AnimationOptions { frames: 0, ..o };
    assert!(matches!(
        write_animation(&gif, &c, &run, &line, &bad, &mut background(&c)),
        Err(PlotError::OutOfRange { .. })
    ));
}

#[test]
fn sweep_figures_for_one_and_two_keys_and_a_typed_error_for_ragged_data() {
    use rrr3_plot::{SweepAxis, SweepCell, SweepFigure, write_sweep_figures};
    let dir = scratch("sweep");
    let cell = |i: usize| SweepCell {
        completed: !i.is_multiple_of(3),
        stop_reason: if i.is_multiple_of(3) {
            "singularity"
        } else {
            "completed"
        }
        .into(),
        s_min_abs: Some(0.1 * i as f64),
        tau_max_abs_nm: Some(1.0 + i as f64),
    };
    let k = SweepAxis {
        key: "controller.k_nm".into(),
        labels: (0..5).map(|i| (100 + 5 * i).to_string()).collect(),
        numbers: Some((0..5).map(|i| 100.0 + 5.0 * i as f64).collect()),
    };
    let kinds = SweepAxis {
        key: "controller.kind".into(),
        labels: vec!["paper".into(), "servo".into()],
        numbers: None,
    };
    let one = SweepFigure {
        title: "sweep of k".into(),
        axes: vec![k.clone()],
        cells: (0..5).map(cell).collect(),
    };
    let figs = write_sweep_figures(&dir, &one, Formats::BOTH).unwrap();
    assert_eq!(figs.len(), 1);
    let svg = check_files(&figs[0]);
    assert!(svg.contains("controller.k_nm"));
    let two = SweepFigure {
        title: "sweep of k × kind".into(),
        axes: vec![k.clone(), kinds.clone()],
        cells: (0..10).map(cell).collect(),
    };
    let figs = write_sweep_figures(&dir, &two, Formats::BOTH).unwrap();
    let svg = check_files(&figs[0]);
    assert!(svg.contains("servo") && svg.contains("type-II singularity"));
    // Categorical 1-D axes draw too.
    let cat = SweepFigure {
        title: "kinds".into(),
        axes: vec![kinds.clone()],
        cells: (0..2).map(cell).collect(),
    };
    check_files(&write_sweep_figures(&dir, &cat, Formats::BOTH).unwrap()[0]);
    // Three keys: no figure. Cells that do not match the axes: a typed error.
    let three = SweepFigure {
        axes: vec![k.clone(), kinds.clone(), kinds.clone()],
        cells: (0..20).map(cell).collect(),
        ..two.clone()
    };
    assert!(
        write_sweep_figures(&dir, &three, Formats::BOTH)
            .unwrap()
            .is_empty()
    );
    let ragged = SweepFigure {
        cells: (0..9).map(cell).collect(),
        ..two
    };
    assert!(matches!(
        write_sweep_figures(&dir, &ragged, Formats::BOTH),
        Err(PlotError::OutOfRange { .. })
    ));
}

/// Figs. 9–10 print the paper's snapshot pose beside the run's only for the paper's own
/// task ([`RunContext::compare_with_paper`]); a user's scenario gets the run's pose alone
/// (issue 20, defect 6). A 0.4 s paper run on coarse maps: the snapshots are the records
/// nearest the paper's points, wherever the run got to.
#[test]
fn only_the_papers_task_prints_the_papers_snapshot_pose() {
    let mut sc = Scenario::paper();
    sc.run.duration_s = 0.4;
    let run = RunData::from_run(&sc.build(std::path::Path::new(".")).unwrap().run());
    let p = parts(&sc);
    let opts = RunFigureOptions {
        contour_resolution: 24,
        path_map: false,
        ..RunFigureOptions::paper()
    };
    // The paper's fig. 9a pose, as printed.
    let papers = "paper: (x, y, α) = (0.2325, 0.2300, -0.0033)";
    for compare in [true, false] {
        let c = RunContext {
            compare_with_paper: compare,
            ..ctx(&sc, &p)
        };
        let dir = scratch(&format!("compare-{compare}"));
        let maps = maps_of(&c, &p, &run, None, &opts);
        let figs = write_run_figures(&dir, &c, &run, None, &maps, &opts).unwrap();
        let svg = check_files(by_name(&figs, "fig09a_contours"));
        assert_eq!(
            svg.contains(papers),
            compare,
            "compare_with_paper = {compare}"
        );
        for name in [
            "fig09b_contours",
            "fig09c_contours",
            "fig10a_contours",
            "fig10b_contours",
        ] {
            let svg = check_files(by_name(&figs, name));
            assert_eq!(svg.contains("paper: (x, y, α)"), compare, "{name}");
            assert!(svg.contains("run: "), "{name}: the run's pose is printed");
        }
    }
}
