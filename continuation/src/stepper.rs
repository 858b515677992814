//! A continuation run in progress: an iterator over the branch's points
//! that locates the events of every step, checkpoints, and ends with the
//! branch and why it stopped.

use std::path::Path;
use std::time::Instant;

use bvp_core::{Solution, Solver};
use serde::{Deserialize, Serialize};

use crate::augment::strip;
use crate::branch::{Branch, BranchPoint, PointKind, StepDiagnostics};
use crate::builder::{Algorithm, Continuation};
use crate::checkpoint::{Checkpoint, VERSION};
use crate::continuity::ContinuityOptions;
use crate::direction::Direction;
use crate::error::{at_least_one, positive, ContinuationError};
use crate::events::{locate, Event, EventKind, Located, LocationOptions, Target};
use crate::predictor_corrector::{self, PredictorCorrectorOptions, PredictorCorrectorState};
use crate::progress::Progress;
use crate::rules::{path_solver, StepRules};
use crate::step::{StepContext, StepOutcome, StepPoint, StopReason};
use crate::step_control::WorkBudget;
use crate::sweep::Sample;
use crate::sweep_predictor_corrector::{self, SweepOptions, SweepState};
use crate::switch;

/// The algorithm with its state between steps, as checkpoints keep it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) enum MethodState {
    PredictorCorrector {
        options: PredictorCorrectorOptions,
        state: PredictorCorrectorState,
    },
    Sweep {
        options: SweepOptions,
        state: SweepState,
    },
}

impl MethodState {
    /// J, the number of points after the first.
    fn steps(&self) -> usize {
        match self {
            MethodState::PredictorCorrector { options, .. } => options.max_steps,
            MethodState::Sweep { options, .. } => options.step_schedule.len(),
        }
    }

    fn name(&self) -> &'static str {
        match self {
            MethodState::PredictorCorrector { .. } => "pc",
            MethodState::Sweep { .. } => "sweep",
        }
    }

    /// Checks a state read from a checkpoint: the algorithm's options, a
    /// positive finite steplength, a well-formed tangent of the problem's
    /// sizes.
    fn validate(&self, dims: bvp_core::Dims) -> Result<(), ContinuationError> {
        let (step, tangent) = match self {
            MethodState::PredictorCorrector { options, state } => {
                options.validate()?;
                (state.step, &state.tangent)
            }
            MethodState::Sweep { options, state } => {
                options.validate()?;
                (state.substep, &state.tangent)
            }
        };
        positive("state.step", step)?;
        let invalid = |reason: String| ContinuationError::InvalidStart { reason };
        tangent
            .function
            .validate(dims)
            .map_err(|e| invalid(format!("the tangent: {e}")))?;
        if !tangent.tau.is_finite() {
            return Err(invalid(format!("the tangent's τ is {}", tangent.tau)));
        }
        Ok(())
    }

    fn set_tangent(&mut self, t: crate::tangent::Tangent) {
        match self {
            MethodState::PredictorCorrector { state, .. } => state.tangent = t,
            MethodState::Sweep { state, .. } => state.tangent = t,
        }
    }
}

/// One step's news: the point it added and the special points it located.
#[derive(Clone, Debug, PartialEq)]
pub struct StepReport {
    /// Index of the new regular point.
    pub index: usize,
    /// Its λ.
    pub lambda: f64,
    /// The special points located on the step's segment, with their λ.
    pub special: Vec<(PointKind, f64)>,
}

/// A finished run: the branch, and why it ended.
#[derive(Debug)]
pub struct ContinuationResult {
    /// The branch traced.
    pub branch: Branch,
    /// Why the run ended.
    pub stop: StopReason,
}

/// An event as a run watches for it.
#[derive(Clone, Debug)]
struct Watched {
    event: Event,
    /// The λ bound this event enforces, if it is one.
    bound: bool,
}

/// The settings a run holds to, as checkpoints keep them.
struct Settings {
    continuity: ContinuityOptions,
    budget: WorkBudget,
    location: LocationOptions,
    lambda_bounds: Option<[f64; 2]>,
}

