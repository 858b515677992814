//! The monotone-σ sub-solver of Algorithm 2 (line 14), in the manner of
//! ACDC/ACDCC: σ of the sweep problem (D.14) increases from 0 towards
//! σ_max(j) in adaptive sub-steps, each predicted along the path's
//! derivative and checked for continuity, until σ_max, a turning point in
//! σ, or the step floor.

use bvp_core::{
    BvpProblem, ErrorControl, InitialGuess, PiecewisePolynomial, Solution, SolveError, Solver,
    SolverOptions,
};
use serde::{Deserialize, Serialize};

use crate::augment::{lift, strip};
use crate::continuity::{After, ContinuityOptions, StepGeometry};
use crate::error::{at_least_one, positive, ContinuationError};
use crate::inner_product::{combination_norm, PointView};
use crate::predictor::start_mesh;
use crate::rules::{predicting, StepFailure, StepRules};
use crate::sweep_problem::SweepProblem;
use crate::tangent::Tangent;

/// Options of the monotone-σ sub-solver (the ACDC role in Algorithm 2).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SubstepOptions {
    /// First Δσ of the first sweep, as a fraction of σ_max(1). Later sweeps
    /// start from the last accepted Δσ of the previous one. Default 0.1.
    pub initial_fraction: f64,
    /// Δσ floor as a fraction of σ_max(j): below it the sweep stops with its
    /// last accepted point. Default 1e-6.
    pub min_fraction: f64,
    /// Δσ growth after an easy sub-step (see `fast_jacobians`). With the
    /// continuity checks on, an accepted sub-step's Δσ also changes by at
    /// most what would bring its measured turn and distance ratio to 0.8 of
    /// their limits (but never below `shrink`), so that the next sub-step
    /// is not rejected for growing past them. Default 2.
    pub grow: f64,
    /// Δσ reduction after a failed or rejected sub-step. Default 0.5.
    pub shrink: f64,
    /// A sub-step is easy when Newton on its first mesh needed at most this
    /// many Jacobian evaluations: the secant predictor was close enough for
    /// the chord iteration. Iteration counts would mislead here, since
    /// Jacobian reuse trades cheap extra iterations for factorizations, and
    /// mesh refinement adds iterations that say nothing about Δσ. Default 1.
    pub fast_jacobians: usize,
    /// Largest number of sub-steps (accepted or not) in one sweep; reaching
    /// it ends the sweep at its last accepted point. Default 400.
    pub max_substeps: usize,
    /// Most Newton iterations on one mesh of a sub-step. A sub-step whose
    /// Newton iteration has not converged by then is retried with a shorter
    /// Δσ, from a closer prediction: damped Newton far from the path costs
    /// more than the shorter sub-steps. Event location and the end point's
    /// verification keep the solver's own limit. Default 15.
    #[serde(default = "default_substep_newton_iterations")]
    pub max_newton_iterations: usize,
    /// Most damped Newton steps in a row in a sub-step, after which it is
    /// retried with a shorter Δσ. A damped step means the prediction lies
    /// outside the region where Newton takes full steps; the shorter
    /// sub-step starts inside it sooner than the damped iteration gets
    /// there. Default 3.
    #[serde(default = "default_substep_damped_steps")]
    pub max_damped_newton_steps: usize,
    /// When the solver verifies the global error, sub-steps hold their
    /// residual indicators to this multiple of its tolerances instead
    /// (rtol and atol scaled alike). Their points only carry the sweep
    /// along: the end point is solved again with the solver's own error
    /// control and tolerances, and event location makes its own solves.
    /// The indicators overstate the global error by O(1/h), so
    /// residual-controlled sub-steps at the tolerances themselves need
    /// about twice the intervals the end point's verification accepts.
    /// Under a residual control the sub-steps' points are the reported
    /// ones, and the factor is not applied. Default 64.
    #[serde(default = "default_substep_tolerance_factor")]
    pub tolerance_factor: f64,
}

fn default_substep_tolerance_factor() -> f64 {
    64.0
}

fn default_substep_newton_iterations() -> usize {
    15
}

fn default_substep_damped_steps() -> usize {
    3
}

