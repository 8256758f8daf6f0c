//! `docs/output.md` is the output contract: every column and field the code writes is named
//! there (as `` `name` ``). A column added to the code and not to the page fails here.

use std::path::Path;

use rrr3::sim::{
    CORRIDOR_CSV_COLUMNS, CSV_COLUMNS, Scenario, Summary, corridor_json, sweep_summary_columns,
};

fn page() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/output.md");
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn missing<'a>(page: &str, names: impl IntoIterator<Item = &'a str>) -> Vec<&'a str> {
    names
        .into_iter()
        .filter(|n| !page.contains(&format!("`{n}`")))
        .collect()
}

/// The page lists `sweep.csv`'s summary columns in the order the file has them.
#[test]
fn the_page_lists_the_sweep_columns_in_the_files_order() {
    let page = page();
    let start = page
        .find("`sweep.csv` is written from the same")
        .expect("the sweep.csv paragraph");
    let para = &page[start..];
    let para = &para[..para.find("\n\n").unwrap_or(para.len())];
    let columns = sweep_summary_columns();
    let at: Vec<usize> = columns
        .iter()
        .map(|(n, _)| {
            para.find(&format!("`{n}`"))
                .unwrap_or_else(|| panic!("`{n}` is not in the sweep.csv paragraph"))
        })
        .collect();
    for (w, c) in at.windows(2).zip(columns.windows(2)) {
        assert!(w[0] < w[1], "`{}` is listed after `{}`", c[0].0, c[1].0);
    }
}

#[test]
fn every_file_column_is_on_the_page() {
    let page = page();
    assert_eq!(
        missing(&page, CSV_COLUMNS),
        Vec::<&str>::new(),
        "timeseries.csv"
    );
    assert_eq!(
        missing(
            &page,
            sweep_summary_columns().iter().map(|(n, _)| n.as_str())
        ),
        Vec::<&str>::new(),
        "sweep.csv"
    );
    assert_eq!(
        missing(&page, CORRIDOR_CSV_COLUMNS),
        Vec::<&str>::new(),
        "corridor.csv"
    );
}

#[test]
fn every_summary_and_corridor_field_is_on_the_page() {
    let page = page();
    let mut sc = Scenario::paper();
    sc.run.duration_s = 0.002;
    let run = sc.build(Path::new(".")).expect("build").run();
    let summary = rrr3::sim::summary_json(&Summary::of(&run), &sc).expect("summary");
    let keys: Vec<String> = summary
        .as_object()
        .expect("object")
        .keys()
        .cloned()
        .collect();
    assert_eq!(
        missing(&page, keys.iter().map(String::as_str)),
        Vec::<&str>::new(),
        "summary.json"
    );
    // The corridor's JSON on a coarse grid (its keys do not depend on the grid).
    sc.corridor.path_samples = 40;
    sc.corridor.alpha_samples = 96;
    let c = corridor_json(&sc.corridor(Path::new(".")).expect("corridor"));
    let mut keys: Vec<String> = c.as_object().expect("object").keys().cloned().collect();
    keys.extend(
        c["bottleneck"]
            .as_object()
            .expect("bottleneck")
            .keys()
            .cloned(),
    );
    assert_eq!(
        missing(&page, keys.iter().map(String::as_str)),
        Vec::<&str>::new(),
        "corridor --json"
    );
}

#[test]
fn the_check_fails_on_a_name_the_page_lacks() {
    // The checks above can fail: a name that is not on the page is reported.
    assert_eq!(
        missing(&page(), ["no_such_column_xyz"]),
        ["no_such_column_xyz"]
    );
}

#[test]
fn every_design_field_is_on_the_page() {
    use rrr3::design::{Objective, Problem, SearchOptions, Task, Threads, Var, search};
    let page = page();
    let mut sc = Scenario::paper();
    sc.corridor.path_samples = 40;
    sc.corridor.alpha_samples = 96;
    let p = Problem::new(
        vec![Task::new("paper", sc, ".")],
        vec![Var::new("manipulator.platform_side_m", 0.12, 0.15).expect("var")],
        vec![Objective::Size],
        Some(10.0),
    )
    .expect("problem");
    let run = search(
        &p,
        &SearchOptions {
            budget: 2,
            seed: 0,
            particles: 2,
        },
        &Threads::new(1),
    )
    .expect("search");
    let json = run.to_json(&p);
    let mut keys: Vec<String> = json.as_object().expect("object").keys().cloned().collect();
    let best = json["best"].as_object().expect("a best design");
    keys.extend(best.keys().cloned());
    keys.extend(
        json["best"]["per_task"][0]
            .as_object()
            .expect("per task")
            .keys()
            .cloned(),
    );
    assert_eq!(
        missing(&page, keys.iter().map(String::as_str)),
        Vec::<&str>::new(),
        "design.json"
    );
    let header = rrr3::design::evaluations_csv(&run.evaluations, &p);
    let header = header.lines().next().expect("header");
    let cols: Vec<&str> = header
        .split(',')
        .filter(|c| !c.contains('[') && *c != "manipulator.platform_side_m")
        .collect();
    assert_eq!(missing(&page, cols), Vec::<&str>::new(), "evaluations.csv");
}

#[test]
fn every_status_and_stop_reason_is_on_the_page() {
    let page = page();
    let status: Vec<&str> = rrr3::sim::Outcome::ALL.map(|o| o.as_str()).to_vec();
    assert_eq!(missing(&page, status), Vec::<&str>::new(), "status");
    assert_eq!(
        missing(&page, rrr3::sim::StopReason::TAGS.iter().copied()),
        Vec::<&str>::new(),
        "stop_reason"
    );
}
