//! Events on a step's segment of the branch: turning points (folds in λ,
//! AUTO's LP), simple branch points (AUTO's BP), cusps on a fold curve, λ
//! reaching a value (AUTO's UZ), a monitor reaching a value
//! (BifurcationKit's events), each optionally stopping the run there.
//!
//! Between the point (y_j, λ_j) and the next one, the branch is the family
//! of solutions of the sweep problem (D.14) through (y_j, λ_j) along t_j,
//! parameterized by σ (the hyperplanes are transversal to the branch there,
//! also at a fold in λ). On this family the pseudo-arclength tangent (C.12)
//! with t_{j-1} = t_j is exactly d(y, p, λ)/dσ (differentiate (D.13) in σ),
//! so its τ is dλ/dσ: a fold is a root of τ(σ), a branch point one of
//! det[H_x; t_jᵀ](σ) on a fixed mesh that resolves the linearization (the
//! mesh [`crate::branch_point`]'s test function adapts), a λ event a root
//! of λ(σ) − λ_u and a monitor event one of m(x(σ)) − m_u. Each is found by the
//! Illinois variant of regula falsi on a bracket from the step's samples,
//! every evaluation a solve of (D.14) checked for continuity. A fold
//! whose λ the verification estimates to be less accurate than a fraction
//! of the tolerances ([`LocationOptions::refinement_factor`]) is then
//! located again by secant steps in σ with the solves held to that
//! fraction.

use bvp_core::{
    BvpProblem, Dims, ErrorControl, InitialGuess, Solution, SolveError, Solver, SolverOptions,
};
use serde::{Deserialize, Serialize};

use crate::augment::strip;
use crate::branch_point::test_function;
use crate::continuity::StepGeometry;
use crate::inner_product::{combination_norm, PointView};
use crate::rules::{predicting, scaled, StepFailure, StepRules};
use crate::sweep::{solve_at, sweep_solve_options, Sample};
use crate::tangent::Tangent;
use crate::tangent_problem::{bordered_determinant, pseudo_arclength_tangent};

/// What an event watches for.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum EventKind {
    /// λ reaches the value (AUTO's UZ on λ). The located point lies at
    /// that λ exactly.
    Lambda(f64),
    /// The monitor of this name (see `Continuation::monitor`) reaches the
    /// value.
    Monitor {
        /// The monitor's name.
        name: String,
        /// The value.
        value: f64,
    },
    /// τ = dλ/ds changes sign: a turning point (fold) in λ.
    TurningPoint,
    /// The sign of det[H_x; tᵀ] changes while τ keeps its own: a simple
    /// branch point (AUTO's BP), where another branch crosses this one.
    /// The located point carries the other branch's direction
    /// ([`crate::BranchPoint::null_direction`]) for
    /// [`crate::Continuation::switch_branch`].
    Bifurcation,
    /// On a fold curve (the branch of a [`crate::FoldCurve`] problem, whose
    /// λ is the second parameter μ): μ turns, τ = dμ/ds changes sign, where
    /// two turning points of the one-parameter problem merge.
    Cusp,
}

/// A special point to locate on the branch whenever a step crosses it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// What to watch for.
    pub kind: EventKind,
    /// Whether the run stops at the located point, which then ends the
    /// branch.
    pub stop: bool,
}

impl Event {
    /// λ reaching `value`.
    pub fn lambda(value: f64) -> Self {
        Self {
            kind: EventKind::Lambda(value),
            stop: false,
        }
    }

    /// The monitor `name` reaching `value`.
    pub fn monitor(name: &str, value: f64) -> Self {
        Self {
            kind: EventKind::Monitor {
                name: name.to_string(),
                value,
            },
            stop: false,
        }
    }

    /// Turning points in λ.
    pub fn turning_points() -> Self {
        Self {
            kind: EventKind::TurningPoint,
            stop: false,
        }
    }

    /// Simple branch points.
    pub fn bifurcations() -> Self {
        Self {
            kind: EventKind::Bifurcation,
            stop: false,
        }
    }

    /// Cusps of a fold curve.
    pub fn cusps() -> Self {
        Self {
            kind: EventKind::Cusp,
            stop: false,
        }
    }

    /// The same event, stopping the run where it is located.
    pub fn and_stop(mut self) -> Self {
        self.stop = true;
        self
    }
}

