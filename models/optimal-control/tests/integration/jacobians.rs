//! Every generated Jacobian (F_y, F_p, F_λ, ∂F/∂s, G_ya, G_yb, G_p, G_λ)
//! against central differences at random points.

use crate::common::{jacobian_errors, DoubleIntegrator, FreeFinalTime, KitchenSink, Quartic};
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

/// The same check at one fixed point per problem, printing the measured
/// discrepancies (run with --nocapture).
#[test]
fn fixed_point_discrepancies() {
    let y = [0.3, -0.7, 0.9, -1.1];
    let (ya, yb) = ([0.1, 0.2, -0.4, 0.5], [1.2, -0.3, 0.6, 0.8]);
    let s = 0.37;
    let cases: [(&str, f64); 6] = [
        ("double integrator (analytic)", {
            let p = IndirectProblem::new(DoubleIntegrator { newton: false }).unwrap();
            jacobian_errors(&p, s, &y, &ya, &yb, &[0.5, -0.2, 0.3, 0.1], 0.2).max()
        }),
        ("double integrator (Newton)", {
            let p = IndirectProblem::new(DoubleIntegrator { newton: true }).unwrap();
            jacobian_errors(&p, s, &y, &ya, &yb, &[0.5, -0.2, 0.3, 0.1], 0.2).max()
        }),
        ("free final time", {
            let p = IndirectProblem::new(FreeFinalTime { guess: 1.0 }).unwrap();
            jacobian_errors(&p, s, &y[..2], &ya[..2], &yb[..2], &[0.5, -0.2, 0.8], 0.2).max()
        }),
        ("quartic (Cardano)", {
            let p = IndirectProblem::new(Quartic { newton: false }).unwrap();
            jacobian_errors(&p, s, &y, &ya, &yb, &[0.5, -0.2, 0.3, 0.1], 0.2).max()
        }),
        ("quartic (Newton)", {
            let p = IndirectProblem::new(Quartic { newton: true }).unwrap();
            jacobian_errors(&p, s, &y, &ya, &yb, &[0.5, -0.2, 0.3, 0.1], 0.2).max()
        }),
        ("kitchen sink (Newton, a and b free)", {
            let p = IndirectProblem::new(KitchenSink).unwrap();
            jacobian_errors(&p, s, &y, &ya, &yb, &[0.5, -0.2, 0.3, -0.1, 1.2], 0.2).max()
        }),
    ];
    for (name, err) in cases {
        println!("{name}: max scaled |AD − central difference| = {err:e}");
        assert!(err < TOL, "{name}: {err}");
    }
}
