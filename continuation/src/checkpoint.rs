//! Checkpoints: the full state of a run after each accepted point, generic
//! over the algorithm's state, written atomically
//! ([`crate::write_atomically`]), so that a resumed run produces the same following
//! points as an uninterrupted one.

use std::path::Path;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::branch::Branch;
use crate::continuity::ContinuityOptions;
use crate::error::ContinuationError;
use crate::events::{Event, LocationOptions};
use crate::files::write_atomically;
use crate::step_control::WorkBudget;

/// The format version written; older files are refused.
pub(crate) const VERSION: u32 = 2;

/// A checkpoint file's content: everything a run was configured with that
/// is data (the problem, monitors and guards are code, and come from the
/// resuming caller), the algorithm's state `S`, and the branch so far.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint<S> {
    /// Format version.
    pub version: u32,
    /// Solver options of the run.
    pub solver: bvp_core::SolverOptions,
    /// The continuity checks.
    pub continuity: ContinuityOptions,
    /// The work budget per step.
    pub budget: WorkBudget,
    /// Event location's tolerances.
    pub location: LocationOptions,
    /// The events located.
    pub events: Vec<Event>,
    /// λ bounds, if any.
    pub lambda_bounds: Option<[f64; 2]>,
    /// The algorithm's state.
    pub state: S,
    /// The branch so far.
    pub branch: Branch,
}

fn err(path: &Path, message: String) -> ContinuationError {
    ContinuationError::Checkpoint {
        path: path.display().to_string(),
        message,
    }
}

impl<S: Serialize + DeserializeOwned> Checkpoint<S> {
    /// Writes the checkpoint atomically: a reader never sees a partial
    /// file, and a branch that would not read back is not written.
    pub fn write(&self, path: &Path) -> Result<(), ContinuationError> {
        self.branch
            .validate()
            .map_err(|e| err(path, format!("branch: {e}")))?;
        let text = serde_json::to_string(self).map_err(|e| err(path, e.to_string()))?;
        write_atomically(path, text.as_bytes()).map_err(|e| err(path, e.to_string()))
    }

    /// Reads a checkpoint.
    pub fn read(path: &Path) -> Result<Self, ContinuationError> {
        let text = std::fs::read_to_string(path).map_err(|e| err(path, e.to_string()))?;
        let cp: Checkpoint<S> =
            serde_json::from_str(&text).map_err(|e| err(path, e.to_string()))?;
        if cp.version != VERSION {
            return Err(err(
                path,
                format!("format version {}, this build reads {VERSION}", cp.version),
            ));
        }
        Ok(cp)
    }
}
