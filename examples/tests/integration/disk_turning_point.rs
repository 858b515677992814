//! The turning point that the 22-step schedule (2.21) of Section 2.2.1
//! meets on the disk's branch, checked independently of the continuation
//! that found it: natural-parameter solves of the plain TPBVP at fixed μ
//! find two distinct extremals just above the fold value, one continuing
//! each side of the branch, and none just below it; a second scheme and a
//! tighter tolerance put the fold at the same μ.
//!
//! Slow (more than ten minutes on two cores): `cargo test --profile ci -p
//! contbvp-examples --test integration disk_turning_point:: -- --ignored`.

use bvp_core::{InitialGuess, Scheme, Solution, SolverOptions};
use contbvp_examples::pipeline::{displacement_start, paper_continuation, RunSettings, Schedule};
use continuation::{Branch, ContinuityOptions, Direction};
use optimal_control::IndirectProblem;
use rolling_control::disk::{DiskHomotopy, DiskTracking, MASSES};
use rolling_mechanics::disk::SECTION_2_1_THETA_A;

/// The first eight steplengths of (2.21).
const SCHEDULE: [f64; 8] = [40.0, 40.0, 40.0, 5.0, 1.0, 1.0, 60.0, 2.0];

fn branch(scheme: Scheme, rtol: f64) -> (IndirectProblem<DiskTracking>, Branch) {
    let model = |h| DiskTracking::section_2_1(h).unwrap_or_else(|e| panic!("{e}"));
    let start_problem = IndirectProblem::new(model(DiskHomotopy::Displacement { alpha: 0.1 }))
        .unwrap_or_else(|e| panic!("{e}"));
    let settings = RunSettings {
        solver: SolverOptions::with_tolerance(scheme, rtol),
        continuity: ContinuityOptions::default(),
        masses: MASSES,
        branch_points: false,
        quiet: true,
    };
    let rest = |_t: f64, x: &mut [f64]| {
        x.fill(0.0);
        x[..4].copy_from_slice(&SECTION_2_1_THETA_A);
    };
    let start = displacement_start(&start_problem, &rest, &settings)
        .unwrap_or_else(|e| panic!("start: {e}"));
    let problem =
        IndirectProblem::new(model(DiskHomotopy::PathWeight)).unwrap_or_else(|e| panic!("{e}"));
    let mut first = start.solution;
    first.lambda = 0.95;
    let b = paper_continuation(
        &problem,
        &first,
        Schedule {
            sigma_max: SCHEDULE.to_vec(),
            stop_at: None,
        },
        Direction::DecreasingLambda,
        vec![],
        &settings,
    )
    .unwrap_or_else(|e| panic!("continuation: {e}"))
    .branch;
    (problem, b)
}

fn theta4_end(s: &Solution) -> f64 {
    s.node(s.n_intervals())[3]
}

#[test]
#[ignore = "slow: runs the disk's continuation past its turning point"]
fn the_disk_branch_folds_where_the_continuation_says() {
    let (problem, b) = branch(Scheme::Order6, 1e-8);
    let folds: Vec<_> = b.folds().collect();
    assert_eq!(folds.len(), 1, "one turning point in the first eight steps");
    let fold = folds[0];
    let mu_fold = fold.lambda;
    eprintln!("fold at μ = {mu_fold:.12}, after point {}", fold.index);
    let before = &b.points[fold.index].solution;
    let after = &b.points[fold.index + 1].solution;
    let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-8);
    let solve = |from: &Solution, mu: f64| {
        bvp_core::solve(&problem, mu, InitialGuess::Solution(from), &options)
    };
    // Just above the fold the plain TPBVP has two extremals, one from each
    // side of the branch, and they are distinct.
    let mu = mu_fold + 2e-5;
    let lower = solve(before, mu).unwrap_or_else(|e| panic!("incoming side at μ = {mu}: {e}"));
    let upper = solve(after, mu).unwrap_or_else(|e| panic!("outgoing side at μ = {mu}: {e}"));
    let gap = (theta4_end(&lower) - theta4_end(&upper)).abs()
        + (lower.eval(0.5)[8] - upper.eval(0.5)[8]).abs();
    eprintln!(
        "two extremals at μ = {mu}: θ₄(b) {} and {}, gap {gap:e}",
        theta4_end(&lower),
        theta4_end(&upper)
    );
    assert!(
        gap > 1e-4,
        "the two sides must be distinct extremals above the fold"
    );
    // Just below it Newton from either side finds nothing nearby.
    for from in [before, after] {
        let below = mu_fold - 2e-5;
        match solve(from, below) {
            Err(_) => {}
            Ok(s) => {
                let jump = (theta4_end(&s) - theta4_end(from)).abs();
                assert!(
                    jump > 0.1,
                    "a solution near the branch below its fold (Δθ₄(b) = {jump})"
                );
            }
        }
    }
    // Another scheme and a tighter tolerance agree on where it is.
    let (_, again) = branch(Scheme::Order4, 1e-9);
    let other: Vec<_> = again.folds().collect();
    assert_eq!(other.len(), 1);
    let shift = (other[0].lambda - mu_fold).abs();
    eprintln!(
        "order 4, rtol 1e-9: fold at μ = {:.12} (shift {shift:.2e})",
        other[0].lambda
    );
    assert!(shift < 1e-6, "the fold moved by {shift} between schemes");
}
