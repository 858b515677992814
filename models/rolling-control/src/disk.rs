//! Trajectory tracking for the rolling disk, Section 2.1: the optimal
//! control problem (2.7)-(2.15) with the control law (2.19).

use bvp_core::Scalar;
use optimal_control::{OptimalControlProblem, Time};
use rolling_mechanics::disk::{Disk, DiskState, SECTION_2_1_THETA_A};
use rolling_mechanics::first_n;
use serde::{Deserialize, Serialize};

use crate::homotopy::{linear_weight, mu_of_weight, sigmoid};

/// Number of control masses of Section 2.1.
pub const MASSES: usize = 4;
/// State dimension, [θ (4), θ̇ (4), φ, φ̇] (2.8).
pub const STATE: usize = 2 * MASSES + 2;

/// What the continuation parameter μ moves.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum DiskHomotopy {
    /// μ ∈ [0, 1] scales the displacement z_b − z_a (and so z_d) at fixed
    /// α: μ = 0 is the disk at rest, whose zero costates and multipliers
    /// solve the TPBVP exactly. This replaces the paper's direct-method
    /// start.
    Displacement {
        /// The fixed path weight α.
        alpha: f64,
    },
    /// μ sets α(μ) by the linear homotopy of Table 2.3 at the full
    /// displacement (Section 2.2).
    PathWeight,
}

/// The rolling disk of Section 2.1 tracking z_d (2.2)-(2.6).
#[derive(Clone, Debug)]
pub struct DiskTracking {
    disk: Disk<MASSES>,
    gamma: [f64; MASSES],
    homotopy: DiskHomotopy,
}

/// Initial time a = 0 and final time b = 12 of Section 2.1.
pub const TIMES: (f64, f64) = (0.0, 12.0);
/// Initial and final GC positions z_a = 0, z_b = 1 (Tables 2.1, 2.2).
pub const Z_A: f64 = 0.0;
/// See [`Z_A`].
pub const Z_B: f64 = 1.0;
/// Width ε of the sigmoid (2.3) in z_d.
pub const EPSILON: f64 = 0.01;

/// α(μ) of Table 2.3: 0.1 at μ = 0.95, 5000 at μ = 0.00001.
pub fn alpha_of_mu<D: Scalar>(mu: D) -> D {
    linear_weight(mu, 0.1, 5000.0)
}

/// The μ at which α(μ) = α (inverse of [`alpha_of_mu`]).
pub fn mu_of_alpha(alpha: f64) -> f64 {
    mu_of_weight(alpha, 0.1, 5000.0)
}

impl DiskTracking {
    /// The paper's disk (Section 2.1) with γ_i = 0.1 (Table 2.3).
    pub fn section_2_1(homotopy: DiskHomotopy) -> Result<Self, rolling_mechanics::MechanicsError> {
        Ok(Self {
            disk: Disk::section_2_1()?,
            gamma: [0.1; MASSES],
            homotopy,
        })
    }

    /// The mechanics.
    pub fn disk(&self) -> &Disk<MASSES> {
        &self.disk
    }

    /// The homotopy in force.
    pub fn homotopy(&self) -> DiskHomotopy {
        self.homotopy
    }

    /// (α, displacement scale) at continuation parameter μ.
    pub fn weights<D: Scalar>(&self, mu: D) -> (D, D) {
        match self.homotopy {
            DiskHomotopy::Displacement { alpha } => (D::from(alpha), mu),
            DiskHomotopy::PathWeight => (alpha_of_mu(mu), D::from(1.0)),
        }
    }

    /// The desired GC path z_d(t) (2.2)-(2.6) for a displacement scaled by
    /// `scale` (z_b → z_a + scale·(z_b − z_a)).
    pub fn desired_path<D: Scalar>(&self, t: D, scale: D) -> D {
        let (a, b) = TIMES;
        let zb = scale * (Z_B - Z_A) + Z_A;
        let w = sigmoid(t - a, EPSILON);
        let y = sigmoid(-t + b, EPSILON);
        let frac = (t - a) / (b - a);
        let ramp = (zb - Z_A) * frac + Z_A;
        let tilde = ramp * (frac * (4.5 * std::f64::consts::PI)).sin();
        let one = D::from(1.0);
        ((w * Z_A) + tilde * (one - w)) * (one - y) + zb * y
    }

