//! The run of a scenario: an exact rest solution, the displacement
//! homotopy that replaces the paper's direct-method start, and the paper's
//! sweep continuation (Algorithm 2).

use std::path::Path;
use std::time::Instant;

use bvp_core::{
    uniform_mesh, BvpProblem, InitialGuess, Solution, SolveError, Solver, SolverOptions,
};
use continuation::{
    Algorithm, Branch, Continuation, ContinuationError, ContinuityOptions, Direction, Event,
    EventKind, PointKind, StopReason, SweepOptions,
};
use optimal_control::{IndirectProblem, OcpError, OptimalControlProblem};

use crate::output::OutputError;
use crate::resume::{copy_checkpoint, Ended, ResumeError, RoundRecord};

/// Largest change of a mass's final rail angle θ_i(b) over one step or
/// sweep sub-step: a neighbouring extremal on which that mass makes one
/// more revolution differs by about 2π, and on the paper's branches no
/// accepted sub-step moves an angle by more than about 1 rad.
pub const RAIL_ANGLE_GUARD: f64 = std::f64::consts::FRAC_PI_2;

/// What every solve and continuation of a scenario runs with.
#[derive(Clone, Debug)]
pub struct RunSettings {
    /// The BVP solver's options.
    pub solver: SolverOptions,
    /// The continuity checks of every continuation.
    pub continuity: ContinuityOptions,
    /// The robot's number of moving masses: their final rail angles θ_i(b),
    /// the state's first components at s = 1, are recorded as monitors of
    /// every branch and guarded by [`RAIL_ANGLE_GUARD`].
    pub masses: usize,
    /// Whether every continuation locates branch points as well as turning
    /// points.
    pub branch_points: bool,
    /// No progress lines.
    pub quiet: bool,
}

impl RunSettings {
    /// A continuation of `problem` with these settings.
    pub fn continuation<'a>(&self, problem: &'a dyn BvpProblem) -> Continuation<'a> {
        let mut c = Continuation::new(problem, self.solver.clone())
            .continuity(self.continuity.clone())
            .quiet(self.quiet);
        if self.branch_points {
            c = c.event(Event::bifurcations());
        }
        for i in 0..self.masses {
            let name = format!("theta_{}(b)", i + 1);
            c = c.monitor(&name, move |s| final_value(s, i)).guard(
                &name,
                RAIL_ANGLE_GUARD,
                move |s| final_value(s, i),
            );
        }
        c
    }
}

/// Component `i` of a solution at s = b.
fn final_value(s: &Solution, i: usize) -> f64 {
    let last = s.n_intervals();
    s.node(last)[i]
}

/// Failures of a run, each with what was computed so far where there is
/// any.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A model could not be built.
    #[error("model: {0}")]
    Model(String),
    /// The optimal-control layer refused an input.
    #[error(transparent)]
    Ocp(#[from] OcpError),
    /// A BVP solve failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// A continuation failed; the branch so far is inside.
    #[error(transparent)]
    Continuation(#[from] ContinuationError),
    /// A start homotopy did not reach 1.
    #[error(
        "the start homotopy stopped at {reached:.6} before reaching 1 ({points} points): {why}"
    )]
    StartNotReached {
        reached: f64,
        points: usize,
        why: String,
    },
    /// Output could not be written.
    #[error("writing output: {0}")]
    Io(#[from] std::io::Error),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] crate::plots::PlotError),
    /// The output directory refused a file.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A checkpoint could not be used.
    #[error(transparent)]
    Resume(#[from] ResumeError),
    /// A continuation gave a branch without points.
    #[error("the continuation {0} has no points")]
    EmptyBranch(String),
}

/// The start of a scenario and how it was reached.
pub struct Start {
    /// The solution at full displacement and the paper's starting weights.
    pub solution: Solution,
    /// How it was reached from rest.
    pub route: Route,
    /// Wall time, s.
    pub seconds: f64,
}

/// How a start was reached from rest.
pub enum Route {
    /// One solve at μ = 1 from the solution before, which moved no mass's
    /// final rail angle by more than [`RAIL_ANGLE_GUARD`].
    Direct,
    /// The homotopy branch from rest.
    Homotopy(Branch),
}

impl std::fmt::Display for Route {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Route::Direct => write!(f, "one solve"),
            Route::Homotopy(branch) => write!(f, "homotopy, {} points", branch.points.len()),
        }
    }
}

