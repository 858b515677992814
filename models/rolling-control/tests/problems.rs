//! The disk and ball TPBVPs: exact Jacobians, and the rest solution at zero
//! displacement.

use bvp_core::{check_jacobians, uniform_mesh, BvpFunctions, CheckPoint, Scheme, SolverOptions};
use optimal_control::IndirectProblem;
use rolling_control::{BallHomotopy, BallObstacles, DiskHomotopy, DiskTracking, Obstacle};

fn points(n: usize, np: usize, lambda: f64) -> Vec<CheckPoint> {
    (0..3)
        .map(|k| {
            let t = 0.2 + 0.3 * k as f64;
            let wave = |i: usize, w: f64| 0.3 * (w * t + 0.7 * i as f64).sin();
            CheckPoint {
                s: t,
                y: (0..n).map(|i| wave(i, 1.0)).collect(),
                ya: (0..n).map(|i| wave(i, 2.0)).collect(),
                yb: (0..n).map(|i| wave(i, 3.0)).collect(),
                params: (0..np).map(|i| wave(i, 5.0)).collect(),
                lambda,
            }
        })
        .collect()
}

/// The ball of Section 3.1 with sigmoid obstacles under `homotopy`.
fn sigmoid_ball(homotopy: BallHomotopy) -> BallObstacles {
    BallObstacles::section_3_1(Obstacle::Sigmoid, homotopy).unwrap_or_else(|e| panic!("{e}"))
}

fn assert_jacobians<P: optimal_control::OptimalControlProblem>(problem: P, lambda: f64) {
    let tpbvp = match IndirectProblem::new(problem) {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    };
    let dims = tpbvp.dims();
    let report = match check_jacobians(&tpbvp, &points(dims.n, dims.n_params, lambda)) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert!(report.max_error < 1e-6, "{report}");
}

#[test]
fn disk_jacobians_are_exact() {
    let disk = |h| DiskTracking::section_2_1(h).unwrap_or_else(|e| panic!("{e}"));
    assert_jacobians(disk(DiskHomotopy::Displacement { alpha: 0.1 }), 0.4);
    assert_jacobians(disk(DiskHomotopy::PathWeight), 0.93);
}

/// G at λ = 0 of the guess with node values `y` vanishes to rounding.
fn assert_boundary_residual_vanishes<P: BvpFunctions>(tpbvp: &P, y: &[f64], params: &[f64]) {
    let dims = tpbvp.dims();
    let mut residual = vec![0.0; dims.n_bc()];
    tpbvp
        .bc(
            &y[..dims.n],
            &y[y.len() - dims.n..],
            params,
            0.0,
            &mut residual,
        )
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(residual.iter().all(|r| r.abs() < 1e-15), "{residual:?}");
}

#[test]
fn ball_jacobians_are_exact() {
    let ball = |o, h| BallObstacles::section_3_1(o, h).unwrap_or_else(|e| panic!("{e}"));
    assert_jacobians(
        ball(
            Obstacle::Sigmoid,
            BallHomotopy::Displacement {
                gamma: 10.0,
                height: 0.0,
                gravity: 1.0,
            },
        ),
        0.4,
    );
    assert_jacobians(
        ball(
            Obstacle::Sigmoid,
            BallHomotopy::Gravity {
                gamma: 10.0,
                height: 0.0,
            },
        ),
        0.6,
    );
    assert_jacobians(
        ball(
            Obstacle::Sigmoid,
            BallHomotopy::HangingDisplacement {
                gamma: 10.0,
                height: 0.0,
            },
        ),
        0.5,
    );
    assert_jacobians(
        ball(
            Obstacle::Sigmoid,
            BallHomotopy::InitialRails {
                gamma: 10.0,
                height: 0.0,
            },
        ),
        0.3,
    );
    assert_jacobians(
        ball(
            Obstacle::Sigmoid,
            BallHomotopy::SpinAssistedDisplacement {
                gamma: 10.0,
                height: 0.0,
            },
        ),
        0.7,
    );
    assert_jacobians(
        ball(
            Obstacle::Sigmoid,
            BallHomotopy::SpinRemoval {
                gamma: 10.0,
                height: 0.0,
            },
        ),
        0.8,
    );
    assert_jacobians(
        ball(Obstacle::Sigmoid, BallHomotopy::Heights { gamma: 10.0 }),
        0.94,
    );
    assert_jacobians(
        ball(
            Obstacle::Relu4,
            BallHomotopy::ControlWeights { height: 7.846e8 },
        ),
        0.9,
    );
}

