//! The inner product (C.3) on points (y, p, λ) of the solution manifold and
//! the tangents (v, v_p, τ) to it.
//!
//! The unknown constants p count as constant functions over [a, b], so
//! ⟨(y, p, λ), (ỹ, p̃, λ̃)⟩ = ∫ₐᵇ y·ỹ ds + (b − a) p·p̃ + λλ̃. With n_p = 0
//! this is exactly (C.3), and the steplengths σ mean what they mean in the
//! paper (NOTES item 9: the vector ordering and scaling are the user's).

use bvp_core::{Solution, SolveError};
use serde::{Deserialize, Serialize};

/// ⟨(y, λ), (z, μ)⟩ of (C.3) with parameters: `y.dot(z) + λμ`.
pub fn point_dot(y: &Solution, lambda: f64, z: &Solution, mu: f64) -> Result<f64, SolveError> {
    Ok(y.dot(z)? + lambda * mu)
}

/// The norm (C.4) of (y, λ).
pub fn point_norm(y: &Solution, lambda: f64) -> Result<f64, SolveError> {
    Ok(point_dot(y, lambda, y, lambda)?.max(0.0).sqrt())
}

/// Multiplies a solution-like function (values, derivatives, parameters) by
/// `c`; the interpolant scales with it.
pub fn scale_solution(sol: &mut Solution, c: f64) {
    for x in sol
        .y
        .iter_mut()
        .chain(sol.yp.iter_mut())
        .chain(sol.ypp.iter_mut())
        .chain(sol.params.iter_mut())
    {
        *x *= c;
    }
}

/// The zero function on the mesh of `like` (same scheme and sizes).
pub fn zero_like(like: &Solution) -> Solution {
    let mut z = like.clone();
    scale_solution(&mut z, 0.0);
    z.max_error = 0.0;
    z.bc_residual = 0.0;
    z.interval_errors.iter_mut().for_each(|e| *e = 0.0);
    z.stats = Default::default();
    z
}

/// A tangent (v, v_p, τ) to the solution manifold: `v` holds the function
/// part v(s) (with its derivative, for the interpolant) and the parameter
/// part v_p in `v.params`; `tau` is the λ component.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Tangent {
    /// v(s) and v_p, on the mesh the tangent problem was solved on.
    pub v: Solution,
    /// τ = dλ/dν.
    pub tau: f64,
}

impl Tangent {
    /// (v₀, τ₀) = (0, 1) of Algorithms 1 and 2, on the mesh of `point`.
    pub fn initial(point: &Solution) -> Self {
        Self {
            v: zero_like(point),
            tau: 1.0,
        }
    }

    /// The inner product (C.3) of two tangents, (D.11).
    pub fn dot(&self, other: &Tangent) -> Result<f64, SolveError> {
        point_dot(&self.v, self.tau, &other.v, other.tau)
    }

    /// The norm (C.4), κ of (C.21).
    pub fn norm(&self) -> Result<f64, SolveError> {
        point_norm(&self.v, self.tau)
    }

    /// Multiplies the tangent by `c` (normalization (C.20), direction (D.10)).
    pub fn scale(&mut self, c: f64) {
        scale_solution(&mut self.v, c);
        self.tau *= c;
    }
}
