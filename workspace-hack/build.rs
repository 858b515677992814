//! Cargo resolves a crate's build dependencies only when it has a build
//! script; this one does nothing, and its build dependency unifies the
//! features of the derive macros' `syn` (see `Cargo.toml`).

fn main() {}
