//! Plumbing shared by the augmented problems: buffers for the user's
//! Jacobians (allocated once per problem, so that F and its Jacobian never
//! allocate), and the conversions between a user solution (y, p, λ) and an
//! augmented one ([y, w], [p, λ]).

use bvp_core::{
    BcJacobian, Block, BvpProblem, Dims, Evaluated, OdeJacobian, PiecewisePolynomial, PointError,
    Points, Solution,
};

/// F_y, F_p, F_λ at one point, column-major.
#[derive(Clone, Default)]
pub(crate) struct OdeJac {
    n: usize,
    np: usize,
    pub fy: Vec<f64>,
    pub fp: Vec<f64>,
    pub fl: Vec<f64>,
}

impl OdeJac {
    pub fn new(d: Dims) -> Self {
        Self {
            n: d.n,
            np: d.n_params,
            fy: vec![0.0; d.n * d.n],
            fp: vec![0.0; d.n * d.n_params],
            fl: vec![0.0; d.n],
        }
    }

    pub fn eval(&mut self, p: &dyn BvpProblem, s: f64, y: &[f64], q: &[f64], l: f64) -> Evaluated {
        self.fy.fill(0.0);
        self.fp.fill(0.0);
        self.fl.fill(0.0);
        p.ode_jacobian(
            s,
            y,
            q,
            l,
            OdeJacobian {
                dy: Block::new(&mut self.fy, self.n, self.n),
                dp: Block::new(&mut self.fp, self.n, self.np),
                dlambda: &mut self.fl,
            },
        )
    }

    /// Takes the Jacobians of one point from a batch (F_y, F_p, F_λ
    /// contiguous, as [`BvpProblem::ode_jacobian_batch`] writes them).
    pub fn load(&mut self, chunk: &[f64]) {
        let (fy, rest) = chunk.split_at(self.fy.len());
        let (fp, fl) = rest.split_at(self.fp.len());
        self.fy.copy_from_slice(fy);
        self.fp.copy_from_slice(fp);
        self.fl.copy_from_slice(fl);
    }

    /// out += F_y v + F_p v_p over the first n entries of `out`, column
    /// by column: each row gets its terms in the order of a row-by-row sum
    /// (F_y's columns, then F_p's), so the values are that sum's.
    pub fn add_product(&self, v: &[f64], vp: &[f64], out: &mut [f64]) {
        let n = self.n;
        let out = &mut out[..n];
        for (k, &x) in v[..n].iter().enumerate() {
            let column = &self.fy[k * n..(k + 1) * n];
            for i in 0..n {
                out[i] += column[i] * x;
            }
        }
        for (l, &x) in vp[..self.np].iter().enumerate() {
            let column = &self.fp[l * n..(l + 1) * n];
            for i in 0..n {
                out[i] += column[i] * x;
            }
        }
    }

    /// Writes F_y, F_p and F_λ into the first n rows of an augmented
    /// problem's Jacobian: `jac.dy`'s first n columns and `jac.dp`'s first
    /// n_p + 1.
    pub fn write_into(&self, jac: &mut OdeJacobian<'_>) {
        let n = self.n;
        for (k, column) in self.fy.chunks_exact(n).enumerate() {
            jac.dy.column_mut(k)[..n].copy_from_slice(column);
        }
        for (l, column) in self.fp.chunks_exact(n).enumerate() {
            jac.dp.column_mut(l)[..n].copy_from_slice(column);
        }
        jac.dp.column_mut(self.np)[..n].copy_from_slice(&self.fl);
    }
}

/// The user's problem evaluated over a whole batch of points for an
/// augmented problem, so that a problem with cheap batched calls (one
/// defined in Python) makes one call per pass here too: the user's values
/// y at the points, F there and its Jacobians, point-major. Pooled, so it
/// allocates only while its buffers grow.
#[derive(Clone, Default)]
pub(crate) struct Batch {
    pub y: Vec<f64>,
    pub f: Vec<f64>,
    pub jac: Vec<f64>,
}

impl Batch {
    /// Sets y at every point to `value(i, s, out)` (n entries), on the
    /// pool when the batch's pass is threaded (an interpolant's value costs
    /// about as much as a cheap problem's F).
    pub fn gather(
        &mut self,
        points: &Points<'_>,
        n: usize,
        value: impl Fn(usize, f64, &mut [f64]) + Sync,
    ) -> Result<(), PointError> {
        self.y.resize(points.len() * n, 0.0);
        points.for_each_indexed(&mut self.y, |i, s, _, out| {
            value(i, s, out);
            Ok(())
        })
    }

