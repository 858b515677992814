//! The integration tests as one binary, one module per former test file: one
//! build and link of the stack instead of one per file.

mod common;
mod control_law;
mod errors;
mod jacobians;
mod solve;
