//! Hostile scenario files (issue 10): 10⁴ mutated files go through the parser, and each one
//! that parses is built and run for a short while.
//!
//! The mutations are those a user's editor, a script or a bad merge makes: a key line or a
//! table header dropped or doubled; a value replaced by NaN, ±inf, ±1e308, 0, a negative, a
//! string (junk, or a valid name of another kind), an array or a table; a number inside an
//! array replaced by one of the numeric values. Up to three per file, over five base files
//! that between them set every key (optional ones included).
//!
//! Each file must end in one of:
//! - a parse error ([`SimError::Parse`], [`SimError::OutOfRange`]) that names a key of the
//!   scenario (its dotted path, or the key in the parser's message for a doubled key);
//! - a set-up error from a lower layer (a degenerate base, a start pose out of reach, a bad
//!   path): typed ([`SimError`]), never a panic;
//! - a run whose every record is finite, and whose output files (the CSV, `summary.json`
//!   with the scenario, `scenario.toml`) hold no NaN, no infinity and no `null`.
//!
//! Runs are capped at [`RUN_S`] of simulated time (the base files say so already; a dropped
//! `duration_s` would bring back the 2.5 s default), so that the 10⁴ cases take seconds.
mod common;
use common::outside_strings;

use std::path::Path;

use proptest::prelude::*;
use rrr3::sim::{CsvWriter, KeepRecords, RunOptions, Scenario, SimError, Summary};

/// Mutated files fed to the parser.
const CASES: u32 = 10_000;
/// Mutations per file.
const MUTATIONS_PER_FILE: std::ops::RangeInclusive<usize> = 1..=3;
/// Simulated time of a valid file's run, seconds: 10 RK4 steps at the base files' dt.
const RUN_S: f64 = 0.01;

/// Values that replace a whole value.
const VALUES: &[&str] = &[
    "nan",
    "+inf",
    "-inf",
    "1e308",
    "-1e308",
    "0",
    "0.0",
    "-1",
    "-0.5",
    "-1e-9",
    "\"x\"",
    "\"\"",
    "\"line\"",
    "\"planned\"",
    "\"dopri5\"",
    "\"trapezoidal\"",
    "\"+++\"",
    "true",
    "[]",
    "[1.0, 2.0]",
    "[[0.0, 0.0], [1.0]]",
    "[\"a\"]",
    "{}",
    "{ a = 1 }",
];

/// Values that replace one number (also inside arrays).
const NUMBERS: &[&str] = &[
    "nan", "+inf", "-inf", "1e308", "-1e308", "0", "-1", "-0.5", "1e-300",
];

