//! The batched evaluations: their defaults give what the per-point
//! functions give, the solver makes one batched call per pass, and a
//! problem that overrides them gets the same solution bit for bit.

use std::sync::atomic::{AtomicUsize, Ordering};

use bvp_core::{
    uniform_mesh, AutoDiff, BcJacobian, Block, BvpFunctions, BvpProblem, Dims, Evaluated,
    Evaluation, InitialGuess, OdeJacobian, PointError, Points, Scheme, SolveError, SolverOptions,
};
use bvp_testset::{Bratu, Eigenvalue};

/// Points spread over [0, 1] with values that vary from point to point.
fn sample_points(count: usize, n: usize) -> (Vec<f64>, Vec<f64>) {
    let s: Vec<f64> = (0..count).map(|i| i as f64 / (count - 1) as f64).collect();
    let y = (0..count * n)
        .map(|k| 0.3 + 0.1 * (k as f64).sin())
        .collect();
    (s, y)
}

#[test]
fn the_default_batches_equal_the_per_point_functions() {
    let problem = AutoDiff::new(Eigenvalue);
    let Dims { n, n_params: np } = problem.dims();
    let (s, y) = sample_points(7, n);
    let p = [2.5];
    let points = Points::new(&s, &y, n);

    let mut f = vec![f64::NAN; s.len() * n];
    problem.ode_batch(points, &p, 0.0, &mut f).unwrap();
    let len = n * (n + np + 1);
    let mut jac = vec![0.0; s.len() * len];
    problem
        .ode_jacobian_batch(points, &p, 0.0, &mut jac)
        .unwrap();
    let mut ds = vec![0.0; s.len() * n];
    problem.ode_ds_batch(points, &p, 0.0, &mut ds).unwrap();

    for (i, &si) in s.iter().enumerate() {
        let yi = &y[i * n..(i + 1) * n];
        let mut fi = vec![0.0; n];
        problem.ode(si, yi, &p, 0.0, &mut fi).unwrap();
        assert_eq!(fi, f[i * n..(i + 1) * n]);

        let mut ji = vec![0.0; len];
        let (fy, rest) = ji.split_at_mut(n * n);
        let (fp, dl) = rest.split_at_mut(n * np);
        problem
            .ode_jacobian(
                si,
                yi,
                &p,
                0.0,
                OdeJacobian {
                    dy: Block::new(fy, n, n),
                    dp: Block::new(fp, n, np),
                    dlambda: dl,
                },
            )
            .unwrap();
        assert_eq!(ji, jac[i * len..(i + 1) * len]);

        let (mut di, mut scratch) = (vec![0.0; n], vec![0.0; n]);
        problem
            .ode_ds(si, yi, &p, 0.0, &mut di, &mut scratch)
            .unwrap();
        assert_eq!(di, ds[i * n..(i + 1) * n]);
    }
}

#[test]
fn a_default_batch_reports_the_failing_point_with_the_smallest_s() {
    let failing = bvp_core::from_closures(
        Dims { n: 1, n_params: 0 },
        (0.0, 1.0),
        |s, _y, _p, _l, f| {
            if s > 0.4 {
                return Err(format!("undefined at {s}"));
            }
            f[0] = 1.0;
            Ok(())
        },
        |ya, _yb, _p, _l, g| g[0] = ya[0],
    );
    let s = [0.9, 0.5, 0.1, 0.7];
    let y = [0.0; 4];
    let mut f = [f64::NAN; 4];
    let err = failing
        .ode_batch(Points::new(&s, &y, 1), &[], 0.0, &mut f)
        .unwrap_err();
    assert_eq!(err.point, Some(1));
    assert_eq!(err.source.to_string(), "undefined at 0.5");
    assert_eq!(f[2], 1.0);
}

/// A problem whose batched evaluations are overridden: each loops over
/// the points calling the inner problem, and counts its calls; the
/// per-point functions count theirs.
struct Batched<P> {
    inner: P,
    batch_calls: [AtomicUsize; 3],
    point_calls: AtomicUsize,
}

impl<P> Batched<P> {
    fn new(inner: P) -> Self {
        Self {
            inner,
            batch_calls: Default::default(),
            point_calls: AtomicUsize::new(0),
        }
    }

    fn calls(&self) -> [usize; 4] {
        let [f, j, ds] = &self.batch_calls;
        [f, j, ds, &self.point_calls].map(|c| c.load(Ordering::Relaxed))
    }
}

impl<P: BvpProblem> BvpFunctions for Batched<P> {
    fn dims(&self) -> Dims {
        self.inner.dims()
    }
    fn interval(&self) -> (f64, f64) {
        self.inner.interval()
    }
    fn ode(&self, s: f64, y: &[f64], p: &[f64], lambda: f64, f: &mut [f64]) -> Evaluated {
        self.point_calls.fetch_add(1, Ordering::Relaxed);
        self.inner.ode(s, y, p, lambda, f)
    }
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], lambda: f64, g: &mut [f64]) -> Evaluated {
        self.inner.bc(ya, yb, p, lambda, g)
    }
    fn ode_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        f: &mut [f64],
    ) -> Result<(), PointError> {
        self.batch_calls[0].fetch_add(1, Ordering::Relaxed);
        let n = points.n();
        for (i, (&s, out)) in points.s().iter().zip(f.chunks_exact_mut(n)).enumerate() {
            self.inner
                .ode(s, &points.y()[i * n..(i + 1) * n], p, lambda, out)
                .map_err(PointError::batch)?;
        }
        Ok(())
    }
}

