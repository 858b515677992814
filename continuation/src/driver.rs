//! The continuation driver shared by both algorithms: monitors, user
//! points, fold location, progress, checkpoints.

use std::path::{Path, PathBuf};
use std::time::Instant;

use bvp_core::{BvpProblem, InitialGuess, Solution, Solver, SolverOptions};
use serde::{Deserialize, Serialize};

use crate::branch::{Branch, BranchPoint, PointKind, StepDiagnostics};
use crate::checkpoint::{Checkpoint, State};
use crate::continuity::{ContinuityOptions, Guard};
use crate::error::ContinuationError;
use crate::events::{locate, Target};
use crate::inner_product::Tangent;
use crate::progress::Progress;
use crate::step_control::WorkBudget;
use crate::sweep::{Sample, StepRules};

/// Direction of the first step, the paper's d.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Direction {
    /// d = 1: the tangent as computed (τ₁ > 0 for Algorithm 1).
    #[default]
    Forward,
    /// d = −1: the reversed tangent.
    Backward,
    /// d = 2: the sign that makes λ increase in the first step.
    IncreasingLambda,
    /// d = −2: the sign that makes λ decrease in the first step.
    DecreasingLambda,
}

impl Direction {
    /// From the paper's d ∈ {−2, −1, 1, 2}.
    pub fn from_paper(d: i32) -> Option<Self> {
        match d {
            1 => Some(Direction::Forward),
            -1 => Some(Direction::Backward),
            2 => Some(Direction::IncreasingLambda),
            -2 => Some(Direction::DecreasingLambda),
            _ => None,
        }
    }

    /// The sign applied to the first tangent with λ component `tau`
    /// (lines 6-9 of Algorithm 2).
    pub fn sign(self, tau: f64) -> f64 {
        match self {
            Direction::Forward => 1.0,
            Direction::Backward => -1.0,
            Direction::IncreasingLambda => {
                if tau < 0.0 {
                    -1.0
                } else {
                    1.0
                }
            }
            Direction::DecreasingLambda => {
                if tau < 0.0 {
                    1.0
                } else {
                    -1.0
                }
            }
        }
    }
}

type Monitor<'a> = Box<dyn Fn(&Solution) -> f64 + 'a>;

/// A continuation run on one problem: configure with the builder methods,
/// then run [`Continuation::pac`] (Algorithm 1), [`Continuation::sweep_pac`]
/// (Algorithm 2) or [`Continuation::resume`].
pub struct Continuation<'a, P: ?Sized> {
    pub(crate) problem: &'a P,
    pub(crate) solver_options: SolverOptions,
    monitors: Vec<(String, Monitor<'a>)>,
    pub(crate) user_points: Vec<f64>,
    pub(crate) locate_folds: bool,
    pub(crate) continuity: ContinuityOptions,
    pub(crate) budget: WorkBudget,
    guards: Vec<Guard<'a>>,
    quiet: bool,
    checkpoint: Option<PathBuf>,
}

/// Per-run bookkeeping.
pub(crate) struct Run {
    pub branch: Branch,
    pub progress: Progress,
    pub solver: Solver,
}

