//! The Lobatto IIIA collocation equations on a mesh, their Jacobian, and
//! the local condensation of interior stages.
//!
//! On interval k (width h, stages Y_0 = y_k, Y_1…Y_{s−2} interior,
//! Y_{s−1} = y_{k+1}) the equations are
//! R_j = Y_j − y_k − h Σ_l a_jl F(s_k + c_l h, Y_l, p, λ) = 0, j = 1…s−1.
//! The interior equations are solved for the interior stage corrections
//! locally, leaving one n-row block per interval in (y_k, y_{k+1}, p) for the
//! global structured solve.

use rayon::prelude::*;

use crate::dense::{gemm_acc, lu_factor, lu_solve, lu_solve_right};
use crate::determinant::Determinant;
use crate::error::{Evaluation, SolveError};
use crate::linear_solve::{resize_zeroed, LinearSolveError, LinearSystem};
use crate::problem::{BcJacobian, Block, BvpProblem, Dims, PointError, Points};
use crate::scheme::{Scheme, Tableau};
use crate::threading::{Gates, Pass};

/// The unknowns of the discrete problem.
#[derive(Clone, Debug, Default)]
pub(crate) struct Iterate {
    /// Nodal values, node-major (N+1)·n.
    pub y: Vec<f64>,
    /// Interior stage values, N·(s−2)·n, interval-major then stage-major.
    pub stages: Vec<f64>,
    /// Parameters p.
    pub params: Vec<f64>,
}

impl Iterate {
    pub fn zeros_like(&self) -> Self {
        Self {
            y: vec![0.0; self.y.len()],
            stages: vec![0.0; self.stages.len()],
            params: vec![0.0; self.params.len()],
        }
    }

    /// Gives every part the length of `other`'s; the values are left to be
    /// overwritten.
    pub fn fit(&mut self, other: &Iterate) {
        self.y.resize(other.y.len(), 0.0);
        self.stages.resize(other.stages.len(), 0.0);
        self.params.resize(other.params.len(), 0.0);
    }

    /// self ← base + factor · delta.
    pub fn set_combination(&mut self, base: &Iterate, factor: f64, delta: &Iterate) {
        let combine = |out: &mut [f64], a: &[f64], d: &[f64]| {
            for ((o, a), d) in out.iter_mut().zip(a).zip(d) {
                *o = a + factor * d;
            }
        };
        combine(&mut self.y, &base.y, &delta.y);
        combine(&mut self.stages, &base.stages, &delta.stages);
        combine(&mut self.params, &base.params, &delta.params);
    }
}

/// The discrete residual, laid out like [`Iterate`].
#[derive(Clone, Debug, Default)]
pub(crate) struct Residual {
    /// G, n + n_p.
    pub bc: Vec<f64>,
    /// Interior stage equations, N·(s−2)·n.
    pub interior: Vec<f64>,
    /// Node equations (j = s−1), N·n.
    pub node: Vec<f64>,
}

impl Residual {
    pub fn new(dims: Dims, intervals: usize, scheme: Scheme) -> Self {
        Self {
            bc: vec![0.0; dims.n_bc()],
            interior: vec![0.0; intervals * scheme.interior_stages() * dims.n],
            node: vec![0.0; intervals * dims.n],
        }
    }

    /// Gives every part the length of `other`'s; the values are left to be
    /// overwritten.
    pub fn fit(&mut self, other: &Residual) {
        self.bc.resize(other.bc.len(), 0.0);
        self.interior.resize(other.interior.len(), 0.0);
        self.node.resize(other.node.len(), 0.0);
    }

