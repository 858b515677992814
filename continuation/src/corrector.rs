//! The Newton corrector (C.24) of Algorithm 1 with the orthogonality
//! constraint (C.23), extended with parameters.
//!
//! Unknowns x = [δy, w], constants [δp, δλ], about the iterate
//! (y_k^c, p_k^c, λ_k^c):
//!
//! ```text
//! δy' = F_y δy + F_p δp + F_λ δλ − (y_k^c)' + F(s, y_k^c, p_k^c, λ_k^c)
//! w'  = v_j·δy + v_p·δp
//! G_ya δy(a) + G_yb δy(b) + G_p δp + G_λ δλ + G = 0
//! w(a) = 0,   w(b) + τ_j δλ = 0
//! ```
//!
//! H^c of (C.29) with Jacobian (C.30); K^c of (C.32) with (C.33)-(C.34).

use bvp_core::{
    ode_ds_central_difference, BcJacobian, BvpFunctions, BvpProblem, Dims, ErrorControl, Evaluated,
    Evaluation, InitialGuess, Linearity, OdeJacobian, PointError, Points, Solution, SolveError,
    Solver, SolverOptions,
};

use crate::augment::dot;
use crate::augment::{
    augmented_dims, jacobian_blocks, jacobian_len, strip, user_component_controlled, Batch, BcJac,
    OdeJac,
};
use crate::point_cache::PointCache;
use crate::predictor::Combination;
use crate::scratch::Pool;
use crate::tangent::Tangent;

#[derive(Clone, Default)]
struct Scratch {
    y: Vec<f64>,
    yd: Vec<f64>,
    f: Vec<f64>,
    v: Vec<f64>,
    jac: OdeJac,
}

/// The corrector problem (C.24) as a linear [`BvpProblem`].
pub struct CorrectorProblem<'a> {
    problem: &'a dyn BvpProblem,
    iterate: &'a Combination,
    params: Vec<f64>,
    tangent: &'a Tangent,
    dims: Dims,
    g: BcJac,
    g0: Vec<f64>,
    scratch: Pool<Scratch>,
    /// F and its Jacobians at the iterate, (y_k^c)' and v_j at a pass's
    /// points ([`Self::linearize_at`]): the problem is linear, so they are
    /// the same in every evaluation on one mesh.
    linearization: PointCache,
}

impl<'a> CorrectorProblem<'a> {
    /// (C.24) about `iterate` = (y_k^c, p_k^c, λ_k^c) with unit tangent t_j.
    pub fn new(
        problem: &'a dyn BvpProblem,
        iterate: &'a Combination,
        tangent: &'a Tangent,
    ) -> Result<Self, SolveError> {
        let dims = problem.dims();
        let (a, b) = problem.interval();
        let params = iterate.params();
        let (mut ya, mut yb) = (vec![0.0; dims.n], vec![0.0; dims.n]);
        iterate.eval_into(a, &mut ya);
        iterate.eval_into(b, &mut yb);
        let mut g = BcJac::new(dims);
        let failed = |evaluation| {
            move |source| SolveError::Problem {
                evaluation,
                s: a,
                source,
            }
        };
        g.eval(problem, &ya, &yb, &params, iterate.lambda)
            .map_err(failed(Evaluation::BcJacobian))?;
        let mut g0 = vec![0.0; dims.n_bc()];
        problem
            .bc(&ya, &yb, &params, iterate.lambda, &mut g0)
            .map_err(failed(Evaluation::Bc))?;
        Ok(Self {
            problem,
            iterate,
            params,
            tangent,
            dims,
            g,
            g0,
            scratch: Pool::new(Scratch {
                y: vec![0.0; dims.n],
                yd: vec![0.0; dims.n],
                f: vec![0.0; dims.n],
                v: vec![0.0; dims.n],
                jac: OdeJac::new(dims),
            }),
            linearization: PointCache::new(linearization_width(dims)),
        })
    }

    /// H^c of (C.29) at a point where the iterate and the tangent are `at`.
    fn rows(&self, x: &[f64], q: &[f64], at: AtPoint<'_>, out: &mut [f64]) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let (dy, dp, dl) = (&x[..n], &q[..np], q[np]);
        for i in 0..n {
            out[i] = at.jac.fl[i] * dl - at.yd[i] + at.f[i];
        }
        at.jac.add_product(dy, dp, out);
        out[n] = dot(at.v, dy) + dot(&self.tangent.function.params, dp);
    }

    /// The Jacobian (C.30) at a point where the user's Jacobians are `user`
    /// and the tangent is `v`.
    fn fill_jacobian(&self, user: &OdeJac, v: &[f64], mut jac: OdeJacobian<'_>) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        user.write_into(&mut jac);
        for k in 0..n {
            jac.dy[(n, k)] = v[k];
        }
        for l in 0..np {
            jac.dp[(n, l)] = self.tangent.function.params[l];
        }
    }