    /// F of `problem` at the gathered values, in one batched call.
    pub fn eval_f(
        &mut self,
        problem: &dyn BvpProblem,
        points: &Points<'_>,
        p: &[f64],
        lambda: f64,
    ) -> Result<(), PointError> {
        let n = problem.dims().n;
        self.f.clear();
        self.f.resize(points.len() * n, f64::NAN);
        problem.ode_batch(points.with_values(&self.y, n), p, lambda, &mut self.f)
    }

    /// The Jacobians of F at the gathered values, in one batched call.
    pub fn eval_jacobians(
        &mut self,
        problem: &dyn BvpProblem,
        points: &Points<'_>,
        p: &[f64],
        lambda: f64,
    ) -> Result<(), PointError> {
        let d = problem.dims();
        self.jac.clear();
        self.jac
            .resize(points.len() * d.n * (d.n + d.n_params + 1), 0.0);
        problem.ode_jacobian_batch(points.with_values(&self.y, d.n), p, lambda, &mut self.jac)
    }

    /// The Jacobians of point `i`.
    pub fn jacobians(&self, i: usize, d: Dims) -> &[f64] {
        let len = jacobian_len(d);
        &self.jac[i * len..(i + 1) * len]
    }
}

/// Entries of the user's Jacobians at one point, as a batch lays them out
/// (F_y, F_p, F_λ).
pub(crate) fn jacobian_len(d: Dims) -> usize {
    d.n * (d.n + d.n_params + 1)
}

/// The augmented Jacobian blocks of one point of a batch's chunk (laid out
/// as [`BvpProblem::ode_jacobian_batch`] writes them) for dimensions `d`.
pub(crate) fn jacobian_blocks(chunk: &mut [f64], d: Dims) -> OdeJacobian<'_> {
    let (fy, rest) = chunk.split_at_mut(d.n * d.n);
    let (fp, dl) = rest.split_at_mut(d.n * d.n_params);
    OdeJacobian {
        dy: Block::new(fy, d.n, d.n),
        dp: Block::new(fp, d.n, d.n_params),
        dlambda: dl,
    }
}

/// G_{y(a)}, G_{y(b)}, G_p, G_λ, column-major with n + n_p rows.
#[derive(Clone, Default)]
pub(crate) struct BcJac {
    m: usize,
    n: usize,
    np: usize,
    pub ga: Vec<f64>,
    pub gb: Vec<f64>,
    pub gp: Vec<f64>,
    pub gl: Vec<f64>,
}

impl BcJac {
    pub fn new(d: Dims) -> Self {
        let m = d.n_bc();
        Self {
            m,
            n: d.n,
            np: d.n_params,
            ga: vec![0.0; m * d.n],
            gb: vec![0.0; m * d.n],
            gp: vec![0.0; m * d.n_params],
            gl: vec![0.0; m],
        }
    }

    pub fn eval(
        &mut self,
        p: &dyn BvpProblem,
        ya: &[f64],
        yb: &[f64],
        q: &[f64],
        l: f64,
    ) -> Evaluated {
        let d = p.dims();
        self.ga.fill(0.0);
        self.gb.fill(0.0);
        self.gp.fill(0.0);
        self.gl.fill(0.0);
        p.bc_jacobian(
            ya,
            yb,
            q,
            l,
            BcJacobian {
                dya: Block::new(&mut self.ga, self.m, d.n),
                dyb: Block::new(&mut self.gb, self.m, d.n),
                dp: Block::new(&mut self.gp, self.m, d.n_params),
                dlambda: &mut self.gl,
            },
        )
    }

    pub fn a(&self, i: usize, k: usize) -> f64 {
        self.ga[i + k * self.m]
    }
    pub fn b(&self, i: usize, k: usize) -> f64 {
        self.gb[i + k * self.m]
    }
    pub fn p(&self, i: usize, l: usize) -> f64 {
        self.gp[i + l * self.m]
    }

    /// The linearized boundary rows G_ya v(a) + G_yb v(b) + G_p v_p + G_λ τ
    /// (plus `offset`, when given) into the first n + n_p entries of `out`:
    /// the boundary conditions of the tangent, corrector and bordered
    /// problems.
    pub fn linear_rows(
        &self,
        va: &[f64],
        vb: &[f64],
        vp: &[f64],
        tau: f64,
        offset: Option<&[f64]>,
        out: &mut [f64],
    ) {
        let (n, np) = (self.n, self.np);
        for i in 0..self.m {
            let mut acc = self.gl[i] * tau + offset.map_or(0.0, |o| o[i]);
            for k in 0..n {
                acc += self.a(i, k) * va[k] + self.b(i, k) * vb[k];
            }
            for l in 0..np {
                acc += self.p(i, l) * vp[l];
            }
            out[i] = acc;
        }
    }