impl SubstepOptions {
    pub(crate) fn validate(&self) -> Result<(), ContinuationError> {
        positive("substeps.initial_fraction", self.initial_fraction)?;
        positive("substeps.min_fraction", self.min_fraction)?;
        let bad = |name, value: f64, reason| {
            Err(ContinuationError::InvalidOption {
                name,
                value,
                reason,
            })
        };
        at_least_one("substeps.grow", self.grow)?;
        if !(self.shrink > 0.0 && self.shrink < 1.0) {
            return bad("substeps.shrink", self.shrink, "must lie in (0, 1)");
        }
        if self.max_substeps == 0 {
            return bad("substeps.max_substeps", 0.0, "must be at least 1");
        }
        if self.max_newton_iterations == 0 {
            return bad("substeps.max_newton_iterations", 0.0, "must be at least 1");
        }
        at_least_one("substeps.tolerance_factor", self.tolerance_factor)?;
        if self.max_damped_newton_steps == 0 {
            return bad(
                "substeps.max_damped_newton_steps",
                0.0,
                "must be at least 1",
            );
        }
        Ok(())
    }
}

impl Default for SubstepOptions {
    fn default() -> Self {
        Self {
            initial_fraction: 0.1,
            min_fraction: 1e-6,
            grow: 2.0,
            shrink: 0.5,
            fast_jacobians: 1,
            max_substeps: 400,
            max_newton_iterations: default_substep_newton_iterations(),
            max_damped_newton_steps: default_substep_damped_steps(),
            tolerance_factor: default_substep_tolerance_factor(),
        }
    }
}

/// Why a sweep ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SweepStop {
    /// σ reached σ_max(j).
    SigmaMax,
    /// A turning point in σ of (D.14): the path turned back in σ (its
    /// cosine with the tangent fell below
    /// [`crate::ContinuityOptions::fold_cosine`]), where ACDCC halts.
    SigmaFold,
    /// Δσ fell below its floor: no accepted solution just beyond.
    StepFloor,
    /// The Newton matrix became singular.
    Singular,
    /// The sub-step budget ran out.
    Budget,
    /// The last sub-step crossed the λ of an event that stops the run:
    /// nothing beyond it is needed.
    StopEvent,
}

/// A converged sub-step of a sweep.
#[derive(Clone, Debug)]
pub struct Sample {
    /// σ of the sub-step.
    pub sigma: f64,
    /// The augmented solution ([y, w], [p, λ]).
    pub solution: Solution,
}

impl Sample {
    /// λ, the last of the augmented parameters.
    pub(crate) fn lambda(&self) -> f64 {
        self.solution
            .function
            .params
            .last()
            .copied()
            .unwrap_or(f64::NAN)
    }
}

/// The diagnostics of one sweep.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SweepDiagnostics {
    /// Largest distance ratio of the accepted sub-steps.
    pub max_distance_ratio: f64,
    /// Largest angle between successive secants of the accepted sub-steps,
    /// degrees.
    pub max_angle_degrees: f64,
    /// Sub-steps that converged but failed the continuity checks.
    pub rejected: usize,
    /// The last rejection or solver failure, if any.
    pub last_failure: Option<String>,
    /// dσ/ds at the sweep's end, the cosine between the path there and the
    /// tangent it sweeps along (1 for a straight path, 0 at a turning point
    /// in σ).
    pub end_cosine: Option<f64>,
    /// Pairs of consecutive samples (σ before, σ after) between which the
    /// sign of the Newton determinant of (D.14) changed: a singular point
    /// of the bordered problem, such as a branch point, lies between.
    pub determinant_changes: Vec<[f64; 2]>,
    /// Whether the end point's mesh-halving verification succeeded (None
    /// when the solver does not verify).
    pub verified: Option<bool>,
}

/// The result of one sweep.
#[derive(Clone, Debug)]
pub struct SweepResult {
    /// Accepted sub-steps in increasing σ, starting with σ = 0 (the point
    /// y_j itself); the last one is the next branch point.
    pub samples: Vec<Sample>,
    /// Why it stopped.
    pub stop: SweepStop,
    /// Sub-steps tried (accepted, rejected and failed).
    pub substeps: usize,
    /// Newton iterations of all sub-solves.
    pub newton_iterations: usize,
    /// Last accepted Δσ (carried into the next sweep).
    pub last_step: f64,
    /// The continuity measurements.
    pub diagnostics: SweepDiagnostics,
}

