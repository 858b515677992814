//! Every augmented problem's Jacobians against central finite differences,
//! its batched evaluations against its per-point ones, and its derivative
//! along a direction against its Jacobians.

use bvp_core::{
    AdFunctions, AutoDiff, Block, BvpFunctions, BvpProblem, Dims, Evaluated, OdeDirection,
    OdeJacobian, PiecewisePolynomial, Points, Scalar, Scheme, Solution, SolveStats,
};

use crate::augment::fd::max_jacobian_error;
use crate::corrector::CorrectorProblem;
use crate::predictor::Combination;
use crate::sweep_problem::SweepProblem;
use crate::tangent::Tangent;
use crate::tangent_problem::{Linearization, Normalization, TangentProblem};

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
        parameter_errors: Vec::new(),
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
        verified: None,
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

/// The batched evaluations of an augmented problem equal its per-point
/// ones exactly, F, F_s and the Jacobians, at the points of `XS`.
fn assert_batch_matches_points<A: BvpProblem>(a: &A, q: &[f64], lambda: f64) {
    let d = a.dims();
    let s: Vec<f64> = XS.iter().map(|c| c.0).collect();
    let y: Vec<f64> = XS.iter().flat_map(|c| c.1).collect();
    let points = Points::new(&s, &y, d.n);
    let mut f = vec![f64::NAN; s.len() * d.n];
    a.ode_batch(points, q, lambda, &mut f)
        .unwrap_or_else(|e| panic!("{}", e.source));
    let len = d.n * (d.n + d.n_params + 1);
    let mut jac = vec![0.0; s.len() * len];
    a.ode_jacobian_batch(points, q, lambda, &mut jac)
        .unwrap_or_else(|e| panic!("{}", e.source));
    let mut fs = vec![f64::NAN; s.len() * d.n];
    a.ode_ds_batch(points, q, lambda, &mut fs)
        .unwrap_or_else(|e| panic!("{}", e.source));
    let mut controlled = vec![f64::NAN; s.len() * d.n];
    a.ode_batch_controlled(points, q, lambda, &mut controlled)
        .unwrap_or_else(|e| panic!("{}", e.source));
    for (i, (full, part)) in f
        .chunks_exact(d.n)
        .zip(controlled.chunks_exact(d.n))
        .enumerate()
    {
        for c in (0..d.n).filter(|&c| a.error_controlled(c)) {
            assert_eq!(
                full[c].to_bits(),
                part[c].to_bits(),
                "point {i}, component {c}"
            );
        }
        assert!(part.iter().all(|v| v.is_finite()), "point {i}: {part:?}");
    }
    for (i, (si, x)) in s.iter().zip(y.chunks_exact(d.n)).enumerate() {
        let mut one = vec![f64::NAN; d.n];
        a.ode(*si, x, q, lambda, &mut one)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(&f[i * d.n..(i + 1) * d.n], &one[..], "F at point {i}");
        let mut scratch = vec![0.0; d.n];
        a.ode_ds(*si, x, q, lambda, &mut one, &mut scratch)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(&fs[i * d.n..(i + 1) * d.n], &one[..], "F_s at point {i}");
        let mut block = vec![0.0; len];
        let (fy, rest) = block.split_at_mut(d.n * d.n);
        let (fp, fl) = rest.split_at_mut(d.n * d.n_params);
        a.ode_jacobian(
            *si,
            x,
            q,
            lambda,
            OdeJacobian {
                dy: Block::new(fy, d.n, d.n),
                dp: Block::new(fp, d.n, d.n_params),
                dlambda: fl,
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            &jac[i * len..(i + 1) * len],
            &block[..],
            "Jacobians at point {i}"
        );
    }
    // The derivative along a direction: the Jacobians times it.
    let dy: Vec<f64> = y
        .iter()
        .enumerate()
        .map(|(k, v)| 0.7 * v - 0.1 * k as f64)
        .collect();
    let dp: Vec<f64> = (0..d.n_params).map(|k| 0.4 - 0.3 * k as f64).collect();
    let direction = OdeDirection {
        y: &dy,
        p: &dp,
        lambda: -0.6,
    };
    let mut along = vec![f64::NAN; s.len() * d.n];
    a.ode_directional_batch(points, q, lambda, direction, &mut along)
        .unwrap_or_else(|e| panic!("{}", e.source));
    for (i, (out, j)) in along
        .chunks_exact(d.n)
        .zip(jac.chunks_exact(len))
        .enumerate()
    {
        for (r, o) in out.iter().enumerate() {
            let mut want = j[d.n * (d.n + d.n_params) + r] * direction.lambda;
            let mut scale = want.abs();
            for c in 0..d.n {
                want += j[c * d.n + r] * dy[i * d.n + c];
                scale += (j[c * d.n + r] * dy[i * d.n + c]).abs();
            }
            for c in 0..d.n_params {
                want += j[d.n * d.n + c * d.n + r] * dp[c];
                scale += (j[d.n * d.n + c * d.n + r] * dp[c]).abs();
            }
            assert!(
                (o - want).abs() <= 1e-14 * scale.max(1.0),
                "derivative along a direction at point {i}, row {r}: {o} against {want}"
            );
        }
    }
}

#[test]
fn tangent_problems_match_finite_differences() {
    let (p, point, prev) = fixtures();
    for norm in [
        Normalization::PseudoArclength(&prev),
        Normalization::Arclength,
    ] {
        let lin = Linearization::new(&p, &point).unwrap_or_else(|e| panic!("{e}"));
        let tp = TangentProblem::new(&lin, norm);
        for (s, x, xa, xb, q) in XS {
            let q = [q[0], q[1] + 0.5];
            let e =
                max_jacobian_error(&tp, s, &x, &xa, &xb, &q, 0.7).unwrap_or_else(|e| panic!("{e}"));
            assert!(e < 1e-7, "{norm:?}: {e:e}");
        }
        assert_batch_matches_points(&tp, &[0.3, 0.9], 0.7);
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
    assert_batch_matches_points(&cp, &[0.3, 0.4], 0.0);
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
    assert_batch_matches_points(&sp, &[0.3, 1.2], 0.45);
}
