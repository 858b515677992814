//! Damped Newton's method on one mesh, with Deuflhard's affine-invariant
//! natural monotonicity test and optional Jacobian reuse.
//!
//! A trial step x + t·Δx is accepted when the simplified Newton correction
//! at the trial point, computed with the current factorization, contracts:
//! ‖Δx̄‖ ≤ (1 − t/4)‖Δx‖. Norms are scaled by atol + rtol·|x| so that 1 is
//! the error tolerance. The contraction factor θ = ‖Δx̄‖/‖Δx‖ of full steps
//! decides Jacobian reuse (θ small) and stagnation (θ near 1 repeatedly).

use crate::collocation::{Collocation, Iterate, Residual};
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

/// Scaled max norm of a correction relative to the iterate (nodes and
/// parameters; interior stages follow from them).
fn scaled_norm(delta: &Iterate, x: &Iterate, opts: &SolverOptions) -> f64 {
    let scaled = |d: &[f64], v: &[f64]| {
        d.iter().zip(v).fold(0.0f64, |m, (d, v)| {
            m.max(d.abs() / (opts.atol + opts.rtol * v.abs()))
        })
    };
    scaled(&delta.y, &x.y).max(scaled(&delta.params, &x.params))
}

fn scaled_difference(a: &Iterate, b: &Iterate, x: &Iterate, opts: &SolverOptions) -> f64 {
    let diff = |a: &[f64], b: &[f64], v: &[f64]| {
        a.iter().zip(b).zip(v).fold(0.0f64, |m, ((a, b), v)| {
            m.max((a - b).abs() / (opts.atol + opts.rtol * v.abs()))
        })
    };
    diff(&a.y, &b.y, &x.y).max(diff(&a.params, &b.params, &x.params))
}

/// Runs Newton's method from `x`, leaving the solution in `x`, its residual
/// in `res` and a factorization at a recent iterate in `colloc`.
pub(crate) fn newton<P: BvpProblem + ?Sized>(
    problem: &P,
    colloc: &mut Collocation,
    x: &mut Iterate,
    lambda: f64,
    opts: &SolverOptions,
    res: &mut Residual,
    stats: &mut SolveStats,
) -> Result<NewtonReport, SolveError> {
    let nopts = &opts.newton;
    // Corrections below about 100 ulp of the solution are rounding noise and
    // cannot contract further, whatever the requested tolerance.
    let tol = nopts.tolerance.max(100.0 * f64::EPSILON / opts.rtol);
    let mut history = Vec::new();
    let mut dx = x.zeros_like();
    let mut dx_bar = x.zeros_like();
    let mut trial = x.clone();
    let mut trial_res = res.clone();
    let mut work = x.zeros_like();
    let mut jacobians = 0usize;

    colloc.residual(problem, x, lambda, res)?;
    stats.residual_evaluations += 1;
    colloc.linearize(problem, x, lambda)?;
    jacobians += 1;
    stats.jacobian_evaluations += 1;
    stats.factorizations += 1;
    colloc.solve(res, &mut dx)?;

    if problem.linearity() == Linearity::Linear {
        let correction = scaled_norm(&dx, x, opts);
        history.push(NewtonRecord {
            residual: res.max_norm(),
            correction,
            damping: 1.0,
        });
        trial.set_combination(x, 1.0, &dx);
        std::mem::swap(x, &mut trial);
        colloc.residual(problem, x, lambda, res)?;
        stats.residual_evaluations += 1;
        stats.newton_iterations += 1;
        return Ok(NewtonReport {
            iterations: 1,
            history,
            failure: None,
        });
    }

    let mut damping = 1.0f64;
    let mut stagnant = 0usize;
    for iteration in 0..nopts.max_iterations {
        let norm_dx = scaled_norm(&dx, x, opts);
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
            trial.set_combination(x, 1.0, &dx);
            std::mem::swap(x, &mut trial);
            colloc.residual(problem, x, lambda, res)?;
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
            colloc.linearize(problem, x, lambda)?;
            jacobians += 1;
            stats.jacobian_evaluations += 1;
            stats.factorizations += 1;
            colloc.solve(res, &mut dx)?;
            continue;
        }
        // Damping loop: natural monotonicity test.
        let theta = loop {
            trial.set_combination(x, damping, &dx);
            let evaluated = colloc.residual(problem, &trial, lambda, &mut trial_res);
            stats.residual_evaluations += 1;
            let theta = match evaluated {
                Ok(()) => {
                    colloc.solve(&trial_res, &mut dx_bar)?;
                    scaled_norm(&dx_bar, x, opts) / norm_dx
                }
                Err(SolveError::NonFinite { .. }) if damping > nopts.min_damping => f64::INFINITY,
                Err(e) => return Err(e),
            };
            if theta.is_finite() && theta <= 1.0 - damping / 4.0 {
                break theta;
            }
            let predicted = if theta.is_finite() {
                // Deuflhard's a-posteriori estimate of the Kantorovich quantity.
                work.set_combination(&dx_bar, -(1.0 - damping), &dx);
                let curvature = 2.0 * scaled_norm(&work, x, opts) / (damping * damping * norm_dx);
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
        std::mem::swap(x, &mut trial);
        std::mem::swap(res, &mut trial_res);
        let norm_bar = theta * norm_dx;
        if damping >= 1.0 && norm_bar <= tol {
            trial.set_combination(x, 1.0, &dx_bar);
            std::mem::swap(x, &mut trial);
            colloc.residual(problem, x, lambda, res)?;
            stats.residual_evaluations += 1;
            if res.bc_norm() <= opts.bc_tol {
                return Ok(NewtonReport {
                    iterations: iteration + 1,
                    history,
                    failure: None,
                });
            }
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
            std::mem::swap(&mut dx, &mut dx_bar);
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
        colloc.solve(res, &mut dx)?;
        // Deuflhard's a-priori damping prediction from the last two steps.
        let next_norm = scaled_norm(&dx, x, opts);
        let change = scaled_difference(&dx_bar, &dx, x, opts);
        let mu = if change > 0.0 && next_norm > 0.0 {
            norm_dx * norm_bar / (change * next_norm) * damping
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