    pub fn bc_norm(&self) -> f64 {
        self.bc.iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    pub fn max_norm(&self) -> f64 {
        self.interior
            .iter()
            .chain(&self.node)
            .fold(self.bc_norm(), |m, v| m.max(v.abs()))
    }
}

/// Length of one point's [F_y | F_p | F_λ].
pub(crate) fn point_jacobian_len(dims: Dims) -> usize {
    dims.n * (dims.n + dims.n_params + 1)
}

/// The first non-finite value among the first `checked` entries of each
/// `len`-long chunk of `values`, in chunk order, as the error of the point
/// `s(k)` of chunk k; the chunks are scanned in pool tasks of at least
/// `min_len` (`usize::MAX`: on the calling thread).
pub(crate) fn check_chunks(
    values: &[f64],
    len: usize,
    checked: usize,
    evaluation: Evaluation,
    s: impl Fn(usize) -> f64,
    min_len: usize,
) -> Result<(), SolveError> {
    let bad = |chunk: &[f64]| !all_finite(&chunk[..checked]);
    // On the calling thread without rayon's adaptors, whose cost per chunk
    // is not small beside a few values.
    let first = if min_len == usize::MAX {
        values.chunks(len.max(1)).position(bad)
    } else {
        values
            .par_chunks(len.max(1))
            .with_min_len(min_len)
            .position_first(bad)
    };
    match first {
        Some(k) => Err(SolveError::NonFinite {
            evaluation,
            s: s(k),
            component: values[k * len..k * len + checked]
                .iter()
                .position(|v| !v.is_finite())
                .unwrap_or_default(),
        }),
        None => Ok(()),
    }
}

/// Whether every value is finite. The values almost always are, and a
/// scan without an early exit vectorizes.
fn all_finite(values: &[f64]) -> bool {
    values.iter().fold(true, |ok, v| ok & v.is_finite())
}

fn check_finite(values: &[f64], evaluation: Evaluation, s: f64) -> Result<(), SolveError> {
    let len = values.len().max(1);
    check_chunks(values, len, values.len(), evaluation, |_| s, usize::MAX)
}

/// A batched evaluation's error as the solver's, at its point of `s` (the
/// first point when the problem did not say which).
pub(crate) fn point_error(evaluation: Evaluation, s: &[f64], e: PointError) -> SolveError {
    SolveError::Problem {
        evaluation,
        s: s[e.point.unwrap_or(0).min(s.len().saturating_sub(1))],
        source: e.source,
    }
}

/// Newton's corrections and trial point, kept with the workspace so that a
/// solve on a mesh of a size seen before allocates none of them.
#[derive(Default)]
pub(crate) struct NewtonBuffers {
    pub dx: Iterate,
    pub dx_bar: Iterate,
    pub trial: Iterate,
    pub work: Iterate,
    pub trial_res: Residual,
}

impl NewtonBuffers {
    /// Sizes every buffer like `x` and `res`.
    pub fn fit(&mut self, x: &Iterate, res: &Residual) {
        for it in [
            &mut self.dx,
            &mut self.dx_bar,
            &mut self.trial,
            &mut self.work,
        ] {
            it.fit(x);
        }
        self.trial_res.fit(res);
    }
}

/// Mesh, scheme and all per-point and per-interval buffers.
pub(crate) struct Collocation {
    pub scheme: Scheme,
    tab: Tableau,
    pub dims: Dims,
    pub mesh: Vec<f64>,
    /// The collocation points: the N + 1 nodes, then the interior stages
    /// (interval-major, then stage), as one batch.
    pub point_s: Vec<f64>,
    /// The iterate at the collocation points, point-major (gathered from
    /// the [`Iterate`] by each pass).
    pub point_y: Vec<f64>,
    /// F at the collocation points, point-major (filled by `residual`).
    pub point_f: Vec<f64>,
    /// [F_y | F_p | F_λ] at the collocation points, column-major
    /// n × (n + n_p + 1) per point.
    point_jac: Vec<f64>,
    /// The error indicators' quadrature points (the scheme's
    /// [`Scheme::solution_defect_quadrature`] on every interval), the
    /// interpolant's values and slopes there, and F there.
    pub quad_s: Vec<f64>,
    pub quad_y: Vec<f64>,
    pub quad_slope: Vec<f64>,
    pub quad_f: Vec<f64>,
    /// Per interval: LU of the interior block D, its pivots, Z = E D⁻¹ for
    /// the node row's interior coupling E, and the interior rows' coupling
    /// K_int to the nodes and parameters.
    d_lu: Vec<f64>,
    d_piv: Vec<usize>,
    e: Vec<f64>,
    w: Vec<f64>,
    /// Per interval the node and parameter corrections it couples to.
    z: Vec<f64>,
    bc_block: Vec<f64>,
    /// G_λ, which the solver does not use (λ is fixed).
    dlambda: Vec<f64>,
    rhs: Vec<f64>,
    pub system: LinearSystem,
    /// Newton's own buffers ([`crate::newton`] takes them for a solve).
    pub newton_buffers: NewtonBuffers,
    /// Largest number of intervals the buffers have been sized for.
    capacity: usize,
    /// Which passes run on the thread pool.
    pub gates: Gates,
}

impl Collocation {
    pub fn new(
        dims: Dims,
        scheme: Scheme,
        mesh: Vec<f64>,
        gates: Gates,
    ) -> Result<Self, SolveError> {
        let (n, np) = (dims.n, dims.n_params);
        let big_n = mesh.len() - 1;
        let width = 2 * n + np;
        let system = LinearSystem::new(dims, big_n).map_err(|e| linear_error(e, big_n))?;
        let mut colloc = Self {
            scheme,
            tab: scheme.tableau(),
            dims,
            point_s: Vec::new(),
            point_y: Vec::new(),
            point_f: Vec::new(),
            point_jac: Vec::new(),
            quad_s: Vec::new(),
            quad_y: Vec::new(),
            quad_slope: Vec::new(),
            quad_f: Vec::new(),
            d_lu: Vec::new(),
            d_piv: Vec::new(),
            e: Vec::new(),
            w: Vec::new(),
            z: Vec::new(),
            bc_block: vec![0.0; dims.n_bc() * width],
            dlambda: vec![0.0; dims.n_bc()],
            rhs: Vec::new(),
            system,
            newton_buffers: NewtonBuffers::default(),
            mesh: Vec::new(),
            capacity: 0,
            gates,
        };
        colloc.resize(&mesh)?;
        Ok(colloc)
    }

