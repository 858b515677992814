//! The control law u = π(t, x, λ, μ) (A.10) and its first derivatives:
//! a closed form differentiated by forward mode, or Newton's method (A.11)
//! on H_u = 0 with derivatives from the implicit function theorem
//! (B.15)-(B.18).

use std::convert::Infallible;

use bvp_core::ad::{self, VectorFunction};
use bvp_core::Scalar;

use crate::error::OcpError;
use crate::hamiltonian::Hamiltonian;
use crate::layout::Layout;
use crate::linalg::solve_in_place;
use crate::problem::{ControlNewtonOptions, OptimalControlProblem};

/// How π is obtained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControlMethod {
    /// The problem's closed-form [`OptimalControlProblem::control_law`].
    Analytic,
    /// Newton's method (A.11) on H_u = 0.
    Newton(ControlNewtonOptions),
}

/// The user's closed-form π as a vector function of z = [t, x, λ, u, μ]
/// (the u slot is ignored), so it is differentiated along w = [t, x, λ, μ]
/// without copying w out of z.
struct Formula<'a, P> {
    problem: &'a P,
    layout: &'a Layout,
}

impl<P: OptimalControlProblem> VectorFunction for Formula<'_, P> {
    type Error = Infallible;

    fn n_out(&self) -> usize {
        self.layout.n_control
    }

    fn eval<D: Scalar>(&self, z: &[D], out: &mut [D]) -> Result<(), Infallible> {
        let l = self.layout;
        let n = l.n_state;
        self.problem.control_law(
            z[0],
            &z[l.z_x()..l.z_x() + n],
            &z[l.z_lambda()..l.z_lambda() + n],
            z[l.z_mu()],
            out,
        );
        Ok(())
    }
}

/// Caller-owned buffers for [`solve_control`] and [`control_jacobian`].
pub(crate) struct ControlScratch<'w> {
    /// m entries.
    pub(crate) grad: &'w mut [f64],
    /// m² entries.
    pub(crate) hess: &'w mut [f64],
    /// m entries.
    pub(crate) step: &'w mut [f64],
}

/// Index sets of z that the layer differentiates along.
pub(crate) struct Directions {
    /// The u slots of z.
    pub(crate) u: Vec<usize>,
    /// Every slot of z.
    pub(crate) z: Vec<usize>,
    /// The w = [t, x, λ, μ] slots of z.
    pub(crate) w: Vec<usize>,
    /// The x slots of z.
    pub(crate) x: Vec<usize>,
    /// The [x, u, t, μ] slots of z, the ones H is not affine in, ordered so
    /// that the rows of H's Hessian the TPBVP needs (x, and u for Newton's
    /// method) come first.
    pub(crate) nonlinear: Vec<usize>,
    /// Every slot of e = [a, x(a), ξ, b, x(b), ν, μ].
    pub(crate) e: Vec<usize>,
}

impl Directions {
    pub(crate) fn new(l: &Layout) -> Self {
        Self {
            u: (l.z_u()..l.z_u() + l.n_control).collect(),
            z: (0..l.z_len()).collect(),
            w: (0..l.w_len()).map(|j| l.w_to_z(j)).collect(),
            x: (l.z_x()..l.z_x() + l.n_state).collect(),
            nonlinear: (l.z_x()..l.z_x() + l.n_state)
                .chain(l.z_u()..l.z_u() + l.n_control)
                .chain([0, l.z_mu()])
                .collect(),
            e: (0..l.e_len()).collect(),
        }
    }
}

/// π for one problem: its functions, sizes, method and index sets.
pub(crate) struct ControlLaw<'a, P> {
    pub(crate) problem: &'a P,
    pub(crate) layout: &'a Layout,
    pub(crate) method: ControlMethod,
    pub(crate) dirs: &'a Directions,
}

