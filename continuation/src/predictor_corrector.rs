//! Algorithm 1, PAC_BVP (C.10): pseudo-arclength tangent (C.12),
//! normalization (C.20)-(C.21), tangent predictor (C.22), Newton corrector
//! (C.24) with the convergence test (C.25), steplength control
//! (C.26)-(C.27), optional polish (C.35), and the continuity checks of
//! every accepted point.

use bvp_core::{BvpProblem, InitialGuess, Solution, SolveError, Solver, SolverOptions};
use serde::{Deserialize, Serialize};

use crate::augment::{lift, strip};
use crate::branch::StepDiagnostics;
use crate::continuity::{After, StepGeometry};
use crate::corrector::newton_correction;
use crate::direction::Direction;
use crate::error::{at_least_one, positive, ContinuationError};
use crate::inner_product::{point_norm, PointView};
use crate::predictor::Combination;
use crate::step::{StepContext, StepOutcome, StepPoint, StopReason};
use crate::step_control::StepControl;
use crate::sweep::Sample;
use crate::sweep_problem::SweepProblem;
use crate::tangent::Tangent;
use crate::tangent_problem::{derivative_tangent, pseudo_arclength_tangent};

/// Options of Algorithm 1, with the paper's values as defaults (Appendix C;
/// each field names its symbol).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PredictorCorrectorOptions {
    /// J, the number of points after the first. Default 50.
    pub max_steps: usize,
    /// σ_init, the first steplength. Default 0.1.
    pub initial_step: f64,
    /// σ_min; a step that needs a shorter one ends the run (line 34).
    /// Default 1e-4 (C.7).
    pub min_step: f64,
    /// σ_max. Default 0.5 (C.7).
    pub max_step: f64,
    /// σ_r, the steplength's reduction after a failed try (C.26). Default
    /// 1/4.
    pub step_reduction: f64,
    /// σ_i, the steplength's increase after fast convergence (C.27).
    /// Default 2.
    pub step_increase: f64,
    /// K, the most Newton corrections (C.24) per predictor. Default 0.
    ///
    /// K = 0 (with `polish`) makes no corrections: the polish (C.35), Newton
    /// on the sweep problem from the predictor itself, corrects the point,
    /// as AUTO-07p's pseudo-arclength Newton does, and its Newton iterations
    /// on its first mesh count as the corrections for `fast_corrections`.
    /// A step then factors about once where the corrector and the polish
    /// factor once each; the polish's point is the same. The paper's K = 5
    /// runs the corrector first, and without the polish K must be at least
    /// 1.
    pub max_corrections: usize,
    /// k_fast: convergence in at most this many corrections increases the
    /// steplength. Default 3.
    pub fast_corrections: usize,
    /// γ of the convergence test (C.25): the correction relative to the
    /// predictor. Default 1e-3; unused at K = 0.
    pub correction_tolerance: f64,
    /// d, the direction of the first tangent (lines 8-10). Default
    /// [`Direction::Forward`], λ increasing.
    pub direction: Direction,
    /// Polish the converged corrector (at K = 0 the predictor itself) by
    /// solving (C.35) (lines 20-21).
    /// Default true: the stored point is then a collocation solution with
    /// its own error estimate and adapted mesh; without polishing it is the
    /// Newton iterate y_{k+1}^c on the finest mesh of its terms with a cubic
    /// Hermite interpolant, and its error estimate is not known (zero).
    pub polish: bool,
}

impl Default for PredictorCorrectorOptions {
    fn default() -> Self {
        Self {
            max_steps: 50,
            initial_step: 0.1,
            min_step: 1e-4,
            max_step: 0.5,
            step_reduction: 0.25,
            step_increase: 2.0,
            max_corrections: 0,
            fast_corrections: 3,
            correction_tolerance: 1e-3,
            direction: Direction::Forward,
            polish: true,
        }
    }
}

impl PredictorCorrectorOptions {
    pub(crate) fn validate(&self) -> Result<(), ContinuationError> {
        positive("min_step", self.min_step)?;
        positive("max_step", self.max_step)?;
        positive("initial_step", self.initial_step)?;
        positive("correction_tolerance", self.correction_tolerance)?;
        let bad = |name, value: f64, reason| {
            Err(ContinuationError::InvalidOption {
                name,
                value,
                reason,
            })
        };
        if self.initial_step < self.min_step || self.initial_step > self.max_step {
            return bad(
                "initial_step",
                self.initial_step,
                "must lie in [min_step, max_step]",
            );
        }
        if !(self.step_reduction > 0.0 && self.step_reduction < 1.0) {
            return bad("step_reduction", self.step_reduction, "must lie in (0, 1)");
        }
        at_least_one("step_increase", self.step_increase)?;
        if self.max_corrections == 0 && !self.polish {
            return bad(
                "max_corrections",
                0.0,
                "K = 0 (the default) corrects by the polish alone: with polish = false set K ≥ 1 (the paper's K = 5)",
            );
        }
        if self.fast_corrections == 0
            || (self.max_corrections > 0 && self.fast_corrections > self.max_corrections)
        {
            return bad(
                "fast_corrections",
                self.fast_corrections as f64,
                "need 1 ≤ fast_corrections ≤ max_corrections (K) when K > 0",
            );
        }
        Ok(())
    }
}

