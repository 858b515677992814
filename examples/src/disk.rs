//! The rolling disk along a solution: GC path, masses' CM, controls, normal
//! force and friction ratio, and the figures of Section 2.2.

use bvp_core::Solution;
use optimal_control::IndirectProblem;
use rolling_control::disk::{DiskTracking, STATE, TIMES};
use rolling_mechanics::disk::DiskState;

use crate::output::OutDir;
use crate::pipeline::RunError;
use crate::plots::{line_chart, Series};
use crate::report::{Characterized, Merit};
use crate::trajectory::{Trajectory, SAMPLES};

/// Samples the solution `sol` of `tpbvp` at its μ.
pub fn trajectory(
    tpbvp: &IndirectProblem<DiskTracking>,
    sol: &Solution,
) -> Result<Trajectory, RunError> {
    let problem = tpbvp.problem();
    let disk = problem.disk();
    let mu = sol.lambda;
    let (_, scale) = problem.weights(mu);
    let (a, b) = TIMES;
    let mut tr = Trajectory::default();
    let mut y = vec![0.0; 2 * STATE];
    for k in 0..=SAMPLES {
        let s = k as f64 / SAMPLES as f64;
        let t = a + (b - a) * s;
        sol.eval_into(s, &mut y);
        let (x, lambda) = y.split_at(STATE);
        let u = tpbvp.control(t, x, lambda, mu)?;
        let state = DiskState::<f64, 4> {
            theta: std::array::from_fn(|i| x[i]),
            theta_dot: std::array::from_fn(|i| x[4 + i]),
            phi: x[8],
            phi_dot: x[9],
        };
        let uu: [f64; 4] = std::array::from_fn(|i| u[i]);
        let n = disk.normal_force(&state, &uu, [0.0, 0.0]);
        let f = disk.friction(&state, &uu, [0.0, 0.0]);
        let cm = disk.system_cm(&state.theta);
        tr.t.push(t);
        tr.gc
            .push([problem.gc_position(x[8]), problem.desired_path(t, scale)]);
        tr.cm.push(cm);
        tr.controls.push(u);
        tr.normal.push(n);
        tr.friction_ratio.push(f.abs() / n);
    }
    Ok(tr)
}

/// ∫ₐᵇ (z − z_d)² dt by Simpson's rule on the samples.
pub fn tracking_error(tr: &Trajectory) -> f64 {
    let h = tr.t[1] - tr.t[0];
    let f: Vec<f64> = tr.gc.iter().map(|[z, d]| (z - d) * (z - d)).collect();
    simpson(&f, h)
}

/// Composite Simpson rule on an even number of uniform intervals of width h.
pub fn simpson(f: &[f64], h: f64) -> f64 {
    let n = f.len() - 1;
    let inner: f64 = (1..n)
        .map(|i| f[i] * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    h / 3.0 * (f[0] + f[n] + inner)
}

/// The quantities the paper reports for a solution.
pub fn characterize(
    tpbvp: &IndirectProblem<DiskTracking>,
    sol: &Solution,
) -> Result<Characterized, RunError> {
    let extremal = tpbvp.extremal_of(sol)?;
    let tr = trajectory(tpbvp, sol)?;
    let (alpha, _) = tpbvp.problem().weights(sol.lambda);
    Ok(Characterized {
        weight: alpha,
        mu: sol.lambda,
        cost: extremal.cost(),
        cost_with_c: extremal.cost_with_constant(50.0),
        mu_s_min: tr.max_friction_ratio(),
        normal_min: tr.min_normal_force(),
        merit: Merit::Tracking {
            tracking_error: tracking_error(&tr),
        },
        hamiltonian_variation: extremal.hamiltonian_variation(),
    })
}

/// Figures 2.2-2.3 for one solution: GC path against z_d, the masses' CM
/// in the body frame, the controls, N and f_s/N; files `<prefix>_*.png`.
pub fn plot_solution(
    out: &OutDir,
    prefix: &str,
    label: &str,
    tr: &Trajectory,
) -> Result<(), RunError> {
    let z: Vec<(f64, f64)> =
        tr.t.iter()
            .zip(&tr.gc)
            .map(|(t, g)| (*t, g[0]))
            .step_by(5)
            .collect();
    let zd: Vec<(f64, f64)> =
        tr.t.iter()
            .zip(&tr.gc)
            .map(|(t, g)| (*t, g[1]))
            .step_by(5)
            .collect();
    out.draw(
        &format!("{prefix}_gc_path.png"),
        |path| -> Result<(), RunError> {
            line_chart(
                path,
                &format!("GC path, {label}"),
                ("t", "z"),
                &[
                    Series {
                        label: "z (GC)",
                        points: &z,
                    },
                    Series {
                        label: "z_d",
                        points: &zd,
                    },
                ],
                &[],
                false,
            )?;
            Ok(())
        },
    )?;
    tr.plot_common(out, prefix, label, &[(0, 2, "E1", "E3")])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simpson_is_exact_for_cubics() {
        let h = 0.1;
        let f: Vec<f64> = (0..=10).map(|i| (i as f64 * h).powi(3)).collect();
        assert!((simpson(&f, h) - 0.25).abs() < 1e-14);
    }
}
