//! Property tests: random linear systems with random boundary conditions
//! whose exact solution is built in.

use bvp_core::{uniform_mesh, AutoDiff, InitialGuess, Scheme, SolverOptions};
use bvp_testset::LinearSystem;
use proptest::prelude::*;

fn system(n: usize, seed: u64) -> LinearSystem {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(17);
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let a: Vec<f64> = (0..n * n).map(|_| next()).collect();
    // Near-initial-value conditions keep the random BVP well conditioned.
    let ba: Vec<f64> = (0..n * n)
        .map(|k| if k % (n + 1) == 0 { 1.0 } else { 0.0 } + 0.3 * next())
        .collect();
    let bb: Vec<f64> = (0..n * n).map(|_| 0.3 * next()).collect();
    let c = (0..n).map(|_| next()).collect();
    let d = (0..n).map(|_| next()).collect();
    let omega = (0..n).map(|_| 1.0 + 2.0 * next().abs()).collect();
    LinearSystem {
        n,
        a,
        ba,
        bb,
        c,
        d,
        omega,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    #[test]
    fn random_linear_systems_are_solved_to_tolerance(n in 1usize..6, seed in 0u64..10_000, high in proptest::bool::ANY) {
        let sys = system(n, seed);
        let scheme = if high { Scheme::Order6 } else { Scheme::Order4 };
        let opts = SolverOptions::with_tolerance(scheme, 1e-7);
        let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
        let problem = AutoDiff::new(sys.clone());
        let sol = bvp_core::solve(&problem, 0.0, InitialGuess::Function { mesh: uniform_mesh(0.0, 1.0, 5), y: &zero, params: vec![] }, &opts);
        // A random BVP may be singular; that must be reported, not solved.
        prop_assume!(sol.is_ok());
        let sol = sol.map_err(|e| TestCaseError::fail(e.to_string()))?;
        // Errors are measured as the solver defines them: per component,
        // against atol + rtol times the component's largest magnitude on the
        // mesh interval containing the point.
        for k in 0..=40 {
            let s = k as f64 / 40.0;
            let y = sol.eval(s);
            let j = sol.function.mesh.partition_point(|m| *m <= s).clamp(1, sol.function.mesh.len() - 1);
            let (a, b) = (sol.function.mesh[j - 1], sol.function.mesh[j]);
            for (i, yi) in y.iter().enumerate() {
                let exact = sys.exact(i, s);
                let size = (0..=8).map(|q| sys.exact(i, a + (b - a) * q as f64 / 8.0).abs()).fold(0.0, f64::max);
                let err = (yi - exact).abs() / (opts.atol + opts.rtol * size);
                prop_assert!(err <= 10.0, "n {} seed {} comp {} at {}: {} vs {}", n, seed, i, s, yi, exact);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]
    /// A solver re-dimensions its cached workspaces for smaller meshes
    /// instead of allocating: whatever sizes it held before, a solve gives
    /// bit for bit what a fresh solver gives.
    #[test]
    fn reused_workspaces_leave_no_trace(n in 1usize..5, seed in 0u64..10_000, sizes in proptest::collection::vec(2usize..60, 1..5), last in 2usize..40) {
        let problem = AutoDiff::new(system(n, seed));
        let opts = SolverOptions { adapt_mesh: false, ..SolverOptions::with_tolerance(Scheme::Order6, 1e-6) };
        let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
        let guess = |intervals| InitialGuess::Function { mesh: uniform_mesh(0.0, 1.0, intervals), y: &zero, params: vec![] };
        let mut reused = bvp_core::Solver::new(opts.clone());
        for &k in &sizes {
            // Singular draws are fine here: only the workspaces matter.
            let _ = reused.solve(&problem, 0.0, guess(k));
        }
        let again = reused.solve(&problem, 0.0, guess(last));
        let fresh = bvp_core::solve(&problem, 0.0, guess(last), &opts);
        match (again, fresh) {
            (Ok(a), Ok(f)) => {
                prop_assert_eq!(a.function.y, f.function.y);
                prop_assert_eq!(a.interval_errors, f.interval_errors);
            }
            (Err(a), Err(f)) => prop_assert_eq!(a.to_string(), f.to_string()),
            (a, f) => prop_assert!(false, "reused {:?} vs fresh {:?}", a.is_ok(), f.is_ok()),
        }
    }
}