/// Solves the rest problem at zero displacement (μ = 0) from the rest state
/// `rest(t, x)` with zero costates and multipliers, then reaches full
/// displacement μ = 1 from it ([`reach_one`]): that point replaces the
/// paper's direct-method solution (or is the first stage of it).
pub fn displacement_start<P: OptimalControlProblem>(
    problem: &IndirectProblem<P>,
    rest: &dyn Fn(f64, &mut [f64]),
    settings: &RunSettings,
) -> Result<Start, RunError> {
    let begin = Instant::now();
    let guess = problem.guess_from_states(&uniform_mesh(0.0, 1.0, 20), rest)?;
    let at_rest = bvp_core::solve(problem, 0.0, guess.to_initial_guess(), &settings.solver)?;
    let mut start = reach_one(problem, &at_rest, settings)?;
    start.seconds = begin.elapsed().as_secs_f64();
    Ok(start)
}

/// Reaches μ = 1 from `from` (at μ = `from.lambda`): first by one solve at
/// μ = 1 from it, as the paper's direct method starts, kept only if no
/// mass's final rail angle moved by more than [`RAIL_ANGLE_GUARD`], the
/// bound every continuation step of a scenario is held to (a mass gone
/// once more round its rail is another extremal); otherwise, or if Newton
/// fails, by the homotopy ([`continue_to_one`]).
pub fn reach_one<P: OptimalControlProblem>(
    problem: &IndirectProblem<P>,
    from: &Solution,
    settings: &RunSettings,
) -> Result<Start, RunError> {
    let begin = Instant::now();
    // Without the solver's restarts, a failed attempt costs one Newton
    // run.
    let direct = SolverOptions {
        restarts: 0,
        ..settings.solver.clone()
    };
    if let Ok(solution) = bvp_core::solve(problem, 1.0, InitialGuess::Solution(from), &direct) {
        let moved = (0..settings.masses)
            .map(|i| (final_value(&solution, i) - final_value(from, i)).abs())
            .fold(0.0f64, f64::max);
        if moved <= RAIL_ANGLE_GUARD {
            return Ok(Start {
                solution,
                route: Route::Direct,
                seconds: begin.elapsed().as_secs_f64(),
            });
        }
    }
    let mut start = continue_to_one(problem, from, settings)?;
    start.seconds = begin.elapsed().as_secs_f64();
    Ok(start)
}

