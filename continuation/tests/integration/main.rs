//! The integration tests as one binary, one module per former test file: one
//! build and link of the stack instead of one per file.

mod bad_input;
mod bifurcations;
mod branches;
mod bratu;
mod common;
mod continuity;
mod events;
mod fold_curve;
mod tangent_props;
