//! Cost scaling with mesh size: the seeded linear system of dimension 20
//! (see `contbvp_benches::scaling`) on uniform meshes of N intervals.
//!
//! For each N and each problem implementation (`ad`, `hand`) it times, best
//! of k:
//! - `solve`: a complete `bvp_core::solve` with a fresh solver (workspace
//!   allocation, sparsity pattern, symbolic and numeric LU, one Newton step,
//!   error estimate);
//! - `step`: the same on a reused `Solver` (symbolic factorization and
//!   buffers kept, as in continuation): the cost of one Newton step plus the
//!   error estimate;
//! - `jac`: the F_y evaluations alone at the 2N + 1 collocation points of
//!   the order-4 scheme (part of `step`).
//!
//! and prints time/N and the least-squares log-log slope of time against N.
//! Peak RSS (VmHWM) is printed after each N. A point is skipped when the
//! previous one took longer than `--max-seconds` (default 60) per solve.
//!
//! ```text
//! cargo run --release -p contbvp-benches --bin scaling [-- --min-n 1000 --max-n 100000 --only hand|ad --max-seconds 60 --scheme 4|6]
//! ```

use std::error::Error;
use std::time::Instant;

use bvp_core::{
    uniform_mesh, Block, BvpProblem, InitialGuess, OdeJacobian, Scheme, Solution, SolveError,
    Solver, SolverOptions,
};
use contbvp_benches::scaling::{ad_linear, HandLinear};
use contbvp_benches::{best_of, linear_system, loglog_slope, peak_rss_bytes, Message, LINEAR_SEED};

const SIZES: [usize; 5] = [1_000, 3_000, 10_000, 30_000, 100_000];
const DIM: usize = 20;

struct Args {
    min_n: usize,
    max_n: usize,
    only: Option<String>,
    max_seconds: f64,
    scheme: Scheme,
}

fn parse_args() -> Result<Args, Message> {
    let mut args = Args {
        min_n: 0,
        max_n: 100_000,
        only: None,
        max_seconds: 60.0,
        scheme: Scheme::Order4,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let value = it
            .next()
            .ok_or_else(|| Message(format!("{flag} needs a value")))?;
        let bad = |e: &dyn std::fmt::Display| Message(format!("{flag} {value}: {e}"));
        match flag.as_str() {
            "--min-n" => args.min_n = value.parse().map_err(|e| bad(&e))?,
            "--max-n" => args.max_n = value.parse().map_err(|e| bad(&e))?,
            "--only" => match value.as_str() {
                "hand" | "ad" => args.only = Some(value),
                _ => return Err(bad(&"expected hand or ad")),
            },
            "--max-seconds" => args.max_seconds = value.parse().map_err(|e| bad(&e))?,
            "--scheme" => {
                args.scheme = match value.as_str() {
                    "4" => Scheme::Order4,
                    "6" => Scheme::Order6,
                    _ => return Err(bad(&"expected 4 or 6")),
                }
            }
            _ => {
                return Err(Message(format!(
                    "unknown flag {flag}; use --min-n, --max-n, --only, --max-seconds, --scheme"
                )))
            }
        }
    }
    Ok(args)
}

fn options(scheme: Scheme, intervals: usize) -> SolverOptions {
    let mut opts = SolverOptions::with_tolerance(scheme, 1e-3);
    opts.coarsen = false;
    opts.max_intervals = intervals;
    opts.max_mesh_passes = 1;
    opts.adapt_mesh = false;
    opts
}

fn zero(_s: f64, y: &mut [f64]) {
    y.iter_mut().for_each(|v| *v = 0.0);
}

fn guess(intervals: usize) -> InitialGuess<'static> {
    InitialGuess::Function {
        mesh: uniform_mesh(0.0, 1.0, intervals),
        y: &zero,
        params: vec![],
    }
}

/// The accepted solution, or the best one of a mesh-limit stop (the fixed
/// mesh was not fine enough for the loose tolerance: still one Newton step).
fn accepted(result: Result<Solution, SolveError>) -> Result<Solution, Box<dyn Error>> {
    match result {
        Ok(sol) => Ok(sol),
        Err(SolveError::MeshLimit { best, .. }) => Ok(*best),
        Err(e) => Err(Box::new(e)),
    }
}

struct Point {
    n: usize,
    solve: f64,
    step: f64,
    jac: f64,
}

