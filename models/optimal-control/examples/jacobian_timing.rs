//! Times the per-point callbacks of [`IndirectProblem`] on the rolling disk
//! (n = 10, m = 4) and the rolling ball (n = 15, m = 3) of `rolling-control`,
//! each with its closed-form π and with π by Newton's method, at a fixed
//! point near rest with nonzero costates, and one disk solve at zero
//! displacement from a perturbed rest guess.
//!
//! `cargo run --release -p optimal-control --example jacobian_timing [FILE]`
//! prints µs per call; with FILE it also writes every F_y, F_p, F_λ entry
//! there, one per line, so two builds can be compared entry by entry.

use std::fmt::Write as _;
use std::hint::black_box;
use std::time::Instant;

use bvp_core::Scalar;
use bvp_core::{
    uniform_mesh, Block, BvpFunctions, BvpProblem, Dims, OdeJacobian, Scheme, SolverOptions,
};
use optimal_control::{IndirectProblem, OptimalControlProblem, Time};
use rolling_control::{BallHomotopy, BallObstacles, DiskHomotopy, DiskTracking, Obstacle};

/// A problem with its closed-form π hidden, so the layer uses Newton's
/// method (A.11) and (B.15)-(B.18).
struct Newton<P>(P);

impl<P: OptimalControlProblem> OptimalControlProblem for Newton<P> {
    fn n_state(&self) -> usize {
        self.0.n_state()
    }
    fn n_control(&self) -> usize {
        self.0.n_control()
    }
    fn n_initial_conditions(&self) -> usize {
        self.0.n_initial_conditions()
    }
    fn n_final_conditions(&self) -> usize {
        self.0.n_final_conditions()
    }
    fn initial_time(&self) -> Time {
        self.0.initial_time()
    }
    fn final_time(&self) -> Time {
        self.0.final_time()
    }
    fn running_cost<D: Scalar>(&self, t: D, x: &[D], u: &[D], mu: D) -> D {
        self.0.running_cost(t, x, u, mu)
    }
    fn dynamics<D: Scalar>(&self, t: D, x: &[D], u: &[D], mu: D, f: &mut [D]) {
        self.0.dynamics(t, x, u, mu, f);
    }
    fn endpoint_cost<D: Scalar>(&self, a: D, xa: &[D], b: D, xb: &[D], mu: D) -> D {
        self.0.endpoint_cost(a, xa, b, xb, mu)
    }
    fn initial_conditions<D: Scalar>(&self, a: D, xa: &[D], mu: D, sigma: &mut [D]) {
        self.0.initial_conditions(a, xa, mu, sigma);
    }
    fn final_conditions<D: Scalar>(&self, b: D, xb: &[D], mu: D, psi: &mut [D]) {
        self.0.final_conditions(b, xb, mu, psi);
    }
    fn control_guess(&self, t: f64, x: &[f64], lambda: &[f64], mu: f64, u0: &mut [f64]) {
        let mut u = vec![0.0; u0.len()];
        self.0.control_law(t, x, lambda, mu, &mut u);
        for (g, v) in u0.iter_mut().zip(&u) {
            *g = v * 0.9;
        }
    }
}

/// Calls `body` repeatedly for about half a second and returns µs per call.
fn per_call(mut body: impl FnMut()) -> f64 {
    body();
    let start = Instant::now();
    let mut calls = 0u32;
    while start.elapsed().as_secs_f64() < 0.5 {
        for _ in 0..20 {
            body();
        }
        calls += 20;
    }
    start.elapsed().as_secs_f64() * 1e6 / f64::from(calls)
}

