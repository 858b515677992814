//! The tangent problems: the pseudo-arclength tangent (C.12) of Algorithm 1
//! and the unit tangent (D.2) of Algorithm 2, extended with parameters.
//!
//! Unknowns x = [v, w], constants [v_p, τ]:
//!
//! ```text
//! v' = F_y v + F_p v_p + F_λ τ                 (at the point (y_j, p_j, λ_j))
//! w' = u·v + u_p·v_p                            u = v_{j-1} (C.12), u = v (D.2)
//! G_ya v(a) + G_yb v(b) + G_p v_p + G_λ τ = 0
//! w(a) = 0
//! w(b) + τ_{j-1} τ − 1 = 0   (C.12)   or   w(b) + τ² − 1 = 0   (D.2)
//! ```
//!
//! so w(b) is the ∫ part of the inner product (C.3) with parameters, and the
//! last row is (C.11) or (D.1). bvp-core carries constants as parameters,
//! not as components of x(a) and x(b), so the "special care" of (C.18)-(C.19)
//! (one copy of τ only) holds by construction.

use bvp_core::{
    node_second_derivatives, ode_directional_by_jacobians, ode_ds_central_difference, BcJacobian,
    BvpFunctions, BvpProblem, Determinant, Dims, ErrorControl, Evaluated, Evaluation, InitialGuess,
    Linearity, OdeDirection, OdeJacobian, PointError, Points, Solution, SolveError, Solver,
    SolverOptions,
};

use crate::augment::{
    augmented_dims, dot, jacobian_blocks, jacobian_len, strip, strip_function,
    user_component_controlled, Batch, BcJac, OdeJac,
};
use crate::point_cache::PointCache;
use crate::scratch::Pool;
use crate::tangent::Tangent;

/// Which constraint closes the tangent problem.
#[derive(Clone, Copy, Debug)]
pub enum Normalization<'a> {
    /// Pseudo-arclength (C.11): ⟨t_{j-1}, t⟩ = 1; the problem is linear.
    PseudoArclength(&'a Tangent),
    /// Arclength (D.1): ‖t‖ = 1; nonlinear.
    Arclength,
}

#[derive(Clone, Default)]
struct Scratch {
    y: Vec<f64>,
    u: Vec<f64>,
    jac: OdeJac,
}

/// The user's problem linearized at a point (y_j, p_j, λ_j): the boundary
/// Jacobians, and the ODE Jacobians at every set of points a pass asked
/// for. They are (C.14)'s coefficients, the same in every residual and
/// Jacobian evaluation of every tangent problem at the point, and on a
/// fixed mesh each pass asks for the same points: so they are evaluated
/// once, not once per evaluation of the tangent problem.
pub(crate) struct Linearization<'a> {
    problem: &'a dyn BvpProblem,
    point: &'a Solution,
    lambda: f64,
    dims: Dims,
    g: BcJac,
    jacobians: PointCache,
}

impl<'a> Linearization<'a> {
    /// The linearization at `point` (a solution at λ = `point.lambda`).
    pub fn new(problem: &'a dyn BvpProblem, point: &'a Solution) -> Result<Self, SolveError> {
        let dims = problem.dims();
        let lambda = point.lambda;
        let last = point.function.mesh.len() - 1;
        let mut g = BcJac::new(dims);
        g.eval(
            problem,
            point.node(0),
            point.node(last),
            &point.function.params,
            lambda,
        )
        .map_err(|source| SolveError::Problem {
            evaluation: Evaluation::BcJacobian,
            s: point.function.mesh[0],
            source,
        })?;
        Ok(Self {
            problem,
            point,
            lambda,
            dims,
            g,
            jacobians: PointCache::new(jacobian_len(dims)),
        })
    }

