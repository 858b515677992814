//! The run summary (`summary.json`, `steps.csv`) and the comparison table
//! printed to stdout.

use std::fmt::Write as _;

use bvp_core::WorkTotals;
use continuation::StepDiagnostics;
use serde::Serialize;

use crate::output::{OutDir, OutputError};
use crate::say;

/// The figure of merit a scenario tracks besides J: the disk's GC tracking
/// error ∫(z − z_d)² dt, or the ball's clearance min_t |z − v_j| − ρ_j per
/// obstacle.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum Merit {
    /// Disk.
    Tracking {
        /// ∫ₐᵇ (z − z_d)² dt.
        tracking_error: f64,
    },
    /// Ball.
    Clearance {
        /// min over t of |z − v_j| − ρ_j, one entry per obstacle.
        clearance: Vec<f64>,
    },
}

/// One point of the paper's continuation.
#[derive(Clone, Debug, Serialize)]
pub struct Step {
    /// Index on the branch (0 = the start).
    pub j: usize,
    /// Continuation parameter μ.
    pub mu: f64,
    /// α, h or γ at μ.
    pub weight: f64,
    /// J = ∫ L dt.
    #[serde(rename = "J")]
    pub cost: f64,
    /// J + C·T with the paper's C = 50.
    #[serde(rename = "J_with_C")]
    pub cost_with_c: f64,
    /// Tracking error or clearance.
    #[serde(flatten)]
    pub merit: Merit,
    /// Steplength σ that produced the point.
    pub sigma: f64,
    /// τ = dμ/dν of the tangent at the point.
    pub tau: f64,
    /// Mesh nodes of the point's solution.
    pub mesh_nodes: usize,
    /// Newton iterations spent on the point.
    pub newton_iterations: usize,
    /// Wall time since the start of the continuation, s.
    pub seconds: f64,
    /// The masses' final rail angles θ_i(b), whose revolutions tell
    /// neighbouring extremals apart.
    pub rail_angles_end: Vec<f64>,
    /// How the continuation reached the point: distance to the predictor,
    /// turn of the path, rejected sub-steps, the sign of the bordered
    /// Newton determinant, why the sweep ended.
    pub continuity: StepDiagnostics,
}

/// A located special point in μ: a turning point or a branch point.
#[derive(Clone, Debug, Serialize)]
pub struct SpecialPoint {
    /// Index of the regular point after which it lies.
    pub j: usize,
    /// μ there.
    pub mu: f64,
    /// The weight there.
    pub weight: f64,
}

/// A solution characterized for the comparison with the paper.
#[derive(Clone, Debug, Serialize)]
pub struct Characterized {
    /// α, h or γ.
    pub weight: f64,
    /// μ.
    pub mu: f64,
    /// J.
    #[serde(rename = "J")]
    pub cost: f64,
    /// J + C·T.
    #[serde(rename = "J_with_C")]
    pub cost_with_c: f64,
    /// Minimum friction coefficient for rolling without slipping,
    /// max over t of f_s/N.
    pub mu_s_min: f64,
    /// Minimum normal force over t (detachment if ≤ 0).
    #[serde(rename = "N_min")]
    pub normal_min: f64,
    /// Tracking error or clearance.
    #[serde(flatten)]
    pub merit: Merit,
    /// max Ĥ − min Ĥ over the nodes: zero for an extremal of the ball's
    /// autonomous fixed-time problems, up to the discretization error (the
    /// disk's L depends on t through z_d, so its Ĥ varies).
    pub hamiltonian_variation: f64,
}

