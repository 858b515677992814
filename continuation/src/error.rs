//! Errors of the continuation drivers; every failure after the first point
//! carries the branch computed so far.

use bvp_core::SolveError;
use thiserror::Error;

use crate::branch::Branch;

/// Why a continuation run stopped early.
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
    /// Algorithm 1 reduced σ below σ_min (line 35), or a step spent its
    /// solve budget.
    #[error("step {step}: unable to trace the branch because the tangent steplength is too small: σ = {sigma:.3e} < σ_min = {sigma_min:.3e}; last failure: {last_failure} (the branch so far is attached)")]
    StepTooSmall {
        /// Step j that failed.
        step: usize,
        /// The steplength after the last reduction.
        sigma: f64,
        /// σ_min.
        sigma_min: f64,
        /// Why the last attempt failed (a solver error or a continuity
        /// rejection).
        last_failure: String,
        /// Points computed before the failure.
        branch: Box<Branch>,
    },
    /// Algorithm 2's sweep could not advance σ beyond 0.
    #[error("step {step}: the sweep could not advance σ beyond 0 ({reason}); the branch so far is attached")]
    SweepStuck {
        /// Step j that failed.
        step: usize,
        /// The last solver error.
        reason: String,
        /// Points computed before the failure.
        branch: Box<Branch>,
    },
    /// A BVP solve that the algorithm cannot do without failed.
    #[error("step {step}: {stage} failed: {source}; the branch so far is attached")]
    Solver {
        /// Step j that failed.
        step: usize,
        /// Which solve ("tangent (D.2)", "start point", …).
        stage: &'static str,
        /// The solver's error.
        #[source]
        source: SolveError,
        /// Points computed before the failure.
        branch: Box<Branch>,
    },
    /// A checkpoint could not be written or read.
    #[error("checkpoint {path}: {message}")]
    Checkpoint {
        /// The checkpoint file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

impl ContinuationError {
    /// The branch computed before the failure, if any.
    pub fn branch(&self) -> Option<&Branch> {
        match self {
            ContinuationError::StepTooSmall { branch, .. }
            | ContinuationError::SweepStuck { branch, .. }
            | ContinuationError::Solver { branch, .. } => Some(branch),
            _ => None,
        }
    }

    /// Takes the branch out of the error.
    pub fn into_branch(self) -> Option<Branch> {
        match self {
            ContinuationError::StepTooSmall { branch, .. }
            | ContinuationError::SweepStuck { branch, .. }
            | ContinuationError::Solver { branch, .. } => Some(*branch),
            _ => None,
        }
    }
}
