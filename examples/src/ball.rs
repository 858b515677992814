//! The rolling ball along a solution: GC path past the obstacles, masses'
//! CM, controls, normal force, friction ratio and clearance, and the figures
//! of Sections 3.2 and 3.3.

use bvp_core::Solution;
use optimal_control::IndirectProblem;
use rolling_control::ball::{BallObstacles, OBSTACLES, STATE, TIMES};
use rolling_mechanics::ball::BallState;

use crate::output::OutDir;
use crate::pipeline::RunError;
use crate::plots::{line_chart, Series};
use crate::report::{Characterized, Merit};
use crate::trajectory::{Trajectory, SAMPLES};

/// Samples the solution `sol` of `tpbvp` at its μ.
pub fn trajectory(
    tpbvp: &IndirectProblem<BallObstacles>,
    sol: &Solution,
) -> Result<Trajectory, RunError> {
    let ball = tpbvp.problem().ball();
    let mu = sol.lambda;
    let (a, b) = TIMES;
    let mut tr = Trajectory::default();
    let mut y = vec![0.0; 2 * STATE];
    for k in 0..=SAMPLES {
        let s = k as f64 / SAMPLES as f64;
        let t = a + (b - a) * s;
        sol.eval_into(s, &mut y);
        let (x, lambda) = y.split_at(STATE);
        let u = tpbvp.control(t, x, lambda, mu)?;
        let state = BallState::<f64, 3> {
            theta: std::array::from_fn(|i| x[i]),
            theta_dot: std::array::from_fn(|i| x[3 + i]),
            q: std::array::from_fn(|i| x[6 + i]),
            omega: std::array::from_fn(|i| x[10 + i]),
            z: [x[13], x[14]],
        };
        let uu: [f64; 3] = std::array::from_fn(|i| u[i]);
        tr.t.push(t);
        tr.gc.push(state.z);
        tr.cm.push(ball.system_cm(&state.theta));
        tr.normal.push(ball.normal_force(&state, &uu, [0.0; 3]));
        tr.friction_ratio
            .push(ball.friction_ratio(&state, &uu, [0.0; 3]));
        tr.controls.push(u);
    }
    Ok(tr)
}

/// min over t of |z − v_j| − ρ_j for each obstacle j.
pub fn clearance(tr: &Trajectory) -> Vec<f64> {
    OBSTACLES
        .iter()
        .map(|(v, rho)| {
            tr.gc.iter().fold(f64::INFINITY, |m, z| {
                m.min(((z[0] - v[0]).powi(2) + (z[1] - v[1]).powi(2)).sqrt() - rho)
            })
        })
        .collect()
}

/// The quantities the paper reports for a solution.
pub fn characterize(
    tpbvp: &IndirectProblem<BallObstacles>,
    sol: &Solution,
) -> Result<Characterized, RunError> {
    let extremal = tpbvp.extremal_of(sol)?;
    let tr = trajectory(tpbvp, sol)?;
    let (gamma, height, _) = tpbvp.problem().weights(sol.lambda);
    let weight = match tpbvp.problem().homotopy() {
        rolling_control::BallHomotopy::ControlWeights { .. } => gamma,
        _ => height,
    };
    Ok(Characterized {
        weight,
        mu: sol.lambda,
        cost: extremal.cost(),
        cost_with_c: extremal.cost_with_constant(50.0),
        mu_s_min: tr.max_friction_ratio(),
        normal_min: tr.min_normal_force(),
        merit: Merit::Clearance {
            clearance: clearance(&tr),
        },
        hamiltonian_variation: extremal.hamiltonian_variation(),
    })
}

/// Figures 3.2-3.3 (3.5-3.6) for one solution: the GC path past the
/// obstacles, the masses' CM in the body frame (two views), the controls,
/// N and f_s/N; files `<prefix>_*.png`.
pub fn plot_solution(
    out: &OutDir,
    prefix: &str,
    label: &str,
    tr: &Trajectory,
) -> Result<(), RunError> {
    let path: Vec<(f64, f64)> = tr.gc.iter().map(|z| (z[0], z[1])).step_by(5).collect();
    let circles: Vec<(f64, f64, f64)> = OBSTACLES.iter().map(|(v, r)| (v[0], v[1], *r)).collect();
    out.draw(
        &format!("{prefix}_gc_path.png"),
        |file| -> Result<(), RunError> {
            line_chart(
                file,
                &format!("GC path and obstacles, {label}"),
                ("z1", "z2"),
                &[Series {
                    label: "GC",
                    points: &path,
                }],
                &circles,
                true,
            )?;
            Ok(())
        },
    )?;
    tr.plot_common(
        out,
        prefix,
        label,
        &[(0, 1, "E1", "E2"), (0, 2, "E1", "E3")],
    )
}
