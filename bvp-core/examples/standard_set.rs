//! Solves the standard set at the paper's tolerances with both schemes and
//! prints the achieved error against each exact or published reference.
//!
//! `cargo run --release -p bvp-core --example standard_set`

use bvp_core::{
    uniform_mesh, AdFunctions, AutoDiff, InitialGuess, Scheme, Solution, SolveError, SolverOptions,
};
use bvp_testset::{BoundaryLayer, Bratu, Eigenvalue, Periodic, Troesch, TROESCH_SLOPE_MU5};

struct Case {
    name: &'static str,
    lambda: f64,
    guess: [f64; 2],
    params: Vec<f64>,
    /// Error of a solution against the reference.
    error: fn(&Solution) -> f64,
}

fn run<P: AdFunctions>(
    problem: P,
    case: &Case,
    scheme: Scheme,
    rtol: f64,
) -> Result<(), SolveError> {
    let problem = AutoDiff::new(problem);
    let (a, b) = problem.inner().interval();
    let g = case.guess;
    let guess = move |_s: f64, y: &mut [f64]| y.copy_from_slice(&g);
    let opts = SolverOptions::with_tolerance(scheme, rtol);
    let sol = bvp_core::solve(
        &problem,
        case.lambda,
        InitialGuess::Function {
            mesh: uniform_mesh(a, b, 10),
            y: &guess,
            params: case.params.clone(),
        },
        &opts,
    )?;
    println!(
        "{:<22} {:<9} {:>7.0e} {:>9} {:>7} {:>12.3e} {:>12.3e} {:>10.2}",
        case.name,
        format!("{scheme:?}"),
        rtol,
        sol.n_intervals(),
        sol.stats.newton_iterations,
        sol.max_error,
        (case.error)(&sol),
        1e3 * sol.stats.seconds
    );
    Ok(())
}

fn main() -> Result<(), SolveError> {
    println!(
        "{:<22} {:<9} {:>7} {:>9} {:>7} {:>12} {:>12} {:>10}",
        "problem", "scheme", "rtol", "intervals", "Newton", "estimate", "true error", "ms"
    );
    let bratu = Case {
        name: "Bratu λ=1: u'(0)",
        lambda: 1.0,
        guess: [0.0, 0.0],
        params: vec![],
        error: |s| (s.function.y[1] - Bratu::slope_at_zero(1.0, true)).abs(),
    };
    let troesch = Case {
        name: "Troesch μ=5: y'(0)",
        lambda: 5.0,
        guess: [0.5, 0.0],
        params: vec![],
        error: |s| (s.function.y[1] - TROESCH_SLOPE_MU5).abs(),
    };
    let layer = |eps: f64, name: &'static str| Case {
        name,
        lambda: eps,
        guess: [0.0, 0.0],
        params: vec![],
        error: if eps > 5e-4 {
            |s: &Solution| max_error(s, |x| BoundaryLayer::exact(1e-3, x))
        } else {
            |s: &Solution| max_error(s, |x| BoundaryLayer::exact(1e-4, x))
        },
    };
    let eigen = Case {
        name: "eigenvalue: p = π²",
        lambda: 0.0,
        guess: [0.1, 1.0],
        params: vec![8.0],
        error: |s| (s.function.params[0] - std::f64::consts::PI.powi(2)).abs(),
    };
    let periodic = Case {
        name: "periodic: y = sin s",
        lambda: 0.0,
        guess: [0.0, 0.0],
        params: vec![],
        error: |s| max_error(s, f64::sin),
    };
    for scheme in [Scheme::Order4, Scheme::Order6] {
        for rtol in [1e-6, 1e-8] {
            run(Bratu, &bratu, scheme, rtol)?;
            run(Troesch, &troesch, scheme, rtol)?;
            run(
                BoundaryLayer,
                &layer(1e-3, "layer ε=1e-3: max err"),
                scheme,
                rtol,
            )?;
            run(
                BoundaryLayer,
                &layer(1e-4, "layer ε=1e-4: max err"),
                scheme,
                rtol,
            )?;
            run(Eigenvalue, &eigen, scheme, rtol)?;
            run(Periodic, &periodic, scheme, rtol)?;
        }
    }
    Ok(())
}

fn max_error(sol: &Solution, exact: impl Fn(f64) -> f64) -> f64 {
    let (a, b) = sol.interval();
    (0..=20_000)
        .map(|i| {
            let s = a + (b - a) * i as f64 / 20_000.0;
            (sol.eval(s)[0] - exact(s)).abs()
        })
        .fold(0.0, f64::max)
}
