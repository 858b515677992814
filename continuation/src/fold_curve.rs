//! Two-parameter continuation of turning points: the fold curve of a BVP
//! with parameters (λ, μ), traced in μ by either algorithm as the branch of
//! an extended BVP, with cusps (two turning points merging) as its turning
//! points in μ.
//!
//! At a turning point in λ the linearization H_(y,p) of the problem has a
//! null function φ = (φ_y, φ_p). The extended problem has the unknowns
//! x = [y, φ_y, w], constants [p, φ_p, λ] and continuation parameter μ:
//!
//! ```text
//! y'   = F(s, y, p, λ, μ)
//! φ_y' = F_y φ_y + F_p φ_p                  (the linearization acting on φ)
//! w'   = φ_y·φ_y
//! G(y(a), y(b), p, λ, μ) = 0
//! G_ya φ_y(a) + G_yb φ_y(b) + G_p φ_p = 0
//! w(a) = 0,   w(b) + (b − a) φ_p·φ_p = 1      (φ's normalization)
//! ```
//!
//! (AUTO-07p's fold continuation with the same normalization.) It is
//! regular at a nondegenerate fold, and along its branch λ(s), μ(s) trace
//! the fold curve. Where μ turns, λ_yy = 0 on the fold curve: the two
//! turning points of the one-parameter problem on either side merge, a
//! cusp. The linearization is the directional derivative of F and G along
//! φ, computed with one dual number over the caller's scalar, so that
//! [`AutoDiff`] differentiates the whole extended problem exactly (second
//! derivatives of the user's F by nested duals).

use bvp_core::num_dual::Dual;
use bvp_core::{
    AdFunctions, AutoDiff, Dims, Evaluated, InitialGuess, PiecewisePolynomial, Scalar, Solution,
    Solver, SolverOptions,
};

use crate::branch::{BranchPoint, PointKind};
use crate::error::ContinuationError;
use crate::tangent_problem::unit_tangent;

/// A BVP y' = F(s, y, p, λ, μ), G(y(a), y(b), p, λ, μ) = 0 with two
/// parameters, written generically over a [`Scalar`] as [`AdFunctions`]
/// problems are.
pub trait TwoParameterFunctions: Sync {
    /// Problem sizes.
    fn dims(&self) -> Dims;
    /// The interval [a, b].
    fn interval(&self) -> (f64, f64);
    /// Writes F(s, y, p, λ, μ) into `f`.
    fn ode<D: Scalar>(&self, s: D, y: &[D], p: &[D], lambda: D, mu: D, f: &mut [D]) -> Evaluated;
    /// Writes G(y(a), y(b), p, λ, μ) into `g`.
    fn bc<D: Scalar>(
        &self,
        ya: &[D],
        yb: &[D],
        p: &[D],
        lambda: D,
        mu: D,
        g: &mut [D],
    ) -> Evaluated;
}

/// The problem at a fixed μ, with λ as its continuation parameter.
#[derive(Debug)]
pub struct AtSecondParameter<'a, P> {
    problem: &'a P,
    mu: f64,
}

impl<P> Clone for AtSecondParameter<'_, P> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<P> Copy for AtSecondParameter<'_, P> {}

impl<'a, P> AtSecondParameter<'a, P> {
    /// `problem` at μ = `mu`.
    pub fn new(problem: &'a P, mu: f64) -> Self {
        Self { problem, mu }
    }
}

impl<P: TwoParameterFunctions> AdFunctions for AtSecondParameter<'_, P> {
    fn dims(&self) -> Dims {
        self.problem.dims()
    }
    fn interval(&self) -> (f64, f64) {
        self.problem.interval()
    }
    fn ode<D: Scalar>(&self, s: D, y: &[D], p: &[D], lambda: D, f: &mut [D]) -> Evaluated {
        self.problem.ode(s, y, p, lambda, D::from(self.mu), f)
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], p: &[D], lambda: D, g: &mut [D]) -> Evaluated {
        self.problem.bc(ya, yb, p, lambda, D::from(self.mu), g)
    }
}

/// The extended problem whose branch is the fold curve of `P`, continued
/// in μ (see the module documentation). Wrap it in [`AutoDiff`] to solve
/// and continue it.
#[derive(Debug)]
pub struct FoldCurve<'a, P> {
    problem: &'a P,
}