    /// Re-dimensions every per-point and per-interval buffer for `mesh`,
    /// keeping the allocations: a workspace built for N intervals serves
    /// any mesh of at most N without allocating.
    pub fn resize(&mut self, mesh: &[f64]) -> Result<(), SolveError> {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let big_n = mesh.len() - 1;
        let m = self.scheme.interior_stages();
        let mn = m * n;
        let width = 2 * n + np;
        let points = big_n + 1 + big_n * m;
        let quad = big_n * self.scheme.solution_defect_quadrature().0.len();
        self.system
            .resize(big_n)
            .map_err(|e| linear_error(e, big_n))?;
        self.mesh.clear();
        self.mesh.extend_from_slice(mesh);
        self.point_s.clear();
        self.point_s.extend_from_slice(mesh);
        for k in 0..big_n {
            for j in 1..=m {
                self.point_s.push(stage_point(mesh, &self.tab, k, j));
            }
        }
        for (v, len) in [
            (&mut self.point_y, points * n),
            (&mut self.point_f, points * n),
            (&mut self.point_jac, points * point_jacobian_len(self.dims)),
            (&mut self.quad_s, quad),
            (&mut self.quad_y, quad * n),
            (&mut self.quad_slope, quad * n),
            (&mut self.quad_f, quad * n),
            (&mut self.d_lu, big_n * mn * mn),
            (&mut self.e, big_n * n * mn),
            (&mut self.w, big_n * mn * width),
            (&mut self.z, big_n * width),
        ] {
            resize_zeroed(v, Some(len), "collocation buffers")
                .map_err(|e| linear_error(e, big_n))?;
        }
        resize_zeroed(&mut self.d_piv, Some(big_n * mn), "stage pivots")
            .map_err(|e| linear_error(e, big_n))?;
        resize_zeroed(&mut self.rhs, Some(self.system.size()), "right-hand side")
            .map_err(|e| linear_error(e, big_n))?;
        self.capacity = self.capacity.max(big_n);
        Ok(())
    }

    /// The largest number of intervals this workspace has held.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    pub fn intervals(&self) -> usize {
        self.mesh.len() - 1
    }

