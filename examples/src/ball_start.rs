//! How the ball's starting point (γ = 10, h = 0, full displacement, full
//! gravity, Table 3.4's θ_a), which the paper takes from GPOPS-II, is
//! reached from an exact rest solution in two homotopy stages.

use bvp_core::SolverOptions;
use optimal_control::IndirectProblem;
use rolling_control::{BallHomotopy, BallObstacles, Obstacle};

use crate::pipeline::{
    continue_to_one, displacement_start, reach_one, RunError, RunSettings, Start,
};

/// γ of Table 3.6, the starting control weight of both ball scenarios.
pub const GAMMA: f64 = 10.0;
/// Largest relative tolerance of the start homotopies. Near w = 0 the
/// torque removal's solution changes fast; at the paper's 1e-6 its meshes
/// (64–76 intervals) let it jump to a neighbouring extremal (J = 27.727
/// instead of 26.598, the value a natural-parameter march on fine meshes
/// gives), at 1e-8 it follows the branch.
pub const START_RTOL: f64 = 1e-8;
/// Gravity fraction of the light-gravity start's first stage.
const LOW_GRAVITY: f64 = 0.01;

/// The ball of Section 3.1 with `obstacle` and `homotopy` as a TPBVP.
pub fn model(
    obstacle: Obstacle,
    homotopy: BallHomotopy,
) -> Result<IndirectProblem<BallObstacles>, RunError> {
    let m = BallObstacles::section_3_1(obstacle, homotopy)
        .map_err(|e| RunError::Model(e.to_string()))?;
    Ok(IndirectProblem::new(m)?)
}

/// The start homotopies. Every rest solution of the paper's ball is a
/// singular point of its TPBVP: the linearized ball cannot be spun about
/// the vertical, so the rest state with costates shifted along the gradient
/// of the vertical angular momentum solves it too, for any shift. Only the
/// spin-assisted path removes that singularity; the other two start on it
/// and are kept to reproduce the failure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StartPath {
    /// At rest on θ_a* under full gravity with a vertical torque as a
    /// fourth control, the displacement continued to z_b, then the torque's
    /// share w from 1 to 0 (`--start spin`, the default).
    SpinAssisted,
    /// At rest balanced under g/100, the displacement continued to z_b,
    /// then gravity to g (`--start light-gravity`): the displacement branch
    /// snakes through folds.
    LightGravity,
    /// Hanging at rest (CM below the GC), the displacement continued to
    /// z_b, then the initial rail angles moved to Table 3.4's (`--start
    /// hanging`): the continuation slides along the line of rest solutions.
    Hanging,
}

impl StartPath {
    /// Command-line names, the default first.
    pub const NAMES: [&'static str; 3] = ["spin", "light-gravity", "hanging"];

    /// The path called `name` (one of [`Self::NAMES`]).
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "spin" => Some(Self::SpinAssisted),
            "light-gravity" => Some(Self::LightGravity),
            "hanging" => Some(Self::Hanging),
            _ => None,
        }
    }
}

/// Runs both stages of `path` for the ball with `obstacle` (its height is 0
/// throughout, so the obstacle type only labels the problem), at the
/// tolerances of `options` tightened to [`START_RTOL`].
pub fn start(
    path: StartPath,
    obstacle: Obstacle,
    settings: &RunSettings,
) -> Result<Start, RunError> {
    let options = &settings.solver;
    let tight = SolverOptions::with_tolerance(options.scheme, START_RTOL);
    let settings = &RunSettings {
        solver: if options.rtol > START_RTOL {
            SolverOptions {
                rtol: tight.rtol,
                atol: tight.atol,
                bc_tol: tight.bc_tol,
                ..options.clone()
            }
        } else {
            options.clone()
        },
        ..settings.clone()
    };
    let (first, second, handover, what) = match path {
        StartPath::SpinAssisted => (
            BallHomotopy::SpinAssistedDisplacement {
                gamma: GAMMA,
                height: 0.0,
            },
            BallHomotopy::SpinRemoval {
                gamma: GAMMA,
                height: 0.0,
            },
            0.0,
            ("with a vertical torque", "the torque removed"),
        ),
        StartPath::LightGravity => (
            BallHomotopy::Displacement {
                gamma: GAMMA,
                height: 0.0,
                gravity: LOW_GRAVITY,
            },
            BallHomotopy::Gravity {
                gamma: GAMMA,
                height: 0.0,
            },
            LOW_GRAVITY,
            ("under g/100", "gravity reached g"),
        ),
        StartPath::Hanging => (
            BallHomotopy::HangingDisplacement {
                gamma: GAMMA,
                height: 0.0,
            },
            BallHomotopy::InitialRails {
                gamma: GAMMA,
                height: 0.0,
            },
            0.0,
            ("of the hanging ball", "θ_a reached Table 3.4's"),
        ),
    };
    let first = model(obstacle, first)?;
    let theta = first.problem().theta_a(0.0);
    let rest = move |_t: f64, x: &mut [f64]| {
        x.fill(0.0);
        x[..3].copy_from_slice(&theta);
        x[6] = 1.0;
    };
    let moved = displacement_start(&first, &rest, settings)?;
    crate::note(&format!(
        "start: displacement {} reached z_b in {:.1} s ({})",
        what.0, moved.seconds, moved.route
    ));
    // At μ = `handover` the second stage's problem is the first stage's at
    // full displacement: the same TPBVP.
    let second = model(obstacle, second)?;
    let mut from = moved.solution;
    from.lambda = handover;
    let mut start = if path == StartPath::SpinAssisted {
        // Not tried directly first, as `reach_one` would: the torque-free
        // extremal lies too far from the handover for Newton, which fails
        // only after its whole budget on the handover's fine mesh.
        continue_to_one(&second, &from, settings)?
    } else {
        reach_one(&second, &from, settings)?
    };
    crate::note(&format!(
        "start: {} in {:.1} s ({})",
        what.1, start.seconds, start.route
    ));
    start.seconds += moved.seconds;
    Ok(start)
}