    /// `eval(s, x, jacobians, out)` at each of `points`, with the user's
    /// Jacobians there (laid out as [`BvpProblem::ode_jacobian_batch`]
    /// writes one point's), evaluated in one batched call the first time
    /// these points are asked for.
    fn each_point(
        &self,
        points: &Points<'_>,
        out: &mut [f64],
        eval: impl Fn(f64, &[f64], &[f64], &mut [f64]) + Sync,
    ) -> Result<(), PointError> {
        self.jacobians.each_point(
            points,
            out,
            |points| self.evaluate(points),
            |_, s, x, jacobians, chunk| eval(s, x, jacobians, chunk),
        )
    }

    /// The user's Jacobians at `points`, in one batched call.
    fn evaluate(&self, points: &Points<'_>) -> Result<Vec<f64>, PointError> {
        let mut batch = Batch::default();
        batch.gather(points, self.dims.n, |_, s, out| {
            self.point.eval_into(s, out)
        })?;
        batch.eval_jacobians(
            self.problem,
            points,
            &self.point.function.params,
            self.lambda,
        )?;
        Ok(std::mem::take(&mut batch.jac))
    }
}

/// The tangent problem (C.12) or (D.2) at a point (y_j, p_j, λ_j) as a
/// [`BvpProblem`]; H^t of (C.14)/(D.4) with Jacobian (C.15)/(D.5) and
/// boundary function (C.17)/(D.7) with Jacobians (C.18)-(C.19)/(D.8)-(D.9).
/// The BVP's own λ argument is ignored (λ_j is fixed).
pub struct TangentProblem<'a> {
    linearization: &'a Linearization<'a>,
    normalization: Normalization<'a>,
    dims: Dims,
    scratch: Pool<Scratch>,
}

impl<'a> TangentProblem<'a> {
    /// The tangent problem closed by `normalization` at the point of
    /// `linearization`.
    pub(crate) fn new(
        linearization: &'a Linearization<'a>,
        normalization: Normalization<'a>,
    ) -> Self {
        let dims = linearization.dims;
        Self {
            linearization,
            normalization,
            dims,
            scratch: Pool::new(Scratch {
                y: vec![0.0; dims.n],
                u: vec![0.0; dims.n],
                jac: OdeJac::new(dims),
            }),
        }
    }

    /// The user's Jacobians at the point for each point of `points` in turn
    /// in `sc.jac`.
    fn each_linearized(
        &self,
        points: &Points<'_>,
        out: &mut [f64],
        eval: impl Fn(f64, &[f64], &mut Scratch, &mut [f64]) + Sync,
    ) -> Result<(), PointError> {
        self.linearization
            .each_point(points, out, |s, x, jacobians, chunk| {
                let sc = &mut *self.scratch.take();
                sc.jac.load(jacobians);
                eval(s, x, sc, chunk);
            })
    }

