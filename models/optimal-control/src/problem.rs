//! The optimal control problem (A.1)-(A.5) as the user writes it.
//!
//! Every function is written once, generically over a [`Scalar`], in plain
//! math; the layer evaluates it with `f64` for values and with forward-mode
//! dual numbers for first and second derivatives.

use bvp_core::Scalar;
use serde::{Deserialize, Serialize};

/// An endpoint time of the horizon [a, b].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Time {
    /// Prescribed time.
    Fixed(f64),
    /// Free time, an unknown of the TPBVP, with the guess used for the
    /// initial iterate.
    Free {
        /// Initial guess of the time.
        guess: f64,
    },
}

impl Time {
    /// Whether the time is an unknown.
    pub fn is_free(&self) -> bool {
        matches!(self, Time::Free { .. })
    }

    /// The prescribed value or the guess.
    pub fn value(&self) -> f64 {
        match *self {
            Time::Fixed(t) | Time::Free { guess: t } => t,
        }
    }
}

/// Settings of Newton's method (A.11) on H_u = 0, used when the problem has
/// no closed-form control law.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControlNewtonOptions {
    /// Iteration limit (default 50).
    pub max_iterations: usize,
    /// Stop when the max-norm of the step is at most `tolerance · (1 + ‖u‖∞)`
    /// (default 1e-12; quadratic convergence then puts u at round-off, which
    /// the envelope shortcuts (A.16)-(A.18) rely on).
    pub tolerance: f64,
}

impl Default for ControlNewtonOptions {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            tolerance: 1e-12,
        }
    }
}

/// A regular optimal control problem (A.5):
///
/// ```text
/// min J = p(a, x(a), b, x(b), μ) + ∫_a^b L(t, x, u, μ) dt
///   s.t. ẋ = f(t, x, u, μ),  σ(a, x(a), μ) = 0 (k₁ rows),  ψ(b, x(b), μ) = 0 (k₂ rows)
/// ```
///
/// with state x ∈ Rⁿ, control u ∈ Rᵐ and continuation parameter μ. Output
/// slices have exactly the declared lengths. `Sync`, since the BVP solver
/// may evaluate several points at once on different threads.
pub trait OptimalControlProblem: Sync {
    /// State dimension n.
    fn n_state(&self) -> usize;

    /// Control dimension m.
    fn n_control(&self) -> usize;

    /// Number k₁ of initial conditions σ (A.3).
    fn n_initial_conditions(&self) -> usize;

    /// Number k₂ of final conditions ψ (A.4).
    fn n_final_conditions(&self) -> usize;

    /// Initial time a, prescribed or free.
    fn initial_time(&self) -> Time;

    /// Final time b, prescribed or free.
    fn final_time(&self) -> Time;

    /// Integrand cost L(t, x, u, μ) of (A.1).
    fn running_cost<D: Scalar>(&self, t: D, x: &[D], u: &[D], mu: D) -> D;

    /// Dynamics f(t, x, u, μ) of (A.2), written into `f` (length n).
    fn dynamics<D: Scalar>(&self, t: D, x: &[D], u: &[D], mu: D, f: &mut [D]);

    /// Endpoint cost p(a, x(a), b, x(b), μ) of (A.1); zero by default.
    fn endpoint_cost<D: Scalar>(&self, a: D, xa: &[D], b: D, xb: &[D], mu: D) -> D {
        let _ = (a, xa, b, xb, mu);
        D::zero()
    }

    /// Initial conditions σ(a, x(a), μ) (A.3), written into `sigma` (length k₁).
    fn initial_conditions<D: Scalar>(&self, a: D, xa: &[D], mu: D, sigma: &mut [D]);

    /// Final conditions ψ(b, x(b), μ) (A.4), written into `psi` (length k₂).
    fn final_conditions<D: Scalar>(&self, b: D, xb: &[D], mu: D, psi: &mut [D]);

    /// Closed-form control law u = π(t, x, λ, μ) (A.10), written into `u`.
    ///
    /// Return `true` when implemented; it must solve H_u = 0 (A.13), since
    /// the envelope shortcuts (A.16)-(A.18) assume it. The default returns
    /// `false`, and the layer then solves H_u = 0 by Newton's method (A.11)
    /// from [`Self::control_guess`], with π's derivatives from (B.15)-(B.18).
    fn control_law<D: Scalar>(&self, t: D, x: &[D], lambda: &[D], mu: D, u: &mut [D]) -> bool {
        let _ = (t, x, lambda, mu, u);
        false
    }

    /// Starting point u₀ of Newton's method (A.11); zero by default.
    fn control_guess(&self, t: f64, x: &[f64], lambda: &[f64], mu: f64, u0: &mut [f64]) {
        let _ = (t, x, lambda, mu);
        u0.fill(0.0);
    }

    /// Newton settings for (A.11).
    fn newton_options(&self) -> ControlNewtonOptions {
        ControlNewtonOptions::default()
    }
}
