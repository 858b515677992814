//! Damped Newton's method on one mesh, with Deuflhard's affine-invariant
//! natural monotonicity test and optional Jacobian reuse.
//!
//! A trial step x + t·Δx is accepted when the simplified Newton correction
//! at the trial point, computed with the current factorization, contracts:
//! ‖Δx̄‖ ≤ (1 − t/4)‖Δx‖. Entries are scaled by atol + rtol·|x| (|x| the
//! component's magnitude around the node, see [`Scale`]) so that 1 is the
//! error tolerance. The contraction factor θ = ‖Δx̄‖/‖Δx‖ of full steps
//! decides Jacobian reuse (θ small) and stagnation (θ near 1 repeatedly).
//!
//! θ and the damping predictions use the scaled root-mean-square norm, as
//! Deuflhard's NLEQ codes do; the convergence test uses the scaled max norm,
//! so that every entry meets the tolerance. In a max norm θ is decided by
//! one entry, and the entries of a component crossing zero, weighted by
//! nearly 1/atol, held the periodic Duffing case from y = 0 to damped step
//! after damped step.

use crate::collocation::{Collocation, Iterate, NewtonBuffers, Residual};
use crate::error::{NewtonFailure, NewtonRecord, SolveError};
use crate::options::SolverOptions;
use crate::problem::{BvpProblem, Linearity};
use crate::stats::SolveStats;

/// Result of Newton's method on one mesh.
pub(crate) struct NewtonReport {
    pub iterations: usize,
    pub history: Vec<NewtonRecord>,
    pub failure: Option<NewtonFailure>,
}

/// Corrections within this many ulp of the iterate's largest entry are
/// rounding noise of the discrete equations: components near zero (with a
/// tiny atol) cannot be resolved below it, however many iterations run.
pub(crate) const NOISE_ULPS: f64 = 1e3;

/// Weights of the scaled norms: per nodal entry 1/(atol + rtol·m), m the
/// largest magnitude of the entry's component at the node and its two
/// neighbours, in the iterate x and in the step's end x + Δx; per
/// parameter the same with its own two values. The error control holds a
/// component to atol + rtol·(its largest magnitude on the interval), and
/// Newton measures its corrections on that scale: with the pointwise |x|,
/// a component crossing zero at a node weighs that entry by nearly
/// 1/atol, and its corrections there decide the damping and the
/// convergence test (the periodic Duffing case from y = 0 took damped
/// step after damped step). The larger of the old and new iterate, as
/// Deuflhard's NLEQ codes scale, measures a component starting at zero (a
/// costate, a multiplier) against the size it is moving to. Entries are
/// reduced by the rounding-noise level NOISE_ULPS·ε·max|x|.
pub(crate) struct Scale {
    /// Components per node.
    n: usize,
    y: Vec<f64>,
    params: Vec<f64>,
    noise: f64,
}

impl Scale {
    pub fn new(x: &Iterate, n: usize) -> Self {
        Self {
            n,
            y: vec![0.0; x.y.len()],
            params: vec![0.0; x.params.len()],
            noise: 0.0,
        }
    }

    /// Weights for the step from `x` along `dx`.
    pub fn update(&mut self, x: &Iterate, dx: &Iterate, opts: &SolverOptions) {
        let weight = |m: f64| 1.0 / (opts.atol + opts.rtol * m);
        let n = self.n;
        let nodes = x.y.len().checked_div(n).unwrap_or(0);
        let size = |i: usize| x.y[i].abs().max((x.y[i] + dx.y[i]).abs());
        for c in 0..n {
            // A window over nodes k − 1, k, k + 1 of component c.
            let (mut before, mut here) = (0.0f64, if nodes > 0 { size(c) } else { 0.0 });
            for k in 0..nodes {
                let after = if k + 1 < nodes {
                    size((k + 1) * n + c)
                } else {
                    0.0
                };
                self.y[k * n + c] = weight(before.max(here).max(after));
                (before, here) = (here, after);
            }
        }
        for ((w, v), d) in self.params.iter_mut().zip(&x.params).zip(&dx.params) {
            *w = weight(v.abs().max((v + d).abs()));
        }
        let max =
            x.y.iter()
                .chain(&x.params)
                .fold(0.0f64, |m, v| m.max(v.abs()));
        self.noise = NOISE_ULPS * f64::EPSILON * max;
    }

    fn entries(&self, a: &[f64], b: Option<&[f64]>, w: &[f64]) -> f64 {
        a.iter().enumerate().zip(w).fold(0.0f64, |m, ((i, a), w)| {
            let d = b.map_or(*a, |b| a - b[i]);
            m.max((d.abs() - self.noise).max(0.0) * w)
        })
    }

    /// Scaled max norm of a correction (nodes and parameters; interior
    /// stages follow from them).
    pub fn norm(&self, delta: &Iterate) -> f64 {
        self.entries(&delta.y, None, &self.y)
            .max(self.entries(&delta.params, None, &self.params))
    }

