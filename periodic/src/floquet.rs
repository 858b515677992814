//! Floquet multipliers of a periodic orbit from the condensed collocation
//! system, as AUTO-07p computes them: the product of the intervals'
//! discrete transfer matrices −B_k⁻¹ A_k over one period is the monodromy
//! matrix of the discretized variational equation.

use bvp_core::{linearize, AutoDiff, CondensedLinearization, Solution, SolverOptions};
use faer::linalg::solvers::Solve;
use faer::Mat;
use serde::{Deserialize, Serialize};

use crate::complex::Complex;
use crate::error::PeriodicError;
use crate::orbit_problem::PeriodicOrbit;
use crate::vector_field::VectorField;

/// The monodromy matrix of an orbit and its multipliers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Floquet {
    /// M, n × n column-major.
    pub monodromy: Vec<f64>,
    /// The multipliers by decreasing modulus: the trivial one, q·M q
    /// along the orbit's direction q = f(x(0), λ)/|f|, and the others from
    /// M with q deflated (see [`floquet`]).
    pub multipliers: Vec<Complex>,
    /// Index in `multipliers` of the trivial multiplier.
    pub trivial: usize,
}

impl Floquet {
    /// The multipliers other than the trivial one.
    pub fn nontrivial(&self) -> impl Iterator<Item = &Complex> {
        let trivial = self.trivial;
        self.multipliers
            .iter()
            .enumerate()
            .filter(move |(i, _)| *i != trivial)
            .map(|(_, m)| m)
    }

    /// |μ_trivial − 1|: how well the discretization keeps the exact
    /// multiplier 1, a check of the orbit's accuracy.
    pub fn trivial_error(&self) -> f64 {
        self.multipliers
            .get(self.trivial)
            .map_or(f64::NAN, |m| (m.re - 1.0).hypot(m.im))
    }

    /// Whether the orbit is asymptotically stable: every nontrivial
    /// multiplier inside the unit circle.
    pub fn is_stable(&self) -> bool {
        self.nontrivial().all(|m| m.modulus() < 1.0)
    }

    /// Period-doubling test ∏ (μ + 1) over the nontrivial multipliers: it
    /// changes sign where a real multiplier passes through −1 (complex
    /// pairs contribute |μ + 1|² > 0).
    pub fn period_doubling_test(&self) -> f64 {
        product(self.nontrivial().map(|m| (m.re + 1.0, m.im)))
    }

    /// Neimark–Sacker test ∏_{i<j} (μ_i μ_j − 1) over the nontrivial
    /// multipliers (the bialternate product of M's reduced part minus the
    /// identity): zero where a complex pair crosses the unit circle, and
    /// also where two real multipliers have the product 1 (a neutral
    /// saddle cycle, which [`Floquet::unit_pair`] tells apart).
    pub fn neimark_sacker_test(&self) -> f64 {
        let m: Vec<&Complex> = self.nontrivial().collect();
        let mut pairs = Vec::with_capacity(m.len() * m.len() / 2);
        for i in 0..m.len() {
            for j in i + 1..m.len() {
                let (a, b) = (m[i], m[j]);
                pairs.push((a.re * b.re - a.im * b.im - 1.0, a.re * b.im + a.im * b.re));
            }
        }
        product(pairs.into_iter())
    }

    /// The complex pair closest to the unit circle (the one with Im > 0),
    /// if there is a complex pair.
    pub fn unit_pair(&self) -> Option<Complex> {
        self.nontrivial()
            .filter(|m| m.im > 0.0)
            .min_by(|a, b| {
                (a.modulus() - 1.0)
                    .abs()
                    .total_cmp(&(b.modulus() - 1.0).abs())
            })
            .copied()
    }

    /// The real nontrivial multiplier closest to −1, if there is one.
    pub fn flip_multiplier(&self) -> Option<f64> {
        self.nontrivial()
            .filter(|m| m.im == 0.0)
            .map(|m| m.re)
            .min_by(|a, b| (a + 1.0).abs().total_cmp(&(b + 1.0).abs()))
    }
}

/// The real part of a product of complex numbers whose imaginary parts
/// cancel (they come in conjugate pairs).
fn product(factors: impl Iterator<Item = (f64, f64)>) -> f64 {
    let (re, _im) = factors.fold((1.0, 0.0), |(a, b), (c, d)| (a * c - b * d, a * d + b * c));
    re
}

/// −B_k⁻¹ A_k v over interval k's x rows and columns (z never enters the
/// x equations): the discrete variational flow of the orbit's x over the
/// interval, applied to the columns of `v` (n rows); `None` past the last
/// interval.
pub(crate) fn transfer(
    lin: &CondensedLinearization,
    k: usize,
    n: usize,
    v: &Mat<f64>,
) -> Option<Mat<f64>> {
    let m = n + 1;
    let (a, b, _) = lin.blocks(k)?;
    let a_xx = Mat::<f64>::from_fn(n, n, |i, j| a[j * m + i]);
    let b_xx = Mat::<f64>::from_fn(n, n, |i, j| b[j * m + i]);
    Some(-b_xx.partial_piv_lu().solve(&a_xx * v))
}

