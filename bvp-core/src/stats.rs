//! Work counters of a solve.

use std::sync::atomic::{AtomicU64, Ordering};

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

/// Work of every [`crate::Solver::solve`] call in this process, failed
/// ones included: what a continuation run costs end to end, its event
/// location and end-point verification counted with its steps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct WorkTotals {
    /// Calls of the solver (each one BVP solve, with all its meshes).
    pub solves: u64,
    /// Newton iterations.
    pub newton_iterations: u64,
    /// Evaluations of the full Jacobian.
    pub jacobian_evaluations: u64,
    /// Numeric factorizations of the Newton matrix.
    pub factorizations: u64,
    /// Evaluations of the discrete residual.
    pub residual_evaluations: u64,
}

impl WorkTotals {
    /// The work done since `earlier` was read.
    pub fn since(&self, earlier: &WorkTotals) -> WorkTotals {
        WorkTotals {
            solves: self.solves - earlier.solves,
            newton_iterations: self.newton_iterations - earlier.newton_iterations,
            jacobian_evaluations: self.jacobian_evaluations - earlier.jacobian_evaluations,
            factorizations: self.factorizations - earlier.factorizations,
            residual_evaluations: self.residual_evaluations - earlier.residual_evaluations,
        }
    }
}

static SOLVES: AtomicU64 = AtomicU64::new(0);
static NEWTON_ITERATIONS: AtomicU64 = AtomicU64::new(0);
static JACOBIAN_EVALUATIONS: AtomicU64 = AtomicU64::new(0);
static FACTORIZATIONS: AtomicU64 = AtomicU64::new(0);
static RESIDUAL_EVALUATIONS: AtomicU64 = AtomicU64::new(0);

/// The process-wide totals so far; take the difference of two readings
/// ([`WorkTotals::since`]) for the work of a stretch of code. Solves on
/// other threads in that stretch are counted too.
pub fn work_totals() -> WorkTotals {
    WorkTotals {
        solves: SOLVES.load(Ordering::Relaxed),
        newton_iterations: NEWTON_ITERATIONS.load(Ordering::Relaxed),
        jacobian_evaluations: JACOBIAN_EVALUATIONS.load(Ordering::Relaxed),
        factorizations: FACTORIZATIONS.load(Ordering::Relaxed),
        residual_evaluations: RESIDUAL_EVALUATIONS.load(Ordering::Relaxed),
    }
}

/// Adds one solve's counters to the process-wide totals.
pub(crate) fn record_work(stats: &SolveStats) {
    let add = |counter: &AtomicU64, v: usize| {
        counter.fetch_add(v as u64, Ordering::Relaxed);
    };
    add(&SOLVES, 1);
    add(&NEWTON_ITERATIONS, stats.newton_iterations);
    add(&JACOBIAN_EVALUATIONS, stats.jacobian_evaluations);
    add(&FACTORIZATIONS, stats.factorizations);
    add(&RESIDUAL_EVALUATIONS, stats.residual_evaluations);
}