    fn stage_value<'a>(&self, it: &'a Iterate, k: usize, j: usize) -> &'a [f64] {
        let n = self.dims.n;
        let s = self.tab.stages();
        if j == 0 {
            &it.y[k * n..(k + 1) * n]
        } else if j == s - 1 {
            &it.y[(k + 1) * n..(k + 2) * n]
        } else {
            let m = s - 2;
            let o = (k * m + j - 1) * n;
            &it.stages[o..o + n]
        }
    }

    fn stage_f_of(&self, k: usize, j: usize) -> &[f64] {
        let n = self.dims.n;
        let s = self.tab.stages();
        let node = if j == 0 {
            k
        } else if j == s - 1 {
            k + 1
        } else {
            self.mesh.len() + k * (s - 2) + j - 1
        };
        &self.point_f[node * n..(node + 1) * n]
    }

    /// F at the nodes, node-major (valid after `residual`).
    pub fn node_f(&self) -> &[f64] {
        &self.point_f[..self.mesh.len() * self.dims.n]
    }

    /// Copies the iterate's nodes (and interior stages unless `nodes_only`)
    /// into the batch of collocation points; returns the number of points.
    fn gather(&mut self, it: &Iterate, nodes_only: bool) -> usize {
        let nodes = it.y.len();
        self.point_y[..nodes].copy_from_slice(&it.y);
        if nodes_only {
            return self.mesh.len();
        }
        self.point_y[nodes..].copy_from_slice(&it.stages);
        self.point_s.len()
    }

    /// Evaluates F at every collocation point and the discrete residual.
    pub fn residual(
        &mut self,
        problem: &dyn BvpProblem,
        it: &Iterate,
        lambda: f64,
        res: &mut Residual,
    ) -> Result<(), SolveError> {
        let (n, big_n) = (self.dims.n, self.intervals());
        let s = self.tab.stages();
        let m = s - 2;
        self.point_values(problem, it, lambda, false)?;
        for k in 0..big_n {
            let h = self.mesh[k + 1] - self.mesh[k];
            let yk = &it.y[k * n..(k + 1) * n];
            for j in 1..s {
                let yj = self.stage_value(it, k, j);
                let out = if j == s - 1 {
                    &mut res.node[k * n..(k + 1) * n]
                } else {
                    let o = (k * m + j - 1) * n;
                    &mut res.interior[o..o + n]
                };
                for i in 0..n {
                    out[i] = yj[i] - yk[i];
                }
                for l in 0..s {
                    let coef = h * self.tab.a(j, l);
                    if coef != 0.0 {
                        let fl = self.stage_f_of(k, l);
                        for i in 0..n {
                            out[i] -= coef * fl[i];
                        }
                    }
                }
            }
        }
        self.boundary_residual(problem, it, lambda, res)
    }

    /// F at the nodes and the boundary residual: what the solution of a
    /// converged iterate needs (its slopes at the nodes, the boundary
    /// check), without F at the interior stages. The collocation parts of
    /// `res` are set to NaN, since they would not be those of `it`.
    pub fn node_residual(
        &mut self,
        problem: &dyn BvpProblem,
        it: &Iterate,
        lambda: f64,
        res: &mut Residual,
    ) -> Result<(), SolveError> {
        self.point_values(problem, it, lambda, true)?;
        res.node.fill(f64::NAN);
        res.interior.fill(f64::NAN);
        self.boundary_residual(problem, it, lambda, res)
    }

    /// F at the collocation points (the nodes only when `nodes_only`) into
    /// `point_f`, in one batch, every value checked to be finite.
    fn point_values(
        &mut self,
        problem: &dyn BvpProblem,
        it: &Iterate,
        lambda: f64,
        nodes_only: bool,
    ) -> Result<(), SolveError> {
        let n = self.dims.n;
        let count = self.gather(it, nodes_only);
        let (point_s, point_y) = (&self.point_s[..count], &self.point_y[..count * n]);
        let point_f = &mut self.point_f[..count * n];
        point_f.fill(f64::NAN);
        let failed = self.gates.run(Pass::Residual, |min_len| {
            let points = Points::with_min_len(point_s, point_y, n, min_len);
            problem.ode_batch(points, &it.params, lambda, point_f).err()
        });
        if let Some(e) = failed {
            return Err(point_error(Evaluation::Ode, point_s, e));
        }
        check_chunks(point_f, n, n, Evaluation::Ode, |k| point_s[k], usize::MAX)
    }

    /// G(y(a), y(b), p, λ) into `res.bc`.
    fn boundary_residual(
        &self,
        problem: &dyn BvpProblem,
        it: &Iterate,
        lambda: f64,
        res: &mut Residual,
    ) -> Result<(), SolveError> {
        let n = self.dims.n;
        let last = self.intervals() * n;
        res.bc.fill(f64::NAN);
        problem
            .bc(
                &it.y[..n],
                &it.y[last..last + n],
                &it.params,
                lambda,
                &mut res.bc,
            )
            .map_err(|source| SolveError::Problem {
                evaluation: Evaluation::Bc,
                s: self.mesh[0],
                source,
            })?;
        check_finite(&res.bc, Evaluation::Bc, self.mesh[0])
    }

    /// Evaluates F_y and F_p at every collocation point (F at the nodes
    /// must be current); only nodes when `nodes_only`.
    pub fn point_jacobians(
        &mut self,
        problem: &dyn BvpProblem,
        it: &Iterate,
        lambda: f64,
        nodes_only: bool,
    ) -> Result<(), SolveError> {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let len = point_jacobian_len(self.dims);
        let count = self.gather(it, nodes_only);
        let jac = &mut self.point_jac[..count * len];
        let (point_s, point_y) = (&self.point_s[..count], &self.point_y[..count * n]);
        self.gates.run(Pass::Jacobians, |min_len| {
            jac.par_chunks_mut(len)
                .with_min_len(min_len)
                .for_each(|chunk| chunk.fill(0.0));
            let points = Points::with_min_len(point_s, point_y, n, min_len);
            problem
                .ode_jacobian_batch(points, &it.params, lambda, jac)
                .map_err(|e| point_error(Evaluation::OdeJacobian, point_s, e))?;
            check_chunks(
                jac,
                len,
                n * (n + np),
                Evaluation::OdeJacobian,
                |k| point_s[k],
                min_len,
            )
        })
    }

    /// F_s at the nodes with the iterate's values (valid after
    /// `point_jacobians` or `residual`) into `out`, one batch on the pool
    /// when the Jacobians pass is threaded (a difference quotient of F is
    /// as costly as they are).
    pub fn node_ds(
        &mut self,
        problem: &dyn BvpProblem,
        params: &[f64],
        lambda: f64,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        let (nodes, n) = (self.mesh.len(), self.dims.n);
        let (s, y) = (&self.point_s[..nodes], &self.point_y[..nodes * n]);
        self.gates.run(Pass::Jacobians, |min_len| {
            problem.ode_ds_batch(Points::with_min_len(s, y, n, min_len), params, lambda, out)
        })
    }

    /// F_y at node k (valid after `point_jacobians`).
    pub fn node_jacobian(&self, k: usize) -> &[f64] {
        let n = self.dims.n;
        let len = point_jacobian_len(self.dims);
        &self.point_jac[k * len..k * len + n * n]
    }

    /// Evaluates the Jacobian at every collocation point and condenses
    /// every interval into its block row [A_k | B_k | C_k] of the global
    /// Newton matrix.
    pub fn condense_intervals(
        &mut self,
        problem: &dyn BvpProblem,
        it: &Iterate,
        lambda: f64,
    ) -> Result<(), SolveError> {
        self.point_jacobians(problem, it, lambda, false)?;
        let (n, np, big_n) = (self.dims.n, self.dims.n_params, self.intervals());
        let width = 2 * n + np;
        let mn = self.scheme.interior_stages() * n;
        let mesh = &self.mesh;
        let jacs = StageJacobians::new(self.dims, &self.tab, &self.point_jac, self.mesh.len());
        let (d_lu, d_piv, e, w) = (&mut self.d_lu, &mut self.d_piv, &mut self.e, &mut self.w);
        let blocks = self.system.interval_blocks_mut();
        let singular = self.gates.run(Pass::Condensation, |min_len| {
            d_lu.par_chunks_mut(mn * mn)
                .zip(d_piv.par_chunks_mut(mn))
                .zip(e.par_chunks_mut(n * mn))
                .zip(w.par_chunks_mut(mn * width))
                .zip(blocks.par_chunks_mut(n * width))
                .with_min_len(min_len)
                .enumerate()
                .filter_map(|(k, ((((dmat, piv), emat), kint), block))| {
                    let h = mesh[k + 1] - mesh[k];
                    condense(&jacs, k, h, dmat, piv, emat, kint, block)
                        .err()
                        .map(|col| (k, col))
                })
                .min_by_key(|&(k, _)| k)
        });
        match singular {
            Some((k, col)) => Err(SolveError::SingularJacobian {
                intervals: big_n,
                detail: format!(
                    "interior stage block of interval {k} (s = {}) singular at column {col}",
                    self.mesh[k]
                ),
                last: None,
            }),
            None => Ok(()),
        }
    }

    /// Evaluates the Jacobian, condenses every interval and factorizes the
    /// global Newton matrix.
    pub fn linearize(
        &mut self,
        problem: &dyn BvpProblem,
        it: &Iterate,
        lambda: f64,
    ) -> Result<(), SolveError> {
        self.condense_intervals(problem, it, lambda)?;
        let (n, np, big_n) = (self.dims.n, self.dims.n_params, self.intervals());
        let nbc = n + np;
        self.bc_block.fill(0.0);
        self.dlambda.fill(0.0);
        let last = big_n * n;
        let (ga, rest) = self.bc_block.split_at_mut(n * nbc);
        let (gb, gp) = rest.split_at_mut(n * nbc);
        problem
            .bc_jacobian(
                &it.y[..n],
                &it.y[last..last + n],
                &it.params,
                lambda,
                BcJacobian {
                    dya: Block::new(ga, nbc, n),
                    dyb: Block::new(gb, nbc, n),
                    dp: Block::new(gp, nbc, np),
                    dlambda: &mut self.dlambda[..nbc],
                },
            )
            .map_err(|source| SolveError::Problem {
                evaluation: Evaluation::BcJacobian,
                s: self.mesh[0],
                source,
            })?;
        check_finite(&self.bc_block, Evaluation::BcJacobian, self.mesh[0])?;
        self.system.set_bc_block(&self.bc_block);
        self.system
            .factorize()
            .map_err(|e| match linear_error(e, big_n) {
                SolveError::SingularJacobian {
                    intervals,
                    detail,
                    last,
                } => SolveError::SingularJacobian {
                    intervals,
                    detail: detail + &stationary_conditions_hint(&self.bc_block, nbc),
                    last,
                },
                other => other,
            })
    }

    /// ∂x/∂λ of the discrete solution: one solve with the last
    /// factorization, J δ = −∂R/∂λ, whose right-hand side comes from the
    /// F_λ and G_λ of the last Jacobian. Under Jacobian reuse both belong
    /// to an iterate a few contractions before the final one, which moves
    /// the derivative by about as much as those last corrections moved the
    /// solution.
    pub fn lambda_derivative(&mut self, it: &Iterate) -> Result<Iterate, SolveError> {
        let (n, np, big_n) = (self.dims.n, self.dims.n_params, self.intervals());
        let s = self.tab.stages();
        let m = s - 2;
        let len = point_jacobian_len(self.dims);
        let mut rhs = Residual::new(self.dims, big_n, self.scheme);
        rhs.bc.copy_from_slice(&self.dlambda[..n + np]);
        let jacs = StageJacobians::new(self.dims, &self.tab, &self.point_jac, self.mesh.len());
        for k in 0..big_n {
            let h = self.mesh[k + 1] - self.mesh[k];
            for j in 1..s {
                let out = if j == s - 1 {
                    &mut rhs.node[k * n..(k + 1) * n]
                } else {
                    let o = (k * m + j - 1) * n;
                    &mut rhs.interior[o..o + n]
                };
                for l in 0..s {
                    let coef = h * self.tab.a(j, l);
                    if coef != 0.0 {
                        let fl = &jacs.chunk(k, l)[len - n..];
                        for i in 0..n {
                            out[i] -= coef * fl[i];
                        }
                    }
                }
            }
        }
        let mut delta = it.zeros_like();
        self.solve(&rhs, &mut delta)?;
        Ok(delta)
    }

    /// d/ds of ∂y/∂λ at node k: F_y ∂y/∂λ + F_p ∂p/∂λ + F_λ, with the
    /// node's last Jacobian.
    pub fn lambda_derivative_slope(&self, k: usize, dy: &[f64], dp: &[f64], out: &mut [f64]) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let len = point_jacobian_len(self.dims);
        let jac = &self.point_jac[k * len..(k + 1) * len];
        out.copy_from_slice(&jac[n * (n + np)..]);
        for c in 0..n {
            for i in 0..n {
                out[i] += jac[c * n + i] * dy[c];
            }
        }
        for c in 0..np {
            for i in 0..n {
                out[i] += jac[n * n + c * n + i] * dp[c];
            }
        }
    }

    /// The determinant of the uncondensed collocation matrix last
    /// factorized: the condensed matrix's times every interval's interior
    /// block D's. Each D is I + O(h), so its sign is +1 on any mesh that
    /// resolves the problem; it is multiplied in all the same, since a coarse
    /// mesh need not.
    pub fn determinant(&self) -> Option<Determinant> {
        let mn = self.scheme.interior_stages() * self.dims.n;
        let mut det = self.system.determinant()?;
        for (lu, piv) in self
            .d_lu
            .chunks_exact(mn * mn)
            .zip(self.d_piv.chunks_exact(mn))
            .take(self.intervals())
        {
            det.times_lu(lu, mn, piv);
        }
        Some(det)
    }

    /// Solves J δ = −R with the current factorization, recovering the
    /// interior stage corrections.
    pub fn solve(&mut self, res: &Residual, delta: &mut Iterate) -> Result<(), SolveError> {
        let (n, np, big_n) = (self.dims.n, self.dims.n_params, self.intervals());
        let nbc = n + np;
        let width = 2 * n + np;
        let mn = self.scheme.interior_stages() * n;
        for (r, g) in self.rhs[..nbc].iter_mut().zip(&res.bc) {
            *r = -g;
        }
        let (d_lu, d_piv, e, w) = (&self.d_lu, &self.d_piv, &self.e, &self.w);
        let z = &mut self.z;
        let node_rhs = &mut self.rhs[nbc..nbc + big_n * n];
        // Node rows: −R_node + Z R_int.
        self.gates.run(Pass::StageCorrection, |min_len| {
            node_rhs
                .par_chunks_mut(n)
                .with_min_len(min_len)
                .enumerate()
                .for_each(|(k, out)| {
                    for (o, r) in out.iter_mut().zip(&res.node[k * n..(k + 1) * n]) {
                        *o = -r;
                    }
                    let rint = &res.interior[k * mn..(k + 1) * mn];
                    gemm_acc(out, n, 1, &e[k * n * mn..(k + 1) * n * mn], mn, rint, 1.0);
                });
        });
        self.system
            .solve_in_place(&mut self.rhs)
            .map_err(|e| linear_error(e, big_n))?;
        delta.y.copy_from_slice(&self.rhs[..n * (big_n + 1)]);
        delta.params.copy_from_slice(&self.rhs[n * (big_n + 1)..]);
        let (dy, dp) = (&delta.y, &delta.params);
        // Interior stages: D⁻¹ (−R_int − K_int z).
        self.gates.run(Pass::StageCorrection, |min_len| {
            delta
                .stages
                .par_chunks_mut(mn)
                .zip(z.par_chunks_mut(width))
                .with_min_len(min_len)
                .enumerate()
                .for_each(|(k, (out, zk))| {
                    zk[..2 * n].copy_from_slice(&dy[k * n..(k + 2) * n]);
                    zk[2 * n..].copy_from_slice(dp);
                    for (o, r) in out.iter_mut().zip(&res.interior[k * mn..(k + 1) * mn]) {
                        *o = -r;
                    }
                    gemm_acc(
                        out,
                        mn,
                        1,
                        &w[k * mn * width..(k + 1) * mn * width],
                        width,
                        zk,
                        -1.0,
                    );
                    lu_solve(
                        &d_lu[k * mn * mn..(k + 1) * mn * mn],
                        mn,
                        &d_piv[k * mn..(k + 1) * mn],
                        out,
                    );
                });
        });
        Ok(())
    }
}