/// The base files. Every one has `duration_s = RUN_S` and `dt_s = 1e-3`.
fn bases() -> Vec<String> {
    let common = "[integrator]\nkind = \"rk4\"\ndt_s = 0.001\noutput_interval_s = 0.002\n";
    let run = format!("[run]\nduration_s = {RUN_S}\ncontrol_rate_hz = 0.0\ns_stop = 0.001\n");
    // The full template, with its optional keys set (the commented ones).
    let template = rrr3::sim::PAPER_TEMPLATE
        .replace("dt_s = 0.0001", "dt_s = 0.001")
        .replace("duration_s = 2.5", &format!("duration_s = {RUN_S}"))
        .replace("# position_m = [0.23, 0.20]", "position_m = [0.23, 0.20]")
        .replace("# null_damping_per_s = 0.0", "null_damping_per_s = 0.0")
        .replace(
            "# alpha_range_rad = [-3.14, 3.14]",
            "alpha_range_rad = [-3.14, 3.14]",
        );
    vec![
        template,
        format!(
            "name = \"line\"\n[path]\nkind = \"line\"\nfrom_m = [0.23, 0.20]\nto_m = [0.30, 0.25]\n\
             time_scaling = \"trapezoidal\"\naccel_fraction = 0.25\nduration_s = 1.0\n\
             [controller]\nkind = \"fixed-orientation\"\nkp = 400.0\nkv = 40.0\nalpha_ref_rad = 0.0\n\
             {common}{run}[plant]\nplatform_mass_scale = 1.5\nlink_mass_scale = 0.9\n"
        ),
        format!(
            "[path]\nkind = \"arc\"\ncentre_m = [0.30, 0.20]\nradius_m = 0.05\n\
             start_angle_rad = 3.14159\nsweep_rad = -1.5\ntime_scaling = \"quintic\"\nmean_speed_m_s = 0.1\n\
             [controller]\nkind = \"barrier\"\nk_nm = 50.0\nnull_damping_per_s = 2.0\npotential = \"s\"\n\
             [integrator]\nkind = \"dopri5\"\nrtol = 1e-8\natol = 1e-10\nmax_step_s = 0.002\n\
             output_interval_s = 0.002\n\
             [run]\nduration_s = {RUN_S}\ncontrol_rate_hz = 1000.0\n"
        ),
        format!(
            "[start]\nalpha_rad = 0.1\ntheta_dot_rad_s = [0.1, -0.1, 0.0]\n\
             [path]\nkind = \"spline\"\npoints_m = [[0.23, 0.20], [0.26, 0.23], [0.30, 0.22]]\n\
             time_scaling = \"linear\"\nduration_s = 2.0\n\
             [controller]\nkind = \"servo\"\nalpha_rate_max_rad_s = 2.0\nscan_points = 90\n\
             {common}{run}"
        ),
        format!(
            "[manipulator]\nworking_mode = \"+,-,+\"\nplatform_side_m = 0.135\n\
             active_length_m = [0.25, 0.25, 0.25]\npassive_length_m = [0.17, 0.17, 0.17]\n\
             [path]\nkind = \"polyline\"\npoints_m = [[0.23, 0.20], [0.25, 0.22], [0.27, 0.20]]\n\
             mean_speed_m_s = 0.1\n[controller]\nkind = \"no-avoidance\"\nkp = 900.0\n\
             {common}{run}[corridor]\nmax_turn_rad_per_m = 10.0\npath_samples = 50\nalpha_samples = 90\n"
        ),
    ]
}

#[derive(Debug, Clone)]
enum Mutation {
    /// Drop the i-th key line or table header.
    Drop(usize),
    /// Write the i-th key line or table header twice.
    Double(usize),
    /// Replace the value of the i-th key line.
    Value(usize, &'static str),
    /// Replace the i-th number of the file.
    Number(usize, &'static str),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::Drop),
        any::<usize>().prop_map(Mutation::Double),
        (any::<usize>(), proptest::sample::select(VALUES)).prop_map(|(i, v)| Mutation::Value(i, v)),
        (any::<usize>(), proptest::sample::select(NUMBERS))
            .prop_map(|(i, v)| Mutation::Number(i, v)),
    ]
}

/// The key of a key line (`kp = 1000.0  # ...` → `kp`), or the name of a table header.
fn key_of(line: &str) -> Option<&str> {
    let l = line.trim();
    if l.starts_with('#') || l.is_empty() {
        return None;
    }
    if let Some(h) = l.strip_prefix('[') {
        return h.split(']').next();
    }
    l.split_once('=').map(|(k, _)| k.trim())
}

/// Byte spans of the numbers in `text`, outside comments and strings.
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        // The value part of a key line, up to a comment.
        if let Some(eq) = line.find('=').filter(|_| key_of(line).is_some()) {
            let end = line.find('#').unwrap_or(line.len());
            let b = line.as_bytes();
            let mut i = eq + 1;
            while i < end {
                let starts = b[i].is_ascii_digit()
                    || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit));
                let after_word = b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'"';
                if starts && !after_word {
                    let mut j = i + 1;
                    while j < end && (b[j].is_ascii_digit() || b"._eE+-".contains(&b[j])) {
                        j += 1;
                    }
                    spans.push((offset + i, offset + j));
                    i = j;
                } else {
                    i += 1;
                }
            }
        }
        offset += line.len();
    }
    spans
}

/// What a mutation broke, as dotted key paths of the file it was applied to.
#[derive(Debug, Clone, Default, PartialEq)]
struct Broken {
    /// Keys (`controller.kp`) and tables (`controller`) changed or removed.
    keys: Vec<String>,
    /// Tables whose other keys may now read differently: a dropped key takes its default,
    /// and a table's `kind` decides which of its keys are allowed, so the error may name a
    /// sibling (`integrator.rtol` once `integrator.kind` is gone).
    tables: Vec<String>,
}

impl Broken {
    fn key(path: String) -> Self {
        Broken {
            keys: vec![path],
            tables: Vec::new(),
        }
    }

