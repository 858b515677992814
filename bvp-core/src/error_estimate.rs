//! Local error indicators of a converged collocation solution.
//!
//! The interpolant S solves the perturbed problem S' = F(s, S) + δ(s). The
//! indicator of interval k is h_k times the root-mean-square defect over the
//! interval (six-point Gauss quadrature), scaled by the tolerance: the
//! residual control of bvp4c and solve_bvp. It is O(h^p) for a scheme of
//! order p, pessimistic by O(1/h) against the true local error, and unlike
//! the integral of δ it cannot vanish by cancellation (for linear problems
//! the collocation quadrature integrates δ to zero exactly). The global
//! error is estimated separately by mesh halving (see the solver).

use crate::collocation::{Collocation, Iterate};
use crate::error::{Evaluation, SolveError};
use crate::interpolant::{hermite_weights, IntervalData};
use crate::options::SolverOptions;
use crate::problem::BvpProblem;
use crate::quadrature::{GAUSS6_NODES, GAUSS6_WEIGHTS};
use crate::threading::Pass;

use rayon::prelude::*;

/// Scaled local indicators (1 = at tolerance).
pub(crate) struct ErrorEstimate {
    /// Indicator of each interval.
    pub local: Vec<f64>,
    /// Largest indicator.
    pub max_local: f64,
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
        problem
            .ode_ds(
                colloc.mesh[k],
                &x.y[k * n..(k + 1) * n],
                &x.params,
                lambda,
                out,
                &mut scratch,
            )
            .map_err(|source| SolveError::Problem {
                evaluation: Evaluation::OdeDs,
                s: colloc.mesh[k],
                source,
            })?;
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

/// Local indicators of the converged iterate `x`; `ypp` is empty for
/// the order-4 scheme.
pub(crate) fn estimate<P: BvpProblem + ?Sized>(
    problem: &P,
    colloc: &mut Collocation,
    x: &Iterate,
    ypp: &[f64],
    lambda: f64,
    opts: &SolverOptions,
) -> Result<ErrorEstimate, SolveError> {
    let n = colloc.dims.n;
    let big_n = colloc.intervals();
    let mut local = vec![0.0; big_n];
    let second = !ypp.is_empty();
    let (mesh, node_f, scheme) = (&colloc.mesh, &colloc.node_f, colloc.scheme);
    let indicator = |k: usize, scratch: &mut [Vec<f64>; 4]| -> Result<f64, SolveError> {
        let [value, slope, f, mean_square] = scratch;
        let h = mesh[k + 1] - mesh[k];
        let (r0, r1) = (k * n..(k + 1) * n, (k + 1) * n..(k + 2) * n);
        let data = IntervalData {
            y0: &x.y[r0.clone()],
            yp0: &node_f[r0.clone()],
            ypp0: if second { &ypp[r0.clone()] } else { &[] },
            y1: &x.y[r1.clone()],
            yp1: &node_f[r1.clone()],
            ypp1: if second { &ypp[r1] } else { &[] },
        };
        mean_square.fill(0.0);
        for (theta, wq) in GAUSS6_NODES.iter().zip(GAUSS6_WEIGHTS) {
            let s = mesh[k] + theta * h;
            let w = hermite_weights(scheme, *theta, h);
            data.eval(&w, Some(value), Some(slope));
            f.fill(f64::NAN);
            problem
                .ode(s, value, &x.params, lambda, f)
                .map_err(|source| SolveError::Problem {
                    evaluation: Evaluation::Ode,
                    s,
                    source,
                })?;
            if let Some(component) = f.iter().position(|v| !v.is_finite()) {
                return Err(SolveError::NonFinite {
                    evaluation: Evaluation::Ode,
                    s,
                    component,
                });
            }
            for i in 0..n {
                let d = slope[i] - f[i];
                mean_square[i] += wq * d * d;
            }
        }
        Ok((0..n).fold(0.0f64, |m, i| {
            let scale = opts.atol + opts.rtol * data.y0[i].abs().max(data.y1[i].abs());
            m.max(h * mean_square[i].sqrt() / scale)
        }))
    };
    let failed = colloc.gates.run(Pass::Estimate, |min_len| {
        local
            .par_iter_mut()
            .with_min_len(min_len)
            .enumerate()
            .map_init(
                || std::array::from_fn(|_| vec![0.0; n]),
                |scratch, (k, out)| match indicator(k, scratch) {
                    Ok(v) => {
                        *out = v;
                        None
                    }
                    Err(e) => Some((k, e)),
                },
            )
            .flatten()
            .min_by_key(|(k, _)| *k)
    });
    if let Some((_, e)) = failed {
        return Err(e);
    }
    let max_local = local.iter().fold(0.0f64, |m, v| m.max(*v));
    Ok(ErrorEstimate { local, max_local })
}
