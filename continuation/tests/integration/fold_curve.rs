//! Two-parameter continuation of Bratu's turning point in the Arrhenius
//! parameter ε of u'' + λ exp(u/(1 + εu)) = 0, u(0) = u(1) = 0: the fold
//! curve starts at Bratu's λ_c, its two turning points merge at a cusp, and
//! its points agree with the folds that one-parameter runs at fixed ε
//! locate.

use bvp_core::{
    uniform_mesh, AutoDiff, Dims, Evaluated, InitialGuess, Scalar, Scheme, Solution, Solver,
    SolverOptions,
};
use continuation::{
    AtSecondParameter, Branch, Continuation, Direction, Event, FoldCurve,
    PredictorCorrectorOptions, TwoParameterFunctions,
};

/// Bratu's λ_c (the fold of u'' + λe^u = 0).
const BRATU_FOLD: f64 = 3.513830719125161;

struct Arrhenius;

impl TwoParameterFunctions for Arrhenius {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(
        &self,
        _s: D,
        y: &[D],
        _p: &[D],
        lambda: D,
        eps: D,
        f: &mut [D],
    ) -> Evaluated {
        f[0] = y[1];
        f[1] = -lambda * (y[0] / (eps * y[0] + 1.0)).exp();
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _l: D, _e: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0];
        g[1] = yb[0];
        Ok(())
    }
}

fn rest(options: &SolverOptions, eps: f64) -> Solution {
    let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
    Solver::new(options.clone())
        .solve(
            &AutoDiff::new(AtSecondParameter::new(&Arrhenius, eps)),
            0.0,
            InitialGuess::Function {
                mesh: uniform_mesh(0.0, 1.0, 10),
                y: &zero,
                params: vec![],
            },
        )
        .expect("u = 0 at λ = 0")
}

fn steps(max_steps: usize, direction: Direction) -> continuation::Algorithm {
    continuation::Algorithm::PredictorCorrector(PredictorCorrectorOptions {
        max_steps,
        direction,
        ..PredictorCorrectorOptions::default()
    })
}

/// The branch at fixed ε from u = 0 through its turning points, ending at
/// λ = 0 on the way back or after `n` steps.
fn one_parameter(options: &SolverOptions, eps: f64, n: usize) -> Branch {
    let problem = AutoDiff::new(AtSecondParameter::new(&Arrhenius, eps));
    let run = Continuation::new(&problem, options.clone())
        .quiet(true)
        .lambda_bounds(-1.0, 10.0);
    let result = run
        .run(&rest(options, eps), steps(n, Direction::Forward))
        .expect("started");
    assert!(result.stop.is_success(), "{}", result.stop);
    result.branch
}

/// The cusp (ε, λ, u'(0)) at tolerance `rtol`, and the fold curve's two
/// λ at ε = 0.2 (before and after the cusp): the fold curve from Bratu's
/// fold at ε = 0, in increasing ε, until it comes back to ε = 0.2.
fn cusp(rtol: f64) -> ([f64; 3], Vec<f64>) {
    let options = SolverOptions::with_tolerance(Scheme::Order6, rtol);
    let bratu = one_parameter(&options, 0.0, 40);
    let fold = bratu.folds().next().expect("Bratu's fold");
    assert!(
        (fold.lambda - BRATU_FOLD).abs() < 10.0 * rtol,
        "λ_c = {}",
        fold.lambda
    );
    let curve = FoldCurve::new(&Arrhenius);
    let start = curve.start(fold, 0.0, &options).expect("fold curve start");
    assert!((curve.lambda(&start) - BRATU_FOLD).abs() < 10.0 * rtol);
    let extended = AutoDiff::new(curve);
    let run = Continuation::new(&extended, options.clone())
        .quiet(true)
        .event(Event::cusps())
        .event(Event::lambda(0.2))
        .lambda_bounds(-0.01, 0.6);
    let algorithm = continuation::Algorithm::PredictorCorrector(PredictorCorrectorOptions {
        max_steps: 200,
        max_step: 2.0,
        direction: Direction::IncreasingLambda,
        ..PredictorCorrectorOptions::default()
    });
    let mut stepper = run.start(&start, algorithm).expect("fold curve start");
    while stepper.next().is_some() {
        if stepper.branch().lambda_points().count() == 2 {
            break;
        }
    }
    let result = stepper.finish();
    assert!(result.stop.is_success(), "{}", result.stop);
    let branch = result.branch;
    let cusps: Vec<_> = branch.cusps().collect();
    assert_eq!(cusps.len(), 1, "{} cusps", cusps.len());
    let c = cusps[0];
    let at = [c.lambda, curve.lambda(&c.solution), c.solution.node(0)[1]];
    let lambdas = branch
        .lambda_points()
        .map(|p| curve.lambda(&p.solution))
        .collect();
    (at, lambdas)
}

