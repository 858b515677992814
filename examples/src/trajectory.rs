//! A robot's solution sampled uniformly in t, and the figures all robots
//! share.

use crate::output::OutDir;
use crate::pipeline::RunError;
use crate::plots::{line_chart, Series};

/// Samples along t for statistics (max f_s/N, min N, integrals) and plots.
pub const SAMPLES: usize = 6000;

/// Plots use every this many samples.
const PLOT_STRIDE: usize = 5;

/// A solution sampled uniformly in t.
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    /// Times.
    pub t: Vec<f64>,
    /// Two planar quantities of the GC: (z, z_d) for the disk, (z₁, z₂)
    /// for the ball.
    pub gc: Vec<[f64; 2]>,
    /// System CM in the body frame translated to the GC (2.12)/(3.12).
    pub cm: Vec<[f64; 3]>,
    /// Controls θ̈(t).
    pub controls: Vec<Vec<f64>>,
    /// Normal force N(t).
    pub normal: Vec<f64>,
    /// Friction ratio |f_s|/N.
    pub friction_ratio: Vec<f64>,
}

impl Trajectory {
    /// The minimum friction coefficient for rolling without slipping,
    /// max over t of f_s/N.
    pub fn max_friction_ratio(&self) -> f64 {
        self.friction_ratio.iter().fold(0.0, |m, v| m.max(*v))
    }

    /// min over t of N (detachment where ≤ 0).
    pub fn min_normal_force(&self) -> f64 {
        self.normal.iter().fold(f64::INFINITY, |m, v| m.min(*v))
    }

    fn series(&self, value: impl Fn(usize) -> f64) -> Vec<(f64, f64)> {
        (0..self.t.len())
            .step_by(PLOT_STRIDE)
            .map(|k| (self.t[k], value(k)))
            .collect()
    }

    /// The masses' CM in the body frame (one figure per pair of axes in
    /// `views`: component indices and labels), the controls, N and f_s/N;
    /// files `<prefix>_*.png`.
    pub fn plot_common(
        &self,
        out: &OutDir,
        prefix: &str,
        label: &str,
        views: &[(usize, usize, &str, &str)],
    ) -> Result<(), RunError> {
        for (a, b, la, lb) in views {
            let cm: Vec<(f64, f64)> = self
                .cm
                .iter()
                .map(|c| (c[*a], c[*b]))
                .step_by(PLOT_STRIDE)
                .collect();
            out.draw(&format!("{prefix}_cm_body_{la}{lb}.png"), |path| {
                line_chart(
                    path,
                    &format!("Masses' CM in the body frame, {label}"),
                    (la, lb),
                    &[Series {
                        label: "CM",
                        points: &cm,
                    }],
                    &[],
                    true,
                )
                .map_err(RunError::from)
            })?;
        }
        let m = self.controls.first().map_or(0, Vec::len);
        let controls: Vec<Vec<(f64, f64)>> = (0..m)
            .map(|i| self.series(|k| self.controls[k][i]))
            .collect();
        let names: Vec<String> = (1..=m).map(|i| format!("u{i}")).collect();
        let series: Vec<Series<'_>> = controls
            .iter()
            .zip(&names)
            .map(|(p, l)| Series {
                label: l,
                points: p,
            })
            .collect();
        out.draw(&format!("{prefix}_controls.png"), |path| {
            line_chart(
                path,
                &format!("Controls θ̈, {label}"),
                ("t", "θ̈"),
                &series,
                &[],
                false,
            )
            .map_err(RunError::from)
        })?;
        let normal = self.series(|k| self.normal[k]);
        out.draw(&format!("{prefix}_normal_force.png"), |path| {
            line_chart(
                path,
                &format!("Normal force, {label}"),
                ("t", "N"),
                &[Series {
                    label: "N",
                    points: &normal,
                }],
                &[],
                false,
            )
            .map_err(RunError::from)
        })?;
        let ratio = self.series(|k| self.friction_ratio[k]);
        out.draw(&format!("{prefix}_friction_ratio.png"), |path| {
            line_chart(
                path,
                &format!(
                    "Friction ratio f_s/N (max {:.4}), {label}",
                    self.max_friction_ratio()
                ),
                ("t", "f_s/N"),
                &[Series {
                    label: "f_s/N",
                    points: &ratio,
                }],
                &[],
                false,
            )
            .map_err(RunError::from)
        })?;
        Ok(())
    }
}
