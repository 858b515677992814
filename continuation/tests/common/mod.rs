#![allow(dead_code)]
//! Test problems shared by the integration tests.

use bvp_core::{uniform_mesh, AutoDiff, InitialGuess, Scheme, Solution, SolverOptions};
use bvp_testset::Bratu;

pub fn bratu() -> AutoDiff<Bratu> {
    AutoDiff::new(Bratu)
}

pub fn options(scheme: Scheme) -> SolverOptions {
    SolverOptions::with_tolerance(scheme, 1e-8)
}

/// The trivial solution u = 0 at λ = 0.
pub fn bratu_start(scheme: Scheme) -> Solution {
    let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
    let mut solver = bvp_core::Solver::new(options(scheme));
    solver
        .solve(
            &bratu(),
            0.0,
            InitialGuess::Function {
                mesh: uniform_mesh(0.0, 1.0, 10),
                y: &zero,
                params: vec![],
            },
        )
        .expect("the trivial Bratu solution")
}
