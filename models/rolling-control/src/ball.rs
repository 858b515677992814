//! Obstacle avoidance for the rolling ball, Section 3.1: the ODE
//! formulation (3.4)-(3.15) with the control law (3.26).

use bvp_core::Scalar;
use optimal_control::{OptimalControlProblem, Time};
use rolling_mechanics::ball::{Ball, BallState, SECTION_3_1_THETA_A};
use rolling_mechanics::first_n;
use serde::{Deserialize, Serialize};

use crate::homotopy::{linear_weight, mu_of_weight, relu4, sigmoid};

/// Number of control masses of Section 3.1.
pub const MASSES: usize = 3;
/// State dimension, [θ (3), θ̇ (3), q (4), Ω (3), z (2)] (3.5).
pub const STATE: usize = 2 * MASSES + 9;
/// Initial time a = 0 and final time b = 5 of Section 3.1.
pub const TIMES: (f64, f64) = (0.0, 5.0);
/// z_a of Table 3.4.
pub const Z_A: [f64; 2] = [0.0, 0.0];
/// z_b of Table 3.5.
pub const Z_B: [f64; 2] = [1.0, 1.0];
/// Obstacle centres v_j and radii ρ_j (Tables 3.6, 3.7).
pub const OBSTACLES: [([f64; 2], f64); 2] = [([0.2, 0.2], 0.282), ([0.8, 0.8], 0.282)];
/// Width ε of the sigmoid obstacle (2.3) in Section 3.2.
pub const SIGMOID_EPSILON: f64 = 0.01;

/// The obstacle function S of (3.15).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Obstacle {
    /// The time-reversed sigmoid (2.3) with ε = 0.01 (Section 3.2).
    Sigmoid,
    /// ReLU⁴(−y) (3.16) (Section 3.3).
    Relu4,
}

/// What the continuation parameter μ moves.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum BallHomotopy {
    /// μ ∈ [0, 1] scales z_b − z_a at fixed γ and h, and moves the initial
    /// rail angles from the exactly balanced θ_a* (system CM exactly on the
    /// vertical through the GC) to Table 3.4's four-digit θ_a, whose CM is
    /// off the vertical by about 1e-5: μ = 0 is then the ball exactly at
    /// rest with zero costates and multipliers (replacing the paper's
    /// direct-method start).
    Displacement {
        /// γ_1 = γ_2 = γ_3.
        gamma: f64,
        /// h_1 = h_2.
        height: f64,
        /// Gravity as a fraction of g: 1 for the paper's ball, 0 for the
        /// neutral ball of the gravity homotopy's first stage.
        gravity: f64,
    },
    /// μ ∈ [0, 1] scales gravity from 0 to g at full displacement, fixed γ
    /// and h, with Table 3.4's θ_a: the second stage of a start from a ball
    /// at rest without gravity, where every rest state is an equilibrium
    /// (the paper's rest state under gravity is an inverted pendulum, its
    /// CM 0.105 above the GC).
    Gravity {
        /// γ_1 = γ_2 = γ_3.
        gamma: f64,
        /// h_1 = h_2.
        height: f64,
    },
    /// μ ∈ [0, 1] scales z_b − z_a at fixed γ and h under full gravity,
    /// with the masses held at the hanging rest configuration
    /// [`BallObstacles::hanging_theta_a`] (system CM exactly below the GC):
    /// μ = 0 is the ball at rest, a stable pendulum, with zero costates and
    /// multipliers.
    HangingDisplacement {
        /// γ_1 = γ_2 = γ_3.
        gamma: f64,
        /// h_1 = h_2.
        height: f64,
    },
    /// μ ∈ [0, 1] moves the initial rail angles from the hanging rest
    /// configuration to Table 3.4's θ_a at full displacement, fixed γ and h
    /// and full gravity: the second stage of the hanging start.
    InitialRails {
        /// γ_1 = γ_2 = γ_3.
        gamma: f64,
        /// h_1 = h_2.
        height: f64,
    },
    /// μ ∈ [0, 1] scales z_b − z_a at fixed γ and h under full gravity, and
    /// moves the initial rail angles from θ_a* to Table 3.4's θ_a, as
    /// [`Self::Displacement`] does, with a fourth control: a torque T about
    /// the spatial vertical on the ball, costing γ/2 T² (see
    /// [`BallObstacles::spin`]). At rest the paper's
    /// ball cannot be spun about the vertical to first order (see
    /// [`rolling_mechanics::Ball::dynamics_with_torque`]), so its rest
    /// solution is a singular point of the TPBVP, with a line of solutions
    /// through it (the costates shifted along the gradient of the vertical
    /// angular momentum); the torque removes that singularity.
    SpinAssistedDisplacement {
        /// γ_1 = γ_2 = γ_3, and the torque's weight.
        gamma: f64,
        /// h_1 = h_2.
        height: f64,
    },
    /// μ ∈ [0, 1] lowers the vertical torque's share w to 1 − μ at full
    /// displacement, fixed γ and h, full gravity and Table 3.4's θ_a: the
    /// second stage of the spin-assisted start, whose μ = 1 is the paper's
    /// problem (see [`BallObstacles::spin`]).
    SpinRemoval {
        /// γ_1 = γ_2 = γ_3, and the torque's weight.
        gamma: f64,
        /// h_1 = h_2.
        height: f64,
    },
    /// h_1 = h_2 = h(μ) of Table 3.6 at fixed γ.
    Heights {
        /// γ_1 = γ_2 = γ_3 (10 in the paper).
        gamma: f64,
    },
    /// γ_i = γ(μ) of Table 3.7 at fixed h.
    ControlWeights {
        /// h_1 = h_2 (7.846e8 in the paper).
        height: f64,
    },
}

