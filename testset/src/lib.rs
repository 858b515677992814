//! Standard two-point BVP test problems with exact or published reference
//! values. The same problems, with the same tolerances, are solved by the
//! scipy side-by-side harness (`benches/scipy/standard_set.py`), so any
//! change here must be mirrored there.

use bvp_core::{AdFunctions, Dims, Evaluated, Linearity, Scalar};

/// Bratu's problem u'' + λ e^u = 0, u(0) = u(1) = 0, as y = (u, u').
#[derive(Clone, Copy, Debug, Default)]
pub struct Bratu;

impl AdFunctions for Bratu {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, _s: D, y: &[D], _p: &[D], lambda: D, f: &mut [D]) -> Evaluated {
        f[0] = y[1];
        f[1] = -lambda * y[0].exp();
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _lambda: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0];
        g[1] = yb[0];
        Ok(())
    }
}

impl Bratu {
    /// λ(θ) = θ² / (2 cosh²(θ/4)): the closed form u(x) = −2 ln[cosh((x − ½)θ/2)
    /// / cosh(θ/4)] solves the problem at this λ.
    pub fn lambda_of_theta(theta: f64) -> f64 {
        let c = (theta / 4.0).cosh();
        theta * theta / (2.0 * c * c)
    }

    /// θ_c at the fold, where dλ/dθ = 0 ⇔ (θ/4) tanh(θ/4) = 1 (bisection).
    pub fn theta_fold() -> f64 {
        let (mut lo, mut hi) = (0.0f64, 10.0f64);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if (mid / 4.0) * (mid / 4.0).tanh() < 1.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// θ on the lower (θ < θ_c) or upper branch at λ, by bisection on the
    /// monotone pieces of λ(θ) (robust up to the fold, unlike Newton).
    pub fn theta(lambda: f64, lower: bool) -> f64 {
        let theta_c = Self::theta_fold();
        let (mut lo, mut hi) = if lower {
            (0.0, theta_c)
        } else {
            (theta_c, 40.0)
        };
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if (Self::lambda_of_theta(mid) > lambda) == lower {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Exact u'(0) = θ tanh(θ/4) on the chosen branch.
    pub fn slope_at_zero(lambda: f64, lower: bool) -> f64 {
        let theta = Self::theta(lambda, lower);
        theta * (theta / 4.0).tanh()
    }

    /// Exact (u, u') at x on the chosen branch.
    pub fn exact(lambda: f64, lower: bool, x: f64) -> [f64; 2] {
        let theta = Self::theta(lambda, lower);
        let arg = (x - 0.5) * theta / 2.0;
        [
            -2.0 * (arg.cosh() / (theta / 4.0).cosh()).ln(),
            -theta * arg.tanh(),
        ]
    }
}

/// Bratu's problem with an accumulator z' = exp(−((s − 0.3)/w)²), z(0) = 0,
/// appended as y = (u, u', z): z never enters u's equations, and its narrow
/// pulse needs far more nodes than u does. `counted` says whether the error
/// control counts z ([`AdFunctions::error_controlled`]); λ is Bratu's.
#[derive(Clone, Copy, Debug)]
pub struct BratuWithPulse {
    /// Width w of the pulse.
    pub width: f64,
    /// Whether the error control counts z.
    pub counted: bool,
}

impl AdFunctions for BratuWithPulse {
    fn dims(&self) -> Dims {
        Dims { n: 3, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, s: D, y: &[D], p: &[D], lambda: D, f: &mut [D]) -> Evaluated {
        Bratu.ode(s, &y[..2], p, lambda, &mut f[..2])?;
        let x = (s - 0.3) / self.width;
        f[2] = (-(x * x)).exp();
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], p: &[D], lambda: D, g: &mut [D]) -> Evaluated {
        Bratu.bc(&ya[..2], &yb[..2], p, lambda, &mut g[..2])?;
        g[2] = ya[2];
        Ok(())
    }
    fn error_controlled(&self, component: usize) -> bool {
        self.counted || component < 2
    }
}

/// The catenary y y'' = 1 + y'², y(±L) = 1, with the half-width L as the
/// continuation parameter λ, on s = x/L ∈ [−1, 1]: u(s) = y(Ls) solves
/// u'' = (L² + u'²)/u, y = (u, u'). Its solutions are u = c cosh(Ls/c) with
/// c cosh(L/c) = 1: two branches (shallow, c → 1, and deep, c → 0, as
/// L → 0) that meet at the fold L* = z*/cosh z*, z* tanh z* = 1.
#[derive(Clone, Copy, Debug, Default)]
pub struct Catenary;

impl AdFunctions for Catenary {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (-1.0, 1.0)
    }
    fn ode<D: Scalar>(&self, _s: D, y: &[D], _p: &[D], lambda: D, f: &mut [D]) -> Evaluated {
        f[0] = y[1];
        f[1] = (lambda * lambda + y[1] * y[1]) / y[0];
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _lambda: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0] - 1.0;
        g[1] = yb[0] - 1.0;
        Ok(())
    }
}

impl Catenary {
    /// z* with z* tanh z* = 1 (bisection).
    pub fn z_fold() -> f64 {
        let (mut lo, mut hi) = (0.5f64, 2.0f64);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid * mid.tanh() < 1.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The half-width at the fold, L* = z*/cosh z* (0.6627434193…).
    pub fn lambda_fold() -> f64 {
        let z = Self::z_fold();
        z / z.cosh()
    }

    /// The residual c cosh(L/c) − 1 that the sag c = u(0) of a solution at
    /// half-width L makes zero.
    pub fn sag_residual(lambda: f64, c: f64) -> f64 {
        c * (lambda / c).cosh() - 1.0
    }

    /// The sag c on the shallow branch at half-width L < L*, by bisection
    /// on z = L/c ∈ (0, z*), where L = z/cosh z increases.
    pub fn shallow_sag(lambda: f64) -> f64 {
        let (mut lo, mut hi) = (0.0f64, Self::z_fold());
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid / mid.cosh() < lambda {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let z = 0.5 * (lo + hi);
        lambda / z
    }
}

/// Troesch's problem y'' = μ sinh(μ y), y(0) = 0, y(1) = 1; μ is the
/// continuation parameter λ.
#[derive(Clone, Copy, Debug, Default)]
pub struct Troesch;

/// Published y'(0) of Troesch's problem at μ = 5 (Chang, "A new algorithm
/// for calculating one-dimensional differential transform of nonlinear
/// functions", and earlier shooting results): 4.575046140e-2.
pub const TROESCH_SLOPE_MU5: f64 = 4.575_046_140e-2;

impl AdFunctions for Troesch {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, _s: D, y: &[D], _p: &[D], mu: D, f: &mut [D]) -> Evaluated {
        f[0] = y[1];
        f[1] = mu * (mu * y[0]).sinh();
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _mu: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0];
        g[1] = yb[0] - 1.0;
        Ok(())
    }
}

/// Boundary layer ε y'' + y' = 0, y(0) = 0, y(1) = 1, with the layer of
/// width O(ε) at s = 0; ε is the continuation parameter λ. Linear.
#[derive(Clone, Copy, Debug, Default)]
pub struct BoundaryLayer;

impl AdFunctions for BoundaryLayer {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, _s: D, y: &[D], _p: &[D], eps: D, f: &mut [D]) -> Evaluated {
        f[0] = y[1];
        f[1] = -y[1] / eps;
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _eps: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0];
        g[1] = yb[0] - 1.0;
        Ok(())
    }
    fn linearity(&self) -> Linearity {
        Linearity::Linear
    }
}