/// Tolerances and budgets of event location, with measured defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LocationOptions {
    /// The bracket in σ is narrowed to this fraction of the step's σ (or to
    /// this σ when the step is shorter than 1). Default 1e-12.
    pub sigma_tolerance: f64,
    /// A turning point is located when |τ| of the normalized tangent at
    /// the located point is below this. Default 1e-10.
    pub turning_point_tolerance: f64,
    /// A λ or monitor event is located when the value is within this
    /// fraction of max(1, |value|). Default 1e-13.
    pub value_tolerance: f64,
    /// Most regula-falsi iterations per event. Default 80.
    pub max_iterations: usize,
    /// Most solves when a σ (or, for a λ event's final solve, a λ) cannot
    /// be reached from the samples in one solve and is approached in
    /// halving steps. Default 16.
    pub approach_attempts: usize,
    /// When the solver verifies the global error, the solves that narrow a
    /// λ event's bracket hold their residual indicators to this multiple
    /// of its tolerances instead (rtol and atol scaled alike), as a
    /// sweep's sub-steps do ([`crate::SubstepOptions::tolerance_factor`],
    /// whose samples the bracket starts from): its point only starts the
    /// verified solve at λ_u. Default 64.
    #[serde(default = "default_bracket_tolerance_factor")]
    pub bracket_tolerance_factor: f64,
    /// A turning point (or cusp) located at the solver's tolerances is
    /// located again, by secant steps in σ from there, with the solves'
    /// rtol and atol scaled by this factor: the fold's λ is what a user
    /// wants of it, and at the branch's tolerances it is only as accurate
    /// as every other point. Skipped when the verification's estimate of
    /// λ's error at the located point ([`bvp_core::Solution::parameter_errors`])
    /// is already within the scaled tolerances. Costs a few solves on a
    /// finer mesh per fold, which may grow to the solver's `max_intervals`
    /// (past [`crate::WorkBudget::mesh_growth`], the cap on a step's
    /// solves); when the refinement cannot finish (a solve
    /// fails, a step leaves the bracket) the point located at the solver's
    /// tolerances is kept, with a note. In (0, 1]; 1 turns the refinement
    /// off. Default 1e-3.
    #[serde(default = "default_refinement_factor")]
    pub refinement_factor: f64,
}

fn default_bracket_tolerance_factor() -> f64 {
    64.0
}

fn default_refinement_factor() -> f64 {
    1e-3
}

impl Default for LocationOptions {
    fn default() -> Self {
        Self {
            sigma_tolerance: 1e-12,
            turning_point_tolerance: 1e-10,
            value_tolerance: 1e-13,
            max_iterations: 80,
            approach_attempts: 16,
            bracket_tolerance_factor: default_bracket_tolerance_factor(),
            refinement_factor: default_refinement_factor(),
        }
    }
}

/// What to locate.
#[derive(Clone, Copy)]
pub(crate) enum Target<'m> {
    /// λ(σ) = λ_u.
    Lambda(f64),
    /// τ(σ) = dλ/dσ = 0.
    Fold,
    /// det[H_x; t_jᵀ](σ) = 0 on one mesh that resolves the linearization.
    Bifurcation,
    /// m(x(σ)) = value.
    Monitor(&'m dyn Fn(&Solution) -> f64, f64),
}

/// A located special point.
pub(crate) struct Located {
    pub sigma: f64,
    pub point: Solution,
    pub lambda: f64,
    /// The unit tangent at the point, oriented along the step's (at a
    /// branch point, where it is not unique, the step's own).
    pub tangent: Tangent,
    /// At a branch point, the null function of [H_x; t_jᵀ] there.
    pub null_direction: Option<Tangent>,
    pub newton_iterations: usize,
    pub evaluations: usize,
    /// What the location noticed: a fold whose refinement stopped.
    pub notes: Vec<String>,
}

