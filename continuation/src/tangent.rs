//! A tangent (v, v_p, τ) to the solution manifold at a point: the unit
//! vector that Algorithms 1 and 2 step along.

use bvp_core::{PiecewisePolynomial, Solution, SolveError};
use serde::{Deserialize, Serialize};

use crate::inner_product::{point_dot, point_norm, PointView};

/// A tangent (v, v_p, τ) to the solution manifold: the function part v(s)
/// with the parameter part v_p, and the λ component τ.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Tangent {
    /// v(s) and v_p, on the mesh the tangent problem was solved on.
    pub function: PiecewisePolynomial,
    /// τ = dλ/dν.
    pub tau: f64,
    /// Sign of the bordered determinant det[H_x; tᵀ] of the problem at the
    /// point, bordered by this tangent (AUTO's branch-point test function:
    /// it keeps its sign along a branch through turning points and changes
    /// it at simple branch points); `None` where it was not computed. It
    /// follows the tangent's orientation.
    #[serde(default)]
    pub determinant_sign: Option<i8>,
}

impl Tangent {
    /// (v₀, τ₀) = (0, 1) of Algorithms 1 and 2, on the mesh of `point`.
    pub fn initial(point: &Solution) -> Self {
        Self {
            function: PiecewisePolynomial::zero(point.dims(), point.mesh().to_vec()),
            tau: 1.0,
            determinant_sign: None,
        }
    }

    /// The inner product (C.3) of two tangents, (D.11).
    pub fn dot(&self, other: &Tangent) -> Result<f64, SolveError> {
        point_dot(&self.function, self.tau, &other.function, other.tau)
    }

    /// The norm (C.4), κ of (C.21).
    pub fn norm(&self) -> Result<f64, SolveError> {
        point_norm(&self.function, self.tau)
    }

    /// The tangent as a point (v, v_p, τ) of the inner product (C.3).
    pub(crate) fn view(&self) -> PointView<'_> {
        PointView::new(&self.function, self.tau)
    }

    /// Multiplies the tangent by `c` (normalization (C.20), direction (D.10)).
    pub fn scale(&mut self, c: f64) {
        self.function.scale(c);
        self.tau *= c;
        if c < 0.0 {
            self.determinant_sign = self.determinant_sign.map(|s| -s);
        }
    }
}
