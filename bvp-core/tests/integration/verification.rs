//! A solution records the tolerances its mesh-halving verification accepted
//! it at, and `Residuals::accepted` takes that record as the solver would.

use bvp_core::{
    residuals, AutoDiff, ErrorControl, NewtonOptions, Residuals, Scheme, SolverOptions,
    Verification,
};
use bvp_testset::{Bratu, LinearSystem};

use crate::common::solve_from_constant;

fn options(error_control: ErrorControl, rtol: f64) -> SolverOptions {
    SolverOptions {
        error_control,
        ..SolverOptions::with_tolerance(Scheme::Order6, rtol)
    }
}

#[test]
fn a_verified_solution_records_its_tolerances_and_passes_the_start_check() {
    let p = AutoDiff::new(Bratu);
    let global = options(ErrorControl::GlobalError, 1e-6);
    let sol =
        solve_from_constant(&p, 1.0, &[0.0, 0.0], vec![], 4, &global).expect("Bratu at λ = 1");
    assert_eq!(
        sol.verified,
        Some(Verification {
            rtol: global.rtol,
            atol: global.atol
        })
    );
    let res = residuals(&p, &sol, &global).expect("residuals");
    assert!(res.accepted(&sol, &global), "{res:?}");
    // Tighter tolerances than the verification's: only the residuals count.
    let tight = options(ErrorControl::GlobalError, 1e-11);
    let res_tight = residuals(&p, &sol, &tight).expect("residuals");
    assert!(!res_tight.within(&tight) && !res_tight.accepted(&sol, &tight));
    // The same function is no solution at another λ, verified or not.
    let mut other = sol.clone();
    other.lambda = 3.0;
    let res_other = residuals(&p, &other, &global).expect("residuals");
    assert!(!res_other.accepted(&other, &global), "{res_other:?}");
    // Residual control verifies nothing.
    let residual = options(ErrorControl::Residual, 1e-6);
    let sol_r =
        solve_from_constant(&p, 1.0, &[0.0, 0.0], vec![], 4, &residual).expect("Bratu at λ = 1");
    assert_eq!(sol_r.verified, None);
    let res_r = residuals(&p, &sol_r, &residual).expect("residuals");
    assert_eq!(res_r.accepted(&sol_r, &residual), res_r.within(&residual));
}

#[test]
fn a_verification_counts_only_under_global_error_control_at_its_tolerances() {
    let p = AutoDiff::new(Bratu);
    let global = options(ErrorControl::GlobalError, 1e-6);
    let mut sol =
        solve_from_constant(&p, 1.0, &[0.0, 0.0], vec![], 4, &global).expect("Bratu at λ = 1");
    // A defect indicator above the tolerance, as a verified solution's may be.
    let res = Residuals {
        max_defect: 5.0,
        bc_residual: 0.0,
    };
    assert!(!res.within(&global));
    assert!(res.accepted(&sol, &global));
    assert!(!res.accepted(&sol, &options(ErrorControl::Residual, 1e-6)));
    assert!(!res.accepted(&sol, &options(ErrorControl::GlobalError, 1e-7)));
    let order4 = SolverOptions {
        scheme: Scheme::Order4,
        ..global.clone()
    };
    assert!(!res.accepted(&sol, &order4));
    let far = Residuals {
        max_defect: 2000.0,
        bc_residual: 0.0,
    };
    assert!(!far.accepted(&sol, &global));
    sol.verified = None;
    assert!(!res.accepted(&sol, &global));
}

/// `residuals` measures a solver's solution by the solver's own rule: its
/// largest defect is the solution's largest interval indicator. The
/// order-4 indicators leave out the rule's end points, the nodes, where a
/// collocation solution's defect vanishes; `residuals` evaluates them. On a
/// coarse fixed mesh the defects are far from polynomial, so that another
/// rule tells (six Gauss points move the order-4 indicator by 2e-3), and
/// Newton converges far below the tolerance, so that the indicators' data
/// (F at the last iterate but one) and the solution's agree to rounding.
#[test]
fn residuals_measure_a_solution_as_its_indicators_do() {
    let p = AutoDiff::new(LinearSystem {
        n: 2,
        a: vec![0.0, 1.0, -2.0, 0.5],
        ba: vec![1.0, 0.0, 0.0, 0.0],
        bb: vec![0.0, 0.0, 1.0, 0.0],
        c: vec![1.0, 0.5],
        d: vec![1.0, 2.0],
        omega: vec![3.0, 5.0],
    });
    for scheme in [Scheme::Order4, Scheme::Order6] {
        let base = SolverOptions::with_tolerance(scheme, 1e-8);
        let opts = SolverOptions {
            adapt_mesh: false,
            newton: NewtonOptions {
                tolerance: 1e-9,
                ..base.newton.clone()
            },
            ..base
        };
        let sol = solve_from_constant(&p, 0.0, &[0.0, 0.0], vec![], 4, &opts)
            .unwrap_or_else(|e| panic!("{scheme:?}: {e}"));
        let indicator = sol.interval_errors.iter().fold(0.0f64, |m, e| m.max(*e));
        let res = residuals(&p, &sol, &opts).unwrap_or_else(|e| panic!("{scheme:?}: {e}"));
        // Rounding: that of the slopes (ε|S'| ≈ 2e-15) against defects of
        // 1e-3 and more, about 1e-12 relative; another rule moves the
        // order-4 indicator by 2e-3.
        assert!(
            (res.max_defect - indicator).abs() <= 1e-10 * indicator,
            "{scheme:?}: residuals {} against the indicator {indicator}",
            res.max_defect
        );
    }
}