struct Ctx<'a, 'r, 'g> {
    problem: &'a dyn BvpProblem,
    base: &'a Solution,
    tangent: &'a Tangent,
    rules: &'a StepRules<'r, 'g>,
    options: &'a LocationOptions,
    solver: &'a mut Solver,
    samples: Vec<Sample>,
    /// The factor on the solver's rtol and atol of each verified solve.
    tolerance_factor: f64,
    iterations: usize,
    /// Successful solves.
    solves: usize,
    /// Whether each solve along σ is verified with the solver's own error
    /// control. A λ event's bracket is not: its point is the start of a
    /// verified solve at λ_u, and its samples only predict.
    verified: bool,
    /// For a branch point: the mesh every determinant is computed on, and
    /// ln|det| at the step's start, which scales them.
    determinant_mesh: Option<(Vec<f64>, f64)>,
}

impl Ctx<'_, '_, '_> {
    /// The target's function g at an augmented sample, and its λ.
    fn value(&mut self, target: Target<'_>, sol: &Solution) -> Result<(f64, f64), SolveError> {
        let d = self.problem.dims();
        let (point, lambda) = strip(sol, d, None);
        Ok(match target {
            Target::Lambda(l) => (lambda - l, lambda),
            // τ of (C.12) bordered by t_j is dλ/dσ (the module's notes),
            // which a solve along σ carries in its derivative, from its
            // last factorization; a sample without one (the step's base)
            // gets its tangent solved.
            Target::Fold => {
                let carried = sol
                    .parameter_derivative
                    .as_deref()
                    .and_then(|derivative| derivative.params.get(d.n_params).copied());
                let tau = match carried {
                    Some(tau) => tau,
                    None => {
                        pseudo_arclength_tangent(self.problem, &point, self.tangent, self.solver)?
                            .tau
                    }
                };
                (tau, lambda)
            }
            Target::Bifurcation => {
                let (mesh, reference) = match &self.determinant_mesh {
                    Some(m) => m,
                    None => {
                        // The test function's adapted mesh resolves the
                        // linearization's near-null function.
                        let (_, z) =
                            test_function(self.problem, &point, self.tangent, self.solver)?;
                        let mesh = z.function.mesh;
                        let det = bordered_determinant(
                            self.problem,
                            &point,
                            self.tangent,
                            &mesh,
                            self.solver,
                        )?;
                        self.determinant_mesh.insert((mesh, det.log_abs))
                    }
                };
                let det =
                    bordered_determinant(self.problem, &point, self.tangent, mesh, self.solver)?;
                (
                    f64::from(det.sign) * (det.log_abs - *reference).exp(),
                    lambda,
                )
            }
            Target::Monitor(m, value) => (m(&point) - value, lambda),
        })
    }

    /// Solves (D.14) at σ, checked for continuity with the samples around
    /// it. When that fails from the samples' prediction (the sweep's
    /// sub-steps can be far apart where the branch bends fast), σ is
    /// approached from the nearest sample below in steps that halve after a
    /// failure, each accepted one becoming a sample that improves the next
    /// prediction ([`approach`]).
    fn solve(&mut self, sigma: f64) -> Result<Solution, StepFailure> {
        let first = match self.solve_once(sigma) {
            Ok(sol) => return Ok(sol),
            Err(e) => e,
        };
        let below = self
            .samples
            .iter()
            .map(|s| s.sigma)
            .filter(|&s| s < sigma)
            .fold(f64::NEG_INFINITY, f64::max);
        if !below.is_finite() {
            return Err(first);
        }
        let attempts = self.options.approach_attempts;
        approach(below, sigma, attempts, |at| self.solve_once(at).ok()).ok_or(first)
    }

    fn solve_once(&mut self, sigma: f64) -> Result<Solution, StepFailure> {
        let mut options =
            sweep_solve_options(self.solver.options(), self.rules, self.base.n_intervals());
        if !self.verified && options.error_control == ErrorControl::GlobalError {
            options = predicting(&options, self.options.bracket_tolerance_factor);
        } else if self.tolerance_factor != 1.0 {
            // A refinement is a few solves, not a chain of sub-steps whose
            // meshes could compound, so it may use the solver's whole
            // mesh limit.
            options = SolverOptions {
                max_intervals: self.solver.options().max_intervals,
                ..scaled(&options, self.tolerance_factor)
            };
        }
        let (sol, _) = solve_at(
            self.problem,
            self.base,
            self.tangent,
            &self.samples,
            sigma,
            self.rules,
            self.solver,
            &options,
        )?;
        self.iterations += sol.stats.newton_iterations;
        self.solves += 1;
        let pos = self.samples.partition_point(|s| s.sigma < sigma);
        self.samples.insert(
            pos,
            Sample {
                sigma,
                solution: sol.clone(),
            },
        );
        Ok(sol)
    }
}

