//! Initial iterates for the TPBVP: a state trajectory with zero costates
//! and multipliers, or the nodes of an earlier solution.

use std::cmp::Ordering;

use bvp_core::InitialGuess;
use serde::{Deserialize, Serialize};

use crate::error::{check_len, OcpError};
use crate::problem::OptimalControlProblem;
use crate::tpbvp::IndirectProblem;

/// An initial iterate in the BVP's variables: `mesh` on [0, 1], `y`
/// node-major ((N+1)·2n, [x̃, λ̃] per node) and `params` = [ξ, ν, a, b] as in
/// [`crate::Layout`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Guess {
    /// Nodes on s ∈ [0, 1].
    pub mesh: Vec<f64>,
    /// Values, node-major.
    pub y: Vec<f64>,
    /// Unknown constants.
    pub params: Vec<f64>,
}

impl Guess {
    /// The guess as bvp-core's tabulated initial iterate.
    pub fn to_initial_guess(&self) -> InitialGuess<'static> {
        InitialGuess::Table {
            mesh: self.mesh.clone(),
            y: self.y.clone(),
            params: self.params.clone(),
        }
    }

    /// Sets the costates λ̃(s) at every node from `costate(s, λ̃)`, s on
    /// [0, 1]. The states' guesses leave them zero, which makes a free
    /// time's transversality condition Ĥ = 0 stationary whenever the
    /// dynamics vanish at the zero-costate control (the solve then fails
    /// with a singular Newton matrix naming that boundary condition, the
    /// row [`crate::Layout::row_hamiltonian_b`] or `row_hamiltonian_a`):
    /// any nonzero guess of the costates' sign and size avoids it.
    pub fn set_costates(&mut self, costate: &dyn Fn(f64, &mut [f64])) {
        let ny = self.y.len() / self.mesh.len().max(1);
        let n = ny / 2;
        for (&s, node) in self.mesh.iter().zip(self.y.chunks_exact_mut(ny.max(1))) {
            costate(s, &mut node[n..]);
        }
    }
}

fn check_mesh(mesh: &[f64], ends: Option<(f64, f64)>) -> Result<(), OcpError> {
    if mesh.len() < 2 {
        return Err(OcpError::InvalidMesh {
            reason: format!("{} nodes, need at least 2", mesh.len()),
        });
    }
    if let Some(i) = mesh
        .windows(2)
        .position(|w| w[0].partial_cmp(&w[1]) != Some(Ordering::Less))
    {
        return Err(OcpError::InvalidMesh {
            reason: format!("not strictly increasing at node {i}"),
        });
    }
    if let Some((lo, hi)) = ends {
        if mesh[0] != lo || mesh[mesh.len() - 1] != hi {
            return Err(OcpError::InvalidMesh {
                reason: format!("must run from {lo} to {hi}"),
            });
        }
    }
    Ok(())
}

impl<P: OptimalControlProblem> IndirectProblem<P> {
    fn params_guess(&self, a: f64, b: f64) -> Vec<f64> {
        let l = self.layout();
        let mut p = vec![0.0; l.n_params()];
        if let Some(i) = l.a_index() {
            p[i] = a;
        }
        if let Some(i) = l.b_index() {
            p[i] = b;
        }
        p
    }

    /// States x(t) from `state(t, x)` at t = a + (b − a) s for the nodes s
    /// of `mesh` (on [0, 1]), costates and multipliers zero, a and b the
    /// declared times (prescribed or guessed).
    /// With a free time, give the costates a guess
    /// ([`Guess::set_costates`]).
    pub fn guess_from_states(
        &self,
        mesh: &[f64],
        state: &dyn Fn(f64, &mut [f64]),
    ) -> Result<Guess, OcpError> {
        check_mesh(mesh, Some((0.0, 1.0)))?;
        let l = self.layout();
        let (n, ny) = (l.n_state, l.n_ode());
        let (ta, tb) = self.declared_times();
        let (a, b) = (ta.value(), tb.value());
        let mut y = vec![0.0; mesh.len() * ny];
        for (&s, yi) in mesh.iter().zip(y.chunks_exact_mut(ny)) {
            let t = a + (b - a) * s;
            state(t, &mut yi[..n]);
            if yi[..n].iter().any(|v| !v.is_finite()) {
                return Err(OcpError::NonFinite {
                    what: "guessed state",
                    t,
                });
            }
        }
        Ok(Guess {
            mesh: mesh.to_vec(),
            y,
            params: self.params_guess(a, b),
        })
    }

    /// States tabulated at increasing `times` (node-major `states`,
    /// times.len()·n), costates and multipliers zero. The table's first and
    /// last times define the normalization s = (t − t₀)/(t_N − t₀) and are
    /// the guesses of a and b where these are free.
    pub fn guess_from_state_table(&self, times: &[f64], states: &[f64]) -> Result<Guess, OcpError> {
        check_mesh(times, None)?;
        let l = self.layout();
        let (n, ny) = (l.n_state, l.n_ode());
        check_len("tabulated states", times.len() * n, states.len())?;
        let (a, b) = (times[0], times[times.len() - 1]);
        let mut y = vec![0.0; times.len() * ny];
        for ((&t, xi), yi) in times
            .iter()
            .zip(states.chunks_exact(n))
            .zip(y.chunks_exact_mut(ny))
        {
            if xi.iter().any(|v| !v.is_finite()) {
                return Err(OcpError::NonFinite {
                    what: "tabulated state",
                    t,
                });
            }
            yi[..n].copy_from_slice(xi);
        }
        let mesh = times.iter().map(|t| (t - a) / (b - a)).collect();
        Ok(Guess {
            mesh,
            y,
            params: self.params_guess(a, b),
        })
    }

    /// The nodes of an earlier solution (of this problem or of one with the
    /// same [`crate::Layout`], e.g. at another μ), checked for size and
    /// finiteness.
    pub fn guess_from_nodes(
        &self,
        mesh: &[f64],
        y: &[f64],
        params: &[f64],
    ) -> Result<Guess, OcpError> {
        check_mesh(mesh, Some((0.0, 1.0)))?;
        let l = self.layout();
        check_len("solution values", mesh.len() * l.n_ode(), y.len())?;
        check_len("solution parameters", l.n_params(), params.len())?;
        if y.iter().chain(params).any(|v| !v.is_finite()) {
            return Err(OcpError::NonFinite {
                what: "earlier solution",
                t: f64::NAN,
            });
        }
        Ok(Guess {
            mesh: mesh.to_vec(),
            y: y.to_vec(),
            params: params.to_vec(),
        })
    }
}