/// Algorithm 1's state between steps.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct PredictorCorrectorState {
    /// The current steplength σ.
    pub step: f64,
    /// The oriented unit tangent at the last point.
    pub tangent: Tangent,
}

/// Tangent (C.12) from `prev`, normalized by (C.20)-(C.21) with the sign
/// `sign(τ)`.
fn normalized_tangent(
    problem: &dyn BvpProblem,
    point: &Solution,
    prev: &Tangent,
    sign: impl Fn(f64) -> f64,
    solver: &mut Solver,
) -> Result<Tangent, SolveError> {
    normalized(
        pseudo_arclength_tangent(problem, point, prev, solver)?,
        sign,
    )
}

/// `t` normalized by (C.20)-(C.21) with the sign `sign(τ)`.
fn normalized(mut t: Tangent, sign: impl Fn(f64) -> f64) -> Result<Tangent, SolveError> {
    let kappa = t.norm()? * sign(t.tau);
    t.scale(1.0 / kappa);
    Ok(t)
}

/// Line 4 and lines 6-11 for j = 1: the tangent at the start from
/// (v₀, τ₀) = (0, 1), which forces τ₁ = 1 before normalization, oriented
/// by d; or, given `along`, bordered by it and pointing its way.
pub(crate) fn first_state(
    problem: &dyn BvpProblem,
    start: &Solution,
    options: &PredictorCorrectorOptions,
    along: Option<&Tangent>,
    solver: &mut Solver,
) -> Result<PredictorCorrectorState, SolveError> {
    let dir = options.direction;
    let tangent = match along {
        Some(border) => normalized_tangent(problem, start, border, |_| 1.0, solver)?,
        None => normalized_tangent(
            problem,
            start,
            &Tangent::initial(start),
            |tau| dir.sign(tau),
            solver,
        )?,
    };
    Ok(PredictorCorrectorState {
        step: options.initial_step,
        tangent,
    })
}

/// What one step of Algorithm 1 has spent over its tries.
#[derive(Default)]
struct StepWork {
    solves: usize,
    iterations: usize,
    rejected: usize,
    last_failure: Option<String>,
}

impl StepWork {
    /// Records why a try failed.
    fn failed<T>(&mut self, why: impl std::fmt::Display) -> Option<T> {
        self.last_failure = Some(why.to_string());
        None
    }
}

/// An accepted try.
struct Accepted {
    point: Solution,
    sample: Sample,
    next: Tangent,
    sigma: f64,
    corrections: usize,
    geometry: StepGeometry,
}

/// Step j (lines 13-39) from `base` with the state `state`: tries at the
/// current steplength, shortened after every failure, until a point is
/// accepted, σ falls below σ_min or the step's budget is spent. The state
/// carries the next steplength and tangent on.
pub(crate) fn step(
    ctx: &mut StepContext<'_, '_, '_>,
    j: usize,
    base: &Solution,
    state: &mut PredictorCorrectorState,
    options: &PredictorCorrectorOptions,
) -> StepOutcome {
    let mut ctl = StepControl {
        step: state.step,
        min: options.min_step,
        max: options.max_step,
        reduce: options.step_reduction,
        increase: options.step_increase,
    };
    let mut work = StepWork::default();
    let accepted = loop {
        match attempt(ctx, base, &state.tangent, ctl.step, options, &mut work) {
            Some(a) => break a,
            None => {
                let last_failure = work.last_failure.clone().unwrap_or_default();
                if work.solves >= ctx.rules.budget.max_solves {
                    return StepOutcome::Stopped(StopReason::Budget {
                        step: j,
                        solves: work.solves,
                        last_failure,
                    });
                }
                if !ctl.reduce() {
                    return StepOutcome::Stopped(StopReason::StepFloor {
                        step: j,
                        sigma: ctl.step,
                        last_failure,
                    });
                }
            }
        }
    };
    if accepted.corrections <= options.fast_corrections {
        ctl.increase();
    }
    state.step = ctl.step;
    let diagnostics = StepDiagnostics {
        distance_ratio: Some(accepted.geometry.distance_ratio),
        angle_degrees: Some(accepted.geometry.angle_degrees),
        tangent_angle_degrees: accepted
            .next
            .dot(&state.tangent)
            .ok()
            .map(|k| k.clamp(-1.0, 1.0).acos().to_degrees()),
        rejected: work.rejected,
        last_failure: work.last_failure,
        determinant_sign: accepted.next.determinant_sign,
        ..StepDiagnostics::default()
    };
    let base_sample = Sample {
        sigma: 0.0,
        solution: lift(base, base.lambda),
    };
    StepOutcome::Point(Box::new(StepPoint {
        point: accepted.point,
        sigma: accepted.sigma,
        tangent: accepted.next,
        samples: vec![base_sample, accepted.sample],
        diagnostics,
        newton_iterations: work.iterations,
        substeps: accepted.corrections,
    }))
}

