//! A computed solution: mesh, nodal values and derivatives, parameters,
//! error estimates, statistics, and the interpolant.

use serde::{Deserialize, Serialize};

use crate::determinant::Determinant;
use crate::error::SolveError;
use crate::interpolant::{hermite_weights, locate, IntervalData};
use crate::problem::Dims;
use crate::quadrature::{GAUSS6_NODES, GAUSS6_WEIGHTS};
use crate::scheme::Scheme;
use crate::stats::SolveStats;

/// A solution of the BVP on its own mesh, with a continuous interpolant of
/// the scheme's order.
///
/// Arrays of nodal vectors are node-major: component i at node k is
/// `y[k * n + i]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Solution {
    /// Scheme that produced the solution; fixes the interpolant.
    pub scheme: Scheme,
    /// Problem sizes.
    pub dims: Dims,
    /// Continuation parameter λ the solution belongs to.
    pub lambda: f64,
    /// Mesh nodes a = s₀ < … < s_N = b.
    pub mesh: Vec<f64>,
    /// y at the nodes, (N+1)·n.
    pub y: Vec<f64>,
    /// y' = F at the nodes, (N+1)·n.
    pub yp: Vec<f64>,
    /// y'' at the nodes, (N+1)·n for the order-6 scheme, empty for the order-4 scheme.
    pub ypp: Vec<f64>,
    /// Unknown constant parameters p.
    pub params: Vec<f64>,
    /// Scaled local error estimate of each interval (1 = at tolerance).
    pub interval_errors: Vec<f64>,
    /// Scaled global error estimate at the nodes and parameters, max norm
    /// (1 = at tolerance).
    pub max_error: f64,
    /// Max norm of the boundary residual G.
    pub bc_residual: f64,
    /// Determinant of the last Newton matrix factorized on the solution's
    /// mesh (at the final iterate, or under Jacobian reuse at an iterate a
    /// few contractions before it); `None` where no factorization belongs to
    /// the solution (a function built by hand or combined from others).
    #[serde(default)]
    pub newton_determinant: Option<Determinant>,
    /// ∂(y, p)/∂λ on the same mesh, with a cubic Hermite interpolant, when
    /// the solver was asked for it
    /// ([`crate::SolverOptions::parameter_derivative`]); not written to
    /// files.
    #[serde(skip)]
    pub parameter_derivative: Option<Box<Solution>>,
    /// Work done to compute it.
    pub stats: SolveStats,
}

