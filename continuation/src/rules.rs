//! What every solve of a continuation step is held to: the continuity
//! checks, the user's guards and the work budget.

use bvp_core::{ErrorControl, Solution, SolveError, Solver, SolverOptions};

use crate::continuity::{ContinuityOptions, Guard, Rejection};
use crate::inner_product::{combination_norm, PointView};
use crate::step_control::WorkBudget;

/// What a step's solves are held to: the continuity checks, the user's
/// guards and the work budget.
pub(crate) struct StepRules<'r, 'a> {
    pub continuity: &'r ContinuityOptions,
    pub guards: &'r [Guard<'a>],
    pub budget: &'r WorkBudget,
}

impl StepRules<'_, '_> {
    /// The mesh cap of the solves of a step from a point on `intervals`:
    /// every sub-step of a sweep is held to it, so that meshes cannot grow
    /// geometrically over the sub-steps of one step.
    pub fn mesh_cap(&self, intervals: usize, solver_cap: usize) -> usize {
        let grown = (self.budget.mesh_growth * intervals as f64).ceil() as usize;
        grown.max(self.budget.min_intervals).min(solver_cap)
    }

    /// `options` with the mesh limited to [`StepRules::mesh_cap`] of a step
    /// from a point on `intervals`.
    pub fn capped(&self, options: &SolverOptions, intervals: usize) -> SolverOptions {
        SolverOptions {
            max_intervals: self.mesh_cap(intervals, options.max_intervals),
            ..options.clone()
        }
    }

    /// The distance below which two solves of `solver` near the point
    /// `near` (augmented) cannot be told apart: ten times the tolerance
    /// atol + rtol·|x| in the (C.4) norm.
    pub fn noise(&self, solver: &Solver, near: &Solution) -> Result<f64, SolveError> {
        let (a, b) = near.interval();
        let size = combination_norm(&[(1.0, PointView::augmented(&near.function))])?;
        let o = solver.options();
        Ok(10.0 * (o.rtol * size + o.atol * (b - a).sqrt()))
    }

    /// The guards' verdict on the step from `before` to `after` (user
    /// solutions).
    pub fn guards_pass(&self, before: &Solution, after: &Solution) -> Result<(), Rejection> {
        if !self.continuity.enabled {
            return Ok(());
        }
        self.guards.iter().try_for_each(|g| g.check(before, after))
    }
}

/// The solver of a run's steps: `options` without the solver's own
/// restarts after a Newton failure, since the step control is the
/// continuation's restart (a failed solve shortens the step at once).
pub(crate) fn path_solver(options: SolverOptions) -> Solver {
    Solver::new(SolverOptions {
        restarts: 0,
        ..options
    })
}

/// `options` for solves whose points only predict or start a verified
/// solve (a sweep's sub-steps, a λ event's bracket): residual control,
/// with the tolerances scaled by `factor`.
pub(crate) fn predicting(options: &SolverOptions, factor: f64) -> SolverOptions {
    SolverOptions {
        error_control: ErrorControl::Residual,
        ..scaled(options, factor)
    }
}

/// `options` with rtol and atol scaled by `factor`.
pub(crate) fn scaled(options: &SolverOptions, factor: f64) -> SolverOptions {
    SolverOptions {
        rtol: options.rtol * factor,
        atol: options.atol * factor,
        ..options.clone()
    }
}

/// Why a solve of a step did not give the next point.
#[derive(Debug)]
pub(crate) enum StepFailure {
    /// The BVP solve failed.
    Solve(SolveError),
    /// It converged, but not to a continuation of the path.
    Rejected(Rejection),
}

impl std::fmt::Display for StepFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepFailure::Solve(e) => write!(f, "{e}"),
            StepFailure::Rejected(r) => write!(f, "rejected: {r}"),
        }
    }
}
