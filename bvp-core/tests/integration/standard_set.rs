//! The standard set: published or exact values, at the paper's tolerances.

use crate::common::{max_error, solve_from_constant, SCHEMES};
use bvp_core::{AutoDiff, Scheme, Solution, SolverOptions};
use bvp_testset::{BoundaryLayer, Bratu, Eigenvalue, Periodic, Troesch, TROESCH_SLOPE_MU5};

#[test]
fn bratu_lower_branch_matches_closed_form() {
    let exact = Bratu::slope_at_zero(1.0, true);
    // The published value u'(0) ≈ 0.5493528 agrees with the closed form.
    assert!((exact - 0.5493528).abs() < 1e-7);
    for scheme in SCHEMES {
        for rtol in [1e-6, 1e-8] {
            let opts = SolverOptions::with_tolerance(scheme, rtol);
            let sol = match solve_from_constant(
                &AutoDiff::new(Bratu),
                1.0,
                &[0.0, 0.0],
                vec![],
                10,
                &opts,
            ) {
                Ok(s) => s,
                Err(e) => panic!("{scheme:?} {rtol}: {e}"),
            };
            let err = (sol.function.y[1] - exact).abs() / exact;
            assert!(
                err < 10.0 * rtol,
                "{scheme:?} rtol {rtol}: u'(0) = {} error {err:.2e}",
                sol.function.y[1]
            );
            let true_err = max_error(&sol, |x| Bratu::exact(1.0, true, x)[0], 200);
            assert!(
                true_err < 10.0 * rtol * 0.14 + 10.0 * opts.atol,
                "{scheme:?} rtol {rtol}: max |u − u*| = {true_err:.2e}"
            );
        }
    }
}

#[test]
fn troesch_matches_published_slope() {
    for scheme in SCHEMES {
        let opts = SolverOptions::with_tolerance(scheme, 1e-8);
        let sol =
            match solve_from_constant(&AutoDiff::new(Troesch), 5.0, &[0.5, 0.0], vec![], 20, &opts)
            {
                Ok(s) => s,
                Err(e) => panic!("{scheme:?}: {e}"),
            };
        let rel = (sol.function.y[1] - TROESCH_SLOPE_MU5).abs() / TROESCH_SLOPE_MU5;
        // The published value has 10 significant digits.
        assert!(
            rel < 1e-7,
            "{scheme:?}: y'(0) = {:.10e}, relative error {rel:.2e}",
            sol.function.y[1]
        );
    }
}

/// The boundary layer solved from zero on 10 intervals, with its largest
/// error against the exact solution.
fn layer_solution(scheme: Scheme, eps: f64, rtol: f64) -> (Solution, f64) {
    let opts = SolverOptions::with_tolerance(scheme, rtol);
    let problem = AutoDiff::new(BoundaryLayer);
    let sol = match solve_from_constant(&problem, eps, &[0.0, 0.0], vec![], 10, &opts) {
        Ok(s) => s,
        Err(e) => panic!("{scheme:?} eps {eps} rtol {rtol}: {e}"),
    };
    let err = max_error(&sol, |s| BoundaryLayer::exact(eps, s), 20_000);
    (sol, err)
}

#[test]
fn boundary_layer_concentrates_mesh_in_layer() {
    for scheme in SCHEMES {
        for eps in [1e-3, 1e-4] {
            let (sol, err) = layer_solution(scheme, eps, 1e-6);
            assert!(err < 1e-5, "{scheme:?} eps {eps}: max error {err:.2e}");
            // Node density in the layer [0, 10ε] against the smooth half
            // [0.5, 1], where y is constant to within e^{-500}.
            let layer = 10.0 * eps;
            let in_layer = sol.function.mesh.iter().filter(|s| **s <= layer).count() as f64;
            let far = sol.function.mesh.iter().filter(|s| **s >= 0.5).count() as f64;
            let ratio = (in_layer / layer) / (far / 0.5);
            eprintln!("{scheme:?} eps {eps}: {in_layer} nodes in [0, 10ε], {far} in [0.5, 1], density ratio {ratio:.0}");
            assert!(
                ratio > 20.0,
                "{scheme:?} eps {eps}: density ratio {ratio:.1} ({in_layer} in the layer, {far} in [0.5, 1], of {})",
                sol.function.mesh.len()
            );
        }
    }
}

