//! Index bookkeeping of the normalized TPBVP (B.1)-(B.4), (B.40) and of the
//! internal differentiation vectors.

use serde::{Deserialize, Serialize};

/// Sizes of the problem and the orderings they imply.
///
/// * BVP state y = [x̃ (n), λ̃ (n)] on s ∈ [0, 1].
/// * BVP parameters p = [ξ (k₁), ν (k₂), a (if free), b (if free)], so that
///   [y, p] is z̃ of (B.2) in its order.
/// * Boundary residuals in the row order of (B.40): [Ĥ(a) − G_a (if a free),
///   λ(a) + G_{x(a)}ᵀ (n), σ (k₁), Ĥ(b) + G_b (if b free),
///   λ(b) − G_{x(b)}ᵀ (n), ψ (k₂)].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Layout {
    /// State dimension n.
    pub n_state: usize,
    /// Control dimension m.
    pub n_control: usize,
    /// Number k₁ of initial conditions.
    pub n_initial: usize,
    /// Number k₂ of final conditions.
    pub n_final: usize,
    /// Whether a is an unknown.
    pub initial_time_free: bool,
    /// Whether b is an unknown.
    pub final_time_free: bool,
}

impl Layout {
    /// Number of BVP ODE components, 2n.
    #[inline]
    pub fn n_ode(&self) -> usize {
        2 * self.n_state
    }

    /// Number of BVP parameters, k₁ + k₂ + [a free] + [b free].
    #[inline]
    pub fn n_params(&self) -> usize {
        self.n_initial
            + self.n_final
            + usize::from(self.initial_time_free)
            + usize::from(self.final_time_free)
    }

    /// Position of ξ₀ in p.
    #[inline]
    pub fn xi_offset(&self) -> usize {
        0
    }

    /// Position of ν₀ in p.
    #[inline]
    pub fn nu_offset(&self) -> usize {
        self.n_initial
    }

    /// Position of a in p, if a is free.
    #[inline]
    pub fn a_index(&self) -> Option<usize> {
        self.initial_time_free
            .then_some(self.n_initial + self.n_final)
    }

    /// Position of b in p, if b is free.
    #[inline]
    pub fn b_index(&self) -> Option<usize> {
        self.final_time_free
            .then_some(self.n_initial + self.n_final + usize::from(self.initial_time_free))
    }

    /// Row of Ĥ(a) − G_a in (B.40), if a is free.
    #[inline]
    pub fn row_hamiltonian_a(&self) -> Option<usize> {
        self.initial_time_free.then_some(0)
    }

    /// First row of λ(a) + G_{x(a)}ᵀ.
    #[inline]
    pub fn row_costate_a(&self) -> usize {
        usize::from(self.initial_time_free)
    }

    /// First row of σ.
    #[inline]
    pub fn row_sigma(&self) -> usize {
        self.row_costate_a() + self.n_state
    }

    /// Row of Ĥ(b) + G_b, if b is free.
    #[inline]
    pub fn row_hamiltonian_b(&self) -> Option<usize> {
        self.final_time_free
            .then_some(self.row_sigma() + self.n_initial)
    }

    /// First row of λ(b) − G_{x(b)}ᵀ.
    #[inline]
    pub fn row_costate_b(&self) -> usize {
        self.row_sigma() + self.n_initial + usize::from(self.final_time_free)
    }

    /// First row of ψ.
    #[inline]
    pub fn row_psi(&self) -> usize {
        self.row_costate_b() + self.n_state
    }

    // The Hamiltonian is differentiated as a function of
    // z = [t, x, λ, u, μ]; π and the ODE of w = [t, x, λ, μ].

    #[inline]
    pub(crate) fn z_len(&self) -> usize {
        2 * self.n_state + self.n_control + 2
    }

    #[inline]
    pub(crate) fn z_x(&self) -> usize {
        1
    }

    #[inline]
    pub(crate) fn z_lambda(&self) -> usize {
        1 + self.n_state
    }

    #[inline]
    pub(crate) fn z_u(&self) -> usize {
        1 + 2 * self.n_state
    }

    #[inline]
    pub(crate) fn z_mu(&self) -> usize {
        1 + 2 * self.n_state + self.n_control
    }

    #[inline]
    pub(crate) fn w_len(&self) -> usize {
        2 * self.n_state + 2
    }

    /// Index in z of the w component `j`.
    #[inline]
    pub(crate) fn w_to_z(&self, j: usize) -> usize {
        if j + 1 == self.w_len() {
            self.z_mu()
        } else {
            j
        }
    }

    // The endpoint function G is differentiated as a function of
    // e = [a, x(a), ξ, b, x(b), ν, μ], the argument order of (A.6).

    #[inline]
    pub(crate) fn e_len(&self) -> usize {
        2 * self.n_state + self.n_initial + self.n_final + 3
    }

    #[inline]
    pub(crate) fn e_xa(&self) -> usize {
        1
    }

    #[inline]
    pub(crate) fn e_xi(&self) -> usize {
        1 + self.n_state
    }

    #[inline]
    pub(crate) fn e_b(&self) -> usize {
        1 + self.n_state + self.n_initial
    }

    #[inline]
    pub(crate) fn e_xb(&self) -> usize {
        2 + self.n_state + self.n_initial
    }

    #[inline]
    pub(crate) fn e_nu(&self) -> usize {
        2 + 2 * self.n_state + self.n_initial
    }

    #[inline]
    pub(crate) fn e_mu(&self) -> usize {
        2 + 2 * self.n_state + self.n_initial + self.n_final
    }
}
