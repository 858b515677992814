//! The adaptive solver: Newton on a mesh, error estimation, mesh selection,
//! repeated until both the boundary residual and the error estimate meet the
//! tolerances.
//!
//! The problem is a trait object: the solver calls it once per evaluation
//! pass (every collocation point at once), so dynamic dispatch costs little,
//! and the solver is compiled once, not again for every problem type (and
//! every augmented problem of a continuation) in every crate that solves.

use std::time::Instant;

use crate::collocation::{Collocation, Iterate, Residual};
use crate::error::{Evaluation, SolveError};
use crate::error_estimate::{controlled_components, estimate, ErrorEstimate};
use crate::guess::{build_iterate, halved, InitialGuess};
use crate::mesh_selection::{
    equidistribute, equidistribute_with_arc_length, placement_is_bound, pre_asymptotic,
    required_intervals, ACCEPTED_COARSENING, PRE_ASYMPTOTIC_GROWTH, REFINE_COARSENING,
};
use crate::newton::{newton, NOISE_ULPS};
use crate::options::{ErrorControl, SolverOptions};
use crate::piecewise::PiecewisePolynomial;
use crate::problem::{BvpProblem, Dims};
use crate::second_derivative::second_derivatives;
use crate::solution::{Solution, Verification};
use crate::stats::{record_work, MeshRecord, SolveStats};
use crate::threading::Gates;

/// Bounds of the measured ratio of global error to residual indicator used
/// to set the mesh target; beyond them the estimates are not trusted to
/// extrapolate.
const MAX_AMPLIFICATION: f64 = 1e3;
pub(crate) const MIN_AMPLIFICATION: f64 = 1e-3;

/// Coarse intervals whose verification points are sampled at once.
const VERIFY_BLOCK: usize = 64;

/// A reusable solver: keeps its workspace (buffers, sparsity pattern and
/// symbolic factorization) between calls on meshes of the same size, as in
/// continuation.
pub struct Solver {
    options: SolverOptions,
    /// Most recently used first; a solve alternates between a mesh and its
    /// halving, and continuation revisits both.
    workspaces: Vec<Collocation>,
}

/// Number of workspaces kept. A workspace serves any mesh up to the largest
/// it has held, so one covers a mesh and its halving (re-dimensioning up
/// only zero-fills the grown part); each costs about (s² + 4s + 7) n²
/// doubles per interval for s interior stages (146 KB for the ball's sweep
/// problem, n = 31, order 6), so that on the ball's long meshes more than
/// one would hold gigabytes.
const CACHED_WORKSPACES: usize = 1;

/// Solves the BVP at continuation parameter `lambda` from `guess`.
///
/// Success means the boundary residual is below `bc_tol` and the global and
/// local error estimates are below the tolerances. Failures carry what was
/// computed: [`SolveError::MeshLimit`] the best solution,
/// [`SolveError::NewtonFailed`] the last converged one.
pub fn solve(
    problem: &dyn BvpProblem,
    lambda: f64,
    guess: InitialGuess<'_>,
    options: &SolverOptions,
) -> Result<Solution, SolveError> {
    Solver::new(options.clone()).solve(problem, lambda, guess)
}

struct Pass {
    solution: Solution,
    max_local: f64,
    bc_ok: bool,
}

impl Solver {
    /// A solver with the given options.
    pub fn new(options: SolverOptions) -> Self {
        Self {
            options,
            workspaces: Vec::new(),
        }
    }

    /// The options it was made with, which [`Solver::solve`] uses.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// See [`solve`]; with the solver's own options.
    pub fn solve(
        &mut self,
        problem: &dyn BvpProblem,
        lambda: f64,
        guess: InitialGuess<'_>,
    ) -> Result<Solution, SolveError> {
        let options = self.options.clone();
        self.solve_with(problem, lambda, guess, &options)
    }