impl Settings {
    /// Checks every threshold and tolerance, so that neither a caller nor a
    /// checkpoint can start a run that would accept or stop in silence.
    fn validate(&self) -> Result<(), ContinuationError> {
        let invalid = |name, value: f64, reason| {
            Err(ContinuationError::InvalidOption {
                name,
                value,
                reason,
            })
        };
        if let Some([lo, hi]) = self.lambda_bounds {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                let value = if lo.is_finite() { hi } else { lo };
                return invalid("lambda_bounds", value, "need finite bounds lo < hi");
            }
        }
        let c = &self.continuity;
        positive("continuity.max_distance_ratio", c.max_distance_ratio)?;
        if !(c.max_angle_degrees > 0.0 && c.max_angle_degrees <= 180.0) {
            return invalid(
                "continuity.max_angle_degrees",
                c.max_angle_degrees,
                "must lie in (0, 180]",
            );
        }
        if !(c.fold_cosine >= 0.0 && c.fold_cosine < 1.0) {
            return invalid(
                "continuity.fold_cosine",
                c.fold_cosine,
                "must lie in [0, 1)",
            );
        }
        let b = &self.budget;
        at_least_one("budget.mesh_growth", b.mesh_growth)?;
        if b.max_solves == 0 {
            return invalid("budget.max_solves", 0.0, "must be at least 1");
        }
        let l = &self.location;
        positive("location.sigma_tolerance", l.sigma_tolerance)?;
        positive(
            "location.turning_point_tolerance",
            l.turning_point_tolerance,
        )?;
        positive("location.value_tolerance", l.value_tolerance)?;
        if l.max_iterations == 0 {
            return invalid("location.max_iterations", 0.0, "must be at least 1");
        }
        at_least_one(
            "location.bracket_tolerance_factor",
            l.bracket_tolerance_factor,
        )?;
        if !(l.refinement_factor > 0.0 && l.refinement_factor <= 1.0) {
            return invalid(
                "location.refinement_factor",
                l.refinement_factor,
                "must lie in (0, 1]",
            );
        }
        Ok(())
    }
}

/// A continuation run in progress: each [`Iterator::next`] takes one step
/// and reports it; the branch grows in place ([`Stepper::branch`]) and
/// [`Stepper::finish`] hands it over with the [`StopReason`].
pub struct Stepper<'c, 'a> {
    config: &'c Continuation<'a>,
    settings: Settings,
    solver: Solver,
    progress: Progress,
    branch: Branch,
    method: MethodState,
    watched: Vec<Watched>,
    stop: Option<StopReason>,
}

fn watched_events(
    events: &[Event],
    turning_points: bool,
    bounds: Option<[f64; 2]>,
) -> Vec<Watched> {
    let mut w: Vec<Watched> = events
        .iter()
        .map(|e| Watched {
            event: e.clone(),
            bound: false,
        })
        .collect();
    // On a fold curve the turning points in μ are its cusps.
    if turning_points
        && !events
            .iter()
            .any(|e| matches!(e.kind, EventKind::TurningPoint | EventKind::Cusp))
    {
        w.push(Watched {
            event: Event::turning_points(),
            bound: false,
        });
    }
    if let Some([lo, hi]) = bounds {
        for l in [lo, hi] {
            w.push(Watched {
                event: Event::lambda(l).and_stop(),
                bound: true,
            });
        }
    }
    w
}

/// The ways a configured run begins.
impl<'a> Continuation<'a> {
    /// Starts the run from `start` (at λ₁ = `start.lambda`): checks the
    /// options, checks the start (re-solving it if it is not a solution to
    /// the tolerances), computes its tangent and makes it the branch's
    /// first point.
    pub fn start(
        &self,
        start: &Solution,
        algorithm: Algorithm,
    ) -> Result<Stepper<'_, 'a>, ContinuationError> {
        Stepper::start(self, start, algorithm, None)
    }

