//! The branch-point test function: a bordered linear BVP whose scalar
//! unknown g vanishes exactly where the bordered Newton matrix of a step,
//! M = [H_x; tᵀ], is singular, and whose solution there is M's null
//! function.
//!
//! The sign of det M (computed with every tangent) tells that a step
//! crossed a branch point; it cannot locate one, since its magnitude
//! scales with the mesh. With fixed border functions c (and b = c),
//!
//! ```text
//! [ M   b ] [z]   [0]
//! [ cᵀ  0 ] [g] = [1]
//! ```
//!
//! is regular near a simple branch point, and by Cramer's rule
//! g = −det M / det[M b; cᵀ 0]: g is smooth along the branch and changes
//! sign where det M does, but not at turning points, where M is regular
//! (Govaerts, "Numerical methods for bifurcations of dynamical equilibria",
//! §3.4). As a BVP, z = (v, v_p, τ) with
//!
//! ```text
//! v'   = F_y v + F_p v_p + F_λ τ + g c(s)
//! w_t' = t·v + t_p·v_p,      w_c' = c·v
//! G_ya v(a) + G_yb v(b) + G_p v_p + G_λ τ = 0
//! w_t(a) = w_c(a) = 0,   w_t(b) + t_τ τ = 0,   w_c(b) = 1
//! ```
//!
//! solved with mesh adaptation, so that g is a property of the linearized
//! BVP to the solver's tolerance and not of one mesh: on a trivial branch
//! (y = 0 is exact on any mesh) the null function sin(ks) still is resolved.

use bvp_core::{
    BcJacobian, BvpFunctions, BvpProblem, Dims, Evaluated, Evaluation, InitialGuess, Linearity,
    OdeJacobian, PiecewisePolynomial, PointError, Points, Solution, SolveError, Solver,
};

use crate::augment::{dot, jacobian_blocks, user_component_controlled, Batch, BcJac, OdeJac};
use crate::scratch::Pool;
use crate::tangent::Tangent;

/// The border function c(s) (and b = c): smooth, without symmetry about
/// the interval's midpoint (null functions of symmetric problems are even
/// or odd about it), and different in every component, so that generic
/// null functions are not orthogonal to it.
fn border(xi: f64, component: usize) -> f64 {
    (1.3 + 2.1 * xi + 0.8 * component as f64).cos() * (-0.4 * xi).exp()
}

#[derive(Clone, Default)]
struct Scratch {
    y: Vec<f64>,
    t: Vec<f64>,
    jac: OdeJac,
}

/// The bordered problem at a point (y, p, λ) with hyperplane normal `t`:
/// unknowns [v, w_t, w_c], constants [v_p, τ, g]. Linear.
struct BorderedProblem<'a> {
    problem: &'a dyn BvpProblem,
    point: &'a Solution,
    normal: &'a Tangent,
    dims: Dims,
    interval: (f64, f64),
    g: BcJac,
    scratch: Pool<Scratch>,
    batch: Pool<Batch>,
}

impl<'a> BorderedProblem<'a> {
    fn new(
        problem: &'a dyn BvpProblem,
        point: &'a Solution,
        normal: &'a Tangent,
    ) -> Result<Self, SolveError> {
        let dims = problem.dims();
        let last = point.function.mesh.len() - 1;
        let mut g = BcJac::new(dims);
        g.eval(
            problem,
            point.node(0),
            point.node(last),
            &point.function.params,
            point.lambda,
        )
        .map_err(|source| SolveError::Problem {
            evaluation: Evaluation::BcJacobian,
            s: point.function.mesh[0],
            source,
        })?;
        Ok(Self {
            problem,
            point,
            normal,
            dims,
            interval: problem.interval(),
            g,
            scratch: Pool::new(Scratch {
                y: vec![0.0; dims.n],
                t: vec![0.0; dims.n],
                jac: OdeJac::new(dims),
            }),
            batch: Pool::new(Batch::default()),
        })
    }

    fn xi(&self, s: f64) -> f64 {
        (s - self.interval.0) / (self.interval.1 - self.interval.0)
    }

    /// Evaluates the user's Jacobian at s and the normal's function part.
    fn linearize(&self, s: f64, sc: &mut Scratch) -> Evaluated {
        self.point.eval_into(s, &mut sc.y);
        self.normal.function.eval_into(s, &mut sc.t);
        sc.jac.eval(
            self.problem,
            s,
            &sc.y,
            &self.point.function.params,
            self.point.lambda,
        )
    }

    /// [`Self::linearize`] for a batch: the user's Jacobians in one
    /// batched call, then `eval` at each point with them in `sc.jac`.
    fn each_linearized(
        &self,
        points: &Points<'_>,
        out: &mut [f64],
        eval: impl Fn(f64, &[f64], &mut Scratch, &mut [f64]) + Sync,
    ) -> Result<(), PointError> {
        let batch = &mut *self.batch.take();
        batch.gather(points, self.dims.n, |_, s, out| {
            self.point.eval_into(s, out)
        })?;
        batch.eval_jacobians(
            self.problem,
            points,
            &self.point.function.params,
            self.point.lambda,
        )?;
        let batch = &*batch;
        points.for_each_indexed(out, |i, s, x, chunk| {
            let sc = &mut *self.scratch.take();
            sc.jac.load(batch.jacobians(i, self.dims));
            self.normal.function.eval_into(s, &mut sc.t);
            eval(s, x, sc, chunk);
            Ok(())
        })
    }