    /// See [`solve`]; with `options` for this call only (a continuation's
    /// sub-solves derive theirs from the solver's: a mesh cap, residual
    /// control, ∂/∂λ), keeping the workspace.
    pub fn solve_with(
        &mut self,
        problem: &dyn BvpProblem,
        lambda: f64,
        guess: InitialGuess<'_>,
        options: &SolverOptions,
    ) -> Result<Solution, SolveError> {
        let mut stats = SolveStats::default();
        let result = self.run(problem, lambda, guess, options, &mut stats);
        record_work(&stats);
        result
    }

    /// The body of [`Solver::solve`], counting its work into `stats` on
    /// every exit.
    fn run(
        &mut self,
        problem: &dyn BvpProblem,
        lambda: f64,
        guess: InitialGuess<'_>,
        opts: &SolverOptions,
        stats: &mut SolveStats,
    ) -> Result<Solution, SolveError> {
        let start = Instant::now();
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
        let mut restart_from = guess;
        let mut restarts = 0;
        let order = opts.scheme.order();
        let mut best: Option<Solution> = None;
        let mut fallback: Option<Solution> = None;
        let mut coarsened = false;
        let mut bounded_placement = false;
        let controlled = controlled_components(problem, dims.n);
        // Ratio of the global error of the halved-mesh solution to the
        // largest residual indicator of the mesh it halves; measured by every
        // verification. Before the first, assume the halving divides the
        // error by 2^p and the indicator is sharp.
        let mut amplification = 0.5f64.powi(order as i32);
        // A failed verification's fine solution, when it is to be verified
        // itself instead of a pass on a new mesh (below).
        let mut pending: Option<Pass> = None;
        let mut passes = 0;
        while passes < opts.max_mesh_passes {
            let intervals = mesh.len() - 1;
            let pass = match pending.take() {
                Some(fine) => Ok(fine),
                None => {
                    passes += 1;
                    self.pass(problem, &mesh, &mut x, lambda, opts, stats)
                }
            };
            let pass = match pass {
                Ok(p) => p,
                Err(e) => {
                    if let Some(accepted) = fallback.take() {
                        return Ok(finish(accepted, stats, start));
                    }
                    let finer = 2 * restart_from.intervals();
                    if matches!(e, SolveError::NewtonFailed { .. })
                        && opts.adapt_mesh
                        && restarts < opts.restarts
                        && finer <= opts.max_intervals
                    {
                        restarts += 1;
                        restart_from = halved(&restart_from);
                        (mesh, x) = build_iterate(&restart_from, dims, opts.scheme, a, b)?;
                        coarsened = false;
                        bounded_placement = false;
                        continue;
                    }
                    return Err(attach(e, best.map(Box::new), stats, start));
                }
            };
            if !opts.adapt_mesh {
                return Ok(finish(pass.solution, stats, start));
            }
            let verify = opts.error_control == ErrorControl::GlobalError;
            if !verify && pass.bc_ok && pass.max_local <= 1.0 {
                return Ok(finish(pass.solution, stats, start));
            }
            let mut failed = None;
            if verify && pass.bc_ok && amplification * pass.max_local <= 1.0 {
                match self.verify(problem, &pass.solution, lambda, &controlled, opts, stats) {
                    Ok((fine, global)) => {
                        amplification = (global / pass.max_local.max(f64::MIN_POSITIVE))
                            .clamp(MIN_AMPLIFICATION, MAX_AMPLIFICATION);
                        if global > 1.0 && global.is_finite() {
                            failed = Some(fine);
                        } else if global <= 1.0 {
                            let target = opts.safety / amplification;
                            let need = required_intervals(
                                &pass.solution.interval_errors,
                                order,
                                target,
                                ACCEPTED_COARSENING,
                            );
                            if opts.coarsen
                                && !coarsened
                                && fallback.is_none()
                                && need <= 0.5 * intervals as f64
                            {
                                coarsened = true;
                                let coarse = (need.ceil() as usize).max(1);
                                mesh = equidistribute(
                                    &mesh,
                                    &pass.solution.interval_errors,
                                    order,
                                    target,
                                    ACCEPTED_COARSENING,
                                    coarse,
                                );
                                x = resample(&fine, &mesh, opts.scheme);
                                bounded_placement = false;
                                fallback = Some(fine);
                                continue;
                            }
                            return Ok(finish(fine, stats, start));
                        }
                    }
                    Err(_) => amplification = amplification.max(1.0) * 2.0,
                }
            }
            let target = opts.safety / amplification;
            if intervals >= opts.max_intervals {
                let max_error = pass.max_local;
                return Err(SolveError::MeshLimit {
                    max_intervals: opts.max_intervals,
                    max_error,
                    best: Box::new(finish(pass.solution, stats, start)),
                });
            }
            let local = &pass.solution.interval_errors;
            // A mesh whose count was a bound rather than a need (placed
            // from indicators of which some were far from asymptotic or
            // capped, or half of it by the solution's arc length) may shed
            // nodes as freely as an accepted one.
            let merge = if bounded_placement {
                ACCEPTED_COARSENING
            } else {
                REFINE_COARSENING
            };
            let need = required_intervals(local, order, target, merge).ceil() as usize;
            let pre_asymptotic = pre_asymptotic(local, target);
            // Indicators far from asymptotic, or some so large that their
            // split is capped, say that the mesh is short but not by how
            // much: their count is only a bound, so the mesh grows by a
            // bounded factor and the next pass measures again.
            let bound = placement_is_bound(local, order, target);
            let need = if pre_asymptotic || bound {
                need.min(PRE_ASYMPTOTIC_GROWTH * intervals)
            } else {
                need
            };
            // Each pass grows the mesh by at least a tenth, so that the
            // sequence cannot stall, except after a bounded placement.
            let grow = if bounded_placement {
                1
            } else {
                ((intervals as f64) * 1.1).ceil() as usize
            };
            let next = need.max(grow).min(opts.max_intervals);
            // After a coarsening attempt that fell short, refine on from it
            // only while its verified successor (twice `next`) would save
            // more than a quarter of the accepted fallback: each further try
            // costs a pass and a verification, more than a slightly larger
            // mesh does. A coarsened mesh with an interval far from
            // asymptotic shows that the indicators which proposed it did not
            // extrapolate, and refining it back would take several passes.
            if let Some(accepted) = fallback.take() {
                if bound || 8 * next >= 3 * accepted.n_intervals() {
                    return Ok(finish(accepted, stats, start));
                }
                fallback = Some(accepted);
            }
            // A failed verification's fine solution is solved already, so
            // verifying it instead costs one solve on twice its intervals,
            // against a pass on `next` intervals and the verification of
            // that. It is taken when that saves a tenth or more and its own
            // indicators, with the amplification just measured, pass the
            // test that every verification is held to; like any mesh that
            // is verified, it must be within `max_intervals`.
            if let Some(fine) = failed {
                let local = fine.interval_errors.iter().fold(0.0f64, |m, e| m.max(*e));
                if fallback.is_none()
                    && fine.n_intervals() <= opts.max_intervals
                    && 20 * fine.n_intervals() <= 27 * next
                    && amplification * local <= 1.0
                {
                    mesh = fine.function.mesh.clone();
                    best = Some(pass.solution);
                    pending = Some(Pass {
                        solution: fine,
                        max_local: local,
                        bc_ok: true,
                    });
                    continue;
                }
            }
            mesh = if pre_asymptotic {
                equidistribute_with_arc_length(
                    &mesh,
                    local,
                    &pass.solution.function.y,
                    dims.n,
                    &controlled,
                    order,
                    target,
                    next,
                )
            } else {
                equidistribute(&mesh, local, order, target, merge, next)
            };
            bounded_placement = bound;
            x = resample(&pass.solution, &mesh, opts.scheme);
            best = Some(pass.solution);
        }
        match (fallback, best) {
            (Some(accepted), _) => Ok(finish(accepted, stats, start)),
            (None, Some(sol)) => Err(SolveError::PassLimit {
                passes: opts.max_mesh_passes,
                intervals: sol.n_intervals(),
                max_error: sol.max_error,
                best: Box::new(finish(sol, stats, start)),
            }),
            (None, None) => Err(SolveError::InvalidOption {
                name: "max_mesh_passes",
                value: opts.max_mesh_passes as f64,
                reason: "no mesh pass completed",
            }),
        }
    }