    fn extend(&mut self, other: Broken) {
        self.keys.extend(other.keys);
        self.tables.extend(other.tables);
    }

    /// Whether a parse error at dotted `key` (indices such as `[1]` ignored; `.` or empty:
    /// the document root) with message `msg` names something this broke: the key itself, a
    /// key below it (`controller.kp.a` for a value made a table), the table above it (a
    /// missing field is reported at its table), a key of a table whose reading changed, or,
    /// in the message's own words before serde's list of the `expected` keys, the dotted
    /// path or the key's name in backticks (`duplicate key `kp``, `unknown field `kp``).
    fn named_by(&self, key: &str, msg: &str) -> bool {
        let mut e = String::new();
        let mut depth = 0;
        for c in key.chars() {
            match c {
                '[' => depth += 1,
                ']' => depth -= 1,
                _ if depth == 0 => e.push(c),
                _ => {}
            }
        }
        let e = e.trim_matches('.');
        let below = |e: &str, k: &str| e.strip_prefix(k).is_some_and(|r| r.starts_with('.'));
        let own = msg.split("expected").next().unwrap_or(msg);
        self.keys.iter().any(|k| {
            e == k
                || below(e, k)
                || (!e.is_empty() && below(k, e))
                || own.contains(k.as_str())
                || own.contains(&format!("`{}`", k.rsplit('.').next().unwrap_or(k)))
        }) || self.tables.iter().any(|t| e == t || below(e, t))
    }
}

/// The table of line `i` (the last header at or above it; empty: the document root).
fn table_at(lines: &[&str], i: usize) -> String {
    lines[..=i]
        .iter()
        .rev()
        .find_map(|l| {
            let l = l.trim();
            l.strip_prefix('[')
                .filter(|_| !l.starts_with("[["))
                .and_then(|h| h.split(']').next())
                .map(str::to_string)
        })
        .unwrap_or_default()
}

/// `key` in `table`, dotted.
fn dotted(table: &str, key: &str) -> String {
    if table.is_empty() {
        key.to_string()
    } else {
        format!("{table}.{key}")
    }
}

/// Whether line `l` is a table header.
fn is_header(l: &str) -> bool {
    l.trim_start().starts_with('[')
}

/// The dotted paths line `k` stands for: its key in its table, or, for a header, the table
/// and every key under it (`under` gives the table they are read in).
fn paths_of(lines: &[&str], k: usize, under: &str) -> Vec<String> {
    let Some(key) = key_of(lines[k]) else {
        return Vec::new();
    };
    if !is_header(lines[k]) {
        return vec![dotted(&table_at(lines, k), key)];
    }
    let mut out = vec![key.to_string()];
    for l in lines[k + 1..].iter().take_while(|l| !is_header(l)) {
        if let Some(kk) = key_of(l) {
            out.push(dotted(key, kk));
            out.push(dotted(under, kk));
        }
    }
    out
}