    /// The bordered problem's rows at s, from `sc` as [`Self::linearize`]
    /// leaves it.
    fn rows(&self, s: f64, x: &[f64], q: &[f64], sc: &Scratch, f: &mut [f64]) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let (v, vp, tau, g) = (&x[..n], &q[..np], q[np], q[np + 1]);
        let xi = self.xi(s);
        let mut wc = 0.0;
        for i in 0..n {
            let c = border(xi, i);
            f[i] = sc.jac.fl[i] * tau + g * c;
            wc += c * v[i];
        }
        sc.jac.add_product(v, vp, f);
        f[n] = dot(&sc.t, v) + dot(&self.normal.function.params, vp);
        f[n + 1] = wc;
    }

    /// The bordered problem's Jacobian at s, from `sc` as
    /// [`Self::linearize`] leaves it.
    fn fill_jacobian(&self, s: f64, sc: &Scratch, mut jac: OdeJacobian<'_>) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let xi = self.xi(s);
        sc.jac.write_into(&mut jac);
        for i in 0..n {
            let c = border(xi, i);
            jac.dp[(i, np + 1)] = c;
            jac.dy[(n, i)] = sc.t[i];
            jac.dy[(n + 1, i)] = c;
        }
        for l in 0..np {
            jac.dp[(n, l)] = self.normal.function.params[l];
        }
    }
}

impl BvpFunctions for BorderedProblem<'_> {
    fn dims(&self) -> Dims {
        Dims {
            n: self.dims.n + 2,
            n_params: self.dims.n_params + 2,
        }
    }
    fn error_controlled(&self, component: usize) -> bool {
        user_component_controlled(self.problem, self.dims.n, component)
    }
    fn interval(&self) -> (f64, f64) {
        self.interval
    }
    fn linearity(&self) -> Linearity {
        Linearity::Linear
    }
    fn ode(&self, s: f64, x: &[f64], q: &[f64], _mu: f64, f: &mut [f64]) -> Evaluated {
        let sc = &mut *self.scratch.take();
        self.linearize(s, sc)?;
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
        self.g.linear_rows(xa, xb, vp, tau, None, r);
        r[m] = xa[n];
        r[m + 1] = xa[n + 1];
        r[m + 2] = xb[n] + self.normal.tau * tau;
        r[m + 3] = xb[n + 1] - 1.0;
        Ok(())
    }
}

impl BvpProblem for BorderedProblem<'_> {
    fn ode_jacobian(
        &self,
        s: f64,
        _x: &[f64],
        _q: &[f64],
        _mu: f64,
        jac: OdeJacobian<'_>,
    ) -> Evaluated {
        let sc = &mut *self.scratch.take();
        self.linearize(s, sc)?;
        self.fill_jacobian(s, sc, jac);
        Ok(())
    }
    fn ode_jacobian_batch(
        &self,
        points: Points<'_>,
        _q: &[f64],
        _mu: f64,
        jac: &mut [f64],
    ) -> Result<(), PointError> {
        let aug = self.dims();
        self.each_linearized(&points, jac, |s, _, sc, chunk| {
            self.fill_jacobian(s, sc, jacobian_blocks(chunk, aug))
        })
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
        jac.dya[(m + 1, n + 1)] = 1.0;
        jac.dyb[(m + 2, n)] = 1.0;
        jac.dp[(m + 2, np)] = self.normal.tau;
        jac.dyb[(m + 3, n + 1)] = 1.0;
        Ok(())
    }
}

