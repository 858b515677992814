//! How well a given function satisfies a BVP: the defect of its interpolant
//! and its boundary residual, measured as the solver measures its own
//! solutions (a start handed to continuation need not come from the solver).

use crate::error::{Evaluation, SolveError};
use crate::error_estimate::controlled_components;
use crate::options::{ErrorControl, SolverOptions};
use crate::problem::BvpProblem;
use crate::solution::Solution;
use crate::solver::MIN_AMPLIFICATION;

/// The residuals of a function S with respect to a BVP.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Residuals {
    /// Largest scaled defect indicator h·RMS(S' − F(s, S)) / (atol + rtol·|y|)
    /// of an interval and of a component the error control counts
    /// ([`crate::BvpFunctions::error_controlled`]; 1 = the tolerance), the
    /// solver's residual control.
    pub max_defect: f64,
    /// Max norm of G(S(a), S(b), p, λ).
    pub bc_residual: f64,
}

impl Residuals {
    /// Whether both residuals are within the tolerances of `options`.
    pub fn within(&self, options: &SolverOptions) -> bool {
        self.max_defect <= 1.0 && self.bc_residual <= options.bc_tol
    }

    /// Whether the solver would accept `solution`, whose residuals these
    /// are, at the tolerances of `options`: [`Self::within`], or, under
    /// [`ErrorControl::GlobalError`], a verification that accepted it with
    /// the same scheme at these or tighter tolerances
    /// ([`Solution::verified`]) and a defect such an acceptance admits. A
    /// verified solution's defect indicator may exceed the tolerance: the
    /// indicator overstates the global error by O(1/h), and the solver
    /// accepts a mesh whose indicator is up to 1/`MIN_AMPLIFICATION` (1000)
    /// tolerances when its verification holds; beyond that the defect says
    /// the solution is not one of this problem.
    pub fn accepted(&self, solution: &Solution, options: &SolverOptions) -> bool {
        if self.within(options) {
            return true;
        }
        let verified = solution.verified.is_some_and(|v| {
            v.rtol <= options.rtol && v.atol <= options.atol && solution.scheme == options.scheme
        });
        options.error_control == ErrorControl::GlobalError
            && verified
            && self.max_defect <= 1.0 / MIN_AMPLIFICATION
            && self.bc_residual <= options.bc_tol
    }
}

/// The residuals of `solution` (its interpolant and parameters) for
/// `problem` at its λ, scaled by the tolerances of `options`. Errors when
/// the solution's sizes, mesh or values are malformed, or when F or G gives
/// a non-finite value.
pub fn residuals(
    problem: &dyn BvpProblem,
    solution: &Solution,
    options: &SolverOptions,
) -> Result<Residuals, SolveError> {
    let dims = problem.dims();
    solution.validate(dims)?;
    let n = dims.n;
    let controlled = controlled_components(problem, n);
    let lambda = solution.lambda;
    let mut value = vec![0.0; n];
    let mut slope = vec![0.0; n];
    let mut f = vec![0.0; n];
    let mut mean_square = vec![0.0; n];
    let mut max_defect = 0.0f64;
    // The whole rule: a function that is not a collocation solution has a
    // defect at the nodes too.
    let (nodes, weights) = solution.scheme.defect_quadrature();
    for k in 0..solution.n_intervals() {
        let (s0, s1) = (solution.function.mesh[k], solution.function.mesh[k + 1]);
        let h = s1 - s0;
        mean_square.fill(0.0);
        for (theta, wq) in nodes.iter().zip(weights) {
            let s = s0 + theta * h;
            solution.eval_into(s, &mut value);
            solution.eval_derivative_into(s, &mut slope);
            f.fill(f64::NAN);
            problem
                .ode(s, &value, &solution.function.params, lambda, &mut f)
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
        let (y0, y1) = (solution.node(k), solution.node(k + 1));
        for &i in &controlled {
            let scale = options.atol + options.rtol * y0[i].abs().max(y1[i].abs());
            max_defect = max_defect.max(h * mean_square[i].sqrt() / scale);
        }
    }
    let mut g = vec![f64::NAN; dims.n_bc()];
    let last = solution.n_intervals();
    problem
        .bc(
            solution.node(0),
            solution.node(last),
            &solution.function.params,
            lambda,
            &mut g,
        )
        .map_err(|source| SolveError::Problem {
            evaluation: Evaluation::Bc,
            s: solution.function.mesh[0],
            source,
        })?;
    if let Some(component) = g.iter().position(|v| !v.is_finite()) {
        return Err(SolveError::NonFinite {
            evaluation: Evaluation::Bc,
            s: solution.function.mesh[0],
            component,
        });
    }
    let bc_residual = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Ok(Residuals {
        max_defect,
        bc_residual,
    })
}