    /// The GC position z = z_a − r(φ − φ_a) (1.10), φ_a = 0.
    pub fn gc_position<D: Scalar>(&self, phi: D) -> D {
        -phi * self.disk.radius() + Z_A
    }
}

fn state<D: Scalar>(x: &[D]) -> DiskState<D, MASSES> {
    DiskState {
        theta: first_n(x),
        theta_dot: first_n(&x[MASSES..]),
        phi: x[2 * MASSES],
        phi_dot: x[2 * MASSES + 1],
    }
}

impl OptimalControlProblem for DiskTracking {
    fn n_state(&self) -> usize {
        STATE
    }
    fn n_control(&self) -> usize {
        MASSES
    }
    fn n_initial_conditions(&self) -> usize {
        STATE
    }
    fn n_final_conditions(&self) -> usize {
        MASSES + 3
    }
    fn initial_time(&self) -> Time {
        Time::Fixed(TIMES.0)
    }
    fn final_time(&self) -> Time {
        Time::Fixed(TIMES.1)
    }

    /// L (2.15).
    fn running_cost<D: Scalar>(&self, t: D, x: &[D], u: &[D], mu: D) -> D {
        let (alpha, scale) = self.weights(mu);
        let dev = self.gc_position(x[2 * MASSES]) - self.desired_path(t, scale);
        let effort = (0..MASSES).fold(D::from(0.0), |acc, i| {
            acc + u[i] * u[i] * (0.5 * self.gamma[i])
        });
        alpha * dev * dev * 0.5 + effort
    }

    /// f (2.9).
    fn dynamics<D: Scalar>(&self, _t: D, x: &[D], u: &[D], _mu: D, f: &mut [D]) {
        let xs = state(x);
        let us: [D; MASSES] = first_n(u);
        let d = self.disk.dynamics(&xs, &us);
        f[..MASSES].copy_from_slice(&d.theta);
        f[MASSES..2 * MASSES].copy_from_slice(&d.theta_dot);
        f[2 * MASSES] = d.phi;
        f[2 * MASSES + 1] = d.phi_dot;
    }

    /// σ (2.10) with Table 2.1.
    fn initial_conditions<D: Scalar>(&self, _a: D, xa: &[D], _mu: D, sigma: &mut [D]) {
        for i in 0..MASSES {
            sigma[i] = xa[i] - SECTION_2_1_THETA_A[i];
            sigma[MASSES + i] = xa[MASSES + i];
        }
        sigma[2 * MASSES] = xa[2 * MASSES];
        sigma[2 * MASSES + 1] = -xa[2 * MASSES + 1] * self.disk.radius();
    }

    /// ψ (2.11) with Table 2.2, its second block read as θ̇(b) − θ̇_b
    /// (paper notes §2, `docs/paper-notes.md`).
    fn final_conditions<D: Scalar>(&self, _b: D, xb: &[D], mu: D, psi: &mut [D]) {
        let (_, scale) = self.weights(mu);
        let xs = state(xb);
        psi[0] = self.disk.final_cm_projection(&xs);
        psi[1..=MASSES].copy_from_slice(&xb[MASSES..2 * MASSES]);
        psi[MASSES + 1] = self.gc_position(xb[2 * MASSES]) - (scale * (Z_B - Z_A) + Z_A);
        psi[MASSES + 2] = -xb[2 * MASSES + 1] * self.disk.radius();
    }

    /// π (2.19).
    fn control_law<D: Scalar>(&self, _t: D, x: &[D], lambda: &[D], _mu: D, u: &mut [D]) -> bool {
        let pi = self
            .disk
            .control_law(&state(x), &state(lambda), &self.gamma);
        u[..MASSES].copy_from_slice(&pi);
        true
    }
}