/// The branch-point test function at `point` for the hyperplane normal
/// `normal`: g, and z = (v, v_p, τ), which at g = 0 is the null function of
/// [H_x; normalᵀ] normalized by ⟨c, z⟩ = 1 (the direction of the other
/// branch at a branch point, orthogonal to `normal`). The BVP is solved
/// from z = 0 on the point's mesh, adapted to the solver's tolerances.
pub(crate) fn test_function(
    problem: &dyn BvpProblem,
    point: &Solution,
    normal: &Tangent,
    solver: &mut Solver,
) -> Result<(f64, Tangent), SolveError> {
    let bordered = BorderedProblem::new(problem, point, normal)?;
    let d = problem.dims();
    let zero = |_s: f64, out: &mut [f64]| out.fill(0.0);
    let sol = solver.solve(
        &bordered,
        point.lambda,
        InitialGuess::Function {
            mesh: point.function.mesh.clone(),
            y: &zero,
            params: vec![0.0; d.n_params + 2],
        },
    )?;
    let na = d.n + 2;
    let take = |v: &[f64]| -> Vec<f64> {
        v.chunks_exact(na)
            .flat_map(|c| c[..d.n].iter().copied())
            .collect()
    };
    let q = &sol.function.params;
    let direction = Tangent {
        function: PiecewisePolynomial {
            dims: d,
            mesh: sol.function.mesh.clone(),
            y: take(&sol.function.y),
            yp: take(&sol.function.yp),
            ypp: take(&sol.function.ypp),
            params: q[..d.n_params].to_vec(),
        },
        tau: q[d.n_params],
        determinant_sign: None,
    };
    Ok((q[d.n_params + 1], direction))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::augment::fd::max_jacobian_error;
    use bvp_core::{uniform_mesh, AutoDiff, SolverOptions};
    use bvp_testset::Elastica;

    fn trivial(lambda: f64) -> Solution {
        let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
        Solver::new(SolverOptions::default())
            .solve(
                &AutoDiff::new(Elastica),
                lambda,
                InitialGuess::Function {
                    mesh: uniform_mesh(0.0, std::f64::consts::PI, 8),
                    y: &zero,
                    params: vec![],
                },
            )
            .expect("y = 0 solves the elastica problem")
    }

    /// On the trivial elastica branch M = [H_y, H_λ; (0, 1)] is singular
    /// exactly at λ = k²: g changes sign across 1 and 4 and nowhere else on
    /// (0.5, 5), and at λ = 1 ± 1e-6, z is sin s to the solver's tolerance.
    #[test]
    fn test_function_changes_sign_at_the_elastica_branch_points() {
        let problem = AutoDiff::new(Elastica);
        let mut solver = Solver::new(SolverOptions::with_tolerance(
            bvp_core::Scheme::Order6,
            1e-8,
        ));
        let g = |lambda: f64, solver: &mut Solver| {
            let point = trivial(lambda);
            let normal = Tangent::initial(&point);
            test_function(&problem, &point, &normal, solver).expect("test function")
        };
        let lambdas = [0.5, 0.9, 1.1, 2.0, 3.0, 3.9, 4.1, 5.0];
        let signs: Vec<f64> = lambdas
            .iter()
            .map(|&l| g(l, &mut solver).0.signum())
            .collect();
        let changes: Vec<usize> = (0..signs.len() - 1)
            .filter(|&k| signs[k] != signs[k + 1])
            .collect();
        assert_eq!(changes, vec![1, 5], "signs {signs:?} at {lambdas:?}");
        for lambda in [1.0 - 1e-6, 1.0 + 1e-6] {
            let (value, z) = g(lambda, &mut solver);
            assert!(value.abs() < 1e-5, "g({lambda}) = {value}");
            // z = A sin s with ⟨c, z⟩ = 1 fixing A.
            let mut y = [0.0; 2];
            z.function.eval_into(1.0, &mut y);
            let amplitude = y[0] / 1.0f64.sin();
            for s in [0.3, 1.5, 2.8] {
                z.function.eval_into(s, &mut y);
                assert!(
                    (y[0] - amplitude * s.sin()).abs() < 1e-6 * amplitude.abs(),
                    "z({s}) = {} against {}",
                    y[0],
                    amplitude * s.sin()
                );
            }
            assert!(z.tau.abs() < 1e-6 * amplitude.abs(), "τ = {}", z.tau);
        }
    }

    /// The bordered problem's Jacobians against central differences at a
    /// nontrivial point and normal.
    #[test]
    fn bordered_jacobians_match_finite_differences() {
        let problem = AutoDiff::new(bvp_testset::Bratu);
        let mut solver = Solver::new(SolverOptions::default());
        let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
        let point = solver
            .solve(
                &problem,
                1.0,
                InitialGuess::Function {
                    mesh: uniform_mesh(0.0, 1.0, 10),
                    y: &zero,
                    params: vec![],
                },
            )
            .expect("Bratu at λ = 1");
        let normal = crate::tangent_problem::unit_tangent(&problem, &point, None, &mut solver)
            .expect("tangent");
        let bordered = BorderedProblem::new(&problem, &point, &normal).expect("bordered");
        let err = max_jacobian_error(
            &bordered,
            0.37,
            &[0.2, -0.4, 0.1, 0.3],
            &[0.1, 0.2, 0.3, 0.4],
            &[0.3, -0.1, 0.2, 0.5],
            &[0.5, -0.2],
            1.0,
        )
        .expect("finite evaluations");
        assert!(err < 1e-7, "largest Jacobian error {err:.3e}");
        // The batched evaluations are the per-point ones.
        let s = [0.1, 0.37, 0.8];
        let x = [
            0.2, -0.4, 0.1, 0.3, 0.5, 0.1, -0.2, 0.0, -0.3, 0.7, 0.2, 0.4,
        ];
        let points = bvp_core::Points::new(&s, &x, 4);
        let q = [0.5, -0.2];
        let mut batch = vec![f64::NAN; 12];
        bordered
            .ode_batch(points, &q, 1.0, &mut batch)
            .expect("finite evaluations");
        for (k, &sk) in s.iter().enumerate() {
            let mut one = [f64::NAN; 4];
            bordered
                .ode(sk, &x[4 * k..4 * k + 4], &q, 1.0, &mut one)
                .expect("finite evaluations");
            assert_eq!(&batch[4 * k..4 * k + 4], &one[..]);
        }
    }
}