/// One try of lines 14-31 at steplength σ: the tangent predictor (C.22), at
/// most K Newton corrections (C.24) with the test (C.25), the polish
/// (C.35), the tangent (C.12) at the new point, and the continuity checks
/// of the step. Every solve is held to the work budget's mesh cap and
/// counted in `work`; a failure or rejection is recorded there and gives
/// None.
fn attempt(
    ctx: &mut StepContext<'_, '_, '_>,
    base: &Solution,
    t: &Tangent,
    sigma: f64,
    options: &PredictorCorrectorOptions,
    work: &mut StepWork,
) -> Option<Accepted> {
    let capped = ctx.rules.capped(ctx.solver.options(), base.n_intervals());
    // A polished point is solved, adapted and verified by the polish, which
    // starts from the corrector's iterate: the corrections then only have to
    // bring the predictor near the branch, on the start's own mesh.
    let correcting = if options.polish {
        SolverOptions {
            adapt_mesh: false,
            ..capped.clone()
        }
    } else {
        capped.clone()
    };
    // Line 14, the tangent predictor (C.22).
    let mut iterate = Combination::predictor(base, base.lambda, t, sigma);
    // (C.25)'s reference size, which K = 0 never reads.
    let norm1 = match (options.max_corrections > 0)
        .then(|| iterate.norm())
        .transpose()
    {
        Ok(v) => v,
        Err(e) => return work.failed(e),
    };
    // K = 0: the polish corrects the predictor itself.
    let mut converged = (options.max_corrections == 0).then_some(0);
    for k in 1..=options.max_corrections {
        work.solves += 1;
        let correction = newton_correction(ctx.problem, &iterate, t, ctx.solver, &correcting);
        match correction {
            Ok((dy, dl)) => {
                work.iterations += dy.stats.newton_iterations;
                let dn = match point_norm(&dy.function, dl) {
                    Ok(v) => v,
                    Err(e) => return work.failed(e),
                };
                iterate.push(1.0, dy.function, dl);
                // (C.25).
                if norm1.is_some_and(|size| dn / size < options.correction_tolerance) {
                    converged = Some(k);
                    break;
                }
            }
            Err(e) => return work.failed(e),
        }
    }
    let Some(corrections) = converged else {
        return work.failed(format!(
            "the corrector (C.24) did not meet (C.25) in K = {} corrections",
            options.max_corrections
        ));
    };
    let (point, sample, corrections) = if options.polish {
        work.solves += 1;
        let polished = polish(ctx.problem, base, t, &iterate, sigma, ctx.solver, &capped);
        match polished {
            Ok((p, s)) => {
                work.iterations += s.solution.stats.newton_iterations;
                let corrections = if options.max_corrections == 0 {
                    s.solution
                        .stats
                        .mesh_history
                        .first()
                        .map_or(0, |m| m.newton_iterations)
                } else {
                    corrections
                };
                (p, s, corrections)
            }
            Err(e) => return work.failed(e),
        }
    } else {
        let mut p = iterate.materialize(iterate.finest_mesh());
        p.lambda = iterate.lambda;
        let s = Sample {
            sigma,
            solution: lift(&p, p.lambda),
        };
        (p, s, corrections)
    };
    // Line 6 of the next step: its tangent from t_j, which the polish's
    // factorization gives without a solve of its own; (C.11) makes
    // ⟨t_j, t_{j+1}⟩ > 0, so no sign choice is needed.
    let next = match derivative_tangent(ctx.problem, &point, t, &sample.solution) {
        Ok(Some(next)) => normalized(next, |_| 1.0),
        Ok(None) => {
            work.solves += 1;
            normalized_tangent(ctx.problem, &point, t, |_| 1.0, ctx.solver)
        }
        Err(e) => Err(e),
    };
    let next = match next {
        Ok(next) => next,
        Err(e) => return work.failed(e),
    };
    let predictor = [
        (1.0, PointView::new(&base.function, base.lambda)),
        (sigma, t.view()),
    ];
    let noise = match ctx.rules.noise(ctx.solver, &sample.solution) {
        Ok(v) => v,
        Err(e) => return work.failed(e),
    };
    let geometry = match StepGeometry::measure(
        PointView::new(&base.function, base.lambda),
        &predictor,
        PointView::new(&point.function, point.lambda),
        After::Tangent {
            scale: 1.0,
            direction: next.view(),
        },
        noise,
    ) {
        Ok(g) => g,
        Err(e) => return work.failed(e),
    };
    if let Err(r) = geometry
        .verdict(ctx.rules.continuity)
        .and_then(|()| ctx.rules.guards_pass(base, &point))
    {
        work.rejected += 1;
        return work.failed(format!("σ = {sigma:.4e}: {r}"));
    }
    Some(Accepted {
        point,
        sample,
        next,
        sigma,
        corrections,
        geometry,
    })
}