impl<P> Clone for FoldCurve<'_, P> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<P> Copy for FoldCurve<'_, P> {}

/// Entries held on the stack by [`Buffer`]: problems up to this size
/// evaluate the extended problem without allocating.
const STACK: usize = 16;

/// A buffer of `len` values: on the stack up to [`STACK`] of them (the
/// scalar type is generic, so no thread-local buffer can hold it), on the
/// heap beyond.
enum Buffer<T> {
    Stack([T; STACK], usize),
    Heap(Vec<T>),
}

impl<T: Copy> Buffer<T> {
    fn new(len: usize, fill: T) -> Self {
        if len <= STACK {
            Buffer::Stack([fill; STACK], len)
        } else {
            Buffer::Heap(vec![fill; len])
        }
    }
}

impl<T> std::ops::Deref for Buffer<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        match self {
            Buffer::Stack(a, len) => &a[..*len],
            Buffer::Heap(v) => v,
        }
    }
}

impl<T> std::ops::DerefMut for Buffer<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        match self {
            Buffer::Stack(a, len) => &mut a[..*len],
            Buffer::Heap(v) => v,
        }
    }
}

/// The dual inputs and outputs of one evaluation of the user's F or G.
struct DualBuffers<D> {
    ya: Buffer<Dual<D>>,
    yb: Buffer<Dual<D>>,
    p: Buffer<Dual<D>>,
    out: Buffer<Dual<D>>,
}

impl<D: Scalar> DualBuffers<D> {
    fn new(n: usize, np: usize, n_out: usize) -> Self {
        let zero = Dual::from_re(D::from(0.0));
        Self {
            ya: Buffer::new(n, zero),
            yb: Buffer::new(n, zero),
            p: Buffer::new(np, zero),
            out: Buffer::new(n_out, zero),
        }
    }
}

impl<'a, P: TwoParameterFunctions> FoldCurve<'a, P> {
    /// The fold curve of `problem`.
    pub fn new(problem: &'a P) -> Self {
        Self { problem }
    }

    /// The extended problem's start at μ = `mu` from `fold`, a turning
    /// point in λ located on a branch of [`AtSecondParameter`]`(problem,
    /// mu)`: its solution, and the unit null function of H_(y,p) there
    /// (the tangent at the fold, whose τ vanishes), solved to `options`.
    pub fn start(
        &self,
        fold: &BranchPoint,
        mu: f64,
        options: &SolverOptions,
    ) -> Result<Solution, ContinuationError> {
        let invalid = |reason: String| ContinuationError::InvalidStart { reason };
        if fold.kind != PointKind::Fold {
            return Err(invalid(format!(
                "a fold curve starts at a located turning point, not a {:?} point",
                fold.kind
            )));
        }
        let one = AutoDiff::new(AtSecondParameter::new(self.problem, mu));
        let point = &fold.solution;
        let mut solver = Solver::new(options.clone());
        let null = unit_tangent(&one, point, None, &mut solver)
            .map_err(|e| invalid(format!("no null function at the fold: {e}")))?;
        let d = self.problem.dims();
        let (a, b) = self.problem.interval();
        let phi_p = &null.function.params;
        let scale = {
            let norm2 = 1.0 - null.tau * null.tau;
            if norm2.is_nan() || norm2 <= 0.0 {
                return Err(invalid(format!(
                    "the tangent at the fold has τ = {}: not a turning point",
                    null.tau
                )));
            }
            1.0 / norm2.sqrt()
        };
        let p_part = (b - a) * phi_p.iter().map(|v| v * v).sum::<f64>() * scale * scale;
        let guess = |s: f64, out: &mut [f64]| {
            point.eval_into(s, &mut out[..d.n]);
            null.function.eval_into(s, &mut out[d.n..2 * d.n]);
            for v in &mut out[d.n..2 * d.n] {
                *v *= scale;
            }
            out[2 * d.n] = (1.0 - p_part) * (s - a) / (b - a);
        };
        let mut params = point.function.params.clone();
        params.extend(phi_p.iter().map(|v| v * scale));
        params.push(point.lambda);
        solver
            .solve(
                &AutoDiff::new(*self),
                mu,
                InitialGuess::Function {
                    mesh: point.function.mesh.clone(),
                    y: &guess,
                    params,
                },
            )
            .map_err(|e| {
                invalid(format!(
                    "the extended problem did not solve at the fold: {e}"
                ))
            })
    }

