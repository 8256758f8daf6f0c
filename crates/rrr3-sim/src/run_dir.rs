//! The run directory, written and read here: `scenario.toml` (the scenario that ran),
//! `timeseries.csv` (one row per written record, [`CSV_COLUMNS`]) and `summary.json` (the
//! [`Summary`] and the scenario). `rrr3 run`, Python's `RunResult.write` and the figures'
//! reader all go through this module, so the layout has one owner.

use std::io::BufRead;
use std::path::{Path, PathBuf};

use rrr3_geometry::Configuration;

use crate::{CSV_COLUMNS, CsvWriter, Record, RecordSink, Scenario, SimError, Summary};

/// The time series' file name.
pub const TIMESERIES_CSV: &str = "timeseries.csv";
/// The summary's file name.
pub const SUMMARY_JSON: &str = "summary.json";
/// The scenario's file name.
pub const SCENARIO_TOML: &str = "scenario.toml";

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SimError + '_ {
    move |source| SimError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// A run directory being written as the run goes: `scenario.toml` at once, the records
/// streamed to `timeseries.csv` (a [`RecordSink`] for [`crate::RunOptions::sink`]), and
/// `summary.json` at [`RunDirWriter::finish`]. A run that fails part way keeps its rows.
pub struct RunDirWriter {
    dir: PathBuf,
    csv: CsvWriter<std::io::BufWriter<std::fs::File>>,
}

impl RunDirWriter {
    /// Makes `dir` (and its parents) if missing, writes `scenario.toml` and opens
    /// `timeseries.csv` with its header.
    ///
    /// # Errors
    /// [`SimError::Io`], [`SimError::Serialize`].
    pub fn create(dir: &Path, scenario: &Scenario) -> Result<Self, SimError> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let p = dir.join(SCENARIO_TOML);
        std::fs::write(&p, scenario.to_toml()?).map_err(io(&p))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            csv: CsvWriter::create(&dir.join(TIMESERIES_CSV))?,
        })
    }

    /// Flushes `timeseries.csv` and writes `summary.json`.
    ///
    /// # Errors
    /// [`SimError::Io`], [`SimError::Serialize`].
    pub fn finish(self, summary: &Summary, scenario: &Scenario) -> Result<(), SimError> {
        self.csv.finish()?;
        crate::write_summary(&self.dir.join(SUMMARY_JSON), summary, scenario)
    }
}

impl RecordSink for RunDirWriter {
    fn record(&mut self, record: &Record) -> Result<(), SimError> {
        self.csv.write(record)
    }
}

/// Writes the run directory of a finished run kept in memory (its records and summary):
/// the same three files, byte for byte, as a [`RunDirWriter`] streaming the same run.
///
/// # Errors
/// [`SimError::Io`], [`SimError::Serialize`].
pub fn write_run_dir(
    dir: &Path,
    scenario: &Scenario,
    records: &[Record],
    summary: &Summary,
) -> Result<(), SimError> {
    let mut w = RunDirWriter::create(dir, scenario)?;
    for r in records {
        w.record(r)?;
    }
    w.finish(summary, scenario)
}

/// How a run ended, as its `summary.json` says: `status`, `stop_reason`, `stop_detail`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunEnd {
    /// `completed`, `failed`, `interrupted`, ….
    pub status: String,
    /// The stop reason's tag.
    pub stop_reason: String,
    /// Its one-line description.
    pub stop_detail: String,
}

/// Reads how a run ended from `dir/summary.json`; `None` if the directory has none (a run
/// still going, or cut off before it wrote one).
///
/// # Errors
/// [`SimError::Io`] for a file that cannot be read, [`SimError::RunFile`] for one without
/// the three fields (naming the field).
pub fn read_run_end(dir: &Path) -> Result<Option<RunEnd>, SimError> {
    let path = dir.join(SUMMARY_JSON);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io(&path)(e)),
    };
    let file = path.display().to_string();
    let bad = |why: String| SimError::RunFile {
        file: file.clone(),
        line: 0,
        why,
    };
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    let field = |name: &str| -> Result<String, SimError> {
        v.get(name)
            .and_then(serde_json::Value::as_str)
            .map(str::to_string)
            .ok_or_else(|| bad(format!("no string field `{name}`")))
    };
    Ok(Some(RunEnd {
        status: field("status")?,
        stop_reason: field("stop_reason")?,
        stop_detail: field("stop_detail")?,
    }))
}

/// Parses `timeseries.csv` text (header by name, so column order does not matter; every
/// column of [`CSV_COLUMNS`] must be there). `file` names the source in errors. See
/// [`read_timeseries`] for the record fields the file does not carry.
///
/// # Errors
/// [`SimError::MissingColumn`], [`SimError::RunFile`].
pub fn parse_timeseries(text: &str, file: &str) -> Result<Vec<Record>, SimError> {
    records_from_lines(text.lines().map(Ok), file, usize::MAX)
}

/// Reads `timeseries.csv` line by line, keeping at most about `2 · max_records + 1` evenly
/// strided records (always the first and the last): a file of any length in bounded memory.
///
/// The file has every number the figures draw, not the whole [`Record`]: the commanded
/// torque, the saturation flags, the estimated error and the work are not written. They are
/// read as what they are in the ideal loop (the command equal to the applied torque, no
/// saturation, the estimate equal to the true error, no work counted); a run with sensor
/// noise or torque limits is only fully known from memory.
///
/// # Errors
/// [`SimError::Io`], [`SimError::MissingColumn`], [`SimError::RunFile`].
pub fn read_timeseries(
    reader: impl BufRead,
    file: &Path,
    max_records: usize,
) -> Result<Vec<Record>, SimError> {
    let lines = reader.lines().map(|l| l.map_err(io(file)));
    records_from_lines(lines, &file.display().to_string(), max_records)
}

