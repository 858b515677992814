//! Steplength control: reduction (C.26) on failure, increase (C.27) after
//! fast convergence, within [min, max].

use serde::{Deserialize, Serialize};

/// An adaptive steplength in [min, max].
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct StepControl {
    /// Current steplength.
    pub step: f64,
    /// Smallest steplength; below it the controller gives up.
    pub min: f64,
    /// Largest steplength.
    pub max: f64,
    /// Reduction factor on failure (σ_r).
    pub reduce: f64,
    /// Increase factor after fast convergence (σ_i).
    pub increase: f64,
}

impl StepControl {
    /// Reduction (C.26): step ← σ_r·step. Returns false when the step fell
    /// below the minimum.
    pub fn reduce(&mut self) -> bool {
        self.step *= self.reduce;
        self.step >= self.min
    }

    /// Increase (C.27): step ← min(σ_i·step, max).
    pub fn increase(&mut self) {
        self.step = (self.increase * self.step).min(self.max);
    }
}

/// The work one step may spend before it is shortened: a failing step
/// otherwise refines its meshes up to the solver's limit (50 000 intervals
/// by default) before giving up.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct WorkBudget {
    /// Largest mesh of a solve, as a multiple of the intervals of the point
    /// the step starts from (the sweep's end-point verification, which
    /// halves a mesh accepted by the residual indicators, may use this
    /// factor squared). Default 4: the meshes of the paper runs grow by at
    /// most 3× from one point to the next.
    pub mesh_growth: f64,
    /// The mesh cap is never below this many intervals. Default 200.
    pub min_intervals: usize,
    /// Largest number of BVP solves in one step of Algorithm 1 (Newton
    /// corrections, polishes and tangents over all its steplength
    /// reductions); reaching it stops the run. Default 100.
    pub max_solves: usize,
}

impl Default for WorkBudget {
    fn default() -> Self {
        Self {
            mesh_growth: 4.0,
            min_intervals: 200,
            max_solves: 100,
        }
    }
}
