//! Branch switching at a located simple branch point, as AUTO-07p does it:
//! the null space of H_x there is spanned by the branch's tangent and the
//! null function φ of [H_x; tᵀ], which is orthogonal to it; the first point
//! of the other branch solves the sweep problem (D.14) through the branch
//! point along ±φ at σ = Δs. The branch the run came along meets that
//! hyperplane only O(√Δs) away along its own tangent (or not at all), which
//! the switch's checks reject, so an accepted solve lies on the other
//! branch.

use bvp_core::{BvpProblem, Solution, Solver};
use serde::{Deserialize, Serialize};

use crate::augment::{lift, strip};
use crate::branch::{BranchPoint, PointKind};
use crate::continuity::{angle, ContinuityOptions};
use crate::direction::Direction;
use crate::error::{positive, ContinuationError};
use crate::inner_product::{combination_norm, PointView};
use crate::rules::StepRules;
use crate::sweep::{solve_at, sweep_solve_options, Sample};
use crate::tangent::Tangent;
use crate::tangent_problem::pseudo_arclength_tangent;

/// How the first point of the other branch is found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwitchOptions {
    /// Δs, the distance from the branch point along the unit null function
    /// in the (C.4) norm. Default 1e-2.
    pub step: f64,
    /// Tries, each with half the previous Δs, before giving up. Default 8.
    pub attempts: usize,
}

impl Default for SwitchOptions {
    fn default() -> Self {
        Self {
            step: 1e-2,
            attempts: 8,
        }
    }
}

impl SwitchOptions {
    pub(crate) fn validate(&self) -> Result<(), ContinuationError> {
        positive("switching.step", self.step)?;
        if self.attempts == 0 {
            return Err(ContinuationError::InvalidOption {
                name: "switching.attempts",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}

/// The first point of the other branch at `at` on the side `direction`
/// picks (Forward: along the stored null function, Backward: against it,
/// Increasing/DecreasingLambda: by its λ component), with the direction it
/// leaves the branch point in.
pub(crate) fn first_point(
    problem: &dyn BvpProblem,
    at: &BranchPoint,
    direction: Direction,
    options: &SwitchOptions,
    rules: &StepRules<'_, '_>,
    solver: &mut Solver,
) -> Result<(Solution, Tangent), ContinuationError> {
    let invalid = |reason: String| ContinuationError::InvalidStart { reason };
    options.validate()?;
    if at.kind != PointKind::Bifurcation {
        return Err(invalid(format!(
            "branch switching needs a located branch point, not a {:?} point",
            at.kind
        )));
    }
    let Some(null) = &at.null_direction else {
        return Err(invalid(
            "the branch point carries no null direction to switch along".into(),
        ));
    };
    let mut along = null.clone();
    along.scale(direction.sign(null.tau));
    let base = &at.solution;
    let samples = [Sample {
        sigma: 0.0,
        solution: lift(base, base.lambda),
    }];
    let solve_options = sweep_solve_options(solver.options(), rules, base.n_intervals());
    // The step's own rules measure turns from the predictor's direction,
    // which here is φ and not the new branch's tangent: the switch has
    // checks of its own (see [`check`]).
    let unchecked = ContinuityOptions::off();
    let probe_rules = StepRules {
        continuity: &unchecked,
        ..*rules
    };
    let mut step = options.step;
    let mut last = String::new();
    for _ in 0..options.attempts {
        let probe = solve_at(
            problem,
            base,
            &along,
            &samples,
            step,
            &probe_rules,
            solver,
            &solve_options,
        )
        .map_err(|e| e.to_string())
        .and_then(|(sol, _)| {
            let (point, _) = strip(&sol, problem.dims(), None);
            check(problem, base, &point, &along, step, rules, solver).map(|()| point)
        });
        match probe {
            Ok(point) => return Ok((point, along)),
            Err(e) => last = e,
        }
        step *= 0.5;
    }
    Err(invalid(format!(
        "no point of the other branch within Δs = {:.3e}..{:.3e} of the branch point at λ = {}: {last}",
        step * 2.0,
        options.step,
        at.lambda
    )))
}

/// The switch's continuity checks on the first point x₁, found on
/// ⟨φ, x − x*⟩ = Δs. The chord x₁ − x* must leave the old branch's
/// directions, which are orthogonal to φ, by at least the angle limit
/// (cos∠(chord, φ) = Δs/‖chord‖ ≥ sin of it): a point of the old branch on
/// that hyperplane lies O(√Δs) away, along the old tangent. And the chord
/// must agree with the tangent at x₁ to within the angle limit, as the
/// chord and tangent of any short smooth step do. The guards apply too.
fn check(
    problem: &dyn BvpProblem,
    base: &Solution,
    point: &Solution,
    along: &Tangent,
    step: f64,
    rules: &StepRules<'_, '_>,
    solver: &mut Solver,
) -> Result<(), String> {
    let limits = rules.continuity;
    if !limits.enabled {
        return Ok(());
    }
    let chord = [
        (1.0, PointView::new(&point.function, point.lambda)),
        (-1.0, PointView::new(&base.function, base.lambda)),
    ];
    let length = combination_norm(&chord).map_err(|e| e.to_string())?;
    let min_cosine = limits.max_angle_degrees.to_radians().sin();
    if step < min_cosine * length {
        return Err(format!(
            "the first point lies {:.3e} from the branch point for Δs = {step:.3e}: \
             within {}° of the old branch's directions",
            length, limits.max_angle_degrees
        ));
    }
    let tangent = pseudo_arclength_tangent(problem, point, along, solver)
        .map_err(|e| format!("no tangent at the first point: {e}"))?;
    let turn = angle(&chord, &[(1.0, tangent.view())]).map_err(|e| e.to_string())?;
    if turn > limits.max_angle_degrees {
        return Err(format!(
            "the chord from the branch point and the tangent at the first point differ by {turn:.2}° (limit {}°)",
            limits.max_angle_degrees
        ));
    }
    rules
        .guards_pass(base, point)
        .map_err(|r| format!("rejected: {r}"))
}
