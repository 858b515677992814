//! Work counters of a solve.

use serde::{Deserialize, Serialize};

/// One pass of the mesh-adaptation loop.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct MeshRecord {
    /// Number of intervals N of the mesh.
    pub intervals: usize,
    /// Newton iterations spent on it.
    pub newton_iterations: usize,
    /// Jacobian evaluations spent on it (1 when the chord iteration converged
    /// on the first Jacobian).
    pub jacobian_evaluations: usize,
    /// Scaled global error estimate by mesh halving (1 = at tolerance);
    /// `None` when this mesh was not verified.
    pub max_error: Option<f64>,
    /// Largest scaled local residual indicator of an interval; `None` when
    /// Newton failed before it could be computed.
    pub max_local_error: Option<f64>,
    /// Whether this mesh met the tolerances.
    pub accepted: bool,
}

/// Counters and timings of one call to the solver.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct SolveStats {
    /// Newton iterations over all meshes.
    pub newton_iterations: usize,
    /// Evaluations of the full Jacobian (F and G derivatives at every point).
    pub jacobian_evaluations: usize,
    /// Numeric factorizations of the Newton matrix.
    pub factorizations: usize,
    /// Evaluations of the discrete residual.
    pub residual_evaluations: usize,
    /// Every mesh tried, in order.
    pub mesh_history: Vec<MeshRecord>,
    /// Wall time of the call, seconds.
    pub seconds: f64,
}

impl SolveStats {
    /// Adds the counters of another solve (the continuation layer sums the
    /// work of its sub-solves).
    pub fn accumulate(&mut self, other: &SolveStats) {
        self.newton_iterations += other.newton_iterations;
        self.jacobian_evaluations += other.jacobian_evaluations;
        self.factorizations += other.factorizations;
        self.residual_evaluations += other.residual_evaluations;
        self.seconds += other.seconds;
    }
}
