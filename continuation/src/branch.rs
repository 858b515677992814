//! The branch as data: every point with its own solution and mesh, the
//! located special points, JSON and a CSV summary.

use std::fmt::Write as _;
use std::path::Path;

use bvp_core::Solution;
use serde::{Deserialize, Serialize};

/// What a point is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PointKind {
    /// A point computed by the algorithm's step.
    Regular,
    /// A turning point (fold in λ, τ = 0), located between two regular
    /// points (AUTO's LP).
    Fold,
    /// A point at a user-given λ (AUTO's UZ).
    User,
}

/// One point of the branch.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BranchPoint {
    /// Kind of point.
    pub kind: PointKind,
    /// Index of the regular point (in [`Branch::points`]) this point is, or
    /// follows for special points.
    pub index: usize,
    /// λ.
    pub lambda: f64,
    /// Steplength σ of the step that produced it (0 for the first point; for
    /// special points, σ along the step's tangent from the preceding point).
    pub sigma: f64,
    /// τ of the oriented unit tangent at the point (NaN until computed).
    pub tau: f64,
    /// The solution (y, p) on its own mesh; `solution.lambda` = λ.
    pub solution: Solution,
    /// Newton iterations spent on this point (all sub-solves).
    pub newton_iterations: usize,
    /// Sub-steps (sweep) or corrector iterations (Algorithm 1).
    pub substeps: usize,
    /// Mesh intervals of the solution.
    pub mesh_intervals: usize,
    /// Monitor values, in the order of [`Branch::monitor_names`].
    pub monitors: Vec<f64>,
    /// Wall time from the start of the run when the point was accepted, s.
    pub seconds: f64,
}

/// A traced branch.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Branch {
    /// Names of the monitors.
    pub monitor_names: Vec<String>,
    /// The regular points c(1), c(2), … of the algorithm.
    pub points: Vec<BranchPoint>,
    /// Located folds and user points, in the order found.
    pub special: Vec<BranchPoint>,
}

impl Branch {
    /// The folds found.
    pub fn folds(&self) -> impl Iterator<Item = &BranchPoint> {
        self.special.iter().filter(|p| p.kind == PointKind::Fold)
    }

    /// The user points found.
    pub fn user_points(&self) -> impl Iterator<Item = &BranchPoint> {
        self.special.iter().filter(|p| p.kind == PointKind::User)
    }

    /// All points, regular and special, ordered along the branch.
    pub fn all_points(&self) -> Vec<&BranchPoint> {
        let mut all: Vec<&BranchPoint> = self.points.iter().chain(self.special.iter()).collect();
        all.sort_by(|a, b| {
            (a.index, a.kind != PointKind::Regular)
                .cmp(&(b.index, b.kind != PointKind::Regular))
                .then(a.sigma.total_cmp(&b.sigma))
        });
        all
    }

    /// JSON of the whole branch.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string(self)
    }

    /// A branch from JSON.
    pub fn from_json(text: &str) -> Result<Self, serde_json::Error> {
        serde_json::from_str(text)
    }

    /// Writes the JSON to `path`.
    pub fn write_json(&self, path: &Path) -> std::io::Result<()> {
        let text = self.to_json().map_err(std::io::Error::other)?;
        std::fs::write(path, text)
    }

    /// CSV summary, one row per point along the branch: kind, index, λ, σ,
    /// τ, Newton iterations, sub-steps, mesh intervals, seconds, monitors.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "kind,index,lambda,sigma,tau,newton_iterations,substeps,mesh_intervals,seconds",
        );
        for name in &self.monitor_names {
            out.push(',');
            out.push_str(&name.replace([',', '\n'], " "));
        }
        out.push('\n');
        for p in self.all_points() {
            let kind = match p.kind {
                PointKind::Regular => "regular",
                PointKind::Fold => "fold",
                PointKind::User => "user",
            };
            let _ = write!(
                out,
                "{kind},{},{:e},{:e},{:e},{},{},{},{:.6}",
                p.index,
                p.lambda,
                p.sigma,
                p.tau,
                p.newton_iterations,
                p.substeps,
                p.mesh_intervals,
                p.seconds
            );
            for m in &p.monitors {
                let _ = write!(out, ",{m:e}");
            }
            out.push('\n');
        }
        out
    }

    /// Writes the CSV summary to `path`.
    pub fn write_csv(&self, path: &Path) -> std::io::Result<()> {
        std::fs::write(path, self.to_csv())
    }
}
