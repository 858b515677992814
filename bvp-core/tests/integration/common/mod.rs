// Each integration-test binary uses its own subset of these helpers.
#![allow(dead_code)]

//! Shared helpers of the bvp-core integration tests.

use bvp_core::{
    uniform_mesh, BvpProblem, InitialGuess, Scheme, Solution, SolveError, SolverOptions,
};

/// Solves from a constant guess on a uniform mesh of `intervals`.
pub fn solve_from_constant<P: BvpProblem>(
    problem: &P,
    lambda: f64,
    constant: &[f64],
    params: Vec<f64>,
    intervals: usize,
    opts: &SolverOptions,
) -> Result<Solution, SolveError> {
    let (a, b) = problem.interval();
    let c = constant.to_vec();
    let guess = move |_s: f64, y: &mut [f64]| y.copy_from_slice(&c);
    bvp_core::solve(
        problem,
        lambda,
        InitialGuess::Function {
            mesh: uniform_mesh(a, b, intervals),
            y: &guess,
            params,
        },
        opts,
    )
}

/// Both schemes.
pub const SCHEMES: [Scheme; 2] = [Scheme::Order4, Scheme::Order6];

/// Max over a fine grid of |y_0(s) − exact(s)|.
pub fn max_error(sol: &Solution, exact: impl Fn(f64) -> f64, points: usize) -> f64 {
    let (a, b) = sol.interval();
    (0..=points)
        .map(|i| {
            let s = a + (b - a) * i as f64 / points as f64;
            (sol.eval(s)[0] - exact(s)).abs()
        })
        .fold(0.0, f64::max)
}
