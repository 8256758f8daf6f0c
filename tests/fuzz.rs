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
use rrr3::sim::{CsvWriter, KeepRecords, RunOptions, Scenario, SimError, Summary, record_row};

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
        )
        .replace("# record_every = 1", "record_every = 1");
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

/// Applies `m`; returns the new text and the key touched (if any).
fn apply(text: &str, m: &Mutation) -> (String, Option<String>) {
    let lines: Vec<&str> = text.lines().collect();
    let keyed: Vec<usize> = (0..lines.len())
        .filter(|&i| key_of(lines[i]).is_some())
        .collect();
    if keyed.is_empty() {
        return (text.to_string(), None);
    }
    let pick = |i: usize| keyed[i % keyed.len()];
    let join = |ls: Vec<String>| ls.iter().map(|l| format!("{l}\n")).collect::<String>();
    match *m {
        Mutation::Drop(i) => {
            let k = pick(i);
            let key = key_of(lines[k]).map(str::to_string);
            let out = lines
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .map(|(_, l)| l.to_string())
                .collect();
            (join(out), key)
        }
        Mutation::Double(i) => {
            let k = pick(i);
            let key = key_of(lines[k]).map(str::to_string);
            let mut out = Vec::new();
            for (j, l) in lines.iter().enumerate() {
                out.push(l.to_string());
                if j == k {
                    out.push(l.to_string());
                }
            }
            (join(out), key)
        }
        Mutation::Value(i, v) => {
            let key_lines: Vec<usize> = keyed
                .iter()
                .copied()
                .filter(|&j| !lines[j].trim_start().starts_with('['))
                .collect();
            if key_lines.is_empty() {
                return (text.to_string(), None);
            }
            let k = key_lines[i % key_lines.len()];
            let key = key_of(lines[k]).unwrap_or_default().to_string();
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
            (join(out), Some(key))
        }
        Mutation::Number(i, v) => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return (text.to_string(), None);
            }
            let (a, b) = spans[i % spans.len()];
            let line_start = text[..a].rfind('\n').map_or(0, |p| p + 1);
            let line_end = text[a..].find('\n').map_or(text.len(), |p| a + p);
            let key = key_of(&text[line_start..line_end]).map(str::to_string);
            (format!("{}{v}{}", &text[..a], &text[b..]), key)
        }
    }
}

/// Every key and table name the scenario knows (from serialising the preset and the base
/// files): an error must name one of them.
fn known_keys() -> Vec<String> {
    let mut keys: Vec<String> = Vec::new();
    for text in bases() {
        for l in text.lines() {
            if let Some(k) = key_of(l) {
                keys.push(k.to_string());
            }
        }
    }
    keys.sort();
    keys.dedup();
    keys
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

fn check_file(text: &str, touched: &[String], known: &[String]) -> Result<(), TestCaseError> {
    let mut sc = match Scenario::from_toml(text) {
        Ok(sc) => sc,
        Err(e) => {
            let msg = e.to_string();
            let named = match &e {
                SimError::Parse { key, .. } | SimError::OutOfRange { key, .. } => {
                    let last = key.rsplit('.').next().unwrap_or("");
                    let last = last.split('[').next().unwrap_or("");
                    known.iter().any(|k| k == last)
                        || known
                            .iter()
                            .chain(touched)
                            .any(|k| msg.contains(k.as_str()))
                }
                other => {
                    return Err(TestCaseError::fail(format!(
                        "parsing gave a non-parse error: {other:?}"
                    )));
                }
            };
            prop_assert!(
                named,
                "the error names no key: {} (touched {:?})",
                msg,
                touched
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
        prop_assert!(record_row(r).iter().all(|v| v.is_finite()), "{:?}", r);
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
        let known = known_keys();
        let mut text = bases()[base].clone();
        let mut touched = Vec::new();
        for m in &muts {
            let (t, k) = apply(&text, m);
            text = t;
            touched.extend(k);
        }
        check_file(&text, &touched, &known)?;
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
    let text = "[a]\nx = 1.0 # one\ny = [2, -3]\n";
    assert_eq!(apply(text, &Mutation::Drop(1)).0, "[a]\ny = [2, -3]\n");
    assert_eq!(
        apply(text, &Mutation::Double(0)).0,
        "[a]\n[a]\nx = 1.0 # one\ny = [2, -3]\n"
    );
    assert_eq!(
        apply(text, &Mutation::Value(1, "nan")),
        (
            "[a]\nx = 1.0 # one\ny = nan\n".to_string(),
            Some("y".into())
        )
    );
    assert_eq!(
        apply(text, &Mutation::Number(2, "+inf")),
        (
            "[a]\nx = 1.0 # one\ny = [2, +inf]\n".to_string(),
            Some("y".into())
        )
    );
}
