//! The ODE TPBVP (A.19)-(A.21) in the normalized form (B.1)-(B.4) on
//! s ∈ [0, 1], as a [`bvp_core::BvpProblem`] with exact Jacobians.

use std::cell::RefCell;
use std::ops::Range;

use bvp_core::{BcJacobian, BvpFunctions, BvpProblem, Dims, Evaluated, OdeJacobian};

use crate::control_law::{ControlLaw, ControlMethod, ControlScratch, Directions};
use crate::error::{check_len, OcpError};
use crate::hamiltonian::{Endpoint, Hamiltonian};
use crate::layout::Layout;
use crate::problem::{OptimalControlProblem, Time};
use bvp_core::ad::{self, with_buffer};

thread_local! {
    static WORK: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

/// A NaN whose payload no arithmetic produces, marking the outputs a user
/// function has not written when [`IndirectProblem::new`] checks its sizes.
const UNWRITTEN: f64 = f64::from_bits(0x7ff8_0000_dead_beef);

/// Per-call buffers, carved from one thread-local vector.
struct Work<'w> {
    z: &'w mut [f64],
    grad: &'w mut [f64],
    hess: &'w mut [f64],
    pi_w: &'w mut [f64],
    dphi: &'w mut [f64],
    e: &'w mut [f64],
    ge: &'w mut [f64],
    he: &'w mut [f64],
    control: ControlScratch<'w>,
}

fn work_len(l: &Layout) -> usize {
    let (nz, nw, ne, m) = (l.z_len(), l.w_len(), l.e_len(), l.n_control);
    2 * nz + nz * nz + m * nw + l.n_ode() * nw + 2 * ne + ne * ne + 2 * m + m * m
}

fn carve<'w>(buf: &'w mut [f64], l: &Layout) -> Work<'w> {
    let (nz, nw, ne, m) = (l.z_len(), l.w_len(), l.e_len(), l.n_control);
    let (z, rest) = buf.split_at_mut(nz);
    let (grad, rest) = rest.split_at_mut(nz);
    let (hess, rest) = rest.split_at_mut(nz * nz);
    let (pi_w, rest) = rest.split_at_mut(m * nw);
    let (dphi, rest) = rest.split_at_mut(l.n_ode() * nw);
    let (e, rest) = rest.split_at_mut(ne);
    let (ge, rest) = rest.split_at_mut(ne);
    let (he, rest) = rest.split_at_mut(ne * ne);
    let (cg, rest) = rest.split_at_mut(m);
    let (ch, rest) = rest.split_at_mut(m * m);
    let (cs, _) = rest.split_at_mut(m);
    Work {
        z,
        grad,
        hess,
        pi_w,
        dphi,
        e,
        ge,
        he,
        control: ControlScratch {
            grad: cg,
            hess: ch,
            step: cs,
        },
    }
}

/// Where a component of e = [a, x(a), ξ, b, x(b), ν, μ] lives among the BVP
/// unknowns.
#[derive(Clone, Copy)]
enum Unknown {
    Ya(usize),
    Yb(usize),
    Param(usize),
    Lambda,
    Prescribed,
}

/// The indirect method's TPBVP (B.1)-(B.4), (B.40) for a regular optimal
/// control problem, with BVP continuation parameter λ = μ.
///
/// y = [x̃, λ̃] (2n components), p = [ξ, ν, a (if free), b (if free)];
/// see [`Layout`] for the boundary-residual rows. A failure inside the
/// solver's callbacks (singular H_uu, Newton on the control law not
/// converging) is returned as the callback's error, an [`OcpError`] that
/// [`bvp_core::SolveError::Problem`] carries back with its point.
pub struct IndirectProblem<P> {
    problem: P,
    layout: Layout,
    method: ControlMethod,
    dirs: Directions,
    initial_time: Time,
    final_time: Time,
    work_len: usize,
}

/// Calls a user function on an output buffer of its declared length and
/// reports a component it left unwritten. (One that writes past its
/// declared length panics in its own indexing, as any slice would.)
fn probe<R>(
    function: &'static str,
    len: usize,
    call: impl FnOnce(&mut [f64]) -> R,
) -> Result<R, OcpError> {
    let mut out = vec![UNWRITTEN; len];
    let r = call(&mut out);
    match out.iter().position(|v| v.to_bits() == UNWRITTEN.to_bits()) {
        Some(component) => Err(OcpError::Unwritten {
            function,
            component,
            len,
        }),
        None => Ok(r),
    }
}

