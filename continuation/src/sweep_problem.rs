//! The sweep problem (D.14) and the polish problem (C.35).
//!
//! Unknowns x = [y, w], constants [p, λ], the BVP's continuation parameter
//! is σ:
//!
//! ```text
//! y' = F(s, y, p, λ)
//! w' = v_j·(y − (y_j + σ v_j)) + v_p·(p − (p_j + σ v_p))
//! G(y(a), y(b), p, λ) = 0,   w(a) = 0,   w(b) + τ_j (λ − (λ_j + σ τ_j)) = 0
//! ```
//!
//! H^q of (D.16) with Jacobian (D.17); K^q of (D.19) with (D.20)-(D.21).
//! (C.35) is the same problem at the fixed σ of the tangent predictor
//! (C.22), since y_1^c = y_j + σ v_j.

use bvp_core::{
    ode_ds_central_difference, BcJacobian, BvpFunctions, BvpProblem, Dims, Evaluated, OdeJacobian,
    PointError, Points, Solution,
};

use crate::augment::dot;
use crate::augment::{
    augmented_dims, jacobian_blocks, user_component_controlled, Batch, BcJac, OdeJac,
};
use crate::point_cache::PointCache;
use crate::scratch::{Pool, Taken};
use crate::tangent::Tangent;

#[derive(Clone, Default)]
struct Scratch {
    yj: Vec<f64>,
    v: Vec<f64>,
    jac: OdeJac,
    bc: BcJac,
}

/// The sweep problem (D.14) (and polish problem (C.35)) as a
/// [`BvpProblem`] whose λ argument is σ.
pub struct SweepProblem<'a> {
    problem: &'a dyn BvpProblem,
    base: &'a Solution,
    tangent: &'a Tangent,
    dims: Dims,
    vv: f64,
    scratch: Pool<Scratch>,
    batch: Pool<Batch>,
    /// y_j, v_j and |v_j|² at a pass's points ([`Self::along`]).
    along: PointCache,
}

impl<'a> SweepProblem<'a> {
    /// (D.14) through the point `base` (λ_j = `base.lambda`) along the unit
    /// tangent `tangent`.
    pub fn new(problem: &'a dyn BvpProblem, base: &'a Solution, tangent: &'a Tangent) -> Self {
        let dims = problem.dims();
        Self {
            problem,
            base,
            tangent,
            dims,
            vv: dot(&tangent.function.params, &tangent.function.params),
            scratch: Pool::new(Scratch {
                yj: vec![0.0; dims.n],
                v: vec![0.0; dims.n],
                jac: OdeJac::new(dims),
                bc: BcJac::new(dims),
            }),
            batch: Pool::new(Batch::default()),
            along: PointCache::new(2 * dims.n + 1),
        }
    }

    /// y_j(s), v_j(s) and |v_j(s)|² at every point of `points`: the same
    /// in every evaluation on one mesh.
    fn along(&self, points: &Points<'_>) -> Result<Vec<f64>, PointError> {
        let n = self.dims.n;
        // Sampled: the values that evaluating each point gives, with points
        // in increasing order (as a pass's are) walking the meshes instead
        // of searching them.
        let base = self.base.sample(points.s());
        let tangent = self.tangent.function.sample(points.s());
        let mut data = vec![0.0; points.len() * (2 * n + 1)];
        for ((d, yj), v) in data
            .chunks_exact_mut(2 * n + 1)
            .zip(base.chunks_exact(n))
            .zip(tangent.chunks_exact(n))
        {
            d[..n].copy_from_slice(yj);
            d[n..2 * n].copy_from_slice(v);
            d[2 * n] = dot(v, v);
        }
        Ok(data)
    }