/// Locates `target` on the step from `base` along `tangent` whose samples
/// (σ increasing) are `samples`, within a bracket of samples whose values
/// have opposite signs; returns None when no sign change is found.
#[allow(clippy::too_many_arguments)]
pub(crate) fn locate(
    problem: &dyn BvpProblem,
    base: &Solution,
    tangent: &Tangent,
    samples: &[Sample],
    target: Target<'_>,
    rules: &StepRules<'_, '_>,
    options: &LocationOptions,
    solver: &mut Solver,
) -> Result<Option<Located>, StepFailure> {
    if samples.len() < 2 {
        return Ok(None);
    }
    let sigma_end = samples[samples.len() - 1].sigma;
    let sigma_tol = options.sigma_tolerance * sigma_end.max(1.0);
    let value_tol = match target {
        Target::Lambda(l) => options.value_tolerance * l.abs().max(1.0),
        Target::Monitor(_, v) => options.value_tolerance * v.abs().max(1.0),
        Target::Fold => options.turning_point_tolerance,
        // Relative to the bracket's values below.
        Target::Bifurcation => options.turning_point_tolerance,
    };
    let mut ctx = Ctx {
        problem,
        base,
        tangent,
        rules,
        options,
        solver,
        samples: samples.to_vec(),
        tolerance_factor: 1.0,
        iterations: 0,
        solves: 0,
        verified: !matches!(target, Target::Lambda(_)),
        determinant_mesh: None,
    };
    let solve_error = StepFailure::Solve;
    // Bracket: consecutive samples with a sign change of the target's
    // function; for a fold, around the λ-extremal sample, widened to all
    // samples if that fails.
    let lambdas: Vec<f64> = samples.iter().map(Sample::lambda).collect();
    let mut candidates: Vec<(usize, usize)> = Vec::new();
    match target {
        // A branch point is bracketed by the step's ends (two within one
        // step cancel).
        Target::Bifurcation => candidates.push((0, samples.len() - 1)),
        Target::Lambda(_) | Target::Monitor(..) => {
            let mut values = Vec::with_capacity(samples.len());
            for s in samples {
                values.push(ctx.value(target, &s.solution).map_err(solve_error)?.0);
            }
            for k in 0..samples.len() - 1 {
                if values[k] * values[k + 1] <= 0.0 {
                    candidates.push((k, k + 1));
                }
            }
        }
        Target::Fold => {
            let sense = if lambdas[1] >= lambdas[0] { 1.0 } else { -1.0 };
            let mut best = 0;
            for k in 0..samples.len() {
                if sense * lambdas[k] > sense * lambdas[best] {
                    best = k;
                }
            }
            let lo = best.saturating_sub(1);
            let hi = (best + 1).min(samples.len() - 1);
            candidates.push((lo, hi));
            candidates.push((0, samples.len() - 1));
        }
    }
    let mut found = None;
    for (lo, hi) in candidates {
        let (sa, sb) = (samples[lo].sigma, samples[hi].sigma);
        let (ga, la) = ctx
            .value(target, &samples[lo].solution)
            .map_err(solve_error)?;
        let (gb, lb) = ctx
            .value(target, &samples[hi].solution)
            .map_err(solve_error)?;
        let at_sample = |k: usize, sigma: f64, lambda: f64| Root {
            sigma,
            solution: samples[k].solution.clone(),
            lambda,
            bracket: (sa, sb),
            slope: (gb - ga) / (sb - sa),
        };
        if ga == 0.0 {
            found = Some(at_sample(lo, sa, la));
            break;
        }
        if gb == 0.0 {
            found = Some(at_sample(hi, sb, lb));
            break;
        }
        if ga * gb > 0.0 {
            continue;
        }
        let value_tol = match target {
            Target::Bifurcation => value_tol * ga.abs().max(gb.abs()),
            _ => value_tol,
        };
        found = Some(illinois(
            &mut ctx,
            target,
            (sa, ga),
            (sb, gb),
            sigma_tol,
            value_tol,
        )?);
        break;
    }
    let Some(mut root) = found else {
        return Ok(None);
    };
    let mut notes = Vec::new();
    if matches!(target, Target::Fold) && needs_refinement(&root, problem.dims(), &ctx) {
        match refine(&mut ctx, samples, &root, sigma_tol, value_tol) {
            Ok(refined) => root = refined,
            Err(reason) => notes.push(format!(
                "turning point kept at the solver's tolerances: its refinement at {:e} times them {reason}",
                options.refinement_factor
            )),
        }
    }
    let mut iterations = ctx.iterations;
    let Root {
        sigma,
        solution: sol,
        lambda,
        ..
    } = root;
    let (mut point, _) = strip(&sol, problem.dims(), None);
    let mut lambda = lambda;
    if let Target::Lambda(l) = target {
        let mut exact_found = false;
        // The bracketed point lies on the branch to the accuracy of the
        // solves along σ, whose meshes differ from one evaluation to the
        // next; the user asked for λ = λ_u exactly, so finish with a solve
        // of the problem itself at λ_u from it (τ ≠ 0 here, so λ is a
        // valid local parameter), kept only if it moved by less than the
        // distance limit times the spacing of the samples around it.
        let spacing = nearest_spacing(&ctx.samples, sigma).map_err(solve_error)?;
        let attempts = options.approach_attempts;
        if let Some(exact) = march(
            problem,
            ctx.solver,
            point.clone(),
            l,
            attempts,
            &mut iterations,
        ) {
            let moved = combination_norm(&[
                (1.0, PointView::new(&exact.function, l)),
                (-1.0, PointView::new(&point.function, lambda)),
            ])
            .map_err(solve_error)?;
            let noise = ctx.rules.noise(ctx.solver, &sol).map_err(solve_error)?;
            let geometry = StepGeometry {
                distance_ratio: (moved - noise).max(0.0) / spacing,
                angle_degrees: 0.0,
            };
            if geometry.verdict(ctx.rules.continuity).is_ok() {
                point = exact;
                lambda = l;
                exact_found = true;
            }
        }
        if !exact_found {
            // The bracket's point is reported instead, so it is solved
            // again, verified as every other event's point is, predicted
            // and checked for continuity from the step's own samples: the
            // bracket's unverified ones lie too close together to measure
            // a move against.
            ctx.samples = samples.to_vec();
            ctx.verified = true;
            let before = ctx.iterations;
            let verified = ctx.solve(sigma)?;
            iterations += ctx.iterations - before;
            (point, lambda) = strip(&verified, problem.dims(), None);
        }
    }
    point.lambda = lambda;
    let evaluations = ctx.solves;
    if let Target::Bifurcation = target {
        // [H_x; t_jᵀ] is singular here, so the tangent problem bordered by
        // t_j is too: the step's tangent stands in, and the test function's
        // solution is the other branch's direction.
        let (_, mut null) =
            test_function(problem, &point, tangent, ctx.solver).map_err(solve_error)?;
        let norm = null.norm().map_err(solve_error)?;
        null.scale(1.0 / norm);
        return Ok(Some(Located {
            sigma,
            point,
            lambda,
            tangent: Tangent {
                determinant_sign: None,
                ..tangent.clone()
            },
            null_direction: Some(null),
            newton_iterations: iterations,
            evaluations,
            notes,
        }));
    }
    // The unit tangent at the located point, oriented along the step's: its
    // τ (zero at a fold, to the location's accuracy) and the sign of the
    // bordered determinant.
    let mut t =
        pseudo_arclength_tangent(problem, &point, tangent, ctx.solver).map_err(solve_error)?;
    let kappa = t.norm().map_err(solve_error)?;
    t.scale(1.0 / kappa);
    Ok(Some(Located {
        sigma,
        point,
        lambda,
        tangent: t,
        null_direction: None,
        newton_iterations: iterations,
        evaluations,
        notes,
    }))
}