    /// Global error by mesh halving: the solution on the halved mesh, with
    /// the Richardson estimate |y_h − y_{h/2}| / (2^p − 1) of its error at
    /// every fine node and between them (the two interpolants at the quarter
    /// points of each coarse interval), over the `controlled` components,
    /// and in the parameters (scaled, 1 = tolerance).
    fn verify(
        &mut self,
        problem: &dyn BvpProblem,
        coarse: &Solution,
        lambda: f64,
        controlled: &[usize],
        opts: &SolverOptions,
        stats: &mut SolveStats,
    ) -> Result<(Solution, f64), SolveError> {
        let mut fine_mesh = Vec::with_capacity(2 * coarse.function.mesh.len());
        for w in coarse.function.mesh.windows(2) {
            fine_mesh.push(w[0]);
            fine_mesh.push(0.5 * (w[0] + w[1]));
        }
        fine_mesh.push(coarse.function.mesh[coarse.function.mesh.len() - 1]);
        let mut x = resample(coarse, &fine_mesh, opts.scheme);
        let fine = self.pass(problem, &fine_mesh, &mut x, lambda, opts, stats)?;
        if !fine.bc_ok {
            return Ok((fine.solution, f64::INFINITY));
        }
        let n = coarse.function.dims.n;
        let factor = 1.0 / (2f64.powi(opts.scheme.order() as i32) - 1.0);
        let noise = NOISE_ULPS
            * f64::EPSILON
            * fine
                .solution
                .function
                .y
                .iter()
                .chain(&fine.solution.function.params)
                .fold(0.0f64, |m, v| m.max(v.abs()));
        let scaled = |d: f64, v: f64| {
            (d.abs() - noise).max(0.0) * factor / (opts.atol + opts.rtol * v.abs())
        };
        let mut global = 0.0f64;
        // Both solutions at the fine nodes and, for the interpolants, at the
        // quarter points of every coarse interval, over the components the
        // error control counts and every parameter; each component is scaled
        // by its largest magnitude over the interval's points, so that a
        // zero crossing inside the interval does not demand an error below
        // atol there.
        // The points are sampled a block of coarse intervals at a time, in
        // increasing order, so that both functions find their intervals by
        // walking their meshes.
        let thetas = [0.0, 0.25, 0.5, 0.75, 1.0];
        let q = thetas.len();
        let block = VERIFY_BLOCK.min(coarse.n_intervals());
        let mut points = Vec::with_capacity(q * block);
        let mut from_coarse = vec![0.0; q * block * n];
        let mut from_fine = vec![0.0; q * block * n];
        let mesh = &coarse.function.mesh;
        for start in (0..coarse.n_intervals()).step_by(block.max(1)) {
            points.clear();
            for w in mesh[start..mesh.len().min(start + block + 1)].windows(2) {
                points.extend(thetas.iter().map(|theta| w[0] + theta * (w[1] - w[0])));
            }
            let len = points.len() * n;
            coarse
                .function
                .sample_into(&points, &mut from_coarse[..len]);
            fine.solution
                .function
                .sample_into(&points, &mut from_fine[..len]);
            for (c, f) in from_coarse[..len]
                .chunks_exact(q * n)
                .zip(from_fine[..len].chunks_exact(q * n))
            {
                for &i in controlled {
                    let size = (0..q).fold(0.0f64, |m, j| m.max(f[j * n + i].abs()));
                    for j in 0..q {
                        global = global.max(scaled(c[j * n + i] - f[j * n + i], size));
                    }
                }
            }
        }
        let mut parameter_errors = Vec::with_capacity(coarse.function.params.len());
        for (c, f) in coarse
            .function
            .params
            .iter()
            .zip(&fine.solution.function.params)
        {
            global = global.max(scaled(c - f, *f));
            parameter_errors.push(((c - f).abs() - noise).max(0.0) * factor);
        }
        let mut solution = fine.solution;
        solution.max_error = global;
        solution.parameter_errors = parameter_errors;
        solution.verified = (global <= 1.0).then_some(Verification {
            rtol: opts.rtol,
            atol: opts.atol,
        });
        if let Some(last) = stats.mesh_history.last_mut() {
            last.max_error = Some(global);
            last.accepted = global <= 1.0;
        }
        Ok((solution, global))
    }