    /// Sum of the squared scaled entries, noise removed as in
    /// [`Self::entries`].
    fn squares(&self, a: &[f64], b: Option<&[f64]>, w: &[f64]) -> f64 {
        a.iter().enumerate().zip(w).fold(0.0f64, |m, ((i, a), w)| {
            let d = b.map_or(*a, |b| a - b[i]);
            let v = (d.abs() - self.noise).max(0.0) * w;
            m + v * v
        })
    }

    /// Scaled root-mean-square norm of a correction, or of its difference
    /// from `b` (nodes and parameters): the norm of the monotonicity test.
    pub fn rms(&self, a: &Iterate, b: Option<&Iterate>) -> f64 {
        let sum = self.squares(&a.y, b.map(|b| &b.y[..]), &self.y)
            + self.squares(&a.params, b.map(|b| &b.params[..]), &self.params);
        let entries = (a.y.len() + a.params.len()).max(1);
        (sum / entries as f64).sqrt()
    }
}

/// Runs Newton's method from `x`, leaving the solution in `x`, its residual
/// in `res` and a factorization at a recent iterate in `colloc`.
pub(crate) fn newton(
    problem: &dyn BvpProblem,
    colloc: &mut Collocation,
    x: &mut Iterate,
    lambda: f64,
    opts: &SolverOptions,
    res: &mut Residual,
    stats: &mut SolveStats,
) -> Result<NewtonReport, SolveError> {
    let mut buffers = std::mem::take(&mut colloc.newton_buffers);
    buffers.fit(x, res);
    let report = iterate(problem, colloc, x, lambda, opts, res, stats, &mut buffers);
    colloc.newton_buffers = buffers;
    report
}