fn jacobians<P: BvpProblem>(
    problem: &P,
    mesh: &[f64],
    scheme: Scheme,
) -> Result<f64, Box<dyn Error>> {
    let (mut dy, mut dp) = (vec![0.0; DIM * DIM], Vec::new());
    let mut dl = vec![0.0; DIM];
    let y = vec![0.1; DIM];
    let interior = scheme.interior_stages();
    let mut points = Vec::with_capacity(mesh.len() * (interior + 1));
    for w in mesh.windows(2) {
        points.push(w[0]);
        for j in 1..=interior {
            points.push(w[0] + (w[1] - w[0]) * j as f64 / (interior + 1) as f64);
        }
    }
    points.push(mesh[mesh.len() - 1]);
    let start = Instant::now();
    for s in &points {
        problem
            .ode_jacobian(
                *s,
                &y,
                &[],
                0.0,
                OdeJacobian {
                    dy: Block::new(&mut dy, DIM, DIM),
                    dp: Block::new(&mut dp, DIM, 0),
                    dlambda: &mut dl,
                },
            )
            .map_err(|e| e as Box<dyn Error>)?;
    }
    std::hint::black_box(&dy);
    Ok(start.elapsed().as_secs_f64())
}

fn measure<P: BvpProblem>(
    label: &str,
    problem: &P,
    args: &Args,
    exact: &dyn Fn(usize, f64) -> f64,
) -> Result<Vec<Point>, Box<dyn Error>> {
    println!(
        "\n[{label}] n = {DIM}, scheme {:?}, unknowns (N+1)·n",
        args.scheme
    );
    println!(
        "{:>7} {:>9} | {:>10} {:>10} | {:>10} {:>10} | {:>9} {:>9} | {:>3} {:>9} {:>9}",
        "N",
        "unknowns",
        "solve [s]",
        "µs/N",
        "step [s]",
        "µs/N",
        "jac [s]",
        "µs/N",
        "fac",
        "error",
        "RSS [MiB]"
    );
    let mut points = Vec::new();
    let mut last_time = 0.0;
    for &n in SIZES
        .iter()
        .filter(|n| (args.min_n..=args.max_n).contains(*n))
    {
        if last_time > args.max_seconds {
            println!("N = {n} skipped: the previous solve took {last_time:.1} s");
            break;
        }
        let opts = options(args.scheme, n);
        let (solve_time, _, sol) = best_of(1.0, 2, 5, || {
            accepted(Solver::new(opts.clone()).solve(problem, 0.0, guess(n)))
        })?;
        let mut solver = Solver::new(opts.clone());
        accepted(solver.solve(problem, 0.0, guess(n)))?;
        let (step_time, _, step_sol) =
            best_of(1.0, 2, 5, || accepted(solver.solve(problem, 0.0, guess(n))))?;
        if sol.stats.factorizations != 1 || step_sol.stats.factorizations != 1 {
            return Err(Box::new(Message(format!(
                "N = {n}: expected one factorization, got {} and {}",
                sol.stats.factorizations, step_sol.stats.factorizations
            ))));
        }
        let mut jac_time = f64::INFINITY;
        for _ in 0..3 {
            jac_time = jac_time.min(jacobians(problem, &sol.function.mesh, args.scheme)?);
        }
        let error = sol
            .function
            .mesh
            .iter()
            .enumerate()
            .flat_map(|(k, s)| {
                sol.node(k)
                    .iter()
                    .enumerate()
                    .map(move |(i, v)| (v - exact(i, *s)).abs())
            })
            .fold(0.0, f64::max);
        let rss = peak_rss_bytes().map_or(f64::NAN, |b| b as f64 / (1024.0 * 1024.0));
        let per = |t: f64| 1e6 * t / n as f64;
        println!(
            "{:>7} {:>9} | {:>10.4} {:>10.2} | {:>10.4} {:>10.2} | {:>9.4} {:>9.2} | {:>3} {:>9.2e} {:>9.0}",
            n,
            (n + 1) * DIM,
            solve_time,
            per(solve_time),
            step_time,
            per(step_time),
            jac_time,
            per(jac_time),
            sol.stats.factorizations,
            error,
            rss
        );
        last_time = solve_time;
        points.push(Point {
            n,
            solve: solve_time,
            step: step_time,
            jac: jac_time,
        });
    }
    if points.len() >= 2 {
        let slope = |f: &dyn Fn(&Point) -> f64| {
            loglog_slope(
                &points
                    .iter()
                    .map(|p| (p.n as f64, f(p)))
                    .collect::<Vec<_>>(),
            )
        };
        println!(
            "log-log slope of time vs N: solve {:.3}, step {:.3}, jac {:.3} (1 = linear)",
            slope(&|p| p.solve),
            slope(&|p| p.step),
            slope(&|p| p.jac)
        );
    }
    Ok(points)
}

fn main() -> Result<(), Box<dyn Error>> {
    let args = parse_args()?;
    let sys = linear_system(DIM, LINEAR_SEED);
    let exact = |i: usize, s: f64| sys.exact(i, s);
    let hand = HandLinear::new(sys.clone()).ok_or_else(|| Message("n too large".into()))?;
    if args.only.as_deref() != Some("ad") {
        measure("hand", &hand, &args, &exact)?;
    }
    if args.only.as_deref() != Some("hand") {
        measure("ad", &ad_linear(&sys), &args, &exact)?;
    }
    Ok(())
}
