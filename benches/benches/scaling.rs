//! Criterion benchmark of one Newton step (one Jacobian, one factorization,
//! one solve, plus the error estimate) on the seeded linear system of
//! dimension 20, on a reused `Solver` over uniform meshes of N = 10³, 3·10³
//! and 10⁴ intervals (hand-written Jacobian). The larger sizes and the
//! log-log fit are in the driver binary `scaling`.
//!
//! ```text
//! cargo bench -p contbvp-benches --bench scaling
//! ```

use std::hint::black_box;
use std::time::Duration;

use bvp_core::{uniform_mesh, InitialGuess, Scheme, Solver, SolverOptions};
use contbvp_benches::scaling::HandLinear;
use contbvp_benches::{linear_system, LINEAR_SEED};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};

fn zero(_s: f64, y: &mut [f64]) {
    y.iter_mut().for_each(|v| *v = 0.0);
}

fn newton_step(c: &mut Criterion) {
    let Some(problem) = HandLinear::new(linear_system(20, LINEAR_SEED)) else {
        return;
    };
    let mut group = c.benchmark_group("newton_step_n20");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for n in [1_000usize, 3_000, 10_000] {
        let mut opts = SolverOptions::with_tolerance(Scheme::Order4, 1e-3);
        opts.coarsen = false;
        opts.max_intervals = n;
        opts.max_mesh_passes = 1;
        opts.adapt_mesh = false;
        let mut solver = Solver::new(opts);
        let run = |solver: &mut Solver| {
            solver.solve(
                &problem,
                0.0,
                InitialGuess::Function {
                    mesh: uniform_mesh(0.0, 1.0, n),
                    y: &zero,
                    params: vec![],
                },
            )
        };
        match run(&mut solver) {
            Ok(sol) => println!(
                "N = {n}: factorizations {} newton {}",
                sol.stats.factorizations, sol.stats.newton_iterations
            ),
            Err(e) => {
                println!("N = {n}: {e}; skipped");
                continue;
            }
        }
        group.throughput(Throughput::Elements(n as u64));
        group.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter(|| black_box(run(&mut solver)))
        });
    }
    group.finish();
}

criterion_group!(benches, newton_step);
criterion_main!(benches);
