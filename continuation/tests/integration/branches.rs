//! A closed-form branch, checkpoint/resume, and branches that end.

use crate::common::*;
use bvp_core::{
    uniform_mesh, AdFunctions, AutoDiff, Dims, Evaluated, InitialGuess, Linearity, Scalar, Scheme,
    Solution, Solver,
};
use continuation::*;

/// u'' = −(λ + λ³) π² sin(πs), u(0) = u(1) = 0, p = u'(0): the exact branch
/// is u = (λ + λ³) sin(πs), p = π(λ + λ³).
struct Cubic;

impl AdFunctions for Cubic {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 1 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, s: D, y: &[D], _p: &[D], l: D, f: &mut [D]) -> Evaluated {
        let pi = std::f64::consts::PI;
        f[0] = y[1];
        f[1] = -(l + l * l * l) * (s * pi).sin() * (pi * pi);
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], p: &[D], _l: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0];
        g[1] = yb[0];
        g[2] = ya[1] - p[0];
        Ok(())
    }
    fn linearity(&self) -> Linearity {
        Linearity::Linear
    }
}

fn solve_at<P: bvp_core::BvpProblem>(p: &P, lambda: f64, scheme: Scheme, np: usize) -> Solution {
    let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
    Solver::new(options(scheme))
        .solve(
            p,
            lambda,
            InitialGuess::Function {
                mesh: uniform_mesh(0.0, 1.0, 10),
                y: &zero,
                params: vec![0.0; np],
            },
        )
        .expect("start solution")
}

#[test]
fn every_point_lies_on_the_exact_branch() {
    let p = AutoDiff::new(Cubic);
    let pi = std::f64::consts::PI;
    for scheme in [Scheme::Order4, Scheme::Order6] {
        let start = solve_at(&p, -0.5, scheme, 1);
        let cont = Continuation::new(&p, options(scheme))
            .quiet(true)
            .monitor("u(1/2)", |s| s.eval(0.5)[0]);
        let a = completed(cont.run(&start, sweep(vec![0.6; 6], Direction::Forward)));
        let b = completed(cont.run(&start, predictor_corrector(8)));
        for branch in [&a, &b] {
            let last = branch.points.last().map(|q| q.lambda).unwrap_or(f64::NAN);
            assert!(last > 0.0, "the branch advanced in λ (reached {last})");
            for q in &branch.points {
                let c = q.lambda + q.lambda.powi(3);
                assert!(
                    (q.monitors[0] - c).abs() < 1e-7 * c.abs().max(1.0),
                    "u(1/2) at λ = {}",
                    q.lambda
                );
                assert!(
                    (q.solution.function.params[0] - pi * c).abs() < 1e-7 * c.abs().max(1.0),
                    "p at λ = {}",
                    q.lambda
                );
            }
        }
        // σ means what it means in (D.13) with p counted over [0, 1]: the
        // projection of the chord between consecutive points on the exact
        // unit tangent at the first is σ. With u = c sin, u' = cπ cos,
        // p = cπ: ‖(c φ)‖² = c²(½ + π²/2 + π²) = c² K.
        let k2 = 0.5 + 1.5 * pi * pi;
        for w in a.points.windows(2) {
            let (l0, l1) = (w[0].lambda, w[1].lambda);
            let (c0, c1) = (l0 + l0.powi(3), l1 + l1.powi(3));
            let dc = 1.0 + 3.0 * l0 * l0;
            let proj = ((c1 - c0) * dc * k2 + (l1 - l0)) / (dc * dc * k2 + 1.0).sqrt();
            assert!(
                (proj - w[1].sigma).abs() < 1e-6 * w[1].sigma,
                "projection {proj} vs σ {}",
                w[1].sigma
            );
        }
    }
}

fn same_points(a: &[BranchPoint], b: &[BranchPoint]) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.lambda, y.lambda);
        assert_eq!(x.sigma, y.sigma);
        assert_eq!(x.solution.function.mesh, y.solution.function.mesh);
        assert_eq!(x.solution.function.y, y.solution.function.y);
    }
}

/// A run interrupted after k points (its stepper dropped) and resumed from
/// its checkpoint gives the same points as an uninterrupted one, for both
/// algorithms, and its branch file round-trips.
#[test]
fn checkpoint_resume_reproduces_the_uninterrupted_run() {
    let p = bratu();
    let start = bratu_start(Scheme::Order6);
    let dir = std::env::temp_dir().join(format!("contbvp-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let k = 3;
    for (name, algorithm) in [
        ("sweep", sweep(vec![1.0; 6], Direction::Forward)),
        ("pc", predictor_corrector(6)),
    ] {
        let full = completed(
            Continuation::new(&p, options(Scheme::Order6))
                .quiet(true)
                .event(Event::lambda(3.0))
                .run(&start, algorithm.clone()),
        );
        let path = dir.join(format!("{name}.json"));
        let cont = Continuation::new(&p, options(Scheme::Order6))
            .quiet(true)
            .event(Event::lambda(3.0))
            .checkpoint(&path);
        let mut stepper = cont.start(&start, algorithm).expect("start");
        for _ in 0..k {
            assert!(stepper.next().is_some(), "{name}: step");
        }
        drop(stepper);
        let mut resumed = cont.resume(&path).expect("resume");
        for _ in resumed.by_ref() {}
        let resumed = resumed.finish();
        assert!(resumed.stop.is_success(), "{name}: {}", resumed.stop);
        same_points(&full.points, &resumed.branch.points);
        assert_eq!(full.special.len(), resumed.branch.special.len());
        for (x, y) in full.special.iter().zip(&resumed.branch.special) {
            assert_eq!(x.lambda, y.lambda);
        }
        // The branch file round-trips.
        let back = Branch::from_json(&resumed.branch.to_json().expect("json")).expect("parse");
        same_points(&back.points, &resumed.branch.points);
        assert_eq!(
            resumed.branch.to_csv().lines().count(),
            1 + resumed.branch.points.len() + resumed.branch.special.len()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// u'' = 0, u(0) = 0, u(1) = √(1 − λ): the branch λ = 1 − u(1)² ends at
/// λ = 1 (beyond it G is not real).
struct Ends;

impl AdFunctions for Ends {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, _s: D, y: &[D], _p: &[D], _l: D, f: &mut [D]) -> Evaluated {
        f[0] = y[1];
        f[1] = D::from(0.0);
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], l: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0];
        g[1] = yb[0] - (-l + 1.0).sqrt();
        Ok(())
    }
}

#[test]
fn a_branch_that_ends_returns_the_branch_so_far() {
    let p = AutoDiff::new(Ends);
    let start = solve_at(&p, 0.0, Scheme::Order4, 0);
    let cont = Continuation::new(&p, options(Scheme::Order4)).quiet(true);
    let pc = Algorithm::PredictorCorrector(PredictorCorrectorOptions {
        max_steps: 100,
        direction: Direction::IncreasingLambda,
        ..PredictorCorrectorOptions::default()
    });
    for algorithm in [pc, sweep(vec![0.5; 100], Direction::IncreasingLambda)] {
        let result = cont.run(&start, algorithm).expect("starts");
        eprintln!("{}", result.stop);
        assert!(
            matches!(result.stop, StopReason::StepFloor { .. }),
            "{}",
            result.stop
        );
        assert!(result.branch.points.len() > 2);
        let last = result
            .branch
            .points
            .last()
            .map(|q| q.lambda)
            .unwrap_or(f64::NAN);
        assert!(last > 0.9 && last <= 1.0, "ended at λ = {last}");
    }
}
