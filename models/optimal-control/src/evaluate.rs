//! Quantities along a computed extremal: control, reduced Hamiltonian,
//! costates, multipliers and the cost (A.1).

use bvp_core::Solution;
use serde::{Deserialize, Serialize};

use crate::error::{check_len, OcpError};
use crate::problem::OptimalControlProblem;
use crate::tpbvp::IndirectProblem;

/// Gauss-Legendre nodes and weights on [−1, 1], 5 points (exact for degree 9).
const GAUSS: [(f64, f64); 5] = [
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// One mesh node of an extremal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExtremalPoint {
    /// Normalized time s ∈ [0, 1].
    pub s: f64,
    /// Time t = a + (b − a) s.
    pub t: f64,
    /// State x(t).
    pub state: Vec<f64>,
    /// Costate λ(t).
    pub costate: Vec<f64>,
    /// Control u(t) = π(t, x, λ, μ) (A.10).
    pub control: Vec<f64>,
    /// Reduced Hamiltonian Ĥ(t, x, λ, μ) (A.12); constant in t for an
    /// autonomous problem, a consistency check of the extremal.
    pub hamiltonian: f64,
}

/// An extremal of (A.5) read back from a TPBVP solution.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Extremal {
    /// The solution's mesh nodes.
    pub points: Vec<ExtremalPoint>,
    /// Multipliers ξ of σ (A.6).
    pub xi: Vec<f64>,
    /// Multipliers ν of ψ (A.6).
    pub nu: Vec<f64>,
    /// Initial time a.
    pub initial_time: f64,
    /// Final time b.
    pub final_time: f64,
    /// Continuation parameter μ.
    pub mu: f64,
    /// Endpoint cost p(a, x(a), b, x(b), μ).
    pub endpoint_cost: f64,
    /// ∫_a^b L dt, by 5-point Gauss-Legendre on every mesh interval of the
    /// solution's interpolant.
    pub integral_cost: f64,
}

impl Extremal {
    /// J = p + ∫ L dt (A.1).
    pub fn cost(&self) -> f64 {
        self.endpoint_cost + self.integral_cost
    }

    /// J with a constant C added to L, J + C (b − a), as the paper does for
    /// its direct solver (C = 50 in Sections 2.2 and 3.2).
    pub fn cost_with_constant(&self, c: f64) -> f64 {
        self.cost() + c * (self.final_time - self.initial_time)
    }

    /// max Ĥ − min Ĥ over the nodes.
    pub fn hamiltonian_variation(&self) -> f64 {
        let (lo, hi) = self
            .points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.hamiltonian), hi.max(p.hamiltonian))
            });
        hi - lo
    }
}

impl<P: OptimalControlProblem> IndirectProblem<P> {
    /// [`Self::extremal`] of a bvp-core solution, with its own μ and
    /// interpolant.
    pub fn extremal_of(&self, solution: &Solution) -> Result<Extremal, OcpError> {
        self.extremal(
            &solution.function.mesh,
            &solution.function.y,
            &solution.function.params,
            solution.lambda,
            &|s| solution.eval(s),
        )
    }

    /// Reads an extremal from a TPBVP solution: `mesh` on [0, 1], `y`
    /// node-major ((N+1)·2n), `params` as in [`crate::Layout`], and the
    /// solution's interpolant y(s) for the cost integral.
    pub fn extremal(
        &self,
        mesh: &[f64],
        y: &[f64],
        params: &[f64],
        mu: f64,
        interpolant: &dyn Fn(f64) -> Vec<f64>,
    ) -> Result<Extremal, OcpError> {
        let l = self.layout();
        let (n, ny) = (l.n_state, l.n_ode());
        if mesh.len() < 2 {
            return Err(OcpError::InvalidMesh {
                reason: format!("{} nodes, need at least 2", mesh.len()),
            });
        }
        check_len("solution values", mesh.len() * ny, y.len())?;
        check_len("solution parameters", l.n_params(), params.len())?;
        let (a, b) = self.times(params);
        let span = b - a;
        let mut points = Vec::with_capacity(mesh.len());
        for (&s, yi) in mesh.iter().zip(y.chunks_exact(ny)) {
            let t = a + span * s;
            let (x, costate) = yi.split_at(n);
            let control = self.control(t, x, costate, mu)?;
            let hamiltonian = self.reduced_hamiltonian(t, x, costate, mu)?;
            points.push(ExtremalPoint {
                s,
                t,
                state: x.to_vec(),
                costate: costate.to_vec(),
                control,
                hamiltonian,
            });
        }
        let mut integral = 0.0;
        for pair in mesh.windows(2) {
            let (s0, h) = (pair[0], pair[1] - pair[0]);
            for (node, weight) in GAUSS {
                let s = s0 + 0.5 * h * (node + 1.0);
                let t = a + span * s;
                let yi = interpolant(s);
                check_len("interpolant value", ny, yi.len())?;
                let (x, costate) = yi.split_at(n);
                let u = self.control(t, x, costate, mu)?;
                let cost = self.problem().running_cost(t, x, &u, mu);
                if !cost.is_finite() {
                    return Err(OcpError::NonFinite {
                        what: "running cost L",
                        t,
                    });
                }
                integral += 0.5 * h * weight * span * cost;
            }
        }
        let first = &y[..n];
        let last = &y[y.len() - ny..y.len() - ny + n];
        let endpoint_cost = self.problem().endpoint_cost(a, first, b, last, mu);
        if !endpoint_cost.is_finite() {
            return Err(OcpError::NonFinite {
                what: "endpoint cost p",
                t: b,
            });
        }
        Ok(Extremal {
            points,
            xi: params[l.xi_offset()..l.xi_offset() + l.n_initial].to_vec(),
            nu: params[l.nu_offset()..l.nu_offset() + l.n_final].to_vec(),
            initial_time: a,
            final_time: b,
            mu,
            endpoint_cost,
            integral_cost: integral,
        })
    }
}
