//! bvp-core: the problem trait and an adaptive-mesh Lobatto IIIA collocation
//! solver for two-point boundary value problems with unknown parameters.
//!
//! A problem y' = F(s, y, p, λ), G(y(a), y(b), p, λ) = 0 implements
//! [`BvpProblem`] (or is written once generically and wrapped in
//! [`AutoDiff`]); [`solve`] returns a [`Solution`] whose error estimate and
//! boundary residual meet the requested tolerances, or a [`SolveError`]
//! carrying what was computed.

pub mod ad;
mod autodiff;
mod check;
mod closures;
mod collocation;
mod dense;
mod determinant;
mod error;
mod error_estimate;
mod finite_diff;
mod guess;
mod hyperdual;
mod interpolant;
mod linear_solve;
mod linearization;
mod mesh_selection;
mod newton;
mod options;
mod piecewise;
mod problem;
pub mod quadrature;
mod residuals;
mod scheme;
mod second_derivative;
mod solution;
mod solver;
mod stats;
mod threading;

pub use autodiff::{AdFunctions, AutoDiff, Scalar};
pub use check::{check_jacobians, CheckPoint, JacobianEntry, JacobianReport};
pub use closures::{from_closures, ClosureFunctions, ClosureOutput};
pub use determinant::Determinant;
pub use error::{Evaluation, NewtonFailure, NewtonRecord, SolveError};
pub use finite_diff::FiniteDiff;
pub use guess::{uniform_mesh, InitialGuess};
pub use linearization::{linearize, CondensedLinearization};
/// The dual numbers that [`AdFunctions`] and [`Scalar`] are written with.
pub use num_dual;
pub use options::{ErrorControl, NewtonOptions, SolverOptions};
pub use piecewise::{InvalidFunction, PiecewisePolynomial};
pub use problem::{
    ode_directional_by_jacobians, ode_ds_central_difference, BcJacobian, Block, BvpFunctions,
    BvpProblem, Dims, Evaluated, Linearity, OdeDirection, OdeJacobian, PointError, Points,
    ProblemError,
};
pub use residuals::{residuals, Residuals};
pub use scheme::Scheme;
pub use second_derivative::node_second_derivatives;
pub use solution::{Solution, Verification};
pub use solver::{solve, Solver};
pub use stats::{work_totals, MeshRecord, SolveStats, WorkTotals};
pub use threading::{Threading, AUTO_MIN_PASS};