    fn workspace(
        &mut self,
        dims: Dims,
        opts: &SolverOptions,
        mesh: &[f64],
    ) -> Result<&mut Collocation, SolveError> {
        let big_n = mesh.len() - 1;
        // The smallest workspace that holds the mesh.
        let found = self
            .workspaces
            .iter()
            .enumerate()
            .filter(|(_, w)| w.dims == dims && w.scheme == opts.scheme && w.capacity() >= big_n)
            .min_by_key(|(_, w)| w.capacity())
            .map(|(i, _)| i);
        let mut colloc = match found {
            Some(i) => {
                let mut w = self.workspaces.remove(i);
                w.resize(mesh)?;
                w
            }
            None => {
                // The passes' costs measured so far carry over: a new
                // workspace mostly serves the same problem on a finer mesh.
                let gates = self
                    .workspaces
                    .first()
                    .map_or_else(|| Gates::new(opts.threading), |w| w.gates.clone());
                // Evict before allocating, so that no more than the cached
                // number of workspaces ever coexist.
                self.workspaces.truncate(CACHED_WORKSPACES - 1);
                Collocation::new(dims, opts.scheme, mesh.to_vec(), gates)?
            }
        };
        colloc.gates.set_threading(opts.threading);
        self.workspaces.insert(0, colloc);
        self.workspaces.truncate(CACHED_WORKSPACES);
        self.workspaces
            .first_mut()
            .ok_or_else(|| SolveError::InvalidMesh("workspace unavailable".into()))
    }

