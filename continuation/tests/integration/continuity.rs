//! The path follower stays on its branch: a problem whose branches are
//! translates of each other, on which long steps provably converge on a
//! neighbour unless the continuity checks reject them; the catenary's fold;
//! starts that are not solutions; a branch that becomes singular, on which
//! the work budget keeps every step cheap.

use crate::common::*;
use bvp_core::{
    uniform_mesh, AdFunctions, AutoDiff, Dims, Evaluated, InitialGuess, Scalar, Scheme, Solution,
};
use bvp_testset::Catenary;
use continuation::*;

/// y' = 0, sin(π (y(0) − φ(λ))) = 0 with φ(λ) = 2 cos λ: the solutions are
/// the constants y = φ(λ) + k, one branch for every integer k, translates
/// of each other by 1 in the (C.4) norm. The branch a point lies on is
/// y − φ(λ), an integer that cannot change along a branch.
struct Sheets;

fn phi(lambda: f64) -> f64 {
    2.0 * lambda.cos()
}

impl AdFunctions for Sheets {
    fn dims(&self) -> Dims {
        Dims { n: 1, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, _s: D, _y: &[D], _p: &[D], _l: D, f: &mut [D]) -> Evaluated {
        f[0] = D::from(0.0);
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], _yb: &[D], _p: &[D], l: D, g: &mut [D]) -> Evaluated {
        g[0] = ((ya[0] - l.cos() * 2.0) * std::f64::consts::PI).sin();
        Ok(())
    }
}

/// The sheet k = y − φ(λ) a solution lies on.
fn sheet(s: &Solution) -> f64 {
    s.eval(0.5)[0] - phi(s.lambda)
}

fn sheets_start(lambda: f64) -> Solution {
    let y = move |_s: f64, out: &mut [f64]| out[0] = phi(lambda);
    match bvp_core::solve(
        &AutoDiff::new(Sheets),
        lambda,
        InitialGuess::Function {
            mesh: uniform_mesh(0.0, 1.0, 4),
            y: &y,
            params: vec![],
        },
        &options(Scheme::Order4),
    ) {
        Ok(s) => s,
        Err(e) => panic!("start: {e}"),
    }
}

/// The sheets every point of `branch` lies on, rounded.
fn sheets_of(branch: &Branch) -> Vec<i64> {
    branch
        .points
        .iter()
        .map(|p| {
            let k = sheet(&p.solution);
            assert!((k - k.round()).abs() < 1e-6, "not on any sheet: {k}");
            k.round() as i64
        })
        .collect()
}

/// Algorithm 1 with long steps, σ = 2, from the crest.
fn long_pc_steps() -> Algorithm {
    Algorithm::PredictorCorrector(PredictorCorrectorOptions {
        max_steps: 12,
        initial_step: 2.0,
        max_step: 2.0,
        direction: Direction::IncreasingLambda,
        ..PredictorCorrectorOptions::default()
    })
}

fn pac_with(continuity: ContinuityOptions) -> Branch {
    let p = AutoDiff::new(Sheets);
    let start = sheets_start(0.0);
    let result = Continuation::new(&p, options(Scheme::Order4))
        .quiet(true)
        .continuity(continuity)
        .run(&start, long_pc_steps());
    completed(result)
}

fn sweep_with(continuity: ContinuityOptions) -> Branch {
    let p = AutoDiff::new(Sheets);
    let start = sheets_start(0.0);
    let result = Continuation::new(&p, options(Scheme::Order4))
        .quiet(true)
        .continuity(continuity)
        .run(&start, sweep(vec![4.0; 6], Direction::IncreasingLambda));
    completed(result)
}