impl<P: OptimalControlProblem> ControlLaw<'_, P> {
    /// Writes u = π(t, x, λ, μ) into the u slots of `z`, whose t, x, λ and μ
    /// slots are set.
    pub(crate) fn solve(
        &self,
        z: &mut [f64],
        scratch: &mut ControlScratch<'_>,
    ) -> Result<(), OcpError> {
        let (problem, layout, method) = (self.problem, self.layout, self.method);
        let l = layout;
        let (n, m) = (l.n_state, l.n_control);
        let t = z[0];
        let (head, rest) = z.split_at_mut(l.z_u());
        let (u, tail) = rest.split_at_mut(m);
        let x = &head[l.z_x()..l.z_x() + n];
        let lambda = &head[l.z_lambda()..l.z_lambda() + n];
        let mu = tail[0];
        match method {
            ControlMethod::Analytic => {
                problem.control_law(t, x, lambda, mu, u);
                if u.iter().all(|v| v.is_finite()) {
                    Ok(())
                } else {
                    Err(OcpError::NonFinite {
                        what: "control law π",
                        t,
                    })
                }
            }
            ControlMethod::Newton(options) => {
                problem.control_guess(t, x, lambda, mu, u);
                self.newton(options, z, scratch)
            }
        }
    }

    /// Newton's method (A.11) from the u already in `z`.
    fn newton(
        &self,
        options: ControlNewtonOptions,
        z: &mut [f64],
        scratch: &mut ControlScratch<'_>,
    ) -> Result<(), OcpError> {
        let (problem, layout, dirs) = (self.problem, self.layout, self.dirs);
        let m = layout.n_control;
        let t = z[0];
        let h = Hamiltonian { problem, layout };
        let mut last = f64::INFINITY;
        for _ in 0..options.max_iterations {
            ad::hessian(&h, z, &dirs.u, scratch.grad, scratch.hess);
            if scratch
                .grad
                .iter()
                .chain(scratch.hess.iter())
                .any(|v| !v.is_finite())
            {
                return Err(OcpError::NonFinite {
                    what: "H_u or H_uu",
                    t,
                });
            }
            for (s, g) in scratch.step.iter_mut().zip(scratch.grad.iter()) {
                *s = -g;
            }
            solve_in_place(m, scratch.hess, 1, scratch.step)
                .map_err(|pivot| OcpError::SingularHuu { t, pivot })?;
            let u = &mut z[layout.z_u()..layout.z_u() + m];
            let mut size = 0.0_f64;
            let mut step = 0.0_f64;
            for (ui, si) in u.iter_mut().zip(scratch.step.iter()) {
                *ui += si;
                size = size.max(ui.abs());
                step = step.max(si.abs());
            }
            if !step.is_finite() {
                return Err(OcpError::NonFinite {
                    what: "Newton iterate for π",
                    t,
                });
            }
            last = step;
            if step <= options.tolerance * (1.0 + size) {
                return Ok(());
            }
        }
        Err(OcpError::NewtonNotConverged {
            t,
            iterations: options.max_iterations,
            step: last,
        })
    }

    /// Writes π_w = [π_t, π_x, π_λ, π_μ] (row-major m × (2n+2)) at the point `z`
    /// (with u = π already in it). `hess` is the Hessian of H along z, whose
    /// u rows Newton's method uses through (B.15)-(B.18):
    /// π_w = −H_uu⁻¹ H_uw, with H_uλ = f_uᵀ read from the same Hessian.
    pub(crate) fn jacobian(
        &self,
        z: &[f64],
        hess: &[f64],
        pi_w: &mut [f64],
        scratch: &mut ControlScratch<'_>,
    ) -> Result<(), OcpError> {
        let (problem, layout, method, dirs) = (self.problem, self.layout, self.method, self.dirs);
        let l = layout;
        let m = l.n_control;
        let nz = l.z_len();
        match method {
            ControlMethod::Analytic => {
                let Ok(()) =
                    ad::jacobian(&Formula { problem, layout }, z, &dirs.w, scratch.step, pi_w);
            }
            ControlMethod::Newton(_) => {
                let nw = l.w_len();
                for k in 0..m {
                    let zk = l.z_u() + k;
                    for j in 0..m {
                        scratch.hess[k * m + j] = hess[zk * nz + l.z_u() + j];
                    }
                    for (j, &zj) in dirs.w.iter().enumerate() {
                        pi_w[k * nw + j] = -hess[zk * nz + zj];
                    }
                }
                solve_in_place(m, scratch.hess, nw, pi_w)
                    .map_err(|pivot| OcpError::SingularHuu { t: z[0], pivot })?;
            }
        }
        if pi_w.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(OcpError::NonFinite {
                what: "control derivatives π_w",
                t: z[0],
            })
        }
    }
}
