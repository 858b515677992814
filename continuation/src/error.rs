//! Errors of setting up or resuming a continuation run. Once a run has its
//! first point it no longer fails: it stops, with a
//! [`crate::StopReason`], and keeps its branch.

use thiserror::Error;

/// Why a continuation run could not start.
#[derive(Debug, Error)]
pub enum ContinuationError {
    /// An option is out of range.
    #[error("invalid option {name} = {value}: {reason}")]
    InvalidOption {
        /// Option name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
    /// The start is not a solution and could not be made one.
    #[error("invalid start: {reason}")]
    InvalidStart {
        /// What is wrong with it.
        reason: String,
    },
    /// An event names a monitor that was not registered.
    #[error("event on the monitor {name:?}, which is not registered (monitors: {known:?})")]
    UnknownMonitor {
        /// The name the event gives.
        name: String,
        /// The registered monitors.
        known: Vec<String>,
    },
    /// The tangent at the start could not be computed.
    #[error("the tangent at the start failed: {source}")]
    StartTangent {
        /// The solver's error.
        #[source]
        source: bvp_core::SolveError,
    },
    /// A checkpoint could not be read, or does not fit this run.
    #[error("checkpoint {path}: {message}")]
    Checkpoint {
        /// The checkpoint file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

/// Why branch data (a branch file, or the branch of a checkpoint) is not a
/// well-formed branch.
#[derive(Debug, Error)]
pub enum InvalidBranch {
    /// The text is not JSON of a branch.
    #[error("not a branch: {0}")]
    Format(#[from] serde_json::Error),
    /// A field has a value no run writes.
    #[error("{field}: {reason}")]
    Field {
        /// The field, as a path into the branch (`points[3].solution`).
        field: String,
        /// What is wrong with it.
        reason: String,
    },
}

impl InvalidBranch {
    pub(crate) fn field(field: impl Into<String>, reason: impl Into<String>) -> Self {
        InvalidBranch::Field {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// Validates a finite option of at least 1 (a growth or tolerance factor).
pub(crate) fn at_least_one(name: &'static str, value: f64) -> Result<(), ContinuationError> {
    if value.is_finite() && value >= 1.0 {
        Ok(())
    } else {
        Err(ContinuationError::InvalidOption {
            name,
            value,
            reason: "must be at least 1",
        })
    }
}

/// Validates a positive finite option.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<(), ContinuationError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ContinuationError::InvalidOption {
            name,
            value,
            reason: "must be finite and positive",
        })
    }
}
