//! Restarts after a Newton failure (COLNEW's strategy): Troesch's problem
//! at μ = 10 from the naive guess y = s on 10 intervals, where the coarse
//! mesh's discrete solution is spurious and Newton from it fails on the
//! refined mesh.

use bvp_core::{
    uniform_mesh, AutoDiff, ErrorControl, InitialGuess, NewtonFailure, Scheme, SolveError,
    SolverOptions,
};
use bvp_testset::Troesch;

/// y'(0) of Troesch's problem at μ = 10 as the Troesch-problem literature
/// reports it (invariant imbedding and multiple shooting), to eight digits.
const SLOPE_MU10: f64 = 3.583_377_8e-4;

fn from_line(options: &SolverOptions) -> Result<bvp_core::Solution, SolveError> {
    let line = |s: f64, y: &mut [f64]| {
        y[0] = s;
        y[1] = 1.0;
    };
    bvp_core::solve(
        &AutoDiff::new(Troesch),
        10.0,
        InitialGuess::Function {
            mesh: uniform_mesh(0.0, 1.0, 10),
            y: &line,
            params: vec![],
        },
        options,
    )
}

#[test]
fn troesch_mu_10_from_the_line_on_10_intervals() {
    for scheme in [Scheme::Order4, Scheme::Order6] {
        let options = SolverOptions::with_tolerance(scheme, 1e-8);
        let sol = from_line(&options).unwrap_or_else(|e| panic!("{scheme:?}: {e}"));
        let slope = sol.node(0)[1];
        assert!(
            (slope - SLOPE_MU10).abs() < 1e-7 * SLOPE_MU10 + 5e-15,
            "{scheme:?}: y'(0) = {slope:e}"
        );
        // The first mesh converged to a spurious discrete solution, the
        // refined one failed, and the restart from the guess on twice the
        // intervals went through.
        let first = sol.stats.mesh_history.first().map(|m| m.intervals);
        assert_eq!(first, Some(10), "{:?}", sol.stats.mesh_history);
        assert!(sol.stats.mesh_history.iter().any(|m| m.intervals == 20));
        let without = SolverOptions {
            restarts: 0,
            ..options
        };
        assert!(
            matches!(from_line(&without), Err(SolveError::NewtonFailed { .. })),
            "{scheme:?} without restarts"
        );
    }
}

/// `NewtonOptions::max_damped_steps` ends a crawl of damped steps: on the
/// 10 intervals alone, Newton from the line converges to the spurious
/// discrete solution through damped steps, and with a limit of 2 it stops
/// with a damped-step failure after at least those two steps, long before
/// the unlimited iteration converges.
#[test]
fn a_crawl_of_damped_newton_steps_stops_at_its_limit() {
    let options = SolverOptions {
        restarts: 0,
        adapt_mesh: false,
        error_control: ErrorControl::Unmeasured,
        ..SolverOptions::with_tolerance(Scheme::Order6, 1e-8)
    };
    let unlimited = from_line(&options).unwrap_or_else(|e| panic!("{e}"));
    assert!(unlimited.stats.newton_iterations > 2);
    let mut limited = options.clone();
    limited.newton.max_damped_steps = 2;
    match from_line(&limited) {
        Err(SolveError::NewtonFailed {
            reason: NewtonFailure::Damped,
            intervals: 10,
            iterations,
            ..
        }) => assert!(
            (2..unlimited.stats.newton_iterations).contains(&iterations),
            "stopped after {iterations} of {} iterations",
            unlimited.stats.newton_iterations
        ),
        other => panic!("expected a damped-step failure, got {other:?}"),
    }
}