    /// Switches to the other branch at the located branch point `at` (a
    /// [`crate::PointKind::Bifurcation`] point of a branch of this
    /// problem) and starts a run along it, leaving the branch point on the
    /// side `direction` picks: [`Direction::Forward`] along its
    /// [`BranchPoint::null_direction`], [`Direction::Backward`] against it,
    /// or the side where λ increases or decreases. The first point solves
    /// (D.14) along that direction and passes the continuity checks; the
    /// run's first tangent is oriented away from the branch point, and the
    /// algorithm's own direction option is not used.
    pub fn switch_branch(
        &self,
        at: &BranchPoint,
        direction: Direction,
        algorithm: Algorithm,
    ) -> Result<Stepper<'_, 'a>, ContinuationError> {
        let mut solver = path_solver(self.solver.clone());
        let rules = StepRules {
            continuity: &self.continuity,
            guards: &self.guards,
            budget: &self.budget,
        };
        let (first, along) = switch::first_point(
            self.problem,
            at,
            direction,
            &self.switching,
            &rules,
            &mut solver,
        )?;
        Stepper::start(self, &first, algorithm, Some(&along))
    }

    /// Starts the run and steps it to its end.
    pub fn run(
        &self,
        start: &Solution,
        algorithm: Algorithm,
    ) -> Result<ContinuationResult, ContinuationError> {
        let mut stepper = self.start(start, algorithm)?;
        for _ in stepper.by_ref() {}
        Ok(stepper.finish())
    }

    /// Continues the run saved in the checkpoint at `path` with the same
    /// algorithm and options: the monitors (matched by name), guards,
    /// quiet mode and checkpoint path are this configuration's; the solver
    /// options, events, bounds, checks, budget and location tolerances
    /// come from the file.
    pub fn resume(&self, path: impl AsRef<Path>) -> Result<Stepper<'_, 'a>, ContinuationError> {
        Stepper::resume(self, path.as_ref())
    }
}

impl<'c, 'a> Stepper<'c, 'a> {
    /// Starts a run from `start`; `along`, if given, orients the first
    /// tangent (it borders (C.12), and the tangent points its way) in place
    /// of the algorithm's direction option.
    pub(crate) fn start(
        config: &'c Continuation<'a>,
        start: &Solution,
        algorithm: Algorithm,
        along: Option<&crate::tangent::Tangent>,
    ) -> Result<Self, ContinuationError> {
        let settings = Settings {
            continuity: config.continuity.clone(),
            budget: config.budget.clone(),
            location: config.location.clone(),
            lambda_bounds: config.lambda_bounds,
        };
        settings.validate()?;
        config.check_events(&config.events)?;
        let mut solver = path_solver(config.solver.clone());
        let progress = Progress {
            quiet: config.quiet,
            start: Instant::now(),
            offset: 0.0,
        };
        let name = match &algorithm {
            Algorithm::PredictorCorrector(_) => "pc",
            Algorithm::Sweep(_) => "sweep",
        };
        let start = config.checked_start(start, &mut solver, &|m| progress.note(name, m))?;
        let tangent_failed = |source| ContinuationError::StartTangent { source };
        let method = match algorithm {
            Algorithm::PredictorCorrector(options) => {
                options.validate()?;
                let state = predictor_corrector::first_state(
                    config.problem,
                    &start,
                    &options,
                    along,
                    &mut solver,
                )
                .map_err(tangent_failed)?;
                MethodState::PredictorCorrector { options, state }
            }
            Algorithm::Sweep(options) => {
                options.validate()?;
                let state = sweep_predictor_corrector::first_state(
                    config.problem,
                    &start,
                    &options,
                    along,
                    &mut solver,
                )
                .map_err(tangent_failed)?;
                MethodState::Sweep { options, state }
            }
        };
        let mut stepper = Self {
            config,
            settings,
            solver,
            progress,
            branch: Branch {
                monitor_names: config.monitors.iter().map(|m| m.0.clone()).collect(),
                ..Branch::default()
            },
            watched: watched_events(&config.events, config.turning_points, config.lambda_bounds),
            method,
            stop: None,
        };
        let (tau, sign) = match &stepper.method {
            MethodState::PredictorCorrector { state, .. } => {
                (state.tangent.tau, state.tangent.determinant_sign)
            }
            MethodState::Sweep { state, .. } => (state.tangent.tau, state.tangent.determinant_sign),
        };
        let first = stepper.make_point(
            PointKind::Regular,
            0,
            start,
            0.0,
            tau,
            0,
            0,
            StepDiagnostics {
                determinant_sign: sign,
                ..StepDiagnostics::default()
            },
        );
        stepper.report_point(&first);
        stepper.branch.points.push(first);
        stepper.save();
        Ok(stepper)
    }