impl BoundaryLayer {
    /// Exact y(s) = (1 − e^{−s/ε}) / (1 − e^{−1/ε}).
    pub fn exact(eps: f64, s: f64) -> f64 {
        (-(s / eps)).exp_m1() / (-(1.0 / eps)).exp_m1()
    }
}

/// Eigenvalue problem y'' + p y = 0, y(0) = y(1) = 0, y'(0) = 1, with the
/// eigenvalue p an unknown parameter; the first eigenpair is p = π²,
/// y = sin(πs)/π.
#[derive(Clone, Copy, Debug, Default)]
pub struct Eigenvalue;

impl AdFunctions for Eigenvalue {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 1 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, _s: D, y: &[D], p: &[D], _l: D, f: &mut [D]) -> Evaluated {
        f[0] = y[1];
        f[1] = -p[0] * y[0];
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _l: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0];
        g[1] = yb[0];
        g[2] = ya[1] - 1.0;
        Ok(())
    }
}

/// Periodic forced Duffing-type oscillator y'' + y' + y + y³ = cos s +
/// sin³ s on [0, 2π] with the non-separated conditions y(0) = y(2π),
/// y'(0) = y'(2π); the exact periodic solution is y = sin s.
#[derive(Clone, Copy, Debug, Default)]
pub struct Periodic;