/// Everything `summary.json` holds.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Branch points of the paper's continuation.
    pub steps: Vec<Step>,
    /// Turning points in μ.
    pub turning_points: Vec<SpecialPoint>,
    /// The simple branch points located on the branch (none on the
    /// paper's branches: det[H_x; tᵀ] keeps its sign).
    pub branch_points: Vec<SpecialPoint>,
    /// Points located at the parameter values the paper reports.
    pub located: Vec<Characterized>,
    /// The start (our replacement of the direct-method solution).
    pub start: Characterized,
    /// The last point.
    pub end: Characterized,
    /// Wall time of the start homotopy, s.
    pub start_seconds: f64,
    /// Wall time of the paper's continuation, s.
    pub continuation_seconds: f64,
    /// Why the continuation stopped early (neither at the end of its
    /// schedule nor at the paper's target), or null when it did not.
    pub failure: Option<String>,
    /// Why the continuation stopped, in every case.
    pub stop: String,
    /// The checkpoint this run resumed from (skipping the start homotopy),
    /// or null.
    pub resumed_from: Option<String>,
    /// Whether the continuity checks were on.
    pub continuity_checks: bool,
    /// Work of every BVP solve of the process up to the summary: start,
    /// continuation, event location and end-point verification (of this
    /// process only, after a resume).
    pub work: WorkTotals,
}

/// The work counters as one line of the run's report.
pub fn work_line(w: &WorkTotals) -> String {
    format!(
        "work: {} BVP solves, {} Newton iterations, {} Jacobian evaluations, {} factorizations, {} residual evaluations",
        w.solves, w.newton_iterations, w.jacobian_evaluations, w.factorizations, w.residual_evaluations
    )
}

impl Summary {
    /// Writes `summary.json` and `steps.csv` into `out`.
    pub fn write(&self, out: &OutDir) -> Result<(), OutputError> {
        let json = serde_json::to_string_pretty(self).map_err(|e| OutputError::Encode {
            path: out.path("summary.json").display().to_string(),
            message: e.to_string(),
        })?;
        out.write("summary.json", json.as_bytes())?;
        let mut csv = String::from(
            "j,mu,weight,J,J_with_C,merit,sigma,tau,mesh_nodes,newton_iterations,seconds,rail_angles_end,distance_ratio,angle_degrees,rejected,determinant_sign,sweep_stop\n",
        );
        for s in &self.steps {
            let merit = match &s.merit {
                Merit::Tracking { tracking_error } => format!("{tracking_error:e}"),
                Merit::Clearance { clearance } => clearance
                    .iter()
                    .map(|c| format!("{c:e}"))
                    .collect::<Vec<_>>()
                    .join(" "),
            };
            let c = &s.continuity;
            let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:e}"));
            let rails = s
                .rail_angles_end
                .iter()
                .map(|a| format!("{a:.6}"))
                .collect::<Vec<_>>()
                .join(" ");
            let _ = writeln!(
                csv,
                "{},{:e},{:e},{:e},{:e},{},{:e},{:e},{},{},{:.3},{},{},{},{},{},{}",
                s.j,
                s.mu,
                s.weight,
                s.cost,
                s.cost_with_c,
                merit,
                s.sigma,
                s.tau,
                s.mesh_nodes,
                s.newton_iterations,
                s.seconds,
                rails,
                opt(c.distance_ratio),
                opt(c.angle_degrees),
                c.rejected,
                c.determinant_sign.map_or(String::new(), |d| d.to_string()),
                c.sweep_stop.map_or(String::new(), |t| format!("{t:?}")),
            );
        }
        out.write("steps.csv", csv.as_bytes())
    }
}

/// One line of the comparison table: a quantity, the paper's value, ours.
pub struct Comparison {
    /// What is compared.
    pub quantity: String,
    /// The paper's reported value, as printed there.
    pub paper: String,
    /// Ours.
    pub ours: String,
}

/// Prints the comparison table to stdout (a closed stdout loses it).
pub fn print_comparison(title: &str, rows: &[Comparison]) {
    let width = rows
        .iter()
        .map(|r| r.quantity.chars().count())
        .max()
        .unwrap_or(8)
        .max(8);
    say(&format!("\n{title}"));
    say(&format!(
        "{:<width$}  {:>14}  {:>14}",
        "quantity", "paper", "this run"
    ));
    for r in rows {
        say(&format!(
            "{:<width$}  {:>14}  {:>14}",
            r.quantity, r.paper, r.ours
        ));
    }
}
