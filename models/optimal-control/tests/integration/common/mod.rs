//! Test problems with closed-form or independently known solutions, and a
//! central-difference check of every Jacobian a `BvpProblem` provides.

#![allow(dead_code)]

use bvp_core::Scalar;
use bvp_core::{BcJacobian, Block, BvpProblem, OdeJacobian};
use optimal_control::{OptimalControlProblem, Time};

/// Minimum-energy double integrator: x₁' = x₂, x₂' = u, J = ∫₀¹ u²/2,
/// x(0) = (0, 0), x(1) = (1, 0). Extremal u = 6 − 12t, J = 6.
/// `newton` hides the closed form π = −λ₂.
pub struct DoubleIntegrator {
    pub newton: bool,
}

impl OptimalControlProblem for DoubleIntegrator {
    fn n_state(&self) -> usize {
        2
    }
    fn n_control(&self) -> usize {
        1
    }
    fn n_initial_conditions(&self) -> usize {
        2
    }
    fn n_final_conditions(&self) -> usize {
        2
    }
    fn initial_time(&self) -> Time {
        Time::Fixed(0.0)
    }
    fn final_time(&self) -> Time {
        Time::Fixed(1.0)
    }
    fn running_cost<D: Scalar>(&self, _t: D, _x: &[D], u: &[D], _mu: D) -> D {
        u[0] * u[0] * 0.5
    }
    fn dynamics<D: Scalar>(&self, _t: D, x: &[D], u: &[D], _mu: D, f: &mut [D]) {
        f[0] = x[1];
        f[1] = u[0];
    }
    fn initial_conditions<D: Scalar>(&self, _a: D, xa: &[D], _mu: D, sigma: &mut [D]) {
        sigma[0] = xa[0];
        sigma[1] = xa[1];
    }
    fn final_conditions<D: Scalar>(&self, _b: D, xb: &[D], _mu: D, psi: &mut [D]) {
        psi[0] = xb[0] - 1.0;
        psi[1] = xb[1];
    }
    fn control_law<D: Scalar>(&self, _t: D, _x: &[D], lambda: &[D], _mu: D, u: &mut [D]) -> bool {
        if self.newton {
            return false;
        }
        u[0] = -lambda[1];
        true
    }
}

/// x' = u, x(0) = 0, x(T) = 1, J = ∫₀ᵀ (1 + u²/2) dt with T free.
/// Extremal u = √2, T = 1/√2, J = √2, λ = −√2, ν = √2.
pub struct FreeFinalTime {
    pub guess: f64,
}

impl OptimalControlProblem for FreeFinalTime {
    fn n_state(&self) -> usize {
        1
    }
    fn n_control(&self) -> usize {
        1
    }
    fn n_initial_conditions(&self) -> usize {
        1
    }
    fn n_final_conditions(&self) -> usize {
        1
    }
    fn initial_time(&self) -> Time {
        Time::Fixed(0.0)
    }
    fn final_time(&self) -> Time {
        Time::Free { guess: self.guess }
    }
    fn running_cost<D: Scalar>(&self, _t: D, _x: &[D], u: &[D], _mu: D) -> D {
        u[0] * u[0] * 0.5 + 1.0
    }
    fn dynamics<D: Scalar>(&self, _t: D, _x: &[D], u: &[D], _mu: D, f: &mut [D]) {
        f[0] = u[0];
    }
    fn initial_conditions<D: Scalar>(&self, _a: D, xa: &[D], _mu: D, sigma: &mut [D]) {
        sigma[0] = xa[0];
    }
    fn final_conditions<D: Scalar>(&self, _b: D, xb: &[D], _mu: D, psi: &mut [D]) {
        psi[0] = xb[0] - 1.0;
    }
    fn control_law<D: Scalar>(&self, _t: D, _x: &[D], lambda: &[D], _mu: D, u: &mut [D]) -> bool {
        u[0] = -lambda[0];
        true
    }
}