    fn pass(
        &mut self,
        problem: &dyn BvpProblem,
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
        let jacobians_before = stats.jacobian_evaluations;
        let report = newton(problem, colloc, x, lambda, opts, &mut res, stats)?;
        let mut record = MeshRecord {
            intervals,
            newton_iterations: report.iterations,
            jacobian_evaluations: stats.jacobian_evaluations - jacobians_before,
            max_error: None,
            max_local_error: None,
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
        let est = if opts.error_control == ErrorControl::Unmeasured {
            ErrorEstimate {
                local: vec![f64::NAN; intervals],
                max_local: f64::NAN,
            }
        } else {
            estimate(problem, colloc, x, &ypp, lambda, opts)?
        };
        let parameter_derivative = if opts.parameter_derivative {
            Some(Box::new(lambda_derivative(colloc, x)?))
        } else {
            None
        };
        let bc_residual = res.bc_norm();
        let bc_ok = bc_residual <= opts.bc_tol;
        record.max_local_error = (!est.max_local.is_nan()).then_some(est.max_local);
        stats.mesh_history.push(record);
        let solution = Solution {
            scheme: opts.scheme,
            lambda,
            function: PiecewisePolynomial {
                dims,
                mesh: mesh.to_vec(),
                y: x.y.clone(),
                yp: colloc.node_f().to_vec(),
                ypp,
                params: x.params.clone(),
            },
            interval_errors: est.local,
            max_error: est.max_local,
            parameter_errors: Vec::new(),
            bc_residual,
            verified: None,
            newton_determinant: colloc.determinant(),
            parameter_derivative,
            stats: SolveStats::default(),
        };
        let max_local = solution.max_error;
        Ok(Pass {
            solution,
            max_local,
            bc_ok,
        })
    }
}

/// ∂(y, p)/∂λ of the converged iterate `x` on the workspace's mesh, with a
/// cubic Hermite interpolant (the second derivatives of the quintic are
/// not at hand).
fn lambda_derivative(
    colloc: &mut Collocation,
    x: &Iterate,
) -> Result<PiecewisePolynomial, SolveError> {
    let dims = colloc.dims;
    let n = dims.n;
    let delta = colloc.lambda_derivative(x)?;
    let mut yp = vec![0.0; delta.y.len()];
    for (k, out) in yp.chunks_exact_mut(n).enumerate() {
        colloc.lambda_derivative_slope(k, &delta.y[k * n..(k + 1) * n], &delta.params, out);
    }
    Ok(PiecewisePolynomial {
        dims,
        mesh: colloc.mesh.clone(),
        y: delta.y,
        yp,
        ypp: Vec::new(),
        params: delta.params,
    })
}

/// The iterate of `sol` on `mesh`: its values at the nodes and at the
/// interior stages of `scheme`.
pub(crate) fn resample(sol: &Solution, mesh: &[f64], scheme: crate::scheme::Scheme) -> Iterate {
    let tab = scheme.tableau();
    let y = sol.sample(mesh);
    // The interior stages, in increasing order within each interval.
    let c = &tab.c[1..tab.stages() - 1];
    let points: Vec<f64> = mesh
        .windows(2)
        .flat_map(|w| c.iter().map(move |cj| w[0] + cj * (w[1] - w[0])))
        .collect();
    let stages = sol.sample(&points);
    Iterate {
        y,
        stages,
        params: sol.function.params.clone(),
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

fn finish(mut sol: Solution, stats: &SolveStats, start: Instant) -> Solution {
    sol.stats = stats.clone();
    sol.stats.seconds = start.elapsed().as_secs_f64();
    sol
}

fn attach(
    e: SolveError,
    best: Option<Box<Solution>>,
    stats: &SolveStats,
    start: Instant,
) -> SolveError {
    let with_stats = |b: Option<Box<Solution>>| b.map(|s| Box::new(finish(*s, stats, start)));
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

#[cfg(test)]
mod tests {
    use crate::{
        from_closures, uniform_mesh, Dims, ErrorControl, InitialGuess, Scheme, SolveError,
        SolverOptions,
    };

    fn bratu_on_fixed_mesh(
        control: ErrorControl,
        adapt_mesh: bool,
    ) -> Result<crate::Solution, SolveError> {
        let bratu = from_closures(
            Dims { n: 2, n_params: 0 },
            (0.0, 1.0),
            |_s, y, _p, lambda, f| {
                f[0] = y[1];
                f[1] = -lambda * y[0].exp();
            },
            |ya, yb, _p, _lambda, g| {
                g[0] = ya[0];
                g[1] = yb[0];
            },
        );
        let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
        crate::solve(
            &bratu,
            1.0,
            InitialGuess::Function {
                mesh: uniform_mesh(0.0, 1.0, 12),
                y: &zero,
                params: vec![],
            },
            &SolverOptions {
                adapt_mesh,
                error_control: control,
                ..SolverOptions::with_tolerance(Scheme::Order6, 1e-8)
            },
        )
    }

    #[test]
    fn an_unmeasured_solve_is_the_measured_one_without_its_indicators() {
        let measured = bratu_on_fixed_mesh(ErrorControl::Residual, false).unwrap();
        let unmeasured = bratu_on_fixed_mesh(ErrorControl::Unmeasured, false).unwrap();
        assert_eq!(measured.function.y, unmeasured.function.y);
        assert_eq!(measured.function.ypp, unmeasured.function.ypp);
        assert!(measured.max_error.is_finite() && measured.max_error > 0.0);
        assert!(unmeasured.max_error.is_nan());
        assert_eq!(unmeasured.interval_errors.len(), 12);
        assert!(unmeasured.interval_errors.iter().all(|e| e.is_nan()));
        assert_eq!(unmeasured.stats.mesh_history[0].max_local_error, None);
    }

    #[test]
    fn an_adaptive_solve_cannot_be_unmeasured() {
        match bratu_on_fixed_mesh(ErrorControl::Unmeasured, true) {
            Err(SolveError::InvalidOption { name, .. }) => assert_eq!(name, "error_control"),
            other => panic!(
                "expected InvalidOption, got {:?}",
                other.map(|s| s.max_error)
            ),
        }
    }
}
