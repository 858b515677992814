//! Branch points located on trivial branches, switched at, and the new
//! branches checked against exact relations: the elastica's pitchforks
//! (λ = k², and √λ·π = 2K(m) on the first buckled branch) and the
//! transcritical branch points of y'' + λ(y + y²) = 0 (λ = k², the
//! bifurcating branch checked by shooting).

use crate::common;

use bvp_core::{uniform_mesh, AutoDiff, BvpProblem, InitialGuess, Scheme, Solution, Solver};
use bvp_testset::{Elastica, Transcritical};
use continuation::{Algorithm, Branch, Continuation, Direction, Event};

const PI: f64 = std::f64::consts::PI;

fn trivial<P: BvpProblem>(problem: &P, lambda: f64) -> Solution {
    let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
    Solver::new(common::options(Scheme::Order6))
        .solve(
            problem,
            lambda,
            InitialGuess::Function {
                mesh: uniform_mesh(0.0, PI, 8),
                y: &zero,
                params: vec![],
            },
        )
        .expect("y = 0 is a solution")
}

/// y'(0).
fn slope(sol: &Solution) -> f64 {
    sol.node(0)[1]
}

/// The trivial branch from λ = 0.5 to 10 with `algorithm`.
fn trivial_branch<P: BvpProblem>(problem: &P, algorithm: Algorithm) -> Branch {
    let run = Continuation::new(problem, common::options(Scheme::Order6))
        .quiet(true)
        .event(Event::bifurcations())
        .lambda_bounds(0.0, 10.0);
    common::completed(run.run(&trivial(problem, 0.5), algorithm))
}

/// The branch points located on a trivial branch are λ = 1, 4, 9, to the
/// solver's tolerance (rtol 1e-8), and there are no others.
fn assert_squares(branch: &Branch) {
    let located: Vec<f64> = branch.bifurcations().map(|p| p.lambda).collect();
    assert_eq!(located.len(), 3, "located {located:?}");
    for (k, l) in located.iter().enumerate() {
        let exact = ((k + 1) * (k + 1)) as f64;
        assert!((l - exact).abs() < 1e-8 * exact, "λ = {l} against {exact}");
    }
    assert_eq!(branch.folds().count(), 0);
}

/// The run from a switch at `at`, to its end.
fn switched(
    run: &Continuation<'_>,
    at: &continuation::BranchPoint,
    direction: Direction,
    steps: usize,
) -> Branch {
    let mut stepper = run
        .switch_branch(at, direction, common::predictor_corrector(steps))
        .expect("a point on the other branch");
    for _ in stepper.by_ref() {}
    let result = stepper.finish();
    assert!(result.stop.is_success(), "{}", result.stop);
    result.branch
}

#[test]
fn elastica_branch_points_on_both_algorithms() {
    let problem = AutoDiff::new(Elastica);
    assert_squares(&trivial_branch(&problem, common::predictor_corrector(200)));
    assert_squares(&trivial_branch(
        &problem,
        common::sweep(vec![0.7; 20], Direction::Forward),
    ));
}

/// Both sides of the switch at λ = 1 lie on the first buckled branch:
/// every point satisfies √λ·π = 2K(y'(0)²/(4λ)) to the tolerance, the two
/// sides are mirror images (y'(0) of opposite signs, the same λ), and λ
/// grows along them away from the branch point.
#[test]
fn elastica_switch_follows_the_first_buckled_branch() {
    let problem = AutoDiff::new(Elastica);
    let trivial = trivial_branch(&problem, common::predictor_corrector(200));
    let first = trivial.bifurcations().next().expect("λ = 1");
    let null = first.null_direction.as_ref().expect("null direction");
    assert!(null.tau.abs() < 1e-6, "τ of the null function {}", null.tau);
    let run = Continuation::new(&problem, common::options(Scheme::Order6))
        .quiet(true)
        .lambda_bounds(0.0, 6.0);
    let sides = [Direction::Forward, Direction::Backward].map(|d| switched(&run, first, d, 40));
    for side in &sides {
        assert!(side.points.len() > 10, "{} points", side.points.len());
        for p in &side.points {
            let exact = Elastica::first_branch_lambda(slope(&p.solution).abs());
            assert!(
                (p.lambda - exact).abs() < 1e-8 * p.lambda,
                "λ = {} against {exact} at y'(0) = {}",
                p.lambda,
                slope(&p.solution)
            );
        }
        assert!(side.points.windows(2).all(|w| w[1].lambda > w[0].lambda));
        assert_eq!(side.points.last().map(|p| p.lambda), Some(6.0));
    }
    let (a, b) = (&sides[0].points[0].solution, &sides[1].points[0].solution);
    assert!(slope(a) * slope(b) < 0.0);
    assert!(
        (slope(a) + slope(b)).abs() < 1e-8,
        "{} {}",
        slope(a),
        slope(b)
    );
}