#[test]
fn the_arrhenius_fold_curve_ends_in_a_cusp() {
    let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-8);
    let (coarse, lambdas) = cusp(1e-8);
    let (fine, _) = cusp(1e-10);
    // ε_cusp ≈ 0.2458 for the slab in the combustion literature.
    assert!((fine[0] - 0.2458).abs() < 1e-4, "ε at the cusp {}", fine[0]);
    for k in 0..3 {
        assert!(
            (coarse[k] - fine[k]).abs() < 1e-6 * fine[k].abs(),
            "component {k}: {coarse:?} against {fine:?}"
        );
    }
    // At ε = 0.2 < ε_cusp the fold curve passes twice, at the two turning
    // points a one-parameter run at ε = 0.2 locates independently.
    assert_eq!(lambdas.len(), 2, "{lambdas:?}");
    let branch = one_parameter(&options, 0.2, 80);
    let mut folds: Vec<f64> = branch.folds().map(|p| p.lambda).collect();
    let mut curve = lambdas.clone();
    folds.sort_by(f64::total_cmp);
    curve.sort_by(f64::total_cmp);
    assert_eq!(folds.len(), 2, "{folds:?}");
    eprintln!("cusp {fine:?} (rtol 1e-10), {coarse:?} (rtol 1e-8); at ε = 0.2 turning points {folds:?}, fold curve {curve:?}");
    for (a, b) in folds.iter().zip(&curve) {
        assert!((a - b).abs() < 1e-7 * b, "{a} against {b}");
    }
}

/// Algorithm 2 traces the same fold curve: at ε = 0.1 the sweep's fold
/// lies where Algorithm 1's does and where a one-parameter run at ε = 0.1
/// locates its turning point.
#[test]
fn the_sweep_traces_the_same_fold_curve() {
    let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-8);
    let bratu = one_parameter(&options, 0.0, 40);
    let fold = bratu.folds().next().expect("Bratu's fold");
    let curve = FoldCurve::new(&Arrhenius);
    let start = curve.start(fold, 0.0, &options).expect("fold curve start");
    let extended = AutoDiff::new(curve);
    let at = |algorithm| {
        let result = Continuation::new(&extended, options.clone())
            .quiet(true)
            .event(Event::lambda(0.1).and_stop())
            .run(&start, algorithm)
            .expect("fold curve run");
        assert!(result.stop.is_success(), "{}", result.stop);
        let point = result
            .branch
            .lambda_points()
            .next()
            .map(|p| curve.lambda(&p.solution));
        point.expect("ε = 0.1 reached")
    };
    let pc = at(steps(40, Direction::IncreasingLambda));
    let sweep = at(continuation::Algorithm::Sweep(
        continuation::SweepOptions::new(vec![1.0; 20]).with_direction(Direction::IncreasingLambda),
    ));
    let direct = one_parameter(&options, 0.1, 40)
        .folds()
        .next()
        .map(|p| p.lambda)
        .expect("the fold at ε = 0.1");
    assert!((pc - direct).abs() < 1e-8 * direct, "{pc} against {direct}");
    assert!(
        (sweep - direct).abs() < 1e-8 * direct,
        "{sweep} against {direct}"
    );
}
