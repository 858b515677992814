//! Components left out of the error control: an accumulator appended to
//! Bratu's problem whose integrand is a narrow pulse. Counted, the pulse
//! drives the mesh; left out, the mesh is Bratu's own and u keeps its
//! accuracy.

use bvp_core::{residuals, AutoDiff, BvpFunctions, Solution, SolverOptions};
use bvp_testset::{Bratu, BratuWithPulse};

use crate::common::{solve_from_constant, SCHEMES};

/// Width of the accumulator's pulse: resolving it takes far more nodes than
/// Bratu's u at λ = 1.
const WIDTH: f64 = 0.01;

fn with_pulse(counted: bool) -> AutoDiff<BratuWithPulse> {
    AutoDiff::new(BratuWithPulse {
        width: WIDTH,
        counted,
    })
}

fn solve(problem: &dyn bvp_core::BvpProblem, n: usize, opts: &SolverOptions) -> Solution {
    solve_from_constant(&problem, 1.0, &vec![0.0; n], vec![], 4, opts).expect("Bratu at λ = 1")
}

/// Largest nodal error of u against the closed form, in the estimate's
/// scale atol + rtol·|u|.
fn scaled_error(sol: &Solution, opts: &SolverOptions) -> f64 {
    sol.function
        .mesh
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let exact = Bratu::exact(1.0, true, *s)[0];
            (sol.node(k)[0] - exact).abs() / (opts.atol + opts.rtol * exact.abs())
        })
        .fold(0.0, f64::max)
}

#[test]
fn an_uncounted_component_leaves_the_mesh_to_the_others() {
    for scheme in SCHEMES {
        let opts = SolverOptions::with_tolerance(scheme, 1e-8);
        let alone = solve(&AutoDiff::new(Bratu), 2, &opts);
        let left_out = solve(&with_pulse(false), 3, &opts);
        let counted = solve(&with_pulse(true), 3, &opts);
        let label = format!("{scheme:?}");
        assert!(!with_pulse(false).error_controlled(2));
        // Left out, the accumulator moves no node: u's indicators alone place
        // the mesh, as for Bratu's problem by itself.
        assert_eq!(
            left_out.function.mesh, alone.function.mesh,
            "{label}: the mesh follows u alone"
        );
        assert!(
            scaled_error(&left_out, &opts) <= 1.0,
            "{label}: u within the tolerance, {:.3}",
            scaled_error(&left_out, &opts)
        );
        // Counted, the pulse needs several times the intervals.
        assert!(
            counted.n_intervals() >= 3 * alone.n_intervals(),
            "{label}: {} intervals counted, {} without the accumulator",
            counted.n_intervals(),
            alone.n_intervals()
        );
        // The residuals measure what the solver measured.
        let r_left = residuals(&with_pulse(false), &left_out, &opts).expect("residuals");
        let r_counted = residuals(&with_pulse(true), &left_out, &opts).expect("residuals");
        let r_alone = residuals(&AutoDiff::new(Bratu), &alone, &opts).expect("residuals");
        assert!(
            (r_left.max_defect - r_alone.max_defect).abs() <= 1e-6 * r_alone.max_defect,
            "{label}: defect {} left out, {} alone",
            r_left.max_defect,
            r_alone.max_defect
        );
        assert!(
            r_counted.max_defect > 10.0 * r_left.max_defect,
            "{label}: the pulse's defect on u's mesh, {}",
            r_counted.max_defect
        );
    }
}
