//! The tangent predictor (C.22) and the Newton iterates of (C.24) as exact
//! linear combinations of solutions on different meshes.
//!
//! y_1^c = y_j + σ v_j, and y_{k+1}^c = y_k^c + δy_k^c: every term keeps its
//! own mesh and interpolant, so the corrector equations see y_k^c and its
//! derivative exactly, with no re-interpolation error (the paper's interp1).

use bvp_core::{Dims, PiecewisePolynomial, Scheme, Solution, SolveError, SolveStats};

use crate::inner_product::{combination_dot, PointView};
use crate::scratch::Pool;

/// Σ cᵢ fᵢ over solution-like functions fᵢ (same sizes, same interval), plus
/// the λ component.
#[derive(Clone, Debug)]
pub struct Combination {
    terms: Vec<(f64, PiecewisePolynomial)>,
    /// λ component of the combination.
    pub lambda: f64,
    dims: Dims,
    scratch: Pool<Vec<f64>>,
}

impl Combination {
    /// c·f, with λ component `lambda`.
    pub fn new(c: f64, f: PiecewisePolynomial, lambda: f64) -> Self {
        let dims = f.dims;
        Self {
            terms: vec![(c, f)],
            lambda,
            dims,
            scratch: Pool::new(vec![0.0; dims.n]),
        }
    }

    /// The tangent predictor (C.22): (y_j, λ_j) + σ (v_j, τ_j).
    pub fn predictor(point: &Solution, lambda: f64, tangent: &crate::Tangent, sigma: f64) -> Self {
        let mut c = Self::new(1.0, point.function.clone(), lambda);
        c.push(sigma, tangent.function.clone(), sigma * tangent.tau);
        c
    }

    /// Adds c·f and `dlambda` to λ.
    pub fn push(&mut self, c: f64, f: PiecewisePolynomial, dlambda: f64) {
        self.terms.push((c, f));
        self.lambda += dlambda;
    }

    /// Writes the combination's value at s.
    pub fn eval_into(&self, s: f64, out: &mut [f64]) {
        let mut sc = self.scratch.take();
        out.fill(0.0);
        for (c, f) in &self.terms {
            f.eval_into(s, &mut sc);
            out.iter_mut().zip(sc.iter()).for_each(|(o, x)| *o += c * x);
        }
    }

    /// Writes the combination's derivative at s.
    pub fn eval_derivative_into(&self, s: f64, out: &mut [f64]) {
        let mut sc = self.scratch.take();
        out.fill(0.0);
        for (c, f) in &self.terms {
            f.eval_derivative_into(s, &mut sc);
            out.iter_mut().zip(sc.iter()).for_each(|(o, x)| *o += c * x);
        }
    }

    /// The parameter part Σ cᵢ pᵢ.
    pub fn params(&self) -> Vec<f64> {
        let mut p = vec![0.0; self.dims.n_params];
        for (c, f) in &self.terms {
            p.iter_mut().zip(&f.params).for_each(|(o, x)| *o += c * x);
        }
        p
    }

    /// The norm (C.4) of (y, λ), exact for the terms' interpolants.
    pub fn norm(&self) -> Result<f64, SolveError> {
        let terms: Vec<(f64, PointView<'_>)> = self
            .terms
            .iter()
            .map(|(c, f)| (*c, PointView::new(f, 0.0)))
            .collect();
        let functions = combination_dot(&terms, &terms)?;
        Ok((functions + self.lambda * self.lambda).max(0.0).sqrt())
    }

    /// The mesh a solve of the combination starts on: the finest among the
    /// terms, [`start_mesh`].
    pub fn start_mesh(&self) -> Vec<f64> {
        start_mesh(self.finest_mesh())
    }

    /// The finest mesh among the terms.
    pub fn finest_mesh(&self) -> &[f64] {
        let mut best = &self.terms[0].1.mesh;
        for (_, f) in &self.terms {
            if f.mesh.len() > best.len() {
                best = &f.mesh;
            }
        }
        best
    }

    /// The combination as one solution-like function on `mesh`: nodal values
    /// and derivatives, cubic Hermite interpolant (the second derivatives
    /// the order-6 scheme's quintic needs are not available for a sum on a new mesh).
    pub fn materialize(&self, mesh: &[f64]) -> Solution {
        let n = self.dims.n;
        let mut y = vec![0.0; mesh.len() * n];
        let mut yp = vec![0.0; mesh.len() * n];
        for (k, s) in mesh.iter().enumerate() {
            self.eval_into(*s, &mut y[k * n..(k + 1) * n]);
            self.eval_derivative_into(*s, &mut yp[k * n..(k + 1) * n]);
        }
        Solution {
            scheme: Scheme::Order4,
            lambda: self.lambda,
            function: PiecewisePolynomial {
                dims: self.dims,
                mesh: mesh.to_vec(),
                y,
                yp,
                ypp: Vec::new(),
                params: self.params(),
            },
            interval_errors: vec![0.0; mesh.len().saturating_sub(1)],
            parameter_errors: Vec::new(),
            max_error: 0.0,
            bc_residual: 0.0,
            verified: None,
            newton_determinant: None,
            parameter_derivative: None,
            stats: SolveStats::default(),
        }
    }
}

/// The mesh a step's adaptive solve starts on, given the mesh of the point
/// it starts from. A verified solution lives on the halving of the mesh it
/// was verified from (every odd node is the exact midpoint of its
/// neighbours); starting there, the step's own verification would halve it
/// again and carry twice the intervals the tolerance needs, step after
/// step. So such a mesh gives back the one it halves; any other mesh is
/// kept.
pub(crate) fn start_mesh(mesh: &[f64]) -> Vec<f64> {
    let intervals = mesh.len().saturating_sub(1);
    let halving = intervals >= 2
        && intervals % 2 == 0
        && mesh
            .windows(3)
            .step_by(2)
            .all(|w| w[1] == 0.5 * (w[0] + w[2]));
    if halving {
        mesh.iter().step_by(2).copied().collect()
    } else {
        mesh.to_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::start_mesh;

    #[test]
    fn a_halved_mesh_gives_back_the_mesh_it_halves() {
        let coarse = [0.0, 0.1, 0.35, 0.4, 1.0];
        let mut fine = Vec::new();
        for w in coarse.windows(2) {
            fine.push(w[0]);
            fine.push(0.5 * (w[0] + w[1]));
        }
        fine.push(1.0);
        assert_eq!(start_mesh(&fine), coarse.to_vec());
    }

    #[test]
    fn any_other_mesh_is_kept() {
        // An odd node off the midpoint of its neighbours.
        let skewed = [0.0, 0.3, 0.5, 0.75, 1.0];
        assert_eq!(start_mesh(&skewed), skewed.to_vec());
        // An odd number of intervals.
        let odd = [0.0, 0.25, 0.5, 1.0];
        assert_eq!(start_mesh(&odd), odd.to_vec());
        // One interval.
        assert_eq!(start_mesh(&[0.0, 1.0]), vec![0.0, 1.0]);
    }
}
