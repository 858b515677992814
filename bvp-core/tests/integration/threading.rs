//! The solver's passes give the same solution bit for bit on one thread
//! and on the pool: every point and interval is computed by the same
//! arithmetic wherever it runs, and no sum runs across them.

use bvp_core::{
    uniform_mesh, AutoDiff, BvpProblem, InitialGuess, Scheme, Solution, SolveError, SolverOptions,
    Threading,
};
use bvp_testset::{BoundaryLayer, Eigenvalue, Troesch};

/// Solves with every threading mode; all results must be identical.
fn solve_all_ways<P: BvpProblem>(
    problem: &P,
    lambda: f64,
    guess: &dyn Fn(f64, &mut [f64]),
    params: Vec<f64>,
    opts: &SolverOptions,
) -> Vec<Result<Solution, SolveError>> {
    [Threading::Sequential, Threading::Parallel, Threading::Auto]
        .into_iter()
        .map(|threading| {
            let opts = SolverOptions {
                threading,
                ..opts.clone()
            };
            let guess = InitialGuess::Function {
                mesh: uniform_mesh(0.0, 1.0, 10),
                y: guess,
                params: params.clone(),
            };
            bvp_core::solve(problem, lambda, guess, &opts)
        })
        .collect()
}

fn assert_identical(results: &[Result<Solution, SolveError>]) {
    let (first, rest) = results.split_first().expect("three modes");
    for other in rest {
        match (first, other) {
            (Ok(a), Ok(b)) => {
                assert_eq!(a.function.mesh, b.function.mesh);
                assert_eq!(a.function.y, b.function.y);
                assert_eq!(a.function.params, b.function.params);
                assert_eq!(a.interval_errors, b.interval_errors);
                assert_eq!(a.max_error, b.max_error);
                assert_eq!(a.stats.newton_iterations, b.stats.newton_iterations);
            }
            (Err(a), Err(b)) => {
                assert_eq!(a.to_string(), b.to_string());
                if let (
                    SolveError::MeshLimit { best: a, .. },
                    SolveError::MeshLimit { best: b, .. },
                ) = (a, b)
                {
                    assert_eq!(
                        (&a.function.mesh, &a.function.y),
                        (&b.function.mesh, &b.function.y)
                    );
                }
            }
            (a, b) => panic!("one mode solved, another failed: {a:?} vs {b:?}"),
        }
    }
}

/// y = (s, 1), a guess for the problems whose solution rises from 0 to 1.
fn ramp(s: f64, y: &mut [f64]) {
    y[0] = s;
    y[1] = 1.0;
}

#[test]
fn nonlinear_problems_are_solved_identically_in_every_mode() {
    let sine = |s: f64, y: &mut [f64]| {
        y[0] = (3.0 * s).sin() / 3.0;
        y[1] = (3.0 * s).cos();
    };
    for scheme in [Scheme::Order4, Scheme::Order6] {
        let opts = SolverOptions::with_tolerance(scheme, 1e-8);
        let cases = [
            solve_all_ways(&AutoDiff::new(Troesch), 5.0, &ramp, vec![], &opts),
            // An unknown parameter (the eigenvalue π²).
            solve_all_ways(&AutoDiff::new(Eigenvalue), 0.0, &sine, vec![9.0], &opts),
            // A thin layer: many mesh passes on large meshes.
            solve_all_ways(&AutoDiff::new(BoundaryLayer), 1e-3, &ramp, vec![], &opts),
        ];
        for results in &cases {
            assert!(results[0].is_ok());
            assert_identical(results);
        }
    }
}

#[test]
fn failures_are_reported_identically_in_every_mode() {
    // Too few intervals allowed for the layer: the same MeshLimit error,
    // with the same best solution, in every mode.
    let opts = SolverOptions {
        max_intervals: 40,
        ..SolverOptions::with_tolerance(Scheme::Order4, 1e-8)
    };
    let results = solve_all_ways(&AutoDiff::new(BoundaryLayer), 1e-4, &ramp, vec![], &opts);
    assert!(matches!(results[0], Err(SolveError::MeshLimit { .. })));
    assert_identical(&results);
}
