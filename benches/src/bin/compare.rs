//! Side-by-side comparison with scipy's `solve_bvp`.
//!
//! Solves every case of the standard set at rtol 1e-6 and 1e-8 with both
//! schemes (best-of-k wall time, true error against the exact or published
//! reference), writes `benches/results/rust_standard_set.json`, reads the
//! scipy JSON written by `benches/scipy/run.sh` and prints the table.
//!
//! ```text
//! cargo run --release -p contbvp-benches --bin compare [-- [--reps K] [--only NAME,...] SCIPY_JSON [OUT_JSON]]
//! ```
//!
//! Without a scipy file only our side is printed. `--reps K` times exactly
//! K calls of every case instead of as many as half a second allows, so
//! that instruction counts (callgrind) of two builds compare the same work;
//! `--only` runs the named cases (`bratu`, `layer-1e-4`, …) alone.

use std::error::Error;
use std::path::PathBuf;

use bvp_core::Scheme;
use contbvp_benches::{best_of, scheme_name, Case, Message, RustRow, ScipyReport, TOLERANCES};

fn main() -> Result<(), Box<dyn Error>> {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let fixed_reps = match take_flag(&mut args, "--reps")? {
        Some(k) => Some(
            k.parse::<usize>()
                .ok()
                .filter(|&k| k > 0)
                .ok_or_else(|| Message("--reps needs a positive count".into()))?,
        ),
        None => None,
    };
    let (min_reps, max_reps) = fixed_reps.map_or((3, 50), |k| (k, k));
    let only: Option<Vec<Case>> = match take_flag(&mut args, "--only")? {
        Some(names) => Some(
            names
                .split(',')
                .map(|name| {
                    Case::ALL
                        .into_iter()
                        .find(|c| c.name() == name)
                        .ok_or_else(|| Message(format!("--only: no case named {name}")))
                })
                .collect::<Result<_, _>>()?,
        ),
        None => None,
    };
    let mut args = args.into_iter();
    let scipy_path = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| manifest.join("results/scipy_standard_set.json"));
    let out_path = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| manifest.join("results/rust_standard_set.json"));

    let mut rows = Vec::new();
    let selected = Case::ALL
        .into_iter()
        .filter(|c| only.as_ref().is_none_or(|o| o.contains(c)));
    for case in selected {
        for tol in TOLERANCES {
            for scheme in [Scheme::Order4, Scheme::Order6] {
                let (time, reps, sol) =
                    best_of(0.5, min_reps, max_reps, || case.solve(scheme, tol)).map_err(|e| {
                        Message(format!(
                            "{} {} rtol {tol:e}: {e}",
                            case.name(),
                            scheme_name(scheme)
                        ))
                    })?;
                rows.push(RustRow {
                    problem: case.name().to_string(),
                    scheme: scheme_name(scheme).to_string(),
                    tol,
                    nodes: sol.function.mesh.len(),
                    error: case.error(&sol),
                    time,
                    reps,
                    newton_iterations: sol.stats.newton_iterations,
                    jacobians: sol.stats.jacobian_evaluations,
                    meshes: sol.stats.mesh_history.len(),
                    mesh_history: sol.stats.mesh_history.iter().map(|m| m.intervals).collect(),
                    mesh_records: sol
                        .stats
                        .mesh_history
                        .iter()
                        .map(|m| {
                            (
                                m.intervals,
                                m.newton_iterations,
                                m.max_error,
                                m.max_local_error,
                                m.accepted,
                            )
                        })
                        .collect(),
                    estimate: sol.max_error,
                });
            }
        }
    }
    if let Some(dir) = out_path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&out_path, serde_json::to_string_pretty(&rows)?)?;
    eprintln!("our rows written to {}", out_path.display());

    let scipy: Option<ScipyReport> = match std::fs::read_to_string(&scipy_path) {
        Ok(text) => Some(
            serde_json::from_str(&text)
                .map_err(|e| Message(format!("{}: {e}", scipy_path.display())))?,
        ),
        Err(e) => {
            eprintln!(
                "no scipy results at {} ({e}); run benches/scipy/run.sh first. Printing our side only.",
                scipy_path.display()
            );
            None
        }
    };
    if let Some(report) = &scipy {
        println!("scipy environment: {}", report.environment);
    }
    println!(
        "{:<11} {:>5} {:>3} | {:>6} {:>6} | {:>10} {:>10} | {:>10} {:>10} | {:>7} | {:>6} {:>4} {:<}",
        "problem",
        "tol",
        "sch",
        "nodes",
        "scipy",
        "err",
        "scipy err",
        "time [ms]",
        "scipy [ms]",
        "ratio",
        "newton",
        "jac",
        "meshes (intervals)"
    );
    for r in &rows {
        let other = scipy.as_ref().and_then(|rep| {
            rep.rows
                .iter()
                .find(|s| s.problem == r.problem && (s.tol - r.tol).abs() <= 1e-3 * r.tol)
        });
        let (nodes, err, time, ratio) = match other {
            Some(s) if s.status == 0 => (
                s.nodes.to_string(),
                format!("{:.2e}{}", s.error, flag(s.error, s.tol)),
                format!("{:.3}", 1e3 * s.time),
                if flag(r.error, r.tol) == "!" {
                    format!("({:.2})", s.time / r.time)
                } else {
                    format!("{:.2}", s.time / r.time)
                },
            ),
            Some(s) => (
                s.nodes.to_string(),
                format!("{:.2e}", s.error),
                format!("fail {}", s.status),
                "-".into(),
            ),
            None => ("-".into(), "-".into(), "-".into(), "-".into()),
        };
        println!(
            "{:<11} {:>5.0e} {:>3} | {:>6} {:>6} | {:>10} {:>10} | {:>10.3} {:>10} | {:>7} | {:>6} {:>4} {:?}",
            r.problem,
            r.tol,
            r.scheme,
            r.nodes,
            nodes,
            format!("{:.2e}{}", r.error, flag(r.error, r.tol)),
            err,
            1e3 * r.time,
            time,
            ratio,
            r.newton_iterations,
            r.jacobians,
            r.mesh_history
        );
    }
    println!("ratio = scipy time / our time (> 1: we are faster); ! = true error above 10·tol;\n(ratio) = our result is inaccurate, the time ratio is meaningless");
    Ok(())
}

/// "!" when the true error exceeds ten times the tolerance (all references
/// are of order one, so tol is the target absolute error too).
fn flag(error: f64, tol: f64) -> &'static str {
    if error.is_finite() && error <= 10.0 * tol {
        " "
    } else {
        "!"
    }
}

/// Removes `flag` and the value after it from `args`, returning the value.
fn take_flag(args: &mut Vec<String>, flag: &str) -> Result<Option<String>, Message> {
    let Some(i) = args.iter().position(|a| a == flag) else {
        return Ok(None);
    };
    if i + 1 >= args.len() {
        return Err(Message(format!("{flag} needs a value")));
    }
    let value = args.remove(i + 1);
    args.remove(i);
    Ok(Some(value))
}
