//! bvp-core: the problem trait and an adaptive-mesh Lobatto IIIA collocation
//! solver for two-point boundary value problems with unknown parameters.
//!
//! A problem y' = F(s, y, p, λ), G(y(a), y(b), p, λ) = 0 implements
//! [`BvpProblem`] (or is written once generically and wrapped in
//! [`AutoDiff`]); [`solve`] returns a [`Solution`] whose error estimate and
//! boundary residual meet the requested tolerances, or a [`SolveError`]
//! carrying what was computed.

pub mod autodiff;
mod check;
mod collocation;
mod dense;
mod determinant;
pub mod error;
mod error_estimate;
mod finite_diff;
mod guess;
mod interpolant;
mod linear_solve;
mod mesh_selection;
mod newton;
pub mod options;
mod piecewise;
pub mod problem;
pub mod quadrature;
mod residuals;
pub mod scheme;
pub mod solution;
mod solver;
pub mod stats;
pub mod threading;

pub use autodiff::{AdFunctions, AutoDiff, Scalar};
pub use check::{check_jacobians, CheckPoint, JacobianEntry, JacobianReport};
pub use determinant::Determinant;
pub use error::{Evaluation, NewtonFailure, NewtonRecord, SolveError};
pub use finite_diff::FiniteDiff;
pub use guess::{uniform_mesh, InitialGuess};
/// The dual numbers that [`AdFunctions`] and [`Scalar`] are written with.
pub use num_dual;
pub use options::{ErrorControl, NewtonOptions, SolverOptions};
pub use piecewise::{InvalidFunction, PiecewisePolynomial};
pub use problem::{
    BcJacobian, Block, BvpFunctions, BvpProblem, Dims, Evaluated, Linearity, OdeJacobian,
    ProblemError,
};
pub use residuals::{residuals, Residuals};
pub use scheme::Scheme;
pub use solution::Solution;
pub use solver::{solve, Solver};
pub use stats::{work_totals, MeshRecord, SolveStats, WorkTotals};
pub use threading::Threading;
