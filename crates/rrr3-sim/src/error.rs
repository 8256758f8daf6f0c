//! The sim layer's error type (set-up errors; why a run stopped is a [`crate::StopReason`]).

use rrr3_control::ControlError;
use rrr3_geometry::GeometryError;
use thiserror::Error;

/// Errors that prevent a run from starting, or from writing its files.
///
/// Each message says what failed at this layer; the cause, when there is one, is the
/// [`std::error::Error::source`], not repeated in the message (print the chain, as
/// `anyhow`'s `{:#}` does, to see both).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A scenario value is out of its allowed range.
    #[error("scenario: `{key}` = {value} is out of range: {allowed}")]
    OutOfRange {
        /// Dotted key path, e.g. `controller.kp`.
        key: String,
        /// The value given.
        value: String,
        /// The allowed range.
        allowed: &'static str,
    },
    /// A [`crate::RunSettings`] value would not give a run that ends (a library caller's
    /// settings; a scenario file's are checked, with their keys, as it is read).
    #[error("run settings: `{field}` = {value} is out of range: {allowed}")]
    InvalidSettings {
        /// The field, e.g. `integrator.dt_s` (`Integrator::Rk4 { dt_s }`).
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// The scenario file could not be parsed (syntax, unknown key, wrong type).
    #[error("scenario: at `{key}`: {message}")]
    Parse {
        /// Dotted key path where parsing failed (`.` for the document root).
        key: String,
        /// What the parser said.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// Serialising an output failed.
    #[error("writing {what}: {message}")]
    Serialize {
        /// What was being written.
        what: &'static str,
        /// The serialiser's message.
        message: String,
    },
    /// A `sweep.json` that is not a sweep file.
    #[error("{path}: {why}")]
    SweepFile {
        /// The file.
        path: String,
        /// What is wrong (the field).
        why: String,
    },
    /// A run directory's file that cannot be read as one (`line` 0: the whole file).
    #[error("{file}: line {line}: {why}")]
    RunFile {
        /// The file.
        file: String,
        /// 1-based line number (0: not a line's fault).
        line: usize,
        /// What is wrong.
        why: String,
    },
    /// A run's `timeseries.csv` lacks one of its columns.
    #[error("{file}: no column `{column}`")]
    MissingColumn {
        /// The file.
        file: String,
        /// The column.
        column: &'static str,
    },
    /// Shards that do not merge into one grid.
    #[error("merge: {why}")]
    Merge {
        /// What is wrong (the shard, the point).
        why: String,
    },
    /// A sweep's values of one key (`FROM:TO:STEP` or a list) that do not parse.
    #[error("`{key}` = {text:?}: {why}")]
    Values {
        /// The key.
        key: String,
        /// The values as given.
        text: String,
        /// What is wrong.
        why: String,
    },
    /// The scenario's mechanism is not a valid 3-RRR (a degenerate base, a bad length).
    #[error("the manipulator")]
    Manipulator(#[source] GeometryError),
    /// The plant's mechanism (`[plant]`'s scales and errors applied) is not valid.
    #[error("the plant's manipulator (`[plant]`)")]
    Plant(#[source] GeometryError),
    /// From the geometry layer at the start (e.g. the start pose is out of reach).
    #[error("the start configuration")]
    Geometry(#[from] GeometryError),
    /// From the control layer (e.g. a bad path).
    #[error("the path")]
    Control(#[from] ControlError),
    /// From the analysis layer (the corridor of the `planned` controller, `rrr3 corridor`).
    #[error("the orientation corridor")]
    Analysis(#[from] rrr3_analysis::AnalysisError),
}

/// An error and its sources, one line: `outer: inner: innermost`, leaving out a source whose
/// message the line already ends with (an error that prints its source itself). A design's
/// note, a failed run's stop detail and the Python exceptions' messages are written so.
pub fn error_chain(err: &dyn std::error::Error) -> String {
    let mut out = err.to_string();
    let mut src = err.source();
    while let Some(e) = src {
        let s = e.to_string();
        if !out.ends_with(&s) {
            out.push_str(": ");
            out.push_str(&s);
        }
        src = e.source();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Error)]
    #[error("innermost")]
    struct Inner;

    #[derive(Debug, Error)]
    #[error("middle")]
    struct Middle(#[source] Inner);

    /// Prints its source itself, as a `#[error("...: {0}")]` does.
    #[derive(Debug, Error)]
    #[error("outer: {0}")]
    struct Outer(#[source] Middle);

    #[test]
    fn the_chain_names_every_source_once() {
        assert_eq!(error_chain(&Middle(Inner)), "middle: innermost");
        // `Outer` already ends with its source's message: it is not repeated.
        assert_eq!(
            error_chain(&Outer(Middle(Inner))),
            "outer: middle: innermost"
        );
        let bad = || ControlError::BadCsv {
            line: 3,
            reason: "not a number",
        };
        let e = SimError::Control(bad());
        assert_eq!(error_chain(&e), format!("{e}: {}", bad()));
    }
}