impl<P: OptimalControlProblem> IndirectProblem<P> {
    /// Checks the sizes against the rules of Appendix A (k₁ ≤ n for a
    /// prescribed a, 1 ≤ k₁ ≤ n + 1 for a free a, likewise k₂), the time
    /// interval, and probes every user function once at x = λ = u = 0,
    /// μ = 0 for outputs of the wrong size. Chooses the closed-form control
    /// law if the problem provides one, Newton's method (A.11) otherwise.
    pub fn new(problem: P) -> Result<Self, OcpError> {
        let initial_time = problem.initial_time();
        let final_time = problem.final_time();
        let layout = Layout {
            n_state: problem.n_state(),
            n_control: problem.n_control(),
            n_initial: problem.n_initial_conditions(),
            n_final: problem.n_final_conditions(),
            initial_time_free: initial_time.is_free(),
            final_time_free: final_time.is_free(),
        };
        let l = layout;
        if l.n_state == 0 || l.n_control == 0 {
            return Err(OcpError::InvalidSizes {
                reason: format!("n = {} and m = {} must be positive", l.n_state, l.n_control),
            });
        }
        for (name, k, free) in [
            ("k1 (initial conditions)", l.n_initial, l.initial_time_free),
            ("k2 (final conditions)", l.n_final, l.final_time_free),
        ] {
            let max = l.n_state + usize::from(free);
            if k > max || (free && k == 0) {
                return Err(OcpError::InvalidSizes {
                    reason: format!(
                        "{name} = {k} must lie in [{}, {max}] for n = {} with a {} time",
                        usize::from(free),
                        l.n_state,
                        if free { "free" } else { "prescribed" }
                    ),
                });
            }
        }
        let (a, b) = (initial_time.value(), final_time.value());
        if !(a.is_finite() && b.is_finite() && a < b) {
            return Err(OcpError::InvalidInterval { a, b });
        }
        let zeros = vec![0.0; l.n_state];
        let u0 = vec![0.0; l.n_control];
        probe("dynamics", l.n_state, |f| {
            problem.dynamics(a, &zeros, &u0, 0.0, f)
        })?;
        probe("initial_conditions", l.n_initial, |s| {
            problem.initial_conditions(a, &zeros, 0.0, s)
        })?;
        probe("final_conditions", l.n_final, |s| {
            problem.final_conditions(b, &zeros, 0.0, s)
        })?;
        probe("running_cost", 0, |_| {
            problem.running_cost(a, &zeros, &u0, 0.0)
        })?;
        probe("endpoint_cost", 0, |_| {
            problem.endpoint_cost(a, &zeros, b, &zeros, 0.0)
        })?;
        probe("control_guess", l.n_control, |u| {
            problem.control_guess(a, &zeros, &zeros, 0.0, u)
        })?;
        let analytic = {
            let mut u = vec![0.0; l.n_control];
            problem.control_law(a, &zeros, &zeros, 0.0, &mut u)
        };
        let method = if analytic {
            probe("control_law", l.n_control, |u| {
                problem.control_law(a, &zeros, &zeros, 0.0, u)
            })?;
            ControlMethod::Analytic
        } else {
            ControlMethod::Newton(problem.newton_options())
        };
        Ok(Self {
            dirs: Directions::new(&layout),
            work_len: work_len(&layout),
            problem,
            layout,
            method,
            initial_time,
            final_time,
        })
    }

    /// The user's problem.
    pub fn problem(&self) -> &P {
        &self.problem
    }

    /// Sizes and orderings.
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// How π is computed.
    pub fn control_method(&self) -> ControlMethod {
        self.method
    }

    /// The horizon (a, b): prescribed values, or read from the BVP
    /// parameters `params` where free.
    pub fn times(&self, params: &[f64]) -> (f64, f64) {
        let pick = |time: Time, index: Option<usize>| match index {
            Some(i) => params.get(i).copied().unwrap_or(f64::NAN),
            None => time.value(),
        };
        (
            pick(self.initial_time, self.layout.a_index()),
            pick(self.final_time, self.layout.b_index()),
        )
    }

