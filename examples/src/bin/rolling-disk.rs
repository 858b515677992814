use bvp_core::{uniform_mesh, Scheme, SolverOptions};
use continuation::{Continuation, Direction, SweepPacOptions};
use optimal_control::IndirectProblem;
use rolling_control::disk::{mu_of_alpha, DiskHomotopy, DiskTracking};

fn main() {
    let opts = SolverOptions::with_tolerance(Scheme::Lobatto4, 1e-8);
    let start_problem = IndirectProblem::new(
        DiskTracking::section_2_1(DiskHomotopy::Displacement { alpha: 0.1 }).unwrap(),
    )
    .unwrap();
    let rest = |_t: f64, x: &mut [f64]| {
        x.fill(0.0);
        x[..4].fill(-std::f64::consts::FRAC_PI_2);
    };
    let guess = start_problem
        .guess_from_states(&uniform_mesh(0.0, 1.0, 40), &rest)
        .unwrap();
    let rest_sol = bvp_core::solve(&start_problem, 0.0, guess.to_initial_guess(), &opts).unwrap();
    eprintln!("rest: N = {}", rest_sol.n_intervals());
    let t0 = std::time::Instant::now();
    let cont = Continuation::new(&start_problem, opts.clone()).user_points(vec![1.0]);
    let mut o = SweepPacOptions::new(vec![2.0; 40]);
    o.direction = Direction::IncreasingLambda;
    o.lambda_bounds = Some([-0.5, 1.0]);
    let branch = match cont.sweep_pac(&rest_sol, &o) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("{e}");
            e.into_branch().unwrap()
        }
    };
    eprintln!(
        "homotopy took {:.1}s, {} points",
        t0.elapsed().as_secs_f64(),
        branch.points.len()
    );
    let Some(start) = branch.user_points().next() else {
        eprintln!("no κ = 1 point");
        return;
    };
    let e = start_problem.extremal_of(&start.solution).unwrap();
    eprintln!(
        "start: J = {} J_C = {} N = {}",
        e.cost(),
        e.cost_with_constant(50.0),
        start.solution.n_intervals()
    );
    let problem =
        IndirectProblem::new(DiskTracking::section_2_1(DiskHomotopy::PathWeight).unwrap()).unwrap();
    let mut s0 = start.solution.clone();
    s0.lambda = 0.95;
    let cont = Continuation::new(&problem, opts.clone()).user_points(vec![mu_of_alpha(272.0)]);
    let mut o = SweepPacOptions::new(vec![40.0, 40.0, 40.0, 5.0, 1.0, 1.0]);
    o.direction = Direction::DecreasingLambda;
    let t0 = std::time::Instant::now();
    let branch = match cont.sweep_pac(&s0, &o) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("{e}");
            e.into_branch().unwrap()
        }
    };
    eprintln!("paper run took {:.1}s", t0.elapsed().as_secs_f64());
    for p in branch.all_points() {
        let e = problem.extremal_of(&p.solution).unwrap();
        println!(
            "{:?} j={} mu={:.6} alpha={:.3} J={:.5} sigma={:.3} tau={:.3e} N={}",
            p.kind,
            p.index,
            p.lambda,
            rolling_control::disk::alpha_of_mu(p.lambda),
            e.cost(),
            p.sigma,
            p.tau,
            p.mesh_intervals
        );
    }
}