/// h(μ) of Table 3.6: 0 at μ = 0.95, 1000 at μ = 0.00001.
pub fn height_of_mu<D: Scalar>(mu: D) -> D {
    linear_weight(mu, 0.0, 1000.0)
}

/// The μ at which h(μ) = h.
pub fn mu_of_height(h: f64) -> f64 {
    mu_of_weight(h, 0.0, 1000.0)
}

/// γ(μ) of Table 3.7: 10 at μ = 0.95, −1000 at μ = 0.00001.
pub fn gamma_of_mu<D: Scalar>(mu: D) -> D {
    linear_weight(mu, 10.0, -1000.0)
}

/// The μ at which γ(μ) = γ.
pub fn mu_of_gamma(gamma: f64) -> f64 {
    mu_of_weight(gamma, 10.0, -1000.0)
}

/// The rolling ball of Section 3.1 moving from z_a to z_b past two
/// obstacles.
#[derive(Clone, Debug)]
pub struct BallObstacles {
    ball: Ball<MASSES>,
    obstacle: Obstacle,
    homotopy: BallHomotopy,
    balanced_theta_a: [f64; MASSES],
    hanging_theta_a: [f64; MASSES],
}

fn state<D: Scalar>(x: &[D]) -> BallState<D, MASSES> {
    let o = 2 * MASSES;
    BallState {
        theta: first_n(x),
        theta_dot: first_n(&x[MASSES..]),
        q: first_n(&x[o..]),
        omega: first_n(&x[o + 4..]),
        z: [x[o + 7], x[o + 8]],
    }
}

impl BallObstacles {
    /// The paper's ball (Section 3.1).
    pub fn section_3_1(
        obstacle: Obstacle,
        homotopy: BallHomotopy,
    ) -> Result<Self, rolling_mechanics::MechanicsError> {
        let ball = Ball::section_3_1()?;
        let balanced_theta_a = balance(&ball, SECTION_3_1_THETA_A);
        let hanging_theta_a = hanging(&ball);
        Ok(Self {
            ball,
            obstacle,
            homotopy,
            balanced_theta_a,
            hanging_theta_a,
        })
    }

