//! bvp-core: the problem trait and an adaptive-mesh collocation solver for
//! two-point boundary value problems with unknown parameters.

pub mod problem;

pub use problem::{BcJacobian, BvpFunctions, BvpProblem, Dims, Linearity, OdeJacobian};
