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
