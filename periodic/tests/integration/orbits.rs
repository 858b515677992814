//! Orbits solved by collocation with the period unknown, and their Floquet
//! multipliers from the condensed system, against closed forms.

use bvp_core::{solve, AutoDiff, Scheme, SolverOptions};
use continuation::{Direction, PredictorCorrectorOptions, StopReason};
use periodic::{floquet, period_doubled, CycleBifurcationKind, OrbitContinuation, PeriodicOrbit};

use crate::fields::{circle, circle_with, FlipField, FoldOfCycles, StuartLandau, TorusField};

#[test]
fn stuart_landau_orbit_period_and_multipliers_are_the_closed_forms() {
    let (lambda, omega) = (0.5_f64, 2.0);
    let period = 2.0 * std::f64::consts::PI / omega;
    // A rough guess: 30 % too large, 10 % too slow, a phase shift.
    let guess = circle(1.3 * lambda.sqrt(), 1.1 * period, 12);
    let problem = AutoDiff::new(PeriodicOrbit::new(StuartLandau { omega }, &guess).unwrap());
    let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-9);
    let start = problem.inner().initial_guess(&guess).unwrap();
    let orbit = solve(&problem, lambda, start, &options).unwrap();
    assert!(
        (orbit.params()[0] - period).abs() < 1e-8,
        "period {} against {period}",
        orbit.params()[0]
    );
    for k in 0..=orbit.n_intervals() {
        let x = orbit.node(k);
        assert!((x[0].hypot(x[1]) - lambda.sqrt()).abs() < 1e-8);
    }
    let fl = floquet(&problem, &orbit, &options).unwrap();
    assert_eq!(fl.multipliers.len(), 2);
    assert!(
        fl.trivial_error() < 1e-8,
        "trivial multiplier {:?}",
        fl.multipliers
    );
    let other = fl.nontrivial().next().unwrap();
    let exact = (-2.0 * lambda * period).exp();
    assert!(
        other.im == 0.0 && (other.re - exact).abs() < 1e-8 * exact.max(1e-3) + 1e-10,
        "multiplier {other:?} against {exact}"
    );
    assert!(fl.is_stable());
    // The determinant of M is exp(∮ div f) = exp(2λT − 4λT) · 1.
    let det = fl.monodromy[0] * fl.monodromy[3] - fl.monodromy[1] * fl.monodromy[2];
    assert!((det - exact).abs() < 1e-8);
}

/// The two orbits 10⁻³ in r² either side of the fold of cycles, where the
/// nontrivial multiplier is within 10⁻² of the trivial one and M's own
/// eigenvalues would amplify the discretization error by 1/|1 − 2r²| =
/// 500: both multipliers are as accurate as far from the fold, and on
/// the right side of 1.
#[test]
fn next_to_the_fold_of_cycles_the_multipliers_keep_their_accuracy() {
    let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-8);
    for side in [-1.0, 1.0] {
        let r2 = 0.5 + side * 1e-3;
        let lambda = r2 * r2 - r2;
        let guess = circle(f64::sqrt(r2), FoldOfCycles::period(r2), 200);
        let problem = AutoDiff::new(PeriodicOrbit::new(FoldOfCycles, &guess).unwrap());
        let start = problem.inner().initial_guess(&guess).unwrap();
        let orbit = solve(&problem, lambda, start, &options).unwrap();
        let x = orbit.node(0);
        let radius2 = x[0] * x[0] + x[1] * x[1];
        assert!((radius2 - r2).abs() < 1e-8, "r² = {radius2} against {r2}");
        let fl = floquet(&problem, &orbit, &options).unwrap();
        assert!(fl.trivial_error() < 1e-8, "{:?}", fl.multipliers);
        let mu = fl.nontrivial().next().unwrap();
        let exact = FoldOfCycles::multiplier(radius2);
        // The branch test's bound, met there at every orbit.
        assert!(
            mu.im == 0.0 && (mu.re - exact).abs() < 1e-7 * exact.max(1.0),
            "r² = {r2}: μ = {mu:?}, exact {exact}"
        );
        assert_eq!(fl.is_stable(), r2 > 0.5);
    }
}

