//! The plotting layer's error type.

use rrr3_analysis::AnalysisError;
use thiserror::Error;

/// Everything that can go wrong while drawing and writing a figure.
///
/// As for `rrr3_sim::SimError`, a cause is the [`std::error::Error::source`], not repeated
/// in the message.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PlotError {
    /// A numeric option of a figure is out of its allowed range (a size, a time).
    #[error("{what} = {value} is out of range: {allowed}")]
    OutOfRange {
        /// Which option.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// A run directory could not be read (`rrr3_sim::read_timeseries`: a missing column,
    /// a bad line, a summary without its fields).
    #[error("reading the run")]
    Read(#[from] rrr3_sim::SimError),
    /// Plotters failed while drawing a figure.
    #[error("drawing {figure}: {message}")]
    Draw {
        /// The figure being drawn.
        figure: String,
        /// What the drawing backend said.
        message: String,
    },
    /// The bundled font could not be registered with plotters.
    #[error("the bundled font {name} could not be loaded")]
    Font {
        /// The font file's name.
        name: &'static str,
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
    /// Encoding a PNG failed.
    #[error("encoding PNG")]
    Png(#[from] png::EncodingError),
    /// Encoding a GIF failed.
    #[error("encoding GIF")]
    Gif(#[from] gif::EncodingError),
    /// The finished maps given to a figure are not the ones it draws: their number, or the
    /// orientation or run they were computed for (compute them from the figure's own spec,
    /// e.g. [`RunFigureOptions::map_spec`](crate::RunFigureOptions::map_spec)).
    #[error("the maps do not match the figure: {what}: expected {expected}, got {got}")]
    MapsDoNotMatch {
        /// What does not match.
        what: &'static str,
        /// What the figure needs (a count, or an orientation in radians).
        expected: f64,
        /// What was given.
        got: f64,
    },
    /// From the analysis layer (an animation frame's background map).
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
}

impl PlotError {
    /// An [`PlotError::Io`] for `path`.
    pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> PlotError + '_ {
        move |source| PlotError::Io {
            path: path.display().to_string(),
            source,
        }
    }
}
