// The augmented Jacobians are block matrices written entry by entry; index
// loops mirror the equations of the appendices.
#![allow(clippy::needless_range_loop)]

//! Continuation of two-point boundary value problems in a scalar parameter
//! λ: the predictor-corrector method of Putkaradze & Rogers, Appendix C
//! (Algorithm 1, [`Continuation::pac`]) and the sweep predictor-corrector
//! method of Appendix D (Algorithm 2, [`Continuation::sweep_pac`]), on the
//! bvp-core collocation solver, with turning-point and user-point location,
//! monitors, branch files and checkpoints.
//!
//! Every augmented problem of the appendices is a [`bvp_core::BvpProblem`]
//! wrapping the user's problem: [`TangentProblem`] ((C.12), (D.2)),
//! [`CorrectorProblem`] ((C.24)), [`SweepProblem`] ((D.14), (C.35)). The
//! unknown constants p of the user's problem enter the inner product (C.3)
//! as constant functions: ⟨(y,p,λ),(ỹ,p̃,λ̃)⟩ = ∫ y·ỹ + (b − a) p·p̃ + λλ̃.
//!
//! ```no_run
//! # use continuation::*;
//! # fn demo<P: bvp_core::BvpProblem>(problem: &P, start: &bvp_core::Solution) -> Result<(), ContinuationError> {
//! let opts = bvp_core::SolverOptions::with_tolerance(bvp_core::Scheme::Order4, 1e-8);
//! let branch = Continuation::new(problem, opts)
//!     .user_points(vec![2.0])
//!     .monitor("y(0)", |s| s.eval(0.0)[0])
//!     .sweep_pac(start, &SweepPacOptions::new(vec![0.5; 20]))?;
//! for fold in branch.folds() {
//!     println!("fold at λ = {}", fold.lambda);
//! }
//! # Ok(()) }
//! ```

mod augment;
pub mod branch;
pub mod checkpoint;
pub mod continuity;
pub mod corrector;
mod driver;
pub mod error;
mod events;
pub mod inner_product;
pub mod pac;
pub mod predictor;
mod progress;
mod scratch;
pub mod step_control;
pub mod sweep;
pub mod sweep_pac;
pub mod tangent;

pub use branch::{Branch, BranchPoint, PointKind, StepDiagnostics};
pub use checkpoint::{Checkpoint, State};
pub use continuity::{ContinuityOptions, Guard, Rejection, StepGeometry};
pub use corrector::{newton_correction, CorrectorProblem};
pub use driver::{Continuation, Direction};
pub use error::ContinuationError;
pub use inner_product::{point_dot, point_norm, Tangent};
pub use pac::PacOptions;
pub use predictor::Combination;
pub use step_control::{StepControl, WorkBudget};
pub use sweep::{SubSolverOptions, SweepDiagnostics, SweepProblem, SweepStop};
pub use sweep_pac::SweepPacOptions;
pub use tangent::{pseudo_arclength_tangent, unit_tangent, Normalization, TangentProblem};

#[cfg(test)]
mod jacobian_tests;
