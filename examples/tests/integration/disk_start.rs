//! The whole stack against the paper: the start at full displacement from
//! the disk at rest (bvp-core, continuation, the optimal-control layer and
//! the mechanics) is the α = 0.1 extremal whose minimum friction
//! coefficient the paper reports from its direct method, 0.07799
//! (Section 2.2, Figure 2.3c), and the one the displacement homotopy from
//! rest reaches.

use bvp_core::{uniform_mesh, Scheme, SolverOptions};
use contbvp_examples::disk::characterize;
use contbvp_examples::pipeline::{continue_to_one, displacement_start, Route, RunSettings};
use continuation::ContinuityOptions;
use optimal_control::IndirectProblem;
use rolling_control::disk::{DiskHomotopy, DiskTracking};
use rolling_mechanics::disk::SECTION_2_1_THETA_A;

#[test]
fn the_start_from_rest_is_the_papers_and_the_homotopys() {
    let model = DiskTracking::section_2_1(DiskHomotopy::Displacement { alpha: 0.1 })
        .unwrap_or_else(|e| panic!("{e}"));
    let problem = IndirectProblem::new(model).unwrap_or_else(|e| panic!("{e}"));
    let rest = |_t: f64, x: &mut [f64]| {
        x.fill(0.0);
        x[..4].copy_from_slice(&SECTION_2_1_THETA_A);
    };
    let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-6);
    let settings = RunSettings {
        solver: options.clone(),
        continuity: ContinuityOptions::default(),
        masses: rolling_control::disk::MASSES,
        branch_points: false,
        quiet: true,
    };
    let start = displacement_start(&problem, &rest, &settings).unwrap_or_else(|e| panic!("{e}"));
    assert!((start.solution.lambda - 1.0).abs() < 1e-12);
    let c = characterize(&problem, &start.solution).unwrap_or_else(|e| panic!("{e}"));
    let paper = 0.07799;
    assert!(
        (c.mu_s_min - paper).abs() < 0.005 * paper,
        "μ_s min {} against the paper's {paper}",
        c.mu_s_min
    );
    assert!(
        c.normal_min > 0.0,
        "the disk must not detach: N_min = {}",
        c.normal_min
    );
    assert!(
        start.solution.bc_residual <= options.bc_tol,
        "boundary residual {}",
        start.solution.bc_residual
    );
    assert!(
        start.solution.max_error <= 1.0,
        "error estimate {}",
        start.solution.max_error
    );
    // One solve from rest suffices for the disk; the homotopy from the same
    // rest solution is the independent check that it found the extremal
    // connected to rest.
    assert!(
        matches!(start.route, Route::Direct),
        "route: {}",
        start.route
    );
    let guess = problem
        .guess_from_states(&uniform_mesh(0.0, 1.0, 20), &rest)
        .unwrap_or_else(|e| panic!("{e}"));
    let at_rest = bvp_core::solve(&problem, 0.0, guess.to_initial_guess(), &options)
        .unwrap_or_else(|e| panic!("{e}"));
    let homotopy = continue_to_one(&problem, &at_rest, &settings).unwrap_or_else(|e| panic!("{e}"));
    let (a, b) = (&start.solution, &homotopy.solution);
    // In the norm of the solver's error estimate: at the quarter points of
    // each interval of a's mesh, each component scaled by its largest
    // magnitude there (a pointwise scale would demand an error below atol
    // at every zero crossing, which no estimate promises).
    let n = a.dims().n;
    let mut ya = vec![0.0; 5 * n];
    let mut yb = vec![0.0; 5 * n];
    let mut worst = 0.0f64;
    for m in a.function.mesh.windows(2) {
        for j in 0..5 {
            let t = m[0] + 0.25 * j as f64 * (m[1] - m[0]);
            a.eval_into(t, &mut ya[j * n..(j + 1) * n]);
            b.eval_into(t, &mut yb[j * n..(j + 1) * n]);
        }
        for i in 0..n {
            let size = (0..5).fold(0.0f64, |m, j| m.max(yb[j * n + i].abs()));
            let scale = options.atol + options.rtol * size;
            for j in 0..5 {
                worst = worst.max((ya[j * n + i] - yb[j * n + i]).abs() / scale);
            }
        }
    }
    // Each claims an error ≤ 1 in these units, so two solutions of the
    // same extremal differ by at most 2 if the claims hold.
    assert!(
        worst <= 2.0,
        "direct and homotopy starts differ by {worst:.3} tolerances"
    );
}