impl<'a, P: BvpProblem + ?Sized> Continuation<'a, P> {
    /// A run on `problem` whose BVP solves use `solver_options`. Defaults:
    /// no monitors, no user points, folds located, the continuity checks
    /// and work budget at their defaults, no guards, progress on stderr, no
    /// checkpoint.
    pub fn new(problem: &'a P, solver_options: SolverOptions) -> Self {
        Self {
            problem,
            solver_options,
            monitors: Vec::new(),
            user_points: Vec::new(),
            locate_folds: true,
            continuity: ContinuityOptions::default(),
            budget: WorkBudget::default(),
            guards: Vec::new(),
            quiet: false,
            checkpoint: None,
        }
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

    /// What every solve of a step is held to.
    pub(crate) fn rules(&self) -> StepRules<'_, 'a> {
        StepRules {
            continuity: &self.continuity,
            guards: &self.guards,
            budget: &self.budget,
        }
    }

    /// The start checked: a start whose defect or boundary residual exceeds
    /// the solver's tolerances is re-solved from itself (it may be a guess,
    /// or a solution of a neighbouring λ); one that cannot be re-solved is
    /// refused.
    pub(crate) fn checked_start(
        &self,
        start: &Solution,
        run: &mut Run,
    ) -> Result<Solution, ContinuationError> {
        let invalid = |reason: String| ContinuationError::InvalidStart { reason };
        let res = bvp_core::residuals(self.problem, start, &self.solver_options)
            .map_err(|e| invalid(e.to_string()))?;
        let mut start = start.clone();
        if !res.within(&self.solver_options) {
            run.progress.note(
                "start",
                &format!(
                    "the start is not a solution to the tolerances (defect {:.3e}, boundary residual {:.3e}): re-solving it",
                    res.max_defect, res.bc_residual
                ),
            );
            start = run
                .solver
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

    /// Records `f(solution)` at every point under `name`.
    pub fn monitor(mut self, name: &str, f: impl Fn(&Solution) -> f64 + 'a) -> Self {
        self.monitors.push((name.to_string(), Box::new(f)));
        self
    }

    /// λ values at which points are located exactly on the branch (AUTO's
    /// UZ) whenever a step crosses them.
    pub fn user_points(mut self, lambdas: Vec<f64>) -> Self {
        self.user_points = lambdas;
        self
    }

    /// Whether turning points are located (default true).
    pub fn locate_folds(mut self, on: bool) -> Self {
        self.locate_folds = on;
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

    pub(crate) fn start_run(&self, branch: Option<Branch>) -> Run {
        let offset = branch
            .as_ref()
            .and_then(|b| b.points.last().map(|p| p.seconds))
            .unwrap_or(0.0);
        let branch = branch.unwrap_or_else(|| Branch {
            monitor_names: self.monitors.iter().map(|m| m.0.clone()).collect(),
            ..Branch::default()
        });
        Run {
            branch,
            progress: Progress {
                quiet: self.quiet,
                start: Instant::now(),
                offset,
            },
            solver: Solver::new(self.solver_options.clone()),
        }
    }

    /// A branch point for `solution` at λ.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn make_point(
        &self,
        run: &Run,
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
        BranchPoint {
            kind,
            index,
            lambda: solution.lambda,
            sigma,
            tau,
            mesh_intervals: solution.n_intervals(),
            monitors: self.monitors.iter().map(|(_, f)| f(&solution)).collect(),
            solution,
            newton_iterations,
            substeps,
            seconds: run.progress.elapsed(),
            diagnostics,
        }
    }

    /// Locates folds (when τ changes sign from `tau_prev` to `tau_next`) and
    /// user points on the segment from point `index` (`base`, oriented
    /// tangent `tangent`) through `samples`, and records them.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn segment_events(
        &self,
        run: &mut Run,
        index: usize,
        base: &Solution,
        tangent: &Tangent,
        samples: &[Sample],
        tau_next: f64,
        algorithm: &str,
    ) {
        let sigma_end = samples.last().map(|s| s.sigma).unwrap_or(0.0);
        let sigma_tol = 1e-12 * sigma_end.max(1.0);
        let mut targets: Vec<Target> = Vec::new();
        if self.locate_folds && tangent.tau * tau_next < 0.0 {
            targets.push(Target::Fold);
        }
        for &lu in &self.user_points {
            let crosses = samples.windows(2).any(|w| {
                let a = w[0]
                    .solution
                    .function
                    .params
                    .last()
                    .copied()
                    .unwrap_or(f64::NAN)
                    - lu;
                let b = w[1]
                    .solution
                    .function
                    .params
                    .last()
                    .copied()
                    .unwrap_or(f64::NAN)
                    - lu;
                a * b <= 0.0 && b != 0.0
            });
            if crosses {
                targets.push(Target::Lambda(lu));
            }
        }
        for target in targets {
            let value_tol = match target {
                Target::Fold => 1e-10,
                Target::Lambda(l) => 1e-13 * l.abs().max(1.0),
            };
            let found = locate(
                self.problem,
                base,
                tangent,
                samples,
                target,
                &self.rules(),
                &mut run.solver,
                sigma_tol,
                value_tol,
            );
            match found {
                Ok(Some(loc)) => {
                    let kind = match target {
                        Target::Fold => PointKind::Fold,
                        Target::Lambda(_) => PointKind::User,
                    };
                    let mut point = loc.point;
                    point.lambda = loc.lambda;
                    let bp = self.make_point(
                        run,
                        kind,
                        index,
                        point,
                        loc.sigma,
                        loc.tau,
                        loc.newton_iterations,
                        loc.evaluations,
                        StepDiagnostics {
                            determinant_sign: loc.determinant_sign,
                            ..StepDiagnostics::default()
                        },
                    );
                    run.progress.note(
                        algorithm,
                        &format!(
                            "{} after point {index}: λ = {:.12e} (σ = {:.6e})",
                            match kind {
                                PointKind::Fold => "turning point",
                                _ => "user point",
                            },
                            bp.lambda,
                            bp.sigma
                        ),
                    );
                    run.branch.special.push(bp);
                }
                Ok(None) => {}
                Err(e) => run.progress.note(
                    algorithm,
                    &format!("could not locate {target:?} after point {index}: {e}"),
                ),
            }
        }
    }

    /// Writes the checkpoint, when one is configured.
    pub(crate) fn save(&self, run: &Run, state: State) -> Result<(), ContinuationError> {
        if let Some(path) = &self.checkpoint {
            Checkpoint {
                version: 1,
                solver: self.solver_options.clone(),
                user_points: self.user_points.clone(),
                locate_folds: self.locate_folds,
                continuity: self.continuity.clone(),
                budget: self.budget.clone(),
                state,
                branch: run.branch.clone(),
            }
            .write(path)?;
        }
        Ok(())
    }

    /// Continues the run saved in the checkpoint at `path` with the same
    /// algorithm and options (monitors, guards, quiet mode and the
    /// checkpoint path of `self` apply; solver options, user points, fold
    /// location, continuity checks and work budget come from the file).
    pub fn resume(&self, path: impl AsRef<Path>) -> Result<Branch, ContinuationError> {
        let cp = Checkpoint::read(path.as_ref())?;
        let mut me = Continuation {
            problem: self.problem,
            solver_options: cp.solver.clone(),
            monitors: Vec::new(),
            user_points: cp.user_points.clone(),
            locate_folds: cp.locate_folds,
            continuity: cp.continuity.clone(),
            budget: cp.budget.clone(),
            guards: Vec::new(),
            quiet: self.quiet,
            checkpoint: self.checkpoint.clone(),
        };
        me.monitors = self
            .monitors
            .iter()
            .map(|(n, f)| (n.clone(), Box::new(|s: &Solution| f(s)) as Monitor<'_>))
            .collect();
        me.guards = self
            .guards
            .iter()
            .map(|g| Guard {
                name: g.name.clone(),
                quantity: Box::new(|s: &Solution| (g.quantity)(s)),
                max_change: g.max_change,
            })
            .collect();
        let run = me.start_run(Some(cp.branch));
        match cp.state {
            State::Pac {
                options,
                sigma,
                tangent,
            } => me.pac_loop(run, &options, sigma, tangent),
            State::Sweep {
                options,
                substep,
                tangent,
            } => me.sweep_loop(run, &options, substep, tangent),
        }
    }
}

/// Validates a positive finite option.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<(), ContinuationError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ContinuationError::InvalidOption {
            name,
            value,
            reason: "must be finite and positive",
        })
    }
}

/// Whether λ left the optional bounds.
pub(crate) fn outside(bounds: Option<[f64; 2]>, lambda: f64) -> bool {
    matches!(bounds, Some([lo, hi]) if lambda < lo || lambda > hi)
}
