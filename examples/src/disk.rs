//! The rolling disk along a solution: GC path, masses' CM, controls, normal
//! force and friction ratio, and the figures of Section 2.2.

use std::path::Path;

use bvp_core::Solution;
use optimal_control::IndirectProblem;
use rolling_control::disk::{DiskTracking, STATE, TIMES};
use rolling_mechanics::disk::DiskState;

use crate::pipeline::RunError;
use crate::plots::{line_chart, Series};
use crate::report::{Characterized, Merit};

/// Samples along t used for the statistics (max f_s/N, min N, ∫(z − z_d)²).
const SAMPLES: usize = 6000;

/// The disk's trajectory sampled uniformly in t.
pub struct Trajectory {
    /// Times.
    pub t: Vec<f64>,
    /// GC position z(t).
    pub z: Vec<f64>,
    /// Desired path z_d(t).
    pub z_desired: Vec<f64>,
    /// System CM in the body frame translated to the GC, (E₁, E₃).
    pub cm: Vec<(f64, f64)>,
    /// Controls θ̈(t).
    pub controls: Vec<[f64; 4]>,
    /// Normal force N(t).
    pub normal: Vec<f64>,
    /// Friction ratio |f_s|/N.
    pub friction_ratio: Vec<f64>,
}

/// Samples the solution `sol` of `tpbvp` at its μ.
pub fn trajectory(tpbvp: &IndirectProblem<DiskTracking>, sol: &Solution) -> Result<Trajectory, RunError> {
    let problem = tpbvp.problem();
    let disk = problem.disk();
    let mu = sol.lambda;
    let (_, scale) = problem.weights(mu);
    let (a, b) = TIMES;
    let mut tr = Trajectory {
        t: Vec::new(),
        z: Vec::new(),
        z_desired: Vec::new(),
        cm: Vec::new(),
        controls: Vec::new(),
        normal: Vec::new(),
        friction_ratio: Vec::new(),
    };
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
        tr.z.push(problem.gc_position(x[8]));
        tr.z_desired.push(problem.desired_path(t, scale));
        tr.cm.push((cm[0], cm[2]));
        tr.controls.push(uu);
        tr.normal.push(n);
        tr.friction_ratio.push(f.abs() / n);
    }
    Ok(tr)
}

impl Trajectory {
    /// ∫ₐᵇ (z − z_d)² dt by Simpson's rule on the samples.
    pub fn tracking_error(&self) -> f64 {
        let h = self.t[1] - self.t[0];
        let f: Vec<f64> = self.z.iter().zip(&self.z_desired).map(|(z, d)| (z - d) * (z - d)).collect();
        simpson(&f, h)
    }
}

/// Composite Simpson rule on an even number of uniform intervals of width h.
pub fn simpson(f: &[f64], h: f64) -> f64 {
    let n = f.len() - 1;
    let inner: f64 = (1..n).map(|i| f[i] * if i % 2 == 1 { 4.0 } else { 2.0 }).sum();
    h / 3.0 * (f[0] + f[n] + inner)
}

/// The quantities the paper reports for a solution.
pub fn characterize(tpbvp: &IndirectProblem<DiskTracking>, sol: &Solution) -> Result<Characterized, RunError> {
    let extremal = tpbvp.extremal_of(sol)?;
    let tr = trajectory(tpbvp, sol)?;
    let (alpha, _) = tpbvp.problem().weights(sol.lambda);
    Ok(Characterized {
        weight: alpha,
        mu: sol.lambda,
        cost: extremal.cost(),
        cost_with_c: extremal.cost_with_constant(50.0),
        mu_s_min: tr.friction_ratio.iter().fold(0.0, |m, v| m.max(*v)),
        normal_min: tr.normal.iter().fold(f64::INFINITY, |m, v| m.min(*v)),
        merit: Merit::Tracking { tracking_error: tr.tracking_error() },
        hamiltonian_variation: extremal.hamiltonian_variation(),
    })
}

/// Figures 2.2-2.3 for one solution: GC path against z_d, the masses' CM
/// in the body frame, the controls, N and f_s/N; files `<prefix>_*.png`.
pub fn plot_solution(dir: &Path, prefix: &str, label: &str, tr: &Trajectory) -> Result<(), RunError> {
    let pairs = |ys: &[f64]| -> Vec<(f64, f64)> { tr.t.iter().copied().zip(ys.iter().copied()).step_by(5).collect() };
    line_chart(
        &dir.join(format!("{prefix}_gc_path.png")),
        &format!("GC path, {label}"),
        ("t", "z"),
        &[Series { label: "z (GC)", points: &pairs(&tr.z) }, Series { label: "z_d", points: &pairs(&tr.z_desired) }],
        &[],
        false,
    )?;
    let cm: Vec<(f64, f64)> = tr.cm.iter().copied().step_by(5).collect();
    line_chart(
        &dir.join(format!("{prefix}_cm_body.png")),
        &format!("Masses' CM in the body frame, {label}"),
        ("E1", "E3"),
        &[Series { label: "CM", points: &cm }],
        &[],
        true,
    )?;
    let controls: Vec<Vec<(f64, f64)>> = (0..4)
        .map(|i| tr.t.iter().zip(&tr.controls).map(|(t, u)| (*t, u[i])).step_by(5).collect())
        .collect();
    let names = ["u1", "u2", "u3", "u4"];
    let series: Vec<Series<'_>> = controls.iter().zip(names).map(|(p, l)| Series { label: l, points: p }).collect();
    line_chart(&dir.join(format!("{prefix}_controls.png")), &format!("Controls, {label}"), ("t", "θ̈"), &series, &[], false)?;
    line_chart(
        &dir.join(format!("{prefix}_normal_force.png")),
        &format!("Normal force, {label}"),
        ("t", "N"),
        &[Series { label: "N", points: &pairs(&tr.normal) }],
        &[],
        false,
    )?;
    line_chart(
        &dir.join(format!("{prefix}_friction_ratio.png")),
        &format!("Friction ratio f_s/N, {label}"),
        ("t", "f_s/N"),
        &[Series { label: "f_s/N", points: &pairs(&tr.friction_ratio) }],
        &[],
        false,
    )?;
    Ok(())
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