/// Continues a homotopy parameter μ from `from.lambda` to 1 with
/// Algorithm 2 and locates μ = 1 exactly.
pub fn continue_to_one<P: OptimalControlProblem>(
    problem: &IndirectProblem<P>,
    from: &Solution,
    settings: &RunSettings,
) -> Result<Start, RunError> {
    let begin = Instant::now();
    // The arclength to μ = 1 is about 1/τ₁ in the (C.4) norm (costates and
    // multipliers can grow by orders of magnitude), and far more where the
    // path winds: the ball's torque removal changes its solution fast as
    // the torque's share w goes to 0. A sweep ends at its first sample
    // beyond μ = 1, so each may go 32 times that far at no cost past it.
    // Longer sweeps pay their fixed costs (the tangent, the end point's
    // verification) fewer times, but solve ever farther from their base
    // tangent's hyperplanes, where sub-steps fail; a path may take up to
    // 200 of them.
    let mut solver = Solver::new(settings.solver.clone());
    let tangent = continuation::unit_tangent(problem, from, None, &mut solver)?;
    let reach = 32.0 / tangent.tau.abs().max(1e-12);
    let cont = settings
        .continuation(problem)
        .event(Event::lambda(1.0).and_stop())
        .lambda_bounds(-0.5, 1.5);
    let sweep = SweepOptions::new(vec![reach; 200]).with_direction(Direction::IncreasingLambda);
    let result = cont.run(from, Algorithm::Sweep(sweep))?;
    let branch = result.branch;
    let solution = match branch
        .lambda_points()
        .find(|p| (p.lambda - 1.0).abs() < 1e-12)
    {
        Some(p) => p.solution.clone(),
        None => {
            let reached = branch.points.last().map_or(0.0, |p| p.lambda);
            return Err(RunError::StartNotReached {
                reached,
                points: branch.points.len(),
                why: result.stop.to_string(),
            });
        }
    };
    Ok(Start {
        solution,
        route: Route::Homotopy(branch),
        seconds: begin.elapsed().as_secs_f64(),
    })
}

/// The σ_max schedule of a round of the paper's continuation, and where it
/// may stop early.
pub struct Schedule {
    /// σ_max(j) of each step.
    pub sigma_max: Vec<f64>,
    /// The round ends at the point located at this μ, if it gets there.
    pub stop_at: Option<f64>,
}

/// A round of the paper's continuation.
pub struct PaperRun {
    /// The branch traced.
    pub branch: Branch,
    /// Wall time, s, including the sessions before a resume.
    pub seconds: f64,
    /// Why it stopped, when it stopped early: neither at the end of its
    /// schedule nor at its stopping event ([`failure_of`]).
    pub failure: Option<String>,
    /// Why it stopped, in every case.
    pub stop: String,
}

/// The failure of a round that stopped for `stop`: none when it completed
/// its schedule or stopped at its stopping event (the paper's target; the
/// rounds set no λ bounds), else the reason's message.
pub fn failure_of(stop: &StopReason) -> Option<String> {
    match stop {
        StopReason::Completed { .. } | StopReason::Event { .. } => None,
        other => Some(other.to_string()),
    }
}

/// The paper's sweep continuation from `start` (whose λ field must hold the
/// scenario's μ₁), with points located at the `located` values of μ.
pub fn paper_continuation<P: OptimalControlProblem>(
    problem: &IndirectProblem<P>,
    start: &Solution,
    schedule: Schedule,
    direction: Direction,
    located: Vec<f64>,
    settings: &RunSettings,
) -> Result<PaperRun, RunError> {
    paper_round(
        problem,
        Begin::Start(start),
        schedule,
        direction,
        located,
        settings,
        None,
        &mut |_| Ok(()),
    )
}

/// Where a round of the paper's continuation begins.
pub enum Begin<'s> {
    /// At this start solution.
    Start(&'s Solution),
    /// Where the checkpoint `checkpoint` left it; `ended` says how its
    /// round ended if it had (then it is not stepped further).
    Resume {
        /// The checkpoint file.
        checkpoint: &'s Path,
        /// How the round ended, from its record.
        ended: Option<Ended>,
    },
}

/// Where a round checkpoints: the continuation writes `checkpoint` after
/// every accepted point, and `record` is written beside it when the round
/// begins and again when it ends.
pub struct Saving<'s> {
    /// The checkpoint file.
    pub checkpoint: &'s Path,
    /// The round's record.
    pub record: RoundRecord,
}

/// The last point of `branch` is its stopping event at μ = `stop_at`: a
/// located λ point that the round made its last regular point.
fn ends_at_stop_event(branch: &Branch, stop_at: Option<f64>) -> Option<StopReason> {
    let mu = stop_at?;
    let last = branch.points.last()?;
    let located = branch.special.iter().any(|s| {
        s.kind == PointKind::Lambda
            && s.index + 1 == last.index
            && s.lambda == last.lambda
            && (s.lambda - mu).abs() <= 1e-6 * mu.abs().max(1.0)
    });
    located.then(|| StopReason::Event {
        event: EventKind::Lambda(mu),
        lambda: last.lambda,
    })
}