/// From the stable orbit at λ = −0.01, down through the fold of cycles
/// at λ = −1/4 and up the unstable branch: every orbit, period and
/// multiplier on the closed-form curve, the fold located, stability lost
/// there and nowhere else.
#[test]
fn fold_of_cycles_is_located_and_the_branch_matches_its_closed_form() {
    let guess = circle(0.995, FoldOfCycles::period(0.99), 16);
    let problem = AutoDiff::new(PeriodicOrbit::new(FoldOfCycles, &guess).unwrap());
    let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-8);
    let start = problem.inner().initial_guess(&guess).unwrap();
    let start = solve(&problem, -0.01, start, &options).unwrap();
    let result = OrbitContinuation::new(&problem, options)
        .quiet(true)
        .lambda_bounds(-0.3, -0.005)
        .steps(PredictorCorrectorOptions {
            max_steps: 200,
            direction: Direction::DecreasingLambda,
            ..PredictorCorrectorOptions::default()
        })
        .run(&start)
        .unwrap();
    assert!(
        matches!(result.stop, StopReason::Bound { lambda } if lambda == -0.005),
        "{:?}",
        result.stop
    );
    let folds: Vec<_> = result
        .bifurcations
        .iter()
        .filter(|b| b.kind == CycleBifurcationKind::Fold)
        .collect();
    assert_eq!(
        folds.len(),
        1,
        "{:?}",
        result
            .bifurcations
            .iter()
            .map(|b| (b.kind, b.point.lambda))
            .collect::<Vec<_>>()
    );
    assert_eq!(result.bifurcations.len(), 1);
    let fold = folds[0];
    assert!(
        (fold.point.lambda + 0.25).abs() < 1e-8,
        "fold at λ = {}",
        fold.point.lambda
    );
    // At the fold a second multiplier reaches 1.
    let second = fold.floquet.nontrivial().next().unwrap();
    assert!((second.re - 1.0).abs() < 1e-5, "{second:?}");
    let mut stable_changes = 0;
    let mut last_stable = None;
    for (p, fl) in result.branch.points.iter().zip(&result.floquet) {
        let x = p.solution.node(0);
        let r2 = x[0] * x[0] + x[1] * x[1];
        assert!(
            (r2 * r2 - r2 - p.lambda).abs() < 1e-8,
            "λ = {}, r² = {r2}",
            p.lambda
        );
        for k in 0..=p.solution.n_intervals() {
            let y = p.solution.node(k);
            assert!((y[0] * y[0] + y[1] * y[1] - r2).abs() < 1e-8);
        }
        // rtol 1e-8 bounds the period's relative error.
        let exact_period = FoldOfCycles::period(r2);
        assert!(
            (p.solution.params()[0] - exact_period).abs() < 1e-8 * exact_period,
            "λ = {}: T error {:e}",
            p.lambda,
            p.solution.params()[0] - exact_period
        );
        let mu = fl.nontrivial().next().unwrap();
        let exact = FoldOfCycles::multiplier(r2);
        assert!(
            (mu.re - exact).abs() < 1e-7 * exact.max(1.0),
            "λ = {}: μ = {mu:?}, exact {exact}",
            p.lambda
        );
        assert!(fl.trivial_error() < 1e-7);
        if last_stable.is_some_and(|s| s != fl.is_stable()) {
            stable_changes += 1;
        }
        last_stable = Some(fl.is_stable());
        assert_eq!(fl.is_stable(), r2 > 0.5);
    }
    assert_eq!(stable_changes, 1);
}

