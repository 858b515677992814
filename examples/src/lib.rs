//! Shared pieces of the example binaries that reproduce Sections 2 and 3 of
//! Putkaradze and Rogers: flags, the run summary, and the figures.

pub mod cli;
pub mod plots;
pub mod report;
