#![allow(dead_code)]
//! Test problems shared by the integration tests.

use bvp_core::{
    uniform_mesh, AutoDiff, BvpProblem, InitialGuess, Scheme, Solution, SolveError, SolverOptions,
};
use bvp_testset::Bratu;

pub fn bratu() -> AutoDiff<Bratu> {
    AutoDiff::new(Bratu)
}

pub fn options(scheme: Scheme) -> SolverOptions {
    SolverOptions::with_tolerance(scheme, 1e-8)
}

/// atol + rtol·|value| of [`options`]: what the mesh-halving estimate
/// holds a constant of a verified solution to, such as a located fold's λ.
pub fn verified_tolerance(value: f64) -> f64 {
    let o = options(Scheme::Order6);
    o.atol + o.rtol * value.abs()
}

/// A solve of `problem` on [0, 1] at `lambda` from the guess `y` on 10
/// uniform intervals, so that the solver chooses the mesh.
pub fn solve_from_ten_intervals(
    problem: &dyn BvpProblem,
    lambda: f64,
    y: &dyn Fn(f64, &mut [f64]),
    options: &SolverOptions,
) -> Result<Solution, SolveError> {
    bvp_core::solve(
        problem,
        lambda,
        InitialGuess::Function {
            mesh: uniform_mesh(0.0, 1.0, 10),
            y,
            params: vec![],
        },
        options,
    )
}

/// The trivial solution u = 0 at λ = 0.
pub fn bratu_start(scheme: Scheme) -> Solution {
    let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
    solve_from_ten_intervals(&bratu(), 0.0, &zero, &options(scheme))
        .expect("the trivial Bratu solution")
}

/// The branch of a run that must have started and ended as configured.
pub fn completed(
    result: Result<continuation::ContinuationResult, continuation::ContinuationError>,
) -> continuation::Branch {
    match result {
        Ok(r) if r.stop.is_success() => r.branch,
        Ok(r) => panic!("the run stopped early: {}", r.stop),
        Err(e) => panic!("the run did not start: {e}"),
    }
}

/// Algorithm 2 with the schedule `schedule` and first direction `d`.
pub fn sweep(schedule: Vec<f64>, d: continuation::Direction) -> continuation::Algorithm {
    continuation::Algorithm::Sweep(continuation::SweepOptions::new(schedule).with_direction(d))
}

/// Algorithm 1 with `steps` steps and the paper's other defaults.
pub fn predictor_corrector(steps: usize) -> continuation::Algorithm {
    continuation::Algorithm::PredictorCorrector(continuation::PredictorCorrectorOptions {
        max_steps: steps,
        ..continuation::PredictorCorrectorOptions::default()
    })
}