/// Along w = 0 of [`FlipField`] from λ = −0.31 to 0.3: one period doubling,
/// at λ = 0, where the flip multiplier −exp(λT) is −1; every multiplier on
/// its closed form; no other bifurcation.
#[test]
fn period_doubling_is_located_where_a_multiplier_passes_minus_one() {
    let omega = 1.5;
    let period = 2.0 * std::f64::consts::PI / omega;
    let guess = circle_with(period, 24, |_| [0.0, 0.0]);
    let problem = AutoDiff::new(PeriodicOrbit::new(FlipField { omega }, &guess).unwrap());
    let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-8);
    let start = problem.inner().initial_guess(&guess).unwrap();
    let start = solve(&problem, -0.31, start, &options).unwrap();
    let result = OrbitContinuation::new(&problem, options)
        .quiet(true)
        .lambda_bounds(-0.32, 0.3)
        .steps(PredictorCorrectorOptions {
            max_steps: 100,
            direction: Direction::IncreasingLambda,
            ..PredictorCorrectorOptions::default()
        })
        .run(&start)
        .unwrap();
    assert!(
        matches!(result.stop, StopReason::Bound { lambda } if lambda == 0.3),
        "{:?}",
        result.stop
    );
    let kinds: Vec<_> = result
        .bifurcations
        .iter()
        .map(|b| (b.kind, b.point.lambda))
        .collect();
    assert_eq!(kinds.len(), 1, "{kinds:?}");
    let pd = &result.bifurcations[0];
    assert_eq!(pd.kind, CycleBifurcationKind::PeriodDoubling);
    assert!(
        pd.point.lambda.abs() < 1e-8,
        "PD at λ = {}",
        pd.point.lambda
    );
    let flip = pd.floquet.flip_multiplier().unwrap();
    assert!((flip + 1.0).abs() < 1e-7, "flip multiplier {flip}");
    for (p, fl) in result.branch.points.iter().zip(&result.floquet) {
        let l = p.lambda;
        let mut expected = [
            1.0,
            (-2.0 * period).exp(),
            -(l * period).exp(),
            -(-period).exp(),
        ];
        let mut got: Vec<f64> = fl.multipliers.iter().map(|m| m.re).collect();
        assert!(
            fl.multipliers.iter().all(|m| m.im == 0.0),
            "{:?}",
            fl.multipliers
        );
        expected.sort_by(f64::total_cmp);
        got.sort_by(f64::total_cmp);
        for (a, b) in got.iter().zip(expected) {
            assert!(
                (a - b).abs() < 1e-7,
                "λ = {l}: {got:?} against {expected:?}"
            );
        }
        assert_eq!(
            fl.is_stable(),
            l < 0.0,
            "λ = {l}: {:?}, trivial {}",
            fl.multipliers,
            fl.trivial
        );
    }
}

/// Along w = 0 of [`TorusField`]: a Neimark–Sacker point at λ = 0, where
/// the pair exp((λ ± iω₂)T) has modulus 1 and the angle ω₂T.
#[test]
fn neimark_sacker_point_is_located_where_a_complex_pair_crosses_the_circle() {
    let (omega, omega2) = (1.0, 0.3);
    let period = 2.0 * std::f64::consts::PI / omega;
    let guess = circle_with(period, 24, |_| [0.0, 0.0]);
    let problem = AutoDiff::new(PeriodicOrbit::new(TorusField { omega, omega2 }, &guess).unwrap());
    let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-8);
    let start = problem.inner().initial_guess(&guess).unwrap();
    let start = solve(&problem, -0.2, start, &options).unwrap();
    let result = OrbitContinuation::new(&problem, options)
        .quiet(true)
        .lambda_bounds(-0.21, 0.2)
        .steps(PredictorCorrectorOptions {
            max_steps: 100,
            direction: Direction::IncreasingLambda,
            ..PredictorCorrectorOptions::default()
        })
        .run(&start)
        .unwrap();
    let kinds: Vec<_> = result
        .bifurcations
        .iter()
        .map(|b| (b.kind, b.point.lambda))
        .collect();
    assert_eq!(kinds.len(), 1, "{kinds:?}");
    let ns = &result.bifurcations[0];
    assert_eq!(ns.kind, CycleBifurcationKind::NeimarkSacker);
    assert!(
        ns.point.lambda.abs() < 1e-8,
        "NS at λ = {}",
        ns.point.lambda
    );
    let pair = ns.floquet.unit_pair().unwrap();
    assert!((pair.modulus() - 1.0).abs() < 1e-7);
    assert!((pair.im.atan2(pair.re) - omega2 * period).abs() < 1e-7);
    for (p, fl) in result.branch.points.iter().zip(&result.floquet) {
        let pair = fl.unit_pair().unwrap();
        assert!((pair.modulus() - (p.lambda * period).exp()).abs() < 1e-7);
        assert_eq!(fl.is_stable(), p.lambda < 0.0);
    }
}