/// The double integrator with L = u²/2 + u⁴/4: H_u = u + u³ + λ₂ = 0 is a
/// depressed cubic whose one real root is Cardano's formula.
/// `newton` hides it.
pub struct Quartic {
    pub newton: bool,
}

/// The real root of u³ + u + q = 0 by Cardano's formula (the discriminant
/// is positive). The two cube roots multiply to −1/3, so the smaller one is
/// taken as −1/(3A) from the larger A instead of by a cancelling difference,
/// which keeps the root accurate to round-off for large |q|.
pub fn cardano<D: Scalar>(q: D) -> D {
    let r = (q * q * 0.25 + 1.0 / 27.0).sqrt();
    if q >= 0.0 {
        let big = (r + q * 0.5).cbrt();
        (big * 3.0).recip() - big
    } else {
        let big = (r - q * 0.5).cbrt();
        big - (big * 3.0).recip()
    }
}

impl OptimalControlProblem for Quartic {
    fn n_state(&self) -> usize {
        2
    }
    fn n_control(&self) -> usize {
        1
    }
    fn n_initial_conditions(&self) -> usize {
        2
    }
    fn n_final_conditions(&self) -> usize {
        2
    }
    fn initial_time(&self) -> Time {
        Time::Fixed(0.0)
    }
    fn final_time(&self) -> Time {
        Time::Fixed(1.0)
    }
    fn running_cost<D: Scalar>(&self, _t: D, _x: &[D], u: &[D], _mu: D) -> D {
        let u2 = u[0] * u[0];
        u2 * 0.5 + u2 * u2 * 0.25
    }
    fn dynamics<D: Scalar>(&self, _t: D, x: &[D], u: &[D], _mu: D, f: &mut [D]) {
        f[0] = x[1];
        f[1] = u[0];
    }
    fn initial_conditions<D: Scalar>(&self, _a: D, xa: &[D], _mu: D, sigma: &mut [D]) {
        sigma[0] = xa[0];
        sigma[1] = xa[1];
    }
    fn final_conditions<D: Scalar>(&self, _b: D, xb: &[D], _mu: D, psi: &mut [D]) {
        psi[0] = xb[0] - 1.0;
        psi[1] = xb[1];
    }
    fn control_law<D: Scalar>(&self, _t: D, _x: &[D], lambda: &[D], _mu: D, u: &mut [D]) -> bool {
        if self.newton {
            return false;
        }
        u[0] = cardano(lambda[1]);
        true
    }
}

/// A problem exercising every Jacobian entry: two controls coupled in L,
/// explicit t and μ dependence, an endpoint cost, σ depending on a, ψ on b,
/// both times free, π by Newton.
pub struct KitchenSink;

impl OptimalControlProblem for KitchenSink {
    fn n_state(&self) -> usize {
        2
    }
    fn n_control(&self) -> usize {
        2
    }
    fn n_initial_conditions(&self) -> usize {
        1
    }
    fn n_final_conditions(&self) -> usize {
        2
    }
    fn initial_time(&self) -> Time {
        Time::Free { guess: 0.1 }
    }
    fn final_time(&self) -> Time {
        Time::Free { guess: 1.3 }
    }
    fn running_cost<D: Scalar>(&self, t: D, x: &[D], u: &[D], mu: D) -> D {
        let w = t.sin() * 0.1 + 1.0;
        (u[0] * u[0] + u[1] * u[1]) * w * 0.5
            + u[0] * u[1] * 0.3
            + u[0].powi(4) * 0.25
            + mu * x[0] * x[0] * x[1]
            + u[1] * x[0] * t * 0.2
    }
    fn dynamics<D: Scalar>(&self, t: D, x: &[D], u: &[D], mu: D, f: &mut [D]) {
        f[0] = x[1] + u[0] * (mu * t).cos();
        f[1] = u[1] + x[0] * x[1] * 0.5 - (x[0] * mu).sin() + u[0] * u[0] * 0.1;
    }
    fn endpoint_cost<D: Scalar>(&self, a: D, xa: &[D], b: D, xb: &[D], mu: D) -> D {
        a * a + xa[0] * xb[1] + mu * b + (b * xb[0]).sin() * 0.5
    }
    fn initial_conditions<D: Scalar>(&self, a: D, xa: &[D], mu: D, sigma: &mut [D]) {
        sigma[0] = xa[0] - a.sin() * mu + xa[1] * a;
    }
    fn final_conditions<D: Scalar>(&self, b: D, xb: &[D], mu: D, psi: &mut [D]) {
        psi[0] = xb[0] * b - 1.0;
        psi[1] = xb[1] * xb[1] - mu + b * b * 0.1;
    }
    fn control_guess(&self, _t: f64, _x: &[f64], _lambda: &[f64], _mu: f64, u0: &mut [f64]) {
        u0.fill(0.0);
    }
}

