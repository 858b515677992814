//! Solver options with documented defaults.

use serde::{Deserialize, Serialize};

use crate::error::SolveError;
use crate::scheme::Scheme;
use crate::threading::Threading;

/// Options of Newton's method on one mesh.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NewtonOptions {
    /// Maximum iterations on one mesh. Default 40.
    pub max_iterations: usize,
    /// Maximum Jacobian evaluations on one mesh. Default 40.
    pub max_jacobians: usize,
    /// Convergence when the scaled max norm of the correction falls below
    /// this fraction of the error tolerance (corrections are scaled by
    /// atol + rtol·|y|, so 1 is the tolerance). Default 1e-3.
    pub tolerance: f64,
    /// Smallest damping factor before the iteration is declared divergent.
    /// Default 1e-4.
    pub min_damping: f64,
    /// Reuse the Jacobian for the next step when a full step contracted the
    /// correction by at least `reuse_contraction`. Default true.
    pub reuse_jacobian: bool,
    /// Contraction factor θ (in the scaled root-mean-square norm, like the
    /// damping test) below which the Jacobian is kept. Default 0.25.
    pub reuse_contraction: f64,
    /// Consecutive full steps with contraction ≥ 0.9 that count as
    /// stagnation. Default 4.
    pub stagnation_steps: usize,
    /// Consecutive damped steps after which the iteration counts as
    /// divergent: a caller that can start closer (continuation's
    /// sub-steps) stops a crawl this way. Default `usize::MAX` (no limit).
    #[serde(default = "unlimited")]
    pub max_damped_steps: usize,
}

fn unlimited() -> usize {
    usize::MAX
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            max_iterations: 40,
            max_jacobians: 40,
            tolerance: 1e-3,
            min_damping: 1e-4,
            reuse_jacobian: true,
            reuse_contraction: 0.25,
            stagnation_steps: 4,
            max_damped_steps: usize::MAX,
        }
    }
}

/// What the solver holds to the tolerances.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ErrorControl {
    /// The global error, verified: a mesh whose residual indicators predict
    /// success is solved again on its halving, the Richardson estimate
    /// |y_h − y_{h/2}| / (2^p − 1) at every fine node and between them is
    /// the reported error ([`crate::Solution::max_error`]), and the halved
    /// mesh's solution is returned. About twice the work of a residual
    /// control, and a statement about the error itself.
    #[default]
    GlobalError,
    /// The residual alone, as scipy's solve_bvp and bvp4c control it: every
    /// interval's indicator h·RMS(S' − F(s, S)) / (atol + rtol·|y|) at most
    /// 1, and `max_error` is the largest indicator. Cheaper, and pessimistic
    /// by O(1/h) against the true error on smooth problems; for
    /// intermediate solves whose accuracy is not reported (continuation
    /// sub-steps).
    Residual,
    /// Nothing measured: the solution on the given mesh as Newton leaves
    /// it, without the indicators' quadrature pass, and `interval_errors`
    /// and `max_error` NaN. Only with `adapt_mesh: false`, for solves on a
    /// mesh chosen elsewhere whose accuracy nobody reads (continuation's
    /// tangents, which only orient the next step).
    Unmeasured,
}

