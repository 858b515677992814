//! Checkpoints: the full state of a run after each accepted point, written
//! atomically (temporary file, then rename), so that a resumed run produces
//! the same following points as an uninterrupted one.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::branch::Branch;
use crate::continuity::ContinuityOptions;
use crate::error::ContinuationError;
use crate::inner_product::Tangent;
use crate::pac::PacOptions;
use crate::step_control::WorkBudget;
use crate::sweep_pac::SweepPacOptions;

/// The algorithm's state between steps.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum State {
    /// Algorithm 1.
    Pac {
        /// Its options.
        options: PacOptions,
        /// Current steplength σ.
        sigma: f64,
        /// Oriented unit tangent at the last point.
        tangent: Tangent,
    },
    /// Algorithm 2.
    Sweep {
        /// Its options.
        options: SweepPacOptions,
        /// Last accepted sub-step Δσ.
        substep: f64,
        /// Oriented unit tangent at the last point.
        tangent: Tangent,
    },
}

/// A checkpoint file's content.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Format version (1).
    pub version: u32,
    /// Solver options of the run.
    pub solver: bvp_core::SolverOptions,
    /// User points to locate.
    pub user_points: Vec<f64>,
    /// Whether folds are located.
    pub locate_folds: bool,
    /// The continuity checks.
    #[serde(default)]
    pub continuity: ContinuityOptions,
    /// The work budget per step.
    #[serde(default)]
    pub budget: WorkBudget,
    /// Algorithm state.
    pub state: State,
    /// The branch so far.
    pub branch: Branch,
}

fn err(path: &Path, message: String) -> ContinuationError {
    ContinuationError::Checkpoint {
        path: path.display().to_string(),
        message,
    }
}

impl Checkpoint {
    /// Writes the checkpoint atomically: a reader never sees a partial file.
    pub fn write(&self, path: &Path) -> Result<(), ContinuationError> {
        let text = serde_json::to_string(self).map_err(|e| err(path, e.to_string()))?;
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        let tmp = std::path::PathBuf::from(tmp);
        std::fs::write(&tmp, text).map_err(|e| err(&tmp, e.to_string()))?;
        std::fs::rename(&tmp, path).map_err(|e| err(path, e.to_string()))
    }

    /// Reads a checkpoint.
    pub fn read(path: &Path) -> Result<Self, ContinuationError> {
        let text = std::fs::read_to_string(path).map_err(|e| err(path, e.to_string()))?;
        let cp: Checkpoint = serde_json::from_str(&text).map_err(|e| err(path, e.to_string()))?;
        if cp.version != 1 {
            return Err(err(path, format!("unsupported version {}", cp.version)));
        }
        Ok(cp)
    }
}
