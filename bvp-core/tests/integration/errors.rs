//! Bad input and impossible problems give their error variants.

use crate::common::solve_from_constant;
use bvp_core::{
    uniform_mesh, AdFunctions, AutoDiff, Dims, Evaluated, Evaluation, InitialGuess, Scalar, Scheme,
    SolveError, SolverOptions,
};
use bvp_testset::Bratu;

/// F is NaN for s > 0.5.
struct NanAfterHalf;

impl AdFunctions for NanAfterHalf {
    fn dims(&self) -> Dims {
        Dims { n: 1, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, s: D, y: &[D], _p: &[D], _l: D, f: &mut [D]) -> Evaluated {
        f[0] = if s.re() > 0.5 {
            D::from(f64::NAN)
        } else {
            y[0]
        };
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], _yb: &[D], _p: &[D], _l: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0] - 1.0;
        Ok(())
    }
}

#[test]
fn nan_from_f_is_reported_with_point() {
    let opts = SolverOptions::default();
    match solve_from_constant(&AutoDiff::new(NanAfterHalf), 0.0, &[1.0], vec![], 4, &opts) {
        Err(SolveError::NonFinite {
            evaluation: Evaluation::Ode,
            s,
            component: 0,
        }) => assert!(s > 0.5),
        other => panic!("expected NonFinite, got {other:?}"),
    }
}

#[test]
fn bratu_beyond_the_fold_has_no_solution() {
    // λ = 4 exceeds the fold λ_c ≈ 3.5138: no solution exists.
    let opts = SolverOptions::with_tolerance(Scheme::Order4, 1e-6);
    match solve_from_constant(&AutoDiff::new(Bratu), 4.0, &[0.0, 0.0], vec![], 10, &opts) {
        Err(SolveError::NewtonFailed { history, .. }) => assert!(!history.is_empty()),
        Err(SolveError::SingularJacobian { .. }) => {}
        other => panic!("expected a Newton failure, got {other:?}"),
    }
}

/// y'' + π² y = 0, y(0) = 0, y(1) = 0, y'(0) = 1 is solvable, but with the
/// conditions y(0) = 0, y(1) = 1 the linear problem is singular.
struct Resonant;

impl AdFunctions for Resonant {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, _s: D, y: &[D], _p: &[D], _l: D, f: &mut [D]) -> Evaluated {
        f[0] = y[1];
        f[1] = -y[0] * std::f64::consts::PI.powi(2);
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _l: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0];
        g[1] = yb[0] - 1.0;
        Ok(())
    }
}

#[test]
fn resonant_problem_fails_cleanly() {
    let opts = SolverOptions::with_tolerance(Scheme::Order4, 1e-6);
    let result = solve_from_constant(
        &AutoDiff::new(Resonant),
        0.0,
        &[0.0, 0.0],
        vec![],
        20,
        &opts,
    );
    assert!(
        result.is_err(),
        "a singular BVP must not be reported as solved: {:?}",
        result.map(|s| s.function.y[1])
    );
}

#[test]
fn wrong_dimensions_are_rejected() {
    let opts = SolverOptions::default();
    let problem = AutoDiff::new(Bratu);
    let table = InitialGuess::Table {
        mesh: uniform_mesh(0.0, 1.0, 4),
        y: vec![0.0; 7],
        params: vec![],
    };
    assert!(matches!(
        bvp_core::solve(&problem, 1.0, table, &opts),
        Err(SolveError::DimensionMismatch { .. })
    ));
    let params = InitialGuess::Table {
        mesh: uniform_mesh(0.0, 1.0, 4),
        y: vec![0.0; 10],
        params: vec![1.0],
    };
    assert!(matches!(
        bvp_core::solve(&problem, 1.0, params, &opts),
        Err(SolveError::DimensionMismatch { .. })
    ));
}

#[test]
fn invalid_mesh_and_options_are_rejected() {
    let problem = AutoDiff::new(Bratu);
    let bad_mesh = InitialGuess::Table {
        mesh: vec![0.0, 0.5, 0.4, 1.0],
        y: vec![0.0; 8],
        params: vec![],
    };
    assert!(matches!(
        bvp_core::solve(&problem, 1.0, bad_mesh, &SolverOptions::default()),
        Err(SolveError::InvalidMesh(_))
    ));
    let short = InitialGuess::Table {
        mesh: vec![0.0, 0.5],
        y: vec![0.0; 4],
        params: vec![],
    };
    assert!(matches!(
        bvp_core::solve(&problem, 1.0, short, &SolverOptions::default()),
        Err(SolveError::InvalidMesh(_))
    ));
    let opts = SolverOptions {
        rtol: -1.0,
        ..SolverOptions::default()
    };
    let guess = InitialGuess::Table {
        mesh: uniform_mesh(0.0, 1.0, 2),
        y: vec![0.0; 6],
        params: vec![],
    };
    assert!(matches!(
        bvp_core::solve(&problem, 1.0, guess, &opts),
        Err(SolveError::InvalidOption { name: "rtol", .. })
    ));
}