fn records_from_lines<S: AsRef<str>>(
    lines: impl Iterator<Item = Result<S, SimError>>,
    file: &str,
    max_records: usize,
) -> Result<Vec<Record>, SimError> {
    let bad = |line: usize, why: &str| SimError::RunFile {
        file: file.to_string(),
        line,
        why: why.to_string(),
    };
    let mut lines = lines.enumerate();
    let header = match lines.next() {
        Some((_, h)) => h?,
        None => return Err(bad(1, "empty file (no header)")),
    };
    let names: Vec<&str> = header.as_ref().split(',').map(str::trim).collect();
    let mut idx = [0usize; CSV_COLUMNS.len()];
    for (k, name) in CSV_COLUMNS.iter().enumerate() {
        idx[k] = names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| SimError::MissingColumn {
                file: file.to_string(),
                column: name,
            })?;
    }
    let mut out = Vec::new();
    let mut row = Vec::with_capacity(names.len());
    // Decimation: keep every `stride`-th data row; when 2·max are kept, drop every other one
    // and double the stride.
    let max_records = max_records.max(1);
    let (mut stride, mut n, mut last) = (1usize, 0usize, None);
    for (i, line) in lines {
        let line = line?;
        let line = line.as_ref();
        if line.trim().is_empty() {
            continue;
        }
        row.clear();
        for f in line.split(',') {
            match f.trim().parse::<f64>() {
                Ok(v) if v.is_finite() => row.push(v),
                _ => return Err(bad(i + 1, "a field is not a finite number")),
            }
        }
        if row.len() != names.len() {
            return Err(bad(i + 1, "wrong number of fields"));
        }
        let rec = record_of(&std::array::from_fn(|k| row[idx[k]]));
        if n % stride == 0 {
            out.push(rec);
            last = None;
            if max_records < usize::MAX / 2 && out.len() >= 2 * max_records {
                let mut k = 0;
                out.retain(|_| {
                    k += 1;
                    (k - 1) % 2 == 0
                });
                stride *= 2;
                // The row just kept sat at an odd place and went: it is the last so far.
                last = Some(rec);
            }
        } else {
            last = Some(rec);
        }
        n += 1;
    }
    out.extend(last);
    Ok(out)
}

/// A record from one row's values in [`CSV_COLUMNS`] order (see [`read_timeseries`] for the
/// fields the file does not carry).
fn record_of(c: &[f64; CSV_COLUMNS.len()]) -> Record {
    Record {
        t_s: c[0],
        config: Configuration {
            theta: [c[1], c[2], c[3]].into(),
            phi: [c[7], c[8], c[9]].into(),
            alpha: c[10],
        },
        theta_dot: [c[4], c[5], c[6]].into(),
        position_m: [c[11], c[12]],
        reference_m: [c[13], c[14]],
        error_m: [c[15], c[16]],
        s: c[17],
        det_j_eta_phi: c[18],
        tau: [c[19], c[20], c[21]].into(),
        tau_s: [c[22], c[23], c[24]].into(),
        loop_residual_m: c[25],
        kinetic_energy_j: c[26],
        // Not in the file (see `read_timeseries`).
        tau_cmd: [c[19], c[20], c[21]].into(),
        saturated: [false; 3],
        error_est_m: [c[15], c[16]],
        work_j: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_columns_are_read_by_name_as_csv_row_writes_them() {
        let mut sc = Scenario::paper();
        sc.run.duration_s = 0.01;
        let run = sc.build(Path::new(".")).unwrap().run();
        let dir = std::env::temp_dir().join(format!("rrr3-run-dir-{}", std::process::id()));
        let summary = Summary::of(&run);
        write_run_dir(&dir, &sc, &run.records, &summary).unwrap();
        let f = std::fs::File::open(dir.join(TIMESERIES_CSV)).unwrap();
        let back = read_timeseries(
            std::io::BufReader::new(f),
            &dir.join(TIMESERIES_CSV),
            1 << 20,
        )
        .unwrap();
        assert_eq!(back.len(), run.records.len());
        for (a, b) in back.iter().zip(&run.records) {
            // Shortest round-trip floats: every column reads back bit for bit.
            assert_eq!(a.csv_row(), b.csv_row());
        }
        let end = read_run_end(&dir).unwrap().unwrap();
        assert_eq!(end.status, "completed");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_missing_column_is_an_error_naming_it() {
        for missing in CSV_COLUMNS {
            let header: Vec<&str> = CSV_COLUMNS
                .iter()
                .copied()
                .filter(|c| *c != missing)
                .collect();
            let text = format!(
                "{}\n{}\n",
                header.join(","),
                vec!["0"; header.len()].join(",")
            );
            let e = parse_timeseries(&text, "t.csv").unwrap_err();
            assert!(
                matches!(&e, SimError::MissingColumn { column, .. } if *column == missing),
                "{missing}: {e}"
            );
        }
        let whole = format!("{}\n", CSV_COLUMNS.join(","));
        assert!(parse_timeseries(&whole, "t.csv").unwrap().is_empty());
    }
}
