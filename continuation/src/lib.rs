// The augmented Jacobians are block matrices written entry by entry; index
// loops mirror the equations of the appendices.
#![allow(clippy::needless_range_loop)]

//! Continuation of two-point boundary value problems in a scalar parameter
//! λ: the predictor-corrector method of Putkaradze & Rogers, Appendix C
//! (Algorithm 1, [`Algorithm::PredictorCorrector`]) and the sweep
//! predictor-corrector method of Appendix D (Algorithm 2,
//! [`Algorithm::Sweep`]), on the bvp-core collocation solver.
//!
//! A run is configured by a [`Continuation`] and stepped as an iterator
//! ([`Stepper`]): every step's point is checked for continuity with the
//! path it was predicted from ([`ContinuityOptions`], [`Continuation::guard`]), events
//! on the step's segment are located ([`Event`]: turning points, λ or a
//! monitor reaching a value, optionally stopping the run there), and the
//! run ends with the branch and a [`StopReason`]; it never loses the
//! points it computed. Checkpoints let a run resume where it stopped.
//!
//! Every augmented problem of the appendices is a [`bvp_core::BvpProblem`]
//! wrapping the user's problem: the tangent problems (C.12) and (D.2), the
//! corrector (C.24) and the sweep problem (D.14), which is also the polish
//! (C.35). The unknown constants p of the user's problem enter the inner
//! product (C.3) as constant functions:
//! ⟨(y,p,λ),(ỹ,p̃,λ̃)⟩ = ∫ y·ỹ + (b − a) p·p̃ + λλ̃.

mod augment;
mod branch;
mod branch_point;
mod builder;
mod checkpoint;
mod continuity;
mod corrector;
mod direction;
mod error;
mod events;
mod files;
mod fold_curve;
mod inner_product;
mod point_cache;
mod predictor;
mod predictor_corrector;
mod progress;
mod rules;
mod scratch;
mod step;
mod step_control;
mod stepper;
mod sweep;
mod sweep_predictor_corrector;
mod sweep_problem;
mod switch;
mod tangent;
mod tangent_problem;

pub use branch::{Branch, BranchPoint, PointKind, StepDiagnostics};
pub use builder::{Algorithm, Continuation};
pub use continuity::{ContinuityOptions, Rejection, StepGeometry};
pub use direction::Direction;
pub use error::{ContinuationError, InvalidBranch};
pub use events::{Event, EventKind, LocationOptions};
pub use files::write_atomically;
pub use fold_curve::{AtSecondParameter, FoldCurve, TwoParameterFunctions};
pub use inner_product::{point_dot, point_norm};
pub use predictor_corrector::PredictorCorrectorOptions;
pub use step::StopReason;
pub use step_control::WorkBudget;
pub use stepper::{ContinuationResult, StepReport, Stepper};
pub use sweep::{SubstepOptions, SweepStop};
pub use sweep_predictor_corrector::SweepOptions;
pub use switch::SwitchOptions;
pub use tangent::Tangent;
pub use tangent_problem::{pseudo_arclength_tangent, unit_tangent};

#[cfg(test)]
mod jacobian_tests;

/// The README's examples, run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
struct ReadmeExamples;