    /// The initial and final time as declared by the problem.
    pub fn declared_times(&self) -> (Time, Time) {
        (self.initial_time, self.final_time)
    }

    /// The control u = π(t, x, λ, μ) (A.10).
    pub fn control(
        &self,
        t: f64,
        x: &[f64],
        lambda: &[f64],
        mu: f64,
    ) -> Result<Vec<f64>, OcpError> {
        self.check_point(x, lambda)?;
        self.with_work(|w| {
            self.set_point(w.z, t, x, lambda, mu);
            self.solve_u(w)?;
            let l = &self.layout;
            Ok(w.z[l.z_u()..l.z_u() + l.n_control].to_vec())
        })
    }

    /// H(t, x, λ, u, μ) = L + λᵀf (A.6).
    pub fn hamiltonian(
        &self,
        t: f64,
        x: &[f64],
        lambda: &[f64],
        u: &[f64],
        mu: f64,
    ) -> Result<f64, OcpError> {
        self.check_point(x, lambda)?;
        check_len("control", self.layout.n_control, u.len())?;
        self.with_work(|w| {
            self.set_point(w.z, t, x, lambda, mu);
            let l = &self.layout;
            w.z[l.z_u()..l.z_u() + l.n_control].copy_from_slice(u);
            self.finite("Hamiltonian", t, ad::value(&self.hamiltonian_fn(), w.z))
        })
    }

    /// The reduced Hamiltonian Ĥ(t, x, λ, μ) = H(t, x, λ, π, μ) (A.12).
    pub fn reduced_hamiltonian(
        &self,
        t: f64,
        x: &[f64],
        lambda: &[f64],
        mu: f64,
    ) -> Result<f64, OcpError> {
        self.check_point(x, lambda)?;
        self.with_work(|w| {
            self.set_point(w.z, t, x, lambda, mu);
            self.solve_u(w)?;
            self.finite(
                "reduced Hamiltonian",
                t,
                ad::value(&self.hamiltonian_fn(), w.z),
            )
        })
    }