/// Applies `m`; returns the new text and what it broke.
fn apply(text: &str, m: &Mutation) -> (String, Broken) {
    let lines: Vec<&str> = text.lines().collect();
    let keyed: Vec<usize> = (0..lines.len())
        .filter(|&i| key_of(lines[i]).is_some())
        .collect();
    if keyed.is_empty() {
        return (text.to_string(), Broken::default());
    }
    let pick = |i: usize| keyed[i % keyed.len()];
    let join = |ls: Vec<String>| ls.iter().map(|l| format!("{l}\n")).collect::<String>();
    match *m {
        Mutation::Drop(i) => {
            let k = pick(i);
            // A dropped header's keys are read in the table above it.
            let above = if k == 0 {
                String::new()
            } else {
                table_at(&lines, k - 1)
            };
            let broken = Broken {
                keys: paths_of(&lines, k, &above),
                tables: if is_header(lines[k]) {
                    Vec::new()
                } else {
                    vec![table_at(&lines, k)]
                },
            };
            let out = lines
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .map(|(_, l)| l.to_string())
                .collect();
            (join(out), broken)
        }
        Mutation::Double(i) => {
            let k = pick(i);
            let key = key_of(lines[k]).unwrap_or_default();
            let path = if is_header(lines[k]) {
                key.to_string()
            } else {
                dotted(&table_at(&lines, k), key)
            };
            let mut out = Vec::new();
            for (j, l) in lines.iter().enumerate() {
                out.push(l.to_string());
                if j == k {
                    out.push(l.to_string());
                }
            }
            (join(out), Broken::key(path))
        }
        Mutation::Value(i, v) => {
            let key_lines: Vec<usize> = keyed
                .iter()
                .copied()
                .filter(|&j| !is_header(lines[j]))
                .collect();
            if key_lines.is_empty() {
                return (text.to_string(), Broken::default());
            }
            let k = key_lines[i % key_lines.len()];
            let key = key_of(lines[k]).unwrap_or_default().to_string();
            let table = table_at(&lines, k);
            let mut broken = Broken::key(dotted(&table, &key));
            if key == "kind" {
                broken.tables.push(table);
            }
            let out = lines
                .iter()
                .enumerate()
                .map(|(j, l)| {
                    if j == k {
                        format!("{key} = {v}")
                    } else {
                        l.to_string()
                    }
                })
                .collect();
            (join(out), broken)
        }
        Mutation::Number(i, v) => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return (text.to_string(), Broken::default());
            }
            let (a, b) = spans[i % spans.len()];
            let line = text[..a].matches('\n').count();
            let broken = Broken {
                keys: paths_of(&lines, line, ""),
                tables: Vec::new(),
            };
            (format!("{}{v}{}", &text[..a], &text[b..]), broken)
        }
    }
}

/// No NaN, no infinity, no `null` (what serde_json writes for a non-finite number) outside
/// strings and keys.
fn assert_finite_json(text: &str, what: &str) -> Result<(), TestCaseError> {
    let bare = outside_strings(text).to_ascii_lowercase();
    for bad in ["nan", "inf", "null"] {
        prop_assert!(!bare.contains(bad), "{} holds {}: {}", what, bad, text);
    }
    Ok(())
}

/// No `nan` or `inf` value in TOML (bare keys such as `null_damping_per_s` are words, not
/// values).
fn assert_finite_toml(text: &str) -> Result<(), TestCaseError> {
    let bare = outside_strings(text);
    for token in bare.split(|c: char| !(c.is_ascii_alphanumeric() || "_.+-".contains(c))) {
        let t = token.trim_start_matches(['+', '-']);
        prop_assert!(
            t != "nan" && t != "inf",
            "scenario.toml holds {}: {}",
            token,
            text
        );
    }
    Ok(())
}

/// Every CSV field is a finite number.
fn assert_finite_csv(text: &str) -> Result<(), TestCaseError> {
    for line in text.lines().skip(1) {
        for f in line.split(',') {
            prop_assert!(
                f.parse::<f64>().is_ok_and(f64::is_finite),
                "CSV field {}",
                f
            );
        }
    }
    Ok(())
}

fn check_file(text: &str, broken: &Broken) -> Result<(), TestCaseError> {
    let mut sc = match Scenario::from_toml(text) {
        Ok(sc) => sc,
        Err(e) => {
            let msg = e.to_string();
            let named = match &e {
                SimError::Parse { key, .. } | SimError::OutOfRange { key, .. } => {
                    broken.named_by(key, &msg)
                }
                other => {
                    return Err(TestCaseError::fail(format!(
                        "parsing gave a non-parse error: {other:?}"
                    )));
                }
            };
            prop_assert!(
                named,
                "the error names no key the mutations broke: {} (broke {:?})",
                msg,
                broken
            );
            return Ok(());
        }
    };
    sc.run.duration_s = sc.run.duration_s.min(RUN_S);
    let sim = match sc.build(Path::new(".")) {
        Ok(sim) => sim,
        // A typed set-up error (the match is the check that it is one of these).
        Err(
            SimError::Geometry(_)
            | SimError::Manipulator(_)
            | SimError::Plant(_)
            | SimError::Control(_)
            | SimError::Analysis(_)
            | SimError::Io { .. }
            | SimError::OutOfRange { .. },
        ) => return Ok(()),
        Err(other) => {
            return Err(TestCaseError::fail(format!(
                "unexpected set-up error {other:?}"
            )));
        }
    };
    let mut csv = CsvWriter::new(Vec::new(), "memory").expect("header");
    let run = sim
        .run_with(RunOptions {
            keep: KeepRecords::All,
            sink: Some(&mut csv),
            ..RunOptions::keep_all()
        })
        .expect("a sink into memory does not fail");
    let csv = String::from_utf8(csv.finish().expect("flush")).expect("UTF-8");
    for r in &run.records {
        prop_assert!(r.csv_row().iter().all(|v| v.is_finite()), "{:?}", r);
    }
    assert_finite_csv(&csv)?;
    let summary = Summary::of(&run);
    let json = serde_json::to_string(&summary).expect("summary serialises");
    assert_finite_json(&json, "summary.json")?;
    let scenario = serde_json::to_string(&sc).expect("scenario serialises");
    assert_finite_json(&scenario, "summary.json's scenario")?;
    assert_finite_toml(&sc.to_toml().expect("scenario.toml"))?;
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: CASES, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenarios_end_in_a_run_or_a_typed_error_naming_the_key(
        base in 0usize..5,
        muts in proptest::collection::vec(mutation(), MUTATIONS_PER_FILE),
    ) {
        let mut text = bases()[base].clone();
        let mut broken = Broken::default();
        for m in &muts {
            let (t, b) = apply(&text, m);
            text = t;
            broken.extend(b);
        }
        check_file(&text, &broken)?;
    }
}