    /// Writes G_ya, G_yb, G_p and, as the parameter column after them,
    /// G_λ into the first n + n_p rows of an augmented boundary Jacobian.
    pub fn write_blocks(&self, jac: &mut BcJacobian<'_>) {
        let (n, np) = (self.n, self.np);
        for i in 0..self.m {
            for k in 0..n {
                jac.dya[(i, k)] = self.a(i, k);
                jac.dyb[(i, k)] = self.b(i, k);
            }
            for l in 0..np {
                jac.dp[(i, l)] = self.p(i, l);
            }
            jac.dp[(i, np)] = self.gl[i];
        }
    }
}

/// The dot product of two slices.
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Whether an augmented problem's error control counts its component
/// `component`: each of the user's n components as the user's problem
/// says, none of the accumulators appended after them. An accumulator
/// integrates a constraint of the augmentation (the hyperplane, or a
/// tangent's normalization); its error moves the solution along the
/// branch or rescales it, and never takes it off the user's problem, whose
/// own components carry the error the tolerance is about.
pub(crate) fn user_component_controlled(
    problem: &dyn BvpProblem,
    n: usize,
    component: usize,
) -> bool {
    component < n && problem.error_controlled(component)
}

/// Sizes of an augmented problem: one more component (w) and one more
/// parameter (τ, δλ or λ).
pub(crate) fn augmented_dims(d: Dims) -> Dims {
    Dims {
        n: d.n + 1,
        n_params: d.n_params + 1,
    }
}

/// Splits an augmented solution ([y, w], [p, μ]) into the user-sized
/// function (y, p) and the extra constant μ. `lambda` is stored in the
/// result. The per-mesh history is dropped from the statistics: it may hold
/// NaN, which JSON (branch files, checkpoints) cannot represent.
pub(crate) fn strip(aug: &Solution, d: Dims, lambda: Option<f64>) -> (Solution, f64) {
    let (function, extra) = strip_function(&aug.function, d);
    let mut stats = aug.stats.clone();
    stats.mesh_history.clear();
    let sol = Solution {
        scheme: aug.scheme,
        lambda: lambda.unwrap_or(extra),
        function,
        interval_errors: aug.interval_errors.clone(),
        max_error: aug.max_error,
        parameter_errors: aug
            .parameter_errors
            .get(..d.n_params)
            .map_or_else(Vec::new, <[f64]>::to_vec),
        bc_residual: aug.bc_residual,
        verified: aug.verified,
        newton_determinant: aug.newton_determinant,
        parameter_derivative: None,
        stats,
    };
    (sol, extra)
}

/// Splits an augmented function ([y, w], [p, μ]) into (y, p) and μ.
pub(crate) fn strip_function(aug: &PiecewisePolynomial, d: Dims) -> (PiecewisePolynomial, f64) {
    let na = d.n + 1;
    let take = |v: &[f64]| -> Vec<f64> {
        if v.is_empty() {
            return Vec::new();
        }
        v.chunks_exact(na)
            .flat_map(|c| c[..d.n].iter().copied())
            .collect()
    };
    let extra = aug.params.get(d.n_params).copied().unwrap_or(0.0);
    let function = PiecewisePolynomial {
        dims: d,
        mesh: aug.mesh.clone(),
        y: take(&aug.y),
        yp: take(&aug.yp),
        ypp: take(&aug.ypp),
        params: aug.params[..d.n_params.min(aug.params.len())].to_vec(),
    };
    (function, extra)
}

