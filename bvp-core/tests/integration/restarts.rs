//! Restarts after a Newton failure (COLNEW's strategy): Troesch's problem
//! at μ = 10 from the naive guess y = s on 10 intervals, where the coarse
//! mesh's discrete solution is spurious and Newton from it fails on the
//! refined mesh.

use bvp_core::{uniform_mesh, AutoDiff, InitialGuess, Scheme, SolveError, SolverOptions};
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
