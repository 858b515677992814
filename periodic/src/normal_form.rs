//! The Hopf normal form at an equilibrium.
//!
//! At an equilibrium x0 of x' = f(x, λ0) whose Jacobian A = f_x has a
//! simple pair ±iω and no other eigenvalue on the imaginary axis, the
//! restriction to the centre manifold is, in the complex coordinate z with
//! x = x0 + z q + z̄ q̄ + O(|z|²),
//!
//!   ż = (β + iω) z + c₁ z |z|² + O(|z|⁴),  β = μ'(λ0) (λ − λ0),
//!
//! with l1 = Re c₁ / ω the first Lyapunov coefficient (Kuznetsov, Elements
//! of Applied Bifurcation Theory, 3rd ed., §3.5 and §10.2). Everything is
//! normalized by ⟨q, q⟩ = 1 and ⟨p, q⟩ = 1 with ⟨u, v⟩ = ū·v, which fixes
//! the size of l1 (it scales with |q|²; its sign never changes).

use bvp_core::num_dual::{HyperDual64, HyperHyperDual64};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use crate::error::NormalFormError;
use crate::orbit_problem::OrbitGuess;
use crate::vector_field::{jacobian, lambda_derivative, VectorField};

/// Largest accepted ‖f(x0, λ0)‖∞, relative to max(1, ‖A‖∞ ‖x0‖∞).
const EQUILIBRIUM_TOLERANCE: f64 = 1e-8;

/// Largest accepted |Re μ| of the critical pair, relative to |μ|; also the
/// distance (relative to ω) within which another eigenvalue counts as on
/// the imaginary axis.
const AXIS_TOLERANCE: f64 = 1e-6;

/// Smallest Im μ, relative to the Frobenius norm of A, of an eigenvalue
/// counted as complex.
const COMPLEX_TOLERANCE: f64 = 1e-8;

/// Most Newton steps refining the eigenpair.
const MAX_REFINEMENTS: usize = 8;

/// The Hopf normal form at an equilibrium (Kuznetsov §3.5, §10.2).
///
/// Convention: x = x0 + 2 Re(z q) to first order, with ε = |z|, so a
/// component's amplitude on the orbit is 2ε|q_i|.
#[derive(Clone, Debug, PartialEq)]
pub struct HopfNormalForm {
    /// λ0.
    pub lambda: f64,
    /// The equilibrium x0.
    pub x0: Vec<f64>,
    /// ω > 0, the imaginary part of the critical eigenvalue.
    pub omega: f64,
    /// A q = iω q, ⟨q, q⟩ = 1, largest component real and positive.
    pub q: Vec<c64>,
    /// Aᵀ p = −iω p, ⟨p, q⟩ = 1.
    pub p: Vec<c64>,
    /// First Lyapunov coefficient l1 (Kuznetsov (3.20)).
    pub first_lyapunov: f64,
    /// μ'(λ0) = d Re μ / dλ along the branch of equilibria.
    pub eigenvalue_derivative: f64,
}

impl HopfNormalForm {
    /// λ of the cycle of amplitude ε = |z|: λ0 − ω l1 ε² / μ', from the
    /// normal form's cycle |z|² = −β / (ω l1). Infinite if μ' = 0.
    pub fn lambda_at_amplitude(&self, epsilon: f64) -> f64 {
        self.lambda
            - self.omega * self.first_lyapunov * epsilon * epsilon / self.eigenvalue_derivative
    }

    /// The first-order cycle x0 + 2ε Re(q e^{iθ}) at phase θ = ωt (θ = 2πs,
    /// s ∈ [0, 1], period ≈ 2π/ω) into `out` (length n; a shorter `out`
    /// receives the leading components).
    pub fn orbit(&self, epsilon: f64, theta: f64, out: &mut [f64]) {
        let phase = c64::new(theta.cos(), theta.sin());
        for ((o, &x), &q) in out.iter_mut().zip(&self.x0).zip(&self.q) {
            *o = x + 2.0 * epsilon * (q * phase).re;
        }
    }

    /// The first-order cycle of amplitude `epsilon` as an orbit guess on
    /// `intervals` uniform intervals, with the period 2π/ω, and the λ the
    /// normal form puts it at ([`Self::lambda_at_amplitude`]): the start
    /// of the branch of cycles born at the Hopf point.
    pub fn orbit_guess(&self, epsilon: f64, intervals: usize) -> (f64, OrbitGuess) {
        let n = self.x0.len();
        let intervals = intervals.max(2);
        let mesh: Vec<f64> = (0..=intervals)
            .map(|k| k as f64 / intervals as f64)
            .collect();
        let mut x = vec![0.0; mesh.len() * n];
        for (s, out) in mesh.iter().zip(x.chunks_exact_mut(n)) {
            self.orbit(epsilon, 2.0 * std::f64::consts::PI * s, out);
        }
        let guess = OrbitGuess {
            mesh,
            x,
            period: 2.0 * std::f64::consts::PI / self.omega,
        };
        (self.lambda_at_amplitude(epsilon), guess)
    }

    /// Whether the bifurcation is supercritical (l1 < 0): stable cycles on
    /// the side where the equilibrium is unstable.
    pub fn is_supercritical(&self) -> bool {
        self.first_lyapunov < 0.0
    }
}

