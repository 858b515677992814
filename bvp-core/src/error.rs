//! Errors of the BVP solver. Failures that happen after some work was done
//! carry what was computed so far.

use thiserror::Error;

use crate::solution::Solution;

/// Which user function produced a bad value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Evaluation {
    /// F.
    Ode,
    /// A Jacobian of F.
    OdeJacobian,
    /// ∂F/∂s.
    OdeDs,
    /// G.
    Bc,
    /// A Jacobian of G.
    BcJacobian,
    /// The initial guess.
    Guess,
}

impl std::fmt::Display for Evaluation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Evaluation::Ode => "F",
            Evaluation::OdeJacobian => "the Jacobian of F",
            Evaluation::OdeDs => "dF/ds",
            Evaluation::Bc => "G",
            Evaluation::BcJacobian => "the Jacobian of G",
            Evaluation::Guess => "the initial guess",
        })
    }
}

/// Why Newton's method stopped without converging.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NewtonFailure {
    /// The damping factor fell below its minimum: the iteration diverges.
    Divergence,
    /// Full steps no longer contract the correction.
    Stagnation,
    /// The iteration budget ran out while still converging.
    IterationLimit,
    /// The Jacobian budget ran out.
    JacobianLimit,
    /// `NewtonOptions::max_damped_steps` damped steps in a row.
    Damped,
}

impl std::fmt::Display for NewtonFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            NewtonFailure::Divergence => "diverging (damping factor below its minimum)",
            NewtonFailure::Stagnation => "stagnating (full steps do not contract)",
            NewtonFailure::IterationLimit => "out of iterations",
            NewtonFailure::JacobianLimit => "out of Jacobian evaluations",
            NewtonFailure::Damped => "damped step after damped step",
        })
    }
}

/// One Newton iteration as recorded in the history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonRecord {
    /// Max norm of the discrete residual before the step.
    pub residual: f64,
    /// Scaled norm of the Newton correction.
    pub correction: f64,
    /// Damping factor taken.
    pub damping: f64,
}

/// Errors of [`crate::solve`].
#[derive(Debug, Error)]
pub enum SolveError {
    /// a and b are not finite with a < b.
    #[error("invalid interval [{a}, {b}]: a and b must be finite with a < b")]
    InvalidInterval { a: f64, b: f64 },
    /// A tolerance or budget is out of range.
    #[error("invalid option {name} = {value}: {reason}")]
    InvalidOption {
        name: &'static str,
        value: f64,
        reason: &'static str,
    },
    /// The initial mesh is not strictly increasing from a to b.
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// A solution or function given to the solver (a guess, a start) is
    /// malformed.
    #[error("invalid solution: {0}")]
    InvalidSolution(#[from] crate::piecewise::InvalidFunction),
    /// Sizes of the problem, the guess or a buffer disagree.
    #[error("dimension mismatch in {what}: expected {expected}, got {got}")]
    DimensionMismatch {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// A problem's function returned an error.
    #[error("{evaluation} could not be evaluated at s = {s}: {source}")]
    Problem {
        /// Which function.
        evaluation: Evaluation,
        /// Where (a for G and its Jacobian).
        s: f64,
        /// The problem's error.
        #[source]
        source: crate::problem::ProblemError,
    },
    /// A user function returned NaN or ±∞, or left an entry unwritten.
    #[error("non-finite value from {evaluation} at s = {s}, component {component} (NaN where it was not written)")]
    NonFinite {
        evaluation: Evaluation,
        s: f64,
        component: usize,
    },
    /// The Newton matrix is singular to working precision.
    #[error("singular Newton matrix on a mesh of {intervals} intervals ({detail})")]
    SingularJacobian {
        intervals: usize,
        detail: String,
        last: Option<Box<Solution>>,
    },
    /// The linear algebra failed for a reason other than singularity
    /// (memory, index range).
    #[error("linear algebra failure on a mesh of {intervals} intervals: {detail}")]
    LinearAlgebra { intervals: usize, detail: String },
    /// Newton's method failed on some mesh.
    #[error("Newton's method failed on a mesh of {intervals} intervals: {reason} after {iterations} iterations (residuals {})", residual_summary(.history))]
    NewtonFailed {
        reason: NewtonFailure,
        intervals: usize,
        iterations: usize,
        history: Vec<NewtonRecord>,
        /// The best converged solution of an earlier mesh, if any.
        last: Option<Box<Solution>>,
    },
    /// The tolerance needs more intervals than allowed.
    #[error("mesh limit of {max_intervals} intervals reached with scaled error {max_error:.3e} (1 = tolerance); the best solution is attached")]
    MeshLimit {
        max_intervals: usize,
        max_error: f64,
        best: Box<Solution>,
    },
    /// The mesh adaptation used all its passes before meeting the
    /// tolerances.
    #[error("{passes} mesh passes (max_mesh_passes) used up on a mesh of {intervals} intervals with scaled error {max_error:.3e} (1 = tolerance); the best solution is attached")]
    PassLimit {
        passes: usize,
        intervals: usize,
        max_error: f64,
        best: Box<Solution>,
    },
}

/// The first and last few residuals of a Newton history, for a message of
/// one readable line.
fn residual_summary(history: &[NewtonRecord]) -> String {
    let show = |r: &[NewtonRecord]| {
        r.iter()
            .map(|h| format!("{:.2e}", h.residual))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if history.len() <= 6 {
        format!("[{}]", show(history))
    } else {
        format!(
            "[{}, … {} more …, {}]",
            show(&history[..3]),
            history.len() - 6,
            show(&history[history.len() - 3..])
        )
    }
}

impl SolveError {
    /// A discrete solution computed before the failure, if any. It does
    /// not meet the tolerances, and it is no answer to the problem: for
    /// [`SolveError::NewtonFailed`] and [`SolveError::SingularJacobian`]
    /// Newton's method converged on an earlier, coarser mesh whose error
    /// estimate was too large (its `max_error` says by how much, 1 = the
    /// tolerance); for [`SolveError::MeshLimit`] and
    /// [`SolveError::PassLimit`] it is the solution on the last mesh, with
    /// its estimate. A starting point for another attempt (a finer initial
    /// mesh, a continuation).
    pub fn partial_solution(&self) -> Option<&Solution> {
        match self {
            SolveError::SingularJacobian { last, .. } | SolveError::NewtonFailed { last, .. } => {
                last.as_deref()
            }
            SolveError::MeshLimit { best, .. } | SolveError::PassLimit { best, .. } => Some(best),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A long history keeps its first and last three residuals and says
    /// how many it leaves out; a short one is shown whole.
    #[test]
    fn a_long_residual_history_is_summarized() {
        let record = |k: usize| NewtonRecord {
            residual: 10f64.powi(-(k as i32)),
            correction: 0.0,
            damping: 1.0,
        };
        let long: Vec<NewtonRecord> = (0..40).map(record).collect();
        assert_eq!(
            residual_summary(&long),
            "[1.00e0, 1.00e-1, 1.00e-2, … 34 more …, 1.00e-37, 1.00e-38, 1.00e-39]"
        );
        let short: Vec<NewtonRecord> = (0..2).map(record).collect();
        assert_eq!(residual_summary(&short), "[1.00e0, 1.00e-1]");
    }
}
