//! Section 2.2 of Putkaradze and Rogers: the rolling disk tracks a
//! sinusoidal path while the path weight α is continued from 0.1 upwards
//! (sweep continuation in μ, σ_max = [40, 40, 40, 5, 1, 1], d = −2,
//! relative tolerance 1e-8); `--scenario turning-points` runs the 22-step
//! schedule (2.21) of Section 2.2.1.
//!
//! `cargo run --release -p contbvp-examples --bin rolling-disk`

use bvp_core::SolverOptions;
use contbvp_examples::cli;
use contbvp_examples::disk::{characterize, plot_solution, trajectory};
use contbvp_examples::pipeline::{
    displacement_start, paper_continuation, PaperRun, RunError, Schedule,
};
use contbvp_examples::report::{print_comparison, work_line, Comparison, Summary};
use contbvp_examples::scenario::{
    fmt, plot_branch, summarize, write_solutions, Characterizer, Outcome,
};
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

fn main() {
    if let Err(e) = run() {
        eprintln!("rolling-disk: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = cli::parse("rolling-disk", &["tracking", "turning-points"], &["rest"])?;
    let rtol = args.rtol.unwrap_or(1e-8);
    let options = SolverOptions::with_tolerance(args.scheme, rtol);
    let settings = args.settings(options, rolling_control::disk::MASSES);
    std::fs::create_dir_all(&args.out)?;

    let start_problem = IndirectProblem::new(
        DiskTracking::section_2_1(DiskHomotopy::Displacement { alpha: 0.1 })
            .map_err(|e| RunError::Model(e.to_string()))?,
    )?;
    let rest = |_t: f64, x: &mut [f64]| {
        x.fill(0.0);
        x[..4].copy_from_slice(&SECTION_2_1_THETA_A);
    };
    let start = displacement_start(&start_problem, &rest, &settings)?;
    eprintln!(
        "start: displacement homotopy from rest reached z_b = 1 in {:.1} s ({} points)",
        start.seconds,
        start.branch.points.len()
    );

    let problem = IndirectProblem::new(
        DiskTracking::section_2_1(DiskHomotopy::PathWeight)
            .map_err(|e| RunError::Model(e.to_string()))?,
    )?;
    // At μ = 0.95 the path-weight problem is the displacement problem at
    // full displacement with α = 0.1: the same TPBVP, so the same solution.
    let mut first = start.solution.clone();
    first.lambda = 0.95;
    let paper = if args.scenario == "turning-points" {
        &SECTION_2_2_1[..]
    } else {
        &SECTION_2_2[..]
    };
    let schedule = cli::schedule(paper, args.steps);
    let run = paper_continuation(
        &problem,
        &first,
        Schedule {
            sigma_max: schedule,
            stop_at: None,
        },
        Direction::DecreasingLambda,
        vec![mu_of_alpha(ALPHA_REPORTED)],
        &settings,
    );
    let PaperRun {
        branch,
        seconds,
        failure,
    } = run?;
    let characterize = |sol: &bvp_core::Solution| characterize(&problem, sol);
    let ch = Characterizer {
        characterize: &characterize,
        weight: &alpha_of_mu,
    };
    let outcome = Outcome {
        seconds,
        failure: failure.clone(),
        checked: !args.unchecked,
    };
    let summary = summarize(&args.scenario, &ch, &branch, &first, start.seconds, outcome)?;
    summary.write(&args.out)?;
    branch.write_json(&args.out.join("branch.json"))?;
    let mut solutions = vec![("start", &first)];
    if let Some(last) = branch.points.last() {
        solutions.push(("end", &last.solution));
    }
    write_solutions(&args.out, &problem, &solutions)?;
    plot_branch(&args.out, &summary, "α")?;
    let start_tr = trajectory(&problem, &first)?;
    plot_solution(&args.out, "start", "α = 0.1 (start)", &start_tr)?;
    if let Some(last) = branch.points.last() {
        let end_tr = trajectory(&problem, &last.solution)?;
        plot_solution(
            &args.out,
            "end",
            &format!("α = {:.1} (end)", alpha_of_mu(last.lambda)),
            &end_tr,
        )?;
    }
    for (k, p) in branch.lambda_points().enumerate() {
        let tr = trajectory(&problem, &p.solution)?;
        plot_solution(
            &args.out,
            &format!("located{k}"),
            &format!("α = {ALPHA_REPORTED} (located)"),
            &tr,
        )?;
    }
    print_table(&summary);
    println!("{}", work_line(&bvp_core::work_totals()));
    if let Some(message) = failure {
        eprintln!("rolling-disk: the continuation stopped early: {message}");
    }
    eprintln!("rolling-disk: output in {}", args.out.display());
    Ok(())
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