/// Mesh, function and parameters of an initial guess.
pub(crate) type Guess<'s> = (Vec<f64>, Box<dyn Fn(f64, &mut [f64]) + 's>, Vec<f64>);

/// The predictor of a solve of (D.14) at some σ, from the sample nearest
/// in σ: along its derivative dx/dσ when its solve computed one (on the
/// σ = 0 sample that is the tangent t_j itself, since ⟨t_j, x − x_j⟩ = σ),
/// else along the secant of its neighbours.
pub(crate) enum Prediction<'s> {
    /// x_near + d x'(σ_near), the derivative an augmented solution.
    Derivative {
        near: &'s Sample,
        derivative: &'s PiecewisePolynomial,
        d: f64,
    },
    /// x_near + d t.
    Tangent {
        near: &'s Sample,
        tangent: &'s Tangent,
        d: f64,
    },
    /// x_near + r (x_near − x_other).
    Secant {
        near: &'s Sample,
        other: &'s Sample,
        r: f64,
    },
}

impl<'s> Prediction<'s> {
    /// The predictor at `sigma` from `samples`.
    pub fn new(samples: &'s [Sample], tangent: &'s Tangent, sigma: f64) -> Self {
        let mut i = 0;
        for (k, smp) in samples.iter().enumerate() {
            if (smp.sigma - sigma).abs() < (samples[i].sigma - sigma).abs() {
                i = k;
            }
        }
        let near = &samples[i];
        let d = sigma - near.sigma;
        if let Some(derivative) = near.solution.parameter_derivative.as_deref() {
            return Prediction::Derivative {
                near,
                derivative,
                d,
            };
        }
        if near.sigma == 0.0 {
            return Prediction::Tangent { near, tangent, d };
        }
        let other = if i > 0 {
            Some(&samples[i - 1])
        } else {
            samples.get(1)
        };
        match other {
            Some(o) if (o.sigma - near.sigma).abs() > 0.0 => Prediction::Secant {
                near,
                other: o,
                r: d / (near.sigma - o.sigma),
            },
            _ => Prediction::Tangent { near, tangent, d },
        }
    }

