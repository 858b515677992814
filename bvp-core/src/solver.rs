//! The adaptive solver: Newton on a mesh, error estimation, mesh selection,
//! repeated until both the boundary residual and the error estimate meet the
//! tolerances.

use std::time::Instant;

use crate::collocation::{Collocation, Iterate, Residual};
use crate::error::{Evaluation, SolveError};
use crate::error_estimate::{estimate, second_derivatives, ErrorEstimate};
use crate::guess::{build_iterate, InitialGuess};
use crate::mesh_selection::{equidistribute, required_intervals};
use crate::newton::newton;
use crate::options::SolverOptions;
use crate::problem::{BvpProblem, Dims};
use crate::solution::Solution;
use crate::stats::{MeshRecord, SolveStats};

/// Largest assumed ratio of global to local error when the mesh target is
/// tightened; beyond it the estimates are not trusted to extrapolate.
const MAX_AMPLIFICATION: f64 = 1e3;

/// A reusable solver: keeps its workspace (buffers, sparsity pattern and
/// symbolic factorization) between calls on meshes of the same size, as in
/// continuation.
pub struct Solver {
    options: SolverOptions,
    workspace: Option<Collocation>,
}

/// Solves the BVP at continuation parameter `lambda` from `guess`.
///
/// Success means the boundary residual is below `bc_tol` and the global and
/// local error estimates are below the tolerances. Failures carry what was
/// computed: [`SolveError::MeshLimit`] the best solution,
/// [`SolveError::NewtonFailed`] the last converged one.
pub fn solve<P: BvpProblem + ?Sized>(
    problem: &P,
    lambda: f64,
    guess: InitialGuess<'_>,
    options: &SolverOptions,
) -> Result<Solution, SolveError> {
    Solver::new(options.clone()).solve(problem, lambda, guess)
}

struct Pass {
    solution: Solution,
    estimate: ErrorEstimate,
    accepted: bool,
}

impl Solver {
    /// A solver with the given options.
    pub fn new(options: SolverOptions) -> Self {
        Self {
            options,
            workspace: None,
        }
    }

    /// The options in force.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// Mutable access to the options (tolerances may change between calls).
    pub fn options_mut(&mut self) -> &mut SolverOptions {
        &mut self.options
    }

    /// See [`solve`].
    pub fn solve<P: BvpProblem + ?Sized>(
        &mut self,
        problem: &P,
        lambda: f64,
        guess: InitialGuess<'_>,
    ) -> Result<Solution, SolveError> {
        let start = Instant::now();
        let opts = self.options.clone();
        opts.validate()?;
        let dims = problem.dims();
        if dims.n == 0 {
            return Err(SolveError::DimensionMismatch {
                what: "ODE components n",
                expected: 1,
                got: 0,
            });
        }
        let (a, b) = problem.interval();
        if !(a.is_finite() && b.is_finite() && a < b) {
            return Err(SolveError::InvalidInterval { a, b });
        }
        if !lambda.is_finite() {
            return Err(SolveError::InvalidOption {
                name: "lambda",
                value: lambda,
                reason: "must be finite",
            });
        }
        let (mut mesh, mut x) = build_iterate(&guess, dims, opts.scheme, a, b)?;
        check_guess(&mesh, &x, dims)?;
        let mut stats = SolveStats::default();
        let mut best: Option<Solution> = None;
        let mut coarsened = false;
        let mut fallback: Option<Solution> = None;
        for _pass in 0..opts.max_mesh_passes {
            let pass = match self.pass(problem, &mesh, &mut x, lambda, &opts, &mut stats) {
                Ok(p) => p,
                Err(e) => {
                    if let Some(accepted) = fallback.take() {
                        return Ok(finish(accepted, stats, start));
                    }
                    return Err(attach(e, best.map(Box::new), stats, start));
                }
            };
            let order = opts.scheme.order();
            let intervals = mesh.len() - 1;
            if pass.accepted {
                let need = required_intervals(
                    &pass.estimate.local,
                    order,
                    opts.safety * target_scale(&pass.estimate),
                );
                if opts.coarsen
                    && !coarsened
                    && fallback.is_none()
                    && need <= 0.5 * intervals as f64
                    && intervals > 1
                {
                    coarsened = true;
                    let coarse = (need.ceil() as usize).max(1);
                    mesh = equidistribute(
                        &mesh,
                        &pass.estimate.local,
                        order,
                        opts.safety * target_scale(&pass.estimate),
                        coarse,
                    );
                    x = resample(&pass.solution, &mesh, opts.scheme);
                    fallback = Some(pass.solution);
                    continue;
                }
                return Ok(finish(pass.solution, stats, start));
            }
            if let Some(accepted) = fallback.take() {
                return Ok(finish(accepted, stats, start));
            }
            let max_error = pass.estimate.global.max(pass.estimate.max_local);
            if intervals >= opts.max_intervals {
                return Err(SolveError::MeshLimit {
                    max_intervals: opts.max_intervals,
                    max_error,
                    best: Box::new(finish(pass.solution, stats, start)),
                });
            }
            let target = opts.safety * target_scale(&pass.estimate);
            let need = required_intervals(&pass.estimate.local, order, target).ceil() as usize;
            let grow = ((intervals as f64) * 1.1).ceil() as usize;
            let next = need.max(grow).min(opts.max_intervals);
            mesh = equidistribute(&mesh, &pass.estimate.local, order, target, next);
            x = resample(&pass.solution, &mesh, opts.scheme);
            best = Some(pass.solution);
        }
        match best {
            Some(sol) => {
                let max_error = sol.max_error;
                Err(SolveError::MeshLimit {
                    max_intervals: opts.max_intervals,
                    max_error,
                    best: Box::new(finish(sol, stats, start)),
                })
            }
            None => Err(SolveError::InvalidOption {
                name: "max_mesh_passes",
                value: opts.max_mesh_passes as f64,
                reason: "no mesh pass completed",
            }),
        }
    }

