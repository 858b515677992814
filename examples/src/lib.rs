//! Shared pieces of the example binaries that reproduce Sections 2 and 3 of
//! Putkaradze and Rogers: flags, the run pipeline, the per-robot
//! diagnostics, the run summary, and the figures.

pub mod ball;
pub mod ball_start;
pub mod cli;
pub mod disk;
pub mod pipeline;
pub mod plots;
pub mod report;
pub mod scenario;
pub mod trajectory;