    pub(crate) fn resume(
        config: &'c Continuation<'a>,
        path: &Path,
    ) -> Result<Self, ContinuationError> {
        let cp: Checkpoint<MethodState> = Checkpoint::read(path)?;
        let bad = |message: String| ContinuationError::Checkpoint {
            path: path.display().to_string(),
            message,
        };
        let names: Vec<String> = config.monitors.iter().map(|m| m.0.clone()).collect();
        if names != cp.branch.monitor_names {
            return Err(bad(format!(
                "the branch has monitors {:?}, this run {names:?}",
                cp.branch.monitor_names
            )));
        }
        if cp.branch.points.is_empty() {
            return Err(bad("the branch has no points".into()));
        }
        cp.branch
            .validate()
            .map_err(|e| bad(format!("branch: {e}")))?;
        let dims = config.problem.dims();
        let found = cp.branch.points[0].solution.dims();
        if found != dims {
            return Err(bad(format!(
                "the branch's solutions have n = {}, n_p = {}, the problem n = {}, n_p = {}",
                found.n, found.n_params, dims.n, dims.n_params
            )));
        }
        cp.state.validate(dims).map_err(|e| bad(e.to_string()))?;
        let settings = Settings {
            continuity: cp.continuity,
            budget: cp.budget,
            location: cp.location,
            lambda_bounds: cp.lambda_bounds,
        };
        settings
            .validate()
            .map_err(|e| bad(format!("settings: {e}")))?;
        config.check_events(&cp.events)?;
        let offset = cp.branch.points.last().map_or(0.0, |p| p.seconds);
        Ok(Self {
            config,
            settings,
            solver: path_solver(cp.solver),
            progress: Progress {
                quiet: config.quiet,
                start: Instant::now(),
                offset,
            },
            watched: watched_events(&cp.events, false, cp.lambda_bounds),
            branch: cp.branch,
            method: cp.state,
            stop: None,
        })
    }

    /// The branch so far.
    pub fn branch(&self) -> &Branch {
        &self.branch
    }

    /// Why the run stopped, once it has.
    pub fn stop_reason(&self) -> Option<&StopReason> {
        self.stop.as_ref()
    }

    /// The branch and why the run ended; a run not yet at its end is
    /// reported as completed after the steps it took.
    pub fn finish(self) -> ContinuationResult {
        let steps = self.branch.points.len().saturating_sub(1);
        ContinuationResult {
            branch: self.branch,
            stop: self.stop.unwrap_or(StopReason::Completed { steps }),
        }
    }

    /// A branch point for `solution`.
    #[allow(clippy::too_many_arguments)]
    fn make_point(
        &self,
        kind: PointKind,
        index: usize,
        solution: Solution,
        sigma: f64,
        tau: f64,
        newton_iterations: usize,
        substeps: usize,
        diagnostics: StepDiagnostics,
    ) -> BranchPoint {
        let mut solution = solution;
        solution.stats.mesh_history.clear();
        solution.parameter_derivative = None;
        BranchPoint {
            kind,
            index,
            lambda: solution.lambda,
            sigma,
            tau,
            mesh_intervals: solution.n_intervals(),
            monitors: self
                .config
                .monitors
                .iter()
                .map(|(_, f)| f(&solution))
                .collect(),
            solution,
            newton_iterations,
            substeps,
            seconds: self.progress.elapsed(),
            diagnostics,
            null_direction: None,
            event: None,
        }
    }

    fn report_point(&self, p: &BranchPoint) {
        self.progress.point(
            self.method.name(),
            p.index,
            self.method.steps(),
            p.lambda,
            p.sigma,
            p.newton_iterations,
            p.mesh_intervals,
        );
    }