    /// H^t of (C.14)/(D.4) at s, from the user's Jacobians in `sc.jac`.
    fn rows(&self, s: f64, x: &[f64], q: &[f64], sc: &mut Scratch, f: &mut [f64]) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let (v, vp, tau) = (&x[..n], &q[..np], q[np]);
        for i in 0..n {
            f[i] = sc.jac.fl[i] * tau;
        }
        sc.jac.add_product(v, vp, f);
        f[n] = self.normalization_row(s, v, vp, sc);
    }

    /// The normalization's integrand, the last row of H^t, at s.
    fn normalization_row(&self, s: f64, v: &[f64], vp: &[f64], sc: &mut Scratch) -> f64 {
        match self.normalization {
            Normalization::PseudoArclength(prev) => {
                prev.function.eval_into(s, &mut sc.u);
                dot(&sc.u, v) + dot(&prev.function.params, vp)
            }
            Normalization::Arclength => dot(v, v) + dot(vp, vp),
        }
    }

    /// F_y v + F_p v_p + F_λ τ of the user's problem at (s_i, y_j(s_i)) for
    /// every s_i, with v the first n entries of point i's chunk of `x`,
    /// into the first n entries of point i's chunk of `out` (n + 1 each):
    /// one directional derivative per point, where the rows of H^t take
    /// the user's whole Jacobians there.
    fn linearization_along(
        &self,
        points: &Points<'_>,
        s: &[f64],
        x: &[f64],
        vp: &[f64],
        tau: f64,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        let lin = self.linearization;
        let n = self.dims.n;
        // Sampled, as the sweep problem's base is (the same values).
        let y = lin.point.sample(s);
        let mut v = vec![0.0; s.len() * n];
        for (vi, xi) in v.chunks_exact_mut(n).zip(x.chunks_exact(n + 1)) {
            vi.copy_from_slice(&xi[..n]);
        }
        let mut along = vec![0.0; s.len() * n];
        lin.problem.ode_directional_batch(
            points.elsewhere(s, &y, n),
            &lin.point.function.params,
            lin.lambda,
            OdeDirection {
                y: &v,
                p: vp,
                lambda: tau,
            },
            &mut along,
        )?;
        for (o, a) in out.chunks_exact_mut(n + 1).zip(along.chunks_exact(n)) {
            o[..n].copy_from_slice(a);
        }
        Ok(())
    }

    /// The Jacobian (C.15)/(D.5) at s, from the user's Jacobians in
    /// `sc.jac`.
    fn fill_jacobian(
        &self,
        s: f64,
        x: &[f64],
        q: &[f64],
        sc: &mut Scratch,
        mut jac: OdeJacobian<'_>,
    ) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        sc.jac.write_into(&mut jac);
        match self.normalization {
            Normalization::PseudoArclength(prev) => {
                prev.function.eval_into(s, &mut sc.u);
                for k in 0..n {
                    jac.dy[(n, k)] = sc.u[k];
                }
                for l in 0..np {
                    jac.dp[(n, l)] = prev.function.params[l];
                }
            }
            Normalization::Arclength => {
                for k in 0..n {
                    jac.dy[(n, k)] = 2.0 * x[k];
                }
                for l in 0..np {
                    jac.dp[(n, l)] = 2.0 * q[l];
                }
            }
        }
    }
}

impl BvpFunctions for TangentProblem<'_> {
    fn dims(&self) -> Dims {
        augmented_dims(self.dims)
    }
    fn error_controlled(&self, component: usize) -> bool {
        user_component_controlled(self.linearization.problem, self.dims.n, component)
    }
    fn interval(&self) -> (f64, f64) {
        self.linearization.problem.interval()
    }
    fn linearity(&self) -> Linearity {
        match self.normalization {
            Normalization::PseudoArclength(_) => Linearity::Linear,
            Normalization::Arclength => Linearity::Nonlinear,
        }
    }
    fn ode(&self, s: f64, x: &[f64], q: &[f64], _mu: f64, f: &mut [f64]) -> Evaluated {
        let sc = &mut *self.scratch.take();
        let lin = self.linearization;
        lin.point.eval_into(s, &mut sc.y);
        sc.jac.eval(
            lin.problem,
            s,
            &sc.y,
            &lin.point.function.params,
            lin.lambda,
        )?;
        self.rows(s, x, q, sc, f);
        Ok(())
    }
    fn ode_batch(
        &self,
        points: Points<'_>,
        q: &[f64],
        _mu: f64,
        f: &mut [f64],
    ) -> Result<(), PointError> {
        self.each_linearized(&points, f, |s, x, sc, out| self.rows(s, x, q, sc, out))
    }
    fn bc(&self, xa: &[f64], xb: &[f64], q: &[f64], _mu: f64, r: &mut [f64]) -> Evaluated {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let m = n + np;
        let (vp, tau) = (&q[..np], q[np]);
        self.linearization.g.linear_rows(xa, xb, vp, tau, None, r);
        r[m] = xa[n];
        r[m + 1] = xb[n]
            + match self.normalization {
                Normalization::PseudoArclength(prev) => prev.tau * tau,
                Normalization::Arclength => tau * tau,
            }
            - 1.0;
        Ok(())
    }
}