/// On coarse meshes the ε = 1e-4 layer's stiff mode is unresolved and its
/// pollution makes the indicators flat. The mesh sequence must still find
/// the layer instead of refining everywhere: no mesh reaches a quarter of
/// the 1/ε intervals that a uniform mesh resolving the layer at h = ε
/// would have (equidistributing the flat indicators went through 3 000 to
/// 6 000 intervals).
#[test]
fn boundary_layer_is_found_without_refining_everywhere() {
    let eps = 1e-4;
    for scheme in SCHEMES {
        for rtol in [1e-6, 1e-8] {
            let (sol, err) = layer_solution(scheme, eps, rtol);
            let sizes: Vec<usize> = sol.stats.mesh_history.iter().map(|m| m.intervals).collect();
            let largest = sizes.iter().copied().max().unwrap_or(0);
            assert!(
                (largest as f64) < 0.25 / eps,
                "{scheme:?} rtol {rtol}: meshes {sizes:?}"
            );
            assert!(
                err < 10.0 * rtol,
                "{scheme:?} rtol {rtol}: max error {err:.2e}, meshes {sizes:?}"
            );
        }
    }
}

/// After its answer is verified, a solve may try a coarser mesh. When that
/// mesh has an interval far from asymptotic (here above 10⁶ times the
/// tolerance), the indicators that proposed it did not extrapolate, and the
/// solve returns the verified answer instead of refining the coarse mesh
/// back through several passes.
#[test]
fn a_coarsening_attempt_far_from_asymptotic_is_abandoned() {
    let eps = 1e-4;
    let mut abandoned = 0;
    for scheme in SCHEMES {
        for rtol in [1e-6, 1e-8] {
            let (sol, err) = layer_solution(scheme, eps, rtol);
            let records = &sol.stats.mesh_history;
            let sizes: Vec<usize> = records.iter().map(|m| m.intervals).collect();
            let Some(first) = records.iter().position(|m| m.accepted) else {
                panic!("{scheme:?} rtol {rtol}: no verified mesh in {sizes:?}");
            };
            for (k, m) in records.iter().enumerate().skip(first + 1) {
                if m.max_local_error.is_some_and(|e| e > 1e6) {
                    assert_eq!(
                        k + 1,
                        records.len(),
                        "{scheme:?} rtol {rtol}: refined on from a coarsened mesh far from asymptotic, meshes {sizes:?}"
                    );
                    abandoned += 1;
                }
            }
            assert!(
                err < 10.0 * rtol,
                "{scheme:?} rtol {rtol}: max error {err:.2e}, meshes {sizes:?}"
            );
        }
    }
    assert!(
        abandoned > 0,
        "no coarsening attempt was far from asymptotic"
    );
}

#[test]
fn eigenvalue_is_found_as_unknown_parameter() {
    let pi = std::f64::consts::PI;
    for scheme in SCHEMES {
        let opts = SolverOptions::with_tolerance(scheme, 1e-8);
        let (a, b) = (0.0, 1.0);
        let guess = |s: f64, y: &mut [f64]| {
            y[0] = s * (1.0 - s);
            y[1] = 1.0 - 2.0 * s;
        };
        let sol = bvp_core::solve(
            &AutoDiff::new(Eigenvalue),
            0.0,
            bvp_core::InitialGuess::Function {
                mesh: bvp_core::uniform_mesh(a, b, 10),
                y: &guess,
                params: vec![8.0],
            },
            &opts,
        );
        let sol = match sol {
            Ok(s) => s,
            Err(e) => panic!("{scheme:?}: {e}"),
        };
        assert!(
            (sol.function.params[0] - pi * pi).abs() < 1e-7 * pi * pi,
            "{scheme:?}: p = {}",
            sol.function.params[0]
        );
        let err = max_error(&sol, |s| (pi * s).sin() / pi, 500);
        assert!(err < 1e-8, "{scheme:?}: max error {err:.2e}");
    }
}