    /// Writes the checkpoint, when one is configured; a failure stops the
    /// run (the branch in memory is complete).
    fn save(&mut self) {
        let Some(path) = &self.config.checkpoint else {
            return;
        };
        let cp = Checkpoint {
            version: VERSION,
            solver: self.solver.options().clone(),
            continuity: self.settings.continuity.clone(),
            budget: self.settings.budget.clone(),
            location: self.settings.location.clone(),
            events: self
                .watched
                .iter()
                .filter(|w| !w.bound)
                .map(|w| w.event.clone())
                .collect(),
            lambda_bounds: self.settings.lambda_bounds,
            state: self.method.clone(),
            branch: self.branch.clone(),
        };
        if let Err(e) = cp.write(path) {
            self.stop = Some(StopReason::Checkpoint {
                path: path.display().to_string(),
                message: e.to_string(),
            });
        }
    }

    /// Locates the watched events on the step's segment, ordered by σ.
    fn locate_events(
        &mut self,
        base: &Solution,
        step: &StepPoint,
        tangent_before: &crate::tangent::Tangent,
    ) -> Vec<(Watched, Located)> {
        let rules = StepRules {
            continuity: &self.settings.continuity,
            guards: &self.config.guards,
            budget: &self.settings.budget,
        };
        let dims = self.config.problem.dims();
        let lambdas: Vec<f64> = step.samples.iter().map(Sample::lambda).collect();
        let mut found = Vec::new();
        for w in self.watched.clone() {
            let monitor;
            let target = match &w.event.kind {
                EventKind::TurningPoint | EventKind::Cusp => {
                    if tangent_before.tau * step.tangent.tau >= 0.0 {
                        continue;
                    }
                    Target::Fold
                }
                // The determinant's sign comes with every tangent, but on
                // the point's mesh, which need not resolve the
                // linearization (y = 0 is exact on two intervals, sin 3s is
                // not): the test function's sign at the step's ends, on
                // adapted meshes, decides.
                EventKind::Bifurcation => Target::Bifurcation,
                EventKind::Lambda(l) => {
                    if !lambdas
                        .windows(2)
                        .any(|p| (p[0] - l) * (p[1] - l) <= 0.0 && p[1] != *l)
                    {
                        continue;
                    }
                    Target::Lambda(*l)
                }
                EventKind::Monitor { name, value } => {
                    let Ok(k) = self.config.monitor_index(name) else {
                        continue;
                    };
                    monitor = &self.config.monitors[k].1;
                    let at = |s: &crate::sweep::Sample| {
                        monitor(&strip(&s.solution, dims, None).0) - value
                    };
                    let values: Vec<f64> = step.samples.iter().map(at).collect();
                    if !values.windows(2).any(|p| p[0] * p[1] <= 0.0 && p[1] != 0.0) {
                        continue;
                    }
                    Target::Monitor(&**monitor, *value)
                }
            };
            match locate(
                self.config.problem,
                base,
                tangent_before,
                &step.samples,
                target,
                &rules,
                &self.settings.location,
                &mut self.solver,
            ) {
                Ok(Some(loc)) => found.push((w, loc)),
                Ok(None) => {}
                Err(e) => self.progress.note(
                    self.method.name(),
                    &format!("could not locate {:?}: {e}", w.event.kind),
                ),
            }
        }
        found.sort_by(|a, b| a.1.sigma.total_cmp(&b.1.sigma));
        found
    }
}

impl Iterator for Stepper<'_, '_> {
    type Item = StepReport;

