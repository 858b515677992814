//! Why a periodic-orbit computation failed.

use bvp_core::ProblemError;
use faer::c64;
use thiserror::Error;

/// The errors of the periodic-orbit layer.
#[derive(Debug, Error)]
pub enum PeriodicError {
    /// An orbit or guess handed in is malformed.
    #[error("invalid orbit: {0}")]
    InvalidOrbit(String),
    /// The collocation solver failed.
    #[error(transparent)]
    Solve(#[from] bvp_core::SolveError),
    /// The continuation failed.
    #[error(transparent)]
    Continuation(#[from] continuation::ContinuationError),
    /// The vector field failed at a point.
    #[error("the vector field failed at x = {x:?}, λ = {lambda}: {source}")]
    Field {
        /// The point.
        x: Vec<f64>,
        /// λ.
        lambda: f64,
        /// The field's error.
        #[source]
        source: ProblemError,
    },
    /// The eigenvalues of an equilibrium's Jacobian could not be computed.
    #[error("eigenvalues: {0}")]
    Eigenvalues(String),
    /// The Hopf normal form could not be computed.
    #[error(transparent)]
    NormalForm(#[from] NormalFormError),
    /// The monodromy matrix could not be formed or its eigenvalues
    /// computed.
    #[error("Floquet multipliers: {0}")]
    Floquet(String),
}

/// Why the normal form could not be computed.
#[derive(Debug, Error)]
pub enum NormalFormError {
    /// x0 does not have the field's dimension.
    #[error("x0 has {found} components, the field has dimension {expected}")]
    WrongDimension {
        /// The field's dimension n.
        expected: usize,
        /// The length of x0.
        found: usize,
    },
    /// An input, the field's value or a derivative is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// What was not finite.
        what: &'static str,
    },
    /// f(x0, λ0) is not zero within the tolerance.
    #[error("not an equilibrium: ‖f(x0, λ0)‖∞ = {residual:e} exceeds {tolerance:e}")]
    NotAnEquilibrium {
        /// ‖f(x0, λ0)‖∞.
        residual: f64,
        /// The accepted residual at this point.
        tolerance: f64,
    },
    /// A has no pair of complex eigenvalues.
    #[error("the Jacobian has no pair of complex eigenvalues")]
    NoComplexPair,
    /// The complex pair nearest the imaginary axis is not on it.
    #[error(
        "the complex eigenvalue nearest the imaginary axis, {eigenvalue}, is not on it \
         (|Re μ| above {tolerance:e} |μ|)"
    )]
    NotOnImaginaryAxis {
        /// That eigenvalue μ (Im μ > 0).
        eigenvalue: c64,
        /// The accepted |Re μ| / |μ|.
        tolerance: f64,
    },
    /// A is singular: an eigenvalue is (near) zero.
    #[error("the Jacobian is singular (eigenvalue {eigenvalue})")]
    SingularJacobian {
        /// The eigenvalue near zero.
        eigenvalue: c64,
    },
    /// 2iω I − A is singular: an eigenvalue is (near) 2iω.
    #[error("2iω I − A is singular (eigenvalue {eigenvalue}, ω = {omega})")]
    Resonant {
        /// The eigenvalue near 2iω.
        eigenvalue: c64,
        /// ω.
        omega: f64,
    },
    /// Another eigenvalue is on the imaginary axis, or the pair is not
    /// simple.
    #[error("eigenvalue {eigenvalue} is on the imaginary axis besides the simple pair ±iω")]
    Degenerate {
        /// The offending eigenvalue.
        eigenvalue: c64,
    },
    /// The eigenvalue iteration did not converge.
    #[error("the eigendecomposition of the Jacobian did not converge")]
    Eigendecomposition,
    /// The vector field failed to evaluate.
    #[error("the vector field could not be evaluated")]
    Problem(#[source] ProblemError),
}
