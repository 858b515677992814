//! Section 2.2 of Putkaradze and Rogers: the rolling disk tracks a
//! sinusoidal path while the path weight α is continued from 0.1 upwards
//! (sweep continuation in μ, σ_max = [40, 40, 40, 5, 1, 1], d = −2,
//! relative tolerance 1e-8); `--scenario turning-points` runs the 22-step
//! schedule (2.21) of Section 2.2.1.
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
//! `cargo run --release -p contbvp-examples --bin rolling-disk`

use bvp_core::{Solution, SolverOptions};
use contbvp_examples::cli::{self, Args, Command};
use contbvp_examples::disk::{characterize, plot_solution, trajectory};
use contbvp_examples::output::OutDir;
use contbvp_examples::pipeline::{
    displacement_start, paper_round, Begin, RunError, Saving, Schedule,
};
use contbvp_examples::report::{print_comparison, work_line, Comparison, Summary};
use contbvp_examples::resume::{check_checkpoint_location, new_run_id, RoundRecord, RunFlags};
use contbvp_examples::scenario::{
    fmt, plot_branch, summarize, write_branch, write_solutions, Characterizer, Outcome,
};
use contbvp_examples::{note, say};
use continuation::Direction;
use optimal_control::IndirectProblem;
use rolling_control::disk::{alpha_of_mu, mu_of_alpha, DiskHomotopy, DiskTracking};
use rolling_mechanics::disk::SECTION_2_1_THETA_A;

/// σ_max of Section 2.2.
const SECTION_2_2: [f64; 6] = [40.0, 40.0, 40.0, 5.0, 1.0, 1.0];
/// σ_max (2.21) of Section 2.2.1.
const SECTION_2_2_1: [f64; 22] = [
    40.0, 40.0, 40.0, 5.0, 1.0, 1.0, 60.0, 2.0, 5.0, 2.0, 2.0, 2.0, 5.0, 10.0, 10.0, 5.0, 0.1, 0.1,
    1.0, 10.0, 10.0, 10.0,
];
/// α at which the paper reports its result (μ ≈ 0.8983).
const ALPHA_REPORTED: f64 = 272.0;

const NAME: &str = "rolling-disk";

const COMMAND: Command<'static> = Command {
    name: NAME,
    about: "Section 2.2 of Putkaradze and Rogers, the rolling disk tracking a sinusoidal path \
            while the path weight α is continued (tracking: σ_max = [40, 40, 40, 5, 1, 1]; \
            turning-points: the 22 steps (2.21) of Section 2.2.1)",
    scenarios: &["tracking", "turning-points"],
    starts: &["rest"],
};

fn main() {
    cli::run_binary(&COMMAND, run)
}

