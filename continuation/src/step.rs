//! What one step of either algorithm works with and gives back, and why a
//! run stops.

use std::fmt;

use bvp_core::{BvpProblem, Solution, SolveError, Solver};

use crate::branch::StepDiagnostics;
use crate::rules::StepRules;
use crate::sweep::Sample;
use crate::tangent::Tangent;

/// The problem, the solver and the rules a step runs with.
pub(crate) struct StepContext<'s, 'r, 'g> {
    pub problem: &'s dyn BvpProblem,
    pub solver: &'s mut Solver,
    pub rules: StepRules<'r, 'g>,
    /// The λ values at which a run-stopping event (a λ event with its
    /// stop, or a λ bound) lies: a sweep ends at its first sample beyond
    /// one, since the run ends there.
    pub stop_lambdas: &'s [f64],
}

/// A step's new point, with what the events of its segment need.
pub(crate) struct StepPoint {
    /// The point, on its own mesh, at its λ.
    pub point: Solution,
    /// The steplength σ that produced it.
    pub sigma: f64,
    /// The oriented unit tangent at the point.
    pub tangent: Tangent,
    /// The segment from the step's start: augmented solutions of (D.14)
    /// along the step's tangent, σ increasing from 0 (the start) to the
    /// point.
    pub samples: Vec<Sample>,
    /// How the step went.
    pub diagnostics: StepDiagnostics,
    /// Newton iterations of all its solves.
    pub newton_iterations: usize,
    /// Sub-steps (Algorithm 2) or corrector iterations (Algorithm 1).
    pub substeps: usize,
}

/// What a step gives back.
pub(crate) enum StepOutcome {
    /// A new point.
    Point(Box<StepPoint>),
    /// No new point: the run ends here.
    Stopped(StopReason),
}

/// Why a continuation run ended. The branch computed until then is kept in
/// every case.
#[derive(Debug)]
pub enum StopReason {
    /// The run took its last step (Algorithm 1's J steps, or the end of
    /// Algorithm 2's σ_max schedule).
    Completed {
        /// Points after the first.
        steps: usize,
    },
    /// A stopping event was located; the branch ends at it.
    Event {
        /// The event.
        event: crate::events::EventKind,
        /// λ at the located point.
        lambda: f64,
    },
    /// λ reached a bound; the branch ends on it.
    Bound {
        /// The bound.
        lambda: f64,
    },
    /// The steplength fell below its floor: Algorithm 1's σ < σ_min, or a
    /// sweep that could not advance σ beyond 0.
    StepFloor {
        /// The step that could not be taken.
        step: usize,
        /// Its last steplength.
        sigma: f64,
        /// Why its last try failed (a solver error or a continuity
        /// rejection).
        last_failure: String,
    },
    /// A step spent its work budget ([`crate::WorkBudget::max_solves`]).
    Budget {
        /// The step.
        step: usize,
        /// The solves it spent.
        solves: usize,
        /// Why its last try failed.
        last_failure: String,
    },
    /// A solve the algorithm cannot do without failed (a tangent).
    Failed {
        /// The step.
        step: usize,
        /// Which solve.
        stage: &'static str,
        /// The solver's error.
        source: SolveError,
    },
    /// A checkpoint could not be written; the branch in memory is complete
    /// up to the last point.
    Checkpoint {
        /// The checkpoint file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

impl StopReason {
    /// Whether the run ended as configured (its last step, a stopping
    /// event or a bound) rather than because it could not go on.
    pub fn is_success(&self) -> bool {
        matches!(
            self,
            StopReason::Completed { .. } | StopReason::Event { .. } | StopReason::Bound { .. }
        )
    }
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopReason::Completed { steps } => write!(f, "completed {steps} steps"),
            StopReason::Event { event, lambda } => {
                write!(f, "stopped at the event {event:?} (λ = {lambda:e})")
            }
            StopReason::Bound { lambda } => write!(f, "stopped at the bound λ = {lambda:e}"),
            StopReason::StepFloor {
                step,
                sigma,
                last_failure,
            } => write!(
                f,
                "step {step}: the steplength fell below its floor (σ = {sigma:.3e}); last failure: {last_failure}"
            ),
            StopReason::Budget {
                step,
                solves,
                last_failure,
            } => write!(
                f,
                "step {step}: the step's budget of {solves} solves is spent; last failure: {last_failure}"
            ),
            StopReason::Failed {
                step,
                stage,
                source,
            } => write!(f, "step {step}: {stage} failed: {source}"),
            StopReason::Checkpoint { path, message } => {
                write!(f, "the checkpoint {path} could not be written: {message}")
            }
        }
    }
}