/// s of stage j (0…s−1) of interval k of `mesh`.
fn stage_point(mesh: &[f64], tab: &Tableau, k: usize, j: usize) -> f64 {
    let h = mesh[k + 1] - mesh[k];
    if j == tab.stages() - 1 {
        mesh[k + 1]
    } else {
        mesh[k] + tab.c[j] * h
    }
}

/// Read access to the point Jacobians by (interval, stage).
struct StageJacobians<'a> {
    dims: Dims,
    tab: &'a Tableau,
    node_jac: &'a [f64],
    stage_jac: &'a [f64],
}

impl<'a> StageJacobians<'a> {
    /// The point Jacobians `point_jac` of a mesh of `nodes` nodes.
    fn new(dims: Dims, tab: &'a Tableau, point_jac: &'a [f64], nodes: usize) -> Self {
        let (node_jac, stage_jac) = point_jac.split_at(nodes * point_jacobian_len(dims));
        Self {
            dims,
            tab,
            node_jac,
            stage_jac,
        }
    }

    /// [F_y | F_p | F_λ] at stage j of interval k.
    fn chunk(&self, k: usize, j: usize) -> &[f64] {
        let len = point_jacobian_len(self.dims);
        let s = self.tab.stages();
        let (buf, idx) = if j == 0 {
            (self.node_jac, k)
        } else if j == s - 1 {
            (self.node_jac, k + 1)
        } else {
            (self.stage_jac, k * (s - 2) + j - 1)
        };
        &buf[idx * len..(idx + 1) * len]
    }

