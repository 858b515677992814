//! Algorithm 2, PAC_s3_BVP (D.5): unit tangent (D.2), direction
//! (D.10)-(D.11), and a monotone sweep of σ in (D.14) up to σ_max(j) that
//! halts where the sweep's path turns back in σ.

use bvp_core::{BvpProblem, Solution, Solver};
use serde::{Deserialize, Serialize};

use crate::augment::strip;
use crate::branch::StepDiagnostics;
use crate::direction::Direction;
use crate::error::{positive, ContinuationError};
use crate::inner_product::{combination_dot, PointView};
use crate::step::{StepContext, StepOutcome, StepPoint, StopReason};
use crate::sweep::{sweep, SubstepOptions};
use crate::tangent::Tangent;
use crate::tangent_problem::unit_tangent;

/// Options of Algorithm 2 (Appendix D).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SweepOptions {
    /// σ_max(j), the largest steplength of step j; its length is J, the
    /// number of points after the first (the paper's [40, 40, 40, 5, 1, 1]
    /// in Section 2.2).
    pub step_schedule: Vec<f64>,
    /// d, the direction of the first step. Default [`Direction::Forward`].
    pub direction: Direction,
    /// The monotone-σ sub-solver. Default [`SubstepOptions::default`].
    pub substeps: SubstepOptions,
}

impl SweepOptions {
    /// The schedule σ_max with the other defaults.
    pub fn new(step_schedule: Vec<f64>) -> Self {
        Self {
            step_schedule,
            direction: Direction::Forward,
            substeps: SubstepOptions::default(),
        }
    }

    /// The same options with the first step's direction `direction`.
    pub fn with_direction(mut self, direction: Direction) -> Self {
        self.direction = direction;
        self
    }

    pub(crate) fn validate(&self) -> Result<(), ContinuationError> {
        if self.step_schedule.is_empty() {
            return Err(ContinuationError::InvalidOption {
                name: "step_schedule",
                value: 0.0,
                reason: "needs at least one step",
            });
        }
        for s in &self.step_schedule {
            positive("step_schedule", *s)?;
        }
        self.substeps.validate()
    }
}

/// Algorithm 2's state between steps.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct SweepState {
    /// The last accepted Δσ, the next sweep's first.
    pub substep: f64,
    /// The oriented unit tangent at the last point.
    pub tangent: Tangent,
}

/// Line 4 for j = 1, then lines 5-9: the unit tangent at the start, κ = d,
/// flipped for d = ±2 when τ₁ has the other sign.
pub(crate) fn first_state(
    problem: &dyn BvpProblem,
    start: &Solution,
    options: &SweepOptions,
    along: Option<&Tangent>,
    solver: &mut Solver,
) -> Result<SweepState, bvp_core::SolveError> {
    let mut tangent = unit_tangent(problem, start, along, solver)?;
    let sign = match along {
        Some(direction) => direction.dot(&tangent)?.signum(),
        None => options.direction.sign(tangent.tau),
    };
    tangent.scale(sign);
    let first = options.step_schedule.first().copied().unwrap_or(1.0);
    Ok(SweepState {
        substep: options.substeps.initial_fraction * first,
        tangent,
    })
}

/// Step j: line 14's sweep of σ in (D.14) from `base` up to σ_max(j), then
/// line 4 and lines 11-13 for the next tangent. Where the sweep halted at a
/// turning point in σ, ⟨t_j, t_{j+1}⟩ is small, and the sign (D.11) gives
/// is checked against the direction the path was moving in, the sweep's
/// last chord.
pub(crate) fn step(
    ctx: &mut StepContext<'_, '_, '_>,
    j: usize,
    base: &Solution,
    state: &mut SweepState,
    options: &SweepOptions,
) -> StepOutcome {
    let d = ctx.problem.dims();
    let sigma_max = options.step_schedule[j - 1];
    let t = &state.tangent;
    let res = sweep(
        ctx.problem,
        base,
        t,
        sigma_max,
        state.substep,
        &options.substeps,
        ctx.stop_lambdas,
        &ctx.rules,
        ctx.solver,
    );
    let k = res.samples.len();
    if k < 2 {
        return StepOutcome::Stopped(StopReason::StepFloor {
            step: j,
            sigma: 0.0,
            last_failure: res
                .diagnostics
                .last_failure
                .unwrap_or_else(|| "no sub-step converged".into()),
        });
    }
    let last = &res.samples[k - 1];
    let (mut point, lambda) = strip(&last.solution, d, None);
    point.lambda = lambda;
    let failed = |stage, source| {
        StepOutcome::Stopped(StopReason::Failed {
            step: j + 1,
            stage,
            source,
        })
    };
    let mut next = match unit_tangent(ctx.problem, &point, Some(t), ctx.solver) {
        Ok(next) => next,
        Err(e) => return failed("the tangent (D.2)", e),
    };
    let kappa = match t.dot(&next) {
        Ok(k) => k,
        Err(e) => return failed("the tangent's direction (D.11)", e),
    };
    let chord = [
        (1.0, PointView::augmented(&last.solution.function)),
        (
            -1.0,
            PointView::augmented(&res.samples[k - 2].solution.function),
        ),
    ];
    let along = match combination_dot(&chord, &[(1.0, next.view())]) {
        Ok(a) => a,
        Err(e) => return failed("the tangent's direction (D.11)", e),
    };
    let mut notes = Vec::new();
    if (kappa < 0.0) != (along < 0.0) {
        notes.push(format!(
            "(D.11) κ = {kappa:.3e} and the sweep's last chord disagree on the tangent's orientation; the chord's is taken"
        ));
    }
    if along < 0.0 {
        next.scale(-1.0);
    }
    state.substep = res.last_step;
    let sd = &res.diagnostics;
    if sd.verified == Some(false) {
        notes.push(format!(
            "the end point failed the global-error verification ({}): it meets the residual control only, and its max_error is that indicator",
            sd.last_failure.as_deref().unwrap_or("no reason recorded")
        ));
    }
    let diagnostics = StepDiagnostics {
        distance_ratio: Some(sd.max_distance_ratio),
        angle_degrees: Some(sd.max_angle_degrees),
        tangent_angle_degrees: Some(kappa.abs().min(1.0).acos().to_degrees()),
        rejected: sd.rejected,
        last_failure: sd.last_failure.clone(),
        determinant_sign: next.determinant_sign,
        sweep_stop: Some(res.stop),
        sweep_end_cosine: sd.end_cosine,
        verified: sd.verified,
        determinant_changes: sd.determinant_changes.clone(),
        notes,
    };
    let sigma = last.sigma;
    StepOutcome::Point(Box::new(StepPoint {
        point,
        sigma,
        tangent: next,
        samples: res.samples,
        diagnostics,
        newton_iterations: res.newton_iterations,
        substeps: res.substeps,
    }))
}