/// At [`FlipField`]'s period doubling (λ = 0), the switch onto the
/// doubled branch: for λ > 0 every orbit has w = √λ (cos θ/2, sin θ/2),
/// the period 2T and the multipliers 1, exp(−4T), exp(−4λT) and
/// exp(−2(1 + λ)T).
#[test]
fn switch_at_period_doubling_follows_the_doubled_branch() {
    let omega = 1.5;
    let period = 2.0 * std::f64::consts::PI / omega;
    let field = FlipField { omega };
    let guess = circle_with(period, 24, |_| [0.0, 0.0]);
    let problem = AutoDiff::new(PeriodicOrbit::new(&field, &guess).unwrap());
    let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-8);
    let start = problem.inner().initial_guess(&guess).unwrap();
    let start = solve(&problem, -0.21, start, &options).unwrap();
    let steps = PredictorCorrectorOptions {
        max_steps: 60,
        direction: Direction::IncreasingLambda,
        ..PredictorCorrectorOptions::default()
    };
    let single = OrbitContinuation::new(&problem, options.clone())
        .quiet(true)
        .lambda_bounds(-0.22, 0.2)
        .steps(steps.clone())
        .run(&start)
        .unwrap();
    let pd = single
        .bifurcations
        .iter()
        .find(|b| b.kind == CycleBifurcationKind::PeriodDoubling)
        .unwrap();
    let doubled_guess = period_doubled(&single.branch.points[0].solution).unwrap();
    let doubled = AutoDiff::new(PeriodicOrbit::new(&field, &doubled_guess).unwrap());
    let branch = OrbitContinuation::new(&doubled, options)
        .quiet(true)
        .lambda_bounds(-0.22, 0.4)
        .steps(steps)
        .switch_at_period_doubling(pd)
        .unwrap();
    assert!(
        matches!(branch.stop, StopReason::Bound { lambda } if lambda == 0.4),
        "{:?}",
        branch.stop
    );
    let mut away = 0;
    for (p, fl) in branch.branch.points.iter().zip(&branch.floquet) {
        let l = p.lambda;
        assert!(
            l > -1e-9,
            "the doubled branch exists for λ ≥ 0 only, at λ = {l}"
        );
        // rtol 1e-8 bounds the period's relative error.
        assert!(
            (p.solution.params()[0] - 2.0 * period).abs() < 1e-8 * 2.0 * period,
            "λ = {l}: T = {}",
            p.solution.params()[0]
        );
        for k in 0..=p.solution.n_intervals() {
            let x = p.solution.node(k);
            assert!(
                (x[2].hypot(x[3]) - l.max(0.0).sqrt()).abs() < 1e-7,
                "λ = {l}: |w| = {}",
                x[2].hypot(x[3])
            );
        }
        if l > 0.05 {
            away += 1;
            let mut expected = [
                1.0,
                (-4.0 * period).exp(),
                (-4.0 * l * period).exp(),
                (-2.0 * (1.0 + l) * period).exp(),
            ];
            let mut got: Vec<f64> = fl.multipliers.iter().map(|m| m.re).collect();
            expected.sort_by(f64::total_cmp);
            got.sort_by(f64::total_cmp);
            for (a, b) in got.iter().zip(expected) {
                assert!(
                    (a - b).abs() < 1e-7,
                    "λ = {l}: {got:?} against {expected:?}"
                );
            }
            assert!(fl.is_stable());
        }
    }
    assert!(away >= 3, "{away} points with λ > 0.05");
}
