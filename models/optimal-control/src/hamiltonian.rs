//! The Hamiltonian H = L + λᵀf and the endpoint function
//! G = p + ξᵀσ + νᵀψ of (A.6), as differentiable functions of flat vectors.

use std::ops::Range;

use bvp_core::ad::{AffineFunction, ScalarFunction};
use bvp_core::Scalar;

use crate::layout::Layout;
use crate::problem::OptimalControlProblem;

/// H(t, x, λ, u, μ) (A.6) as a function of z = [t, x, λ, u, μ].
///
/// Its gradient along λ is f, its mixed second derivatives along λ are
/// f's first derivatives and H_λλ = 0, so as an [`AffineFunction`] in λ its
/// Hessian needs dual numbers along [t, x, u, μ] only.
pub(crate) struct Hamiltonian<'a, P> {
    pub(crate) problem: &'a P,
    pub(crate) layout: &'a Layout,
}

impl<P: OptimalControlProblem> ScalarFunction for Hamiltonian<'_, P> {
    fn work_len(&self) -> usize {
        self.layout.n_state
    }

    fn eval<D: Scalar>(&self, z: &[D], work: &mut [D]) -> D {
        let l = self.layout;
        let n = l.n_state;
        let t = z[0];
        let x = &z[l.z_x()..l.z_x() + n];
        let lambda = &z[l.z_lambda()..l.z_lambda() + n];
        let u = &z[l.z_u()..l.z_u() + l.n_control];
        let mu = z[l.z_mu()];
        let f = &mut work[..n];
        self.problem.dynamics(t, x, u, mu, f);
        let mut h = self.problem.running_cost(t, x, u, mu);
        for (li, fi) in lambda.iter().zip(f.iter()) {
            h += *li * *fi;
        }
        h
    }
}

impl<P: OptimalControlProblem> AffineFunction for Hamiltonian<'_, P> {
    fn coefficients(&self) -> Range<usize> {
        let l = self.layout;
        l.z_lambda()..l.z_lambda() + l.n_state
    }

    fn eval<D: Scalar>(&self, z: &[D], lambda: &[f64], f: &mut [D]) -> D {
        let l = self.layout;
        let n = l.n_state;
        let t = z[0];
        let x = &z[l.z_x()..l.z_x() + n];
        let u = &z[l.z_u()..l.z_u() + l.n_control];
        let mu = z[l.z_mu()];
        self.problem.dynamics(t, x, u, mu, f);
        let mut h = self.problem.running_cost(t, x, u, mu);
        for (fi, &li) in f.iter().zip(lambda) {
            h += *fi * li;
        }
        h
    }
}

/// G(a, x(a), ξ, b, x(b), ν, μ) (A.6) as a function of
/// e = [a, x(a), ξ, b, x(b), ν, μ].
///
/// G_ξ = σ and G_ν = ψ, so its gradient holds the residuals σ, ψ and its
/// Hessian their Jacobians as well as the second derivatives of (B.35)-(B.37).
pub(crate) struct Endpoint<'a, P> {
    pub(crate) problem: &'a P,
    pub(crate) layout: &'a Layout,
}

impl<P: OptimalControlProblem> ScalarFunction for Endpoint<'_, P> {
    fn work_len(&self) -> usize {
        self.layout.n_initial.max(self.layout.n_final)
    }

    fn eval<D: Scalar>(&self, e: &[D], work: &mut [D]) -> D {
        let l = self.layout;
        let n = l.n_state;
        let a = e[0];
        let xa = &e[l.e_xa()..l.e_xa() + n];
        let xi = &e[l.e_xi()..l.e_xi() + l.n_initial];
        let b = e[l.e_b()];
        let xb = &e[l.e_xb()..l.e_xb() + n];
        let nu = &e[l.e_nu()..l.e_nu() + l.n_final];
        let mu = e[l.e_mu()];
        let mut g = self.problem.endpoint_cost(a, xa, b, xb, mu);
        let sigma = &mut work[..l.n_initial];
        self.problem.initial_conditions(a, xa, mu, sigma);
        for (m, s) in xi.iter().zip(sigma.iter()) {
            g += *m * *s;
        }
        let psi = &mut work[..l.n_final];
        self.problem.final_conditions(b, xb, mu, psi);
        for (m, s) in nu.iter().zip(psi.iter()) {
            g += *m * *s;
        }
        g
    }
}
