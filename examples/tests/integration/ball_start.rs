//! The whole stack on the ball: the spin-assisted start homotopy from the
//! ball at rest reaches a true extremal of the paper's problem at γ = 10,
//! h = 0 (the point the paper takes from GPOPS-II).

use bvp_core::{InitialGuess, Scheme, SolverOptions};
use contbvp_examples::ball::characterize;
use contbvp_examples::ball_start::{model, start, StartPath, GAMMA};
use contbvp_examples::pipeline::RunSettings;
use continuation::ContinuityOptions;
use rolling_control::{BallHomotopy, Obstacle};

#[test]
#[ignore = "slow (2.5-5 minutes): CI runs it in a step of its own"]
fn spin_assisted_start_reaches_an_extremal_of_the_papers_problem() {
    let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-6);
    let settings = RunSettings {
        solver: options.clone(),
        continuity: ContinuityOptions::default(),
        masses: rolling_control::ball::MASSES,
        branch_points: false,
        quiet: true,
    };
    let reached = start(StartPath::SpinAssisted, Obstacle::Sigmoid, &settings)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!((reached.solution.lambda - 1.0).abs() < 1e-12);
    // At w = 0 the four-control problem is the paper's: the three-control
    // heights problem at h = 0 (μ = 0.95) accepts the solution as it is.
    let paper = model(Obstacle::Sigmoid, BallHomotopy::Heights { gamma: GAMMA })
        .unwrap_or_else(|e| panic!("{e}"));
    let mut first = reached.solution.clone();
    first.lambda = 0.95;
    let resolved = bvp_core::solve(&paper, 0.95, InitialGuess::Solution(&first), &options)
        .unwrap_or_else(|e| panic!("{e}"));
    let ours = characterize(&paper, &first).unwrap_or_else(|e| panic!("{e}"));
    let again = characterize(&paper, &resolved).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "start: J = {}, μ_s min = {}, N_min = {}, Ĥ variation = {:e}; re-solved J = {} in {} Newton iterations",
        ours.cost,
        ours.mu_s_min,
        ours.normal_min,
        ours.hamiltonian_variation,
        again.cost,
        resolved.stats.newton_iterations
    );
    assert!(
        (again.cost - ours.cost).abs() < 1e-6 * ours.cost,
        "J {} re-solved to {}",
        ours.cost,
        again.cost
    );
    // An extremal of this autonomous fixed-time problem has constant Ĥ.
    assert!(
        ours.hamiltonian_variation < 1e-5,
        "Ĥ varies by {}",
        ours.hamiltonian_variation
    );
    assert!(ours.normal_min > 0.0, "the ball must not detach");
    assert!(first.bc_residual <= options.bc_tol);
    assert!(first.max_error <= 1.0, "error estimate {}", first.max_error);
}
