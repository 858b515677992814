//! Properties of the tangents (C.12) and (D.2) on random linear and mildly
//! nonlinear BVPs with random boundary conditions.

use std::sync::atomic::{AtomicUsize, Ordering};

use bvp_core::{
    uniform_mesh, AdFunctions, AutoDiff, BcJacobian, BvpFunctions, BvpProblem, Dims, Evaluated,
    InitialGuess, OdeJacobian, PointError, Points, Scalar, Scheme, Solution, Solver, SolverOptions,
};
use continuation::*;

use proptest::prelude::*;

/// y' = A y + λ b + ε sin(y₀) e₀; y₀(0) + r₁ y₁(0) = λ c₀, r₂ y₀(1) + y₁(1) = λ c₁.
#[derive(Clone, Debug)]
struct Random {
    a: [f64; 4],
    b: [f64; 2],
    eps: f64,
    r: [f64; 2],
    c: [f64; 2],
}

impl AdFunctions for Random {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, _s: D, y: &[D], _p: &[D], l: D, f: &mut [D]) -> Evaluated {
        let a = &self.a;
        f[0] = y[0] * a[0] + y[1] * a[1] + l * self.b[0] + y[0].sin() * self.eps;
        f[1] = y[0] * a[2] + y[1] * a[3] + l * self.b[1];
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], l: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0] + ya[1] * self.r[0] - l * self.c[0];
        g[1] = yb[0] * self.r[1] + yb[1] - l * self.c[1];
        Ok(())
    }
}

fn opts() -> SolverOptions {
    SolverOptions::with_tolerance(Scheme::Order6, 1e-10)
}

fn solve<P: BvpProblem>(p: &P, lambda: f64) -> Option<Solution> {
    let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
    Solver::new(opts())
        .solve(
            p,
            lambda,
            InitialGuess::Function {
                mesh: uniform_mesh(0.0, 1.0, 8),
                y: &zero,
                params: vec![],
            },
        )
        .ok()
}

fn sol_diff(a: &Solution, b: &Solution, s: f64) -> [f64; 2] {
    let (x, y) = (a.eval(s), b.eval(s));
    [x[0] - y[0], x[1] - y[1]]
}

fn unit(x: f64) -> impl Strategy<Value = f64> {
    -x..x
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    #[test]
    fn tangents_are_unit_tangents_of_the_linearized_bvp(
        a in prop::array::uniform4(unit(1.5)),
        b in prop::array::uniform2(unit(1.0)),
        eps in 0.0..0.3f64,
        r in prop::array::uniform2(unit(0.5)),
        c in prop::array::uniform2(0.2..1.0f64),
        lambda in 0.1..1.0f64,
    ) {
        let rp = Random { a, b, eps, r, c };
        let p = AutoDiff::new(rp.clone());
        let h = 1e-4;
        let (Some(y0), Some(yp), Some(ym), Some(y2)) =
            (solve(&p, lambda), solve(&p, lambda + h), solve(&p, lambda - h), solve(&p, lambda + 0.1))
        else {
            return Err(TestCaseError::reject("singular BVP"));
        };
        let mut solver = Solver::new(opts());
        let t = unit_tangent(&p, &y0, None, &mut solver).map_err(|e| TestCaseError::fail(e.to_string()))?;
        // Unit (C.4) norm, (D.1).
        prop_assert!((t.norm().unwrap() - 1.0).abs() < 1e-8, "‖t‖ = {}", t.norm().unwrap());
        prop_assume!(t.tau.abs() > 1e-3);
        // The linearized boundary conditions.
        let (va, vb) = (t.function.eval(0.0), t.function.eval(1.0));
        prop_assert!((va[0] + r[0] * va[1] - c[0] * t.tau).abs() < 1e-9);
        prop_assert!((r[1] * vb[0] + vb[1] - c[1] * t.tau).abs() < 1e-9);
        // The linearized ODE: v/τ is dy/dλ, compared with a central
        // difference of solutions (error O(h²) ≈ 1e-8 plus solver tolerance).
        for s in [0.0, 0.3, 0.5, 0.8, 1.0] {
            let d = sol_diff(&yp, &ym, s);
            let v = t.function.eval(s);
            for i in 0..2 {
                let fd = d[i] / (2.0 * h);
                prop_assert!((v[i] / t.tau - fd).abs() < 1e-5 * (1.0 + fd.abs()), "s = {s}: {} vs {fd}", v[i] / t.tau);
            }
        }
        // (C.12) from t satisfies (C.11) and normalizes to t.
        let mut tc = pseudo_arclength_tangent(&p, &y0, &t, &mut solver).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert!((t.dot(&tc).unwrap() - 1.0).abs() < 1e-8);
        let k = tc.norm().unwrap();
        tc.scale(1.0 / k);
        prop_assert!((tc.tau - t.tau).abs() < 1e-7);
        prop_assert!((tc.dot(&t).unwrap() - 1.0).abs() < 1e-8);
        // Direction (D.10)-(D.12): orient t along the secant to the point at
        // λ + 0.1; the next tangent oriented by (D.11) has ⟨t, t₂⟩ > 0 and
        // points along the secant too.
        // ⟨u, (y2 − y0, 0.1)⟩, exact for the interpolants.
        let secant_dot =
            |u: &Tangent| -> f64 {
                point_dot(&u.function, u.tau, &y2.function, 0.1).unwrap()
                    - point_dot(&u.function, 0.0, &y0.function, 0.0).unwrap()
            };
        let mut t1 = t.clone();
        if secant_dot(&t1) < 0.0 { t1.scale(-1.0); }
        let mut t2 = unit_tangent(&p, &y2, Some(&t1), &mut solver).map_err(|e| TestCaseError::fail(e.to_string()))?;
        if t1.dot(&t2).unwrap() < 0.0 { t2.scale(-1.0); }
        prop_assert!(t1.dot(&t2).unwrap() > 0.0);
        prop_assert!(secant_dot(&t2) > 0.0);
    }
}