/// Largest discrepancy of each Jacobian against central differences, each
/// entry measured relative to max(1, |its column|∞).
#[derive(Debug, Default)]
pub struct JacobianErrors {
    pub ode_dy: f64,
    pub ode_dp: f64,
    pub ode_dlambda: f64,
    pub ode_ds: f64,
    pub bc_dya: f64,
    pub bc_dyb: f64,
    pub bc_dp: f64,
    pub bc_dlambda: f64,
}

impl JacobianErrors {
    pub fn max(&self) -> f64 {
        [
            self.ode_dy,
            self.ode_dp,
            self.ode_dlambda,
            self.ode_ds,
            self.bc_dya,
            self.bc_dyb,
            self.bc_dp,
            self.bc_dlambda,
        ]
        .into_iter()
        .fold(0.0, f64::max)
    }
}

fn step(v: f64) -> f64 {
    1e-5 * v.abs().max(1.0)
}

/// Column error of an analytic column against a central difference.
fn column_error(analytic: &[f64], plus: &[f64], minus: &[f64], h: f64) -> f64 {
    let scale = analytic.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    analytic
        .iter()
        .zip(plus.iter().zip(minus))
        .map(|(a, (p, m))| (a - (p - m) / (2.0 * h)).abs() / scale)
        .fold(0.0, f64::max)
}

