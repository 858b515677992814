//! A computed solution: the function found, its error estimates and
//! determinant, statistics.

use serde::{Deserialize, Serialize};

use crate::determinant::Determinant;
use crate::piecewise::{InvalidFunction, PiecewisePolynomial};
use crate::problem::Dims;
use crate::scheme::Scheme;
use crate::stats::SolveStats;

/// A solution of the BVP at one λ: the function it found
/// ([`PiecewisePolynomial`], whose interpolant has the scheme's order),
/// with how accurate it is and what it cost.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Solution {
    /// Scheme that produced the solution.
    pub scheme: Scheme,
    /// Continuation parameter λ the solution belongs to.
    pub lambda: f64,
    /// The function y(s) and the parameters p.
    #[serde(flatten)]
    pub function: PiecewisePolynomial,
    /// Scaled local error estimate of each interval (1 = at tolerance).
    pub interval_errors: Vec<f64>,
    /// Scaled error estimate at the nodes and parameters, max norm (1 = at
    /// tolerance): the verified global error under
    /// [`crate::ErrorControl::GlobalError`], the largest residual indicator
    /// under [`crate::ErrorControl::Residual`].
    pub max_error: f64,
    /// Estimated absolute error of each parameter p_i: the mesh-halving
    /// Richardson estimate |p_h − p_{h/2}| / (2^order − 1) of the last
    /// verification ([`crate::ErrorControl::GlobalError`]); empty when no
    /// verification estimated it (residual control, a guess, a solution
    /// read from an older file).
    #[serde(default)]
    pub parameter_errors: Vec<f64>,
    /// Max norm of the boundary residual G.
    pub bc_residual: f64,
    /// The tolerances at which a mesh-halving verification
    /// ([`crate::ErrorControl::GlobalError`]) accepted this solution; `None`
    /// when none did (residual control, a guess, a solution read from an
    /// older file).
    #[serde(default)]
    pub verified: Option<Verification>,
    /// Determinant of the last Newton matrix factorized on the solution's
    /// mesh (at the final iterate, or under Jacobian reuse at an iterate a
    /// few contractions before it); `None` where no factorization belongs to
    /// the solution.
    #[serde(default)]
    pub newton_determinant: Option<Determinant>,
    /// ∂(y, p)/∂λ on the same mesh, with a cubic Hermite interpolant, when
    /// the solver was asked for it
    /// ([`crate::SolverOptions::parameter_derivative`]); not written to
    /// files.
    #[serde(skip)]
    pub parameter_derivative: Option<Box<PiecewisePolynomial>>,
    /// Work done to compute it.
    pub stats: SolveStats,
}

/// The tolerances a global-error verification accepted a solution at: its
/// Richardson estimate against the solve on the halved mesh was within
/// them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Verification {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
}

impl Solution {
    /// Checks that the solution is well formed for a problem of sizes
    /// `dims` ([`PiecewisePolynomial::validate`], one error estimate per
    /// interval, a finite λ).
    pub fn validate(&self, dims: Dims) -> Result<(), InvalidFunction> {
        self.function.validate(dims)?;
        let intervals = self.function.n_intervals();
        if self.interval_errors.len() != intervals {
            return Err(InvalidFunction::Length {
                what: "interval errors",
                expected: intervals,
                got: self.interval_errors.len(),
            });
        }
        if !self.parameter_errors.is_empty() && self.parameter_errors.len() != dims.n_params {
            return Err(InvalidFunction::Length {
                what: "parameter errors",
                expected: dims.n_params,
                got: self.parameter_errors.len(),
            });
        }
        if let Some((index, &value)) = self
            .parameter_errors
            .iter()
            .enumerate()
            .find(|(_, e)| !(e.is_finite() && **e >= 0.0))
        {
            return Err(InvalidFunction::NonFinite {
                what: "parameter error",
                index,
                value,
            });
        }
        if !self.lambda.is_finite() {
            return Err(InvalidFunction::NonFinite {
                what: "λ",
                index: 0,
                value: self.lambda,
            });
        }
        Ok(())
    }

    /// The same solution labelled with another λ: for a problem whose λ
    /// means something else at this point (a homotopy's end is the start
    /// of the next continuation).
    pub fn with_lambda(mut self, lambda: f64) -> Self {
        self.lambda = lambda;
        self
    }

    /// Problem sizes.
    pub fn dims(&self) -> Dims {
        self.function.dims
    }

    /// The mesh.
    pub fn mesh(&self) -> &[f64] {
        &self.function.mesh
    }

    /// The parameters p.
    pub fn params(&self) -> &[f64] {
        &self.function.params
    }

    /// Number of mesh intervals N.
    pub fn n_intervals(&self) -> usize {
        self.function.n_intervals()
    }

    /// The interval [a, b].
    pub fn interval(&self) -> (f64, f64) {
        self.function.interval()
    }

    /// y at node k.
    pub fn node(&self, k: usize) -> &[f64] {
        self.function.node(k)
    }

    /// Writes the interpolant y(s) into `out` (length n).
    pub fn eval_into(&self, s: f64, out: &mut [f64]) {
        self.function.eval_into(s, out)
    }

    /// Writes the interpolant's derivative y'(s) into `out`.
    pub fn eval_derivative_into(&self, s: f64, out: &mut [f64]) {
        self.function.eval_derivative_into(s, out)
    }

    /// The interpolant y(s) as a new vector.
    pub fn eval(&self, s: f64) -> Vec<f64> {
        self.function.eval(s)
    }

    /// The interpolant at each of `points`, node-major.
    pub fn sample(&self, points: &[f64]) -> Vec<f64> {
        self.function.sample(points)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line_solution(parameter_errors: Vec<f64>) -> Solution {
        let mesh = vec![0.0, 0.5, 1.0];
        Solution {
            scheme: Scheme::Order4,
            lambda: 0.0,
            function: PiecewisePolynomial {
                dims: Dims { n: 1, n_params: 1 },
                y: mesh.iter().map(|s| 2.0 * s).collect(),
                yp: vec![2.0; 3],
                ypp: vec![],
                params: vec![0.5],
                mesh,
            },
            interval_errors: vec![0.1; 2],
            max_error: 0.1,
            parameter_errors,
            bc_residual: 0.0,
            verified: None,
            newton_determinant: None,
            parameter_derivative: None,
            stats: SolveStats::default(),
        }
    }

    #[test]
    fn parameter_errors_are_absent_or_one_finite_estimate_per_parameter() {
        let dims = Dims { n: 1, n_params: 1 };
        assert_eq!(line_solution(vec![]).validate(dims), Ok(()));
        assert_eq!(line_solution(vec![1e-9]).validate(dims), Ok(()));
        assert!(matches!(
            line_solution(vec![1e-9, 1e-9]).validate(dims),
            Err(InvalidFunction::Length {
                what: "parameter errors",
                ..
            })
        ));
        for bad in [f64::NAN, f64::INFINITY, -1e-9] {
            assert!(
                matches!(
                    line_solution(vec![bad]).validate(dims),
                    Err(InvalidFunction::NonFinite {
                        what: "parameter error",
                        ..
                    })
                ),
                "{bad}"
            );
        }
    }
}