    /// The fold point (y, p) at λ of a solution of the extended problem,
    /// with λ as its `lambda`.
    pub fn fold_point(&self, extended: &Solution) -> Solution {
        let d = self.problem.dims();
        let ne = 2 * d.n + 1;
        let take = |v: &[f64]| -> Vec<f64> {
            v.chunks_exact(ne)
                .flat_map(|c| c[..d.n].iter().copied())
                .collect()
        };
        let q = &extended.function.params;
        let lambda = Self::lambda(self, extended);
        let mut stats = extended.stats.clone();
        stats.mesh_history.clear();
        Solution {
            scheme: extended.scheme,
            lambda,
            function: PiecewisePolynomial {
                dims: d,
                mesh: extended.function.mesh.clone(),
                y: take(&extended.function.y),
                yp: take(&extended.function.yp),
                ypp: take(&extended.function.ypp),
                params: q[..d.n_params].to_vec(),
            },
            interval_errors: extended.interval_errors.clone(),
            max_error: extended.max_error,
            parameter_errors: extended
                .parameter_errors
                .get(..d.n_params)
                .map_or_else(Vec::new, <[f64]>::to_vec),
            bc_residual: extended.bc_residual,
            verified: extended.verified,
            newton_determinant: None,
            parameter_derivative: None,
            stats,
        }
    }

    /// λ of the fold at a solution of the extended problem.
    pub fn lambda(&self, extended: &Solution) -> f64 {
        let np = self.problem.dims().n_params;
        extended
            .function
            .params
            .get(2 * np)
            .copied()
            .unwrap_or(f64::NAN)
    }
}

