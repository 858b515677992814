//! Stopping events and bounds: a run ends exactly where it was asked to,
//! checked against Bratu's closed form u(1/2) = 2 ln cosh(θ/4),
//! λ = θ² / (2 cosh²(θ/4)).

use crate::common::*;
use bvp_core::Scheme;
use bvp_testset::Bratu;
use continuation::*;

fn midpoint(s: &bvp_core::Solution) -> f64 {
    s.eval(0.5)[0]
}

#[test]
fn a_run_stops_where_a_monitor_reaches_its_value() {
    // u(1/2) = 5 lies on the upper branch, past the fold at λ ≈ 3.51.
    let target = 5.0;
    let theta = 4.0 * (target / 2.0_f64).exp().acosh();
    let exact_lambda = Bratu::lambda_of_theta(theta);
    for algorithm in [
        predictor_corrector(200),
        sweep(vec![1.5; 40], Direction::IncreasingLambda),
    ] {
        let p = bratu();
        let start = bratu_start(Scheme::Order6);
        let result = Continuation::new(&p, options(Scheme::Order6))
            .quiet(true)
            .monitor("u(1/2)", midpoint)
            .event(Event::monitor("u(1/2)", target).and_stop())
            .run(&start, algorithm)
            .expect("the run starts");
        assert!(
            matches!(result.stop, StopReason::Event { .. }),
            "stopped by {}",
            result.stop
        );
        // The located point is recorded as a monitor point and ends the
        // branch's regular points.
        let located: Vec<_> = result.branch.monitor_points().collect();
        assert_eq!(located.len(), 1);
        let last = result.branch.points.last().expect("a branch");
        assert_eq!(last.lambda, located[0].lambda);
        assert!((midpoint(&last.solution) - target).abs() < 1e-8);
        assert!(
            (last.lambda - exact_lambda).abs() < 1e-7,
            "λ = {}, exact {exact_lambda}",
            last.lambda
        );
        // The run passed the fold to get there, and no point lies beyond
        // the located one.
        assert_eq!(result.branch.folds().count(), 1);
        assert!(result
            .branch
            .points
            .iter()
            .all(|q| midpoint(&q.solution) <= target + 1e-8));
    }
}

#[test]
fn a_run_ends_on_its_lambda_bound() {
    let p = bratu();
    let start = bratu_start(Scheme::Order6);
    let result = Continuation::new(&p, options(Scheme::Order6))
        .quiet(true)
        .turning_points(false)
        .lambda_bounds(-1.0, 2.0)
        .run(&start, predictor_corrector(100))
        .expect("the run starts");
    assert!(
        matches!(result.stop, StopReason::Bound { lambda } if lambda == 2.0),
        "stopped by {}",
        result.stop
    );
    assert!(result.branch.points.iter().all(|q| q.lambda <= 2.0 + 1e-12));
    let last = result.branch.points.last().expect("a branch");
    assert!((last.lambda - 2.0).abs() < 1e-12);
    let exact = Bratu::slope_at_zero(2.0, true);
    assert!((last.solution.eval(0.0)[1] - exact).abs() < 1e-7 * exact);
}

#[test]
fn a_sweep_ends_at_its_first_sample_past_a_stopping_lambda() {
    // One sweep could reach past the fold at λ ≈ 3.51; the run stops at
    // λ = 1, so the sweep ends at its first sample beyond it and the point
    // located there is Bratu's lower branch at λ = 1.
    let p = bratu();
    let start = bratu_start(Scheme::Order6);
    let result = Continuation::new(&p, options(Scheme::Order6))
        .quiet(true)
        .event(Event::lambda(1.0).and_stop())
        .run(&start, sweep(vec![20.0; 2], Direction::IncreasingLambda))
        .expect("the run starts");
    assert!(
        matches!(result.stop, StopReason::Event { .. }),
        "stopped by {}",
        result.stop
    );
    let last = result.branch.points.last().expect("a branch");
    assert_eq!(last.lambda, 1.0);
    assert_eq!(last.diagnostics.sweep_stop, Some(SweepStop::StopEvent));
    assert_eq!(result.branch.folds().count(), 0);
    let exact = Bratu::slope_at_zero(1.0, true);
    assert!((last.solution.eval(0.0)[1] - exact).abs() < 1e-7 * exact);
}