/// [`newton`] with its corrections and trial point in `buffers`, each
/// written before it is read.
#[allow(clippy::too_many_arguments)]
fn iterate(
    problem: &dyn BvpProblem,
    colloc: &mut Collocation,
    x: &mut Iterate,
    lambda: f64,
    opts: &SolverOptions,
    res: &mut Residual,
    stats: &mut SolveStats,
    buffers: &mut NewtonBuffers,
) -> Result<NewtonReport, SolveError> {
    let nopts = &opts.newton;
    let tol = nopts.tolerance;
    let mut history = Vec::new();
    let NewtonBuffers {
        dx,
        dx_bar,
        trial,
        work,
        trial_res,
    } = buffers;
    let mut jacobians = 0usize;

    colloc.residual(problem, x, lambda, res)?;
    stats.residual_evaluations += 1;
    colloc.linearize(problem, x, lambda)?;
    jacobians += 1;
    stats.jacobian_evaluations += 1;
    stats.factorizations += 1;
    colloc.solve(res, dx)?;

    if problem.linearity() == Linearity::Linear {
        let mut scale = Scale::new(x, colloc.dims.n);
        scale.update(x, dx, opts);
        let correction = scale.norm(dx);
        history.push(NewtonRecord {
            residual: res.max_norm(),
            correction,
            damping: 1.0,
        });
        trial.set_combination(x, 1.0, dx);
        std::mem::swap(x, trial);
        colloc.node_residual(problem, x, lambda, res)?;
        stats.residual_evaluations += 1;
        stats.newton_iterations += 1;
        return Ok(NewtonReport {
            iterations: 1,
            history,
            failure: None,
        });
    }

    let mut scale = Scale::new(x, colloc.dims.n);
    let mut damping = 1.0f64;
    let mut stagnant = 0usize;
    let mut damped = 0usize;
    for iteration in 0..nopts.max_iterations {
        scale.update(x, dx, opts);
        let norm_dx = scale.norm(dx);
        history.push(NewtonRecord {
            residual: res.max_norm(),
            correction: norm_dx,
            damping,
        });
        stats.newton_iterations += 1;
        if !norm_dx.is_finite() {
            return Ok(NewtonReport {
                iterations: iteration + 1,
                history,
                failure: Some(NewtonFailure::Divergence),
            });
        }
        if norm_dx <= tol {
            trial.set_combination(x, 1.0, dx);
            std::mem::swap(x, trial);
            colloc.node_residual(problem, x, lambda, res)?;
            stats.residual_evaluations += 1;
            if res.bc_norm() <= opts.bc_tol {
                return Ok(NewtonReport {
                    iterations: iteration + 1,
                    history,
                    failure: None,
                });
            }
            if jacobians >= nopts.max_jacobians {
                return Ok(NewtonReport {
                    iterations: iteration + 1,
                    history,
                    failure: Some(NewtonFailure::JacobianLimit),
                });
            }
            colloc.residual(problem, x, lambda, res)?;
            stats.residual_evaluations += 1;
            colloc.linearize(problem, x, lambda)?;
            jacobians += 1;
            stats.jacobian_evaluations += 1;
            stats.factorizations += 1;
            colloc.solve(res, dx)?;
            continue;
        }
        // Damping loop: natural monotonicity test.
        let rms_dx = scale.rms(dx, None);
        let theta = loop {
            trial.set_combination(x, damping, dx);
            let evaluated = colloc.residual(problem, trial, lambda, trial_res);
            stats.residual_evaluations += 1;
            let theta = match evaluated {
                Ok(()) => {
                    colloc.solve(trial_res, dx_bar)?;
                    scale.rms(dx_bar, None) / rms_dx
                }
                Err(SolveError::NonFinite { .. }) if damping > nopts.min_damping => f64::INFINITY,
                Err(e) => return Err(e),
            };
            if theta.is_finite() && theta <= 1.0 - damping / 4.0 {
                break theta;
            }
            let predicted = if theta.is_finite() {
                // Deuflhard's a-posteriori estimate of the Kantorovich quantity.
                work.set_combination(dx_bar, -(1.0 - damping), dx);
                let curvature = 2.0 * scale.rms(work, None) / (damping * damping * rms_dx);
                (1.0 / curvature).min(0.5 * damping)
            } else {
                0.25 * damping
            };
            damping = predicted.max(0.1 * damping);
            if damping < nopts.min_damping {
                return Ok(NewtonReport {
                    iterations: iteration + 1,
                    history,
                    failure: Some(NewtonFailure::Divergence),
                });
            }
        };
        std::mem::swap(x, trial);
        std::mem::swap(res, trial_res);
        damped = if damping < 1.0 { damped + 1 } else { 0 };
        if damped >= nopts.max_damped_steps {
            return Ok(NewtonReport {
                iterations: iteration + 1,
                history,
                failure: Some(NewtonFailure::Damped),
            });
        }
        let norm_bar = scale.norm(dx_bar);
        if damping >= 1.0 && norm_bar <= tol {
            trial.set_combination(x, 1.0, dx_bar);
            std::mem::swap(x, trial);
            colloc.node_residual(problem, x, lambda, res)?;
            stats.residual_evaluations += 1;
            if res.bc_norm() <= opts.bc_tol {
                return Ok(NewtonReport {
                    iterations: iteration + 1,
                    history,
                    failure: None,
                });
            }
            // The boundary conditions are not met yet: Newton goes on
            // from x, with its whole residual.
            colloc.residual(problem, x, lambda, res)?;
            stats.residual_evaluations += 1;
        }
        if damping >= 1.0 && theta >= 0.9 {
            stagnant += 1;
            if stagnant >= nopts.stagnation_steps {
                return Ok(NewtonReport {
                    iterations: iteration + 1,
                    history,
                    failure: Some(NewtonFailure::Stagnation),
                });
            }
        } else {
            stagnant = 0;
        }
        if nopts.reuse_jacobian
            && damping >= 1.0
            && theta <= nopts.reuse_contraction
            && norm_bar > tol
        {
            std::mem::swap(dx, dx_bar);
            continue;
        }
        if jacobians >= nopts.max_jacobians {
            return Ok(NewtonReport {
                iterations: iteration + 1,
                history,
                failure: Some(NewtonFailure::JacobianLimit),
            });
        }
        colloc.linearize(problem, x, lambda)?;
        jacobians += 1;
        stats.jacobian_evaluations += 1;
        stats.factorizations += 1;
        colloc.solve(res, dx)?;
        // Deuflhard's a-priori damping prediction from the last two steps.
        let next_norm = scale.rms(dx, None);
        let change = scale.rms(dx_bar, Some(dx));
        let mu = if change > 0.0 && next_norm > 0.0 {
            rms_dx * theta * rms_dx / (change * next_norm) * damping
        } else {
            1.0
        };
        damping = mu.clamp(nopts.min_damping, 1.0);
    }
    Ok(NewtonReport {
        iterations: nopts.max_iterations,
        history,
        failure: Some(NewtonFailure::IterationLimit),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scheme::Scheme;

    /// A component crossing zero at a node is weighed there by its size
    /// around the node, as the error control weighs it over the interval:
    /// not by 1/atol. Each component has its own window, and a parameter
    /// is weighed by its own two values.
    #[test]
    fn a_zero_crossing_is_weighed_by_its_neighbours() {
        let opts = SolverOptions::with_tolerance(Scheme::Order6, 1e-8);
        // Two components at four nodes: y₁ = 1, 0, −1, 0.5 and y₂ = 1e-3
        // throughout; one parameter 0 moving to 2.
        let x = Iterate {
            y: vec![1.0, 1e-3, 0.0, 1e-3, -1.0, 1e-3, 0.5, 1e-3],
            stages: Vec::new(),
            params: vec![0.0],
        };
        let mut dx = x.zeros_like();
        dx.params[0] = 2.0;
        let mut scale = Scale::new(&x, 2);
        scale.update(&x, &dx, &opts);
        let weight = |m: f64| 1.0 / (opts.atol + opts.rtol * m);
        let expected = [1.0, 1e-3, 1.0, 1e-3, 1.0, 1e-3, 1.0, 1e-3].map(weight);
        for (k, (w, e)) in scale.y.iter().zip(expected).enumerate() {
            assert!((w / e - 1.0).abs() < 1e-15, "entry {k}: {w} against {e}");
        }
        assert!((scale.params[0] / weight(2.0) - 1.0).abs() < 1e-15);
    }
}