    /// θ_a* near Table 3.4's θ_a with θ_1 unchanged and the system CM
    /// exactly on the vertical through the GC.
    pub fn balanced_theta_a(&self) -> [f64; MASSES] {
        self.balanced_theta_a
    }

    /// The balanced rail angles with the lowest system CM (exactly below
    /// the GC): the ball hangs, a stable pendulum.
    pub fn hanging_theta_a(&self) -> [f64; MASSES] {
        self.hanging_theta_a
    }

    /// The initial rail angles at continuation parameter μ.
    pub fn theta_a<D: Scalar>(&self, mu: D) -> [D; MASSES] {
        match self.homotopy {
            BallHomotopy::Displacement { .. } | BallHomotopy::SpinAssistedDisplacement { .. } => {
                std::array::from_fn(|i| {
                    mu * (SECTION_3_1_THETA_A[i] - self.balanced_theta_a[i])
                        + self.balanced_theta_a[i]
                })
            }
            BallHomotopy::HangingDisplacement { .. } => self.hanging_theta_a.map(D::from),
            BallHomotopy::InitialRails { .. } => std::array::from_fn(|i| {
                mu * (SECTION_3_1_THETA_A[i] - self.hanging_theta_a[i]) + self.hanging_theta_a[i]
            }),
            _ => std::array::from_fn(|i| D::from(SECTION_3_1_THETA_A[i])),
        }
    }

    /// The mechanics.
    pub fn ball(&self) -> &Ball<MASSES> {
        &self.ball
    }

    /// The obstacle function.
    pub fn obstacle(&self) -> Obstacle {
        self.obstacle
    }

    /// The homotopy in force.
    pub fn homotopy(&self) -> BallHomotopy {
        self.homotopy
    }

    /// (γ, h, displacement scale) at continuation parameter μ.
    pub fn weights<D: Scalar>(&self, mu: D) -> (D, D, D) {
        let one = D::from(1.0);
        match self.homotopy {
            BallHomotopy::Displacement { gamma, height, .. }
            | BallHomotopy::HangingDisplacement { gamma, height }
            | BallHomotopy::SpinAssistedDisplacement { gamma, height } => {
                (D::from(gamma), D::from(height), mu)
            }
            BallHomotopy::SpinRemoval { gamma, height } => (D::from(gamma), D::from(height), one),
            BallHomotopy::InitialRails { gamma, height } => (D::from(gamma), D::from(height), one),
            BallHomotopy::Gravity { gamma, height } => (D::from(gamma), D::from(height), one),
            BallHomotopy::Heights { gamma } => (D::from(gamma), height_of_mu(mu), one),
            BallHomotopy::ControlWeights { height } => (gamma_of_mu(mu), D::from(height), one),
        }
    }

    /// Gravity at continuation parameter μ.
    pub fn gravity<D: Scalar>(&self, mu: D) -> D {
        let g = self.ball.g();
        match self.homotopy {
            BallHomotopy::Displacement { gravity, .. } => D::from(gravity * g),
            BallHomotopy::Gravity { .. } => mu * g,
            _ => D::from(g),
        }
    }

    /// The share w of the vertical torque at continuation parameter μ: 1 in
    /// the spin-assisted displacement, 1 − μ while it is removed, and no
    /// fourth control otherwise.
    ///
    /// The fourth control v gives the torque T = w v about the spatial
    /// vertical at the cost γ/2 w v² = γ/2 T²/w, so that v's optimum does not
    /// depend on w and the TPBVP is affine in w: the torque becomes
    /// infinitely dear as w → 0 without a singular limit. (Scaling the
    /// torque's effect instead makes the problem depend on its square, and a
    /// step across the end value jumps between mirror-image solutions.)
    pub fn spin<D: Scalar>(&self, mu: D) -> Option<D> {
        match self.homotopy {
            BallHomotopy::SpinAssistedDisplacement { .. } => Some(D::from(1.0)),
            BallHomotopy::SpinRemoval { .. } => Some(-mu + 1.0),
            _ => None,
        }
    }

