//! A continuation run's configuration: the problem, the solver's options,
//! monitors, events, checks and budgets, and where it checkpoints. Runs
//! start from it in [`crate::stepper`].

use std::path::{Path, PathBuf};

use bvp_core::{BvpProblem, InitialGuess, Solution, SolverOptions};

use crate::continuity::{ContinuityOptions, Guard};
use crate::error::ContinuationError;
use crate::events::{Event, EventKind, LocationOptions};
use crate::predictor_corrector::PredictorCorrectorOptions;
use crate::step_control::WorkBudget;
use crate::sweep_predictor_corrector::SweepOptions;
use crate::switch::SwitchOptions;

/// Which of the paper's algorithms traces the branch.
#[derive(Clone, Debug, PartialEq)]
pub enum Algorithm {
    /// Algorithm 1, predictor-corrector continuation (Appendix C).
    PredictorCorrector(PredictorCorrectorOptions),
    /// Algorithm 2, sweep predictor-corrector continuation (Appendix D).
    Sweep(SweepOptions),
}

pub(crate) type Monitor<'a> = Box<dyn Fn(&Solution) -> f64 + 'a>;

/// A continuation run on one problem: configure it with the builder
/// methods, then [`start`](Self::start) it and step the [`crate::Stepper`], or
/// [`run`](Self::run) it to its end.
pub struct Continuation<'a> {
    pub(crate) problem: &'a dyn BvpProblem,
    pub(crate) solver: SolverOptions,
    pub(crate) monitors: Vec<(String, Monitor<'a>)>,
    pub(crate) events: Vec<Event>,
    pub(crate) turning_points: bool,
    pub(crate) lambda_bounds: Option<[f64; 2]>,
    pub(crate) continuity: ContinuityOptions,
    pub(crate) budget: WorkBudget,
    pub(crate) location: LocationOptions,
    pub(crate) guards: Vec<Guard<'a>>,
    pub(crate) switching: SwitchOptions,
    pub(crate) quiet: bool,
    pub(crate) checkpoint: Option<PathBuf>,
}

impl<'a> Continuation<'a> {
    /// A run on `problem` whose BVP solves use `solver`. Defaults: no
    /// monitors, turning points located, no other events, no λ bounds, the
    /// continuity checks, work budget and location tolerances at their
    /// defaults, no guards, progress on stderr, no checkpoint.
    pub fn new(problem: &'a dyn BvpProblem, solver: SolverOptions) -> Self {
        Self {
            problem,
            solver,
            monitors: Vec::new(),
            events: Vec::new(),
            turning_points: true,
            lambda_bounds: None,
            continuity: ContinuityOptions::default(),
            budget: WorkBudget::default(),
            location: LocationOptions::default(),
            guards: Vec::new(),
            switching: SwitchOptions::default(),
            quiet: false,
            checkpoint: None,
        }
    }

    /// Records `f(solution)` at every point under `name`; events may watch
    /// it by that name.
    pub fn monitor(mut self, name: &str, f: impl Fn(&Solution) -> f64 + 'a) -> Self {
        self.monitors.push((name.to_string(), Box::new(f)));
        self
    }

    /// Locates `event` whenever a step crosses it (and stops there if it
    /// says so).
    pub fn event(mut self, event: Event) -> Self {
        self.events.push(event);
        self
    }

    /// Whether turning points in λ are located (default true).
    pub fn turning_points(mut self, on: bool) -> Self {
        self.turning_points = on;
        self
    }

    /// Ends the run on the point where λ leaves [lo, hi], located at the
    /// bound.
    pub fn lambda_bounds(mut self, lo: f64, hi: f64) -> Self {
        self.lambda_bounds = Some([lo, hi]);
        self
    }

    /// The continuity checks every accepted point must pass (default
    /// [`ContinuityOptions::default`]).
    pub fn continuity(mut self, options: ContinuityOptions) -> Self {
        self.continuity = options;
        self
    }

    /// The work one step may spend (default [`WorkBudget::default`]).
    pub fn budget(mut self, budget: WorkBudget) -> Self {
        self.budget = budget;
        self
    }

    /// Event location's tolerances and budgets (default
    /// [`LocationOptions::default`]).
    pub fn location(mut self, options: LocationOptions) -> Self {
        self.location = options;
        self
    }

    /// Rejects any step (and sweep sub-step) over which `quantity` changes
    /// by more than `max_change`: a quantity that cannot jump along a
    /// branch. Applies while the continuity checks are enabled.
    pub fn guard(
        mut self,
        name: &str,
        max_change: f64,
        quantity: impl Fn(&Solution) -> f64 + 'a,
    ) -> Self {
        self.guards.push(Guard {
            name: name.to_string(),
            quantity: Box::new(quantity),
            max_change,
        });
        self
    }

    /// How [`switch_branch`](Self::switch_branch) finds the other
    /// branch's first point (default [`SwitchOptions::default`]).
    pub fn switching(mut self, options: SwitchOptions) -> Self {
        self.switching = options;
        self
    }

    /// Suppresses the progress lines (default false).
    pub fn quiet(mut self, on: bool) -> Self {
        self.quiet = on;
        self
    }

    /// Writes a checkpoint to `path` after every accepted point.
    pub fn checkpoint(mut self, path: impl AsRef<Path>) -> Self {
        self.checkpoint = Some(path.as_ref().to_path_buf());
        self
    }

    /// The monitor registered under `name`.
    pub(crate) fn monitor_index(&self, name: &str) -> Result<usize, ContinuationError> {
        self.monitors
            .iter()
            .position(|(n, _)| n == name)
            .ok_or_else(|| ContinuationError::UnknownMonitor {
                name: name.to_string(),
                known: self.monitors.iter().map(|(n, _)| n.clone()).collect(),
            })
    }

    /// Checks that every monitor an event watches is registered.
    pub(crate) fn check_events(&self, events: &[Event]) -> Result<(), ContinuationError> {
        for e in events {
            if let EventKind::Monitor { name, .. } = &e.kind {
                self.monitor_index(name)?;
            }
        }
        Ok(())
    }

    /// The start checked: a start the solver would not accept at its
    /// tolerances ([`bvp_core::Residuals::accepted`]: its defect and
    /// boundary residual within them, or under global-error control a
    /// verification at these or tighter ones) is re-solved from itself (it
    /// may be a guess, or a solution of a neighbouring λ); one that cannot be
    /// re-solved is refused.
    pub(crate) fn checked_start(
        &self,
        start: &Solution,
        solver: &mut bvp_core::Solver,
        note: &dyn Fn(&str),
    ) -> Result<Solution, ContinuationError> {
        let invalid = |reason: String| ContinuationError::InvalidStart { reason };
        let res = bvp_core::residuals(self.problem, start, &self.solver)
            .map_err(|e| invalid(e.to_string()))?;
        let mut start = start.clone();
        if !res.accepted(&start, &self.solver) {
            note(&format!(
                "the start is not a solution to the tolerances (defect {:.3e}, boundary residual {:.3e}): re-solving it",
                res.max_defect, res.bc_residual
            ));
            start = solver
                .solve(self.problem, start.lambda, InitialGuess::Solution(&start))
                .map_err(|e| {
                    invalid(format!(
                        "defect {:.3e} and boundary residual {:.3e} exceed the tolerances, and re-solving failed: {e}",
                        res.max_defect, res.bc_residual
                    ))
                })?;
        }
        start.stats.mesh_history.clear();
        Ok(start)
    }
}
