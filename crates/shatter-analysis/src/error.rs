//! Errors of the analysis layer: each names the file or the measurement at fault.

use std::path::PathBuf;

use shatter_io::schema::SchemaError;
use shatter_stats::StatsError;
use thiserror::Error;

/// Why a measurement could not be read, computed or drawn.
#[derive(Debug, Error)]
pub enum AnalysisError {
    /// A file or directory could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A file was read but its contents are not what a run directory holds.
    #[error("{}: {reason}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the key or column.
        reason: String,
    },
    /// An input is neither a run directory nor a campaign directory.
    #[error(
        "{}: not a run directory (no summary.json) nor a campaign directory (no points/*/summary.json)",
        path.display()
    )]
    NotARun {
        /// The input given.
        path: PathBuf,
    },
    /// The runs do not hold what a measurement needs (e.g. B7 without an
    /// unbroken run, B3 with fewer than three radii).
    #[error("{measurement}: {reason}")]
    NoData {
        /// The measurement, with its docs/experiments.md item (e.g. "B7 elastic").
        measurement: &'static str,
        /// What is missing.
        reason: String,
    },
    /// A statistical routine refused its input.
    #[error("{what}: {source}")]
    Stats {
        /// The quantity being estimated.
        what: String,
        /// The reason given by shatter-stats.
        source: StatsError,
    },
    /// A run directory of a newer layout than this build reads
    /// ([`SchemaError::Version`]).
    #[error(transparent)]
    Schema(SchemaError),
    /// A plot could not be drawn or written.
    #[error("plot {}: {reason}", path.display())]
    Plot {
        /// The output file.
        path: PathBuf,
        /// The backend's message.
        reason: String,
    },
}

impl AnalysisError {
    /// Wraps an I/O error with its path.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        AnalysisError::Io {
            path: path.into(),
            source,
        }
    }

    /// Wraps a statistics error with the quantity it was about.
    pub fn stats(what: impl Into<String>, source: StatsError) -> Self {
        AnalysisError::Stats {
            what: what.into(),
            source,
        }
    }
}

/// A file of the run directory that cannot be read as its schema says: the
/// read and format errors as [`AnalysisError::Io`] and
/// [`AnalysisError::Format`], a newer layout as [`AnalysisError::Schema`].
impl From<SchemaError> for AnalysisError {
    fn from(e: SchemaError) -> Self {
        match e {
            SchemaError::Io { path, source } => AnalysisError::Io {
                path: path.into(),
                source,
            },
            SchemaError::Format { path, reason } => AnalysisError::Format {
                path: path.into(),
                reason,
            },
            e @ SchemaError::Version { .. } => AnalysisError::Schema(e),
        }
    }
}