impl AdFunctions for Periodic {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 2.0 * std::f64::consts::PI)
    }
    fn ode<D: Scalar>(&self, s: D, y: &[D], _p: &[D], _l: D, f: &mut [D]) -> Evaluated {
        let sin = s.sin();
        f[0] = y[1];
        f[1] = s.cos() + sin * sin * sin - y[1] - y[0] - y[0] * y[0] * y[0];
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _l: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0] - yb[0];
        g[1] = ya[1] - yb[1];
        Ok(())
    }
}

/// y'' = 2y³, y(0) = 1, y(1) = 1/2, exact y = 1/(1 + s): smooth and
/// nonlinear, for observed convergence orders.
#[derive(Clone, Copy, Debug, Default)]
pub struct Cubic;

impl AdFunctions for Cubic {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, _s: D, y: &[D], _p: &[D], _l: D, f: &mut [D]) -> Evaluated {
        f[0] = y[1];
        f[1] = y[0] * y[0] * y[0] * 2.0;
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _l: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0] - 1.0;
        g[1] = yb[0] - 0.5;
        Ok(())
    }
}

impl Cubic {
    /// Exact (y, y') = (1/(1+s), −1/(1+s)²).
    pub fn exact(s: f64) -> [f64; 2] {
        [1.0 / (1.0 + s), -1.0 / ((1.0 + s) * (1.0 + s))]
    }
}

/// A linear system y' = A y + q(s) of dimension n on [0, 1] with exact
/// solution y_i(s) = c_i + d_i sin(ω_i s) and general two-point conditions
/// B_a y(0) + B_b y(1) = B_a y*(0) + B_b y*(1). Matrices are row-major.
#[derive(Clone, Debug)]
pub struct LinearSystem {
    /// Dimension n.
    pub n: usize,
    /// A, row-major n×n.
    pub a: Vec<f64>,
    /// B_a, row-major n×n.
    pub ba: Vec<f64>,
    /// B_b, row-major n×n.
    pub bb: Vec<f64>,
    /// Offsets c_i.
    pub c: Vec<f64>,
    /// Amplitudes d_i.
    pub d: Vec<f64>,
    /// Frequencies ω_i.
    pub omega: Vec<f64>,
}

impl LinearSystem {
    /// Largest dimension whose F evaluates (it works on a stack array);
    /// a larger one reports an error.
    pub const MAX_N: usize = 64;

    /// Exact y_i(s).
    pub fn exact(&self, i: usize, s: f64) -> f64 {
        self.c[i] + self.d[i] * (self.omega[i] * s).sin()
    }

    /// Dimension up to which F works on a stack array of this length,
    /// which it fills on every call: the standard set's systems need no
    /// more, and the largest array would cost more to fill than F.
    const SMALL_N: usize = 16;

    fn exact_dual<D: Scalar>(&self, i: usize, s: D) -> (D, D) {
        let (sin, cos) = (s * self.omega[i]).sin_cos();
        (
            sin * self.d[i] + self.c[i],
            cos * (self.d[i] * self.omega[i]),
        )
    }

    /// F with the offsets y − y*(s) in a stack array of length `M` ≥ n.
    fn ode_on_stack<D: Scalar, const M: usize>(&self, s: D, y: &[D], f: &mut [D]) {
        let n = self.n;
        // The exact solution once per component, as a vectorized F would:
        // y − y*(s), and y*'(s) in f.
        let mut offset = [D::from(0.0); M];
        for (j, (o, fj)) in offset.iter_mut().zip(f.iter_mut()).take(n).enumerate() {
            let (exact, slope) = self.exact_dual(j, s);
            *o = y[j] - exact;
            *fj = slope;
        }
        for (i, fi) in f.iter_mut().enumerate().take(n) {
            for (j, o) in offset.iter().enumerate().take(n) {
                *fi += *o * self.a[i * n + j];
            }
        }
    }
}

