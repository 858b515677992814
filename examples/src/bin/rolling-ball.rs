//! Sections 3.2 and 3.3 of Putkaradze and Rogers: the rolling ball moves
//! from z_a to z_b past two obstacles while the obstacle heights (and, for
//! the ReLU⁴ obstacles, then the control weights) are continued.
//!
//! - `--scenario sigmoid` (default): sigmoid obstacles, 4 steps with
//!   σ_max = 500, d = −2, relative tolerance 1e-6.
//! - `--scenario relu`: ReLU⁴ obstacles; σ_max = [20000, 100000] in h, then
//!   σ_max = [5000, 200, 1, 1] in γ with h fixed at 7.846e8.
//! - `--start light-gravity` (default) or `--start hanging`: how the
//!   paper's starting point is reached from an exact rest solution (see
//!   [`StartPath`]); neither reaches it yet.
//!
//! `cargo run --release -p contbvp-examples --bin rolling-ball`

use std::path::Path;

use bvp_core::{Solution, SolverOptions};
use contbvp_examples::ball::{characterize, plot_solution, trajectory};
use contbvp_examples::cli;
use contbvp_examples::pipeline::{
    continue_to_one, displacement_start, paper_continuation, RunError, Start,
};
use contbvp_examples::report::{print_comparison, Comparison, Summary};
use contbvp_examples::scenario::{
    branch_or_partial, fmt, plot_branch, summarize, write_solutions, Characterizer,
};
use continuation::{Branch, Direction};
use optimal_control::IndirectProblem;
use rolling_control::ball::{gamma_of_mu, height_of_mu, mu_of_gamma, mu_of_height};
use rolling_control::{BallHomotopy, BallObstacles, Obstacle};

/// h at which Section 3.2 reports its result.
const H_SIGMOID: f64 = 9.93;
/// h at which Section 3.3's first round ends and its second round runs.
const H_RELU: f64 = 7.846e8;
/// γ at which Section 3.3 reports its result.
const GAMMA_RELU: f64 = 3.602e-5;
/// γ of Table 3.6.
const GAMMA: f64 = 10.0;
/// Gravity fraction of the light-gravity start's first stage.
const LOW_GRAVITY: f64 = 0.01;

fn main() {
    if let Err(e) = run() {
        eprintln!("rolling-ball: {e}");
        std::process::exit(1);
    }
}

fn model(
    obstacle: Obstacle,
    homotopy: BallHomotopy,
) -> Result<IndirectProblem<BallObstacles>, RunError> {
    let m = BallObstacles::section_3_1(obstacle, homotopy)
        .map_err(|e| RunError::Model(e.to_string()))?;
    Ok(IndirectProblem::new(m)?)
}

/// How the start (γ = 10, h = 0, full displacement, full gravity, Table
/// 3.4's θ_a) is reached from an exact rest solution in two homotopy
/// stages. From Table 3.4's rest state itself, an inverted pendulum (CM
/// 0.105 above the GC), the displacement homotopy starts next to a fold:
/// Newton fails already at a displacement of 1e-6.
#[derive(Clone, Copy)]
enum StartPath {
    /// At rest on θ_a* under full gravity with a vertical torque as a
    /// fourth control, the displacement continued to z_b, then the torque's
    /// effect to zero. Without the torque every rest solution is a singular
    /// point: the linearized ball cannot be spun about the vertical.
    SpinAssisted,
    /// At rest balanced under g/100 (the inverted-pendulum instability
    /// grows with √g), the displacement continued to z_b, then gravity to
    /// g. At g = 0 the rest solution is a singular point of the TPBVP.
    LightGravity,
    /// Hanging at rest (CM below the GC, a stable pendulum), the
    /// displacement continued to z_b, then the initial rail angles moved to
    /// Table 3.4's.
    Hanging,
}

impl StartPath {
    fn parse(name: &str) -> Self {
        match name {
            "hanging" => Self::Hanging,
            "light-gravity" => Self::LightGravity,
            _ => Self::SpinAssisted,
        }
    }
}

fn start(
    path: StartPath,
    obstacle: Obstacle,
    options: &SolverOptions,
    quiet: bool,
) -> Result<Start, RunError> {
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
    let moved = displacement_start(&first, &rest, options, quiet)?;
    eprintln!(
        "start: displacement {} reached z_b in {:.1} s ({} points)",
        what.0,
        moved.seconds,
        moved.branch.points.len()
    );
    // At μ = `handover` the second stage's problem is the first stage's at
    // full displacement: the same TPBVP.
    let second = model(obstacle, second)?;
    let mut from = moved.solution;
    from.lambda = handover;
    let mut start = continue_to_one(&second, &from, options, quiet)?;
    eprintln!(
        "start: {} in {:.1} s ({} points)",
        what.1,
        start.seconds,
        start.branch.points.len()
    );
    start.seconds += moved.seconds;
    Ok(start)
}

