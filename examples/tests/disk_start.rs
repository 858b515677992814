//! The whole stack against the paper: the displacement homotopy from the
//! disk at rest (bvp-core, continuation, the optimal-control layer and the
//! mechanics) reaches the α = 0.1 extremal whose minimum friction
//! coefficient the paper reports from its direct method, 0.07799
//! (Section 2.2, Figure 2.3c).

use bvp_core::{Scheme, SolverOptions};
use contbvp_examples::disk::characterize;
use contbvp_examples::pipeline::{displacement_start, RunSettings};
use continuation::ContinuityOptions;
use optimal_control::IndirectProblem;
use rolling_control::disk::{DiskHomotopy, DiskTracking};
use rolling_mechanics::disk::SECTION_2_1_THETA_A;

#[test]
fn displacement_homotopy_reaches_the_papers_start() {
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
}