/// Compares every analytic Jacobian of `prob` at (s, y, p, λ) and at
/// (y(a), y(b)) = (ya, yb) with central differences.
pub fn jacobian_errors<B: BvpProblem>(
    prob: &B,
    s: f64,
    y: &[f64],
    ya: &[f64],
    yb: &[f64],
    p: &[f64],
    lambda: f64,
) -> JacobianErrors {
    let dims = prob.dims();
    let (n, np, nb) = (dims.n, dims.n_params, dims.n_bc());
    let mut err = JacobianErrors::default();

    let mut dy_data = vec![0.0; n * n];
    let mut dp_data = vec![0.0; n * np];
    let mut dl = vec![0.0; n];
    prob.ode_jacobian(
        s,
        y,
        p,
        lambda,
        OdeJacobian {
            dy: Block::new(&mut dy_data, n, n),
            dp: Block::new(&mut dp_data, n, np),
            dlambda: &mut dl,
        },
    )
    .unwrap_or_else(|e| panic!("F's Jacobian: {e}"));
    let dy = |i: usize, j: usize| dy_data[j * n + i];
    let dp = |i: usize, j: usize| dp_data[j * n + i];
    let ode = |s: f64, y: &[f64], p: &[f64], l: f64| {
        let mut f = vec![0.0; n];
        prob.ode(s, y, p, l, &mut f)
            .unwrap_or_else(|e| panic!("F: {e}"));
        f
    };
    for j in 0..n {
        let h = step(y[j]);
        let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
        yp[j] += h;
        ym[j] -= h;
        let col: Vec<f64> = (0..n).map(|i| dy(i, j)).collect();
        err.ode_dy = err.ode_dy.max(column_error(
            &col,
            &ode(s, &yp, p, lambda),
            &ode(s, &ym, p, lambda),
            h,
        ));
    }
    for j in 0..np {
        let h = step(p[j]);
        let (mut pp, mut pm) = (p.to_vec(), p.to_vec());
        pp[j] += h;
        pm[j] -= h;
        let col: Vec<f64> = (0..n).map(|i| dp(i, j)).collect();
        err.ode_dp = err.ode_dp.max(column_error(
            &col,
            &ode(s, y, &pp, lambda),
            &ode(s, y, &pm, lambda),
            h,
        ));
    }
    let h = step(lambda);
    err.ode_dlambda = column_error(&dl, &ode(s, y, p, lambda + h), &ode(s, y, p, lambda - h), h);
    let mut ds = vec![0.0; n];
    let mut scratch = vec![0.0; n];
    prob.ode_ds(s, y, p, lambda, &mut ds, &mut scratch)
        .unwrap_or_else(|e| panic!("dF/ds: {e}"));
    let h = step(s);
    err.ode_ds = column_error(&ds, &ode(s + h, y, p, lambda), &ode(s - h, y, p, lambda), h);

    let mut ga_data = vec![0.0; nb * n];
    let mut gb_data = vec![0.0; nb * n];
    let mut gp_data = vec![0.0; nb * np];
    let mut gl = vec![0.0; nb];
    prob.bc_jacobian(
        ya,
        yb,
        p,
        lambda,
        BcJacobian {
            dya: Block::new(&mut ga_data, nb, n),
            dyb: Block::new(&mut gb_data, nb, n),
            dp: Block::new(&mut gp_data, nb, np),
            dlambda: &mut gl,
        },
    )
    .unwrap_or_else(|e| panic!("G's Jacobian: {e}"));
    let ga = |i: usize, j: usize| ga_data[j * nb + i];
    let gb = |i: usize, j: usize| gb_data[j * nb + i];
    let gp = |i: usize, j: usize| gp_data[j * nb + i];
    let bc = |ya: &[f64], yb: &[f64], p: &[f64], l: f64| {
        let mut g = vec![0.0; nb];
        prob.bc(ya, yb, p, l, &mut g)
            .unwrap_or_else(|e| panic!("G: {e}"));
        g
    };
    for j in 0..n {
        let h = step(ya[j]);
        let (mut p1, mut m1) = (ya.to_vec(), ya.to_vec());
        p1[j] += h;
        m1[j] -= h;
        let col: Vec<f64> = (0..nb).map(|i| ga(i, j)).collect();
        err.bc_dya = err.bc_dya.max(column_error(
            &col,
            &bc(&p1, yb, p, lambda),
            &bc(&m1, yb, p, lambda),
            h,
        ));
        let h = step(yb[j]);
        let (mut p1, mut m1) = (yb.to_vec(), yb.to_vec());
        p1[j] += h;
        m1[j] -= h;
        let col: Vec<f64> = (0..nb).map(|i| gb(i, j)).collect();
        err.bc_dyb = err.bc_dyb.max(column_error(
            &col,
            &bc(ya, &p1, p, lambda),
            &bc(ya, &m1, p, lambda),
            h,
        ));
    }
    for j in 0..np {
        let h = step(p[j]);
        let (mut p1, mut m1) = (p.to_vec(), p.to_vec());
        p1[j] += h;
        m1[j] -= h;
        let col: Vec<f64> = (0..nb).map(|i| gp(i, j)).collect();
        err.bc_dp = err.bc_dp.max(column_error(
            &col,
            &bc(ya, yb, &p1, lambda),
            &bc(ya, yb, &m1, lambda),
            h,
        ));
    }
    let h = step(lambda);
    err.bc_dlambda = column_error(
        &gl,
        &bc(ya, yb, p, lambda + h),
        &bc(ya, yb, p, lambda - h),
        h,
    );
    err
}