/// At zero displacement the disk at rest with zero costates and
/// multipliers solves the TPBVP exactly.
#[test]
fn disk_rest_solution_at_zero_displacement() {
    let tpbvp = IndirectProblem::new(
        DiskTracking::section_2_1(DiskHomotopy::Displacement { alpha: 0.1 })
            .unwrap_or_else(|e| panic!("{e}")),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let rest = |_t: f64, x: &mut [f64]| {
        x.fill(0.0);
        x[..4].fill(-std::f64::consts::FRAC_PI_2);
    };
    let guess = tpbvp
        .guess_from_states(&uniform_mesh(0.0, 1.0, 20), &rest)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_boundary_residual_vanishes(&tpbvp, &guess.y, &guess.params);
    let sol = bvp_core::solve(
        &tpbvp,
        0.0,
        guess.to_initial_guess(),
        &SolverOptions::with_tolerance(Scheme::Order4, 1e-8),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let max_costate = sol
        .function
        .y
        .chunks_exact(20)
        .flat_map(|y| y[10..].iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(max_costate < 1e-12, "{max_costate}");
    let extremal = tpbvp.extremal_of(&sol).unwrap_or_else(|e| panic!("{e}"));
    assert!(extremal.cost().abs() < 1e-20);
}

/// At zero displacement the ball at rest on the balanced θ_a* with zero
/// costates and multipliers solves the TPBVP exactly; θ_a* differs from
/// Table 3.4's four-digit θ_a by less than 1e-4.
#[test]
fn ball_rest_solution_at_zero_displacement() {
    let problem = sigmoid_ball(BallHomotopy::Displacement {
        gamma: 10.0,
        height: 0.0,
        gravity: 1.0,
    });
    let balanced = problem.balanced_theta_a();
    let paper = rolling_mechanics::ball::SECTION_3_1_THETA_A;
    assert!(
        balanced
            .iter()
            .zip(&paper)
            .all(|(b, p)| (b - p).abs() < 1e-4),
        "{balanced:?}"
    );
    let cm = problem.ball().system_cm(&balanced);
    assert!(cm[0].abs() < 1e-16 && cm[1].abs() < 1e-16, "{cm:?}");
    let tpbvp = IndirectProblem::new(problem).unwrap_or_else(|e| panic!("{e}"));
    let rest = |_t: f64, x: &mut [f64]| {
        x.fill(0.0);
        x[..3].copy_from_slice(&balanced);
        x[6] = 1.0;
    };
    let guess = tpbvp
        .guess_from_states(&uniform_mesh(0.0, 1.0, 20), &rest)
        .unwrap_or_else(|e| panic!("{e}"));
    let sol = bvp_core::solve(
        &tpbvp,
        0.0,
        guess.to_initial_guess(),
        &SolverOptions::with_tolerance(Scheme::Order6, 1e-8),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let max_costate = sol
        .function
        .y
        .chunks_exact(30)
        .flat_map(|y| y[15..].iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(max_costate < 1e-10, "{max_costate}");
    let extremal = tpbvp.extremal_of(&sol).unwrap_or_else(|e| panic!("{e}"));
    assert!(extremal.cost().abs() < 1e-20, "J = {}", extremal.cost());
}

/// The hanging configuration puts the system CM exactly below the GC, and
/// the ball at rest there with zero costates and multipliers solves the
/// hanging displacement TPBVP at zero displacement; at μ = 1 of the
/// initial-rails homotopy θ_a is Table 3.4's.
#[test]
fn ball_hanging_rest_solution() {
    let problem = sigmoid_ball(BallHomotopy::HangingDisplacement {
        gamma: 10.0,
        height: 0.0,
    });
    let hanging = problem.hanging_theta_a();
    let cm = problem.ball().system_cm(&hanging);
    assert!(cm[0].abs() < 1e-15 && cm[1].abs() < 1e-15, "{cm:?}");
    assert!(cm[2] < -0.05, "the CM must hang below the GC: {cm:?}");
    let rails = sigmoid_ball(BallHomotopy::InitialRails {
        gamma: 10.0,
        height: 0.0,
    });
    assert_eq!(rails.theta_a(0.0), hanging);
    let paper = rolling_mechanics::ball::SECTION_3_1_THETA_A;
    let end = rails.theta_a(1.0);
    assert!(
        end.iter().zip(&paper).all(|(e, p)| (e - p).abs() < 1e-15),
        "{end:?}"
    );
    let tpbvp = IndirectProblem::new(problem).unwrap_or_else(|e| panic!("{e}"));
    let rest = |_t: f64, x: &mut [f64]| {
        x.fill(0.0);
        x[..3].copy_from_slice(&hanging);
        x[6] = 1.0;
    };
    let guess = tpbvp
        .guess_from_states(&uniform_mesh(0.0, 1.0, 20), &rest)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_boundary_residual_vanishes(&tpbvp, &guess.y, &guess.params);
    let mut f = vec![0.0; 30];
    for s in [0.0, 0.3, 1.0] {
        tpbvp
            .ode(s, &guess.y[..30], &guess.params, 0.0, &mut f)
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(f.iter().all(|v| v.abs() < 1e-14), "{f:?}");
    }
}

/// The costates of the line of solutions through the ball's rest solution:
/// λ_Ω = c·b with A⁻¹b = Γ (A the mass matrix of (1.3)) and λ_θ̇ chosen so
/// that π(x, λ) = 0 (3.26). Along it the vertical angular momentum about
/// the contact point is the only thing the costates weigh, and at rest
/// nothing can change it.
fn spin_costate(ball: &rolling_mechanics::Ball<3>, theta: [f64; 3], c: f64) -> [f64; 6] {
    use rolling_mechanics::vec3;
    use rolling_mechanics::{BallState, Rail};
    let x = BallState {
        theta,
        theta_dot: [0.0; 3],
        q: [1.0, 0.0, 0.0, 0.0],
        omega: [0.0; 3],
        z: [0.0; 2],
    };
    // torque_sensitivity is λ_Ω ↦ −Λ A⁻¹ λ_Ω with Λ = 1 here: its rows give A⁻¹.
    let columns: [[f64; 3]; 3] = std::array::from_fn(|k| {
        let mut e = [0.0; 3];
        e[k] = 1.0;
        ball.torque_sensitivity(&x, e)
    });
    let minus_a_inv: [[f64; 3]; 3] =
        std::array::from_fn(|i| std::array::from_fn(|k| columns[k][i]));
    let b = vec3::solve(minus_a_inv, [0.0, 0.0, -c]);
    let w = [0.0, 0.0, c];
    let mut costate = [0.0; 6];
    for i in 0..3 {
        let p = ball.rails()[i].point(theta[i]);
        let s = vec3::add([0.0, 0.0, ball.radius()], p.zeta);
        costate[i] = -vec3::dot(w, vec3::scale(vec3::cross(s, p.dzeta), ball.masses()[i]));
    }
    costate[3..].copy_from_slice(&b);
    costate
}

/// With the costates and multipliers on that line, the rest state solves the
/// paper's TPBVP at zero displacement for every c: the rest solution is a
/// singular point, which is why no start from rest reaches the paper's
/// problem. With the vertical torque of the spin-assisted start the line is
/// no solution: the torque answers λ_Ω and spins the ball.
#[test]
fn ball_rest_solution_is_singular_without_the_spin_torque() {
    let paper = sigmoid_ball(BallHomotopy::Displacement {
        gamma: 10.0,
        height: 0.0,
        gravity: 1.0,
    });
    let spun = sigmoid_ball(BallHomotopy::SpinAssistedDisplacement {
        gamma: 10.0,
        height: 0.0,
    });
    let theta = paper.balanced_theta_a();
    assert_eq!(spun.theta_a(0.0), theta);
    let ball = paper.ball().clone();
    let line_point = |c: f64| {
        let costate = spin_costate(&ball, theta, c);
        let mut y = vec![0.0; 30];
        y[..3].copy_from_slice(&theta);
        y[6] = 1.0;
        y[18..21].copy_from_slice(&costate[..3]);
        y[25..28].copy_from_slice(&costate[3..]);
        // ξ = −λ(a) (σ_x = 1) and ν pairs λ_θ̇(b), λ_Ω(b) with their rows of ψ.
        let mut params = vec![0.0; 25];
        for k in 0..15 {
            params[k] = -y[15 + k];
        }
        params[17..20].copy_from_slice(&costate[..3]);
        params[20..23].copy_from_slice(&costate[3..]);
        (y, params)
    };
    let paper = IndirectProblem::new(paper).unwrap_or_else(|e| panic!("{e}"));
    let spun = IndirectProblem::new(spun).unwrap_or_else(|e| panic!("{e}"));
    let mut f = vec![0.0; 30];
    let mut g = vec![0.0; 55];
    let max = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for c in [1.0, 30.0] {
        let (y, params) = line_point(c);
        paper
            .bc(&y, &y, &params, 0.0, &mut g)
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(max(&g) < 1e-13 * c, "G = {g:?}");
        for s in [0.0, 0.4, 1.0] {
            paper
                .ode(s, &y, &params, 0.0, &mut f)
                .unwrap_or_else(|e| panic!("{e}"));
            assert!(max(&f) < 1e-12 * c, "F = {f:?}");
            spun.ode(s, &y, &params, 0.0, &mut f)
                .unwrap_or_else(|e| panic!("{e}"));
            assert!(max(&f) > 1e-3 * c, "the torque must respond: F = {f:?}");
        }
    }
}