/// The verification's estimate of the eigenvalue's error is the error
/// itself to within 25 %, at tolerances where that error lies far
/// above rounding, and a residual-controlled solve carries none.
#[test]
fn the_eigenvalues_error_is_estimated() {
    let pi2 = std::f64::consts::PI.powi(2);
    for scheme in SCHEMES {
        for tol in [1e-3, 1e-4, 1e-5] {
            let guess = |s: f64, y: &mut [f64]| {
                y[0] = s * (1.0 - s);
                y[1] = 1.0 - 2.0 * s;
            };
            let solve = |opts: &SolverOptions| {
                bvp_core::solve(
                    &AutoDiff::new(Eigenvalue),
                    0.0,
                    bvp_core::InitialGuess::Function {
                        mesh: bvp_core::uniform_mesh(0.0, 1.0, 4),
                        y: &guess,
                        params: vec![8.0],
                    },
                    opts,
                )
                .unwrap_or_else(|e| panic!("{scheme:?} {tol}: {e}"))
            };
            let sol = solve(&SolverOptions::with_tolerance(scheme, tol));
            let error = (sol.function.params[0] - pi2).abs();
            let estimate = sol.parameter_errors.first().copied().unwrap_or(f64::NAN);
            eprintln!(
                "{scheme:?} {tol:e}: {} intervals, error {error:.3e}, estimate {estimate:.3e}",
                sol.n_intervals()
            );
            assert!(
                error > 1e3 * f64::EPSILON * pi2,
                "{scheme:?} {tol}: {error:e}"
            );
            assert!(
                estimate > 0.8 * error && estimate < 1.25 * error,
                "{scheme:?} {tol}: error {error:e}, estimate {estimate:e}"
            );
            let residual = solve(&SolverOptions {
                error_control: bvp_core::ErrorControl::Residual,
                ..SolverOptions::with_tolerance(scheme, tol)
            });
            assert!(residual.parameter_errors.is_empty(), "{scheme:?} {tol}");
        }
    }
}

#[test]
fn periodic_non_separated_conditions() {
    for scheme in SCHEMES {
        let opts = SolverOptions::with_tolerance(scheme, 1e-8);
        let sol = match solve_from_constant(
            &AutoDiff::new(Periodic),
            0.0,
            &[0.0, 0.0],
            vec![],
            16,
            &opts,
        ) {
            Ok(s) => s,
            Err(e) => panic!("{scheme:?}: {e}"),
        };
        let err = max_error(&sol, f64::sin, 1000);
        assert!(err < 1e-7, "{scheme:?}: max error {err:.2e}");
    }
}

/// A failed verification leaves a solution on twice the intervals, solved
/// already. When verifying that one costs a tenth less than a pass on the
/// newly placed mesh and its verification (and its indicators pass the
/// test every verification is held to), it is verified next, on its mesh
/// doubled. The periodic case's order-4 solves at 1e-8 do so; every answer
/// meets the tolerance against the exact solution.
#[test]
fn a_failed_verification_hands_on_its_fine_solution_when_that_saves_work() {
    let mut handed_on = 0;
    for (intervals, rtol) in [(20, 1e-8), (20, 1e-6), (16, 1e-8)] {
        for scheme in SCHEMES {
            let opts = SolverOptions::with_tolerance(scheme, rtol);
            let sol = match solve_from_constant(
                &AutoDiff::new(Periodic),
                0.0,
                &[0.0, 0.0],
                vec![],
                intervals,
                &opts,
            ) {
                Ok(s) => s,
                Err(e) => panic!("{scheme:?} rtol {rtol}: {e}"),
            };
            let records = &sol.stats.mesh_history;
            let sizes: Vec<usize> = records.iter().map(|m| m.intervals).collect();
            for (k, m) in records.iter().enumerate() {
                let failed = m.max_error.is_some_and(|e| e > 1.0);
                if let Some(next) = records.get(k + 1) {
                    if failed && next.intervals == 2 * m.intervals {
                        assert!(next.max_error.is_some(), "{sizes:?}: not a verification");
                        handed_on += 1;
                    }
                }
            }
            let err = max_error(&sol, f64::sin, 1000);
            assert!(
                err < 10.0 * rtol,
                "{scheme:?} rtol {rtol}: max error {err:.2e}, meshes {sizes:?}"
            );
        }
    }
    assert!(
        handed_on > 0,
        "no failed verification handed on its fine solution"
    );
}