    /// The sample the prediction starts from.
    pub fn near(&self) -> &'s Sample {
        match self {
            Prediction::Derivative { near, .. }
            | Prediction::Secant { near, .. }
            | Prediction::Tangent { near, .. } => near,
        }
    }

    /// The length of the chord whose secant the prediction extrapolates (0
    /// for the tangent).
    pub fn previous_chord(&self) -> Result<f64, SolveError> {
        match self {
            Prediction::Secant { near, other, .. } => combination_norm(&[
                (1.0, PointView::augmented(&near.solution.function)),
                (-1.0, PointView::augmented(&other.solution.function)),
            ]),
            Prediction::Tangent { .. } | Prediction::Derivative { .. } => Ok(0.0),
        }
    }

    /// The predictor as a combination of user-space points.
    pub fn terms(&self) -> Vec<(f64, PointView<'s>)> {
        match self {
            Prediction::Derivative {
                near,
                derivative,
                d,
            } => vec![
                (1.0, PointView::augmented(&near.solution.function)),
                (*d, PointView::augmented(derivative)),
            ],
            Prediction::Secant { near, other, r } => vec![
                (1.0 + r, PointView::augmented(&near.solution.function)),
                (-r, PointView::augmented(&other.solution.function)),
            ],
            Prediction::Tangent { near, tangent, d } => vec![
                (1.0, PointView::augmented(&near.solution.function)),
                (*d, tangent.view()),
            ],
        }
    }

    /// The predictor as an initial guess of (D.14), on the near sample's
    /// mesh.
    pub fn guess(&self) -> Guess<'s> {
        match *self {
            Prediction::Derivative {
                near,
                derivative,
                d,
            } => {
                let params: Vec<f64> = near
                    .solution
                    .function
                    .params
                    .iter()
                    .zip(&derivative.params)
                    .map(|(a, b)| a + d * b)
                    .collect();
                let f = move |s: f64, out: &mut [f64]| {
                    near.solution.eval_into(s, out);
                    let mut tmp = [0.0f64; 64];
                    let na = out.len();
                    if na <= tmp.len() {
                        derivative.eval_into(s, &mut tmp[..na]);
                        for k in 0..na {
                            out[k] += d * tmp[k];
                        }
                    } else {
                        let v = derivative.eval(s);
                        for k in 0..na {
                            out[k] += d * v[k];
                        }
                    }
                };
                (near.solution.function.mesh.clone(), Box::new(f), params)
            }
            Prediction::Secant { near, other, r } => {
                let na = near.solution.function.dims.n;
                let params: Vec<f64> = near
                    .solution
                    .function
                    .params
                    .iter()
                    .zip(&other.solution.function.params)
                    .map(|(a, b)| a + r * (a - b))
                    .collect();
                let f = move |s: f64, out: &mut [f64]| {
                    let mut tmp = [0.0f64; 64];
                    near.solution.eval_into(s, out);
                    if na <= tmp.len() {
                        other.solution.eval_into(s, &mut tmp[..na]);
                        for k in 0..na {
                            out[k] += r * (out[k] - tmp[k]);
                        }
                    } else {
                        let b = other.solution.eval(s);
                        for k in 0..na {
                            out[k] += r * (out[k] - b[k]);
                        }
                    }
                };
                let mesh = finer(&near.solution.function.mesh, &other.solution.function.mesh);
                (mesh.to_vec(), Box::new(f), params)
            }
            Prediction::Tangent { near, tangent, d } => {
                let n = tangent.function.dims.n;
                let mut params = near.solution.function.params.clone();
                for (p, v) in params.iter_mut().zip(&tangent.function.params) {
                    *p += d * v;
                }
                if let Some(l) = params.last_mut() {
                    *l += d * tangent.tau;
                }
                let f = move |s: f64, out: &mut [f64]| {
                    near.solution.eval_into(s, out);
                    let mut tmp = [0.0f64; 64];
                    if n <= tmp.len() {
                        tangent.function.eval_into(s, &mut tmp[..n]);
                        for k in 0..n {
                            out[k] += d * tmp[k];
                        }
                    } else {
                        let v = tangent.function.eval(s);
                        for k in 0..n {
                            out[k] += d * v[k];
                        }
                    }
                };
                let mesh = finer(&near.solution.function.mesh, &tangent.function.mesh);
                (mesh.to_vec(), Box::new(f), params)
            }
        }
    }
}

/// The mesh with more intervals: a guess that sums two functions starts
/// on a mesh that resolves both (at a branch switch the point is trivial
/// and the direction φ carries all the structure).
fn finer<'m>(a: &'m [f64], b: &'m [f64]) -> &'m [f64] {
    if b.len() > a.len() {
        b
    } else {
        a
    }
}

/// The options of the solves of the sweep problem from a base point on
/// `intervals`: `options` with the step's mesh cap `rules.mesh_cap`, and
/// the derivative dx/dσ computed for the predictors and checks that follow.
pub(crate) fn sweep_solve_options(
    options: &SolverOptions,
    rules: &StepRules<'_, '_>,
    intervals: usize,
) -> SolverOptions {
    SolverOptions {
        parameter_derivative: true,
        ..rules.capped(options, intervals)
    }
}

/// Share of the continuity limits the next sub-step is sized to reach.
const GEOMETRIC_SAFETY: f64 = 0.8;

/// The factor by which Δσ may change after an accepted sub-step whose
/// `geometry` was measured: both the path's turn and the distance ratio of
/// a secant prediction grow about linearly with Δσ, so the next sub-step
/// is sized to reach [`GEOMETRIC_SAFETY`] of the nearer limit, where a
/// doubled Δσ would cross it and be rejected. Unbounded when the checks
/// are off or the step too short to measure.
fn geometric_room(geometry: &StepGeometry, continuity: &ContinuityOptions) -> f64 {
    if !continuity.enabled {
        return f64::INFINITY;
    }
    let room = |measured: f64, limit: f64| {
        if measured > 0.0 {
            GEOMETRIC_SAFETY * limit / measured
        } else {
            f64::INFINITY
        }
    };
    room(geometry.angle_degrees, continuity.max_angle_degrees)
        .min(room(geometry.distance_ratio, continuity.max_distance_ratio))
}

