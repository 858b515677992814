//! The Rust side of the Python package's branch-file round trips.
//!
//! `contbvp-branch-fixture write FILE` follows Bratu's problem
//! u'' + λ eᵘ = 0, u(0) = u(1) = 0 from λ = 0 round its fold with a
//! monitor u(1/2) and writes the branch with `Branch::write_json`;
//! `contbvp-branch-fixture read FILE` reads a branch file (as the Python
//! package writes it) with `Branch::read_json` and prints its summary as
//! JSON: points, λ of each, the special points' kinds and λ, monitors.

use std::path::Path;
use std::process::ExitCode;

use bvp_core::{from_closures, solve, uniform_mesh, Dims, InitialGuess, Scheme, SolverOptions};
use continuation::{Algorithm, Branch, Continuation, Event, PredictorCorrectorOptions};

fn write(path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let bratu = from_closures(
        Dims { n: 2, n_params: 0 },
        (0.0, 1.0),
        |_s, y, _p, lambda, f| {
            f[0] = y[1];
            f[1] = -lambda * y[0].exp();
        },
        |ya, yb, _p, _lambda, g| {
            g[0] = ya[0];
            g[1] = yb[0];
        },
    );
    let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
    let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-8);
    let start = solve(
        &bratu,
        0.0,
        InitialGuess::Function {
            mesh: uniform_mesh(0.0, 1.0, 10),
            y: &zero,
            params: vec![],
        },
        &options,
    )?;
    let result = Continuation::new(&bratu, options)
        .quiet(true)
        .monitor("u(1/2)", |sol| sol.eval(0.5)[0])
        .event(Event::lambda(2.0))
        .event(Event::monitor("u(1/2)", 3.0).and_stop())
        .run(
            &start,
            Algorithm::PredictorCorrector(PredictorCorrectorOptions {
                max_steps: 100,
                ..PredictorCorrectorOptions::default()
            }),
        )?;
    result.branch.write_json(path)?;
    Ok(())
}

fn read(path: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let branch = Branch::read_json(path)?;
    let special: Vec<serde_json::Value> = branch
        .special
        .iter()
        .map(|p| serde_json::json!({ "kind": p.kind, "lambda": p.lambda, "index": p.index }))
        .collect();
    let summary = serde_json::json!({
        "monitor_names": branch.monitor_names,
        "lambda": branch.points.iter().map(|p| p.lambda).collect::<Vec<_>>(),
        "monitors": branch.points.iter().map(|p| p.monitors.clone()).collect::<Vec<_>>(),
        "special": special,
        "folds": branch.folds().count(),
    });
    println!("{summary}");
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.as_slice() {
        [command, file] if command == "write" => write(Path::new(file)),
        [command, file] if command == "read" => read(Path::new(file)),
        _ => {
            eprintln!("usage: contbvp-branch-fixture (write|read) FILE");
            return ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("contbvp-branch-fixture: {e}");
            ExitCode::FAILURE
        }
    }
}
