//! Every augmented problem's Jacobians against central finite differences.

use bvp_core::{
    AdFunctions, AutoDiff, BvpFunctions, Dims, Evaluated, PiecewisePolynomial, Scalar, Scheme,
    Solution, SolveStats,
};

use crate::augment::fd::max_jacobian_error;
use crate::corrector::CorrectorProblem;
use crate::predictor::Combination;
use crate::sweep_problem::SweepProblem;
use crate::tangent::Tangent;
use crate::tangent_problem::{Normalization, TangentProblem};

/// A nonlinear problem with a parameter and λ everywhere.
struct Test;

impl AdFunctions for Test {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 1 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 2.0)
    }
    fn ode<D: Scalar>(&self, s: D, y: &[D], p: &[D], l: D, f: &mut [D]) -> Evaluated {
        f[0] = y[1] + p[0] * y[0] * y[0];
        f[1] = -l * y[0].sin() + p[0] * s + l * l * y[1];
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], p: &[D], l: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0] - p[0] * l;
        g[1] = yb[0] + l * ya[1] * ya[1];
        g[2] = yb[1] * p[0] - l.exp();
        Ok(())
    }
}

fn function(
    d: Dims,
    f: impl Fn(f64) -> [f64; 2],
    df: impl Fn(f64) -> [f64; 2],
    p: Vec<f64>,
) -> Solution {
    let mesh: Vec<f64> = (0..=8).map(|k| k as f64 * 0.25).collect();
    let y = mesh.iter().flat_map(|s| f(*s)).collect();
    let yp = mesh.iter().flat_map(|s| df(*s)).collect();
    Solution {
        scheme: Scheme::Order4,
        lambda: 0.7,
        interval_errors: vec![0.0; mesh.len() - 1],
        function: PiecewisePolynomial {
            dims: d,
            mesh,
            y,
            yp,
            ypp: vec![],
            params: p,
        },
        max_error: 0.0,
        bc_residual: 0.0,
        newton_determinant: None,
        parameter_derivative: None,
        stats: SolveStats::default(),
    }
}

fn fixtures() -> (AutoDiff<Test>, Solution, Tangent) {
    let p = AutoDiff::new(Test);
    let d = p.dims();
    let point = function(d, |s| [s.sin(), 0.5 * s * s], |s| [s.cos(), s], vec![0.3]);
    let v = function(
        d,
        |s| [0.2 * s, (1.0 + s).ln()],
        |s| [0.2, 1.0 / (1.0 + s)],
        vec![-0.4],
    );
    (
        p,
        point,
        Tangent {
            function: v.function,
            tau: 0.6,
            determinant_sign: None,
        },
    )
}

/// (s, x, x(a), x(b), constants).
type Case = (f64, [f64; 3], [f64; 3], [f64; 3], [f64; 3]);

const XS: [Case; 2] = [
    (
        0.37,
        [0.3, -0.2, 0.1],
        [0.5, 0.1, -0.3],
        [-0.1, 0.4, 0.7],
        [0.2, 0.9, 0.0],
    ),
    (
        1.61,
        [-0.8, 0.6, 0.2],
        [1.1, -0.7, 0.4],
        [0.3, 0.3, -0.5],
        [-0.6, 0.25, 0.0],
    ),
];

#[test]
fn tangent_problems_match_finite_differences() {
    let (p, point, prev) = fixtures();
    for norm in [
        Normalization::PseudoArclength(&prev),
        Normalization::Arclength,
    ] {
        let tp = TangentProblem::new(&p, &point, norm).unwrap_or_else(|e| panic!("{e}"));
        for (s, x, xa, xb, q) in XS {
            let q = [q[0], q[1] + 0.5];
            let e =
                max_jacobian_error(&tp, s, &x, &xa, &xb, &q, 0.7).unwrap_or_else(|e| panic!("{e}"));
            assert!(e < 1e-7, "{norm:?}: {e:e}");
        }
    }
}

#[test]
fn corrector_problem_matches_finite_differences() {
    let (p, point, t) = fixtures();
    let mut it = Combination::predictor(&point, 0.7, &t, 0.3);
    it.push(0.5, t.function.clone(), 0.1);
    let cp = CorrectorProblem::new(&p, &it, &t).unwrap_or_else(|e| panic!("{e}"));
    for (s, x, xa, xb, q) in XS {
        let q = [q[0], q[1]];
        let e = max_jacobian_error(&cp, s, &x, &xa, &xb, &q, 0.0).unwrap_or_else(|e| panic!("{e}"));
        assert!(e < 1e-7, "{e:e}");
    }
}

#[test]
fn sweep_problem_matches_finite_differences() {
    let (p, point, t) = fixtures();
    let sp = SweepProblem::new(&p, &point, &t);
    for (s, x, xa, xb, q) in XS {
        let q = [q[0], q[1] + 0.8];
        let e =
            max_jacobian_error(&sp, s, &x, &xa, &xb, &q, 0.45).unwrap_or_else(|e| panic!("{e}"));
        assert!(e < 1e-7, "{e:e}");
    }
}