impl AdFunctions for LinearSystem {
    fn dims(&self) -> Dims {
        Dims {
            n: self.n,
            n_params: 0,
        }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, s: D, y: &[D], _p: &[D], _l: D, f: &mut [D]) -> Evaluated {
        let n = self.n;
        if n > LinearSystem::MAX_N {
            return Err(format!(
                "the linear system's dimension {n} exceeds {}",
                LinearSystem::MAX_N
            )
            .into());
        }
        if n <= LinearSystem::SMALL_N {
            self.ode_on_stack::<D, { LinearSystem::SMALL_N }>(s, y, f);
        } else {
            self.ode_on_stack::<D, { LinearSystem::MAX_N }>(s, y, f);
        }
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _l: D, g: &mut [D]) -> Evaluated {
        let n = self.n;
        for (i, gi) in g.iter_mut().enumerate().take(n) {
            let mut acc = D::from(0.0);
            for j in 0..n {
                acc += (ya[j] - self.exact(j, 0.0)) * self.ba[i * n + j]
                    + (yb[j] - self.exact(j, 1.0)) * self.bb[i * n + j];
            }
            *gi = acc;
        }
        Ok(())
    }
    fn linearity(&self) -> Linearity {
        Linearity::Linear
    }
}

/// The buckled elastica y'' + λ sin y = 0, y(0) = y(π) = 0, as y = (y, y'):
/// a pendulum whose half-period is π. The trivial branch y = 0 has simple
/// branch points (pitchforks) at λ = k², k = 1, 2, …, where the nontrivial
/// branches with k − 1 interior zeros bifurcate.
#[derive(Clone, Copy, Debug, Default)]
pub struct Elastica;

impl AdFunctions for Elastica {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, std::f64::consts::PI)
    }
    fn ode<D: Scalar>(&self, _s: D, y: &[D], _p: &[D], lambda: D, f: &mut [D]) -> Evaluated {
        f[0] = y[1];
        f[1] = -lambda * y[0].sin();
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _lambda: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0];
        g[1] = yb[0];
        Ok(())
    }
}