    /// (F_y, F_p) at stage j of interval k.
    fn of(&self, k: usize, j: usize) -> (&[f64], &[f64]) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let jac = self.chunk(k, j);
        (&jac[..n * n], &jac[n * n..n * (n + np)])
    }
}

/// Condenses interval k of width h: assembles the interior block D (into
/// `dmat`, then factorized in place with pivots `piv`), the node row's
/// interior coupling E (`emat`, n×mn, then overwritten by Z = E D⁻¹),
/// the interior rows' coupling K_int (`kint`) and the
/// interval's block of the global matrix (`block`), B − Z K_int. Z costs a
/// triangular pair per node row, where D⁻¹ K_int would cost one per
/// column of K_int, 2n + n_p of them. The error is D's singular column.
#[allow(clippy::too_many_arguments)]
fn condense(
    jacs: &StageJacobians<'_>,
    k: usize,
    h: f64,
    dmat: &mut [f64],
    piv: &mut [usize],
    emat: &mut [f64],
    kint: &mut [f64],
    block: &mut [f64],
) -> Result<(), usize> {
    let (n, np) = (jacs.dims.n, jacs.dims.n_params);
    let s = jacs.tab.stages();
    let mn = (s - 2) * n;
    let width = 2 * n + np;
    kint[2 * n * mn..].fill(0.0);
    block[2 * n * n..].fill(0.0);
    // Rows j = 1..s−1; row block r = j − 1 of the interior part, or the node block.
    for j in 1..s {
        let interior = j < s - 1;
        for l in 0..s {
            let coef = -h * jacs.tab.a(j, l);
            let (fy, fp) = jacs.of(k, l);
            // Where the n × n block of Y_l's column goes: the ends' columns
            // into K (interior rows) or the node block, the interior
            // stages' into D or E. These blocks tile D, E and the first 2n
            // columns of K and of the node block, one term per entry, so
            // they are written whole; F_p's columns sum a term of every
            // stage and are zeroed first.
            let (dest, rows, row0, col0) = match (interior, l) {
                (true, 0) => (&mut *kint, mn, (j - 1) * n, 0),
                (true, l) if l == s - 1 => (&mut *kint, mn, (j - 1) * n, n),
                (true, l) => (&mut *dmat, mn, (j - 1) * n, (l - 1) * n),
                (false, 0) => (&mut *block, n, 0, 0),
                (false, l) if l == s - 1 => (&mut *block, n, 0, n),
                (false, l) => (&mut *emat, n, 0, (l - 1) * n),
            };
            scaled_columns_into(dest, rows, col0 * rows + row0, coef, fy, n, false);
            let (dest, rows, row0) = if interior {
                (&mut *kint, mn, (j - 1) * n)
            } else {
                (&mut *block, n, 0)
            };
            let fp = &fp[..np * n];
            scaled_columns_into(dest, rows, 2 * n * rows + row0, coef, fp, n, true);
        }
        // The identity terms of Y_j − y_k.
        for i in 0..n {
            if interior {
                let row = (j - 1) * n + i;
                dmat[row * mn + row] += 1.0;
                kint[i * mn + row] -= 1.0;
            } else {
                block[(n + i) * n + i] += 1.0;
                block[i * n + i] -= 1.0;
            }
        }
    }
    lu_factor(dmat, mn, piv)?;
    lu_solve_right(dmat, mn, piv, emat, n);
    gemm_acc(block, n, width, emat, mn, kint, -1.0);
    Ok(())
}

