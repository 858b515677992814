//! Sections 3.2 and 3.3 of Putkaradze and Rogers: the rolling ball moves
//! from z_a to z_b past two obstacles while the obstacle heights (and, for
//! the ReLU⁴ obstacles, then the control weights) are continued.
//!
//! - `--scenario sigmoid` (default): sigmoid obstacles, 4 steps with
//!   σ_max = 500, d = −2, relative tolerance 1e-6.
//! - `--scenario relu`: ReLU⁴ obstacles; σ_max = [20000, 100000] in h until
//!   h = 7.846e8, then σ_max = [5000, 200, 1, 1] in γ with h fixed there,
//!   until γ = 3.602e-5 (each round ends at the paper's end value).
//! - `--start spin` (default), `light-gravity` or `hanging`: how the
//!   paper's starting point is reached from an exact rest solution (see
//!   [`StartPath`]); only the spin-assisted start reaches it.
//!
//! `--help` lists the flags and their bounds. Outputs go to `--out DIR`,
//! each file written atomically and listed in `DIR/manifest.json` (a rerun
//! first removes what the previous run listed there, nothing else); the
//! start solution is written as soon as the start homotopy has it, and
//! `--checkpoint FILE` / `--resume FILE` make the continuation resumable
//! after an interruption, with the branch an uninterrupted run gives. Exit
//! status: 0 finished, 1 error, 2 usage error, 3 the continuation stopped
//! early (every output written, `summary.json`'s `failure` says why).
//!
//! `cargo run --release -p contbvp-examples --bin rolling-ball`

use std::path::{Path, PathBuf};

use bvp_core::{Solution, SolverOptions};
use contbvp_examples::ball::{characterize, plot_solution, trajectory};
use contbvp_examples::ball_start::{model, start, StartPath, GAMMA};
use contbvp_examples::cli::{self, Args, Command};
use contbvp_examples::output::OutDir;
use contbvp_examples::pipeline::{paper_round, Begin, RunError, RunSettings, Saving, Schedule};
use contbvp_examples::report::{print_comparison, work_line, Comparison, Summary};
use contbvp_examples::resume::{
    check_checkpoint_location, new_run_id, round_path, RoundRecord, RunFlags,
};
use contbvp_examples::scenario::{
    fmt, plot_branch, summarize, write_branch, write_solutions, Characterizer, Outcome,
};
use contbvp_examples::{note, say};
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

const NAME: &str = "rolling-ball";

/// The relu scenario's first round: its name in `summary.json` and the
/// record, and the suffix of its checkpoint (`FILE-heights`) and output
/// subdirectory.
const RELU_HEIGHTS: (&str, &str) = ("relu-heights", "heights");

const COMMAND: Command<'static> = Command {
    name: NAME,
    about: "Sections 3.2 and 3.3 of Putkaradze and Rogers, the rolling ball moving past two \
            obstacles while their heights (sigmoid: 4 steps of σ_max = 500) or, for the ReLU⁴ \
            obstacles, the heights and then the control weights (relu: two rounds, the first's \
            outputs in DIR/heights) are continued; only the spin start reaches the paper's problem",
    scenarios: &["sigmoid", "relu"],
    starts: &StartPath::NAMES,
};

fn main() {
    cli::run_binary(&COMMAND, run)
}

/// One round of the paper's continuation with its outputs in `out`.
struct Round {
    summary: Summary,
    branch: Branch,
    failure: Option<String>,
}

/// What a round of a run shares with the others.
struct Common<'a> {
    args: &'a Args,
    settings: &'a RunSettings,
    flags: &'a RunFlags,
    run_id: &'a str,
    start_seconds: f64,
}

