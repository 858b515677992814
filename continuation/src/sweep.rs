//! The sweep problem (D.14) and the polish problem (C.35), and the
//! monotone-σ sub-solver of Algorithm 2 (line 14), in the manner of
//! ACDC/ACDCC.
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
    BcJacobian, BvpFunctions, BvpProblem, Dims, InitialGuess, OdeJacobian, Solution, SolveError,
    Solver,
};
use serde::{Deserialize, Serialize};

use crate::augment::{augmented_dims, lift, BcJac, OdeJac};
use crate::inner_product::Tangent;
use crate::scratch::Pool;
use crate::tangent::dot;

#[derive(Clone, Default)]
struct Scratch {
    yj: Vec<f64>,
    v: Vec<f64>,
    jac: OdeJac,
    bc: BcJac,
}

/// The sweep problem (D.14) (and polish problem (C.35)) as a
/// [`BvpProblem`] whose λ argument is σ.
pub struct SweepProblem<'a, P: ?Sized> {
    problem: &'a P,
    base: &'a Solution,
    tangent: &'a Tangent,
    dims: Dims,
    vv: f64,
    scratch: Pool<Scratch>,
}

impl<'a, P: BvpProblem + ?Sized> SweepProblem<'a, P> {
    /// (D.14) through the point `base` (λ_j = `base.lambda`) along the unit
    /// tangent `tangent`.
    pub fn new(problem: &'a P, base: &'a Solution, tangent: &'a Tangent) -> Self {
        let dims = problem.dims();
        Self {
            problem,
            base,
            tangent,
            dims,
            vv: dot(&tangent.v.params, &tangent.v.params),
            scratch: Pool::new(Scratch {
                yj: vec![0.0; dims.n],
                v: vec![0.0; dims.n],
                jac: OdeJac::new(dims),
                bc: BcJac::new(dims),
            }),
        }
    }
}

impl<P: BvpProblem + ?Sized> BvpFunctions for SweepProblem<'_, P> {
    fn dims(&self) -> Dims {
        augmented_dims(self.dims)
    }
    fn interval(&self) -> (f64, f64) {
        self.problem.interval()
    }
    fn ode(&self, s: f64, x: &[f64], q: &[f64], sigma: f64, f: &mut [f64]) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let sc = &mut *self.scratch.take();
        self.problem.ode(s, &x[..n], &q[..np], q[np], &mut f[..n]);
        self.base.eval_into(s, &mut sc.yj);
        self.tangent.v.eval_into(s, &mut sc.v);
        let mut w = 0.0;
        for i in 0..n {
            w += sc.v[i] * (x[i] - (sc.yj[i] + sigma * sc.v[i]));
        }
        let vp = &self.tangent.v.params;
        for l in 0..np {
            w += vp[l] * (q[l] - (self.base.params[l] + sigma * vp[l]));
        }
        f[n] = w;
    }
    fn bc(&self, xa: &[f64], xb: &[f64], q: &[f64], sigma: f64, r: &mut [f64]) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let m = n + np;
        self.problem
            .bc(&xa[..n], &xb[..n], &q[..np], q[np], &mut r[..m]);
        let t = self.tangent.tau;
        r[m] = xa[n];
        r[m + 1] = xb[n] + t * (q[np] - (self.base.lambda + sigma * t));
    }
}

impl<P: BvpProblem + ?Sized> BvpProblem for SweepProblem<'_, P> {
    fn ode_jacobian(&self, s: f64, x: &[f64], q: &[f64], _sigma: f64, mut jac: OdeJacobian<'_>) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let sc = &mut *self.scratch.take();
        sc.jac.eval(self.problem, s, &x[..n], &q[..np], q[np]);
        for i in 0..n {
            for k in 0..n {
                jac.dy[(i, k)] = sc.jac.y(i, k);
            }
            for l in 0..np {
                jac.dp[(i, l)] = sc.jac.p(i, l);
            }
            jac.dp[(i, np)] = sc.jac.fl[i];
        }
        self.tangent.v.eval_into(s, &mut sc.v);
        for k in 0..n {
            jac.dy[(n, k)] = sc.v[k];
        }
        for l in 0..np {
            jac.dp[(n, l)] = self.tangent.v.params[l];
        }
        jac.dlambda[n] = -(dot(&sc.v, &sc.v) + self.vv);
    }
    fn bc_jacobian(&self, xa: &[f64], xb: &[f64], q: &[f64], _sigma: f64, mut jac: BcJacobian<'_>) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let m = n + np;
        let sc = &mut *self.scratch.take();
        sc.bc
            .eval(self.problem, &xa[..n], &xb[..n], &q[..np], q[np]);
        for i in 0..m {
            for k in 0..n {
                jac.dya[(i, k)] = sc.bc.a(i, k);
                jac.dyb[(i, k)] = sc.bc.b(i, k);
            }
            for l in 0..np {
                jac.dp[(i, l)] = sc.bc.p(i, l);
            }
            jac.dp[(i, np)] = sc.bc.gl[i];
        }
        jac.dya[(m, n)] = 1.0;
        jac.dyb[(m + 1, n)] = 1.0;
        let t = self.tangent.tau;
        jac.dp[(m + 1, np)] = t;
        jac.dlambda[m + 1] = -t * t;
    }
}