/// dest[row0 + i, col0 + c] = base + coef · src[i, c] for the column-major
/// `n`-row block `src`, in `dest` column-major with `rows` rows from
/// `offset` = col0 · rows + row0 on. `base` is the entry itself when
/// `accumulate`, else 0, which keeps the value of a sum into a zeroed
/// matrix (0 + (−0) = +0).
#[inline]
fn scaled_columns_into(
    dest: &mut [f64],
    rows: usize,
    offset: usize,
    coef: f64,
    src: &[f64],
    n: usize,
    accumulate: bool,
) {
    for (c, column) in src.chunks_exact(n).enumerate() {
        let start = offset + c * rows;
        for (d, v) in dest[start..start + n].iter_mut().zip(column) {
            let base = if accumulate { *d } else { 0.0 };
            *d = base + coef * v;
        }
    }
}

/// Names the boundary conditions whose rows of ∂G/∂(y(a), y(b), p) are zero
/// (`bc_block` column-major with `rows` rows), which alone make the Newton
/// matrix singular: the iterate makes them stationary, as zero costates do
/// to a free time's transversality condition. Empty when there are none.
fn stationary_conditions_hint(bc_block: &[f64], rows: usize) -> String {
    let zero: Vec<usize> = (0..rows)
        .filter(|&i| bc_block.iter().skip(i).step_by(rows).all(|&v| v == 0.0))
        .collect();
    if zero.is_empty() {
        return String::new();
    }
    format!(
        "; boundary conditions {zero:?} (rows of G) have zero derivatives with respect to y(a), y(b) and p at this iterate, so no Newton step can change them: the initial guess makes them stationary and needs changing (zero costates or multipliers often do this)"
    )
}

