//! Observed orders of convergence on fixed, repeatedly halved meshes.

use crate::common::{solve_from_constant, SCHEMES};
use bvp_core::{AutoDiff, SolverOptions};
use bvp_testset::Cubic;

/// Max nodal error and max interpolant error over a fine grid.
fn errors(intervals: usize, scheme: bvp_core::Scheme) -> (f64, f64) {
    let mut opts = SolverOptions::with_tolerance(scheme, 1e-12);
    opts.adapt_mesh = false;
    let sol = match solve_from_constant(
        &AutoDiff::new(Cubic),
        0.0,
        &[0.75, -0.25],
        vec![],
        intervals,
        &opts,
    ) {
        Ok(s) => s,
        Err(e) => panic!("{scheme:?} N = {intervals}: {e}"),
    };
    let nodal = (0..sol.function.mesh.len())
        .map(|k| (sol.node(k)[0] - Cubic::exact(sol.function.mesh[k])[0]).abs())
        .fold(0.0, f64::max);
    let dense = (0..=997)
        .map(|i| {
            let s = i as f64 / 997.0;
            (sol.eval(s)[0] - Cubic::exact(s)[0]).abs()
        })
        .fold(0.0, f64::max);
    (nodal, dense)
}

#[test]
fn observed_orders_match_nominal() {
    for scheme in SCHEMES {
        let p = scheme.order() as f64;
        // Meshes where the error stays well above rounding (1e-13).
        let meshes: &[usize] = if p > 4.0 {
            &[8, 16, 32]
        } else {
            &[8, 16, 32, 64]
        };
        let errs: Vec<(f64, f64)> = meshes.iter().map(|n| errors(*n, scheme)).collect();
        for w in errs.windows(2) {
            let nodal_order = (w[0].0 / w[1].0).log2();
            let dense_order = (w[0].1 / w[1].1).log2();
            assert!(
                (nodal_order - p).abs() <= 0.3,
                "{scheme:?}: nodal order {nodal_order:.2} ({errs:?})"
            );
            assert!(
                (dense_order - p).abs() <= 0.3,
                "{scheme:?}: interpolant order {dense_order:.2} ({errs:?})"
            );
        }
    }
}