#[allow(clippy::too_many_arguments)]
fn round(
    common: &Common<'_>,
    out: &OutDir,
    scenario: &str,
    problem: &IndirectProblem<BallObstacles>,
    begin: Begin<'_>,
    checkpoint: Option<&Path>,
    schedule: Schedule,
    located: Vec<f64>,
    weight: &dyn Fn(f64) -> f64,
    weight_name: &str,
) -> Result<Round, RunError> {
    let write_start = |sol: &Solution| write_solutions(out, problem, &[("start", sol)]);
    let saving = checkpoint.map(|path| Saving {
        checkpoint: path,
        record: RoundRecord {
            run: common.run_id.to_string(),
            flags: common.flags.clone(),
            round: scenario.to_string(),
            start_seconds: common.start_seconds,
            ended: None,
        },
    });
    let run = paper_round(
        problem,
        begin,
        schedule,
        Direction::DecreasingLambda,
        located,
        common.settings,
        saving,
        &mut |first| write_start(first),
    )?;
    let branch = run.branch;
    let first = &branch
        .points
        .first()
        .ok_or_else(|| RunError::EmptyBranch(scenario.to_string()))?
        .solution;
    let characterize = |sol: &Solution| characterize(problem, sol);
    let ch = Characterizer {
        characterize: &characterize,
        weight,
    };
    let outcome = Outcome {
        seconds: run.seconds,
        failure: run.failure.clone(),
        stop: run.stop.clone(),
        checked: common.settings.continuity.enabled,
        resumed_from: common.args.resume.as_ref().map(|p| p.display().to_string()),
    };
    let summary = summarize(scenario, &ch, &branch, first, common.start_seconds, outcome)?;
    summary.write(out)?;
    write_branch(out, &branch)?;
    let mut solutions = vec![("start", first)];
    if let Some(last) = branch.points.last() {
        solutions.push(("end", &last.solution));
    }
    write_solutions(out, problem, &solutions)?;
    plot_branch(out, &summary, weight_name)?;
    plot_solution(
        out,
        "start",
        &format!("{weight_name} = {} (start)", fmt(weight(first.lambda))),
        &trajectory(problem, first)?,
    )?;
    if let Some(last) = branch.points.last() {
        plot_solution(
            out,
            "end",
            &format!("{weight_name} = {} (end)", fmt(weight(last.lambda))),
            &trajectory(problem, &last.solution)?,
        )?;
    }
    for (k, p) in branch.lambda_points().enumerate() {
        let label = format!("{weight_name} = {} (located)", fmt(weight(p.lambda)));
        plot_solution(
            out,
            &format!("located{k}"),
            &label,
            &trajectory(problem, &p.solution)?,
        )?;
    }
    if let Some(message) = &run.failure {
        note(&format!(
            "{NAME}: the continuation {scenario} stopped early: {message}"
        ));
    }
    Ok(Round {
        summary,
        branch,
        failure: run.failure,
    })
}

/// The checkpoint to resume a round from: its file and record, checked
/// against this run's flags.
struct Resumed {
    path: PathBuf,
    record: RoundRecord,
}

impl Resumed {
    fn read(path: PathBuf, round: &str, flags: &RunFlags) -> Result<Self, RunError> {
        let record = RoundRecord::read(&path)?;
        record.check(&path, round, flags)?;
        Ok(Self { path, record })
    }

    fn begin(&self) -> Begin<'_> {
        Begin::Resume {
            checkpoint: &self.path,
            ended: self.record.ended.clone(),
        }
    }
}

