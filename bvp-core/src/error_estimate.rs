//! Local error indicators of a converged collocation solution.
//!
//! The interpolant S solves the perturbed problem S' = F(s, S) + δ(s). The
//! indicator of interval k is h_k times the root-mean-square defect over the
//! interval, scaled by the tolerance: the residual control of bvp4c and
//! solve_bvp. The mean is the scheme's defect quadrature
//! ([`crate::Scheme`]: five-point Lobatto for order 4, as solve_bvp's, six-point
//! Gauss for order 6), evaluated where the defect does not vanish by
//! construction: order 4's three interior points, since at the nodes S
//! takes y_k and the slope F(s_k, y_k). It is O(h^p) for a scheme of
//! order p, pessimistic by O(1/h) against the true local error, and unlike
//! the integral of δ it cannot vanish by cancellation (for linear problems
//! the collocation quadrature integrates δ to zero exactly). The global
//! error is estimated separately by mesh halving (see the solver).

use crate::collocation::{check_chunks, point_error, Collocation, Iterate};
use crate::error::{Evaluation, SolveError};
use crate::interpolant::{slope_weights, value_weights, IntervalData};
use crate::options::SolverOptions;
use crate::problem::{BvpProblem, Points};
use crate::threading::Pass;

use rayon::prelude::*;

/// Scaled local indicators (1 = at tolerance).
pub(crate) struct ErrorEstimate {
    /// Indicator of each interval.
    pub local: Vec<f64>,
    /// Largest indicator.
    pub max_local: f64,
}

/// Local indicators of the converged iterate `x`, over the components the
/// problem's error control counts ([`crate::BvpFunctions::error_controlled`]);
/// `ypp` is empty for the order-4 scheme. F at all quadrature points is
/// one batch ([`crate::BvpFunctions::ode_batch_controlled`]).
pub(crate) fn estimate(
    problem: &dyn BvpProblem,
    colloc: &mut Collocation,
    x: &Iterate,
    ypp: &[f64],
    lambda: f64,
    opts: &SolverOptions,
) -> Result<ErrorEstimate, SolveError> {
    let n = colloc.dims.n;
    let big_n = colloc.intervals();
    let (nodes, weights) = colloc.scheme.solution_defect_quadrature();
    let q = nodes.len();
    let mut local = vec![0.0; big_n];
    let second = !ypp.is_empty();
    let controlled = controlled_components(problem, n);
    let scheme = colloc.scheme;
    let Collocation {
        mesh,
        point_f,
        quad_s,
        quad_y,
        quad_slope,
        quad_f,
        gates,
        ..
    } = colloc;
    let node_f = &point_f[..(big_n + 1) * n];
    let data = |k: usize| {
        let (r0, r1) = (k * n..(k + 1) * n, (k + 1) * n..(k + 2) * n);
        IntervalData {
            y0: &x.y[r0.clone()],
            yp0: &node_f[r0.clone()],
            ypp0: if second { &ypp[r0.clone()] } else { &[] },
            y1: &x.y[r1.clone()],
            yp1: &node_f[r1.clone()],
            ypp1: if second { &ypp[r1] } else { &[] },
        }
    };
    gates.run(Pass::Estimate, |min_len| -> Result<(), SolveError> {
        quad_s
            .par_chunks_mut(q)
            .zip(quad_y.par_chunks_mut(q * n))
            .zip(quad_slope.par_chunks_mut(q * n))
            .with_min_len(min_len)
            .enumerate()
            .for_each(|(k, ((s, value), slope))| {
                let h = mesh[k + 1] - mesh[k];
                let interval = data(k);
                for (j, theta) in nodes.iter().enumerate() {
                    s[j] = mesh[k] + theta * h;
                    let at = j * n..(j + 1) * n;
                    interval
                        .combine_into(&value_weights(scheme, *theta, h), &mut value[at.clone()]);
                    interval.combine_into(&slope_weights(scheme, *theta, h), &mut slope[at]);
                }
            });
        quad_f.fill(f64::NAN);
        let points = Points::with_min_len(quad_s, quad_y, n, min_len);
        problem
            .ode_batch_controlled(points, &x.params, lambda, quad_f)
            .map_err(|e| point_error(Evaluation::Ode, quad_s, e))?;
        check_chunks(quad_f, n, n, Evaluation::Ode, |i| quad_s[i], min_len)?;
        let (quad_slope, quad_f) = (&*quad_slope, &*quad_f);
        local
            .par_iter_mut()
            .with_min_len(min_len)
            .enumerate()
            .for_each(|(k, out)| {
                let h = mesh[k + 1] - mesh[k];
                let interval = data(k);
                let (slope, f) = (
                    &quad_slope[k * q * n..(k + 1) * q * n],
                    &quad_f[k * q * n..(k + 1) * q * n],
                );
                *out = controlled.iter().fold(0.0f64, |m, &i| {
                    let mut mean_square = 0.0;
                    for (j, wq) in weights.iter().enumerate() {
                        let d = slope[j * n + i] - f[j * n + i];
                        mean_square += wq * d * d;
                    }
                    let scale =
                        opts.atol + opts.rtol * interval.y0[i].abs().max(interval.y1[i].abs());
                    m.max(h * mean_square.sqrt() / scale)
                });
            });
        Ok(())
    })?;
    let max_local = local.iter().fold(0.0f64, |m, v| m.max(*v));
    Ok(ErrorEstimate { local, max_local })
}

/// The components of y whose error the problem's error control counts.
pub(crate) fn controlled_components(problem: &dyn BvpProblem, n: usize) -> Vec<usize> {
    (0..n).filter(|&i| problem.error_controlled(i)).collect()
}