impl BvpProblem for TangentProblem<'_> {
    fn ode_jacobian(
        &self,
        s: f64,
        x: &[f64],
        q: &[f64],
        _mu: f64,
        jac: OdeJacobian<'_>,
    ) -> Evaluated {
        let sc = &mut *self.scratch.take();
        let lin = self.linearization;
        lin.point.eval_into(s, &mut sc.y);
        sc.jac.eval(
            lin.problem,
            s,
            &sc.y,
            &lin.point.function.params,
            lin.lambda,
        )?;
        self.fill_jacobian(s, x, q, sc, jac);
        Ok(())
    }
    fn ode_jacobian_batch(
        &self,
        points: Points<'_>,
        q: &[f64],
        _mu: f64,
        jac: &mut [f64],
    ) -> Result<(), PointError> {
        let aug = augmented_dims(self.dims);
        self.each_linearized(&points, jac, |s, x, sc, chunk| {
            self.fill_jacobian(s, x, q, sc, jacobian_blocks(chunk, aug))
        })
    }
    /// [`Self::ode_ds_batch`] at one point, so that the two agree exactly.
    fn ode_ds(
        &self,
        s: f64,
        x: &[f64],
        q: &[f64],
        mu: f64,
        out: &mut [f64],
        _scratch: &mut [f64],
    ) -> Evaluated {
        self.ode_ds_batch(Points::new(&[s], x, x.len()), q, mu, out)
            .map_err(|e| e.source)
    }
    /// The central difference of [`BvpProblem::ode_ds`]'s default, term
    /// for term, of H^t at fixed (v, w, v_p, τ). When the user's problem
    /// has a cheap directional derivative, its linearization at the shifted
    /// points is taken along (v, v_p, τ); otherwise from its Jacobians
    /// there, which the linearization keeps: every solve at the point asks
    /// for the same ones.
    fn ode_ds_batch(
        &self,
        points: Points<'_>,
        q: &[f64],
        _mu: f64,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        let (n, np) = (self.dims.n, self.dims.n_params);
        if !self.linearization.problem.cheap_directional_derivative() {
            return ode_ds_central_difference(&points, out, |s, f| {
                self.each_linearized(&points.elsewhere(s, points.y(), n + 1), f, |s, x, sc, f| {
                    self.rows(s, x, q, sc, f)
                })
            });
        }
        let (vp, tau) = (&q[..np], q[np]);
        ode_ds_central_difference(&points, out, |s, f| {
            self.linearization_along(&points, s, points.y(), vp, tau, f)?;
            let sc = &mut *self.scratch.take();
            for ((fi, xi), si) in f
                .chunks_exact_mut(n + 1)
                .zip(points.y().chunks_exact(n + 1))
                .zip(s)
            {
                fi[n] = self.normalization_row(*si, &xi[..n], vp, sc);
            }
            Ok(())
        })
    }
    /// H^t is linear in (v, v_p, τ) and, for (C.12), in w: its derivative
    /// along a direction is H^t of the direction, with the arclength
    /// normalization's quadratic row differentiated.
    fn ode_directional_batch(
        &self,
        points: Points<'_>,
        q: &[f64],
        mu: f64,
        direction: OdeDirection<'_>,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        let (n, np) = (self.dims.n, self.dims.n_params);
        if !self.linearization.problem.cheap_directional_derivative() {
            return ode_directional_by_jacobians(self, points, q, mu, direction, out);
        }
        let (dvp, dtau) = (&direction.p[..np], direction.p[np]);
        self.linearization_along(&points, points.s(), direction.y, dvp, dtau, out)?;
        let sc = &mut *self.scratch.take();
        for (((fi, di), xi), si) in out
            .chunks_exact_mut(n + 1)
            .zip(direction.y.chunks_exact(n + 1))
            .zip(points.y().chunks_exact(n + 1))
            .zip(points.s())
        {
            let dv = &di[..n];
            fi[n] = match self.normalization {
                Normalization::PseudoArclength(_) => self.normalization_row(*si, dv, dvp, sc),
                Normalization::Arclength => 2.0 * (dot(&xi[..n], dv) + dot(&q[..np], dvp)),
            };
        }
        Ok(())
    }
    fn bc_jacobian(
        &self,
        _xa: &[f64],
        _xb: &[f64],
        q: &[f64],
        _mu: f64,
        mut jac: BcJacobian<'_>,
    ) -> Evaluated {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let m = n + np;
        self.linearization.g.write_blocks(&mut jac);
        jac.dya[(m, n)] = 1.0;
        jac.dyb[(m + 1, n)] = 1.0;
        jac.dp[(m + 1, np)] = match self.normalization {
            Normalization::PseudoArclength(prev) => prev.tau,
            Normalization::Arclength => 2.0 * q[np],
        };
        Ok(())
    }
}