/// The Hopf normal form of `field` at the equilibrium `x0`, λ = `lambda0`.
///
/// Requires ‖f(x0, λ0)‖∞ ≤ 1e-8 max(1, ‖A‖∞ ‖x0‖∞), a simple complex pair
/// μ = iω with |Re μ| ≤ 1e-6 |μ| (the complex pair nearest the axis), and
/// no other eigenvalue within 1e-6 ω of the imaginary axis. ω is Im μ after
/// refinement; q, p are refined by Newton's method on the bordered system.
/// B and C are exact by forward-mode differentiation.
pub fn hopf_normal_form<F: VectorField + ?Sized>(
    field: &F,
    x0: &[f64],
    lambda0: f64,
) -> Result<HopfNormalForm, NormalFormError> {
    let n = field.dim();
    if x0.len() != n {
        return Err(NormalFormError::WrongDimension {
            expected: n,
            found: x0.len(),
        });
    }
    if !x0.iter().all(|v| v.is_finite()) {
        return Err(NormalFormError::NonFinite { what: "x0" });
    }
    if !lambda0.is_finite() {
        return Err(NormalFormError::NonFinite { what: "λ0" });
    }
    let mut f = vec![0.0; n];
    let mut jac = vec![0.0; n * n];
    jacobian(field, x0, lambda0, &mut f, &mut jac).map_err(NormalFormError::Problem)?;
    if !f.iter().all(|v| v.is_finite()) {
        return Err(NormalFormError::NonFinite { what: "f(x0, λ0)" });
    }
    if !jac.iter().all(|v| v.is_finite()) {
        return Err(NormalFormError::NonFinite {
            what: "the Jacobian",
        });
    }
    let a = Mat::from_fn(n, n, |i, j| jac[j * n + i]);
    let residual = max_abs(&f);
    let a_inf = (0..n)
        .map(|i| (0..n).map(|j| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let tolerance = EQUILIBRIUM_TOLERANCE * (a_inf * max_abs(x0)).max(1.0);
    if residual > tolerance {
        return Err(NormalFormError::NotAnEquilibrium {
            residual,
            tolerance,
        });
    }

    let (mu, q, spectrum) = critical_eigenpair(&a)?;
    let omega = mu.im;
    let two_i_omega = c64::new(0.0, 2.0 * omega);
    let nearest = |target: c64| {
        spectrum
            .iter()
            .copied()
            .min_by(|u, v| (u - target).norm().total_cmp(&(v - target).norm()))
            .unwrap_or(target)
    };
    let p =
        adjoint_eigenvector(&a, mu, &q).ok_or(NormalFormError::Degenerate { eigenvalue: mu })?;
    let forms = Forms { field, x0, lambda0 };

    // l1, Kuznetsov (3.20).
    let q_bar: Vec<c64> = q.iter().map(|v| v.conj()).collect();
    let cubic = forms.c(&q, &q, &q_bar)?;
    let b_q_qbar: Vec<f64> = forms.b(&q, &q_bar)?.iter().map(|v| v.re).collect();
    let a_lu = a.partial_piv_lu();
    let h11 = real_solve(&a_lu, &b_q_qbar).ok_or(NormalFormError::SingularJacobian {
        eigenvalue: nearest(c64::ZERO),
    })?;
    let h11: Vec<c64> = h11.iter().map(|&v| c64::new(v, 0.0)).collect();
    let b_q_h11 = forms.b(&q, &h11)?;
    let resonant = Mat::from_fn(n, n, |i, j| {
        let diag = if i == j { two_i_omega } else { c64::ZERO };
        diag - c64::new(a[(i, j)], 0.0)
    });
    let h20 = complex_solve(&resonant, &forms.b(&q, &q)?).ok_or(NormalFormError::Resonant {
        eigenvalue: nearest(two_i_omega),
        omega,
    })?;
    let b_qbar_h20 = forms.b(&q_bar, &h20)?;
    let first_lyapunov =
        (dot(&p, &cubic) - dot(&p, &b_q_h11) * 2.0 + dot(&p, &b_qbar_h20)).re / (2.0 * omega);

    // μ' = Re⟨p, (A_λ + B(x_λ, ·)) q⟩ with x_λ = −A⁻¹ f_λ.
    let mut f_lambda = vec![0.0; n];
    lambda_derivative(field, x0, lambda0, &mut f, &mut f_lambda)
        .map_err(NormalFormError::Problem)?;
    if !f_lambda.iter().all(|v| v.is_finite()) {
        return Err(NormalFormError::NonFinite { what: "∂f/∂λ" });
    }
    let x_lambda: Vec<f64> = real_solve(&a_lu, &f_lambda)
        .ok_or(NormalFormError::SingularJacobian {
            eigenvalue: nearest(c64::ZERO),
        })?
        .iter()
        .map(|v| -v)
        .collect();
    let (q_re, q_im) = split(&q);
    let d_re = forms.second(&x_lambda, 1.0, &q_re)?;
    let d_im = forms.second(&x_lambda, 1.0, &q_im)?;
    let dq: Vec<c64> = d_re
        .iter()
        .zip(&d_im)
        .map(|(&r, &i)| c64::new(r, i))
        .collect();
    let eigenvalue_derivative = dot(&p, &dq).re;

    if !first_lyapunov.is_finite() || !eigenvalue_derivative.is_finite() {
        return Err(NormalFormError::NonFinite {
            what: "a derivative of f at (x0, λ0)",
        });
    }
    Ok(HopfNormalForm {
        lambda: lambda0,
        x0: x0.to_vec(),
        omega,
        q,
        p,
        first_lyapunov,
        eigenvalue_derivative,
    })
}

/// The critical eigenvalue μ (Im μ > 0, nearest the imaginary axis) and its
/// eigenvector q, refined, with ⟨q, q⟩ = 1 and the largest component real
/// positive, and the spectrum of A, which it checks.
fn critical_eigenpair(a: &Mat<f64>) -> Result<(c64, Vec<c64>, Vec<c64>), NormalFormError> {
    let n = a.nrows();
    if n < 2 {
        return Err(NormalFormError::NoComplexPair);
    }
    let eigen = a.eigen().map_err(|_| NormalFormError::Eigendecomposition)?;
    let values: Vec<c64> = eigen.S().column_vector().iter().copied().collect();
    let norm = a.norm_l2();
    let chosen = values
        .iter()
        .enumerate()
        .filter(|(_, v)| v.im > COMPLEX_TOLERANCE * norm)
        .min_by(|(_, u), (_, v)| u.re.abs().total_cmp(&v.re.abs()))
        .map(|(k, _)| k)
        .ok_or(NormalFormError::NoComplexPair)?;
    let mu0 = values[chosen];
    if mu0.re.abs() > AXIS_TOLERANCE * mu0.norm() {
        return Err(NormalFormError::NotOnImaginaryAxis {
            eigenvalue: mu0,
            tolerance: AXIS_TOLERANCE,
        });
    }
    // The conjugate partner: the nearest eigenvalue to μ̄ other than μ.
    let partner = values
        .iter()
        .enumerate()
        .filter(|&(k, _)| k != chosen)
        .min_by(|(_, u), (_, v)| {
            (**u - mu0.conj())
                .norm()
                .total_cmp(&(**v - mu0.conj()).norm())
        })
        .map(|(k, _)| k);
    let omega = mu0.im;
    let near = AXIS_TOLERANCE * omega;
    for (k, &v) in values.iter().enumerate() {
        if k == chosen || Some(k) == partner {
            continue;
        }
        if v.norm() <= near {
            return Err(NormalFormError::SingularJacobian { eigenvalue: v });
        }
        if (v - c64::new(0.0, 2.0 * omega)).norm() <= near
            || (v + c64::new(0.0, 2.0 * omega)).norm() <= near
        {
            return Err(NormalFormError::Resonant {
                eigenvalue: v,
                omega,
            });
        }
        if v.re.abs() <= near {
            return Err(NormalFormError::Degenerate { eigenvalue: v });
        }
    }
    let u = eigen.U();
    let q0: Vec<c64> = (0..n).map(|i| u[(i, chosen)]).collect();
    let (mu, q) =
        refine_eigenpair(a, mu0, &q0).ok_or(NormalFormError::Degenerate { eigenvalue: mu0 })?;
    Ok((mu, q, values))
}

/// Newton's method on (A − μI) q = 0, ĉ·q = 1 (c the starting vector),
/// then ⟨q, q⟩ = 1 with the largest component real positive; `None` if the
/// bordered matrix is singular (μ not simple).
fn refine_eigenpair(a: &Mat<f64>, mu0: c64, q0: &[c64]) -> Option<(c64, Vec<c64>)> {
    let n = a.nrows();
    let c = normalized(q0)?;
    let mut q = c.clone();
    let mut mu = mu0;
    for _ in 0..MAX_REFINEMENTS {
        let bordered = Mat::from_fn(n + 1, n + 1, |i, j| match (i < n, j < n) {
            (true, true) => shifted(a, mu, i, j),
            (true, false) => -q[i],
            (false, true) => c[j].conj(),
            (false, false) => c64::ZERO,
        });
        let mut rhs: Vec<c64> = (0..n)
            .map(|i| -(0..n).map(|j| shifted(a, mu, i, j) * q[j]).sum::<c64>())
            .collect();
        rhs.push(c64::new(1.0, 0.0) - dot(&c, &q));
        let step = complex_solve(&bordered, &rhs)?;
        for (qi, di) in q.iter_mut().zip(&step) {
            *qi += di;
        }
        mu += step[n];
        let size = step.iter().map(|v| v.norm()).fold(0.0, f64::max);
        if size <= 4.0 * f64::EPSILON * mu.norm().max(1.0) {
            break;
        }
    }
    let mut q = normalized(&q)?;
    let largest = q
        .iter()
        .copied()
        .max_by(|u, v| u.norm().total_cmp(&v.norm()))?;
    let phase = largest.conj() / largest.norm();
    for qi in &mut q {
        *qi *= phase;
    }
    Some((mu, q))
}

/// p with Aᵀ p = μ̄ p and ⟨p, q⟩ = 1, from the adjoint bordered system
/// [Aᵀ − μ̄I, q; q^H, 0] (p, s) = (0, 1).
fn adjoint_eigenvector(a: &Mat<f64>, mu: c64, q: &[c64]) -> Option<Vec<c64>> {
    let n = a.nrows();
    let bordered = Mat::from_fn(n + 1, n + 1, |i, j| match (i < n, j < n) {
        (true, true) => shifted(a, mu, j, i).conj(),
        (true, false) => q[i],
        (false, true) => q[j].conj(),
        (false, false) => c64::ZERO,
    });
    let mut rhs = vec![c64::ZERO; n + 1];
    rhs[n] = c64::new(1.0, 0.0);
    let mut p = complex_solve(&bordered, &rhs)?;
    p.truncate(n);
    let s = dot(&p, q);
    if s.norm() == 0.0 {
        return None;
    }
    let scale = s.conj();
    Some(p.iter().map(|v| v / scale).collect())
}

/// (A − μI)_{ij}.
fn shifted(a: &Mat<f64>, mu: c64, i: usize, j: usize) -> c64 {
    let v = c64::new(a[(i, j)], 0.0);
    if i == j {
        v - mu
    } else {
        v
    }
}

/// ⟨u, v⟩ = ū·v.
fn dot(u: &[c64], v: &[c64]) -> c64 {
    u.iter().zip(v).map(|(a, b)| a.conj() * b).sum()
}

/// v / ‖v‖₂, `None` for a zero or non-finite v.
fn normalized(v: &[c64]) -> Option<Vec<c64>> {
    let norm = dot(v, v).re.sqrt();
    (norm > 0.0 && norm.is_finite()).then(|| v.iter().map(|x| x / norm).collect())
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Real and imaginary parts.
fn split(v: &[c64]) -> (Vec<f64>, Vec<f64>) {
    (
        v.iter().map(|x| x.re).collect(),
        v.iter().map(|x| x.im).collect(),
    )
}

/// M⁻¹ b by LU with partial pivoting, `None` if not finite.
fn complex_solve(m: &Mat<c64>, b: &[c64]) -> Option<Vec<c64>> {
    let rhs = Mat::from_fn(b.len(), 1, |i, _| b[i]);
    let x = m.partial_piv_lu().solve(&rhs);
    let x: Vec<c64> = (0..b.len()).map(|i| x[(i, 0)]).collect();
    x.iter()
        .all(|v| v.re.is_finite() && v.im.is_finite())
        .then_some(x)
}

/// A⁻¹ b from the LU factors of A, `None` if not finite.
fn real_solve(lu: &faer::linalg::solvers::PartialPivLu<f64>, b: &[f64]) -> Option<Vec<f64>> {
    let rhs = Mat::from_fn(b.len(), 1, |i, _| b[i]);
    let x = lu.solve(&rhs);
    let x: Vec<f64> = (0..b.len()).map(|i| x[(i, 0)]).collect();
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// The derivatives of f at (x0, λ0) by forward-mode differentiation.
struct Forms<'a, F: ?Sized> {
    field: &'a F,
    x0: &'a [f64],
    lambda0: f64,
}

impl<F: VectorField + ?Sized> Forms<'_, F> {
    /// D²f(x0, λ0)[(u, u_λ), (v, 0)] for real u, v: ε1 along (u, u_λ), ε2
    /// along v, the ε1ε2 part.
    fn second(&self, u: &[f64], u_lambda: f64, v: &[f64]) -> Result<Vec<f64>, NormalFormError> {
        let x: Vec<HyperDual64> = self
            .x0
            .iter()
            .zip(u)
            .zip(v)
            .map(|((&x, &u), &v)| HyperDual64::new(x, u, v, 0.0))
            .collect();
        let lambda = HyperDual64::new(self.lambda0, u_lambda, 0.0, 0.0);
        let mut out = vec![HyperDual64::from_re(0.0); x.len()];
        self.field
            .eval(&x, lambda, &mut out)
            .map_err(NormalFormError::Problem)?;
        Ok(out.iter().map(|d| d.eps1eps2).collect())
    }

    /// C(u, v, w) = D³f(x0)[u, v, w] for real u, v, w.
    fn third_real(&self, u: &[f64], v: &[f64], w: &[f64]) -> Result<Vec<f64>, NormalFormError> {
        let x: Vec<HyperHyperDual64> = (0..self.x0.len())
            .map(|i| HyperHyperDual64::new(self.x0[i], u[i], v[i], w[i], 0.0, 0.0, 0.0, 0.0))
            .collect();
        let lambda = HyperHyperDual64::from_re(self.lambda0);
        let mut out = vec![HyperHyperDual64::from_re(0.0); x.len()];
        self.field
            .eval(&x, lambda, &mut out)
            .map_err(NormalFormError::Problem)?;
        Ok(out.iter().map(|d| d.eps1eps2eps3).collect())
    }

    /// B(u, v) = D²f(x0)[u, v], extended to complex u, v by bilinearity.
    fn b(&self, u: &[c64], v: &[c64]) -> Result<Vec<c64>, NormalFormError> {
        let (ur, ui) = split(u);
        let (vr, vi) = split(v);
        let mut out = vec![c64::ZERO; u.len()];
        for (x, y, factor) in [
            (&ur, &vr, c64::new(1.0, 0.0)),
            (&ui, &vi, c64::new(-1.0, 0.0)),
            (&ur, &vi, c64::new(0.0, 1.0)),
            (&ui, &vr, c64::new(0.0, 1.0)),
        ] {
            for (o, d) in out.iter_mut().zip(self.second(x, 0.0, y)?) {
                *o += factor * d;
            }
        }
        Ok(out)
    }

    /// C(u, v, w) = D³f(x0)[u, v, w], extended to complex arguments by
    /// trilinearity.
    fn c(&self, u: &[c64], v: &[c64], w: &[c64]) -> Result<Vec<c64>, NormalFormError> {
        let parts = [split(u), split(v), split(w)];
        let mut out = vec![c64::ZERO; u.len()];
        for mask in 0..8_usize {
            let pick = |k: usize| {
                let (re, im) = &parts[k];
                if mask >> k & 1 == 1 {
                    im
                } else {
                    re
                }
            };
            // i^(number of imaginary parts).
            let factor = match mask.count_ones() {
                0 => c64::new(1.0, 0.0),
                1 => c64::new(0.0, 1.0),
                2 => c64::new(-1.0, 0.0),
                _ => c64::new(0.0, -1.0),
            };
            for (o, d) in out
                .iter_mut()
                .zip(self.third_real(pick(0), pick(1), pick(2))?)
            {
                *o += factor * d;
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bvp_core::{Evaluated, Scalar};
    use std::f64::consts::PI;

    /// ż = (λ + iω) z + (a + ib) z|z|² in (x, y) = (Re z, Im z).
    struct NormalForm {
        omega: f64,
        a: f64,
        b: f64,
    }

    impl VectorField for NormalForm {
        fn dim(&self) -> usize {
            2
        }
        fn eval<D: Scalar>(&self, x: &[D], lambda: D, f: &mut [D]) -> Evaluated {
            let r2 = x[0] * x[0] + x[1] * x[1];
            f[0] = lambda * x[0] - x[1] * self.omega + (x[0] * self.a - x[1] * self.b) * r2;
            f[1] = x[0] * self.omega + lambda * x[1] + (x[0] * self.b + x[1] * self.a) * r2;
            Ok(())
        }
    }

    /// The field in coordinates u with x = S u: u' = S⁻¹ f(S u, λ) (S and
    /// S⁻¹ row-major n × n).
    struct Transformed<F> {
        inner: F,
        s: Vec<f64>,
        s_inv: Vec<f64>,
    }

    fn mat_vec<D: Scalar>(m: &[f64], v: &[D]) -> Vec<D> {
        let n = v.len();
        (0..n)
            .map(|i| (0..n).fold(D::from(0.0), |acc, j| acc + v[j] * m[i * n + j]))
            .collect()
    }

    fn mat_vec_c(m: &[f64], v: &[c64]) -> Vec<c64> {
        let n = v.len();
        (0..n)
            .map(|i| (0..n).map(|j| v[j] * m[i * n + j]).sum())
            .collect()
    }

    impl<F: VectorField> VectorField for Transformed<F> {
        fn dim(&self) -> usize {
            self.inner.dim()
        }
        fn eval<D: Scalar>(&self, u: &[D], lambda: D, f: &mut [D]) -> Evaluated {
            let x = mat_vec(&self.s, u);
            let mut fx = vec![D::from(0.0); x.len()];
            self.inner.eval(&x, lambda, &mut fx)?;
            f.copy_from_slice(&mat_vec(&self.s_inv, &fx));
            Ok(())
        }
    }

    /// Σ c_k m_k(x, y) over the monomials x², xy, y², x³, x²y, xy², y³.
    fn poly<D: Scalar>(c: &[f64; 7], x: D, y: D) -> D {
        let m = [
            x * x,
            x * y,
            y * y,
            x * x * x,
            x * x * y,
            x * y * y,
            y * y * y,
        ];
        m.iter()
            .zip(c)
            .fold(D::from(0.0), |acc, (&m, &c)| acc + m * c)
    }

    /// ξ' = βξ − ωη + f(ξ, η), η' = ωξ + 2βη + g(ξ, η) with β = λ − λ0 and
    /// (ξ, η) = x − x0 − β d: the equilibrium x0 + β d, eigenvalues
    /// 3β/2 ± i√(ω² − β²/4), so μ' = 3/2.
    struct Planar {
        omega: f64,
        f: [f64; 7],
        g: [f64; 7],
        x0: [f64; 2],
        lambda0: f64,
        d: [f64; 2],
    }

    impl VectorField for Planar {
        fn dim(&self) -> usize {
            2
        }
        fn eval<D: Scalar>(&self, x: &[D], lambda: D, f: &mut [D]) -> Evaluated {
            let beta = lambda - self.lambda0;
            let xi = x[0] - self.x0[0] - beta * self.d[0];
            let eta = x[1] - self.x0[1] - beta * self.d[1];
            f[0] = beta * xi - eta * self.omega + poly(&self.f, xi, eta);
            f[1] = xi * self.omega + beta * eta * 2.0 + poly(&self.g, xi, eta);
            Ok(())
        }
    }

    /// ξ' = λξ − ωη + f + k ξ w, η' = ωξ + λη + g + m η w, w' = −σw + ξ².
    struct Coupled {
        omega: f64,
        f: [f64; 7],
        g: [f64; 7],
        k: f64,
        m: f64,
        sigma: f64,
    }

    impl VectorField for Coupled {
        fn dim(&self) -> usize {
            3
        }
        fn eval<D: Scalar>(&self, x: &[D], lambda: D, f: &mut [D]) -> Evaluated {
            let (xi, eta, w) = (x[0], x[1], x[2]);
            f[0] = lambda * xi - eta * self.omega + poly(&self.f, xi, eta) + xi * w * self.k;
            f[1] = xi * self.omega + lambda * eta + poly(&self.g, xi, eta) + eta * w * self.m;
            f[2] = xi * xi - w * self.sigma;
            Ok(())
        }
    }

    /// x' = M x (M row-major), plus `offset` in every component.
    struct Linear {
        m: Vec<f64>,
        offset: f64,
    }

    impl VectorField for Linear {
        fn dim(&self) -> usize {
            (self.m.len() as f64).sqrt() as usize
        }
        fn eval<D: Scalar>(&self, x: &[D], _lambda: D, f: &mut [D]) -> Evaluated {
            for (fi, v) in f.iter_mut().zip(mat_vec(&self.m, x)) {
                *fi = v + self.offset;
            }
            Ok(())
        }
    }

    /// A field that cannot be evaluated.
    struct Failing;

    impl VectorField for Failing {
        fn dim(&self) -> usize {
            2
        }
        fn eval<D: Scalar>(&self, _x: &[D], _lambda: D, _f: &mut [D]) -> Evaluated {
            Err("model undefined here".into())
        }
    }

    /// A smooth non-polynomial field for the derivative checks.
    struct Smooth;

    impl VectorField for Smooth {
        fn dim(&self) -> usize {
            3
        }
        fn eval<D: Scalar>(&self, x: &[D], lambda: D, f: &mut [D]) -> Evaluated {
            f[0] = x[1].sin() + lambda * x[0] * x[2];
            f[1] = (x[0] * 0.3).exp() * x[1] - x[2] * x[2] * lambda.cos();
            f[2] = x[0] * x[1] * x[2] + (lambda * x[2]).cos() + x[0].powi(4);
            Ok(())
        }
    }

    /// Guckenheimer–Holmes (3.4.11): a of ṙ = a r³ for ẋ = −ωy + f,
    /// ẏ = ωx + g.
    fn guckenheimer_holmes(omega: f64, f: &[f64; 7], g: &[f64; 7]) -> f64 {
        let (fxx, fxy, fyy, fxxx, fxyy) = (2.0 * f[0], f[1], 2.0 * f[2], 6.0 * f[3], 2.0 * f[5]);
        let (gxx, gxy, gyy, gxxy, gyyy) = (2.0 * g[0], g[1], 2.0 * g[2], 2.0 * g[4], 6.0 * g[6]);
        (fxxx
            + fxyy
            + gxxy
            + gyyy
            + (fxy * (fxx + fyy) - gxy * (gxx + gyy) - fxx * gxx + fyy * gyy) / omega)
            / 16.0
    }

    const F_COEFFS: [f64; 7] = [0.37, -1.21, 0.58, -0.83, 0.46, 1.12, -0.29];
    const G_COEFFS: [f64; 7] = [-0.64, 0.91, 0.27, 0.53, -1.07, 0.38, -0.71];

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    /// ‖A q − iω q‖∞, ‖Aᵀ p + iω p‖∞, |⟨q, q⟩ − 1|, |⟨p, q⟩ − 1|.
    fn eigen_residuals<F: VectorField>(field: &F, nf: &HopfNormalForm) -> [f64; 4] {
        let n = field.dim();
        let mut f = vec![0.0; n];
        let mut jac = vec![0.0; n * n];
        jacobian(field, &nf.x0, nf.lambda, &mut f, &mut jac).unwrap();
        let iw = c64::new(0.0, nf.omega);
        let mut r = [0.0_f64; 4];
        for i in 0..n {
            let aq: c64 = (0..n).map(|j| nf.q[j] * jac[j * n + i]).sum();
            let atp: c64 = (0..n).map(|j| nf.p[j] * jac[i * n + j]).sum();
            r[0] = r[0].max((aq - iw * nf.q[i]).norm());
            r[1] = r[1].max((atp + iw * nf.p[i]).norm());
        }
        r[2] = (dot(&nf.q, &nf.q) - 1.0).norm();
        r[3] = (dot(&nf.p, &nf.q) - 1.0).norm();
        r
    }

    #[test]
    fn complex_normal_form_gives_two_a_over_omega_and_its_exact_cycles() {
        let (omega, a, b) = (1.7, -0.45, 0.8);
        let field = NormalForm { omega, a, b };
        let nf = hopf_normal_form(&field, &[0.0, 0.0], 0.0).unwrap();
        println!(
            "{nf:?}\nl1 error {:e}, μ' error {:e}, residuals {:?}",
            rel(nf.first_lyapunov, 2.0 * a / omega),
            nf.eigenvalue_derivative - 1.0,
            eigen_residuals(&field, &nf)
        );
        assert!(rel(nf.omega, omega) < 1e-15, "ω = {}", nf.omega);
        assert!((nf.eigenvalue_derivative - 1.0).abs() < 1e-15);
        // ⟨q, q⟩ = 1 makes q = (1, −i)/√2, z = (x + iy)/√2, so c₁ = 2c.
        assert!(
            rel(nf.first_lyapunov, 2.0 * a / omega) < 1e-14,
            "l1 = {} against {}",
            nf.first_lyapunov,
            2.0 * a / omega
        );
        assert!(nf.is_supercritical());
        assert!(eigen_residuals(&field, &nf).iter().all(|&r| r < 1e-15));
        // The truncated normal form has the exact circles r² = −λ/a.
        let epsilon = 0.3;
        let lambda = nf.lambda_at_amplitude(epsilon);
        let exact = (-lambda / a).sqrt();
        let mut x = [0.0; 2];
        for k in 0..8 {
            nf.orbit(epsilon, 2.0 * PI * k as f64 / 8.0, &mut x);
            let r = x[0].hypot(x[1]);
            assert!(rel(r, exact) < 1e-14, "radius {r} against {exact}");
        }
        // θ = ωt: the first-order orbit turns the way the flow does.
        let mut x1 = [0.0; 2];
        nf.orbit(epsilon, 1e-6, &mut x1);
        nf.orbit(epsilon, 0.0, &mut x);
        assert!(x[0] * (x1[1] - x[1]) - x[1] * (x1[0] - x[0]) > 0.0);
    }

    #[test]
    fn linear_change_of_coordinates_keeps_omega_mu_and_the_cycles() {
        let (omega, a, b) = (1.7, 0.6, -0.35);
        let field = NormalForm { omega, a, b };
        let x_nf = hopf_normal_form(&field, &[0.0, 0.0], 0.0).unwrap();
        let s = [2.0, 0.7, -0.4, 0.9];
        let det = s[0] * s[3] - s[1] * s[2];
        let s_inv = [s[3] / det, -s[1] / det, -s[2] / det, s[0] / det];
        let moved = Transformed {
            inner: NormalForm { omega, a, b },
            s: s.to_vec(),
            s_inv: s_inv.to_vec(),
        };
        let u_nf = hopf_normal_form(&moved, &[0.0, 0.0], 0.0).unwrap();
        println!(
            "{x_nf:?}\n{u_nf:?}\nω error {:e}, μ' error {:e}, invariant l1 error {:e}, residuals {:?}",
            rel(u_nf.omega, omega),
            rel(u_nf.eigenvalue_derivative, 1.0),
            rel(
                u_nf.first_lyapunov / dot(&mat_vec_c(&s, &u_nf.q), &mat_vec_c(&s, &u_nf.q)).re,
                x_nf.first_lyapunov
            ),
            eigen_residuals(&moved, &u_nf)
        );
        assert!(rel(u_nf.omega, omega) < 1e-14);
        assert!(rel(u_nf.eigenvalue_derivative, 1.0) < 1e-14);
        assert!(!u_nf.is_supercritical());
        assert!(eigen_residuals(&moved, &u_nf).iter().all(|&r| r < 1e-14));
        // l1 scales with |q|²: S q_u is not of unit length in x.
        let sq = mat_vec_c(&s, &u_nf.q);
        let sq_norm2 = dot(&sq, &sq).re;
        assert!((sq_norm2 - 1.0).abs() > 0.1, "S too close to orthogonal");
        let invariant = u_nf.first_lyapunov / sq_norm2;
        assert!(
            rel(invariant, x_nf.first_lyapunov) < 1e-13,
            "l1_u/|S q_u|² = {invariant} against {}",
            x_nf.first_lyapunov
        );
        // The same cycle at the same λ: S maps the u-cycle onto the circle.
        let eps_x = 0.2;
        let lambda = x_nf.lambda_at_amplitude(eps_x);
        let eps_u = eps_x * (x_nf.first_lyapunov / u_nf.first_lyapunov).sqrt();
        assert!(rel(u_nf.lambda_at_amplitude(eps_u), lambda) < 1e-14);
        let exact = (-lambda / a).sqrt();
        let mut u = [0.0; 2];
        for k in 0..8 {
            u_nf.orbit(eps_u, 2.0 * PI * k as f64 / 8.0, &mut u);
            let x = mat_vec(&s, &u);
            assert!(rel(x[0].hypot(x[1]), exact) < 1e-13);
        }
    }

    #[test]
    fn planar_field_matches_guckenheimer_holmes() {
        let omega = 1.3;
        // GH's a on the normal form (f, g) = Re c (x r², y r²) is Re c
        // (16a = 6a + 2a + 2a + 6a): with the first test, l1 = 2a/ω.
        let pure = guckenheimer_holmes(
            omega,
            &[0.0, 0.0, 0.0, 0.7, 0.0, 0.7, 0.0],
            &[0.0, 0.0, 0.0, 0.0, 0.7, 0.0, 0.7],
        );
        assert!(rel(pure, 0.7) < 1e-15, "{pure}");
        let field = Planar {
            omega,
            f: F_COEFFS,
            g: G_COEFFS,
            x0: [0.2, -0.4],
            lambda0: 0.7,
            d: [0.5, -0.3],
        };
        let nf = hopf_normal_form(&field, &[0.2, -0.4], 0.7).unwrap();
        let expected = 2.0 * guckenheimer_holmes(omega, &F_COEFFS, &G_COEFFS) / omega;
        println!(
            "{nf:?}\nexpected l1 {expected}, error {:e}, μ' error {:e}, residuals {:?}",
            rel(nf.first_lyapunov, expected),
            rel(nf.eigenvalue_derivative, 1.5),
            eigen_residuals(&field, &nf)
        );
        assert!(
            rel(nf.first_lyapunov, expected) < 1e-13,
            "l1 = {} against {expected}, error {:e}",
            nf.first_lyapunov,
            rel(nf.first_lyapunov, expected)
        );
        assert!(rel(nf.omega, omega) < 1e-15);
        assert!(
            rel(nf.eigenvalue_derivative, 1.5) < 1e-14,
            "μ' = {}",
            nf.eigenvalue_derivative
        );
        assert!(eigen_residuals(&field, &nf).iter().all(|&r| r < 1e-15));
    }

    #[test]
    fn coupled_stable_direction_enters_through_the_centre_manifold() {
        let (omega, k, m, sigma) = (1.3, 3.5, -2.8, 1.7);
        let field = Coupled {
            omega,
            f: F_COEFFS,
            g: G_COEFFS,
            k,
            m,
            sigma,
        };
        let nf = hopf_normal_form(&field, &[0.0; 3], 0.0).unwrap();
        // w = h(ξ, η) = αξ² + βξη + γη² + O(3) from h_ξ(−ωη) + h_η(ωξ) = −σh + ξ².
        let beta = 2.0 * omega / (4.0 * omega * omega + sigma * sigma);
        let alpha = (1.0 - omega * beta) / sigma;
        let gamma = omega * beta / sigma;
        let (mut f, mut g) = (F_COEFFS, G_COEFFS);
        f[3] += k * alpha;
        f[4] += k * beta;
        f[5] += k * gamma;
        g[4] += m * alpha;
        g[5] += m * beta;
        g[6] += m * gamma;
        let expected = 2.0 * guckenheimer_holmes(omega, &f, &g) / omega;
        let planar_only = 2.0 * guckenheimer_holmes(omega, &F_COEFFS, &G_COEFFS) / omega;
        println!(
            "{nf:?}\nexpected l1 {expected}, without coupling {planar_only}, error {:e}",
            rel(nf.first_lyapunov, expected)
        );
        assert!((expected - planar_only).abs() > 0.1);
        assert!(
            rel(nf.first_lyapunov, expected) < 1e-13,
            "l1 = {} against {expected}, error {:e}",
            nf.first_lyapunov,
            rel(nf.first_lyapunov, expected)
        );
        assert!(rel(nf.eigenvalue_derivative, 1.0) < 1e-14);
        assert!(eigen_residuals(&field, &nf).iter().all(|&r| r < 1e-15));

        // Non-normal coordinates x = S u: the eigenvectors stay accurate and
        // l1/|S q_u|² stays l1.
        let (s1, s2, s3) = (0.8, -1.3, 0.6);
        let s = vec![1.5, 1.5 * s1, 1.5 * s2, 0.0, 0.7, 0.7 * s3, 0.0, 0.0, 1.2];
        let u_inv = [1.0, -s1, s1 * s3 - s2, 0.0, 1.0, -s3, 0.0, 0.0, 1.0];
        let diag_inv = [1.0 / 1.5, 1.0 / 0.7, 1.0 / 1.2];
        let s_inv = (0..9).map(|ij| u_inv[ij] * diag_inv[ij % 3]).collect();
        let moved = Transformed {
            inner: field,
            s,
            s_inv,
        };
        for (i, row) in moved.s.chunks(3).enumerate() {
            for j in 0..3 {
                let e: f64 = (0..3).map(|l| row[l] * moved.s_inv[l * 3 + j]).sum();
                assert!((e - f64::from(u8::from(i == j))).abs() < 1e-15);
            }
        }
        let u_nf = hopf_normal_form(&moved, &[0.0; 3], 0.0).unwrap();
        let residuals = eigen_residuals(&moved, &u_nf);
        println!(
            "{u_nf:?}\nresiduals {residuals:?}, invariant l1 error {:e}, μ' error {:e}",
            rel(
                u_nf.first_lyapunov
                    / dot(&mat_vec_c(&moved.s, &u_nf.q), &mat_vec_c(&moved.s, &u_nf.q)).re,
                expected
            ),
            rel(u_nf.eigenvalue_derivative, 1.0)
        );
        assert!(residuals.iter().all(|&r| r < 1e-14));
        let sq = mat_vec_c(&moved.s, &u_nf.q);
        let invariant = u_nf.first_lyapunov / dot(&sq, &sq).re;
        assert!(
            rel(invariant, expected) < 1e-12,
            "{invariant} against {expected}"
        );
        assert!(rel(u_nf.eigenvalue_derivative, 1.0) < 1e-13);
    }

    /// J(x, λ) v.
    fn jac_times(x: &[f64], lambda: f64, v: &[f64]) -> Vec<f64> {
        let n = x.len();
        let mut f = vec![0.0; n];
        let mut jac = vec![0.0; n * n];
        jacobian(&Smooth, x, lambda, &mut f, &mut jac).unwrap();
        (0..n)
            .map(|i| (0..n).map(|j| jac[j * n + i] * v[j]).sum())
            .collect()
    }

    fn shifted_point(x: &[f64], steps: &[(f64, &[f64])]) -> Vec<f64> {
        (0..x.len())
            .map(|i| x[i] + steps.iter().map(|(h, d)| h * d[i]).sum::<f64>())
            .collect()
    }

    #[test]
    fn b_and_c_match_finite_differences_of_the_jacobian() {
        let x0 = [0.31, -0.72, 0.45];
        let lambda0 = 0.83;
        let forms = Forms {
            field: &Smooth,
            x0: &x0,
            lambda0,
        };
        let u = [0.62, -0.17, 0.94];
        let v = [-0.38, 0.81, 0.26];
        let w = [0.55, 0.33, -0.71];

        let h = 1e-5;
        let plus = jac_times(&shifted_point(&x0, &[(h, &v)]), lambda0, &u);
        let minus = jac_times(&shifted_point(&x0, &[(-h, &v)]), lambda0, &u);
        let b = forms.second(&u, 0.0, &v).unwrap();
        let mut worst: f64 = 0.0;
        for i in 0..3 {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            worst = worst.max((b[i] - fd).abs());
        }
        println!("B against central differences: {worst:e}");
        assert!(worst < 1e-8);

        // D²f[(u, 1), (v, 0)] = A_λ v + B(u, v).
        let mixed = forms.second(&u, 1.0, &v).unwrap();
        let plus = jac_times(&shifted_point(&x0, &[(h, &u)]), lambda0 + h, &v);
        let minus = jac_times(&shifted_point(&x0, &[(-h, &u)]), lambda0 - h, &v);
        let mut worst: f64 = 0.0;
        for i in 0..3 {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            worst = worst.max((mixed[i] - fd).abs());
        }
        println!("A_λ v + B(u, v) against central differences: {worst:e}");
        assert!(worst < 1e-8);

        let h = 1e-4;
        let c = forms.third_real(&u, &v, &w).unwrap();
        let corners = [(h, h, 1.0), (h, -h, -1.0), (-h, h, -1.0), (-h, -h, 1.0)];
        let mut fd = [0.0; 3];
        for (hv, hw, sign) in corners {
            let jv = jac_times(&shifted_point(&x0, &[(hv, &v), (hw, &w)]), lambda0, &u);
            for i in 0..3 {
                fd[i] += sign * jv[i] / (4.0 * h * h);
            }
        }
        let worst = (0..3).map(|i| (c[i] - fd[i]).abs()).fold(0.0, f64::max);
        println!("C against second differences: {worst:e}");
        assert!(worst < 1e-6);

        // Complex arguments by multilinearity, against the real forms.
        let zu: Vec<c64> = u.iter().zip(&w).map(|(&r, &i)| c64::new(r, i)).collect();
        let zv: Vec<c64> = v.iter().zip(&u).map(|(&r, &i)| c64::new(r, -i)).collect();
        let zw: Vec<c64> = w
            .iter()
            .zip(&v)
            .map(|(&r, &i)| c64::new(r, 0.5 * i))
            .collect();
        let bz = forms.b(&zu, &zv).unwrap();
        let (ur, ui) = split(&zu);
        let (vr, vi) = split(&zv);
        let rr = forms.second(&ur, 0.0, &vr).unwrap();
        let ii = forms.second(&ui, 0.0, &vi).unwrap();
        let ri = forms.second(&ur, 0.0, &vi).unwrap();
        let ir = forms.second(&ui, 0.0, &vr).unwrap();
        for i in 0..3 {
            let expected = c64::new(rr[i] - ii[i], ri[i] + ir[i]);
            assert!((bz[i] - expected).norm() < 1e-14);
        }
        // C is symmetric, and C(u, v, w̄) is the conjugate of C(ū, v̄, w).
        let conj = |z: &[c64]| -> Vec<c64> { z.iter().map(|v| v.conj()).collect() };
        let c1 = forms.c(&zu, &zv, &conj(&zw)).unwrap();
        let c2 = forms.c(&conj(&zw), &zu, &zv).unwrap();
        let c3 = forms.c(&conj(&zu), &conj(&zv), &zw).unwrap();
        // And linear in the first argument over C: C(i u, v, w) = i C(u, v, w).
        let iu: Vec<c64> = zu.iter().map(|z| z * c64::new(0.0, 1.0)).collect();
        let c4 = forms.c(&iu, &zv, &conj(&zw)).unwrap();
        for i in 0..3 {
            assert!((c1[i] - c2[i]).norm() < 1e-12 * c1[i].norm().max(1.0));
            assert!((c1[i] - c3[i].conj()).norm() < 1e-12 * c1[i].norm().max(1.0));
            assert!((c4[i] - c1[i] * c64::new(0.0, 1.0)).norm() < 1e-12 * c1[i].norm().max(1.0));
        }
        // The real part of C(zu, zv, zw) against the real forms.
        let (wr, wi) = split(&zw);
        let cz = forms.c(&zu, &zv, &zw).unwrap();
        let t = |a: &[f64], b: &[f64], c: &[f64]| forms.third_real(a, b, c).unwrap();
        let (rrr, rii, iri, iir) = (
            t(&ur, &vr, &wr),
            t(&ur, &vi, &wi),
            t(&ui, &vr, &wi),
            t(&ui, &vi, &wr),
        );
        for i in 0..3 {
            let expected = rrr[i] - rii[i] - iri[i] - iir[i];
            assert!((cz[i].re - expected).abs() < 1e-12 * expected.abs().max(1.0));
        }
    }

    fn rotation_blocks(omegas: &[f64]) -> Vec<f64> {
        let n = 2 * omegas.len();
        let mut m = vec![0.0; n * n];
        for (k, &w) in omegas.iter().enumerate() {
            m[(2 * k) * n + 2 * k + 1] = -w;
            m[(2 * k + 1) * n + 2 * k] = w;
        }
        m
    }

    #[test]
    fn not_an_equilibrium_reports_the_residual() {
        let field = NormalForm {
            omega: 1.7,
            a: -1.0,
            b: 0.0,
        };
        match hopf_normal_form(&field, &[0.1, 0.0], 0.0) {
            Err(NormalFormError::NotAnEquilibrium {
                residual,
                tolerance,
            }) => {
                assert!(rel(residual, 0.17) < 1e-14, "{residual}");
                assert!(tolerance < 1e-7);
            }
            other => panic!("{other:?}"),
        }
        let offset = Linear {
            m: rotation_blocks(&[1.0]),
            offset: 1e-6,
        };
        assert!(matches!(
            hopf_normal_form(&offset, &[0.0, 0.0], 0.0),
            Err(NormalFormError::NotAnEquilibrium { .. })
        ));
        let close = Linear {
            m: rotation_blocks(&[1.0]),
            offset: 1e-12,
        };
        assert!(hopf_normal_form(&close, &[0.0, 0.0], 0.0).is_ok());
    }

    #[test]
    fn spectra_without_a_simple_critical_pair_are_errors() {
        let saddle = Linear {
            m: vec![1.0, 0.0, 0.0, -1.0],
            offset: 0.0,
        };
        assert!(matches!(
            hopf_normal_form(&saddle, &[0.0, 0.0], 0.0),
            Err(NormalFormError::NoComplexPair)
        ));
        let focus = NormalForm {
            omega: 1.7,
            a: -1.0,
            b: 0.0,
        };
        match hopf_normal_form(&focus, &[0.0, 0.0], -0.5) {
            Err(NormalFormError::NotOnImaginaryAxis { eigenvalue, .. }) => {
                assert!(
                    (eigenvalue - c64::new(-0.5, 1.7)).norm() < 1e-14,
                    "{eigenvalue}"
                );
            }
            other => panic!("{other:?}"),
        }
        let mut fold_hopf = vec![0.0; 9];
        fold_hopf[1] = -1.0;
        fold_hopf[3] = 1.0;
        let fold_hopf = Linear {
            m: fold_hopf,
            offset: 0.0,
        };
        assert!(matches!(
            hopf_normal_form(&fold_hopf, &[0.0; 3], 0.0),
            Err(NormalFormError::SingularJacobian { .. })
        ));
        let resonant = Linear {
            m: rotation_blocks(&[1.0, 2.0]),
            offset: 0.0,
        };
        match hopf_normal_form(&resonant, &[0.0; 4], 0.0) {
            Err(NormalFormError::Resonant { eigenvalue, omega }) => {
                assert!((eigenvalue.norm() - 2.0).abs() < 1e-14);
                assert!((omega - 1.0).abs() < 1e-14);
            }
            other => panic!("{other:?}"),
        }
        for omegas in [[1.0, 1.5], [1.0, 1.0]] {
            let double = Linear {
                m: rotation_blocks(&omegas),
                offset: 0.0,
            };
            assert!(
                matches!(
                    hopf_normal_form(&double, &[0.0; 4], 0.0),
                    Err(NormalFormError::Degenerate { .. })
                ),
                "{omegas:?}"
            );
        }
        let one = Linear {
            m: vec![-1.0],
            offset: 0.0,
        };
        assert!(matches!(
            hopf_normal_form(&one, &[0.0], 0.0),
            Err(NormalFormError::NoComplexPair)
        ));
    }

    /// f = (−y, x + ln x): not finite for x ≤ 0.
    struct NanField;

    impl VectorField for NanField {
        fn dim(&self) -> usize {
            2
        }
        fn eval<D: Scalar>(&self, x: &[D], _lambda: D, f: &mut [D]) -> Evaluated {
            f[0] = -x[1];
            f[1] = x[0] + x[0].ln();
            Ok(())
        }
    }

    #[test]
    fn bad_input_and_failing_fields_are_errors() {
        let field = NormalForm {
            omega: 1.7,
            a: -1.0,
            b: 0.0,
        };
        assert!(matches!(
            hopf_normal_form(&field, &[f64::NAN, 0.0], 0.0),
            Err(NormalFormError::NonFinite { what: "x0" })
        ));
        assert!(matches!(
            hopf_normal_form(&field, &[0.0, 0.0], f64::INFINITY),
            Err(NormalFormError::NonFinite { what: "λ0" })
        ));
        assert!(matches!(
            hopf_normal_form(&field, &[0.0; 3], 0.0),
            Err(NormalFormError::WrongDimension {
                expected: 2,
                found: 3
            })
        ));
        assert!(matches!(
            hopf_normal_form(&NanField, &[-1.0, 0.0], 0.0),
            Err(NormalFormError::NonFinite { .. })
        ));
        let err = hopf_normal_form(&Failing, &[0.0, 0.0], 0.0).unwrap_err();
        assert!(matches!(err, NormalFormError::Problem(_)));
        let source = std::error::Error::source(&err).map(|e| e.to_string());
        assert_eq!(source.as_deref(), Some("model undefined here"));
    }
}
