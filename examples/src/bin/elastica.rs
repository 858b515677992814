//! The buckled elastica y'' + λ sin y = 0, y(0) = y(π) = 0, end to end:
//! the trivial branch y = 0 from λ = 0.5 to 10 with its branch points
//! located, a switch at each onto the buckled branch on both sides, and the
//! bifurcation diagram. The branch points are checked against λ = k², the
//! first buckled branch against √λ·π = 2K(m), m = y'(0)²/(4λ).
//!
//! Outputs in `--out DIR` (default `out/elastica/`), each written
//! atomically and listed in `DIR/manifest.json`: `trivial.json`,
//! `buckled-k{1,2,3}-{forward,backward}.json` (branch files),
//! `summary.json` and `diagram.png` (y'(0) against λ). Exit status 0
//! finished, 1 error, 2 usage error.
//!
//! `cargo run --release -p contbvp-examples --bin elastica`

use std::path::PathBuf;

use bvp_core::{uniform_mesh, AutoDiff, InitialGuess, Scheme, Solver, SolverOptions};
use bvp_testset::Elastica;
use contbvp_examples::cli::{EXIT_ERROR, EXIT_OK, EXIT_USAGE};
use contbvp_examples::output::{OutDir, OutputError};
use contbvp_examples::plots::{bifurcation_diagram, DiagramBranch, PlotError};
use contbvp_examples::{note, say};
use continuation::{
    Algorithm, Branch, BranchPoint, Continuation, ContinuationError, Direction, Event,
    PredictorCorrectorOptions,
};
use serde::Serialize;

const USAGE: &str = "usage: elastica [--out DIR] [--quiet] [--help]";

