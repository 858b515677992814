//! What every scenario writes: the summary of a branch, the start and end
//! solutions as JSON, and the branch figures (μ, weight, J, σ, merit
//! against the solution index).

use bvp_core::Solution;
use continuation::Branch;
use optimal_control::{IndirectProblem, OptimalControlProblem};

use crate::output::{OutDir, OutputError};
use crate::pipeline::RunError;
use crate::plots::{line_chart, Series};
use crate::report::{Characterized, Merit, SpecialPoint, Step, Summary};

/// How a scenario characterizes its solutions.
pub struct Characterizer<'a> {
    /// The quantities the paper reports for one solution.
    pub characterize: &'a dyn Fn(&Solution) -> Result<Characterized, RunError>,
    /// The continued weight (α, h or γ) at μ.
    pub weight: &'a dyn Fn(f64) -> f64,
}

/// How a continuation ended: its wall time, why it stopped (and whether
/// early), whether its continuity checks were on, and the checkpoint it
/// was resumed from.
pub struct Outcome {
    /// Wall time, s.
    pub seconds: f64,
    /// Why it stopped early, if it did.
    pub failure: Option<String>,
    /// Why it stopped.
    pub stop: String,
    /// Whether the continuity checks were on.
    pub checked: bool,
    /// The checkpoint it was resumed from, if it was.
    pub resumed_from: Option<String>,
}

/// The summary of `branch`, which continued from `first`.
pub fn summarize(
    scenario: &str,
    ch: &Characterizer<'_>,
    branch: &Branch,
    first: &Solution,
    start_seconds: f64,
    outcome: Outcome,
) -> Result<Summary, RunError> {
    let mut steps = Vec::new();
    let rails: Vec<usize> = branch
        .monitor_names
        .iter()
        .enumerate()
        .filter(|(_, name)| name.starts_with("theta_"))
        .map(|(k, _)| k)
        .collect();
    for p in &branch.points {
        let c = (ch.characterize)(&p.solution)?;
        steps.push(Step {
            j: p.index,
            mu: p.lambda,
            weight: c.weight,
            cost: c.cost,
            cost_with_c: c.cost_with_c,
            merit: c.merit,
            sigma: p.sigma,
            tau: p.tau,
            mesh_nodes: p.solution.function.mesh.len(),
            newton_iterations: p.newton_iterations,
            seconds: p.seconds,
            rail_angles_end: rails.iter().map(|&k| p.monitors[k]).collect(),
            continuity: p.diagnostics.clone(),
        });
    }
    let special = |p: &continuation::BranchPoint| SpecialPoint {
        j: p.index,
        mu: p.lambda,
        weight: (ch.weight)(p.lambda),
    };
    let turning_points = branch.folds().map(special).collect();
    let branch_points = branch.bifurcations().map(special).collect();
    let located = branch
        .lambda_points()
        .map(|p| (ch.characterize)(&p.solution))
        .collect::<Result<_, _>>()?;
    let start = (ch.characterize)(first)?;
    let end = match branch.points.last() {
        Some(p) => (ch.characterize)(&p.solution)?,
        None => start.clone(),
    };
    Ok(Summary {
        scenario: scenario.to_string(),
        steps,
        turning_points,
        branch_points,
        located,
        start,
        end,
        start_seconds,
        continuation_seconds: outcome.seconds,
        failure: outcome.failure,
        stop: outcome.stop,
        resumed_from: outcome.resumed_from,
        continuity_checks: outcome.checked,
        work: bvp_core::work_totals(),
    })
}

/// Writes `<name>_solution.json` (time, state, costate, control at the
/// nodes, multipliers, J) for each named solution, atomically.
pub fn write_solutions<P: OptimalControlProblem>(
    out: &OutDir,
    problem: &IndirectProblem<P>,
    solutions: &[(&str, &Solution)],
) -> Result<(), RunError> {
    for (name, sol) in solutions {
        let file = format!("{name}_solution.json");
        let extremal = problem.extremal_of(sol)?;
        let json = serde_json::to_string(&extremal).map_err(|e| OutputError::Encode {
            path: out.path(&file).display().to_string(),
            message: e.to_string(),
        })?;
        out.write(&file, json.as_bytes())?;
    }
    Ok(())
}

/// Writes `branch.json`, atomically.
pub fn write_branch(out: &OutDir, branch: &Branch) -> Result<(), RunError> {
    out.write_with("branch.json", |path| branch.write_json(path))?;
    Ok(())
}

/// μ, the weight, J, σ and the merit against the solution index
/// (Figures 2.4, 2.5, 3.4, 3.7); `weight_name` labels the weight axis.
pub fn plot_branch(out: &OutDir, summary: &Summary, weight_name: &str) -> Result<(), RunError> {
    let by_step = |f: &dyn Fn(&Step) -> f64| -> Vec<(f64, f64)> {
        summary.steps.iter().map(|s| (s.j as f64, f(s))).collect()
    };
    let mut figures = vec![
        (
            "branch_mu.png",
            "Continuation parameter μ".to_string(),
            "μ".to_string(),
            by_step(&|s| s.mu),
        ),
        (
            "branch_weight.png",
            format!("Weight {weight_name}"),
            weight_name.to_string(),
            by_step(&|s| s.weight),
        ),
        (
            "branch_cost.png",
            "Performance index J + C·T".to_string(),
            "J + 50 T".to_string(),
            by_step(&|s| s.cost_with_c),
        ),
        (
            "branch_sigma.png",
            "Tangent steplength σ".to_string(),
            "σ".to_string(),
            by_step(&|s| s.sigma),
        ),
    ];
    if let Some(first) = summary.steps.first() {
        match &first.merit {
            Merit::Tracking { .. } => figures.push((
                "branch_tracking_error.png",
                "GC tracking error ∫(z − z_d)² dt".to_string(),
                "error".to_string(),
                by_step(&|s| match &s.merit {
                    Merit::Tracking { tracking_error } => *tracking_error,
                    Merit::Clearance { .. } => f64::NAN,
                }),
            )),
            Merit::Clearance { .. } => figures.push((
                "branch_clearance.png",
                "Clearance min |z − v_j| − ρ_j (worst obstacle)".to_string(),
                "clearance".to_string(),
                by_step(&|s| match &s.merit {
                    Merit::Clearance { clearance } => {
                        clearance.iter().copied().fold(f64::INFINITY, f64::min)
                    }
                    Merit::Tracking { .. } => f64::NAN,
                }),
            )),
        }
    }
    for (file, title, label, values) in figures {
        out.draw(file, |path| -> Result<(), RunError> {
            line_chart(
                path,
                &title,
                ("solution", &label),
                &[Series {
                    label: &label,
                    points: &values,
                }],
                &[],
                false,
            )?;
            Ok(())
        })?;
    }
    Ok(())
}

/// Formats a value for the comparison table.
pub fn fmt(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        format!("{v:.4e}")
    } else {
        format!("{v:.5}")
    }
}
