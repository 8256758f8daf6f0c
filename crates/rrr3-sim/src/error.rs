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
    /// From the geometry layer (e.g. the start pose is out of reach).
    #[error("the start configuration")]
    Geometry(#[from] GeometryError),
    /// From the control layer (e.g. a bad path).
    #[error("the path")]
    Control(#[from] ControlError),
    /// From the analysis layer (the corridor of the `planned` controller, `rrr3 corridor`).
    #[error("the orientation corridor")]
    Analysis(#[from] rrr3_analysis::AnalysisError),
}