/// One round of the paper's continuation with its outputs in `dir`.
struct Round {
    summary: Summary,
    branch: Branch,
}

#[allow(clippy::too_many_arguments)]
fn round(
    dir: &Path,
    scenario: &str,
    problem: &IndirectProblem<BallObstacles>,
    first: &Solution,
    sigma_max: Vec<f64>,
    located: Vec<f64>,
    weight: &dyn Fn(f64) -> f64,
    weight_name: &str,
    start_seconds: f64,
    options: &SolverOptions,
    quiet: bool,
) -> Result<Round, RunError> {
    std::fs::create_dir_all(dir)?;
    let outcome = paper_continuation(
        problem,
        first,
        sigma_max,
        Direction::DecreasingLambda,
        located,
        options,
        quiet,
    );
    let (branch, seconds, failure) = branch_or_partial(outcome)?;
    let characterize = |sol: &Solution| characterize(problem, sol);
    let ch = Characterizer {
        characterize: &characterize,
        weight,
    };
    let summary = summarize(scenario, &ch, &branch, first, start_seconds, seconds)?;
    summary.write(dir)?;
    branch.write_json(&dir.join("branch.json"))?;
    let mut solutions = vec![("start", first)];
    if let Some(last) = branch.points.last() {
        solutions.push(("end", &last.solution));
    }
    write_solutions(dir, problem, &solutions)?;
    plot_branch(dir, &summary, weight_name)?;
    plot_solution(
        dir,
        "start",
        &format!("{weight_name} = {} (start)", fmt(weight(first.lambda))),
        &trajectory(problem, first)?,
    )?;
    if let Some(last) = branch.points.last() {
        plot_solution(
            dir,
            "end",
            &format!("{weight_name} = {} (end)", fmt(weight(last.lambda))),
            &trajectory(problem, &last.solution)?,
        )?;
    }
    for (k, p) in branch.user_points().enumerate() {
        let label = format!("{weight_name} = {} (located)", fmt(weight(p.lambda)));
        plot_solution(
            dir,
            &format!("located{k}"),
            &label,
            &trajectory(problem, &p.solution)?,
        )?;
    }
    if let Some(message) = &failure {
        eprintln!("rolling-ball: the continuation stopped early: {message}");
    }
    Ok(Round { summary, branch })
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = cli::parse(
        "rolling-ball",
        &["sigmoid", "relu"],
        &["spin", "light-gravity", "hanging"],
    )?;
    let path = StartPath::parse(&args.start);
    let options = SolverOptions::with_tolerance(args.scheme, args.rtol.unwrap_or(1e-6));
    std::fs::create_dir_all(&args.out)?;
    let height = |mu: f64| height_of_mu(mu);
    if args.scenario == "sigmoid" {
        let start = start(path, Obstacle::Sigmoid, &options, args.quiet)?;
        let problem = model(Obstacle::Sigmoid, BallHomotopy::Heights { gamma: GAMMA })?;
        // At μ = 0.95 (h = 0) the heights problem is the displacement
        // problem at full displacement: the same TPBVP, the same solution.
        let mut first = start.solution;
        first.lambda = 0.95;
        let r = round(
            &args.out,
            "sigmoid",
            &problem,
            &first,
            cli::schedule(&[500.0; 4], args.steps),
            vec![mu_of_height(H_SIGMOID)],
            &height,
            "h",
            start.seconds,
            &options,
            args.quiet,
        )?;
        let s = &r.summary;
        let mut rows = vec![
            Comparison {
                quantity: "start: μ_s min".into(),
                paper: "0.1055".into(),
                ours: fmt(s.start.mu_s_min),
            },
            Comparison {
                quantity: "start: J + C·T".into(),
                paper: "—".into(),
                ours: fmt(s.start.cost_with_c),
            },
            Comparison {
                quantity: "end: h".into(),
                paper: "9.93".into(),
                ours: fmt(s.end.weight),
            },
            Comparison {
                quantity: "end: μ_s min".into(),
                paper: "0.0988".into(),
                ours: fmt(s.end.mu_s_min),
            },
        ];
        for l in &s.located {
            rows.push(Comparison {
                quantity: "located h = 9.93: μ_s min".into(),
                paper: "0.0988".into(),
                ours: fmt(l.mu_s_min),
            });
            rows.push(Comparison {
                quantity: "located h = 9.93: J + C·T".into(),
                paper: "—".into(),
                ours: fmt(l.cost_with_c),
            });
        }
        let folds: Vec<String> = s.turning_points.iter().map(|t| t.j.to_string()).collect();
        rows.push(Comparison {
            quantity: "turning points (after solution)".into(),
            paper: "3, 4".into(),
            ours: if folds.is_empty() {
                "none".into()
            } else {
                folds.join(", ")
            },
        });
        print_comparison("rolling ball, sigmoid obstacles (Section 3.2)", &rows);
    } else {
        let start = start(path, Obstacle::Relu4, &options, args.quiet)?;
        let heights = model(Obstacle::Relu4, BallHomotopy::Heights { gamma: GAMMA })?;
        let mut first = start.solution;
        first.lambda = 0.95;
        let r1 = round(
            &args.out.join("heights"),
            "relu-heights",
            &heights,
            &first,
            vec![20000.0, 100000.0],
            vec![mu_of_height(H_RELU)],
            &height,
            "h",
            start.seconds,
            &options,
            args.quiet,
        )?;
        // The second round runs at h = 7.846e8 as in the paper when the
        // first round passed it (located exactly), else at the largest h the
        // branch reached (a branch that folds back runs on to h < 0, where
        // the obstacles attract).
        let (mut second_start, h) = match r1.branch.user_points().next() {
            Some(p) => (p.solution.clone(), H_RELU),
            None => {
                let highest = r1
                    .branch
                    .points
                    .iter()
                    .max_by(|a, b| height_of_mu(a.lambda).total_cmp(&height_of_mu(b.lambda)))
                    .map(|p| p.solution.clone())
                    .unwrap_or(first.clone());
                let h = height_of_mu(highest.lambda);
                eprintln!(
                    "rolling-ball: round 1 did not reach h = {H_RELU:e}; round 2 runs at its highest h = {h:e}"
                );
                (highest, h)
            }
        };
        second_start.lambda = 0.95;
        let weights = model(Obstacle::Relu4, BallHomotopy::ControlWeights { height: h })?;
        let gamma = |mu: f64| gamma_of_mu(mu);
        let r2 = round(
            &args.out,
            "relu",
            &weights,
            &second_start,
            cli::schedule(&[5000.0, 200.0, 1.0, 1.0], args.steps),
            vec![mu_of_gamma(GAMMA_RELU)],
            &gamma,
            "γ",
            start.seconds,
            &options,
            args.quiet,
        )?;
        let (s1, s2) = (&r1.summary, &r2.summary);
        let mut rows = vec![
            Comparison {
                quantity: "start: J + C·T".into(),
                paper: "284.2".into(),
                ours: fmt(s1.start.cost_with_c),
            },
            Comparison {
                quantity: "start: μ_s min".into(),
                paper: "0.1055".into(),
                ours: fmt(s1.start.mu_s_min),
            },
            Comparison {
                quantity: "round 1 end: h".into(),
                paper: "7.846e8".into(),
                ours: fmt(s1.end.weight),
            },
            Comparison {
                quantity: "round 1 end: J + C·T".into(),
                paper: "289.7".into(),
                ours: fmt(s1.end.cost_with_c),
            },
            Comparison {
                quantity: "round 1 end: μ_s min".into(),
                paper: "0.09942".into(),
                ours: fmt(s1.end.mu_s_min),
            },
            Comparison {
                quantity: "round 2 end: γ".into(),
                paper: "3.602e-5".into(),
                ours: fmt(s2.end.weight),
            },
            Comparison {
                quantity: "round 2 end: J + C·T".into(),
                paper: "250".into(),
                ours: fmt(s2.end.cost_with_c),
            },
            Comparison {
                quantity: "round 2 end: μ_s min".into(),
                paper: "0.09917".into(),
                ours: fmt(s2.end.mu_s_min),
            },
        ];
        for l in &s2.located {
            rows.push(Comparison {
                quantity: "located γ = 3.602e-5: J + C·T".into(),
                paper: "250".into(),
                ours: fmt(l.cost_with_c),
            });
            rows.push(Comparison {
                quantity: "located γ = 3.602e-5: μ_s min".into(),
                paper: "0.09917".into(),
                ours: fmt(l.mu_s_min),
            });
        }
        print_comparison("rolling ball, ReLU⁴ obstacles (Section 3.3)", &rows);
    }
    eprintln!("rolling-ball: output in {}", args.out.display());
    Ok(())
}