    /// A pooled batch holding the user's F at `points` (the user's y
    /// there, see [`Self::gathered`]), with p and λ from q.
    fn user_f(&self, points: &Points<'_>, q: &[f64]) -> Result<Taken<'_, Batch>, PointError> {
        let np = self.dims.n_params;
        let mut batch = self.gathered(points)?;
        batch.eval_f(self.problem, points, &q[..np], q[np])?;
        Ok(batch)
    }

    /// A pooled batch holding the user's y at `points` (the first n of
    /// each point's n + 1 unknowns).
    fn gathered(&self, points: &Points<'_>) -> Result<Taken<'_, Batch>, PointError> {
        let n = self.dims.n;
        let mut batch = self.batch.take();
        batch.gather(points, n, |i, _, out| {
            out.copy_from_slice(&points.y()[i * (n + 1)..i * (n + 1) + n]);
        })?;
        Ok(batch)
    }

    /// The w row of (D.16) at a point where the base is `yj` and the
    /// tangent `v`: v_j·(y − (y_j + σ v_j)) + v_p·(p − (p_j + σ v_p)).
    fn w_row(&self, x: &[f64], q: &[f64], sigma: f64, yj: &[f64], v: &[f64]) -> f64 {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let mut w = 0.0;
        for i in 0..n {
            w += v[i] * (x[i] - (yj[i] + sigma * v[i]));
        }
        let vp = &self.tangent.function.params;
        for l in 0..np {
            w += vp[l] * (q[l] - (self.base.function.params[l] + sigma * vp[l]));
        }
        w
    }

    /// The Jacobian (D.17) at a point where the tangent is `v` with
    /// |v|² = `vv`, from the user's Jacobians in `user`.
    fn fill_jacobian(&self, user: &OdeJac, v: &[f64], vv: f64, mut jac: OdeJacobian<'_>) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        user.write_into(&mut jac);
        for k in 0..n {
            jac.dy[(n, k)] = v[k];
        }
        for l in 0..np {
            jac.dp[(n, l)] = self.tangent.function.params[l];
        }
        jac.dlambda[n] = -(vv + self.vv);
    }
}

impl BvpFunctions for SweepProblem<'_> {
    fn dims(&self) -> Dims {
        augmented_dims(self.dims)
    }
    fn error_controlled(&self, component: usize) -> bool {
        user_component_controlled(self.problem, self.dims.n, component)
    }
    fn interval(&self) -> (f64, f64) {
        self.problem.interval()
    }
    fn ode(&self, s: f64, x: &[f64], q: &[f64], sigma: f64, f: &mut [f64]) -> Evaluated {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let sc = &mut *self.scratch.take();
        self.problem.ode(s, &x[..n], &q[..np], q[np], &mut f[..n])?;
        self.base.eval_into(s, &mut sc.yj);
        self.tangent.function.eval_into(s, &mut sc.v);
        f[n] = self.w_row(x, q, sigma, &sc.yj, &sc.v);
        Ok(())
    }
    fn ode_batch(
        &self,
        points: Points<'_>,
        q: &[f64],
        sigma: f64,
        f: &mut [f64],
    ) -> Result<(), PointError> {
        let n = self.dims.n;
        let batch = &*self.user_f(&points, q)?;
        self.along.each_point(
            &points,
            f,
            |points| self.along(points),
            |i, _, x, along, out| {
                out[..n].copy_from_slice(&batch.f[i * n..(i + 1) * n]);
                out[n] = self.w_row(x, q, sigma, &along[..n], &along[n..2 * n]);
            },
        )
    }
    /// The user's F; the accumulator's w row, outside the error control,
    /// as 0 (it would evaluate the base and the tangent at every
    /// quadrature point).
    fn ode_batch_controlled(
        &self,
        points: Points<'_>,
        q: &[f64],
        _sigma: f64,
        f: &mut [f64],
    ) -> Result<(), PointError> {
        let n = self.dims.n;
        let batch = self.user_f(&points, q)?;
        for (out, user) in f.chunks_exact_mut(n + 1).zip(batch.f.chunks_exact(n)) {
            out[..n].copy_from_slice(user);
            out[n] = 0.0;
        }
        Ok(())
    }
    fn bc(&self, xa: &[f64], xb: &[f64], q: &[f64], sigma: f64, r: &mut [f64]) -> Evaluated {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let m = n + np;
        self.problem
            .bc(&xa[..n], &xb[..n], &q[..np], q[np], &mut r[..m])?;
        let t = self.tangent.tau;
        r[m] = xa[n];
        r[m + 1] = xb[n] + t * (q[np] - (self.base.lambda + sigma * t));
        Ok(())
    }
}

impl BvpProblem for SweepProblem<'_> {
    /// The central difference of F in s, from two batched evaluations at
    /// the shifted points (the user's F, and the base and the tangent
    /// sampled there for the w row), term for term the per-point default
    /// (which would call the user's F point by point); past the point
    /// cache, whose sets the shifted points would push out.
    fn ode_ds_batch(
        &self,
        points: Points<'_>,
        q: &[f64],
        sigma: f64,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        let n = self.dims.n;
        let na = n + 1;
        ode_ds_central_difference(&points, out, |s, f| {
            let shifted = Points::new(s, points.y(), na);
            let batch = &*self.user_f(&shifted, q)?;
            let along = self.along(&shifted)?;
            shifted.for_each_indexed(f, |i, _, x, chunk| {
                let at = &along[i * (2 * n + 1)..(i + 1) * (2 * n + 1)];
                chunk[..n].copy_from_slice(&batch.f[i * n..(i + 1) * n]);
                chunk[n] = self.w_row(x, q, sigma, &at[..n], &at[n..2 * n]);
                Ok(())
            })
        })
    }
    fn ode_jacobian(
        &self,
        s: f64,
        x: &[f64],
        q: &[f64],
        _sigma: f64,
        jac: OdeJacobian<'_>,
    ) -> Evaluated {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let sc = &mut *self.scratch.take();
        sc.jac.eval(self.problem, s, &x[..n], &q[..np], q[np])?;
        self.tangent.function.eval_into(s, &mut sc.v);
        let vv = dot(&sc.v, &sc.v);
        self.fill_jacobian(&sc.jac, &sc.v, vv, jac);
        Ok(())
    }
    fn ode_jacobian_batch(
        &self,
        points: Points<'_>,
        q: &[f64],
        _sigma: f64,
        jac: &mut [f64],
    ) -> Result<(), PointError> {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let mut batch = self.gathered(&points)?;
        batch.eval_jacobians(self.problem, &points, &q[..np], q[np])?;
        let batch = &*batch;
        let aug = augmented_dims(self.dims);
        self.along.each_point(
            &points,
            jac,
            |points| self.along(points),
            |i, _, _, along, chunk| {
                let sc = &mut *self.scratch.take();
                sc.jac.load(batch.jacobians(i, self.dims));
                let (v, vv) = (&along[n..2 * n], along[2 * n]);
                self.fill_jacobian(&sc.jac, v, vv, jacobian_blocks(chunk, aug));
            },
        )
    }
    fn bc_jacobian(
        &self,
        xa: &[f64],
        xb: &[f64],
        q: &[f64],
        _sigma: f64,
        mut jac: BcJacobian<'_>,
    ) -> Evaluated {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let m = n + np;
        let sc = &mut *self.scratch.take();
        sc.bc
            .eval(self.problem, &xa[..n], &xb[..n], &q[..np], q[np])?;
        sc.bc.write_blocks(&mut jac);
        jac.dya[(m, n)] = 1.0;
        jac.dyb[(m + 1, n)] = 1.0;
        let t = self.tangent.tau;
        jac.dp[(m + 1, np)] = t;
        jac.dlambda[m + 1] = -t * t;
        Ok(())
    }
}