    fn next(&mut self) -> Option<StepReport> {
        if self.stop.is_some() {
            return None;
        }
        let j = self.branch.points.len();
        if j > self.method.steps() {
            self.stop = Some(StopReason::Completed { steps: j - 1 });
            return None;
        }
        let base = self.branch.points.last()?.solution.clone();
        let tangent_before = match &self.method {
            MethodState::PredictorCorrector { state, .. } => state.tangent.clone(),
            MethodState::Sweep { state, .. } => state.tangent.clone(),
        };
        let stop_lambdas: Vec<f64> = self
            .watched
            .iter()
            .filter(|w| w.event.stop || w.bound)
            .filter_map(|w| match w.event.kind {
                EventKind::Lambda(l) => Some(l),
                _ => None,
            })
            .collect();
        let mut ctx = StepContext {
            problem: self.config.problem,
            solver: &mut self.solver,
            stop_lambdas: &stop_lambdas,
            rules: StepRules {
                continuity: &self.settings.continuity,
                guards: &self.config.guards,
                budget: &self.settings.budget,
            },
        };
        let outcome = match &mut self.method {
            MethodState::PredictorCorrector { options, state } => {
                predictor_corrector::step(&mut ctx, j, &base, state, options)
            }
            MethodState::Sweep { options, state } => {
                sweep_predictor_corrector::step(&mut ctx, j, &base, state, options)
            }
        };
        let step = match outcome {
            StepOutcome::Point(p) => p,
            StepOutcome::Stopped(reason) => {
                self.progress
                    .note(self.method.name(), &format!("stopped: {reason}"));
                self.stop = Some(reason);
                return None;
            }
        };
        for note in &step.diagnostics.notes {
            self.progress
                .note(self.method.name(), &format!("step {j}: {note}"));
        }
        let located = self.locate_events(&base, &step, &tangent_before);
        let mut special = Vec::new();
        let mut stop_at = None;
        for (w, loc) in located {
            let kind = match w.event.kind {
                EventKind::TurningPoint => PointKind::Fold,
                EventKind::Bifurcation => PointKind::Bifurcation,
                EventKind::Cusp => PointKind::Cusp,
                EventKind::Lambda(_) => PointKind::Lambda,
                EventKind::Monitor { .. } => PointKind::Monitor,
            };
            let diagnostics = StepDiagnostics {
                determinant_sign: loc.tangent.determinant_sign,
                notes: loc.notes.clone(),
                ..StepDiagnostics::default()
            };
            let mut bp = self.make_point(
                kind,
                j - 1,
                loc.point.clone(),
                loc.sigma,
                loc.tangent.tau,
                loc.newton_iterations,
                loc.evaluations,
                diagnostics,
            );
            bp.null_direction = loc.null_direction.clone();
            bp.event = Some(w.event.kind.clone());
            self.progress.note(
                self.method.name(),
                &format!(
                    "{kind:?} point after point {}: λ = {:.12e} (σ = {:.6e})",
                    j - 1,
                    bp.lambda,
                    bp.sigma
                ),
            );
            special.push((kind, bp.lambda));
            self.branch.special.push(bp);
            if w.event.stop {
                stop_at = Some((w, loc));
                break;
            }
        }
        let point = match stop_at {
            Some((w, loc)) => {
                // The run ends on the located point: it becomes the
                // branch's last regular point, with its own tangent.
                self.stop = Some(if w.bound {
                    StopReason::Bound { lambda: loc.lambda }
                } else {
                    StopReason::Event {
                        event: w.event.kind.clone(),
                        lambda: loc.lambda,
                    }
                });
                let mut diagnostics = StepDiagnostics {
                    determinant_sign: loc.tangent.determinant_sign,
                    ..step.diagnostics.clone()
                };
                diagnostics.notes.extend(loc.notes);
                let tau = loc.tangent.tau;
                self.method.set_tangent(loc.tangent);
                self.make_point(
                    PointKind::Regular,
                    j,
                    loc.point,
                    loc.sigma,
                    tau,
                    step.newton_iterations + loc.newton_iterations,
                    step.substeps,
                    diagnostics,
                )
            }
            None => {
                let StepPoint {
                    point,
                    sigma,
                    tangent,
                    diagnostics,
                    newton_iterations,
                    substeps,
                    ..
                } = *step;
                let tau = tangent.tau;
                self.method.set_tangent(tangent);
                self.make_point(
                    PointKind::Regular,
                    j,
                    point,
                    sigma,
                    tau,
                    newton_iterations,
                    substeps,
                    diagnostics,
                )
            }
        };
        self.report_point(&point);
        let report = StepReport {
            index: j,
            lambda: point.lambda,
            special,
        };
        self.branch.points.push(point);
        self.save();
        Some(report)
    }
}