pub(crate) fn linear_error(e: LinearSolveError, intervals: usize) -> SolveError {
    match e {
        LinearSolveError::Singular(detail) => SolveError::SingularJacobian {
            intervals,
            detail,
            last: None,
        },
        LinearSolveError::Internal(detail) => SolveError::LinearAlgebra { intervals, detail },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closures::from_closures;
    use crate::threading::Threading;

    /// The nodes' F and the boundary residual of `node_residual` are the
    /// full residual's, bit for bit, and the collocation parts it does not
    /// compute are NaN rather than stale.
    #[test]
    fn the_node_residual_is_the_residual_at_the_nodes() {
        let dims = Dims { n: 2, n_params: 0 };
        let problem = from_closures(
            dims,
            (0.0, 1.0),
            |s: f64, y: &[f64], _p: &[f64], l: f64, f: &mut [f64]| {
                f[0] = y[1];
                f[1] = -l * y[0].exp() + s;
            },
            |ya: &[f64], yb: &[f64], _p: &[f64], _l: f64, g: &mut [f64]| {
                g[0] = ya[0] - 0.1;
                g[1] = yb[0] + 0.2;
            },
        );
        for scheme in [Scheme::Order4, Scheme::Order6] {
            let mesh = vec![0.0, 0.3, 0.5, 1.0];
            let mut colloc = Collocation::new(
                dims,
                scheme,
                mesh.clone(),
                Gates::new(Threading::Sequential),
            )
            .expect("a workspace");
            let value = |k: usize| 0.1 + 0.05 * k as f64;
            let it = Iterate {
                y: (0..2 * mesh.len()).map(value).collect(),
                stages: (0..2 * 3 * scheme.interior_stages())
                    .map(|k| value(k + 7))
                    .collect(),
                params: vec![],
            };
            let mut full = Residual::new(dims, 3, scheme);
            colloc
                .residual(&problem, &it, 1.5, &mut full)
                .expect("the residual");
            let node_f = colloc.node_f().to_vec();
            colloc.point_f.fill(0.0);
            let mut nodes = Residual::new(dims, 3, scheme);
            colloc
                .node_residual(&problem, &it, 1.5, &mut nodes)
                .expect("the node residual");
            assert_eq!(colloc.node_f(), &node_f[..]);
            assert_eq!(nodes.bc, full.bc);
            assert!(nodes.node.iter().chain(&nodes.interior).all(|v| v.is_nan()));
        }
    }

    /// The first non-finite checked entry, in chunk order, gives its chunk's
    /// point and its component; entries past `checked` are not looked at,
    /// on the calling thread or in pool tasks.
    #[test]
    fn the_first_non_finite_entry_is_reported_with_its_point() {
        let mut values = vec![1.0; 12];
        values[3] = f64::NAN;
        values[4 + 2] = f64::INFINITY;
        values[8] = f64::NAN;
        let at = |k: usize| 0.5 * k as f64;
        for min_len in [usize::MAX, 1] {
            match check_chunks(&values, 4, 3, Evaluation::Ode, at, min_len) {
                Err(SolveError::NonFinite {
                    evaluation: Evaluation::Ode,
                    s,
                    component: 2,
                }) => assert_eq!(s, 0.5),
                other => panic!("expected chunk 1's component 2, got {other:?}"),
            }
        }
        values[4 + 2] = 1.0;
        match check_chunks(&values, 4, 3, Evaluation::Ode, at, 1) {
            Err(SolveError::NonFinite { s, component, .. }) => {
                assert_eq!((s, component), (1.0, 0));
            }
            other => panic!("expected chunk 2's component 0, got {other:?}"),
        }
        values[8] = 0.0;
        assert!(check_chunks(&values, 4, 3, Evaluation::Ode, at, usize::MAX).is_ok());
    }
}