/// The distance from the sample at `sigma` to its nearest neighbour among
/// `samples` (σ increasing).
fn nearest_spacing(samples: &[Sample], sigma: f64) -> Result<f64, SolveError> {
    let k = samples
        .iter()
        .position(|s| s.sigma == sigma)
        .unwrap_or_else(|| {
            samples
                .partition_point(|s| s.sigma < sigma)
                .min(samples.len() - 1)
        });
    let mut best = f64::INFINITY;
    for j in [k.wrapping_sub(1), k + 1] {
        if let Some(other) = samples.get(j) {
            let d = combination_norm(&[
                (1.0, PointView::augmented(&samples[k].solution.function)),
                (-1.0, PointView::augmented(&other.solution.function)),
            ])?;
            best = best.min(d);
        }
    }
    Ok(best)
}

/// Steps from `from` to `target`: the step starts at half the distance and
/// halves after a failed `attempt`; it doubles after a success only until
/// the first failure, whose step size is then known to be too long. Returns
/// the result of the attempt at `target` itself, or None after `attempts`
/// tries.
fn approach<T>(
    from: f64,
    target: f64,
    attempts: usize,
    mut attempt: impl FnMut(f64) -> Option<T>,
) -> Option<T> {
    let mut at = from;
    let mut step = 0.5 * (target - from);
    let mut grow = true;
    for _ in 0..attempts {
        let next = if step.abs() >= (target - at).abs() {
            target
        } else {
            at + step
        };
        match attempt(next) {
            Some(result) if next == target => return Some(result),
            Some(_) => {
                at = next;
                if grow {
                    step *= 2.0;
                }
            }
            None => {
                step *= 0.5;
                grow = false;
            }
        }
    }
    None
}