/// The monodromy matrix and Floquet multipliers of `orbit`, a solution of
/// `problem`, from its condensed collocation system.
///
/// In an orthonormal basis (q, W) whose first vector is the flow's exact
/// trivial eigenvector q = f(x(0), λ)/|f|, M = [a bᵀ; c D], where c is
/// only the discretization's error. The trivial multiplier is a = q·M q,
/// and the others are the eigenvalues of the Schur complement
/// S = D − c bᵀ / a. M's own eigenvalues would do where the trivial
/// multiplier is isolated, but as a nontrivial multiplier μ approaches 1
/// (a fold of cycles) the two coalesce, and μ's sensitivity to the
/// discretization error grows like 1/|μ − 1|. S has no such coupling, and
/// det S = det M / a keeps the product of the nontrivial multipliers at
/// Liouville's exp(∮ tr f_x) as M's determinant does.
pub fn floquet<F: VectorField>(
    problem: &AutoDiff<PeriodicOrbit<F>>,
    orbit: &Solution,
    options: &SolverOptions,
) -> Result<Floquet, PeriodicError> {
    let lin = linearize(problem, orbit, options)?;
    let n = problem.inner().dim();
    let mut monodromy = Mat::<f64>::identity(n, n);
    for k in 0..lin.intervals() {
        monodromy = transfer(&lin, k, n, &monodromy).ok_or_else(|| {
            PeriodicError::Floquet(format!("no condensed block for interval {k}"))
        })?;
        if let Some(bad) = (0..n * n).find(|&e| !monodromy[(e % n, e / n)].is_finite()) {
            return Err(PeriodicError::Floquet(format!(
                "the transfer matrix of interval {k} (s = {}) is singular or overflows (entry {bad})",
                lin.mesh()[k]
            )));
        }
    }
    let (trivial_multiplier, complement) = deflate(problem.inner(), orbit, &monodromy)?;
    let values = complement.as_ref().eigenvalues().map_err(|e| {
        PeriodicError::Floquet(format!(
            "eigenvalues of the deflated monodromy matrix: {e:?}"
        ))
    })?;
    let mut multipliers: Vec<Complex> = values.iter().map(|&z| Complex::from(z)).collect();
    multipliers.push(Complex {
        re: trivial_multiplier,
        im: 0.0,
    });
    multipliers.sort_by(|a, b| b.modulus().total_cmp(&a.modulus()));
    let trivial = multipliers
        .iter()
        .position(|m| m.im == 0.0 && m.re.to_bits() == trivial_multiplier.to_bits())
        .ok_or_else(|| PeriodicError::Floquet("no trivial multiplier".into()))?;
    Ok(Floquet {
        monodromy: (0..n * n).map(|e| monodromy[(e % n, e / n)]).collect(),
        multipliers,
        trivial,
    })
}

/// The trivial multiplier a = q·M q and the Schur complement
/// S = D − c bᵀ / a of M = [a bᵀ; c D] in the basis of the reflection
/// H = I − 2 v vᵀ / vᵀv, v = q + sign(q₁) e₁, whose first column is ∓q
/// (H M H, with the sign squared away).
fn deflate<F: VectorField>(
    problem: &PeriodicOrbit<F>,
    orbit: &Solution,
    monodromy: &Mat<f64>,
) -> Result<(f64, Mat<f64>), PeriodicError> {
    let n = monodromy.nrows();
    let mut v = vec![0.0; n];
    problem
        .field()
        .eval(&orbit.node(0)[..n], orbit.lambda, &mut v)
        .map_err(|e| PeriodicError::Floquet(format!("the vector field at x(0): {e}")))?;
    let norm = v.iter().map(|c| c * c).sum::<f64>().sqrt();
    if !(norm > 0.0 && norm.is_finite()) {
        return Err(PeriodicError::Floquet(format!(
            "the orbit's direction f(x(0), λ) has norm {norm:e}: no trivial direction to deflate"
        )));
    }
    for c in &mut v {
        *c /= norm;
    }
    v[0] += if v[0] < 0.0 { -1.0 } else { 1.0 };
    let vv: f64 = v.iter().map(|c| c * c).sum();
    let reflection = Mat::<f64>::from_fn(n, n, |i, j| {
        f64::from(u8::from(i == j)) - 2.0 * v[i] * v[j] / vv
    });
    let m = &reflection * monodromy * &reflection;
    let trivial = m[(0, 0)];
    if !(trivial.abs() > 0.0 && trivial.is_finite()) {
        return Err(PeriodicError::Floquet(format!(
            "the trivial multiplier q·M q is {trivial:e}"
        )));
    }
    Ok((
        trivial,
        Mat::from_fn(n - 1, n - 1, |i, j| {
            m[(i + 1, j + 1)] - m[(i + 1, 0)] * m[(0, j + 1)] / trivial
        }),
    ))
}