impl Solution {
    /// Checks that the solution is well formed for a problem of sizes
    /// `dims`: the same sizes, a finite strictly increasing mesh of at
    /// least two nodes, arrays of the lengths the mesh implies, finite
    /// values. Everything that reads a solution it did not compute itself
    /// (a guess, a start, a file) calls it first.
    pub fn validate(&self, dims: Dims) -> Result<(), SolveError> {
        if self.dims != dims {
            return Err(SolveError::DimensionMismatch {
                what: "solution sizes n + n_p",
                expected: dims.n + dims.n_params,
                got: self.dims.n + self.dims.n_params,
            });
        }
        let nodes = self.mesh.len();
        if nodes < 2 {
            return Err(SolveError::InvalidMesh(format!(
                "a solution needs at least 2 mesh nodes, got {nodes}"
            )));
        }
        if let Some(k) = self
            .mesh
            .windows(2)
            .position(|w| !(w[0].is_finite() && w[1].is_finite() && w[0] < w[1]))
        {
            return Err(SolveError::InvalidMesh(format!(
                "mesh nodes {k} and {} ({} and {}) are not finite and increasing",
                k + 1,
                self.mesh[k],
                self.mesh[k + 1]
            )));
        }
        let values = nodes * dims.n;
        let check_len = |what: &'static str, len: usize, expected: usize| {
            if len == expected {
                Ok(())
            } else {
                Err(SolveError::DimensionMismatch {
                    what,
                    expected,
                    got: len,
                })
            }
        };
        check_len("solution values y", self.y.len(), values)?;
        check_len("solution derivatives y'", self.yp.len(), values)?;
        if !self.ypp.is_empty() {
            check_len("solution second derivatives y''", self.ypp.len(), values)?;
        }
        check_len("solution parameters p", self.params.len(), dims.n_params)?;
        check_len(
            "solution interval errors",
            self.interval_errors.len(),
            nodes - 1,
        )?;
        let finite = |what: &'static str, v: &[f64]| match v.iter().position(|x| !x.is_finite()) {
            None => Ok(()),
            Some(i) => Err(SolveError::InvalidMesh(format!(
                "{what}: entry {i} is {}",
                v[i]
            ))),
        };
        finite("solution values y", &self.y)?;
        finite("solution derivatives y'", &self.yp)?;
        finite("solution second derivatives y''", &self.ypp)?;
        finite("solution parameters p", &self.params)?;
        if !self.lambda.is_finite() {
            return Err(SolveError::InvalidOption {
                name: "solution λ",
                value: self.lambda,
                reason: "must be finite",
            });
        }
        Ok(())
    }

    /// Number of mesh intervals N.
    pub fn n_intervals(&self) -> usize {
        self.mesh.len() - 1
    }

    /// The interval [a, b].
    pub fn interval(&self) -> (f64, f64) {
        (self.mesh[0], self.mesh[self.mesh.len() - 1])
    }

    /// y at node k.
    pub fn node(&self, k: usize) -> &[f64] {
        let n = self.dims.n;
        &self.y[k * n..(k + 1) * n]
    }

    fn interval_data(&self, k: usize) -> IntervalData<'_> {
        let n = self.dims.n;
        let (r0, r1) = (k * n..(k + 1) * n, (k + 1) * n..(k + 2) * n);
        let second = !self.ypp.is_empty();
        IntervalData {
            y0: &self.y[r0.clone()],
            yp0: &self.yp[r0.clone()],
            ypp0: if second { &self.ypp[r0] } else { &[] },
            y1: &self.y[r1.clone()],
            yp1: &self.yp[r1.clone()],
            ypp1: if second { &self.ypp[r1] } else { &[] },
        }
    }

    /// Writes the interpolant y(s) into `out` (length n). Outside [a, b] the
    /// end intervals' polynomials are extended.
    pub fn eval_into(&self, s: f64, out: &mut [f64]) {
        let k = locate(&self.mesh, s);
        let h = self.mesh[k + 1] - self.mesh[k];
        let w = hermite_weights(self.scheme, (s - self.mesh[k]) / h, h);
        self.interval_data(k).eval(&w, Some(out), None);
    }

    /// Writes the interpolant's derivative y'(s) into `out`.
    pub fn eval_derivative_into(&self, s: f64, out: &mut [f64]) {
        let k = locate(&self.mesh, s);
        let h = self.mesh[k + 1] - self.mesh[k];
        let w = hermite_weights(self.scheme, (s - self.mesh[k]) / h, h);
        self.interval_data(k).eval(&w, None, Some(out));
    }

    /// The interpolant y(s) as a new vector.
    pub fn eval(&self, s: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.dims.n];
        self.eval_into(s, &mut out);
        out
    }

    /// The interpolant at each of `points`, node-major: the solution carried
    /// onto another mesh.
    pub fn sample(&self, points: &[f64]) -> Vec<f64> {
        let n = self.dims.n;
        let mut out = vec![0.0; points.len() * n];
        for (s, chunk) in points.iter().zip(out.chunks_exact_mut(n)) {
            self.eval_into(*s, chunk);
        }
        out
    }

    /// The inner product (C.3) of the function parts, with the parameters
    /// counted as constant functions over [a, b]:
    /// ∫ₐᵇ y·ỹ ds + (b − a) p·p̃.
    ///
    /// The integral is exact for the two piecewise-polynomial interpolants:
    /// Gauss–Legendre on every interval of the union of both meshes.
    pub fn dot(&self, other: &Solution) -> Result<f64, SolveError> {
        let n = self.dims.n;
        if other.dims != self.dims {
            return Err(SolveError::DimensionMismatch {
                what: "solutions in an inner product (n, n_p)",
                expected: self.dims.n + self.dims.n_params,
                got: other.dims.n + other.dims.n_params,
            });
        }
        let (a, b) = self.interval();
        let (oa, ob) = other.interval();
        let scale = (b - a).abs().max(1.0);
        if (a - oa).abs() > 1e-12 * scale || (b - ob).abs() > 1e-12 * scale {
            return Err(SolveError::InvalidInterval { a: oa, b: ob });
        }
        let mut ya = vec![0.0; n];
        let mut yb = vec![0.0; n];
        let mut integral = 0.0;
        let (mut i, mut j) = (0, 0);
        let mut left = a;
        while i < self.n_intervals() && j < other.n_intervals() {
            let right = self.mesh[i + 1].min(other.mesh[j + 1]);
            let h = right - left;
            if h > 0.0 {
                for (x, w) in GAUSS6_NODES.iter().zip(GAUSS6_WEIGHTS) {
                    let s = left + x * h;
                    self.eval_into(s, &mut ya);
                    other.eval_into(s, &mut yb);
                    integral += w * h * ya.iter().zip(&yb).map(|(u, v)| u * v).sum::<f64>();
                }
            }
            if self.mesh[i + 1] <= right {
                i += 1;
            }
            if other.mesh[j + 1] <= right {
                j += 1;
            }
            left = right;
        }
        let pp: f64 = self
            .params
            .iter()
            .zip(&other.params)
            .map(|(u, v)| u * v)
            .sum();
        Ok(integral + (b - a) * pp)
    }

    /// The norm (C.4) of the function part, √(∫|y|² + (b − a)|p|²).
    pub fn norm(&self) -> f64 {
        self.dot(self).map(f64::sqrt).unwrap_or(f64::NAN)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear_solution(mesh: Vec<f64>, slope: f64, params: Vec<f64>) -> Solution {
        let y: Vec<f64> = mesh.iter().map(|s| slope * s).collect();
        let yp = vec![slope; mesh.len()];
        Solution {
            scheme: Scheme::Order4,
            dims: Dims {
                n: 1,
                n_params: params.len(),
            },
            lambda: 0.0,
            interval_errors: vec![0.0; mesh.len() - 1],
            mesh,
            y,
            yp,
            ypp: vec![],
            params,
            max_error: 0.0,
            bc_residual: 0.0,
            newton_determinant: None,
            parameter_derivative: None,
            stats: SolveStats::default(),
        }
    }

    #[test]
    fn dot_is_exact_across_different_meshes() {
        let u = linear_solution(vec![0.0, 0.3, 1.0, 2.0], 1.0, vec![2.0]);
        let v = linear_solution(vec![0.0, 0.5, 0.7, 1.5, 2.0], 3.0, vec![0.5]);
        // ∫₀² 3 s² ds + 2 · (2 · 0.5) = 8 + 2.
        let d = u.dot(&v).unwrap_or(f64::NAN);
        assert!((d - 10.0).abs() < 1e-13, "{d}");
        assert!((u.norm() - (8.0f64 / 3.0 + 8.0).sqrt()).abs() < 1e-13);
    }

    #[test]
    fn dot_rejects_other_interval() {
        let u = linear_solution(vec![0.0, 1.0], 1.0, vec![]);
        let v = linear_solution(vec![0.0, 2.0], 1.0, vec![]);
        assert!(matches!(u.dot(&v), Err(SolveError::InvalidInterval { .. })));
    }
}