impl<P: TwoParameterFunctions> AdFunctions for FoldCurve<'_, P> {
    fn dims(&self) -> Dims {
        let d = self.problem.dims();
        Dims {
            n: 2 * d.n + 1,
            n_params: 2 * d.n_params + 1,
        }
    }
    /// y and φ_y, not the accumulator w of φ's normalization, whose error
    /// only rescales the null function.
    fn error_controlled(&self, component: usize) -> bool {
        component < 2 * self.problem.dims().n
    }
    fn interval(&self) -> (f64, f64) {
        self.problem.interval()
    }
    fn ode<D: Scalar>(&self, s: D, x: &[D], q: &[D], mu: D, f: &mut [D]) -> Evaluated {
        let Dims { n, n_params: np } = self.problem.dims();
        let mut buf = DualBuffers::<D>::new(n, np, n);
        for i in 0..n {
            buf.ya[i] = Dual::new(x[i], x[n + i]);
        }
        for l in 0..np {
            buf.p[l] = Dual::new(q[l], q[np + l]);
        }
        let lambda = Dual::from_re(q[2 * np]);
        self.problem.ode(
            Dual::from_re(s),
            &buf.ya,
            &buf.p,
            lambda,
            Dual::from_re(mu),
            &mut buf.out,
        )?;
        let mut norm = D::from(0.0);
        for i in 0..n {
            f[i] = buf.out[i].re;
            f[n + i] = buf.out[i].eps;
            norm += x[n + i] * x[n + i];
        }
        f[2 * n] = norm;
        Ok(())
    }
    fn bc<D: Scalar>(&self, xa: &[D], xb: &[D], q: &[D], mu: D, g: &mut [D]) -> Evaluated {
        let Dims { n, n_params: np } = self.problem.dims();
        let m = n + np;
        let (a, b) = self.problem.interval();
        let mut buf = DualBuffers::<D>::new(n, np, m);
        for i in 0..n {
            buf.ya[i] = Dual::new(xa[i], xa[n + i]);
            buf.yb[i] = Dual::new(xb[i], xb[n + i]);
        }
        let mut p_norm = D::from(0.0);
        for l in 0..np {
            buf.p[l] = Dual::new(q[l], q[np + l]);
            p_norm += q[np + l] * q[np + l];
        }
        let lambda = Dual::from_re(q[2 * np]);
        self.problem.bc(
            &buf.ya,
            &buf.yb,
            &buf.p,
            lambda,
            Dual::from_re(mu),
            &mut buf.out,
        )?;
        for i in 0..m {
            g[i] = buf.out[i].re;
            g[m + i] = buf.out[i].eps;
        }
        g[2 * m] = xa[2 * n];
        g[2 * m + 1] = xb[2 * n] + p_norm * (b - a) - 1.0;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y'' + λ exp(y/(1 + μy)) = 0 with a parameter p in the boundary
    /// condition y(1) = p and the closing condition y'(0) = p².
    struct Model;

    impl TwoParameterFunctions for Model {
        fn dims(&self) -> Dims {
            Dims { n: 2, n_params: 1 }
        }
        fn interval(&self) -> (f64, f64) {
            (0.0, 1.0)
        }
        fn ode<D: Scalar>(&self, _s: D, y: &[D], p: &[D], l: D, mu: D, f: &mut [D]) -> Evaluated {
            f[0] = y[1] + p[0] * 0.1;
            f[1] = -l * (y[0] / (mu * y[0] + 1.0)).exp();
            Ok(())
        }
        fn bc<D: Scalar>(
            &self,
            ya: &[D],
            yb: &[D],
            p: &[D],
            _l: D,
            _mu: D,
            g: &mut [D],
        ) -> Evaluated {
            g[0] = ya[0];
            g[1] = yb[0] - p[0];
            g[2] = ya[1] - p[0] * p[0];
            Ok(())
        }
    }

    /// The extended problem's φ rows are the directional derivatives of F
    /// and G along (φ_y, φ_p), against central differences, and its norm
    /// rows are ∫φ_y² + (b − a)φ_p² − 1.
    #[test]
    fn linearization_rows_are_directional_derivatives() {
        let curve = FoldCurve::new(&Model);
        let (y, phi, p, phi_p, l, mu) = ([0.3, -0.7], [0.4, 0.9], 0.2, -0.5, 1.7, 0.15);
        let x = [y[0], y[1], phi[0], phi[1], 0.25];
        let q = [p, phi_p, l];
        let mut f = [0.0; 5];
        curve.ode(0.4, &x, &q, mu, &mut f).expect("finite");
        let h = 1e-6;
        let (mut fp, mut fm) = ([0.0; 2], [0.0; 2]);
        let shifted = |sign: f64| {
            (
                [y[0] + sign * h * phi[0], y[1] + sign * h * phi[1]],
                [p + sign * h * phi_p],
            )
        };
        let (yp, pp) = shifted(1.0);
        let (ym, pm) = shifted(-1.0);
        Model.ode(0.4, &yp, &pp, l, mu, &mut fp).expect("finite");
        Model.ode(0.4, &ym, &pm, l, mu, &mut fm).expect("finite");
        for i in 0..2 {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            assert!(
                (f[2 + i] - fd).abs() < 1e-8,
                "row {i}: {} against {fd}",
                f[2 + i]
            );
        }
        assert!((f[4] - (phi[0] * phi[0] + phi[1] * phi[1])).abs() < 1e-15);
        let xb = [0.1, 0.2, -0.3, 0.6, 0.8];
        let mut g = [0.0; 8];
        curve.bc(&x, &xb, &q, mu, &mut g).expect("finite");
        let (mut gp, mut gm) = ([0.0; 3], [0.0; 3]);
        let ya = |sign: f64| [x[0] + sign * h * x[2], x[1] + sign * h * x[3]];
        let yb = |sign: f64| [xb[0] + sign * h * xb[2], xb[1] + sign * h * xb[3]];
        Model
            .bc(&ya(1.0), &yb(1.0), &pp, l, mu, &mut gp)
            .expect("finite");
        Model
            .bc(&ya(-1.0), &yb(-1.0), &pm, l, mu, &mut gm)
            .expect("finite");
        for i in 0..3 {
            let fd = (gp[i] - gm[i]) / (2.0 * h);
            assert!(
                (g[3 + i] - fd).abs() < 1e-8,
                "row {i}: {} against {fd}",
                g[3 + i]
            );
        }
        assert_eq!(g[6], x[4]);
        assert!((g[7] - (xb[4] + phi_p * phi_p - 1.0)).abs() < 1e-15);
    }
}