/// The guess of w(s) = ∫ₐˢ (u·v + u_p·v_p) at the nodes of `mesh`,
/// u the normalization's weight (the previous tangent for (C.11), `start`
/// itself for (D.1)): with it the guess satisfies the w equation, as the
/// paper's cumtrapz initialization does, so that Newton on (D.2) is not
/// thrown off by a w guess of 0 against a norm constraint of 1.
fn w_guess(
    point: &Solution,
    mesh: &[f64],
    normalization: &Normalization<'_>,
    start: &Tangent,
) -> Vec<f64> {
    let u = match normalization {
        Normalization::PseudoArclength(prev) => &prev.function,
        Normalization::Arclength => &start.function,
    };
    let n = point.function.dims.n;
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    let pp = dot(&u.params, &start.function.params);
    let mut w = Vec::with_capacity(mesh.len());
    w.push(0.0);
    for m in mesh.windows(2) {
        let h = m[1] - m[0];
        // Three-point Gauss on each interval.
        let r = (0.6f64).sqrt();
        let mut integral = 0.0;
        for (x, wt) in [(-r, 5.0 / 9.0), (0.0, 8.0 / 9.0), (r, 5.0 / 9.0)] {
            let s = m[0] + 0.5 * h * (1.0 + x);
            u.eval_into(s, &mut a);
            start.function.eval_into(s, &mut b);
            integral += 0.5 * h * wt * (dot(&a, &b) + pp);
        }
        let last = w[w.len() - 1];
        w.push(last + integral);
    }
    w
}

/// Solves a tangent problem from `start` (its v, v_p, τ; w from
/// [`w_guess`]) on the mesh of the point and returns the tangent, not
/// normalized, with the sign of its Newton matrix's determinant.
fn solve_tangent(
    linearization: &Linearization<'_>,
    normalization: Normalization<'_>,
    start: &Tangent,
    solver: &mut Solver,
) -> Result<(Tangent, Option<Determinant>), SolveError> {
    let mesh = &linearization.point.function.mesh;
    solve_tangent_on(linearization, mesh, normalization, start, solver)
}