/// From the crest of y = 2 cos λ, a tangent step of σ = 2 predicts y = 2
/// at λ = 2, where the start's branch has y = 2 cos 2 ≈ −0.83: the sheet
/// k = 3 (y ≈ 2.17) lies nearest, and Newton converges there. With the
/// checks the path turns too much over such a step (61°), and the steps
/// shrink until every point is on the start's sheet.
#[test]
fn long_steps_leave_the_branch_only_without_the_checks() {
    for (name, run) in [
        ("pac", pac_with as fn(ContinuityOptions) -> _),
        ("sweep", sweep_with),
    ] {
        let unchecked = run(ContinuityOptions::off());
        let ks = sheets_of(&unchecked);
        assert!(
            ks.iter().any(|&k| k != 0),
            "{name}: without the checks some step should land on another sheet: {ks:?}"
        );
        let checked = run(ContinuityOptions::default());
        let ks = sheets_of(&checked);
        assert!(
            ks.iter().all(|&k| k == 0),
            "{name}: with the checks every point is on the start's sheet: {ks:?}"
        );
        let last = checked.points.last().map_or(0.0, |p| p.lambda);
        assert!(last > 1.0, "{name}: the checked run advanced (λ = {last})");
        let rejected: usize = checked.points.iter().map(|p| p.diagnostics.rejected).sum();
        assert!(rejected > 0, "{name}: the checks had to reject steps");
        for p in &checked.points[1..] {
            let d = &p.diagnostics;
            let limit = ContinuityOptions::default();
            assert!(d
                .distance_ratio
                .is_some_and(|r| r <= limit.max_distance_ratio));
            assert!(d
                .angle_degrees
                .is_some_and(|a| a <= limit.max_angle_degrees));
        }
    }
}

/// A guard on the sheet index, which cannot change along a branch, keeps
/// the path on its sheet even when the geometric checks would let the jump
/// through.
#[test]
fn a_guard_rejects_a_jump_the_geometry_lets_through() {
    let p = AutoDiff::new(Sheets);
    let start = sheets_start(0.0);
    let loose = ContinuityOptions {
        max_distance_ratio: 10.0,
        max_angle_degrees: 89.0,
        ..ContinuityOptions::default()
    };
    let run = |guarded: bool| {
        let mut c = Continuation::new(&p, options(Scheme::Order4))
            .quiet(true)
            .continuity(loose.clone());
        if guarded {
            c = c.guard("sheet", 0.5, sheet);
        }
        completed(c.run(&start, long_pc_steps()))
    };
    assert!(sheets_of(&run(false)).iter().any(|&k| k != 0));
    assert!(sheets_of(&run(true)).iter().all(|&k| k == 0));
}

fn catenary_start(lambda: f64, scheme: Scheme) -> Solution {
    let c = Catenary::shallow_sag(lambda);
    let y = move |s: f64, out: &mut [f64]| {
        out[0] = c * (lambda * s / c).cosh();
        out[1] = lambda * (lambda * s / c).sinh();
    };
    match bvp_core::solve(
        &AutoDiff::new(Catenary),
        lambda,
        InitialGuess::Function {
            mesh: uniform_mesh(-1.0, 1.0, 10),
            y: &y,
            params: vec![],
        },
        &options(scheme),
    ) {
        Ok(s) => s,
        Err(e) => panic!("catenary start: {e}"),
    }
}

/// The catenary's fold L* = z*/cosh z* located by both algorithms and
/// schemes within the tolerance of a verified constant, and every point on
/// the exact family c cosh(L/c) = 1.
#[test]
fn catenary_fold_is_located_within_the_tolerance() {
    let exact = Catenary::lambda_fold();
    for scheme in [Scheme::Order4, Scheme::Order6] {
        let p = AutoDiff::new(Catenary);
        let start = catenary_start(0.3, scheme);
        let cont = Continuation::new(&p, options(scheme))
            .quiet(true)
            .monitor("sag", |s| s.eval(0.0)[0]);
        let branches = [
            (
                "sweep",
                cont.run(&start, sweep(vec![0.3; 8], Direction::IncreasingLambda)),
            ),
            ("pac", cont.run(&start, predictor_corrector(14))),
        ];
        for (name, branch) in branches {
            let branch = completed(branch);
            let folds: Vec<_> = branch.folds().collect();
            assert_eq!(folds.len(), 1, "{name} {scheme:?}: one fold");
            let err = (folds[0].lambda - exact).abs();
            eprintln!(
                "catenary {name} {scheme:?}: fold at {:.15}, error {err:.2e}",
                folds[0].lambda
            );
            let tolerance = verified_tolerance(exact);
            assert!(
                err < tolerance,
                "{name} {scheme:?}: fold at {} (L* = {exact}, tolerance {tolerance:e})",
                folds[0].lambda
            );
            for q in branch.all_points() {
                let r = Catenary::sag_residual(q.lambda, q.monitors[0]);
                assert!(
                    r.abs() < 1e-7,
                    "{name} {scheme:?}: c cosh(L/c) − 1 = {r} at L = {}",
                    q.lambda
                );
            }
        }
    }
}