fn run(args: &Args) -> Result<Option<String>, RunError> {
    let path = StartPath::parse(&args.start)
        .ok_or_else(|| RunError::Model(format!("unknown start {}", args.start)))?;
    let rtol = args.rtol.unwrap_or(1e-6);
    let options = SolverOptions::with_tolerance(args.scheme, rtol);
    let settings = args.settings(options, rolling_control::ball::MASSES);
    let flags = RunFlags::of(NAME, args, rtol);
    let relu = args.scenario == "relu";
    let obstacle = if relu {
        Obstacle::Relu4
    } else {
        Obstacle::Sigmoid
    };

    // Everything that can fail on the command line's files fails here,
    // before anything is computed: the checkpoints to resume (for relu, the
    // first round's, and the second's if that had begun in the same run),
    // where to checkpoint, the output directory.
    let (first_resumed, second_resumed) = match &args.resume {
        None => (None, None),
        Some(file) if relu => {
            let first = Resumed::read(round_path(file, RELU_HEIGHTS.1), RELU_HEIGHTS.0, &flags)?;
            let second = match RoundRecord::read_if_present(file)? {
                Some(r) if r.run == first.record.run => {
                    r.check(file, "relu", &flags)?;
                    Some(Resumed {
                        path: file.clone(),
                        record: r,
                    })
                }
                _ => None,
            };
            (Some(first), second)
        }
        Some(file) => (Some(Resumed::read(file.clone(), "sigmoid", &flags)?), None),
    };
    let checkpoint = args.checkpoint_path().cloned();
    let first_checkpoint = checkpoint.as_ref().map(|file| {
        if relu {
            round_path(file, RELU_HEIGHTS.1)
        } else {
            file.clone()
        }
    });
    for file in checkpoint.iter().chain(&first_checkpoint) {
        check_checkpoint_location(file, &args.out)?;
    }
    let out = OutDir::prepare(&args.out, NAME)?;
    let first_out = if relu {
        out.sub(RELU_HEIGHTS.1)?
    } else {
        out.clone()
    };

    let heights = model(obstacle, BallHomotopy::Heights { gamma: GAMMA })?;
    let first_of_start: Solution;
    let (begin, start_seconds, run_id) = match &first_resumed {
        Some(r) => (r.begin(), r.record.start_seconds, r.record.run.clone()),
        None => {
            let start = start(path, obstacle, &settings)?;
            // At μ = 0.95 (h = 0) the heights problem is the displacement
            // problem at full displacement: the same TPBVP, the same
            // solution.
            first_of_start = start.solution.with_lambda(0.95);
            // Written at once: a run killed from here on leaves it.
            write_solutions(&first_out, &heights, &[("start", &first_of_start)])?;
            (Begin::Start(&first_of_start), start.seconds, new_run_id())
        }
    };
    let common = Common {
        args,
        settings: &settings,
        flags: &flags,
        run_id: &run_id,
        start_seconds,
    };
    let height = |mu: f64| height_of_mu(mu);
    let failure = if !relu {
        let r = round(
            &common,
            &out,
            "sigmoid",
            &heights,
            begin,
            first_checkpoint.as_deref(),
            Schedule {
                sigma_max: cli::schedule(&[500.0; 4], args.steps),
                stop_at: None,
            },
            vec![mu_of_height(H_SIGMOID)],
            &height,
            "h",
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
        r.failure
    } else {
        let r1 = round(
            &common,
            &first_out,
            RELU_HEIGHTS.0,
            &heights,
            begin,
            first_checkpoint.as_deref(),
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
        )?;
        // The second round runs at h = 7.846e8 as in the paper when the
        // first round passed it (located exactly), else at the largest h of
        // a regular point of the branch (one that folds back runs on to
        // h < 0, where the obstacles attract; a fold itself is a singular
        // point of the TPBVP, so the γ continuation could not start there).
        let (second_start, h) = match r1.branch.lambda_points().next() {
            Some(p) => (&p.solution, H_RELU),
            None => {
                let highest = &r1
                    .branch
                    .points
                    .iter()
                    .max_by(|a, b| height_of_mu(a.lambda).total_cmp(&height_of_mu(b.lambda)))
                    .ok_or_else(|| RunError::EmptyBranch(RELU_HEIGHTS.0.to_string()))?
                    .solution;
                let h = height_of_mu(highest.lambda);
                note(&format!(
                    "{NAME}: round 1 did not reach h = {H_RELU:e}; round 2 runs at its highest h = {h:e}"
                ));
                (highest, h)
            }
        };
        let second_start = second_start.clone().with_lambda(0.95);
        let weights = model(Obstacle::Relu4, BallHomotopy::ControlWeights { height: h })?;
        let gamma = |mu: f64| gamma_of_mu(mu);
        // The second round resumes where its checkpoint left it if it had
        // begun in the run resumed, else it begins at round 1's end.
        let begin = match &second_resumed {
            Some(r) => r.begin(),
            None => Begin::Start(&second_start),
        };
        let r2 = round(
            &common,
            &out,
            "relu",
            &weights,
            begin,
            checkpoint.as_deref(),
            // Ends at the paper's end γ = 3.602e-5 (located exactly), as
            // round 1 ends at the paper's h: the sweeps pass it within the
            // paper's first step, and beyond it the ReLU⁴ contact turns
            // into a corner as γ → 0, where every step ends at its sweep's
            // step floor, wherever rounding lets a sub-step fail (γ from
            // 4e-9 to 3e-8 between builds, meshes up to 10⁴ intervals).
            Schedule {
                sigma_max: cli::schedule(&[5000.0, 200.0, 1.0, 1.0], args.steps),
                stop_at: Some(mu_of_gamma(GAMMA_RELU)),
            },
            vec![mu_of_gamma(GAMMA_RELU)],
            &gamma,
            "γ",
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
        match (r1.failure, r2.failure) {
            (None, None) => None,
            (a, b) => Some(
                [
                    a.map(|m| format!("round 1: {m}")),
                    b.map(|m| format!("round 2: {m}")),
                ]
                .into_iter()
                .flatten()
                .collect::<Vec<_>>()
                .join("; "),
            ),
        }
    };
    out.finish()?;
    say(&work_line(&bvp_core::work_totals()));
    note(&format!("{NAME}: output in {}", args.out.display()));
    Ok(failure)
}