/// A round of the paper's sweep continuation with points located at the
/// `located` values of μ: begun at a start solution (whose λ field holds
/// the scenario's μ₁) or resumed from a checkpoint, checkpointing to
/// `saving` if given. `on_first` is called with the branch's first point as
/// soon as the round has it (the binaries write it out at once).
#[allow(clippy::too_many_arguments)]
pub fn paper_round<P: OptimalControlProblem>(
    problem: &IndirectProblem<P>,
    begin: Begin<'_>,
    schedule: Schedule,
    direction: Direction,
    located: Vec<f64>,
    settings: &RunSettings,
    saving: Option<Saving<'_>>,
    on_first: &mut dyn FnMut(&Solution) -> Result<(), RunError>,
) -> Result<PaperRun, RunError> {
    let begin_at = Instant::now();
    let mut cont = settings.continuation(problem);
    for &mu in &located {
        let event = Event::lambda(mu);
        cont = cont.event(if schedule.stop_at == Some(mu) {
            event.and_stop()
        } else {
            event
        });
    }
    if let Some(mu) = schedule.stop_at.filter(|mu| !located.contains(mu)) {
        cont = cont.event(Event::lambda(mu).and_stop());
    }
    if let Some(s) = &saving {
        cont = cont.checkpoint(s.checkpoint);
    }
    let sweep = SweepOptions::new(schedule.sigma_max).with_direction(direction);
    let (mut stepper, offset, ended) = match begin {
        Begin::Start(start) => {
            if let Some(s) = &saving {
                s.record.write(s.checkpoint)?;
            }
            (cont.start(start, Algorithm::Sweep(sweep))?, 0.0, None)
        }
        Begin::Resume { checkpoint, ended } => {
            if let Some(s) = &saving {
                if s.checkpoint != checkpoint {
                    copy_checkpoint(checkpoint, s.checkpoint)?;
                }
            }
            let stepper = cont.resume(checkpoint)?;
            let last = stepper.branch().points.last();
            let offset = last.map_or(0.0, |p| p.seconds);
            if !settings.quiet {
                if let Some(p) = last {
                    crate::note(&format!(
                        "resumed from {} at point {} (λ = {:.12e}){}",
                        checkpoint.display(),
                        p.index,
                        p.lambda,
                        if ended.is_some() {
                            ": the round had ended"
                        } else {
                            ""
                        }
                    ));
                }
            }
            let ended = ended.or_else(|| {
                ends_at_stop_event(stepper.branch(), schedule.stop_at).map(|stop| Ended {
                    failure: failure_of(&stop),
                    stop: stop.to_string(),
                })
            });
            (stepper, offset, ended)
        }
    };
    match stepper.branch().points.first() {
        Some(p) => on_first(&p.solution)?,
        None => return Err(RunError::EmptyBranch("round".into())),
    }
    if ended.is_none() {
        for _ in stepper.by_ref() {}
    }
    let result = stepper.finish();
    let ended = ended.unwrap_or_else(|| Ended {
        stop: result.stop.to_string(),
        failure: failure_of(&result.stop),
    });
    if let Some(Saving { checkpoint, record }) = saving {
        let record = RoundRecord {
            ended: Some(ended.clone()),
            ..record
        };
        // The branch is complete in memory and the checkpoint on disk: a
        // record left saying the round runs only makes a resume step it
        // again, to the same end.
        if let Err(e) = record.write(checkpoint) {
            crate::note(&format!("warning: {e}"));
        }
    }
    Ok(PaperRun {
        branch: result.branch,
        seconds: offset + begin_at.elapsed().as_secs_f64(),
        failure: ended.failure,
        stop: ended.stop,
    })
}
