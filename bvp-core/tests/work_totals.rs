//! The process-wide work totals add up the counters of every solve,
//! failed ones included. One test in this binary, so that no other solve
//! runs between the readings.

#[path = "integration/common/mod.rs"]
mod common;

use bvp_core::{work_totals, AutoDiff, SolveError, SolverOptions, WorkTotals};
use bvp_testset::Bratu;
use common::solve_from_constant;

fn as_totals(solves: u64, s: &bvp_core::SolveStats) -> WorkTotals {
    WorkTotals {
        solves,
        newton_iterations: s.newton_iterations as u64,
        jacobian_evaluations: s.jacobian_evaluations as u64,
        factorizations: s.factorizations as u64,
        residual_evaluations: s.residual_evaluations as u64,
    }
}

#[test]
fn totals_count_successful_and_failed_solves() {
    let bratu = AutoDiff::new(Bratu);
    let opts = SolverOptions::default();

    let before = work_totals();
    let sol = solve_from_constant(&bratu, 1.0, &[0.0, 0.0], vec![], 10, &opts)
        .expect("Bratu λ = 1 converges from zero");
    let after = work_totals();
    assert_eq!(after.since(&before), as_totals(1, &sol.stats));
    assert!(sol.stats.jacobian_evaluations > 0);

    // One mesh pass is too few for the tolerance: a failure that still
    // carries its best solution and its counters.
    let starved = SolverOptions {
        max_mesh_passes: 1,
        rtol: 1e-10,
        atol: 1e-13,
        ..opts
    };
    let result = solve_from_constant(&bratu, 1.0, &[0.0, 0.0], vec![], 4, &starved);
    let failed = work_totals().since(&after);
    let best = match result {
        Err(SolveError::PassLimit { best, .. }) => best,
        other => panic!("expected PassLimit, got {other:?}"),
    };
    assert_eq!(failed, as_totals(1, &best.stats));
    assert!(failed.newton_iterations > 0);
}
