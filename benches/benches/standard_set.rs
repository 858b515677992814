//! Criterion benchmark of the standard set: every case of
//! `contbvp_benches::Case::ALL` at rtol 1e-6 and 1e-8 with both schemes,
//! from the case's fixed initial guess on its uniform initial mesh
//! (documented in `benches/src/lib.rs` and the README). Each benchmark is a
//! complete `solve` with a fresh solver.
//!
//! Mesh nodes, Newton iterations and the true error are printed once per
//! benchmark, outside the timing loop.
//!
//! ```text
//! cargo bench -p contbvp-benches --bench standard_set
//! ```

use std::hint::black_box;
use std::time::Duration;

use bvp_core::Scheme;
use contbvp_benches::{scheme_name, Case, TOLERANCES};
use criterion::{criterion_group, criterion_main, Criterion};

fn standard_set(c: &mut Criterion) {
    let mut group = c.benchmark_group("standard_set");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    for case in Case::ALL {
        for tol in TOLERANCES {
            for scheme in [Scheme::Order4, Scheme::Order6] {
                let id = format!("{}/{}/{tol:e}", case.name(), scheme_name(scheme));
                match case.solve(scheme, tol) {
                    Ok(sol) => println!(
                        "{id}: nodes {} newton {} jacobians {} meshes {} true error {:.2e}",
                        sol.function.mesh.len(),
                        sol.stats.newton_iterations,
                        sol.stats.jacobian_evaluations,
                        sol.stats.mesh_history.len(),
                        case.error(&sol)
                    ),
                    Err(e) => {
                        println!("{id}: solve failed ({e}); skipped");
                        continue;
                    }
                }
                group.bench_function(id, |b| b.iter(|| black_box(case.solve(scheme, tol))));
            }
        }
    }
    group.finish();
}

criterion_group!(benches, standard_set);
criterion_main!(benches);