    fn finite(&self, what: &'static str, t: f64, v: f64) -> Result<f64, OcpError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(OcpError::NonFinite { what, t })
        }
    }

    fn check_point(&self, x: &[f64], lambda: &[f64]) -> Result<(), OcpError> {
        check_len("state", self.layout.n_state, x.len())?;
        check_len("costate", self.layout.n_state, lambda.len())
    }

    fn control_law(&self) -> ControlLaw<'_, P> {
        ControlLaw {
            problem: &self.problem,
            layout: &self.layout,
            method: self.method,
            dirs: &self.dirs,
        }
    }

    fn hamiltonian_fn(&self) -> Hamiltonian<'_, P> {
        Hamiltonian {
            problem: &self.problem,
            layout: &self.layout,
        }
    }

    fn with_work<R>(&self, body: impl FnOnce(&mut Work<'_>) -> R) -> R {
        with_buffer(&WORK, self.work_len, 0.0, |buf| {
            body(&mut carve(buf, &self.layout))
        })
    }

    fn set_point(&self, z: &mut [f64], t: f64, x: &[f64], lambda: &[f64], mu: f64) {
        let l = &self.layout;
        z[0] = t;
        z[l.z_x()..l.z_x() + l.n_state].copy_from_slice(x);
        z[l.z_lambda()..l.z_lambda() + l.n_state].copy_from_slice(lambda);
        z[l.z_mu()] = mu;
    }

    fn solve_u(&self, w: &mut Work<'_>) -> Result<(), OcpError> {
        self.control_law().solve(w.z, &mut w.control)
    }

    /// At the point in `w.z`: u = π, the gradient of H along z and the rows
    /// of its Hessian that π_w and Φ_w read, π_w, and the Jacobian Φ_w of Φ = [f̂, −Ĥ_x] along w = [t, x, λ, μ]
    /// into `w.dphi` (row-major 2n × (2n+2)), by (B.7)-(B.10) and
    /// (B.22)-(B.24) in their first forms.
    fn expand(&self, w: &mut Work<'_>) -> Result<(), OcpError> {
        self.solve_u(w)?;
        let l = &self.layout;
        let (n, m, nz, nw) = (l.n_state, l.n_control, l.z_len(), l.w_len());
        // Closed-form π needs the x rows of H's Hessian, Newton's the u rows too.
        let rows = match self.method {
            ControlMethod::Analytic => n,
            ControlMethod::Newton(_) => n + m,
        };
        ad::affine_hessian(
            &self.hamiltonian_fn(),
            w.z,
            &self.dirs.nonlinear,
            rows,
            w.grad,
            w.hess,
        );
        self.control_law()
            .jacobian(w.z, w.hess, w.pi_w, &mut w.control)?;
        let hess = &*w.hess;
        let pi_w = &*w.pi_w;
        // Row zi of Φ's source over the w columns `cols`, into `out`: f̂ᵢ is
        // ∂H/∂λᵢ, Ĥ_{xᵢ} is ∂H/∂xᵢ, both at fixed u; the chain rule through
        // π adds H_{·u} π_w, term by term in k for every column.
        let total = |zi: usize, cols: Range<usize>, out: &mut [f64]| {
            let h = &hess[zi * nz..(zi + 1) * nz];
            for (o, &c) in out.iter_mut().zip(&self.dirs.w[cols.clone()]) {
                *o = h[c];
            }
            for k in 0..m {
                let h_u = h[l.z_u() + k];
                let row = &pi_w[k * nw..(k + 1) * nw];
                for (o, p) in out.iter_mut().zip(&row[cols.clone()]) {
                    *o += h_u * p;
                }
            }
        };
        let (f_rows, h_rows) = w.dphi[..2 * n * nw].split_at_mut(n * nw);
        for (i, out) in f_rows.chunks_exact_mut(nw).enumerate() {
            total(l.z_lambda() + i, 0..nw, out);
        }
        // Columns t, x and μ of −Ĥ_x; its λ columns are Ĥ_{xλ} = f̂_xᵀ
        // (Clairaut, as in (B.5)).
        let lambda_cols = 1 + n..1 + 2 * n;
        for (i, out) in h_rows.chunks_exact_mut(nw).enumerate() {
            total(
                l.z_x() + i,
                0..lambda_cols.start,
                &mut out[..lambda_cols.start],
            );
            total(
                l.z_x() + i,
                lambda_cols.end..nw,
                &mut out[lambda_cols.end..],
            );
            for v in &mut out[..lambda_cols.start] {
                *v = -*v;
            }
            for v in &mut out[lambda_cols.end..] {
                *v = -*v;
            }
            for (j, v) in lambda_cols.clone().zip(&mut out[lambda_cols.clone()]) {
                *v = -f_rows[(j - 1 - n) * nw + 1 + i];
            }
        }
        Ok(())
    }

    fn split<'y>(&self, y: &'y [f64]) -> (&'y [f64], &'y [f64]) {
        y.split_at(self.layout.n_state)
    }

    fn unknown(&self, c: usize) -> Unknown {
        let l = &self.layout;
        let n = l.n_state;
        if c == 0 {
            l.a_index().map_or(Unknown::Prescribed, Unknown::Param)
        } else if c < l.e_xi() {
            Unknown::Ya(c - l.e_xa())
        } else if c < l.e_b() {
            Unknown::Param(l.xi_offset() + c - l.e_xi())
        } else if c == l.e_b() {
            l.b_index().map_or(Unknown::Prescribed, Unknown::Param)
        } else if c < l.e_xb() + n {
            Unknown::Yb(c - l.e_xb())
        } else if c < l.e_mu() {
            Unknown::Param(l.nu_offset() + c - l.e_nu())
        } else {
            Unknown::Lambda
        }
    }

    fn set_endpoint_vector(&self, e: &mut [f64], ya: &[f64], yb: &[f64], p: &[f64], mu: f64) {
        let l = &self.layout;
        let n = l.n_state;
        let (a, b) = self.times(p);
        e[0] = a;
        e[l.e_xa()..l.e_xa() + n].copy_from_slice(&ya[..n]);
        e[l.e_xi()..l.e_xi() + l.n_initial]
            .copy_from_slice(&p[l.xi_offset()..l.xi_offset() + l.n_initial]);
        e[l.e_b()] = b;
        e[l.e_xb()..l.e_xb() + n].copy_from_slice(&yb[..n]);
        e[l.e_nu()..l.e_nu() + l.n_final]
            .copy_from_slice(&p[l.nu_offset()..l.nu_offset() + l.n_final]);
        e[l.e_mu()] = mu;
    }
}