/// [`solve_tangent`] on `mesh` instead of the point's own.
fn solve_tangent_on(
    linearization: &Linearization<'_>,
    mesh: &[f64],
    normalization: Normalization<'_>,
    start: &Tangent,
    solver: &mut Solver,
) -> Result<(Tangent, Option<Determinant>), SolveError> {
    let point = linearization.point;
    let w = w_guess(point, mesh, &normalization, start);
    let tp = TangentProblem::new(linearization, normalization);
    let n = linearization.dims.n;
    let guess = |s: f64, out: &mut [f64]| {
        start.function.eval_into(s, &mut out[..n]);
        let k = mesh.partition_point(|m| *m <= s).clamp(1, mesh.len() - 1);
        let theta = (s - mesh[k - 1]) / (mesh[k] - mesh[k - 1]);
        out[n] = w[k - 1] + theta * (w[k] - w[k - 1]);
    };
    let mut params = start.function.params.clone();
    params.push(start.tau);
    // A tangent only orients the next step: it is solved on the given mesh
    // (the point's own, which resolves the point), without adapting,
    // verifying or measuring a mesh of its own. It is a unit vector in the
    // (C.4) norm, so its absolute tolerance is the relative one: a tiny atol
    // would make Newton chase rounding in components near zero.
    let base = solver.options();
    let options = SolverOptions {
        adapt_mesh: false,
        error_control: ErrorControl::Unmeasured,
        atol: base.atol.max(base.rtol),
        bc_tol: base.bc_tol.max(base.rtol),
        ..base.clone()
    };
    let sol = solver.solve_with(
        &tp,
        point.lambda,
        InitialGuess::Function {
            mesh: mesh.to_vec(),
            y: &guess,
            params,
        },
        &options,
    )?;
    let (v, tau) = strip(&sol, linearization.dims, Some(point.lambda));
    Ok((
        Tangent {
            function: v.function,
            tau,
            determinant_sign: None,
        },
        sol.newton_determinant,
    ))
}

/// The determinant of (C.12)'s collocation matrix at `point`, bordered by
/// `normal`, on the fixed `mesh`: on one mesh a smooth function of the
/// point, whose zeros are the discrete branch points (its sign is
/// [`Tangent::determinant_sign`] when `mesh` is the point's).
pub(crate) fn bordered_determinant(
    problem: &dyn BvpProblem,
    point: &Solution,
    normal: &Tangent,
    mesh: &[f64],
    solver: &mut Solver,
) -> Result<Determinant, SolveError> {
    let linearization = Linearization::new(problem, point)?;
    let (_, det) = solve_tangent_on(
        &linearization,
        mesh,
        Normalization::PseudoArclength(normal),
        normal,
        solver,
    )?;
    det.ok_or(SolveError::InvalidOption {
        name: "bordered determinant",
        value: f64::NAN,
        reason: "the tangent problem's solve reported no determinant",
    })
}

/// Tangent (C.12) at `point` from the previous unit tangent `prev`, with
/// (C.11) ⟨prev, t⟩ = 1; the guess is `prev` itself (the problem is linear,
/// so the guess only fixes the starting mesh). Not normalized: apply
/// (C.20)-(C.21) with [`Tangent::norm`] and [`Tangent::scale`]. Its
/// determinant sign is that of (C.12)'s matrix, [H_x; prevᵀ], which has the
/// sign of [H_x; tᵀ] since ⟨prev, t⟩ > 0.
pub fn pseudo_arclength_tangent(
    problem: &dyn BvpProblem,
    point: &Solution,
    prev: &Tangent,
    solver: &mut Solver,
) -> Result<Tangent, SolveError> {
    bordered_tangent(&Linearization::new(problem, point)?, prev, solver)
}

/// [`pseudo_arclength_tangent`] at `point` from `polish`, its solve of the
/// sweep problem (D.14) along `prev` ((C.35)), without a solve of its own:
/// differentiating (D.13) in σ gives (C.12)'s equations with
/// ⟨prev, dx/dσ⟩ = ‖prev‖² = 1 for (C.11), so the tangent is the solve's
/// derivative dx/dσ ([`bvp_core::SolverOptions::parameter_derivative`]).
/// It comes from the solve's last factorization, as AUTO's direction
/// vector does: linearized at Newton's last iterate on the point's mesh,
/// within one converged correction of the point, with (C.12)'s determinant
/// there. Where the scheme interpolates with second derivatives, they are
/// (C.12)'s at the nodes (the derivative has none). None when the solve
/// computed no derivative.
pub(crate) fn derivative_tangent(
    problem: &dyn BvpProblem,
    point: &Solution,
    prev: &Tangent,
    polish: &Solution,
) -> Result<Option<Tangent>, SolveError> {
    let Some(derivative) = polish.parameter_derivative.as_deref() else {
        return Ok(None);
    };
    let mut derivative = derivative.clone();
    if polish.scheme.uses_second_derivative() {
        let linearization = Linearization::new(problem, point)?;
        let tp = TangentProblem::new(&linearization, Normalization::PseudoArclength(prev));
        derivative.ypp = node_second_derivatives(&tp, &derivative, point.lambda)?;
    }
    let (function, tau) = strip_function(&derivative, problem.dims());
    Ok(Some(Tangent {
        function,
        tau,
        determinant_sign: polish.newton_determinant.map(|d| d.sign),
    }))
}