    /// Per point of `points`: F and its Jacobians at the iterate (in one
    /// batched call each), (y_k^c)' and v_j; see [`Self::split`].
    fn linearize_at(&self, points: &Points<'_>) -> Result<Vec<f64>, PointError> {
        let d = self.dims;
        let mut batch = Batch::default();
        batch.gather(points, d.n, |_, s, out| self.iterate.eval_into(s, out))?;
        let lam = self.iterate.lambda;
        batch.eval_f(self.problem, points, &self.params, lam)?;
        batch.eval_jacobians(self.problem, points, &self.params, lam)?;
        let width = linearization_width(d);
        let mut data = vec![0.0; points.len() * width];
        for (i, (&s, chunk)) in points
            .s()
            .iter()
            .zip(data.chunks_exact_mut(width))
            .enumerate()
        {
            let (f, rest) = chunk.split_at_mut(d.n);
            let (jac, rest) = rest.split_at_mut(jacobian_len(d));
            let (yd, v) = rest.split_at_mut(d.n);
            f.copy_from_slice(&batch.f[i * d.n..(i + 1) * d.n]);
            jac.copy_from_slice(batch.jacobians(i, d));
            self.iterate.eval_derivative_into(s, yd);
            self.tangent.function.eval_into(s, v);
        }
        Ok(data)
    }

    /// The rows (C.29) at one point from its [`Self::linearize_at`] data.
    fn rows_from(&self, x: &[f64], q: &[f64], data: &[f64], out: &mut [f64]) {
        let sc = &mut *self.scratch.take();
        let (f, jac, yd, v) = self.split(data);
        sc.jac.load(jac);
        let at = AtPoint {
            f,
            jac: &sc.jac,
            yd,
            v,
        };
        self.rows(x, q, at, out);
    }

    /// One point's [`Self::linearize_at`] data as (F, Jacobians, (y_k^c)', v_j).
    fn split<'d>(&self, data: &'d [f64]) -> (&'d [f64], &'d [f64], &'d [f64], &'d [f64]) {
        let n = self.dims.n;
        let (f, rest) = data.split_at(n);
        let (jac, rest) = rest.split_at(jacobian_len(self.dims));
        let (yd, v) = rest.split_at(n);
        (f, jac, yd, v)
    }
}

/// What (C.29) needs at one point besides the unknowns: F, its Jacobians
/// and (y_k^c)' at the iterate, and the tangent v_j.
#[derive(Clone, Copy)]
struct AtPoint<'d> {
    f: &'d [f64],
    jac: &'d OdeJac,
    yd: &'d [f64],
    v: &'d [f64],
}

/// Entries per point of [`CorrectorProblem::linearize_at`].
fn linearization_width(d: Dims) -> usize {
    3 * d.n + jacobian_len(d)
}

impl BvpFunctions for CorrectorProblem<'_> {
    fn dims(&self) -> Dims {
        augmented_dims(self.dims)
    }
    fn error_controlled(&self, component: usize) -> bool {
        user_component_controlled(self.problem, self.dims.n, component)
    }
    fn interval(&self) -> (f64, f64) {
        self.problem.interval()
    }
    fn linearity(&self) -> Linearity {
        Linearity::Linear
    }
    fn ode(&self, s: f64, x: &[f64], q: &[f64], _mu: f64, out: &mut [f64]) -> Evaluated {
        let sc = &mut *self.scratch.take();
        let lam = self.iterate.lambda;
        self.iterate.eval_into(s, &mut sc.y);
        self.problem.ode(s, &sc.y, &self.params, lam, &mut sc.f)?;
        sc.jac.eval(self.problem, s, &sc.y, &self.params, lam)?;
        self.iterate.eval_derivative_into(s, &mut sc.yd);
        self.tangent.function.eval_into(s, &mut sc.v);
        let at = AtPoint {
            f: &sc.f,
            jac: &sc.jac,
            yd: &sc.yd,
            v: &sc.v,
        };
        self.rows(x, q, at, out);
        Ok(())
    }
    fn ode_batch(
        &self,
        points: Points<'_>,
        q: &[f64],
        _mu: f64,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        self.linearization.each_point(
            &points,
            out,
            |points| self.linearize_at(points),
            |_, _, x, data, chunk| self.rows_from(x, q, data, chunk),
        )
    }
    fn bc(&self, xa: &[f64], xb: &[f64], q: &[f64], _mu: f64, r: &mut [f64]) -> Evaluated {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let m = n + np;
        let (dp, dl) = (&q[..np], q[np]);
        self.g.linear_rows(xa, xb, dp, dl, Some(&self.g0), r);
        r[m] = xa[n];
        r[m + 1] = xb[n] + self.tangent.tau * dl;
        Ok(())
    }
}

