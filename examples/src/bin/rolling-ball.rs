//! Sections 3.2 and 3.3 of Putkaradze and Rogers: the rolling ball moves
//! from z_a to z_b past two obstacles while the obstacle heights (and, for
//! the ReLU⁴ obstacles, then the control weights) are continued.
//!
//! - `--scenario sigmoid` (default): sigmoid obstacles, 4 steps with
//!   σ_max = 500, d = −2, relative tolerance 1e-6.
//! - `--scenario relu`: ReLU⁴ obstacles; σ_max = [20000, 100000] in h, then
//!   σ_max = [5000, 200, 1, 1] in γ with h fixed at 7.846e8.
//! - `--start spin` (default), `light-gravity` or `hanging`: how the
//!   paper's starting point is reached from an exact rest solution (see
//!   [`StartPath`]); only the spin-assisted start reaches it.
//!
//! `cargo run --release -p contbvp-examples --bin rolling-ball`

use std::path::Path;

use bvp_core::{Solution, SolverOptions};
use contbvp_examples::ball::{characterize, plot_solution, trajectory};
use contbvp_examples::ball_start::{model, start, StartPath, GAMMA};
use contbvp_examples::cli;
use contbvp_examples::pipeline::{paper_continuation, PaperRun, RunError, RunSettings, Schedule};
use contbvp_examples::report::{print_comparison, work_line, Comparison, Summary};
use contbvp_examples::scenario::{
    fmt, plot_branch, summarize, write_solutions, Characterizer, Outcome,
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

fn main() {
    if let Err(e) = run() {
        eprintln!("rolling-ball: {e}");
        std::process::exit(1);
    }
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
    schedule: Schedule,
    located: Vec<f64>,
    weight: &dyn Fn(f64) -> f64,
    weight_name: &str,
    start_seconds: f64,
    settings: &RunSettings,
) -> Result<Round, RunError> {
    std::fs::create_dir_all(dir)?;
    let run = paper_continuation(
        problem,
        first,
        schedule,
        Direction::DecreasingLambda,
        located,
        settings,
    );
    let PaperRun {
        branch,
        seconds,
        failure,
    } = run?;
    let characterize = |sol: &Solution| characterize(problem, sol);
    let ch = Characterizer {
        characterize: &characterize,
        weight,
    };
    let outcome = Outcome {
        seconds,
        failure: failure.clone(),
        checked: settings.continuity.enabled,
    };
    let summary = summarize(scenario, &ch, &branch, first, start_seconds, outcome)?;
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
    for (k, p) in branch.lambda_points().enumerate() {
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
    let args = cli::parse("rolling-ball", &["sigmoid", "relu"], &StartPath::NAMES)?;
    let path = StartPath::parse(&args.start).ok_or("unknown start")?;
    let options = SolverOptions::with_tolerance(args.scheme, args.rtol.unwrap_or(1e-6));
    let settings = args.settings(options, rolling_control::ball::MASSES);
    std::fs::create_dir_all(&args.out)?;
    let height = |mu: f64| height_of_mu(mu);
    if args.scenario == "sigmoid" {
        let start = start(path, Obstacle::Sigmoid, &settings)?;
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
            Schedule {
                sigma_max: cli::schedule(&[500.0; 4], args.steps),
                stop_at: None,
            },
            vec![mu_of_height(H_SIGMOID)],
            &height,
            "h",
            start.seconds,
            &settings,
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
        let start = start(path, Obstacle::Relu4, &settings)?;
        let heights = model(Obstacle::Relu4, BallHomotopy::Heights { gamma: GAMMA })?;
        let mut first = start.solution;
        first.lambda = 0.95;
        let r1 = round(
            &args.out.join("heights"),
            "relu-heights",
            &heights,
            &first,
            // The paper's two steps, then up to eight more of its second
            // steplength until h passes 7.846e8: a step that halts at a
            // turning point in σ ends short of its σ_max, and the paper's
            // second round starts at that h.
            Schedule {
                sigma_max: [20000.0].into_iter().chain([100000.0; 9]).collect(),
                stop_at: Some(mu_of_height(H_RELU)),
            },
            vec![mu_of_height(H_RELU)],
            &height,
            "h",
            start.seconds,
            &settings,
        )?;
        // The second round runs at h = 7.846e8 as in the paper when the
        // first round passed it (located exactly), else at the largest h of
        // a regular point of the branch (one that folds back runs on to
        // h < 0, where the obstacles attract; a fold itself is a singular
        // point of the TPBVP, so the γ continuation could not start there).
        let (mut second_start, h) = match r1.branch.lambda_points().next() {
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
            Schedule {
                sigma_max: cli::schedule(&[5000.0, 200.0, 1.0, 1.0], args.steps),
                stop_at: None,
            },
            vec![mu_of_gamma(GAMMA_RELU)],
            &gamma,
            "γ",
            start.seconds,
            &settings,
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
    println!("{}", work_line(&bvp_core::work_totals()));
    Ok(())
}