/// [`pseudo_arclength_tangent`] at the point of `linearization`.
fn bordered_tangent(
    linearization: &Linearization<'_>,
    prev: &Tangent,
    solver: &mut Solver,
) -> Result<Tangent, SolveError> {
    let normalization = Normalization::PseudoArclength(prev);
    let (mut t, det) = solve_tangent(linearization, normalization, prev, solver)?;
    t.determinant_sign = det.map(|d| d.sign);
    Ok(t)
}

/// The tangent (C.12) bordered by `border`, normalized by (C.20).
fn normalized_pseudo_arclength(
    linearization: &Linearization<'_>,
    border: &Tangent,
    solver: &mut Solver,
) -> Option<Tangent> {
    let mut t = bordered_tangent(linearization, border, solver).ok()?;
    match t.norm() {
        Ok(kappa) if kappa.is_finite() && kappa > 0.0 => {
            t.scale(1.0 / kappa);
            Some(t)
        }
        _ => None,
    }
}

/// Unit tangent (D.2) at `point` (line 4 of Algorithm 2).
///
/// Newton's method on (D.2) from (0, 1) takes its first step to the tangent
/// with τ = 1, whose norm is huge when λ is badly scaled against y (a weight
/// homotopy moving λ by 1e-4 per unit change of y): the quadratic norm
/// constraint is then far off and the damped iteration crawls or fails.
/// The linear (C.12), bordered by the previous unit tangent `previous`
/// (or by (v₀, τ₀) = (0, 1) at the first point, or when that fails), gives
/// the tangent's direction in one factorization; normalized by (C.20) it is
/// a start from which Newton on (D.2) converges at once, and the answer if
/// Newton still fails. If both linear problems are singular, Newton starts
/// from (0, 1) as in the paper, and then from `previous`. The sign is
/// whatever Newton converged to: orient it with (D.10)-(D.11). Its
/// determinant sign is carried over from the linear problem it started
/// from (`None` when it started from neither).
pub fn unit_tangent(
    problem: &dyn BvpProblem,
    point: &Solution,
    previous: Option<&Tangent>,
    solver: &mut Solver,
) -> Result<Tangent, SolveError> {
    // Every solve below is at the same point: one linearization serves
    // them all.
    let linearization = Linearization::new(problem, point)?;
    let initial = Tangent::initial(point);
    let normalized = previous
        .and_then(|prev| normalized_pseudo_arclength(&linearization, prev, solver))
        .or_else(|| normalized_pseudo_arclength(&linearization, &initial, solver));
    let start = normalized.as_ref().unwrap_or(&initial);
    match solve_tangent(&linearization, Normalization::Arclength, start, solver) {
        Ok((mut t, _)) => {
            t.determinant_sign = match start.determinant_sign {
                Some(s) => start.dot(&t).ok().map(|k| if k < 0.0 { -s } else { s }),
                None => None,
            };
            Ok(t)
        }
        // The normalized (C.12) tangent solves (D.2) up to the quadrature of
        // its norm; it stands in when Newton on (D.2) fails from it (seen
        // where the linearized BVP is nearly singular at rest states).
        Err(e) => match (normalized, previous) {
            (Some(t), _) => Ok(t),
            (None, Some(prev)) => {
                solve_tangent(&linearization, Normalization::Arclength, prev, solver).map(|r| r.0)
            }
            (None, None) => Err(e),
        },
    }
}