impl<P: OptimalControlProblem> BvpFunctions for IndirectProblem<P> {
    fn dims(&self) -> Dims {
        Dims {
            n: self.layout.n_ode(),
            n_params: self.layout.n_params(),
        }
    }

    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }

    /// Normalized ODE velocity function (B.4): F = T [f̂; −Ĥ_xᵀ] at
    /// t = a + T s, T = b − a.
    fn ode(&self, s: f64, y: &[f64], p: &[f64], lambda: f64, f: &mut [f64]) -> Evaluated {
        let n = self.layout.n_state;
        let (a, b) = self.times(p);
        let span = b - a;
        let (x, costate) = self.split(y);
        self.with_work(|w| {
            self.set_point(w.z, a + span * s, x, costate, lambda);
            self.solve_u(w)?;
            let l = &self.layout;
            ad::affine_gradient(&self.hamiltonian_fn(), w.z, &self.dirs.x, w.grad);
            for i in 0..n {
                f[i] = span * w.grad[l.z_lambda() + i];
                f[n + i] = -span * w.grad[l.z_x() + i];
            }
            Ok(())
        })
    }

    /// Normalized two-point boundary condition function (B.40), rows as in
    /// [`Layout`].
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], lambda: f64, g: &mut [f64]) -> Evaluated {
        let l = self.layout;
        let n = l.n_state;
        let (a, b) = self.times(p);
        self.with_work(|w| {
            self.set_endpoint_vector(w.e, ya, yb, p, lambda);
            ad::gradient(
                &Endpoint {
                    problem: &self.problem,
                    layout: &l,
                },
                w.e,
                &self.dirs.e,
                w.ge,
            );
            let mut reduced = |t: f64, y: &[f64]| -> Result<f64, OcpError> {
                let (x, c) = self.split(y);
                self.set_point(w.z, t, x, c, lambda);
                self.solve_u(w)?;
                Ok(ad::value(&self.hamiltonian_fn(), w.z))
            };
            if let Some(r) = l.row_hamiltonian_a() {
                g[r] = reduced(a, ya)?;
            }
            if let Some(r) = l.row_hamiltonian_b() {
                g[r] = reduced(b, yb)?;
            }
            if let Some(r) = l.row_hamiltonian_a() {
                g[r] -= w.ge[0];
            }
            if let Some(r) = l.row_hamiltonian_b() {
                g[r] += w.ge[l.e_b()];
            }
            for i in 0..n {
                g[l.row_costate_a() + i] = ya[n + i] + w.ge[l.e_xa() + i];
                g[l.row_costate_b() + i] = yb[n + i] - w.ge[l.e_xb() + i];
            }
            for i in 0..l.n_initial {
                g[l.row_sigma() + i] = w.ge[l.e_xi() + i];
            }
            for i in 0..l.n_final {
                g[l.row_psi() + i] = w.ge[l.e_nu() + i];
            }
            Ok(())
        })
    }
}

impl<P: OptimalControlProblem> BvpProblem for IndirectProblem<P> {
    /// (B.5) and (B.6): F_y = T Φ_{\[x,λ\]}, F_a = −Φ + T Φ_t (1 − s),
    /// F_b = Φ + T Φ_t s, F_μ = T Φ_μ; F_ξ = F_ν = 0.
    fn ode_jacobian(
        &self,
        s: f64,
        y: &[f64],
        p: &[f64],
        lambda: f64,
        mut jac: OdeJacobian<'_>,
    ) -> Evaluated {
        let l = self.layout;
        let (n, nw) = (l.n_state, l.w_len());
        let (a, b) = self.times(p);
        let span = b - a;
        let (x, costate) = self.split(y);
        self.with_work(|w| {
            self.set_point(w.z, a + span * s, x, costate, lambda);
            self.expand(w)?;
            for i in 0..2 * n {
                let row = &w.dphi[i * nw..(i + 1) * nw];
                for j in 0..2 * n {
                    jac.dy[(i, j)] = span * row[1 + j];
                }
                let phi = if i < n {
                    w.grad[l.z_lambda() + i]
                } else {
                    -w.grad[l.z_x() + i - n]
                };
                if let Some(c) = l.a_index() {
                    jac.dp[(i, c)] = -phi + span * row[0] * (1.0 - s);
                }
                if let Some(c) = l.b_index() {
                    jac.dp[(i, c)] = phi + span * row[0] * s;
                }
                jac.dlambda[i] = span * row[nw - 1];
            }
            Ok(())
        })
    }