/// Solves the problem at λ = `target` from `from` (a solution at nearby λ):
/// directly, else by [`approach`] in λ. A bracket can end short of λ_u
/// where the branch changes fast in y but slowly in λ, and one Newton solve
/// from there may not reach it.
fn march(
    problem: &dyn BvpProblem,
    solver: &mut Solver,
    from: Solution,
    target: f64,
    attempts: usize,
    iterations: &mut usize,
) -> Option<Solution> {
    if let Ok(sol) = solver.solve(problem, target, InitialGuess::Solution(&from)) {
        *iterations += sol.stats.newton_iterations;
        return Some(sol);
    }
    let mut at = from;
    approach(at.lambda, target, attempts, |lambda| {
        let sol = solver
            .solve(problem, lambda, InitialGuess::Solution(&at))
            .ok()?;
        *iterations += sol.stats.newton_iterations;
        at = sol;
        Some(())
    })?;
    Some(at)
}

/// A root of the target's function g(σ) on a step.
struct Root {
    sigma: f64,
    solution: Solution,
    lambda: f64,
    /// The bracket it was found in.
    bracket: (f64, f64),
    /// dg/dσ, from the last two evaluations.
    slope: f64,
}

/// Whether the fold `root` is to be refined: its λ's estimated error,
/// where the solve that found it verified one, exceeds the refined
/// tolerances.
fn needs_refinement(root: &Root, d: Dims, ctx: &Ctx<'_, '_, '_>) -> bool {
    let factor = ctx.options.refinement_factor;
    if factor >= 1.0 {
        return false;
    }
    let o = ctx.solver.options();
    let target = factor * (o.atol + o.rtol * root.lambda.abs());
    root.solution
        .parameter_errors
        .get(d.n_params)
        .is_none_or(|&e| e > target)
}

/// Most secant steps of [`refine`]: it starts within the accuracy of the
/// solver's tolerances of the root, where the secant converges
/// superlinearly, so more means it has lost the root.
const REFINEMENT_STEPS: usize = 8;