/// Options of the monotone-σ sub-solver (the ACDC role in Algorithm 2).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SubSolverOptions {
    /// First Δσ of the first sweep, as a fraction of σ_max(1). Later sweeps
    /// start from the last accepted Δσ of the previous one. Default 0.1.
    pub initial_fraction: f64,
    /// Δσ floor as a fraction of σ_max(j): below it the sweep stops with its
    /// last converged point (a turning point in σ). Default 1e-6.
    pub min_fraction: f64,
    /// Δσ growth after an easy sub-step (see `fast_jacobians`). Default 2.
    pub grow: f64,
    /// Δσ reduction after a failed sub-step. Default 0.5.
    pub shrink: f64,
    /// A sub-step is easy when Newton on its first mesh needed at most this
    /// many Jacobian evaluations: the secant predictor was close enough for
    /// the chord iteration. Iteration counts would mislead here, since
    /// Jacobian reuse trades cheap extra iterations for factorizations, and
    /// mesh refinement adds iterations that say nothing about Δσ. Default 1.
    pub fast_jacobians: usize,
    /// Largest number of sub-steps (accepted or not) in one sweep; reaching
    /// it ends the sweep at its last converged point. Default 400.
    pub max_substeps: usize,
}

impl Default for SubSolverOptions {
    fn default() -> Self {
        Self {
            initial_fraction: 0.1,
            min_fraction: 1e-6,
            grow: 2.0,
            shrink: 0.5,
            fast_jacobians: 1,
            max_substeps: 400,
        }
    }
}

/// Why a sweep ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SweepStop {
    /// σ reached σ_max(j).
    SigmaMax,
    /// Δσ fell below its floor: no solution just beyond (turning point in σ).
    StepFloor,
    /// The Newton matrix became singular.
    Singular,
    /// The sub-step budget ran out.
    Budget,
}

/// A converged sub-step of a sweep.
#[derive(Clone, Debug)]
pub struct Sample {
    /// σ of the sub-step.
    pub sigma: f64,
    /// The augmented solution ([y, w], [p, λ]).
    pub solution: Solution,
}

/// The result of one sweep.
#[derive(Clone, Debug)]
pub struct SweepResult {
    /// Converged sub-steps in increasing σ, starting with σ = 0 (the point
    /// y_j itself); the last one is the next branch point.
    pub samples: Vec<Sample>,
    /// Why it stopped.
    pub stop: SweepStop,
    /// Sub-steps tried (accepted and rejected).
    pub substeps: usize,
    /// Newton iterations of all sub-solves.
    pub newton_iterations: usize,
    /// Last accepted Δσ (carried into the next sweep).
    pub last_step: f64,
    /// The last solver error, if the sweep ended on one.
    pub last_error: Option<String>,
}

/// Mesh, function and parameters of an initial guess.
pub(crate) type Guess<'s> = (Vec<f64>, Box<dyn Fn(f64, &mut [f64]) + 's>, Vec<f64>);

/// A warm start for the sweep problem at `sigma`: the sample nearest in σ,
/// moved along the secant of its neighbours (or along the tangent when only
/// one sample is known).
pub(crate) fn predict<'s>(samples: &'s [Sample], tangent: &'s Tangent, sigma: f64) -> Guess<'s> {
    let mut i = 0;
    for (k, smp) in samples.iter().enumerate() {
        if (smp.sigma - sigma).abs() < (samples[i].sigma - sigma).abs() {
            i = k;
        }
    }
    let near = &samples[i];
    let n = tangent.v.dims.n;
    let mesh = near.solution.mesh.clone();
    let other = if i > 0 {
        Some(&samples[i - 1])
    } else {
        samples.get(1)
    };
    match other {
        Some(o) if (o.sigma - near.sigma).abs() > 0.0 => {
            let r = (sigma - near.sigma) / (near.sigma - o.sigma);
            let na = n + 1;
            let params: Vec<f64> = near
                .solution
                .params
                .iter()
                .zip(&o.solution.params)
                .map(|(a, b)| a + r * (a - b))
                .collect();
            let f = move |s: f64, out: &mut [f64]| {
                let mut tmp = [0.0f64; 64];
                near.solution.eval_into(s, out);
                if na <= tmp.len() {
                    o.solution.eval_into(s, &mut tmp[..na]);
                    for k in 0..na {
                        out[k] += r * (out[k] - tmp[k]);
                    }
                } else {
                    let b = o.solution.eval(s);
                    for k in 0..na {
                        out[k] += r * (out[k] - b[k]);
                    }
                }
            };
            (mesh, Box::new(f), params)
        }
        _ => {
            let d = sigma - near.sigma;
            let mut params = near.solution.params.clone();
            for (p, v) in params.iter_mut().zip(&tangent.v.params) {
                *p += d * v;
            }
            if let Some(l) = params.last_mut() {
                *l += d * tangent.tau;
            }
            let f = move |s: f64, out: &mut [f64]| {
                near.solution.eval_into(s, out);
                let mut tmp = [0.0f64; 64];
                if n <= tmp.len() {
                    tangent.v.eval_into(s, &mut tmp[..n]);
                    for k in 0..n {
                        out[k] += d * tmp[k];
                    }
                } else {
                    let v = tangent.v.eval(s);
                    for k in 0..n {
                        out[k] += d * v[k];
                    }
                }
            };
            (mesh, Box::new(f), params)
        }
    }
}