fn time_point<P: OptimalControlProblem>(
    name: &str,
    problem: P,
    y: &[f64],
    mu: f64,
    dump: &mut String,
) {
    let tpbvp = IndirectProblem::new(problem).unwrap_or_else(|e| panic!("{e}"));
    let Dims { n, n_params } = tpbvp.dims();
    let p = vec![0.0; n_params];
    let s = 0.3;
    let mut dy = vec![0.0; n * n];
    let mut dp = vec![0.0; n * n_params];
    let mut dl = vec![0.0; n];
    let mut f = vec![0.0; n];
    let jac = per_call(|| {
        tpbvp
            .ode_jacobian(
                s,
                black_box(y),
                &p,
                mu,
                OdeJacobian {
                    dy: Block::new(&mut dy, n, n),
                    dp: Block::new(&mut dp, n, n_params),
                    dlambda: &mut dl,
                },
            )
            .unwrap_or_else(|e| panic!("{e}"));
    });
    let ode = per_call(|| {
        tpbvp
            .ode(s, black_box(y), &p, mu, &mut f)
            .unwrap_or_else(|e| panic!("{e}"));
    });
    println!("{name:12} ode_jacobian {jac:8.1} µs   ode {ode:6.1} µs");
    for i in 0..n {
        for j in 0..n {
            let _ = writeln!(dump, "{name} dy {i} {j} {:e}", dy[j * n + i]);
        }
        for j in 0..n_params {
            let _ = writeln!(dump, "{name} dp {i} {j} {:e}", dp[j * n + i]);
        }
        let _ = writeln!(dump, "{name} dl {i} {:e}", dl[i]);
    }
}

/// y = [x near rest, λ nonzero] for a state of size `n`.
fn point(rest: &[f64]) -> Vec<f64> {
    let n = rest.len();
    (0..2 * n)
        .map(|i| {
            let wiggle = 0.05 * (1.3 * i as f64 + 0.4).sin();
            if i < n {
                rest[i] + wiggle
            } else {
                0.2 * wiggle
            }
        })
        .collect()
}

fn main() {
    let disk =
        || DiskTracking::section_2_1(DiskHomotopy::PathWeight).unwrap_or_else(|e| panic!("{e}"));
    let ball = || {
        BallObstacles::section_3_1(Obstacle::Sigmoid, BallHomotopy::Heights { gamma: 10.0 })
            .unwrap_or_else(|e| panic!("{e}"))
    };
    let mut disk_rest = vec![0.0; 10];
    disk_rest[..4].fill(-std::f64::consts::FRAC_PI_2);
    let theta = ball().balanced_theta_a();
    let mut ball_rest = vec![0.0; 15];
    ball_rest[..3].copy_from_slice(&theta);
    ball_rest[6] = 1.0;
    let (yd, yb) = (point(&disk_rest), point(&ball_rest));
    let mut dump = String::new();
    time_point("disk", disk(), &yd, 0.5, &mut dump);
    time_point("disk-newton", Newton(disk()), &yd, 0.5, &mut dump);
    time_point("ball", ball(), &yb, 0.5, &mut dump);
    time_point("ball-newton", Newton(ball()), &yb, 0.5, &mut dump);

    let tpbvp = IndirectProblem::new(
        DiskTracking::section_2_1(DiskHomotopy::Displacement { alpha: 0.1 })
            .unwrap_or_else(|e| panic!("{e}")),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let rest = |t: f64, x: &mut [f64]| {
        x.copy_from_slice(&disk_rest);
        x[4] = 0.01 * (3.0 * t).sin();
    };
    let guess = tpbvp
        .guess_from_states(&uniform_mesh(0.0, 1.0, 100), &rest)
        .unwrap_or_else(|e| panic!("{e}"));
    let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-8);
    let start = Instant::now();
    let sol = bvp_core::solve(&tpbvp, 0.0, guess.to_initial_guess(), &options)
        .unwrap_or_else(|e| panic!("{e}"));
    println!(
        "disk solve at zero displacement: {:.1} ms, {} intervals",
        start.elapsed().as_secs_f64() * 1e3,
        sol.function.mesh.len() - 1
    );
    if let Some(path) = std::env::args().nth(1) {
        std::fs::write(&path, dump).unwrap_or_else(|e| panic!("{path}: {e}"));
    }
}
