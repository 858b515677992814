//! The indirect method for regular optimal control problems (Appendices A
//! and B of Putkaradze and Rogers): the user writes L, f, p, σ, ψ (and
//! optionally π) once, generically over a dual-number scalar; the layer
//! derives H, Ĥ, f̂, Ĥ_x and the normalized ODE TPBVP (B.1)-(B.44) as a
//! [`bvp_core::BvpProblem`] with exact forward-mode Jacobians.

pub mod control_law;
pub mod error;
pub mod evaluate;
pub mod guess;
mod hamiltonian;
pub mod layout;
mod linalg;
pub mod problem;
pub mod tpbvp;

pub use control_law::ControlMethod;
pub use error::OcpError;
pub use evaluate::{Extremal, ExtremalPoint};
pub use guess::Guess;
pub use layout::Layout;
pub use problem::{ControlNewtonOptions, OptimalControlProblem, Time};
pub use tpbvp::IndirectProblem;