impl Elastica {
    /// λ on the first nontrivial branch through a solution with slope
    /// `slope` = y'(0) > 0: with m = sin²(y_max/2), energy conservation
    /// gives y'(0)² = 4λm, and the half-period condition √λ·π = 2K(m).
    /// Solved for λ by bisection on √λ·π − 2K(y'(0)²/(4λ)), which increases
    /// in λ on λ > y'(0)²/4.
    pub fn first_branch_lambda(slope: f64) -> f64 {
        let residual = |lambda: f64| {
            let m = slope * slope / (4.0 * lambda);
            lambda.sqrt() * std::f64::consts::PI - 2.0 * elliptic_k(m)
        };
        let mut lo = 0.25 * slope * slope * (1.0 + 1e-15);
        let mut hi = lo.max(1.0);
        while residual(hi) < 0.0 {
            hi *= 2.0;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if residual(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

/// The complete elliptic integral of the first kind K(m) = ∫₀^{π/2}
/// (1 − m sin²θ)^{-1/2} dθ, 0 ≤ m < 1, by the arithmetic-geometric mean:
/// K(m) = π / (2 AGM(1, √(1 − m))).
pub fn elliptic_k(m: f64) -> f64 {
    let (mut a, mut g) = (1.0f64, (1.0 - m).sqrt());
    for _ in 0..60 {
        let next = (0.5 * (a + g), (a * g).sqrt());
        if (next.0 - next.1).abs() <= 1e-16 * next.0 {
            a = next.0;
            break;
        }
        (a, g) = next;
    }
    std::f64::consts::PI / (2.0 * a)
}

/// y'' + λ(y + y²) = 0, y(0) = y(π) = 0, as y = (y, y'): the trivial branch
/// y = 0 has transcritical branch points at λ = k². Through λ = 1 the
/// bifurcating branch is y = ε sin s + O(ε²), λ = 1 + λ₁ε + O(ε²) with
/// λ₁ = −∫₀^π sin³ / ∫₀^π sin² = −8/(3π) (the solvability condition at
/// second order).
#[derive(Clone, Copy, Debug, Default)]
pub struct Transcritical;

impl AdFunctions for Transcritical {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, std::f64::consts::PI)
    }
    fn ode<D: Scalar>(&self, _s: D, y: &[D], _p: &[D], lambda: D, f: &mut [D]) -> Evaluated {
        f[0] = y[1];
        f[1] = -lambda * (y[0] + y[0] * y[0]);
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _lambda: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0];
        g[1] = yb[0];
        Ok(())
    }
}

impl Transcritical {
    /// dλ/dy'(0) on the bifurcating branch at the branch point λ = 1.
    pub const SLOPE_AT_FIRST_BRANCH_POINT: f64 = -8.0 / (3.0 * std::f64::consts::PI);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// K(0) = π/2 and K(1/2) = Γ(1/4)²/(4√π) = 1.8540746773013719.
    #[test]
    fn elliptic_k_matches_closed_forms() {
        assert!((elliptic_k(0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((elliptic_k(0.5) - 1.854_074_677_301_371_9).abs() < 1e-14);
    }

    /// The first elastica branch starts at λ = 1 as y'(0) → 0, and λ grows
    /// with the amplitude (K increases in m).
    #[test]
    fn first_elastica_branch_starts_at_one() {
        assert!((Elastica::first_branch_lambda(1e-6) - 1.0).abs() < 1e-10);
        let (a, b) = (
            Elastica::first_branch_lambda(0.5),
            Elastica::first_branch_lambda(1.0),
        );
        assert!(1.0 < a && a < b, "{a} {b}");
    }

    /// A 2×2 system with A = [[1, 2], [3, 4]]: F(s, y) = y*'(s) + A (y − y*(s))
    /// at y = y* + (1, −1), against the formula evaluated by hand.
    fn two_by_two() -> LinearSystem {
        LinearSystem {
            n: 2,
            a: vec![1.0, 2.0, 3.0, 4.0],
            ba: vec![1.0, 0.0, 0.0, 0.0],
            bb: vec![0.0, 0.0, 0.0, 1.0],
            c: vec![0.5, -1.0],
            d: vec![2.0, 0.25],
            omega: vec![1.5, 3.0],
        }
    }

    #[test]
    fn linear_system_f_is_the_exact_slope_plus_a_times_the_offset() {
        let sys = two_by_two();
        let s = 0.3;
        let y = [sys.exact(0, s) + 1.0, sys.exact(1, s) - 1.0];
        let mut f = [0.0; 2];
        sys.ode(s, &y, &[], 0.0, &mut f).unwrap();
        let slope = |i: usize| sys.d[i] * sys.omega[i] * (sys.omega[i] * s).cos();
        // A (1, −1) = (1 − 2, 3 − 4).
        assert!((f[0] - (slope(0) - 1.0)).abs() < 1e-14, "{f:?}");
        assert!((f[1] - (slope(1) - 1.0)).abs() < 1e-14, "{f:?}");
    }

    /// Both stack arrays (n up to 16, and beyond): with A = diag(1, …, n)
    /// and y = y* + 1, F_i = y*_i' + i + 1.
    #[test]
    fn linear_system_f_is_the_same_formula_on_either_stack_array() {
        for n in [LinearSystem::SMALL_N, LinearSystem::SMALL_N + 4] {
            let sys = LinearSystem {
                n,
                a: (0..n * n)
                    .map(|k| {
                        if k / n == k % n {
                            (k / n + 1) as f64
                        } else {
                            0.0
                        }
                    })
                    .collect(),
                ba: vec![0.0; n * n],
                bb: vec![0.0; n * n],
                c: (0..n).map(|i| 0.1 * i as f64).collect(),
                d: vec![1.0; n],
                omega: (0..n).map(|i| 1.0 + 0.2 * i as f64).collect(),
            };
            let s = 0.7;
            let y: Vec<f64> = (0..n).map(|i| sys.exact(i, s) + 1.0).collect();
            let mut f = vec![0.0; n];
            sys.ode(s, &y, &[], 0.0, &mut f).unwrap();
            for (i, fi) in f.iter().enumerate() {
                let slope = sys.omega[i] * (sys.omega[i] * s).cos();
                let expected = slope + (i + 1) as f64;
                assert!(
                    (fi - expected).abs() < 1e-13,
                    "n = {n}, i = {i}: {fi} {expected}"
                );
            }
        }
    }

    #[test]
    fn a_linear_system_beyond_its_stack_arrays_is_an_error() {
        let n = LinearSystem::MAX_N + 1;
        let sys = LinearSystem {
            n,
            a: vec![0.0; n * n],
            ba: vec![0.0; n * n],
            bb: vec![0.0; n * n],
            c: vec![0.0; n],
            d: vec![0.0; n],
            omega: vec![1.0; n],
        };
        let (y, mut f) = (vec![0.0; n], vec![0.0; n]);
        let err = sys.ode(0.5, &y, &[], 0.0, &mut f).unwrap_err();
        assert!(err.to_string().contains("exceeds 64"), "{err}");
    }
}
