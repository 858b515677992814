#![allow(dead_code)]
//! Test problems shared by the integration tests.

use bvp_core::{
    uniform_mesh, AdFunctions, AutoDiff, Dims, InitialGuess, Scheme, Solution, SolverOptions,
};
use num_dual::DualNum;

/// Bratu u'' + λ eᵘ = 0, u(0) = u(1) = 0, as y = [u, u'].
pub struct Bratu;

impl AdFunctions for Bratu {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: DualNum<Primitive = f64> + Copy>(&self, _s: D, y: &[D], _p: &[D], l: D, f: &mut [D]) {
        f[0] = y[1];
        f[1] = -l * y[0].exp();
    }
    fn bc<D: DualNum<Primitive = f64> + Copy>(
        &self,
        ya: &[D],
        yb: &[D],
        _p: &[D],
        _l: D,
        g: &mut [D],
    ) {
        g[0] = ya[0];
        g[1] = yb[0];
    }
}

/// The exact Bratu solution is u = −2 ln(cosh((x − ½)θ/2) / cosh(θ/4)) with
/// θ = √(2λ) cosh(θ/4); so λ(θ) = θ² / (2 cosh²(θ/4)) and u'(0) = θ tanh(θ/4).
pub fn bratu_lambda(theta: f64) -> f64 {
    let c = (theta / 4.0).cosh();
    theta * theta / (2.0 * c * c)
}

/// θ on the lower (θ < θ_c) or upper branch for λ, by bisection on λ(θ)
/// (increasing below θ_c, decreasing above).
pub fn bratu_theta(lambda: f64, lower: bool) -> f64 {
    let theta_c = bratu_theta_c();
    let (mut lo, mut hi) = if lower {
        (0.0, theta_c)
    } else {
        (theta_c, 40.0)
    };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let above = bratu_lambda(mid) > lambda;
        if above == lower {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// θ_c maximizes λ(θ): dλ/dθ = 0 ⇔ (θ/4) tanh(θ/4) = 1.
pub fn bratu_theta_c() -> f64 {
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

pub fn bratu_slope(lambda: f64, lower: bool) -> f64 {
    let t = bratu_theta(lambda, lower);
    t * (t / 4.0).tanh()
}

pub fn bratu() -> AutoDiff<Bratu> {
    AutoDiff::new(Bratu)
}

pub fn options(scheme: Scheme) -> SolverOptions {
    SolverOptions::with_tolerance(scheme, 1e-8)
}

/// The trivial solution u = 0 at λ = 0.
pub fn bratu_start(scheme: Scheme) -> Solution {
    let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
    let mut solver = bvp_core::Solver::new(options(scheme));
    solver
        .solve(
            &bratu(),
            0.0,
            InitialGuess::Function {
                mesh: uniform_mesh(0.0, 1.0, 10),
                y: &zero,
                params: vec![],
            },
        )
        .expect("the trivial Bratu solution")
}