/// Past the fold the deep branch's sag goes to zero as L → 0 and the
/// solution's slopes grow without bound: the branch ends. Here the solver
/// may use 500 intervals. The run stops with the branch kept once a step
/// cannot be resolved within them, and no step spends more than its
/// budget: no mesh beyond four times the one it started from.
#[test]
fn a_branch_that_becomes_singular_stops_within_the_budget() {
    let p = AutoDiff::new(Catenary);
    let start = catenary_start(0.3, Scheme::Order6);
    let budget = WorkBudget::default();
    let solver = bvp_core::SolverOptions {
        max_intervals: 500,
        ..options(Scheme::Order6)
    };
    let result = Continuation::new(&p, solver)
        .quiet(true)
        .run(&start, predictor_corrector(200))
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("{}", result.stop);
    assert!(
        matches!(result.stop, StopReason::StepFloor { .. }),
        "the deep branch cannot be followed to L = 0: {}",
        result.stop
    );
    let branch = result.branch;
    assert!(branch.folds().count() == 1, "it passed the fold");
    let last = branch.points.last().map_or(1.0, |q| q.lambda);
    assert!(last < 0.1, "it followed the deep branch down to L = {last}");
    for w in branch.points.windows(2) {
        let (a, b) = (w[0].mesh_intervals, w[1].mesh_intervals);
        let cap = ((budget.mesh_growth * a as f64).ceil() as usize).max(budget.min_intervals);
        assert!(
            b <= 2 * cap,
            "mesh {a} → {b} beyond the budget's cap {cap} (and its halving)"
        );
    }
}

/// A start that is not a solution (u shifted by 0.3, boundary conditions
/// violated) is re-solved before it becomes the first point; one from
/// which no solution can be reached is refused.
#[test]
fn starts_are_checked() {
    let p = bratu();
    let good = bratu_start(Scheme::Order4);
    let mut shifted = good.clone();
    let n = shifted.function.dims.n;
    for k in 0..shifted.function.mesh.len() {
        shifted.function.y[k * n] += 0.3;
    }
    let cont = Continuation::new(&p, options(Scheme::Order4)).quiet(true);
    let branch = completed(cont.run(&shifted, sweep(vec![0.5; 2], Direction::Forward)));
    let first = &branch.points[0].solution;
    let r =
        bvp_core::residuals(&p, first, &options(Scheme::Order4)).unwrap_or_else(|e| panic!("{e}"));
    assert!(r.within(&options(Scheme::Order4)), "{r:?}");
    assert!(
        first.eval(0.5)[0].abs() < 1e-9,
        "re-solved to u = 0 at λ = 0"
    );
    // Bratu has no solution beyond its fold: a start at λ = 4 cannot be
    // re-solved.
    let mut beyond = good.clone();
    beyond.lambda = 4.0;
    for c in [
        cont.run(&beyond, sweep(vec![0.5; 2], Direction::Forward)),
        cont.run(&beyond, predictor_corrector(50)),
    ] {
        assert!(
            matches!(c, Err(ContinuationError::InvalidStart { .. })),
            "{c:?}"
        );
    }
}