#[test]
fn the_base_files_parse_and_run() {
    for (i, text) in bases().iter().enumerate() {
        let sc = Scenario::from_toml(text).unwrap_or_else(|e| panic!("base {i}: {e}"));
        assert_eq!(sc.run.duration_s, RUN_S);
        let run = sc.build(Path::new(".")).expect("builds").run();
        assert!(!run.records.is_empty(), "base {i}: {:?}", run.stop);
    }
}

#[test]
fn mutations_do_what_they_say() {
    let text = "[a]\nx = 1.0 # one\ny = [2, -3]\n[b]\nz = 1\n";
    let (t, b) = apply(text, &Mutation::Drop(1));
    assert_eq!(t, "[a]\ny = [2, -3]\n[b]\nz = 1\n");
    assert_eq!(
        b,
        Broken {
            keys: vec!["a.x".into()],
            tables: vec!["a".into()]
        }
    );
    // A dropped header: its keys are read in the table above.
    let (t, b) = apply(text, &Mutation::Drop(3));
    assert_eq!(t, "[a]\nx = 1.0 # one\ny = [2, -3]\nz = 1\n");
    assert_eq!(b.keys, ["b", "b.z", "a.z"]);
    assert_eq!(
        apply(text, &Mutation::Double(0)),
        (
            "[a]\n[a]\nx = 1.0 # one\ny = [2, -3]\n[b]\nz = 1\n".to_string(),
            Broken::key("a".into())
        )
    );
    assert_eq!(
        apply(text, &Mutation::Value(1, "nan")),
        (
            "[a]\nx = 1.0 # one\ny = nan\n[b]\nz = 1\n".to_string(),
            Broken::key("a.y".into())
        )
    );
    assert_eq!(
        apply(text, &Mutation::Number(2, "+inf")),
        (
            "[a]\nx = 1.0 # one\ny = [2, +inf]\n[b]\nz = 1\n".to_string(),
            Broken::key("a.y".into())
        )
    );
}

/// The check names *the* broken key: an error about another key, or one that lists the
/// broken key only among serde's expected ones, does not count.
#[test]
fn an_error_names_the_broken_key_not_any_key() {
    let kp = Broken::key("controller.kp".into());
    assert!(kp.named_by(
        "controller.kp",
        "scenario: at `controller.kp`: invalid type"
    ));
    assert!(kp.named_by("controller.kp.a", "unknown field `a`"));
    assert!(kp.named_by("controller", "duplicate key `kp`"));
    assert!(!kp.named_by(
        "controller.kv",
        "scenario: at `controller.kv`: invalid type"
    ));
    assert!(!kp.named_by("path.kp", "scenario: at `path.kp`: invalid type"));
    assert!(!kp.named_by(".", "unknown field `x`, expected one of `kp`, `kv`"));
    assert!(!kp.named_by(".", "at line 3"));
    let dropped = Broken {
        keys: vec!["integrator.kind".into()],
        tables: vec!["integrator".into()],
    };
    assert!(dropped.named_by("integrator.rtol", "unknown field"));
    assert!(!dropped.named_by("run.duration_s", "out of range"));
}