/// A problem that counts the evaluations of its Jacobians, batched and
/// per point.
struct Counted<P> {
    inner: P,
    batches: AtomicUsize,
    points: AtomicUsize,
}

impl<P: BvpProblem> BvpFunctions for Counted<P> {
    fn dims(&self) -> Dims {
        self.inner.dims()
    }
    fn interval(&self) -> (f64, f64) {
        self.inner.interval()
    }
    fn ode(&self, s: f64, y: &[f64], p: &[f64], l: f64, f: &mut [f64]) -> Evaluated {
        self.inner.ode(s, y, p, l, f)
    }
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], l: f64, g: &mut [f64]) -> Evaluated {
        self.inner.bc(ya, yb, p, l, g)
    }
}

impl<P: BvpProblem> BvpProblem for Counted<P> {
    fn ode_jacobian(
        &self,
        s: f64,
        y: &[f64],
        p: &[f64],
        l: f64,
        jac: OdeJacobian<'_>,
    ) -> Evaluated {
        self.points.fetch_add(1, Ordering::Relaxed);
        self.inner.ode_jacobian(s, y, p, l, jac)
    }
    fn bc_jacobian(
        &self,
        ya: &[f64],
        yb: &[f64],
        p: &[f64],
        l: f64,
        jac: BcJacobian<'_>,
    ) -> Evaluated {
        self.inner.bc_jacobian(ya, yb, p, l, jac)
    }
    fn ode_jacobian_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        l: f64,
        jac: &mut [f64],
    ) -> Result<(), PointError> {
        self.batches.fetch_add(1, Ordering::Relaxed);
        self.inner.ode_jacobian_batch(points, p, l, jac)
    }
}

/// (C.14)'s coefficients are the user's Jacobians at the point, the same in
/// every solve of a tangent there: (D.2) from (C.12), Newton's method over
/// several passes each, evaluates them in three batched calls, at the
/// collocation points and at the nodes shifted either way for the sixth
/// order's F_s, and never point by point, when the problem's directional
/// derivative is not cheap (the wrapper here does not say it is).
#[test]
fn a_unit_tangent_evaluates_the_jacobians_at_each_point_once() {
    let p = AutoDiff::new(Random {
        a: [0.3, 1.1, -0.8, 0.2],
        b: [0.5, -0.4],
        eps: 0.25,
        r: [0.3, -0.2],
        c: [0.6, 0.8],
    });
    let (Some(y0), Some(y1)) = (solve(&p, 0.5), solve(&p, 0.6)) else {
        panic!("the test problem is singular");
    };
    let mut solver = Solver::new(opts());
    let previous = unit_tangent(&p, &y0, None, &mut solver).unwrap_or_else(|e| panic!("{e}"));
    let counted = Counted {
        inner: p,
        batches: AtomicUsize::new(0),
        points: AtomicUsize::new(0),
    };
    let t =
        unit_tangent(&counted, &y1, Some(&previous), &mut solver).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(counted.batches.load(Ordering::Relaxed), 3);
    assert_eq!(counted.points.load(Ordering::Relaxed), 0);
    // Newton on (D.2) ran, and its answer is a unit tangent.
    assert!((t.norm().unwrap_or(f64::NAN) - 1.0).abs() < 1e-8);
    // AutoDiff's own problem takes F_s's linearization along the tangent
    // instead of from the Jacobians at the shifted nodes: the same tangent
    // to rounding.
    let direct = unit_tangent(&counted.inner, &y1, Some(&previous), &mut solver)
        .unwrap_or_else(|e| panic!("{e}"));
    for (a, b) in direct.function.y.iter().zip(&t.function.y) {
        assert!((a - b).abs() < 1e-13, "{a} against {b}");
    }
    assert!((direct.tau - t.tau).abs() < 1e-13);
}