/// Solves (D.14) at one σ from the samples' prediction and checks that the
/// solution continues the sampled path: its distance from the predictor,
/// the turn of the secant, and the guards.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_at(
    problem: &dyn BvpProblem,
    base: &Solution,
    tangent: &Tangent,
    samples: &[Sample],
    sigma: f64,
    rules: &StepRules<'_, '_>,
    solver: &mut Solver,
    options: &SolverOptions,
) -> Result<(Solution, StepGeometry), StepFailure> {
    let sp = SweepProblem::new(problem, base, tangent);
    let prediction = Prediction::new(samples, tangent, sigma);
    let near = prediction.near();
    let (mesh, f, params) = prediction.guess();
    let sol = solver
        .solve_with(
            &sp,
            sigma,
            InitialGuess::Function {
                mesh: start_mesh(&mesh),
                y: &*f,
                params,
            },
            options,
        )
        .map_err(StepFailure::Solve)?;
    let noise = rules
        .noise(solver, &near.solution)
        .map_err(StepFailure::Solve)?;
    let previous = prediction.previous_chord().map_err(StepFailure::Solve)?;
    let after = match sol.parameter_derivative.as_deref() {
        // dx/dσ points to growing σ; the step may go either way.
        Some(d) => After::Tangent {
            scale: (sigma - near.sigma).signum(),
            direction: PointView::augmented(d),
        },
        None => After::Chord { previous },
    };
    let geometry = StepGeometry::measure(
        PointView::augmented(&near.solution.function),
        &prediction.terms(),
        PointView::augmented(&sol.function),
        after,
        noise,
    )
    .map_err(StepFailure::Solve)?;
    geometry
        .verdict(rules.continuity)
        .map_err(StepFailure::Rejected)?;
    if !rules.guards.is_empty() {
        let d = problem.dims();
        let (before, _) = strip(&near.solution, d, None);
        let (after, _) = strip(&sol, d, None);
        rules
            .guards_pass(&before, &after)
            .map_err(StepFailure::Rejected)?;
    }
    Ok((sol, geometry))
}

/// Re-solves the last of `pair` with the solver's verification on, from
/// itself, and checks that the verified solution moved by no more than the
/// distance limit times the last chord.
fn verify_end(
    problem: &dyn BvpProblem,
    base: &Solution,
    tangent: &Tangent,
    pair: &[Sample],
    rules: &StepRules<'_, '_>,
    solver: &mut Solver,
) -> Result<Solution, StepFailure> {
    let (prev, end) = (&pair[0], &pair[1]);
    let sp = SweepProblem::new(problem, base, tangent);
    // The sub-steps' meshes meet the residual indicators, and the global
    // error may need several times more intervals: the cap is the square
    // of the budget's growth factor. A failure here shortens nothing, it
    // leaves the end point unverified.
    let options = sweep_solve_options(
        solver.options(),
        rules,
        rules.mesh_cap(base.n_intervals(), usize::MAX),
    );
    let sol = solver
        .solve_with(
            &sp,
            end.sigma,
            InitialGuess::Solution(&end.solution),
            &options,
        )
        .map_err(StepFailure::Solve)?;
    let moved = [
        (1.0, PointView::augmented(&sol.function)),
        (-1.0, PointView::augmented(&end.solution.function)),
    ];
    let chord = [
        (1.0, PointView::augmented(&end.solution.function)),
        (-1.0, PointView::augmented(&prev.solution.function)),
    ];
    let noise = rules
        .noise(solver, &end.solution)
        .map_err(StepFailure::Solve)?;
    let moved = combination_norm(&moved).map_err(StepFailure::Solve)?;
    let geometry = StepGeometry {
        distance_ratio: (moved - noise).max(0.0)
            / combination_norm(&chord).map_err(StepFailure::Solve)?,
        angle_degrees: 0.0,
    };
    geometry
        .verdict(rules.continuity)
        .map_err(StepFailure::Rejected)?;
    Ok(sol)
}

/// dσ/ds at `b`, the cosine between the path and the tangent the sweep
/// follows: 1/‖dx/dσ‖ from b's derivative (⟨t_j, dx/dσ⟩ = 1), or over the
/// chord from `a`, (σ_b − σ_a)/‖x_b − x_a‖.
fn path_cosine(a: &Sample, b: &Sample) -> Result<f64, SolveError> {
    match b.solution.parameter_derivative.as_deref() {
        Some(d) => Ok(1.0 / combination_norm(&[(1.0, PointView::augmented(d))])?),
        None => {
            let chord = [
                (1.0, PointView::augmented(&b.solution.function)),
                (-1.0, PointView::augmented(&a.solution.function)),
            ];
            Ok((b.sigma - a.sigma) / combination_norm(&chord)?)
        }
    }
}