    /// S(|z − v_j| − ρ_j) summed over the obstacles.
    pub fn obstacle_penalty<D: Scalar>(&self, z: [D; 2]) -> D {
        OBSTACLES.iter().fold(D::from(0.0), |acc, (v, rho)| {
            let (dx, dy) = (z[0] - v[0], z[1] - v[1]);
            let y = (dx * dx + dy * dy).sqrt() - *rho;
            acc + match self.obstacle {
                Obstacle::Sigmoid => sigmoid(y, SIGMOID_EPSILON),
                Obstacle::Relu4 => relu4(y),
            }
        })
    }
}

impl OptimalControlProblem for BallObstacles {
    fn n_state(&self) -> usize {
        STATE
    }
    fn n_control(&self) -> usize {
        MASSES + usize::from(self.spin::<f64>(0.0).is_some())
    }
    fn n_initial_conditions(&self) -> usize {
        STATE
    }
    fn n_final_conditions(&self) -> usize {
        2 + 2 * MASSES + 2
    }
    fn initial_time(&self) -> Time {
        Time::Fixed(TIMES.0)
    }
    fn final_time(&self) -> Time {
        Time::Fixed(TIMES.1)
    }

    /// L (3.15) with h_1 = h_2 and γ_1 = γ_2 = γ_3 (and γ/2 T² for the
    /// vertical torque of the spin-assisted start).
    fn running_cost<D: Scalar>(&self, _t: D, x: &[D], u: &[D], mu: D) -> D {
        let (gamma, height, _) = self.weights(mu);
        let mut effort = (0..MASSES).fold(D::from(0.0), |acc, i| acc + u[i] * u[i]);
        if let Some(w) = self.spin(mu) {
            effort += w * u[MASSES] * u[MASSES];
        }
        let effort = effort * gamma * 0.5;
        let o = 2 * MASSES;
        effort + height * self.obstacle_penalty([x[o + 7], x[o + 8]])
    }

    /// f (3.9).
    fn dynamics<D: Scalar>(&self, _t: D, x: &[D], u: &[D], mu: D, f: &mut [D]) {
        let us: [D; MASSES] = first_n(u);
        let torque = match self.spin(mu) {
            Some(w) => [D::from(0.0), D::from(0.0), w * u[MASSES]],
            None => [D::from(0.0); 3],
        };
        let d = self
            .ball
            .dynamics_with_torque(&state(x), &us, self.gravity(mu), torque);
        let o = 2 * MASSES;
        f[..MASSES].copy_from_slice(&d.theta);
        f[MASSES..o].copy_from_slice(&d.theta_dot);
        f[o..o + 4].copy_from_slice(&d.q);
        f[o + 4..o + 7].copy_from_slice(&d.omega);
        f[o + 7..o + 9].copy_from_slice(&d.z);
    }

    /// σ (3.10) with Table 3.4.
    fn initial_conditions<D: Scalar>(&self, _a: D, xa: &[D], mu: D, sigma: &mut [D]) {
        let o = 2 * MASSES;
        let theta_a = self.theta_a(mu);
        for i in 0..MASSES {
            sigma[i] = xa[i] - theta_a[i];
            sigma[MASSES + i] = xa[MASSES + i];
        }
        sigma[o] = xa[o] - 1.0;
        sigma[o + 1..o + 7].copy_from_slice(&xa[o + 1..o + 7]);
        sigma[o + 7] = xa[o + 7] - Z_A[0];
        sigma[o + 8] = xa[o + 8] - Z_A[1];
    }