impl BvpProblem for CorrectorProblem<'_> {
    /// The central difference of F in s, from two batched linearizations at
    /// the shifted points (the default would linearize point by point).
    fn ode_ds_batch(
        &self,
        points: Points<'_>,
        q: &[f64],
        _mu: f64,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        let na = self.dims.n + 1;
        ode_ds_central_difference(&points, out, |s, f| {
            let shifted = Points::new(s, points.y(), na);
            let data = self.linearize_at(&shifted)?;
            let width = linearization_width(self.dims);
            shifted.for_each_indexed(f, |i, _, x, chunk| {
                self.rows_from(x, q, &data[i * width..(i + 1) * width], chunk);
                Ok(())
            })
        })
    }
    fn ode_jacobian(
        &self,
        s: f64,
        _x: &[f64],
        _q: &[f64],
        _mu: f64,
        jac: OdeJacobian<'_>,
    ) -> Evaluated {
        let sc = &mut *self.scratch.take();
        self.iterate.eval_into(s, &mut sc.y);
        sc.jac
            .eval(self.problem, s, &sc.y, &self.params, self.iterate.lambda)?;
        self.tangent.function.eval_into(s, &mut sc.v);
        self.fill_jacobian(&sc.jac, &sc.v, jac);
        Ok(())
    }
    fn ode_jacobian_batch(
        &self,
        points: Points<'_>,
        _q: &[f64],
        _mu: f64,
        jac: &mut [f64],
    ) -> Result<(), PointError> {
        let aug = augmented_dims(self.dims);
        self.linearization.each_point(
            &points,
            jac,
            |points| self.linearize_at(points),
            |_, _, _, data, chunk| {
                let sc = &mut *self.scratch.take();
                let (_, user, _, v) = self.split(data);
                sc.jac.load(user);
                self.fill_jacobian(&sc.jac, v, jacobian_blocks(chunk, aug));
            },
        )
    }
    fn bc_jacobian(
        &self,
        _xa: &[f64],
        _xb: &[f64],
        _q: &[f64],
        _mu: f64,
        mut jac: BcJacobian<'_>,
    ) -> Evaluated {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let m = n + np;
        self.g.write_blocks(&mut jac);
        jac.dya[(m, n)] = 1.0;
        jac.dyb[(m + 1, n)] = 1.0;
        jac.dp[(m + 1, np)] = self.tangent.tau;
        Ok(())
    }
}

/// One Newton correction: solves (C.24) about `iterate` from the zero guess
/// and returns (δy with δp, δλ).
///
/// The correction only has to be accurate relative to the iterate it
/// corrects: its absolute tolerance is at least rtol times the iterate's
/// root-mean-square size. With the solver's own atol (1e-3·rtol from
/// `SolverOptions::with_tolerance`) the small corrections of the last
/// iterations would be resolved to their own digits, on meshes many times
/// finer than the point's.
pub fn newton_correction(
    problem: &dyn BvpProblem,
    iterate: &Combination,
    tangent: &Tangent,
    solver: &mut Solver,
    options: &SolverOptions,
) -> Result<(Solution, f64), SolveError> {
    let cp = CorrectorProblem::new(problem, iterate, tangent)?;
    let d = problem.dims();
    let zero = |_s: f64, out: &mut [f64]| out.fill(0.0);
    let mesh = iterate.start_mesh();
    let mut value = vec![0.0; d.n];
    let mut squares = 0.0;
    for s in &mesh {
        iterate.eval_into(*s, &mut value);
        squares += value.iter().map(|v| v * v).sum::<f64>();
    }
    let size = (squares / (mesh.len() * d.n) as f64).sqrt();
    let options = SolverOptions {
        atol: options.atol.max(options.rtol * size),
        // A correction's own error is never read: the polish that follows
        // verifies the point, and an unpolished point is the iterate, whose
        // error is not known. So an adaptive correction meets the residual
        // indicators, without the mesh-halving verification of global-error
        // control, and one on a fixed mesh measures nothing.
        error_control: match (options.adapt_mesh, options.error_control) {
            (false, _) => ErrorControl::Unmeasured,
            (true, ErrorControl::GlobalError) => ErrorControl::Residual,
            (true, control) => control,
        },
        ..options.clone()
    };
    let sol = solver.solve_with(
        &cp,
        iterate.lambda,
        InitialGuess::Function {
            mesh,
            y: &zero,
            params: vec![0.0; d.n_params + 1],
        },
        &options,
    )?;
    Ok(strip(&sol, d, Some(0.0)))
}