/// The sign of the Newton determinant of a sample's solve, if known.
fn determinant_sign(s: &Sample) -> Option<i8> {
    s.solution.newton_determinant.map(|d| d.sign)
}

/// Sweeps σ from 0 towards `sigma_max` (line 14 of Algorithm 2): adaptive
/// Δσ, each sub-step warm-started from the previous ones, re-meshed by the
/// BVP solver within the work budget and accepted only if it continues the
/// path ([`solve_at`]); it stops at the last accepted point when σ_max is
/// reached, when the path turns back in σ (a turning point of (D.14), where
/// ACDCC halts), when Δσ falls below its floor or the Newton matrix is
/// singular.
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweep(
    problem: &dyn BvpProblem,
    base: &Solution,
    tangent: &Tangent,
    sigma_max: f64,
    first_step: f64,
    options: &SubstepOptions,
    stop_lambdas: &[f64],
    rules: &StepRules<'_, '_>,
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
    let mut diagnostics = SweepDiagnostics::default();
    // Sub-steps only carry the sweep along; their accuracy is never
    // reported, so they skip the mesh-halving verification, and the point
    // the sweep ends on is verified once at the end.
    let mut at_tolerances = SolverOptions {
        error_control: ErrorControl::Residual,
        ..sweep_solve_options(solver.options(), rules, base.n_intervals())
    };
    at_tolerances.newton.max_iterations = options
        .max_newton_iterations
        .min(at_tolerances.newton.max_iterations);
    at_tolerances.newton.max_damped_steps = options.max_damped_newton_steps;
    let verified_end = solver.options().error_control == ErrorControl::GlobalError;
    let substep_options = if verified_end {
        predicting(&at_tolerances, options.tolerance_factor)
    } else {
        at_tolerances.clone()
    };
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
        match solve_at(
            problem,
            base,
            tangent,
            recent,
            target,
            rules,
            solver,
            &substep_options,
        ) {
            Ok((sol, geometry)) => {
                newton_iterations += sol.stats.newton_iterations;
                last_step = target - sigma;
                diagnostics.max_distance_ratio =
                    diagnostics.max_distance_ratio.max(geometry.distance_ratio);
                diagnostics.max_angle_degrees =
                    diagnostics.max_angle_degrees.max(geometry.angle_degrees);
                let fast = sol
                    .stats
                    .mesh_history
                    .first()
                    .is_some_and(|m| m.jacobian_evaluations <= options.fast_jacobians);
                samples.push(Sample {
                    sigma: target,
                    solution: sol,
                });
                let (a, b) = (&samples[k - 1], &samples[k]);
                if let (Some(da), Some(db)) = (determinant_sign(a), determinant_sign(b)) {
                    if da != db && k > 1 {
                        diagnostics.determinant_changes.push([a.sigma, b.sigma]);
                    }
                }
                let cosine = path_cosine(a, b).ok();
                diagnostics.end_cosine = cosine;
                if rules.continuity.enabled
                    && cosine.is_some_and(|c| c < rules.continuity.fold_cosine)
                {
                    break SweepStop::SigmaFold;
                }
                let (la, lb) = (a.lambda(), b.lambda());
                if stop_lambdas
                    .iter()
                    .any(|&l| (la - l) * (lb - l) <= 0.0 && la != l)
                {
                    break SweepStop::StopEvent;
                }
                let grow = if fast { options.grow } else { 1.0 };
                let room = geometric_room(&geometry, rules.continuity).max(options.shrink);
                step = (step * grow.min(room)).min(sigma_max).max(floor);
            }
            Err(failure) => {
                if let StepFailure::Rejected(_) = failure {
                    diagnostics.rejected += 1;
                }
                let singular = matches!(
                    failure,
                    StepFailure::Solve(SolveError::SingularJacobian { .. })
                );
                diagnostics.last_failure = Some(failure.to_string());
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
    if verified_end && samples.len() > 1 {
        let k = samples.len();
        let ok = match verify_end(problem, base, tangent, &samples[k - 2..], rules, solver) {
            Ok(sol) => {
                newton_iterations += sol.stats.newton_iterations;
                samples[k - 1].solution = sol;
                true
            }
            Err(e) => {
                diagnostics.last_failure = Some(format!("verification of the end point: {e}"));
                // Unverified, the end point still meets the residual
                // indicators at the solver's own tolerances where it can.
                let end = &samples[k - 1];
                if let Ok(sol) = solver.solve_with(
                    &SweepProblem::new(problem, base, tangent),
                    end.sigma,
                    InitialGuess::Solution(&end.solution),
                    &at_tolerances,
                ) {
                    newton_iterations += sol.stats.newton_iterations;
                    samples[k - 1].solution = sol;
                }
                false
            }
        };
        diagnostics.verified = Some(ok);
    }
    SweepResult {
        samples,
        stop,
        substeps,
        newton_iterations,
        last_step,
        diagnostics,
    }
}

#[cfg(test)]
mod tests {
    use super::{geometric_room, SubstepOptions, GEOMETRIC_SAFETY};
    use crate::continuity::{ContinuityOptions, StepGeometry};
    use crate::error::ContinuationError;

    #[test]
    fn the_next_sub_step_is_sized_to_the_nearer_continuity_limit() {
        let limits = ContinuityOptions::default();
        let room = |angle_degrees, distance_ratio| {
            geometric_room(
                &StepGeometry {
                    distance_ratio,
                    angle_degrees,
                },
                &limits,
            )
        };
        // Half the angle limit and a tenth of the distance limit: the turn
        // binds, and Δσ may grow to 0.8 of what would reach it.
        let half = 0.5 * limits.max_angle_degrees;
        assert_eq!(
            room(half, 0.1 * limits.max_distance_ratio),
            2.0 * GEOMETRIC_SAFETY
        );
        // Past 0.8 of the distance limit the next sub-step is shorter.
        let near = room(1.0, 0.9 * limits.max_distance_ratio);
        assert!((near - GEOMETRIC_SAFETY / 0.9).abs() < 1e-15 && near < 1.0);
        // Unmeasured (a step too short for its direction to stand out) or
        // unchecked: no bound.
        assert_eq!(room(0.0, 0.0), f64::INFINITY);
        let off = ContinuityOptions::off();
        let geometry = StepGeometry {
            distance_ratio: 0.49,
            angle_degrees: 19.0,
        };
        assert_eq!(geometric_room(&geometry, &off), f64::INFINITY);
    }

    #[test]
    fn a_sub_step_without_newton_iterations_is_refused() {
        let options = SubstepOptions {
            max_newton_iterations: 0,
            ..SubstepOptions::default()
        };
        assert!(matches!(
            options.validate(),
            Err(ContinuationError::InvalidOption {
                name: "substeps.max_newton_iterations",
                ..
            })
        ));
        assert!(SubstepOptions::default().validate().is_ok());
    }

    #[test]
    fn a_sub_step_without_damped_newton_steps_is_refused() {
        let options = SubstepOptions {
            max_damped_newton_steps: 0,
            ..SubstepOptions::default()
        };
        assert!(matches!(
            options.validate(),
            Err(ContinuationError::InvalidOption {
                name: "substeps.max_damped_newton_steps",
                ..
            })
        ));
    }

    #[test]
    fn a_sub_step_tolerance_factor_below_one_is_refused() {
        for factor in [0.5, f64::NAN, f64::INFINITY] {
            let options = SubstepOptions {
                tolerance_factor: factor,
                ..SubstepOptions::default()
            };
            assert!(matches!(
                options.validate(),
                Err(ContinuationError::InvalidOption {
                    name: "substeps.tolerance_factor",
                    ..
                })
            ));
        }
    }

    #[test]
    fn options_saved_before_the_newton_limits_read_back_with_their_defaults() {
        let mut saved = serde_json::to_value(SubstepOptions::default()).unwrap_or_default();
        if let Some(fields) = saved.as_object_mut() {
            fields.remove("max_newton_iterations");
            fields.remove("max_damped_newton_steps");
            fields.remove("tolerance_factor");
        }
        let read: SubstepOptions = serde_json::from_value(saved).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(read, SubstepOptions::default());
    }
}
