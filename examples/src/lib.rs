//! Shared pipeline of the example binaries.
