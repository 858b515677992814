//! Local and global error estimates of a converged collocation solution.
//!
//! The interpolant S solves the perturbed problem S' = F(s, S) + δ(s). Its
//! integral residual on interval k, ρ_k = ∫ δ ds = S(s_{k+1}) − S(s_k) −
//! ∫ F(s, S(s)) ds, is evaluated with six-point Gauss quadrature; it is of the
//! order of the scheme's local truncation error, O(h^{p+1}), and is the local
//! error indicator. The global error E = y − S at the nodes solves, to first
//! order, the linearized problem with ρ as the node-row residual, so
//! E = −J⁻¹[G(S); ρ] costs one back-substitution with the Newton
//! factorization and accounts for how the problem propagates local errors.

use crate::collocation::{Collocation, Iterate, Residual};
use crate::error::{Evaluation, SolveError};
use crate::interpolant::{hermite_weights, IntervalData};
use crate::options::SolverOptions;
use crate::problem::BvpProblem;
use crate::quadrature::{GAUSS6_NODES, GAUSS6_WEIGHTS};

/// Scaled error estimates (1 = at tolerance).
pub(crate) struct ErrorEstimate {
    /// Local estimate of each interval.
    pub local: Vec<f64>,
    /// Largest local estimate.
    pub max_local: f64,
    /// Global estimate, max over nodes, components and parameters.
    pub global: f64,
}

/// y'' = F_s + F_y F at every node (for the quintic interpolant).
pub(crate) fn second_derivatives<P: BvpProblem + ?Sized>(
    problem: &P,
    colloc: &mut Collocation,
    x: &Iterate,
    lambda: f64,
) -> Result<Vec<f64>, SolveError> {
    let n = colloc.dims.n;
    colloc.point_jacobians(problem, x, lambda, true)?;
    let mut ypp = vec![0.0; colloc.mesh.len() * n];
    let mut scratch = vec![0.0; n];
    for k in 0..colloc.mesh.len() {
        let out = &mut ypp[k * n..(k + 1) * n];
        problem.ode_ds(
            colloc.mesh[k],
            &x.y[k * n..(k + 1) * n],
            &x.params,
            lambda,
            out,
            &mut scratch,
        );
        if let Some(component) = out.iter().position(|v| !v.is_finite()) {
            return Err(SolveError::NonFinite {
                evaluation: Evaluation::OdeDs,
                s: colloc.mesh[k],
                component,
            });
        }
        let fy = colloc.node_jacobian(k);
        let f = &colloc.node_f[k * n..(k + 1) * n];
        for (c, fc) in f.iter().enumerate() {
            for i in 0..n {
                out[i] += fy[c * n + i] * fc;
            }
        }
    }
    Ok(ypp)
}

/// Estimates the errors of the converged iterate `x` whose residual is
/// `res`; `ypp` is empty for Lobatto3.
pub(crate) fn estimate<P: BvpProblem + ?Sized>(
    problem: &P,
    colloc: &mut Collocation,
    x: &Iterate,
    ypp: &[f64],
    lambda: f64,
    res: &Residual,
    opts: &SolverOptions,
) -> Result<ErrorEstimate, SolveError> {
    let n = colloc.dims.n;
    let big_n = colloc.intervals();
    let mut rho = Residual {
        bc: res.bc.clone(),
        interior: vec![0.0; res.interior.len()],
        node: vec![0.0; big_n * n],
    };
    let mut local = vec![0.0; big_n];
    let (mut value, mut slope, mut f) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let second = !ypp.is_empty();
    for k in 0..big_n {
        let h = colloc.mesh[k + 1] - colloc.mesh[k];
        let (r0, r1) = (k * n..(k + 1) * n, (k + 1) * n..(k + 2) * n);
        let data = IntervalData {
            y0: &x.y[r0.clone()],
            yp0: &colloc.node_f[r0.clone()],
            ypp0: if second { &ypp[r0.clone()] } else { &[] },
            y1: &x.y[r1.clone()],
            yp1: &colloc.node_f[r1.clone()],
            ypp1: if second { &ypp[r1] } else { &[] },
        };
        let rk = &mut rho.node[k * n..(k + 1) * n];
        for (theta, wq) in GAUSS6_NODES.iter().zip(GAUSS6_WEIGHTS) {
            let s = colloc.mesh[k] + theta * h;
            let w = hermite_weights(colloc.scheme, *theta, h);
            data.eval(&w, Some(&mut value), Some(&mut slope));
            problem.ode(s, &value, &x.params, lambda, &mut f);
            if let Some(component) = f.iter().position(|v| !v.is_finite()) {
                return Err(SolveError::NonFinite {
                    evaluation: Evaluation::Ode,
                    s,
                    component,
                });
            }
            for i in 0..n {
                rk[i] += wq * h * (slope[i] - f[i]);
            }
        }
        local[k] = (0..n).fold(0.0f64, |m, i| {
            let scale = opts.atol + opts.rtol * data.y0[i].abs().max(data.y1[i].abs());
            m.max(rk[i].abs() / scale)
        });
    }
    let mut err = x.zeros_like();
    colloc.solve(&rho, &mut err)?;
    let scaled = |e: &[f64], v: &[f64]| {
        e.iter().zip(v).fold(0.0f64, |m, (e, v)| {
            m.max(e.abs() / (opts.atol + opts.rtol * v.abs()))
        })
    };
    let global = scaled(&err.y, &x.y).max(scaled(&err.params, &x.params));
    let max_local = local.iter().fold(0.0f64, |m, v| m.max(*v));
    Ok(ErrorEstimate {
        local,
        max_local,
        global,
    })
}
