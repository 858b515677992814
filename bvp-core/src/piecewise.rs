//! A piecewise polynomial y(s) with constant parameters p: what a solution,
//! a tangent or a derivative with respect to λ is, as a function.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::interpolant::{locate, slope_weights, value_weights, IntervalData};
use crate::problem::Dims;
use crate::scheme::Scheme;

/// The Hermite interpolant of nodal values y, derivatives y' and, when
/// given, second derivatives y'' on a mesh: cubic and C¹ without y'',
/// quintic and C² with it. Beyond [a, b] the end intervals' polynomials are
/// extended. The parameters p are constants that go with the function.
///
/// Arrays of nodal vectors are node-major: component i at node k is
/// `y[k * n + i]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PiecewisePolynomial {
    /// Sizes: n components, n_p parameters.
    pub dims: Dims,
    /// Mesh nodes a = s₀ < … < s_N = b.
    pub mesh: Vec<f64>,
    /// y at the nodes, (N+1)·n.
    pub y: Vec<f64>,
    /// y' at the nodes, (N+1)·n.
    pub yp: Vec<f64>,
    /// y'' at the nodes, (N+1)·n for the quintic interpolant, empty for the
    /// cubic.
    #[serde(default)]
    pub ypp: Vec<f64>,
    /// The constant parameters p.
    pub params: Vec<f64>,
}

/// Why a piecewise polynomial read from outside is not a valid one.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum InvalidFunction {
    /// Its sizes are not the problem's.
    #[error("sizes n = {got_n}, n_p = {got_params} where the problem has n = {n}, n_p = {params}")]
    Sizes {
        /// The problem's n.
        n: usize,
        /// The problem's n_p.
        params: usize,
        /// The function's n.
        got_n: usize,
        /// The function's n_p.
        got_params: usize,
    },
    /// Its mesh has fewer than two nodes.
    #[error("a mesh needs at least 2 nodes, got {0}")]
    ShortMesh(usize),
    /// Two mesh nodes are not finite and increasing.
    #[error("mesh nodes {index} and {} ({left} and {right}) are not finite and increasing", .index + 1)]
    Mesh {
        /// The first of the two nodes.
        index: usize,
        /// Its value.
        left: f64,
        /// The next node's value.
        right: f64,
    },
    /// An array's length does not match the mesh and the sizes.
    #[error("{what} has {got} entries, the mesh and sizes give {expected}")]
    Length {
        /// Which array.
        what: &'static str,
        /// The length the mesh and sizes give.
        expected: usize,
        /// Its length.
        got: usize,
    },
    /// An entry is NaN or infinite.
    #[error("{what}: entry {index} is {value}")]
    NonFinite {
        /// Which array.
        what: &'static str,
        /// The entry.
        index: usize,
        /// Its value.
        value: f64,
    },
}

impl PiecewisePolynomial {
    /// The zero function on `mesh`, with `dims` sizes, cubic.
    pub fn zero(dims: Dims, mesh: Vec<f64>) -> Self {
        let values = mesh.len() * dims.n;
        Self {
            dims,
            y: vec![0.0; values],
            yp: vec![0.0; values],
            ypp: Vec::new(),
            params: vec![0.0; dims.n_params],
            mesh,
        }
    }