/// A fine solution above `max_intervals` is not handed on: verifying it
/// would solve on more than twice the cap, which no verification does. The
/// periodic case at order 4 and 1e-8 hands on 204 intervals when free to.
#[test]
fn a_fine_solution_above_the_mesh_cap_is_not_handed_on() {
    let max_intervals = 160;
    let opts = SolverOptions {
        max_intervals,
        ..SolverOptions::with_tolerance(Scheme::Order4, 1e-8)
    };
    let result = solve_from_constant(
        &AutoDiff::new(Periodic),
        0.0,
        &[0.0, 0.0],
        vec![],
        20,
        &opts,
    );
    let stats = match &result {
        Ok(sol) => &sol.stats,
        Err(bvp_core::SolveError::MeshLimit { best, .. }) => &best.stats,
        Err(e) => panic!("{e}"),
    };
    let sizes: Vec<usize> = stats.mesh_history.iter().map(|m| m.intervals).collect();
    assert!(
        sizes.iter().all(|&n| n <= 2 * max_intervals),
        "meshes {sizes:?} against the cap {max_intervals}"
    );
}

/// The reported (mesh-halving) error estimate tracks the true nodal error
/// of accepted solutions and the true error meets the tolerance.
#[test]
fn global_error_estimate_tracks_true_error() {
    for scheme in SCHEMES {
        for rtol in [1e-6, 1e-9] {
            let opts = SolverOptions::with_tolerance(scheme, rtol);
            let sol = match solve_from_constant(
                &AutoDiff::new(Bratu),
                1.0,
                &[0.0, 0.0],
                vec![],
                8,
                &opts,
            ) {
                Ok(s) => s,
                Err(e) => panic!("{scheme:?}: {e}"),
            };
            // The estimate covers the nodes and the interpolant at the
            // interval midpoints.
            let points: Vec<f64> = sol
                .function
                .mesh
                .windows(2)
                .flat_map(|w| [w[0], 0.5 * (w[0] + w[1])])
                .chain(std::iter::once(1.0))
                .collect();
            let true_scaled = points
                .iter()
                .flat_map(|s| {
                    let exact = Bratu::exact(1.0, true, *s);
                    let y = sol.eval(*s);
                    (0..2).map(move |i| {
                        (y[i] - exact[i]).abs() / (opts.atol + opts.rtol * exact[i].abs())
                    })
                })
                .fold(0.0, f64::max);
            assert!(
                true_scaled <= 1.0,
                "{scheme:?} rtol {rtol}: true scaled error {true_scaled:.3e}"
            );
            let ratio = sol.max_error / true_scaled;
            assert!(
                (0.1..10.0).contains(&ratio),
                "{scheme:?} rtol {rtol}: estimate {:.3e}, true {true_scaled:.3e}",
                sol.max_error
            );
        }
    }
}

#[test]
fn solutions_serialize_round_trip() {
    let opts = SolverOptions::with_tolerance(Scheme::Order6, 1e-6);
    let sol = match solve_from_constant(&AutoDiff::new(Bratu), 1.0, &[0.0, 0.0], vec![], 10, &opts)
    {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    let json = serde_json::to_string(&sol).unwrap_or_default();
    let back: bvp_core::Solution = match serde_json::from_str(&json) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    for s in [0.0, 0.123, 0.5, 0.97] {
        assert_eq!(sol.eval(s), back.eval(s));
    }
    assert_eq!(back.stats.newton_iterations, sol.stats.newton_iterations);
}