#[derive(Debug, thiserror::Error)]
enum Error {
    #[error(transparent)]
    Solve(#[from] bvp_core::SolveError),
    #[error(transparent)]
    Continuation(#[from] ContinuationError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("{0}")]
    Json(#[from] serde_json::Error),
    #[error("the trivial branch {0}")]
    Trivial(String),
}

/// A located branch point against its exact λ = k².
#[derive(Serialize)]
struct LocatedPoint {
    k: usize,
    lambda: f64,
    error: f64,
}

/// One switched branch: its end, and for k = 1 the largest relative
/// departure from √λ·π = 2K(m).
#[derive(Serialize)]
struct Switched {
    k: usize,
    side: &'static str,
    points: usize,
    stop: String,
    end_lambda: f64,
    end_slope: f64,
    max_elliptic_error: Option<f64>,
}

#[derive(Serialize)]
struct Summary {
    rtol: f64,
    branch_points: Vec<LocatedPoint>,
    switched: Vec<Switched>,
    seconds: f64,
}

fn slope(p: &BranchPoint) -> f64 {
    p.solution.node(0)[1]
}

fn main() {
    let mut out = PathBuf::from("out/elastica");
    let mut quiet = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => match args.next() {
                Some(v) if !v.is_empty() => out = PathBuf::from(v),
                _ => usage_error("--out needs a directory"),
            },
            "--quiet" => quiet = true,
            "--help" => {
                say(USAGE);
                std::process::exit(EXIT_OK);
            }
            other => usage_error(&format!("unknown argument {other}")),
        }
    }
    match run(&out, quiet) {
        Ok(()) => std::process::exit(EXIT_OK),
        Err(e) => {
            note(&format!(
                "elastica: {e} (outputs so far in {})",
                out.display()
            ));
            std::process::exit(EXIT_ERROR);
        }
    }
}

fn usage_error(message: &str) -> ! {
    note(&format!("elastica: {message}\n{USAGE}"));
    std::process::exit(EXIT_USAGE)
}

fn steps(max_steps: usize) -> Algorithm {
    Algorithm::PredictorCorrector(PredictorCorrectorOptions {
        max_steps,
        ..PredictorCorrectorOptions::default()
    })
}

fn run(out: &std::path::Path, quiet: bool) -> Result<(), Error> {
    let started = std::time::Instant::now();
    let dir = OutDir::prepare(out, "elastica")?;
    let rtol = 1e-8;
    let options = SolverOptions::with_tolerance(Scheme::Order6, rtol);
    let problem = AutoDiff::new(Elastica);
    let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
    let rest = Solver::new(options.clone()).solve(
        &problem,
        0.5,
        InitialGuess::Function {
            mesh: uniform_mesh(0.0, std::f64::consts::PI, 8),
            y: &zero,
            params: vec![],
        },
    )?;
    let trivial = Continuation::new(&problem, options.clone())
        .quiet(quiet)
        .event(Event::bifurcations())
        .lambda_bounds(0.0, 10.0)
        .run(&rest, steps(200))?;
    if !trivial.stop.is_success() {
        return Err(Error::Trivial(format!("stopped early: {}", trivial.stop)));
    }
    dir.write_with("trivial.json", |p| trivial.branch.write_json(p))?;
    let mut branch_points = Vec::new();
    for (i, bp) in trivial.branch.bifurcations().enumerate() {
        let k = i + 1;
        let exact = (k * k) as f64;
        say(&format!(
            "branch point {k}: λ = {:.12} (exact {exact}, error {:.2e})",
            bp.lambda,
            bp.lambda - exact
        ));
        branch_points.push(LocatedPoint {
            k,
            lambda: bp.lambda,
            error: bp.lambda - exact,
        });
    }
    let run = Continuation::new(&problem, options.clone())
        .quiet(quiet)
        .lambda_bounds(0.0, 12.0);
    let mut switched = Vec::new();
    let mut branches: Vec<(String, Branch)> = Vec::new();
    for (i, bp) in trivial.branch.bifurcations().enumerate() {
        let k = i + 1;
        for (side, direction) in [
            ("forward", Direction::Forward),
            ("backward", Direction::Backward),
        ] {
            let mut stepper = run.switch_branch(bp, direction, steps(60))?;
            for _ in stepper.by_ref() {}
            let result = stepper.finish();
            let branch = result.branch;
            let max_elliptic_error = (k == 1).then(|| {
                branch
                    .points
                    .iter()
                    .map(|p| {
                        let exact = Elastica::first_branch_lambda(slope(p).abs());
                        ((p.lambda - exact) / exact).abs()
                    })
                    .fold(0.0, f64::max)
            });
            let end = branch.points.last();
            let entry = Switched {
                k,
                side,
                points: branch.points.len(),
                stop: result.stop.to_string(),
                end_lambda: end.map_or(f64::NAN, |p| p.lambda),
                end_slope: end.map_or(f64::NAN, slope),
                max_elliptic_error,
            };
            say(&format!(
                "branch from k = {k}, {side}: {} points to λ = {:.4}, y'(0) = {:.4} ({}){}",
                entry.points,
                entry.end_lambda,
                entry.end_slope,
                entry.stop,
                max_elliptic_error
                    .map(|e| format!("; largest departure from √λ·π = 2K(m): {e:.2e}"))
                    .unwrap_or_default()
            ));
            let name = format!("buckled-k{k}-{side}.json");
            dir.write_with(&name, |p| branch.write_json(p))?;
            switched.push(entry);
            branches.push((format!("k = {k}, {side}"), branch));
        }
    }
    let measure = |p: &BranchPoint| slope(p);
    let mut diagram = vec![DiagramBranch {
        label: "trivial",
        branch: &trivial.branch,
        measure: &measure,
    }];
    diagram.extend(branches.iter().map(|(label, branch)| DiagramBranch {
        label,
        branch,
        measure: &measure,
    }));
    dir.draw::<Error>("diagram.png", |p| {
        bifurcation_diagram(
            p,
            "Elastica y'' + λ sin y = 0: branch points at λ = k²",
            ("λ", "y'(0)"),
            &diagram,
        )
        .map_err(Error::from)
    })?;
    let summary = Summary {
        rtol,
        branch_points,
        switched,
        seconds: started.elapsed().as_secs_f64(),
    };
    dir.write("summary.json", &serde_json::to_vec_pretty(&summary)?)?;
    dir.finish()?;
    Ok(())
}
