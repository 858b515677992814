//! Errors of the indirect-method layer.

use thiserror::Error;

/// Everything that can go wrong while setting up or evaluating the
/// necessary conditions (A.19)-(A.21).
#[derive(Clone, Debug, Error, PartialEq)]
pub enum OcpError {
    /// The declared sizes violate the rules of Appendix A (e.g. k₁ > n for a
    /// prescribed initial time) or are zero where they must not be.
    #[error("invalid problem sizes: {reason}")]
    InvalidSizes {
        /// Which rule was broken.
        reason: String,
    },
    /// A prescribed or guessed time interval is empty or not finite.
    #[error("invalid time interval [{a}, {b}]: need finite a < b")]
    InvalidInterval {
        /// Initial time a.
        a: f64,
        /// Final time b.
        b: f64,
    },
    /// A slice handed to the layer has the wrong length.
    #[error("{what}: expected length {expected}, found {found}")]
    Dimension {
        /// What the slice holds.
        what: &'static str,
        /// Length implied by the declared sizes.
        expected: usize,
        /// Length received.
        found: usize,
    },
    /// A mesh on s ∈ [0, 1] or a table of times is not usable.
    #[error("invalid mesh: {reason}")]
    InvalidMesh {
        /// What is wrong with it.
        reason: String,
    },
    /// A user function left an output component unwritten, which means it
    /// produces fewer components than its declared size.
    #[error("{function} did not write component {component} of its {len} declared outputs")]
    Unwritten {
        /// The user function.
        function: &'static str,
        /// First component left unwritten.
        component: usize,
        /// Declared number of outputs.
        len: usize,
    },
    /// H_uu is singular where Newton's method (A.11) or the control
    /// derivatives (B.15)-(B.18) need its inverse: the problem is not regular
    /// at this point.
    #[error("H_uu is singular at t = {t} (pivot {pivot}): the control law π cannot be computed")]
    SingularHuu {
        /// Time of the failing point.
        t: f64,
        /// Column of the vanishing pivot.
        pivot: usize,
    },
    /// Newton's method on H_u = 0 (A.11) did not converge.
    #[error("Newton's method for the control did not converge at t = {t} after {iterations} iterations (last step {step:e})")]
    NewtonNotConverged {
        /// Time of the failing point.
        t: f64,
        /// Iterations performed.
        iterations: usize,
        /// Max-norm of the last Newton step.
        step: f64,
    },
    /// A user function or a derived quantity is NaN or infinite.
    #[error("non-finite {what} at t = {t}")]
    NonFinite {
        /// The quantity.
        what: &'static str,
        /// Time of the point.
        t: f64,
    },
}

/// `Ok` when a slice has the length the declared sizes imply.
pub(crate) fn check_len(what: &'static str, expected: usize, found: usize) -> Result<(), OcpError> {
    if expected == found {
        Ok(())
    } else {
        Err(OcpError::Dimension {
            what,
            expected,
            found,
        })
    }
}