    /// ψ (3.11) with Table 3.5.
    fn final_conditions<D: Scalar>(&self, _b: D, xb: &[D], mu: D, psi: &mut [D]) {
        let (_, _, scale) = self.weights(mu);
        let o = 2 * MASSES;
        let cm = self.ball.final_cm_projection(&state(xb));
        psi[0] = cm[0];
        psi[1] = cm[1];
        for i in 0..MASSES {
            psi[2 + i] = xb[MASSES + i];
            psi[2 + MASSES + i] = xb[o + 4 + i];
        }
        for i in 0..2 {
            psi[2 + 2 * MASSES + i] = xb[o + 7 + i] - (scale * (Z_B[i] - Z_A[i]) + Z_A[i]);
        }
    }

    /// π (3.26).
    fn control_law<D: Scalar>(&self, _t: D, x: &[D], lambda: &[D], mu: D, u: &mut [D]) -> bool {
        let (gamma, _, _) = self.weights(mu);
        let (x, lambda) = (state(x), state(lambda));
        // π scales as 1/γ; dividing by the dual γ carries dγ/dμ.
        let pi = if self.spin(mu).is_some() {
            let (pi, sensitivity) =
                self.ball
                    .control_law_and_torque_sensitivity(&x, &lambda, &[1.0; MASSES]);
            u[MASSES] = -sensitivity[2] / gamma;
            pi
        } else {
            self.ball.control_law(&x, &lambda, &[1.0; MASSES])
        };
        for i in 0..MASSES {
            u[i] = pi[i] / gamma;
        }
        true
    }
}

/// The hanging rest configuration: the balanced rail angles (system CM on
/// the vertical through the GC) with the lowest CM, searched over θ_1 on a
/// grid of 5° with θ_2, θ_3 balanced from their rails' lowest points (the
/// first rail is horizontal, so θ_1 has no lowest point of its own). Should
/// no candidate balance, the unbalanced lowest points are returned, which
/// the rest-solution test would reject.
fn hanging(ball: &Ball<MASSES>) -> [f64; MASSES] {
    use rolling_mechanics::Rail;
    // ζ_3(θ) = A cos θ + B sin θ is least at θ = atan2(−B, −A).
    let lowest = |i: usize| {
        let rail = &ball.rails()[i];
        let a = rail.point(0.0).zeta[2];
        let b = rail.point(std::f64::consts::FRAC_PI_2).zeta[2];
        (-b).atan2(-a)
    };
    let (low2, low3) = (lowest(1), lowest(2));
    let mut best = [0.0, low2, low3];
    let mut best_height = f64::INFINITY;
    for k in 0..72 {
        let theta1 = f64::from(k) * std::f64::consts::TAU / 72.0;
        let theta = balance(ball, [theta1, low2, low3]);
        let cm = ball.system_cm(&theta);
        if cm[0].abs().max(cm[1].abs()) < 1e-14 && cm[2] < best_height {
            best = theta;
            best_height = cm[2];
        }
    }
    best
}

/// Newton on the horizontal components of the system CM in (θ_2, θ_3); the
/// 2×2 Jacobian comes from two dual-number passes.
fn balance(ball: &Ball<MASSES>, start: [f64; MASSES]) -> [f64; MASSES] {
    use bvp_core::num_dual::Dual64;
    let mut theta = start;
    for _ in 0..20 {
        let mut jac = [[0.0; 2]; 2];
        let mut value = [0.0; 2];
        for (col, k) in [1usize, 2].iter().enumerate() {
            let t: [Dual64; MASSES] = std::array::from_fn(|i| {
                let d = Dual64::from_re(theta[i]);
                if i == *k {
                    d.derivative()
                } else {
                    d
                }
            });
            let cm = ball.system_cm(&t);
            for row in 0..2 {
                value[row] = cm[row].re;
                jac[row][col] = cm[row].eps;
            }
        }
        let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        if det == 0.0 || !det.is_finite() {
            break;
        }
        let d2 = (value[0] * jac[1][1] - value[1] * jac[0][1]) / det;
        let d3 = (jac[0][0] * value[1] - jac[1][0] * value[0]) / det;
        theta[1] -= d2;
        theta[2] -= d3;
        if d2.abs().max(d3.abs()) < 1e-15 {
            break;
        }
    }
    theta
}