    fn workspace(
        &mut self,
        dims: Dims,
        opts: &SolverOptions,
        mesh: &[f64],
    ) -> Result<&mut Collocation, SolveError> {
        let reuse = matches!(&self.workspace, Some(w) if w.dims == dims && w.scheme == opts.scheme && w.mesh.len() == mesh.len());
        if reuse {
            if let Some(w) = self.workspace.as_mut() {
                w.mesh.copy_from_slice(mesh);
            }
        } else {
            self.workspace = Some(Collocation::new(dims, opts.scheme, mesh.to_vec())?);
        }
        self.workspace
            .as_mut()
            .ok_or_else(|| SolveError::InvalidMesh("workspace unavailable".into()))
    }

    fn pass<P: BvpProblem + ?Sized>(
        &mut self,
        problem: &P,
        mesh: &[f64],
        x: &mut Iterate,
        lambda: f64,
        opts: &SolverOptions,
        stats: &mut SolveStats,
    ) -> Result<Pass, SolveError> {
        let dims = problem.dims();
        let colloc = self.workspace(dims, opts, mesh)?;
        let intervals = mesh.len() - 1;
        let mut res = Residual::new(dims, intervals, opts.scheme);
        let report = newton(problem, colloc, x, lambda, opts, &mut res, stats)?;
        let mut record = MeshRecord {
            intervals,
            newton_iterations: report.iterations,
            max_error: f64::NAN,
            max_local_error: f64::NAN,
            accepted: false,
        };
        if let Some(reason) = report.failure {
            stats.mesh_history.push(record);
            return Err(SolveError::NewtonFailed {
                reason,
                intervals,
                iterations: report.iterations,
                history: report.history,
                last: None,
            });
        }
        let ypp = if opts.scheme.uses_second_derivative() {
            second_derivatives(problem, colloc, x, lambda)?
        } else {
            Vec::new()
        };
        let est = estimate(problem, colloc, x, &ypp, lambda, &res, opts)?;
        let bc_residual = res.bc_norm();
        let accepted = est.global <= 1.0 && est.max_local <= 1.0 && bc_residual <= opts.bc_tol;
        record.max_error = est.global;
        record.max_local_error = est.max_local;
        record.accepted = accepted;
        stats.mesh_history.push(record);
        let solution = Solution {
            scheme: opts.scheme,
            dims,
            lambda,
            mesh: mesh.to_vec(),
            y: x.y.clone(),
            yp: colloc.node_f.clone(),
            ypp,
            params: x.params.clone(),
            interval_errors: est.local.clone(),
            max_error: est.global,
            bc_residual,
            stats: SolveStats::default(),
        };
        Ok(Pass {
            solution,
            estimate: est,
            accepted,
        })
    }
}

/// Scale of the local target: the global error is the local error
/// propagated by the problem, so the measured amplification tightens the
/// local target when it exceeds 1.
fn target_scale(est: &ErrorEstimate) -> f64 {
    if est.max_local > 0.0 && est.global.is_finite() {
        1.0 / (est.global / est.max_local).clamp(1.0, MAX_AMPLIFICATION)
    } else {
        1.0
    }
}

fn resample(sol: &Solution, mesh: &[f64], scheme: crate::scheme::Scheme) -> Iterate {
    let n = sol.dims.n;
    let tab = scheme.tableau();
    let m = tab.stages() - 2;
    let big_n = mesh.len() - 1;
    let y = sol.sample(mesh);
    let mut stages = vec![0.0; big_n * m * n];
    for k in 0..big_n {
        for j in 0..m {
            let s = mesh[k] + tab.c[j + 1] * (mesh[k + 1] - mesh[k]);
            let o = (k * m + j) * n;
            sol.eval_into(s, &mut stages[o..o + n]);
        }
    }
    Iterate {
        y,
        stages,
        params: sol.params.clone(),
    }
}

fn check_guess(mesh: &[f64], x: &Iterate, dims: Dims) -> Result<(), SolveError> {
    let n = dims.n;
    if let Some(i) = x.y.iter().position(|v| !v.is_finite()) {
        return Err(SolveError::NonFinite {
            evaluation: Evaluation::Guess,
            s: mesh[i / n],
            component: i % n,
        });
    }
    if x.stages.iter().any(|v| !v.is_finite()) {
        return Err(SolveError::NonFinite {
            evaluation: Evaluation::Guess,
            s: f64::NAN,
            component: 0,
        });
    }
    if let Some(i) = x.params.iter().position(|v| !v.is_finite()) {
        return Err(SolveError::NonFinite {
            evaluation: Evaluation::Guess,
            s: f64::NAN,
            component: n + i,
        });
    }
    Ok(())
}

fn finish(mut sol: Solution, stats: SolveStats, start: Instant) -> Solution {
    sol.stats = stats;
    sol.stats.seconds = start.elapsed().as_secs_f64();
    sol
}

fn attach(
    e: SolveError,
    best: Option<Box<Solution>>,
    stats: SolveStats,
    start: Instant,
) -> SolveError {
    let with_stats =
        |b: Option<Box<Solution>>| b.map(|s| Box::new(finish(*s, stats.clone(), start)));
    match e {
        SolveError::NewtonFailed {
            reason,
            intervals,
            iterations,
            history,
            ..
        } => SolveError::NewtonFailed {
            reason,
            intervals,
            iterations,
            history,
            last: with_stats(best),
        },
        SolveError::SingularJacobian {
            intervals, detail, ..
        } => SolveError::SingularJacobian {
            intervals,
            detail,
            last: with_stats(best),
        },
        other => other,
    }
}