#[test]
fn mesh_limit_returns_best_solution() {
    let opts = SolverOptions {
        max_intervals: 12,
        ..SolverOptions::with_tolerance(Scheme::Order4, 1e-10)
    };
    match solve_from_constant(&AutoDiff::new(Bratu), 1.0, &[0.0, 0.0], vec![], 10, &opts) {
        Err(e @ SolveError::MeshLimit { .. }) => {
            let best = e
                .partial_solution()
                .map(|s| s.function.y[1])
                .unwrap_or(f64::NAN);
            assert!(
                (best - Bratu::slope_at_zero(1.0, true)).abs() < 1e-4,
                "best u'(0) = {best}"
            );
        }
        other => panic!("expected MeshLimit, got {other:?}"),
    }
}

#[test]
fn a_pass_limit_says_so_with_the_mesh_it_stopped_on() {
    let opts = SolverOptions {
        max_mesh_passes: 1,
        ..SolverOptions::with_tolerance(Scheme::Order4, 1e-10)
    };
    match solve_from_constant(&AutoDiff::new(Bratu), 1.0, &[0.0, 0.0], vec![], 10, &opts) {
        Err(e @ SolveError::PassLimit { .. }) => {
            let text = e.to_string();
            assert!(text.contains("1 mesh passes"), "{text}");
            assert!(text.contains("10 intervals"), "{text}");
            assert!(!text.contains("50000"), "{text}");
            assert!(e.partial_solution().is_some_and(|s| s.max_error > 1.0));
        }
        other => panic!("expected PassLimit, got {other:?}"),
    }
}

#[test]
fn a_newton_failure_is_reported_on_one_short_line() {
    // Bratu beyond its fold diverges; the truncation of long histories is
    // tested next to the message (`residual_summary`).
    let opts = SolverOptions {
        newton: bvp_core::NewtonOptions {
            max_iterations: 200,
            max_jacobians: 200,
            ..Default::default()
        },
        ..SolverOptions::with_tolerance(Scheme::Order4, 1e-6)
    };
    match solve_from_constant(&AutoDiff::new(Bratu), 5.0, &[0.0, 0.0], vec![], 10, &opts) {
        Err(e @ SolveError::NewtonFailed { .. }) => {
            let text = e.to_string();
            assert!(text.len() < 400, "{} characters: {text}", text.len());
            assert!(!text.contains('\n'));
        }
        other => panic!("expected a Newton failure, got {other:?}"),
    }
}

/// y' = p, y(0) = 0, p² = 1: at p = 0 the second condition is stationary.
struct SquareParameter;

impl AdFunctions for SquareParameter {
    fn dims(&self) -> Dims {
        Dims { n: 1, n_params: 1 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, _s: D, _y: &[D], p: &[D], _l: D, f: &mut [D]) -> Evaluated {
        f[0] = p[0];
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], _yb: &[D], p: &[D], _l: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0];
        g[1] = p[0] * p[0] - 1.0;
        Ok(())
    }
}

#[test]
fn a_stationary_boundary_condition_is_named_in_the_singular_error() {
    let opts = SolverOptions::default();
    let problem = AutoDiff::new(SquareParameter);
    match solve_from_constant(&problem, 0.0, &[0.0], vec![0.0], 4, &opts) {
        Err(SolveError::SingularJacobian { detail, .. }) => {
            assert!(detail.contains("boundary conditions [1]"), "{detail}")
        }
        other => panic!("expected a singular Newton matrix, got {other:?}"),
    }
    // Away from the stationary guess the same problem solves, p = 1.
    let sol = solve_from_constant(&problem, 0.0, &[0.0], vec![0.5], 4, &opts)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!((sol.function.params[0] - 1.0).abs() < 1e-12);
}

#[test]
fn a_malformed_solution_guess_is_refused_with_the_array_named() {
    let opts = SolverOptions::with_tolerance(Scheme::Order4, 1e-6);
    let problem = AutoDiff::new(Bratu);
    let good = solve_from_constant(&problem, 1.0, &[0.0, 0.0], vec![], 10, &opts)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut short = good.clone();
    short.function.y.pop();
    let mut one_node = good.clone();
    one_node.function.mesh.truncate(1);
    let mut nan_mesh = good;
    nan_mesh.function.mesh[3] = f64::NAN;
    for (what, guess) in [
        ("y", short),
        ("2 nodes", one_node),
        ("mesh nodes 2", nan_mesh),
    ] {
        match bvp_core::solve(&problem, 1.0, InitialGuess::Solution(&guess), &opts) {
            Err(e @ SolveError::InvalidSolution(_)) => {
                assert!(e.to_string().contains(what), "{what}: {e}")
            }
            other => panic!("{what}: expected InvalidSolution, got {other:?}"),
        }
    }
}