/// The augmented function ([y, 0], [p, μ]) of a user solution: the point
/// itself as the σ = 0 solution of the sweep problem (D.14), where w ≡ 0.
pub(crate) fn lift(sol: &Solution, extra: f64) -> Solution {
    let n = sol.function.dims.n;
    let put = |v: &[f64]| -> Vec<f64> {
        if v.is_empty() {
            return Vec::new();
        }
        v.chunks_exact(n)
            .flat_map(|c| c.iter().copied().chain(std::iter::once(0.0)))
            .collect()
    };
    let mut params = sol.function.params.clone();
    params.push(extra);
    Solution {
        scheme: sol.scheme,
        lambda: sol.lambda,
        function: PiecewisePolynomial {
            dims: augmented_dims(sol.function.dims),
            mesh: sol.function.mesh.clone(),
            y: put(&sol.function.y),
            yp: put(&sol.function.yp),
            ypp: put(&sol.function.ypp),
            params,
        },
        interval_errors: sol.interval_errors.clone(),
        max_error: sol.max_error,
        // λ's error is not known, so neither is the augmented set.
        parameter_errors: Vec::new(),
        bc_residual: sol.bc_residual,
        verified: sol.verified,
        newton_determinant: None,
        parameter_derivative: None,
        stats: sol.stats.clone(),
    }
}

#[cfg(test)]
pub(crate) mod fd {
    //! Central finite-difference checks of an augmented problem's Jacobians.
    use super::*;

    fn ode_jac_of<P: BvpProblem>(
        p: &P,
        s: f64,
        y: &[f64],
        q: &[f64],
        l: f64,
    ) -> Result<OdeJac, bvp_core::ProblemError> {
        let mut j = OdeJac::new(p.dims());
        j.eval(p, s, y, q, l)?;
        Ok(j)
    }

    /// Largest difference between the analytic Jacobians of F and G of `p`
    /// and central differences (step 1e-6), over F_y, F_p, F_λ and the four
    /// blocks of G.
    pub fn max_jacobian_error<P: BvpProblem>(
        p: &P,
        s: f64,
        y: &[f64],
        ya: &[f64],
        yb: &[f64],
        q: &[f64],
        l: f64,
    ) -> Result<f64, bvp_core::ProblemError> {
        let d = p.dims();
        let h = 1e-6;
        let mut worst: f64 = 0.0;
        let jac = ode_jac_of(p, s, y, q, l)?;
        let (mut fplus, mut fminus) = (vec![0.0; d.n], vec![0.0; d.n]);
        for k in 0..d.n + d.n_params + 1 {
            let (mut y1, mut y2, mut q1, mut q2, mut l1, mut l2) =
                (y.to_vec(), y.to_vec(), q.to_vec(), q.to_vec(), l, l);
            if k < d.n {
                y1[k] += h;
                y2[k] -= h;
            } else if k < d.n + d.n_params {
                q1[k - d.n] += h;
                q2[k - d.n] -= h;
            } else {
                l1 += h;
                l2 -= h;
            }
            p.ode(s, &y1, &q1, l1, &mut fplus)?;
            p.ode(s, &y2, &q2, l2, &mut fminus)?;
            for i in 0..d.n {
                let fdv = (fplus[i] - fminus[i]) / (2.0 * h);
                let an = if k < d.n {
                    jac.fy[i + k * d.n]
                } else if k < d.n + d.n_params {
                    jac.fp[i + (k - d.n) * d.n]
                } else {
                    jac.fl[i]
                };
                worst = worst.max((fdv - an).abs());
            }
        }
        let mut bj = BcJac::new(d);
        bj.eval(p, ya, yb, q, l)?;
        let m = d.n_bc();
        let (mut gplus, mut gminus) = (vec![0.0; m], vec![0.0; m]);
        for k in 0..2 * d.n + d.n_params + 1 {
            let (mut a1, mut a2, mut b1, mut b2) =
                (ya.to_vec(), ya.to_vec(), yb.to_vec(), yb.to_vec());
            let (mut q1, mut q2, mut l1, mut l2) = (q.to_vec(), q.to_vec(), l, l);
            if k < d.n {
                a1[k] += h;
                a2[k] -= h;
            } else if k < 2 * d.n {
                b1[k - d.n] += h;
                b2[k - d.n] -= h;
            } else if k < 2 * d.n + d.n_params {
                q1[k - 2 * d.n] += h;
                q2[k - 2 * d.n] -= h;
            } else {
                l1 += h;
                l2 -= h;
            }
            p.bc(&a1, &b1, &q1, l1, &mut gplus)?;
            p.bc(&a2, &b2, &q2, l2, &mut gminus)?;
            for i in 0..m {
                let fdv = (gplus[i] - gminus[i]) / (2.0 * h);
                let an = if k < d.n {
                    bj.a(i, k)
                } else if k < 2 * d.n {
                    bj.b(i, k - d.n)
                } else if k < 2 * d.n + d.n_params {
                    bj.p(i, k - 2 * d.n)
                } else {
                    bj.gl[i]
                };
                worst = worst.max((fdv - an).abs());
            }
        }
        Ok(worst)
    }
}