impl<P: BvpProblem> BvpProblem for Batched<P> {
    fn ode_jacobian(
        &self,
        s: f64,
        y: &[f64],
        p: &[f64],
        lambda: f64,
        jac: OdeJacobian<'_>,
    ) -> Evaluated {
        self.point_calls.fetch_add(1, Ordering::Relaxed);
        self.inner.ode_jacobian(s, y, p, lambda, jac)
    }
    fn bc_jacobian(
        &self,
        ya: &[f64],
        yb: &[f64],
        p: &[f64],
        lambda: f64,
        jac: BcJacobian<'_>,
    ) -> Evaluated {
        self.inner.bc_jacobian(ya, yb, p, lambda, jac)
    }
    fn ode_jacobian_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        jac: &mut [f64],
    ) -> Result<(), PointError> {
        self.batch_calls[1].fetch_add(1, Ordering::Relaxed);
        self.inner.ode_jacobian_batch(
            Points::new(points.s(), points.y(), points.n()),
            p,
            lambda,
            jac,
        )
    }
    fn ode_ds_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        self.batch_calls[2].fetch_add(1, Ordering::Relaxed);
        self.inner.ode_ds_batch(points, p, lambda, out)
    }
}

#[test]
fn an_overridden_batch_is_called_once_per_pass_and_changes_nothing() {
    for scheme in [Scheme::Order4, Scheme::Order6] {
        let opts = SolverOptions::with_tolerance(scheme, 1e-8);
        let guess = |_s: f64, y: &mut [f64]| {
            y[0] = 0.1;
            y[1] = 1.0;
        };
        let solve = |problem: &dyn Fn(InitialGuess<'_>) -> Result<_, SolveError>| {
            problem(InitialGuess::Function {
                mesh: uniform_mesh(0.0, 1.0, 10),
                y: &guess,
                params: vec![8.0],
            })
            .unwrap()
        };
        let plain = AutoDiff::new(Eigenvalue);
        let batched = Batched::new(AutoDiff::new(Eigenvalue));
        let reference = solve(&|g| bvp_core::solve(&plain, 0.0, g, &opts));
        let sol = solve(&|g| bvp_core::solve(&batched, 0.0, g, &opts));
        assert_eq!(sol.function.y, reference.function.y);
        assert_eq!(sol.function.yp, reference.function.yp);
        assert_eq!(sol.function.ypp, reference.function.ypp);
        assert_eq!(sol.function.params, reference.function.params);
        assert_eq!(sol.interval_errors, reference.interval_errors);

        // One batch of F per residual and per error estimate (one per
        // converged mesh); one of the Jacobians per Jacobian evaluation and,
        // for order 6, per second-derivative pass; no per-point calls.
        let estimates = sol
            .stats
            .mesh_history
            .iter()
            .filter(|m| m.max_local_error.is_some())
            .count();
        let sixth = usize::from(scheme == Scheme::Order6);
        assert_eq!(
            batched.calls(),
            [
                sol.stats.residual_evaluations + estimates,
                sol.stats.jacobian_evaluations + sixth * estimates,
                sixth * estimates,
                0
            ],
            "{scheme:?}"
        );
    }
}

/// A batch error without a point is reported at the pass's first point,
/// with the problem's error as its source.
#[test]
fn a_batch_error_without_a_point_stops_the_solve_at_the_first_point() {
    struct Refuses(AutoDiff<Bratu>);
    impl BvpFunctions for Refuses {
        fn dims(&self) -> Dims {
            self.0.dims()
        }
        fn interval(&self) -> (f64, f64) {
            self.0.interval()
        }
        fn ode(&self, s: f64, y: &[f64], p: &[f64], lambda: f64, f: &mut [f64]) -> Evaluated {
            self.0.ode(s, y, p, lambda, f)
        }
        fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], l: f64, g: &mut [f64]) -> Evaluated {
            self.0.bc(ya, yb, p, l, g)
        }
        fn ode_batch(
            &self,
            _points: Points<'_>,
            _p: &[f64],
            _lambda: f64,
            _f: &mut [f64],
        ) -> Result<(), PointError> {
            Err(PointError::batch("refused"))
        }
    }
    let problem = bvp_core::FiniteDiff::new(Refuses(AutoDiff::new(Bratu)));
    let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
    let err = bvp_core::solve(
        &problem,
        1.0,
        InitialGuess::Function {
            mesh: uniform_mesh(0.0, 1.0, 4),
            y: &zero,
            params: vec![],
        },
        &SolverOptions::default(),
    )
    .unwrap_err();
    match err {
        SolveError::Problem {
            evaluation,
            s,
            source,
        } => {
            assert_eq!(evaluation, Evaluation::Ode);
            assert_eq!(s, 0.0);
            assert_eq!(source.to_string(), "refused");
        }
        other => panic!("{other}"),
    }
}