/// Options of the adaptive solver.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SolverOptions {
    /// Collocation scheme. Default [`Scheme::Order6`], by measurement: on
    /// the standard set it meets the tolerance on fewer nodes than order 4
    /// in every case and is faster in most (docs/solver.md), and it follows
    /// Bratu's and the catenary's folds several times faster at a smaller
    /// fold error (benches/results/continuation.md).
    pub scheme: Scheme,
    /// Relative tolerance on the solution error. Each component's error
    /// (nodes and interpolant) is held below atol + rtol · (the component's
    /// largest magnitude on the mesh interval). Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance on the solution error. Default 1e-9.
    pub atol: f64,
    /// Tolerance on the max norm of the boundary residual G. Default 1e-9.
    pub bc_tol: f64,
    /// Largest number of mesh intervals. Default 50 000.
    pub max_intervals: usize,
    /// Largest number of mesh adaptations in one solve. Default 30.
    pub max_mesh_passes: usize,
    /// After an accepted solve, try once to coarsen the mesh when the error
    /// estimate says that at most half the intervals are needed; the coarser
    /// solution is kept only if it meets the tolerances too. Default true.
    pub coarsen: bool,
    /// Adapt the mesh. When false the solver runs Newton on the initial
    /// mesh only and returns that solution with its error estimates
    /// whether or not they meet the tolerances (for convergence studies and
    /// fixed-mesh use). Default true.
    pub adapt_mesh: bool,
    /// What a solution's accuracy is measured and accepted by. Default
    /// [`ErrorControl::GlobalError`].
    #[serde(default)]
    pub error_control: ErrorControl,
    /// Fraction of the tolerance the mesh selection aims at. Default 0.5.
    pub safety: f64,
    /// Also compute ∂(y, p)/∂λ of the solution
    /// ([`crate::Solution::parameter_derivative`]): one more solve with the
    /// last factorization, for continuation's predictors and continuity
    /// checks. Default false.
    #[serde(default)]
    pub parameter_derivative: bool,
    /// How the passes over the collocation points and mesh intervals use
    /// threads; the solution is the same bit for bit in every mode.
    /// Default [`Threading::Auto`].
    pub threading: Threading,
    /// Newton options.
    pub newton: NewtonOptions,
    /// When Newton fails on a mesh, the solve starts again from the initial
    /// guess on a mesh with every interval of the initial one (or of the
    /// last restart's) halved, at most this many times (COLNEW's strategy):
    /// a coarse initial mesh can have spurious discrete solutions, or put
    /// the guess outside Newton's basin, that a finer one does not.
    /// Continuation runs with none, since its step control is the restart
    /// there. Ignored without mesh adaptation. Default 3.
    #[serde(default = "default_restarts")]
    pub restarts: usize,
}

fn default_restarts() -> usize {
    3
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            scheme: Scheme::Order6,
            rtol: 1e-6,
            atol: 1e-9,
            bc_tol: 1e-9,
            max_intervals: 50_000,
            max_mesh_passes: 30,
            coarsen: true,
            adapt_mesh: true,
            error_control: ErrorControl::GlobalError,
            safety: 0.5,
            parameter_derivative: false,
            threading: Threading::default(),
            newton: NewtonOptions::default(),
            restarts: default_restarts(),
        }
    }
}

impl SolverOptions {
    /// Options with relative tolerance `rtol`, absolute tolerance and
    /// boundary tolerance `1e-3 · rtol`, and the given scheme.
    pub fn with_tolerance(scheme: Scheme, rtol: f64) -> Self {
        Self {
            scheme,
            rtol,
            atol: 1e-3 * rtol,
            bc_tol: 1e-3 * rtol,
            ..Self::default()
        }
    }

    pub(crate) fn validate(&self) -> Result<(), SolveError> {
        let positive = |name: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(SolveError::InvalidOption {
                    name,
                    value,
                    reason: "must be finite and positive",
                })
            }
        };
        positive("rtol", self.rtol)?;
        positive("bc_tol", self.bc_tol)?;
        positive("newton.tolerance", self.newton.tolerance)?;
        if !(self.atol.is_finite() && self.atol >= 0.0) {
            return Err(SolveError::InvalidOption {
                name: "atol",
                value: self.atol,
                reason: "must be finite and non-negative",
            });
        }
        if self.rtol < 1e-14 {
            return Err(SolveError::InvalidOption {
                name: "rtol",
                value: self.rtol,
                reason: "below 1e-14 is beyond double precision",
            });
        }
        let unit = |name: &'static str, value: f64| {
            if value > 0.0 && value < 1.0 {
                Ok(())
            } else {
                Err(SolveError::InvalidOption {
                    name,
                    value,
                    reason: "must lie in (0, 1)",
                })
            }
        };
        unit("safety", self.safety)?;
        unit("newton.min_damping", self.newton.min_damping)?;
        unit("newton.reuse_contraction", self.newton.reuse_contraction)?;
        let at_least_one = |name: &'static str, value: usize| {
            if value >= 1 {
                Ok(())
            } else {
                Err(SolveError::InvalidOption {
                    name,
                    value: value as f64,
                    reason: "must be at least 1",
                })
            }
        };
        at_least_one("max_intervals", self.max_intervals)?;
        at_least_one("max_mesh_passes", self.max_mesh_passes)?;
        at_least_one("newton.max_iterations", self.newton.max_iterations)?;
        at_least_one("newton.max_jacobians", self.newton.max_jacobians)?;
        at_least_one("newton.stagnation_steps", self.newton.stagnation_steps)?;
        if self.error_control == ErrorControl::Unmeasured && self.adapt_mesh {
            return Err(SolveError::InvalidOption {
                name: "error_control",
                value: f64::NAN,
                reason: "Unmeasured needs adapt_mesh: false (a mesh cannot adapt to nothing)",
            });
        }
        Ok(())
    }
}