/// Solves (D.14) at one σ from the samples' prediction.
pub(crate) fn solve_at<P: BvpProblem + ?Sized>(
    problem: &P,
    base: &Solution,
    tangent: &Tangent,
    samples: &[Sample],
    sigma: f64,
    solver: &mut Solver,
) -> Result<Solution, SolveError> {
    let sp = SweepProblem::new(problem, base, tangent);
    let (mesh, f, params) = predict(samples, tangent, sigma);
    solver.solve(
        &sp,
        sigma,
        InitialGuess::Function {
            mesh,
            y: &*f,
            params,
        },
    )
}

/// Sweeps σ from 0 towards `sigma_max` (line 14 of Algorithm 2): adaptive
/// Δσ, each sub-step warm-started from the previous ones and re-meshed by
/// the BVP solver, stopping cleanly at the last converged point when σ_max
/// is reached, Δσ falls below its floor or the Newton matrix is singular.
pub fn sweep<P: BvpProblem + ?Sized>(
    problem: &P,
    base: &Solution,
    tangent: &Tangent,
    sigma_max: f64,
    first_step: f64,
    options: &SubSolverOptions,
    solver: &mut Solver,
) -> SweepResult {
    let mut samples = vec![Sample {
        sigma: 0.0,
        solution: lift(base, base.lambda),
    }];
    let floor = options.min_fraction * sigma_max;
    let mut step = first_step.min(sigma_max).max(floor);
    let mut last_step = step;
    let mut substeps = 0;
    let mut newton_iterations = 0;
    let mut last_error = None;
    // Sub-steps only carry the sweep along; their accuracy is never
    // reported, so they skip the mesh-halving verification, and the point
    // the sweep ends on is verified once at the end.
    let verify = solver.options().verify;
    solver.options_mut().verify = false;
    let stop = loop {
        let sigma = samples[samples.len() - 1].sigma;
        if sigma >= sigma_max {
            break SweepStop::SigmaMax;
        }
        if substeps >= options.max_substeps {
            break SweepStop::Budget;
        }
        substeps += 1;
        let target = (sigma + step).min(sigma_max);
        // Keep only the last two samples in the predictor: the secant of the
        // most recent pair is the best local model.
        let k = samples.len();
        let recent = &samples[k.saturating_sub(2)..];
        match solve_at(problem, base, tangent, recent, target, solver) {
            Ok(sol) => {
                newton_iterations += sol.stats.newton_iterations;
                last_step = target - sigma;
                let fast = sol
                    .stats
                    .mesh_history
                    .first()
                    .is_some_and(|m| m.jacobian_evaluations <= options.fast_jacobians);
                samples.push(Sample {
                    sigma: target,
                    solution: sol,
                });
                if fast {
                    step = (step * options.grow).min(sigma_max);
                }
            }
            Err(e) => {
                let singular = matches!(e, SolveError::SingularJacobian { .. });
                last_error = Some(e.to_string());
                if singular && samples.len() > 1 {
                    break SweepStop::Singular;
                }
                step *= options.shrink;
                if step < floor {
                    break SweepStop::StepFloor;
                }
            }
        }
    };
    solver.options_mut().verify = verify;
    if verify && samples.len() > 1 {
        let k = samples.len();
        let sigma = samples[k - 1].sigma;
        match solve_at(problem, base, tangent, &samples[k - 1..], sigma, solver) {
            Ok(sol) => {
                newton_iterations += sol.stats.newton_iterations;
                samples[k - 1].solution = sol;
            }
            Err(e) => last_error = Some(format!("verification of the end point: {e}")),
        }
    }
    SweepResult {
        samples,
        stop,
        substeps,
        newton_iterations,
        last_step,
        last_error,
    }
}