    /// (B.42)-(B.44) from one Hessian of G along e = [a, x(a), ξ, b, x(b), ν, μ]
    /// and, for free times, the envelope derivatives of Ĥ (Tables B.9, B.11).
    fn bc_jacobian(
        &self,
        ya: &[f64],
        yb: &[f64],
        p: &[f64],
        lambda: f64,
        mut jac: BcJacobian<'_>,
    ) -> Evaluated {
        let l = self.layout;
        let (n, ne) = (l.n_state, l.e_len());
        let (a, b) = self.times(p);
        self.with_work(|w| {
            self.set_endpoint_vector(w.e, ya, yb, p, lambda);
            ad::hessian(
                &Endpoint {
                    problem: &self.problem,
                    layout: &l,
                },
                w.e,
                &self.dirs.e,
                w.ge,
                w.he,
            );
            let add = |jac: &mut BcJacobian<'_>, row: usize, target: Unknown, v: f64| match target {
                Unknown::Ya(j) => jac.dya[(row, j)] += v,
                Unknown::Yb(j) => jac.dyb[(row, j)] += v,
                Unknown::Param(j) => jac.dp[(row, j)] += v,
                Unknown::Lambda => jac.dlambda[row] += v,
                Unknown::Prescribed => {}
            };
            let g_row = |jac: &mut BcJacobian<'_>, row: usize, var: usize, sign: f64| {
                for c in 0..ne {
                    add(jac, row, self.unknown(c), sign * w.he[var * ne + c]);
                }
            };
            if let Some(r) = l.row_hamiltonian_a() {
                g_row(&mut jac, r, 0, -1.0);
            }
            if let Some(r) = l.row_hamiltonian_b() {
                g_row(&mut jac, r, l.e_b(), 1.0);
            }
            for i in 0..n {
                g_row(&mut jac, l.row_costate_a() + i, l.e_xa() + i, 1.0);
                g_row(&mut jac, l.row_costate_b() + i, l.e_xb() + i, -1.0);
                jac.dya[(l.row_costate_a() + i, n + i)] += 1.0;
                jac.dyb[(l.row_costate_b() + i, n + i)] += 1.0;
            }
            for i in 0..l.n_initial {
                g_row(&mut jac, l.row_sigma() + i, l.e_xi() + i, 1.0);
            }
            for i in 0..l.n_final {
                g_row(&mut jac, l.row_psi() + i, l.e_nu() + i, 1.0);
            }
            for (row, t, y, at_a, time) in [
                (l.row_hamiltonian_a(), a, ya, true, l.a_index()),
                (l.row_hamiltonian_b(), b, yb, false, l.b_index()),
            ] {
                let Some(r) = row else { continue };
                let (x, c) = self.split(y);
                self.set_point(w.z, t, x, c, lambda);
                self.solve_u(w)?;
                ad::gradient(&self.hamiltonian_fn(), w.z, &self.dirs.z, w.grad);
                let side = |j| if at_a { Unknown::Ya(j) } else { Unknown::Yb(j) };
                for j in 0..n {
                    add(&mut jac, r, side(j), w.grad[l.z_x() + j]);
                    add(&mut jac, r, side(n + j), w.grad[l.z_lambda() + j]);
                }
                add(
                    &mut jac,
                    r,
                    time.map_or(Unknown::Prescribed, Unknown::Param),
                    w.grad[0],
                );
                add(&mut jac, r, Unknown::Lambda, w.grad[l.z_mu()]);
            }
            Ok(())
        })
    }

    /// Exact ∂F/∂s = T² Φ_t.
    fn ode_ds(
        &self,
        s: f64,
        y: &[f64],
        p: &[f64],
        lambda: f64,
        out: &mut [f64],
        _scratch: &mut [f64],
    ) -> Evaluated {
        let nw = self.layout.w_len();
        let (a, b) = self.times(p);
        let span = b - a;
        let (x, costate) = self.split(y);
        self.with_work(|w| {
            self.set_point(w.z, a + span * s, x, costate, lambda);
            self.expand(w)?;
            for (i, o) in out.iter_mut().enumerate() {
                *o = span * span * w.dphi[i * nw];
            }
            Ok(())
        })
    }
}
