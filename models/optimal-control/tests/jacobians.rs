//! Every generated Jacobian (F_y, F_p, F_λ, ∂F/∂s, G_ya, G_yb, G_p, G_λ)
//! against central differences at random points.

mod common;

use common::{jacobian_errors, DoubleIntegrator, FreeFinalTime, KitchenSink, Quartic};
use optimal_control::{IndirectProblem, OptimalControlProblem};
use proptest::collection::vec;
use proptest::prelude::*;

/// Central differences with h = 1e-5 have truncation error ~1e-10 times the
/// third derivative and round-off ~1e-11, far below this.
const TOL: f64 = 1e-6;

fn check<P: OptimalControlProblem>(
    problem: P,
    s: f64,
    y: &[f64],
    ya: &[f64],
    yb: &[f64],
    p: &[f64],
    mu: f64,
) -> Result<(), TestCaseError> {
    let prob = IndirectProblem::new(problem).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let err = jacobian_errors(&prob, s, y, ya, yb, p, mu);
    prop_assert!(err.max() < TOL, "{err:?}");
    prop_assert!(prob.take_error().is_none());
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn double_integrator_analytic(s in 0.0..1.0, y in vec(-2.0..2.0, 12), p in vec(-2.0..2.0, 4), mu in -1.0..1.0) {
        check(DoubleIntegrator { newton: false }, s, &y[..4], &y[4..8], &y[8..], &p, mu)?;
    }

    #[test]
    fn double_integrator_newton(s in 0.0..1.0, y in vec(-2.0..2.0, 12), p in vec(-2.0..2.0, 4), mu in -1.0..1.0) {
        check(DoubleIntegrator { newton: true }, s, &y[..4], &y[4..8], &y[8..], &p, mu)?;
    }

    #[test]
    fn free_final_time(s in 0.0..1.0, y in vec(-2.0..2.0, 6), p in vec(-2.0..2.0, 2), b in 0.3..2.0, mu in -1.0..1.0) {
        let params = [p[0], p[1], b];
        check(FreeFinalTime { guess: 1.0 }, s, &y[..2], &y[2..4], &y[4..], &params, mu)?;
    }

    #[test]
    fn quartic_analytic(s in 0.0..1.0, y in vec(-2.0..2.0, 12), p in vec(-2.0..2.0, 4), mu in -1.0..1.0) {
        check(Quartic { newton: false }, s, &y[..4], &y[4..8], &y[8..], &p, mu)?;
    }

    #[test]
    fn quartic_newton(s in 0.0..1.0, y in vec(-2.0..2.0, 12), p in vec(-2.0..2.0, 4), mu in -1.0..1.0) {
        check(Quartic { newton: true }, s, &y[..4], &y[4..8], &y[8..], &p, mu)?;
    }

    #[test]
    fn kitchen_sink(s in 0.0..1.0, y in vec(-1.0..1.0, 12), p in vec(-1.0..1.0, 3), a in -0.5..0.2, b in 0.8..1.5, mu in -1.0..1.0) {
        let params = [p[0], p[1], p[2], a, b];
        check(KitchenSink, s, &y[..4], &y[4..8], &y[8..], &params, mu)?;
    }
}