/// λ(c) on the branch of y'' + λ(y + y²) = 0 through y(0) = 0, y'(0) = c,
/// y(π) = 0, by shooting: classical RK4 on 4000 steps and the secant
/// method in λ from `guess`.
fn shoot_transcritical(c: f64, guess: f64) -> f64 {
    let end = |lambda: f64| {
        let steps = 4000;
        let h = PI / steps as f64;
        let f = |y: [f64; 2]| [y[1], -lambda * (y[0] + y[0] * y[0])];
        let mut y = [0.0, c];
        for _ in 0..steps {
            let k1 = f(y);
            let k2 = f([y[0] + 0.5 * h * k1[0], y[1] + 0.5 * h * k1[1]]);
            let k3 = f([y[0] + 0.5 * h * k2[0], y[1] + 0.5 * h * k2[1]]);
            let k4 = f([y[0] + h * k3[0], y[1] + h * k3[1]]);
            for i in 0..2 {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        y[0]
    };
    let (mut l0, mut l1) = (guess, guess * (1.0 + 1e-6));
    let (mut e0, mut e1) = (end(l0), end(l1));
    for _ in 0..50 {
        if e1 == e0 || (l1 - l0).abs() < 1e-15 * l1.abs() {
            break;
        }
        let l2 = l1 - e1 * (l1 - l0) / (e1 - e0);
        (l0, e0) = (l1, e1);
        l1 = l2;
        e1 = end(l1);
    }
    l1
}

/// The transcritical branch points are at λ = k²; through λ = 1 the other
/// branch crosses the trivial one with slope dλ/dy'(0) = −8/(3π) (from the
/// two sides' first points, whose O(c) terms cancel), and every point of
/// it agrees with shooting.
#[test]
fn transcritical_switch_crosses_with_the_predicted_slope() {
    let problem = AutoDiff::new(Transcritical);
    let trivial = trivial_branch(&problem, common::predictor_corrector(200));
    assert_squares(&trivial);
    let first = trivial.bifurcations().next().expect("λ = 1");
    let run = Continuation::new(&problem, common::options(Scheme::Order6))
        .quiet(true)
        .lambda_bounds(0.3, 3.0);
    let sides = [Direction::Forward, Direction::Backward].map(|d| switched(&run, first, d, 12));
    let mut ratios = Vec::new();
    for side in &sides {
        assert!(side.points.len() > 5, "{} points", side.points.len());
        let p = &side.points[0];
        let c = slope(&p.solution);
        assert!(c.abs() < 0.02, "first point at y'(0) = {c}");
        ratios.push(((p.lambda - 1.0) / c, c));
        for p in &side.points {
            let c = slope(&p.solution);
            let shot = shoot_transcritical(c, p.lambda);
            assert!(
                (p.lambda - shot).abs() < 1e-8 * p.lambda,
                "λ = {} against shooting {shot} at y'(0) = {c}",
                p.lambda
            );
        }
    }
    assert!(ratios[0].1 * ratios[1].1 < 0.0, "{ratios:?}");
    let mean = 0.5 * (ratios[0].0 + ratios[1].0);
    let c2 = ratios[0].1.abs().max(ratios[1].1.abs()).powi(2);
    assert!(
        (mean - Transcritical::SLOPE_AT_FIRST_BRANCH_POINT).abs() < 10.0 * c2,
        "dλ/dy'(0) ≈ {mean} against {}",
        Transcritical::SLOPE_AT_FIRST_BRANCH_POINT
    );
}

/// A turning point is not a branch point: through Bratu's fold τ changes
/// sign and det[H_x; tᵀ] does not, so the fold is located and no branch
/// point is reported.
#[test]
fn bratu_fold_is_not_a_branch_point() {
    let problem = common::bratu();
    let run = Continuation::new(&problem, common::options(Scheme::Order6))
        .quiet(true)
        .event(Event::bifurcations())
        .lambda_bounds(-1.0, 4.0);
    let start = common::bratu_start(Scheme::Order6);
    let branch = common::completed(run.run(&start, common::predictor_corrector(30)));
    let folds: Vec<f64> = branch.folds().map(|p| p.lambda).collect();
    assert_eq!(folds.len(), 1, "{folds:?}");
    assert!((folds[0] - 3.513830719125161).abs() < 1e-8, "{folds:?}");
    assert_eq!(branch.bifurcations().count(), 0);
    assert!(branch.determinant_changes().is_empty());
}