/// Polish (C.35): the sweep problem at the predictor's σ, from the
/// converged corrector, with the derivative dx/dσ that gives the next
/// tangent ([`derivative_tangent`]).
fn polish(
    problem: &dyn BvpProblem,
    base: &Solution,
    t: &Tangent,
    iterate: &Combination,
    sigma: f64,
    solver: &mut Solver,
    options: &SolverOptions,
) -> Result<(Solution, Sample), SolveError> {
    let d = problem.dims();
    let sp = SweepProblem::new(problem, base, t);
    let n = d.n;
    let guess = |s: f64, out: &mut [f64]| {
        iterate.eval_into(s, &mut out[..n]);
        out[n] = 0.0;
    };
    let mut params = iterate.params();
    params.push(iterate.lambda);
    let options = SolverOptions {
        parameter_derivative: true,
        ..options.clone()
    };
    let aug = solver.solve_with(
        &sp,
        sigma,
        InitialGuess::Function {
            mesh: iterate.start_mesh(),
            y: &guess,
            params,
        },
        &options,
    )?;
    let (p, _) = strip(&aug, d, None);
    Ok((
        p,
        Sample {
            sigma,
            solution: aug,
        },
    ))
}

#[cfg(test)]
mod tests {
    use bvp_core::{uniform_mesh, AutoDiff, Scheme};
    use bvp_testset::Bratu;

    use super::*;

    /// The next tangent that a polish hands on, its derivative dx/dσ from
    /// the last factorization, against the tangent (C.12) solved afresh at
    /// the polished point: the two differ only through Newton's last
    /// iterate against the solution (one converged correction, below
    /// rtol), so they agree to within rtol, and their determinants have one
    /// sign.
    #[test]
    fn polished_derivative_is_the_next_tangent() {
        let problem = AutoDiff::new(Bratu);
        let rtol = 1e-8;
        let options = SolverOptions::with_tolerance(Scheme::Order6, rtol);
        let mut solver = Solver::new(options.clone());
        let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
        let start = solver
            .solve(
                &problem,
                2.0,
                InitialGuess::Function {
                    mesh: uniform_mesh(0.0, 1.0, 10),
                    y: &zero,
                    params: vec![],
                },
            )
            .expect("Bratu at λ = 2");
        let state = first_state(
            &problem,
            &start,
            &PredictorCorrectorOptions::default(),
            None,
            &mut solver,
        )
        .expect("the first tangent");
        let t = &state.tangent;
        for sigma in [0.05, 0.3] {
            let iterate = Combination::predictor(&start, start.lambda, t, sigma);
            let (point, sample) =
                polish(&problem, &start, t, &iterate, sigma, &mut solver, &options)
                    .expect("the polish");
            let reused = derivative_tangent(&problem, &point, t, &sample.solution)
                .expect("the second derivatives")
                .map(|t| normalized(t, |_| 1.0))
                .expect("a derivative")
                .expect("its norm");
            let fresh = normalized_tangent(&problem, &point, t, |_| 1.0, &mut solver)
                .expect("the tangent solve");
            assert_eq!(reused.function.mesh, fresh.function.mesh);
            let largest = |a: &[f64], b: &[f64]| {
                assert_eq!(a.len(), b.len());
                a.iter()
                    .zip(b)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            };
            let (r, f) = (&reused.function, &fresh.function);
            let nodes = largest(&r.y, &f.y).max(largest(&r.yp, &f.yp));
            let second = largest(&r.ypp, &f.ypp);
            let tau = (reused.tau - fresh.tau).abs();
            assert!(
                nodes < rtol && second < rtol && tau < rtol,
                "σ = {sigma}: values and slopes {nodes:.3e}, y'' {second:.3e}, τ {tau:.3e}"
            );
            assert!(fresh.determinant_sign.is_some());
            assert_eq!(reused.determinant_sign, fresh.determinant_sign);
        }
    }
}