/// Locates `root` (a fold, found with the solver's tolerances) again with
/// the tolerances scaled by [`LocationOptions::refinement_factor`]: secant
/// steps in σ from it, within its bracket. The first solve is predicted
/// from the step's own samples, since the bracket's lie at the root itself;
/// each next one from the refined solves too, whose meshes it starts from.
/// Fails, saying why, when a solve fails or a step leaves the bracket or
/// the budget.
fn refine(
    ctx: &mut Ctx<'_, '_, '_>,
    samples: &[Sample],
    root: &Root,
    sigma_tol: f64,
    value_tol: f64,
) -> Result<Root, String> {
    ctx.samples = samples.to_vec();
    ctx.tolerance_factor = ctx.options.refinement_factor;
    let (lo, hi) = root.bracket;
    let mut sigma = root.sigma;
    let mut slope = root.slope;
    let mut previous: Option<(f64, f64)> = None;
    let mut refined = Err(format!("took {REFINEMENT_STEPS} steps"));
    for _ in 0..REFINEMENT_STEPS {
        let solution = match ctx.solve_once(sigma) {
            Ok(solution) => solution,
            Err(e) => {
                refined = Err(format!("failed at σ = {sigma:e}: {e}"));
                break;
            }
        };
        let (g, lambda) = match ctx.value(Target::Fold, &solution) {
            Ok(value) => value,
            Err(e) => {
                refined = Err(format!("found no τ at σ = {sigma:e}: {e}"));
                break;
            }
        };
        if let Some((s, gs)) = previous {
            if g != gs {
                slope = (g - gs) / (sigma - s);
            }
        }
        let next = sigma - g / slope;
        let converged = g.abs() <= value_tol || (next - sigma).abs() <= sigma_tol;
        if converged {
            refined = Ok(Root {
                sigma,
                solution,
                lambda,
                bracket: root.bracket,
                slope,
            });
            break;
        }
        if !(next > lo && next < hi) {
            refined = Err(format!(
                "left the bracket [{lo:e}, {hi:e}] for σ = {next:e}"
            ));
            break;
        }
        previous = Some((sigma, g));
        sigma = next;
    }
    ctx.tolerance_factor = 1.0;
    refined
}

/// Illinois regula falsi on g(σ) with g(a)·g(b) < 0.
fn illinois(
    ctx: &mut Ctx<'_, '_, '_>,
    target: Target<'_>,
    (mut a, mut ga): (f64, f64),
    (mut b, mut gb): (f64, f64),
    sigma_tol: f64,
    value_tol: f64,
) -> Result<Root, StepFailure> {
    let bracket = (a, b);
    let mut side = 0i8;
    // The last two evaluations, for the slope at the root.
    let mut last = [(a, ga), (b, gb)];
    let mut best: Option<Root> = None;
    for _ in 0..ctx.options.max_iterations.max(1) {
        let mut c = (a * gb - b * ga) / (gb - ga);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let sol = ctx.solve(c)?;
        let (g, lambda) = ctx.value(target, &sol).map_err(StepFailure::Solve)?;
        let done = g.abs() <= value_tol || (b - a) <= sigma_tol;
        last = [last[1], (c, g)];
        best = Some(Root {
            sigma: c,
            solution: sol,
            lambda,
            bracket,
            slope: (last[1].1 - last[0].1) / (last[1].0 - last[0].0),
        });
        if done {
            break;
        }
        if g * gb > 0.0 {
            b = c;
            gb = g;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            ga = g;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
    }
    best.ok_or(StepFailure::Solve(SolveError::InvalidOption {
        name: "location.max_iterations",
        value: 0.0,
        reason: "no iteration ran",
    }))
}

#[cfg(test)]
mod tests {
    use super::{approach, LocationOptions};

    #[test]
    fn options_saved_before_the_later_factors_read_back_with_their_defaults() {
        let mut saved = serde_json::to_value(LocationOptions::default()).unwrap_or_default();
        if let Some(fields) = saved.as_object_mut() {
            assert!(fields.remove("bracket_tolerance_factor").is_some());
            assert!(fields.remove("refinement_factor").is_some());
        }
        let read: LocationOptions = serde_json::from_value(saved).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(read, LocationOptions::default());
    }

    /// An attempt converges only within 0.15 of the last converged point,
    /// like Newton within its basin: the approach halves down to that and
    /// then walks, doubling as far as it may.
    #[test]
    fn approach_walks_within_the_convergence_radius() {
        let mut last = 0.0;
        let mut tries = Vec::new();
        let reached = approach(0.0, 1.0, 16, |x: f64| {
            tries.push(x);
            if (x - last).abs() <= 0.15 {
                last = x;
                Some(x)
            } else {
                None
            }
        });
        assert_eq!(reached, Some(1.0), "tries {tries:?}");
        assert!(tries.windows(2).all(|w| w[1] > 0.0 && w[1] <= 1.0));
        let mut last = 0.0;
        let starved = approach(0.0, 1.0, 4, |x: f64| {
            ((x - last).abs() <= 0.15).then(|| {
                last = x;
                x
            })
        });
        assert_eq!(starved, None);
    }
}
