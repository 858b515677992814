//! The integration tests as one binary, one module per former test file: one
//! build and link of the stack instead of one per file.
//!
//! `tests/work_totals.rs` stays a binary of its own: it reads process-wide
//! counters that the other tests' solves would move.

mod batch;
mod common;
mod convergence;
mod determinant;
mod error_components;
mod errors;
mod jacobians;
mod properties;
mod restarts;
mod standard_set;
mod threading;
mod verification;