/// The run; its value is the continuation's failure if it stopped early.
fn run(args: &Args) -> Result<Option<String>, RunError> {
    let rtol = args.rtol.unwrap_or(1e-8);
    let options = SolverOptions::with_tolerance(args.scheme, rtol);
    let settings = args.settings(options, rolling_control::disk::MASSES);
    let flags = RunFlags::of(NAME, args, rtol);
    let round = args.scenario.as_str();

    // Everything that can fail on the command line's files fails here,
    // before anything is computed: the checkpoint to resume, where to
    // checkpoint, the output directory.
    let resumed = match &args.resume {
        Some(path) => {
            let record = RoundRecord::read(path)?;
            record.check(path, round, &flags)?;
            Some((path, record))
        }
        None => None,
    };
    if let Some(path) = args.checkpoint_path() {
        check_checkpoint_location(path, &args.out)?;
    }
    let out = OutDir::prepare(&args.out, NAME)?;

    let problem = IndirectProblem::new(
        DiskTracking::section_2_1(DiskHomotopy::PathWeight)
            .map_err(|e| RunError::Model(e.to_string()))?,
    )?;
    let write_start = |sol: &Solution| write_solutions(&out, &problem, &[("start", sol)]);
    let first_of_start: Solution;
    let (begin, start_seconds, run_id) = match &resumed {
        Some((path, record)) => (
            Begin::Resume {
                checkpoint: path.as_path(),
                ended: record.ended.clone(),
            },
            record.start_seconds,
            record.run.clone(),
        ),
        None => {
            let start_problem = IndirectProblem::new(
                DiskTracking::section_2_1(DiskHomotopy::Displacement { alpha: 0.1 })
                    .map_err(|e| RunError::Model(e.to_string()))?,
            )?;
            let rest = |_t: f64, x: &mut [f64]| {
                x.fill(0.0);
                x[..4].copy_from_slice(&SECTION_2_1_THETA_A);
            };
            let start = displacement_start(&start_problem, &rest, &settings)?;
            note(&format!(
                "start: full displacement z_b = 1 reached in {:.1} s ({})",
                start.seconds, start.route
            ));
            // At μ = 0.95 the path-weight problem is the displacement
            // problem at full displacement with α = 0.1: the same TPBVP,
            // so the same solution.
            first_of_start = start.solution.with_lambda(0.95);
            // Written at once: a run killed from here on leaves it.
            write_start(&first_of_start)?;
            (Begin::Start(&first_of_start), start.seconds, new_run_id())
        }
    };
    let paper = if args.scenario == "turning-points" {
        &SECTION_2_2_1[..]
    } else {
        &SECTION_2_2[..]
    };
    let saving = args.checkpoint_path().map(|path| Saving {
        checkpoint: path.as_path(),
        record: RoundRecord {
            run: run_id,
            flags: flags.clone(),
            round: round.to_string(),
            start_seconds,
            ended: None,
        },
    });
    let run = paper_round(
        &problem,
        begin,
        Schedule {
            sigma_max: cli::schedule(paper, args.steps),
            stop_at: None,
        },
        Direction::DecreasingLambda,
        vec![mu_of_alpha(ALPHA_REPORTED)],
        &settings,
        saving,
        &mut |first| write_start(first),
    )?;
    let branch = &run.branch;
    // The branch's first point is the start the continuation ran from (the
    // start homotopy's end, or the checkpoint's first point on a resume).
    let first = &branch
        .points
        .first()
        .ok_or_else(|| RunError::EmptyBranch(args.scenario.clone()))?
        .solution;
    let characterize = |sol: &Solution| characterize(&problem, sol);
    let ch = Characterizer {
        characterize: &characterize,
        weight: &alpha_of_mu,
    };
    let outcome = Outcome {
        seconds: run.seconds,
        failure: run.failure.clone(),
        stop: run.stop.clone(),
        checked: !args.unchecked,
        resumed_from: args.resume.as_ref().map(|p| p.display().to_string()),
    };
    let summary = summarize(&args.scenario, &ch, branch, first, start_seconds, outcome)?;
    summary.write(&out)?;
    write_branch(&out, branch)?;
    let mut solutions = vec![("start", first)];
    if let Some(last) = branch.points.last() {
        solutions.push(("end", &last.solution));
    }
    write_solutions(&out, &problem, &solutions)?;
    plot_branch(&out, &summary, "α")?;
    let start_tr = trajectory(&problem, first)?;
    plot_solution(&out, "start", "α = 0.1 (start)", &start_tr)?;
    if let Some(last) = branch.points.last() {
        let end_tr = trajectory(&problem, &last.solution)?;
        plot_solution(
            &out,
            "end",
            &format!("α = {:.1} (end)", alpha_of_mu(last.lambda)),
            &end_tr,
        )?;
    }
    for (k, p) in branch.lambda_points().enumerate() {
        let tr = trajectory(&problem, &p.solution)?;
        plot_solution(
            &out,
            &format!("located{k}"),
            &format!("α = {ALPHA_REPORTED} (located)"),
            &tr,
        )?;
    }
    out.finish()?;
    print_table(&summary);
    say(&work_line(&bvp_core::work_totals()));
    note(&format!("{NAME}: output in {}", args.out.display()));
    Ok(run.failure)
}

fn print_table(summary: &Summary) {
    let mut rows = vec![
        Comparison {
            quantity: "start: α".into(),
            paper: "0.1".into(),
            ours: fmt(summary.start.weight),
        },
        Comparison {
            quantity: "start: μ_s min (f_s/N max)".into(),
            paper: "0.07799".into(),
            ours: fmt(summary.start.mu_s_min),
        },
        Comparison {
            quantity: "start: J + C·T".into(),
            paper: "—".into(),
            ours: fmt(summary.start.cost_with_c),
        },
        Comparison {
            quantity: "end: μ".into(),
            paper: "0.8983".into(),
            ours: fmt(summary.end.mu),
        },
        Comparison {
            quantity: "end: α".into(),
            paper: "272".into(),
            ours: fmt(summary.end.weight),
        },
        Comparison {
            quantity: "end: μ_s min".into(),
            paper: "0.3502".into(),
            ours: fmt(summary.end.mu_s_min),
        },
    ];
    for (k, l) in summary.located.iter().enumerate() {
        rows.push(Comparison {
            quantity: format!("located {k}: α"),
            paper: "272".into(),
            ours: fmt(l.weight),
        });
        rows.push(Comparison {
            quantity: format!("located {k}: μ_s min"),
            paper: "0.3502".into(),
            ours: fmt(l.mu_s_min),
        });
        rows.push(Comparison {
            quantity: format!("located {k}: J"),
            paper: "—".into(),
            ours: fmt(l.cost),
        });
    }
    let folds: Vec<String> = summary
        .turning_points
        .iter()
        .map(|t| format!("{} (α {:.1})", t.j, t.weight))
        .collect();
    rows.push(Comparison {
        quantity: "turning points (solution index)".into(),
        paper: "7, 10, 18 (2.2.1)".into(),
        ours: if folds.is_empty() {
            "none".into()
        } else {
            folds.join(", ")
        },
    });
    print_comparison(
        &format!("rolling disk, scenario {}", summary.scenario),
        &rows,
    );
}