    /// Checks that the function is well formed for a problem of sizes
    /// `dims`: the same sizes, a finite strictly increasing mesh of at
    /// least two nodes, arrays of the lengths the mesh implies, finite
    /// values. Everything that reads a function it did not compute itself
    /// (a guess, a start, a file) calls it first.
    pub fn validate(&self, dims: Dims) -> Result<(), InvalidFunction> {
        if self.dims != dims {
            return Err(InvalidFunction::Sizes {
                n: dims.n,
                params: dims.n_params,
                got_n: self.dims.n,
                got_params: self.dims.n_params,
            });
        }
        let nodes = self.mesh.len();
        if nodes < 2 {
            return Err(InvalidFunction::ShortMesh(nodes));
        }
        if let Some(index) = self
            .mesh
            .windows(2)
            .position(|w| !(w[0].is_finite() && w[1].is_finite() && w[0] < w[1]))
        {
            return Err(InvalidFunction::Mesh {
                index,
                left: self.mesh[index],
                right: self.mesh[index + 1],
            });
        }
        let values = nodes * dims.n;
        let check_len = |what: &'static str, got: usize, expected: usize| {
            if got == expected {
                Ok(())
            } else {
                Err(InvalidFunction::Length {
                    what,
                    expected,
                    got,
                })
            }
        };
        check_len("y", self.y.len(), values)?;
        check_len("y'", self.yp.len(), values)?;
        if !self.ypp.is_empty() {
            check_len("y''", self.ypp.len(), values)?;
        }
        check_len("params", self.params.len(), dims.n_params)?;
        for (what, v) in [
            ("y", &self.y),
            ("y'", &self.yp),
            ("y''", &self.ypp),
            ("params", &self.params),
        ] {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(InvalidFunction::NonFinite {
                    what,
                    index,
                    value: v[index],
                });
            }
        }
        Ok(())
    }

    /// Number of mesh intervals N.
    pub fn n_intervals(&self) -> usize {
        self.mesh.len().saturating_sub(1)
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

    // The evaluation helpers are forced inline: the augmented problems and
    // the continuity checks evaluate interpolants at every point of every
    // pass, and a call per helper cost as much as the arithmetic.
    #[inline(always)]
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

    /// The interval k holding s, θ = (s − s_k)/h there, and h.
    #[inline(always)]
    fn position(&self, s: f64) -> (usize, f64, f64) {
        let k = locate(&self.mesh, s);
        let h = self.mesh[k + 1] - self.mesh[k];
        (k, (s - self.mesh[k]) / h, h)
    }

    /// The degree of the interpolant, as the scheme whose nodal data it
    /// takes.
    #[inline(always)]
    fn degree(&self) -> Scheme {
        if self.ypp.is_empty() {
            Scheme::Order4
        } else {
            Scheme::Order6
        }
    }

    /// Whether the arrays are long enough for the interpolant to read: at
    /// least two mesh nodes, and values and derivatives at each. The fields
    /// are public, so a function built by hand may not be; one that is not
    /// evaluates to NaN instead of reading out of bounds.
    fn evaluable(&self) -> bool {
        let values = self.mesh.len() * self.dims.n;
        self.mesh.len() >= 2
            && self.y.len() >= values
            && self.yp.len() >= values
            && (self.ypp.is_empty() || self.ypp.len() >= values)
    }

    /// Writes y(s) into `out` (length n); NaN for a function that is not
    /// well formed ([`PiecewisePolynomial::validate`]).
    pub fn eval_into(&self, s: f64, out: &mut [f64]) {
        if !self.evaluable() {
            out.fill(f64::NAN);
            return;
        }
        let (k, theta, h) = self.position(s);
        self.interval_data(k)
            .combine_into(&value_weights(self.degree(), theta, h), out);
    }

    /// Writes y'(s) into `out` (length n); NaN for a function that is not
    /// well formed.
    pub fn eval_derivative_into(&self, s: f64, out: &mut [f64]) {
        if !self.evaluable() {
            out.fill(f64::NAN);
            return;
        }
        let (k, theta, h) = self.position(s);
        self.interval_data(k)
            .combine_into(&slope_weights(self.degree(), theta, h), out);
    }

    /// y(s) as a new vector.
    pub fn eval(&self, s: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.dims.n];
        self.eval_into(s, &mut out);
        out
    }

    /// y at each of `points`, node-major: the function carried onto
    /// another mesh ([`Self::sample_into`]).
    pub fn sample(&self, points: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; points.len() * self.dims.n];
        self.sample_into(points, &mut out);
        out
    }

    /// Writes y at each of `points` into `out` (n per point, node-major),
    /// the values of [`Self::eval_into`] at each; NaN for a function that
    /// is not well formed. Points in increasing order find their intervals
    /// by walking the mesh instead of searching it.
    pub fn sample_into(&self, points: &[f64], out: &mut [f64]) {
        if !self.evaluable() {
            out.fill(f64::NAN);
            return;
        }
        let degree = self.degree();
        let mut k = 0;
        for (&s, chunk) in points.iter().zip(out.chunks_exact_mut(self.dims.n)) {
            k = self.interval_near(k, s);
            let h = self.mesh[k + 1] - self.mesh[k];
            self.interval_data(k)
                .combine_into(&value_weights(degree, (s - self.mesh[k]) / h, h), chunk);
        }
    }

    /// The interval of `s` as [`Self::position`] finds it, looking first at
    /// interval `hint` and the next.
    fn interval_near(&self, hint: usize, s: f64) -> usize {
        let last = self.mesh.len() - 2;
        // The total order of `locate`'s search, so that both choose the
        // same interval for every s (−0.0, a node, outside [a, b]).
        let holds = |k: usize| {
            k <= last
                && self.mesh[k].total_cmp(&s).is_le()
                && (k == last || s.total_cmp(&self.mesh[k + 1]).is_lt())
        };
        if holds(hint) {
            hint
        } else if holds(hint + 1) {
            hint + 1
        } else {
            locate(&self.mesh, s)
        }
    }

    /// Multiplies the function (values, derivatives, parameters) by `c`.
    pub fn scale(&mut self, c: f64) {
        for x in self
            .y
            .iter_mut()
            .chain(self.yp.iter_mut())
            .chain(self.ypp.iter_mut())
            .chain(self.params.iter_mut())
        {
            *x *= c;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(mesh: Vec<f64>) -> PiecewisePolynomial {
        PiecewisePolynomial {
            dims: Dims { n: 1, n_params: 1 },
            y: mesh.iter().map(|s| 2.0 * s).collect(),
            yp: vec![2.0; mesh.len()],
            ypp: vec![],
            params: vec![0.5],
            mesh,
        }
    }

    #[test]
    fn a_malformed_function_evaluates_to_nan_without_reading_out_of_bounds() {
        let mut one_node = line(vec![0.0]);
        assert!(one_node.eval(0.5)[0].is_nan());
        one_node.mesh.clear();
        assert!(one_node.eval(0.5)[0].is_nan());
        let mut short = line(vec![0.0, 0.5, 1.0]);
        short.yp.pop();
        let mut d = [0.0];
        short.eval_derivative_into(0.7, &mut d);
        assert!(d[0].is_nan());
        assert!(short.eval(0.7)[0].is_nan());
    }

    #[test]
    fn interpolates_and_validates() {
        let f = line(vec![0.0, 0.3, 1.0]);
        assert!((f.eval(0.7)[0] - 1.4).abs() < 1e-15);
        assert_eq!(f.validate(Dims { n: 1, n_params: 1 }), Ok(()));
        let mut bad = f.clone();
        bad.mesh[1] = f64::NAN;
        assert!(matches!(
            bad.validate(f.dims),
            Err(InvalidFunction::Mesh { index: 0, .. })
        ));
        let mut short = f.clone();
        short.y.pop();
        assert!(matches!(
            short.validate(f.dims),
            Err(InvalidFunction::Length { what: "y", .. })
        ));
        assert!(matches!(
            f.validate(Dims { n: 2, n_params: 1 }),
            Err(InvalidFunction::Sizes { .. })
        ));
    }

    /// A quintic with distinct data at every node, so that each interval
    /// (and each side of a node) gives its own value.
    fn quintic() -> PiecewisePolynomial {
        let mesh = vec![-1.0, -0.25, 0.0, 0.5, 0.75, 2.0];
        let n = 2;
        let data = |k: usize, c: f64| (0..mesh.len() * n).map(|i| c * (i + k) as f64).collect();
        PiecewisePolynomial {
            dims: Dims { n, n_params: 0 },
            y: data(1, 0.5),
            yp: data(2, -0.3),
            ypp: data(3, 0.7),
            params: vec![],
            mesh,
        }
    }

    #[test]
    fn sampling_walks_the_mesh_to_the_values_of_single_evaluations() {
        let f = quintic();
        // Increasing, with nodes, −0.0 at the node 0.0, repeats, points
        // outside [a, b]; then the same out of order.
        let increasing = [
            -3.0, -1.0, -0.6, -0.25, -0.25, -0.0, 0.0, 0.1, 0.5, 0.6, 0.74, 1.5, 2.0, 7.0,
        ];
        let mut shuffled = increasing;
        shuffled.reverse();
        shuffled.swap(2, 9);
        for points in [&increasing[..], &shuffled[..]] {
            let sampled = f.sample(points);
            for (&s, got) in points.iter().zip(sampled.chunks_exact(2)) {
                let want = f.eval(s);
                assert_eq!(
                    got.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    want.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                    "s = {s}"
                );
            }
        }
        let mut short = f.clone();
        short.yp.pop();
        assert!(short.sample(&[0.1, 0.2]).iter().all(|v| v.is_nan()));
    }
}
