//! The rolling ball of Section 1.2 and its optimal control problem of Section 3.1.

use crate::quaternion::{self, Quaternion};
use crate::rail::{spherical_to_cartesian, CircularRail, Rail};
use crate::vec3::{self, Mat3, Vec3};
use crate::{check_length, finite, mass_points, positive, positive_masses, MassPoint, MassPoints};
use crate::{first_n, MechanicsError, Scalar};

/// Table 3.4's initial rail coordinates `θ_a`, which put the system CM on the vertical through
/// the GC (paper notes §1, `docs/paper-notes.md`).
pub const SECTION_3_1_THETA_A: [f64; 3] = [0.0, 2.0369, 0.7044];

/// The ball's state `x = [θ, θ̇, q, Ω, z]` (3.5), `n = N` moving masses.
///
/// A costate `λ ∈ R^(2N+9)` uses the same layout, so `λ_{N+i}` pairs with `θ̇_i` and `λ_Ω` with
/// `Ω` (the paper's `λ_{3+i}` and `λ_{11..13}` for `N = 3`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallState<D, const N: usize> {
    /// Rail coordinates `θ`.
    pub theta: [D; N],
    /// Rail rates `θ̇`.
    pub theta_dot: [D; N],
    /// Orientation versor `q`, scalar first.
    pub q: Quaternion<D>,
    /// Body angular velocity `Ω`.
    pub omega: Vec3<D>,
    /// Spatial `e_1`-`e_2` position `z` of the GC.
    pub z: [D; 2],
}

impl<D: Scalar, const N: usize> BallState<D, N> {
    /// Length of the flat vector, `2N + 9`.
    pub const DIM: usize = 2 * N + 9;

    /// Reads a flat vector ordered `[θ_1..θ_N, θ̇_1..θ̇_N, q_0..q_3, Ω_1..Ω_3, z_1, z_2]`.
    pub fn from_slice(x: &[D]) -> Result<Self, MechanicsError> {
        check_length(Self::DIM, x.len())?;
        let o = 2 * N;
        Ok(Self {
            theta: first_n(x),
            theta_dot: first_n(&x[N..]),
            q: first_n(&x[o..]),
            omega: first_n(&x[o + 4..]),
            z: [x[o + 7], x[o + 8]],
        })
    }

    /// The flat vector `[θ_1..θ_N, θ̇_1..θ̇_N, q_0..q_3, Ω_1..Ω_3, z_1, z_2]`.
    pub fn to_vec(&self) -> Vec<D> {
        let mut v = Vec::with_capacity(Self::DIM);
        v.extend_from_slice(&self.theta);
        v.extend_from_slice(&self.theta_dot);
        v.extend_from_slice(&self.q);
        v.extend_from_slice(&self.omega);
        v.extend_from_slice(&self.z);
        v
    }
}

/// A ball of radius `r`, mass `m_0` and principal moments `d`, with `N` point masses on rails,
/// rolling without slipping on a horizontal plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Ball<const N: usize, R: Rail = CircularRail> {
    m0: f64,
    radius: f64,
    inertia: [f64; 3],
    zeta0: [f64; 3],
    g: f64,
    masses: [f64; N],
    rails: [R; N],
}

impl Ball<3, CircularRail> {
    /// The ball of Section 3.1: `m_0 = 4`, `r = 1`, `d = [1, 1, 1]`, `ζ_0 = 0`, three unit
    /// masses on rails of radii `[0.95, 0.9, 0.85]` with normals `ς(v_i)` of (3.3) and frames
    /// of paper notes §1, `g = 9.81`.
    pub fn section_3_1() -> Result<Self, MechanicsError> {
        use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
        let v = [
            [0.0, 0.0, 1.0],
            [FRAC_PI_2, 0.0, 1.0],
            [FRAC_PI_4, FRAC_PI_4, 1.0],
        ];
        let radii = [0.95, 0.9, 0.85];
        let rails = [
            CircularRail::from_normal(radii[0], spherical_to_cartesian(v[0]))?,
            CircularRail::from_normal(radii[1], spherical_to_cartesian(v[1]))?,
            CircularRail::from_normal(radii[2], spherical_to_cartesian(v[2]))?,
        ];
        Self::new(4.0, 1.0, [1.0; 3], [0.0; 3], 9.81, [1.0; 3], rails)
    }
}

impl<const N: usize, R: Rail> Ball<N, R> {
    /// Validates and builds a ball: `m_0`, `r`, the principal moments `d_1..d_3` and the masses
    /// positive, `g` and `ζ_0` finite.
    ///
    /// Positive moments make the mass matrix `Σ m_i ŝ_i² - 𝕀` of (1.3) negative definite in
    /// every state, so it is never singular.
    pub fn new(
        m0: f64,
        radius: f64,
        inertia: [f64; 3],
        zeta0: [f64; 3],
        g: f64,
        masses: [f64; N],
        rails: [R; N],
    ) -> Result<Self, MechanicsError> {
        positive("body mass m_0", m0)?;
        positive("ball radius r", radius)?;
        for &d in &inertia {
            positive("principal moment of inertia", d)?;
        }
        finite("gravity g", g)?;
        for &c in &zeta0 {
            finite("body offset zeta_0", c)?;
        }
        positive_masses(&masses)?;
        Ok(Self {
            m0,
            radius,
            inertia,
            zeta0,
            g,
            masses,
            rails,
        })
    }

    /// Body mass `m_0`.
    pub fn m0(&self) -> f64 {
        self.m0
    }

    /// Radius `r`.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Principal moments of inertia `[d_1, d_2, d_3]` of `m_0`.
    pub fn inertia(&self) -> [f64; 3] {
        self.inertia
    }

    /// Body offset `ζ_0` from the GC to the body's centre of mass.
    pub fn zeta0(&self) -> [f64; 3] {
        self.zeta0
    }

    /// Gravitational acceleration `g`.
    pub fn g(&self) -> f64 {
        self.g
    }

    /// Point masses `m_1..m_N`.
    pub fn masses(&self) -> &[f64; N] {
        &self.masses
    }

    /// Rails `ζ_1..ζ_N`.
    pub fn rails(&self) -> &[R; N] {
        &self.rails
    }

    /// Total mass `M = Σ_{i=0}^N m_i`.
    pub fn total_mass(&self) -> f64 {
        self.m0 + self.masses.iter().sum::<f64>()
    }

    fn points<D: Scalar>(&self, x: &BallState<D, N>, u: &[D; N]) -> MassPoints<D, N> {
        mass_points(
            self.m0,
            self.zeta0,
            &self.masses,
            &self.rails,
            &x.theta,
            &x.theta_dot,
            u,
        )
    }

    /// The mass matrix `Σ_{i=0}^N m_i ŝ_i² - 𝕀` of (1.3) (and (3.26)), `s_i = rΓ + ζ_i`.
    fn mass_matrix<D: Scalar>(&self, points: &MassPoints<D, N>, gamma: Vec3<D>) -> Mat3<D> {
        let r_gamma = vec3::scale(gamma, self.radius);
        let minus_inertia = [
            [D::from(-self.inertia[0]), D::zero(), D::zero()],
            [D::zero(), D::from(-self.inertia[1]), D::zero()],
            [D::zero(), D::zero(), D::from(-self.inertia[2])],
        ];
        points.iter().fold(minus_inertia, |acc, p| {
            let s = vec3::add(r_gamma, p.rail.zeta);
            vec3::mat_add(acc, vec3::mat_scale(vec3::hat_squared(s), p.mass))
        })
    }

    /// `Ω × (Ω × ζ_i + 2θ̇_i ζ'_i) + θ̇_i² ζ''_i + θ̈_i ζ'_i`, the part of mass `i`'s acceleration
    /// shared by (1.3), (1.6) and (1.7).
    fn rail_acceleration<D: Scalar>(omega: Vec3<D>, p: &MassPoint<D>) -> Vec3<D> {
        let td = p.theta_dot;
        let inner = vec3::add(
            vec3::cross(omega, p.rail.zeta),
            vec3::scale(p.rail.dzeta, td * 2.0),
        );
        vec3::add(
            vec3::cross(omega, inner),
            vec3::add(
                vec3::scale(p.rail.ddzeta, td * td),
                vec3::scale(p.rail.dzeta, p.theta_ddot),
            ),
        )
    }

    /// Body angular acceleration `Ω̇` (1.3) with external force `fe` (spatial frame) at the GC.
    pub fn omega_dot<D: Scalar>(&self, x: &BallState<D, N>, u: &[D; N], fe: Vec3<D>) -> Vec3<D> {
        self.omega_dot_in_gravity(x, u, fe, D::from(self.g))
    }

    /// `Ω̇` (1.3) under gravity `g` instead of the ball's own (a homotopy in
    /// g starts from the neutral g = 0, where every rest state is an
    /// equilibrium).
    pub fn omega_dot_in_gravity<D: Scalar>(
        &self,
        x: &BallState<D, N>,
        u: &[D; N],
        fe: Vec3<D>,
        g: D,
    ) -> Vec3<D> {
        self.omega_dot_at(x, &self.points(x, u), fe, g, vec3::zero())
    }

    /// [`Self::omega_dot_in_gravity`] from the mass points of the state, with an external
    /// torque `torque` (spatial frame) on the body as well.
    fn omega_dot_at<D: Scalar>(
        &self,
        x: &BallState<D, N>,
        points: &MassPoints<D, N>,
        fe: Vec3<D>,
        g: D,
        torque: Vec3<D>,
    ) -> Vec3<D> {
        let gamma = gamma(x.q);
        let r = self.radius;
        let omega = x.omega;
        let i_omega: Vec3<D> = std::array::from_fn(|k| omega[k] * self.inertia[k]);
        let fe_body = quaternion::rotate_inverse(x.q, fe);
        let g_gamma = vec3::scale(gamma, g);
        // The balance is written for minus the angular momentum about the contact point (the
        // mass matrix is minus the inertia there), so a torque enters with a minus sign.
        let rhs0 = vec3::sub(
            vec3::add(
                vec3::cross(omega, i_omega),
                vec3::scale(vec3::cross(fe_body, gamma), r),
            ),
            quaternion::rotate_inverse(x.q, torque),
        );
        let r_gamma = vec3::scale(gamma, r);
        let rhs = points.iter().fold(rhs0, |acc, p| {
            let s = vec3::add(r_gamma, p.rail.zeta);
            let a = vec3::add(g_gamma, Self::rail_acceleration(omega, p));
            vec3::add(acc, vec3::scale(vec3::cross(s, a), p.mass))
        });
        vec3::solve(self.mass_matrix(points, gamma), rhs)
    }

    /// `Σ m_i [Ω̇ × s_i + Ω × (Ω × ζ_i + 2θ̇_i ζ'_i) + θ̇_i² ζ''_i + θ̈_i ζ'_i]`, the body-frame
    /// rate of change of the system's spatial momentum, in (1.6) and (1.7).
    fn momentum_rate<D: Scalar>(&self, x: &BallState<D, N>, u: &[D; N], fe: Vec3<D>) -> Vec3<D> {
        let points = self.points(x, u);
        let omega_dot = self.omega_dot_at(x, &points, fe, D::from(self.g), vec3::zero());
        let r_gamma = vec3::scale(gamma(x.q), self.radius);
        points.iter().fold(vec3::zero(), |acc, p| {
            let s = vec3::add(r_gamma, p.rail.zeta);
            let a = vec3::add(
                vec3::cross(omega_dot, s),
                Self::rail_acceleration(x.omega, p),
            );
            vec3::add(acc, vec3::scale(a, p.mass))
        })
    }

    /// Normal force magnitude `N` (1.6), external force `fe` in the spatial frame.
    pub fn normal_force<D: Scalar>(&self, x: &BallState<D, N>, u: &[D; N], fe: Vec3<D>) -> D {
        let p_dot = self.momentum_rate(x, u, fe);
        vec3::dot(p_dot, gamma(x.q)) + self.total_mass() * self.g - fe[2]
    }

    /// Static friction `-f_s σ` (1.7), spatial `e_1`-`e_2` components.
    pub fn friction<D: Scalar>(&self, x: &BallState<D, N>, u: &[D; N], fe: Vec3<D>) -> [D; 2] {
        let spatial = quaternion::rotate(x.q, self.momentum_rate(x, u, fe));
        [spatial[0] - fe[0], spatial[1] - fe[1]]
    }

    /// Friction ratio `f_s / N`, the least static friction coefficient that prevents slipping.
    ///
    /// `f_s = |friction|` is not differentiable where the friction vanishes.
    pub fn friction_ratio<D: Scalar>(&self, x: &BallState<D, N>, u: &[D; N], fe: Vec3<D>) -> D {
        let [f1, f2] = self.friction(x, u, fe);
        (f1 * f1 + f2 * f2).sqrt() / self.normal_force(x, u, fe)
    }

    /// GC velocity `ż = ((ΛΩ) × r e_3)_{12} = r [ω_2, -ω_1]`, `ω = ΛΩ` ((1.3), paper notes §5).
    pub fn gc_velocity<D: Scalar>(&self, q: Quaternion<D>, omega: Vec3<D>) -> [D; 2] {
        let w = quaternion::rotate(q, omega);
        [w[1] * self.radius, -w[0] * self.radius]
    }

    /// The dynamics `ẋ = f(x, u)` (3.9) under an external force `fe` (spatial frame) at the GC.
    pub fn dynamics_forced<D: Scalar>(
        &self,
        x: &BallState<D, N>,
        u: &[D; N],
        fe: Vec3<D>,
    ) -> BallState<D, N> {
        BallState {
            theta: x.theta_dot,
            theta_dot: *u,
            q: quaternion::kinematics(x.q, x.omega),
            omega: self.omega_dot(x, u, fe),
            z: self.gc_velocity(x.q, x.omega),
        }
    }

    /// The dynamics (3.9) with `F_e = 0` under gravity `g`.
    pub fn dynamics_in_gravity<D: Scalar>(
        &self,
        x: &BallState<D, N>,
        u: &[D; N],
        g: D,
    ) -> BallState<D, N> {
        self.dynamics_with_torque(x, u, g, vec3::zero())
    }

    /// The dynamics (3.9) with `F_e = 0` under gravity `g` and an external torque `torque`
    /// (spatial frame) on the body, which the paper's ball does not have.
    ///
    /// Internal forces cannot change the system's angular momentum about the contact point,
    /// and at rest neither gravity (its moment is horizontal) nor the moving contact point
    /// (the transport term is quadratic in the velocities) changes its vertical component: the
    /// linearization about a rest state cannot spin the ball about the vertical. A vertical
    /// torque can, which is what the spin-assisted start homotopy uses it for.
    pub fn dynamics_with_torque<D: Scalar>(
        &self,
        x: &BallState<D, N>,
        u: &[D; N],
        g: D,
        torque: Vec3<D>,
    ) -> BallState<D, N> {
        BallState {
            theta: x.theta_dot,
            theta_dot: *u,
            q: quaternion::kinematics(x.q, x.omega),
            omega: self.omega_dot_at(x, &self.points(x, u), vec3::zero(), g, torque),
            z: self.gc_velocity(x.q, x.omega),
        }
    }

    /// `∂(λ_Ω · Ω̇)/∂T`, the gradient of the costate-weighted angular acceleration with
    /// respect to an external torque `T` in the spatial frame (see
    /// [`Self::dynamics_with_torque`]): `-Λ A⁻¹ λ_Ω` with `A` the symmetric mass matrix of (1.3).
    /// The optimal torque for a cost `γ_T/2 |T|²` is minus this over `γ_T`.
    pub fn torque_sensitivity<D: Scalar>(
        &self,
        x: &BallState<D, N>,
        lambda_omega: Vec3<D>,
    ) -> Vec3<D> {
        let points = self.points(x, &[D::zero(); N]);
        let w = vec3::solve(self.mass_matrix(&points, gamma(x.q)), lambda_omega);
        vec3::scale(quaternion::rotate(x.q, w), -1.0)
    }

    /// The dynamics `ẋ = f(x, u)` (3.9) with `u = θ̈` and `F_e = 0`, as in the paper.
    pub fn dynamics<D: Scalar>(&self, x: &BallState<D, N>, u: &[D; N]) -> BallState<D, N> {
        self.dynamics_forced(x, u, vec3::zero())
    }

    /// The optimal control `θ̈ = π(x, λ)` (3.26) for the cost `L = Σ γ_i/2 θ̈_i² + (terms
    /// free of u)` (3.15); `λ` has the state's layout, `γ_i > 0`.
    pub fn control_law<D: Scalar>(
        &self,
        x: &BallState<D, N>,
        lambda: &BallState<D, N>,
        gamma: &[f64; N],
    ) -> [D; N] {
        self.control_law_weighted(x, lambda, gamma).0
    }

    /// [`Self::control_law`] and [`Self::torque_sensitivity`] of `λ_Ω` together, from one
    /// evaluation of the rail points and one solve with the mass matrix.
    pub fn control_law_and_torque_sensitivity<D: Scalar>(
        &self,
        x: &BallState<D, N>,
        lambda: &BallState<D, N>,
        gamma: &[f64; N],
    ) -> ([D; N], Vec3<D>) {
        let (pi, w) = self.control_law_weighted(x, lambda, gamma);
        (pi, vec3::scale(quaternion::rotate(x.q, w), -1.0))
    }

    /// π (3.26) and `A⁻¹ λ_Ω`, the solve it is built on.
    fn control_law_weighted<D: Scalar>(
        &self,
        x: &BallState<D, N>,
        lambda: &BallState<D, N>,
        gamma: &[f64; N],
    ) -> ([D; N], Vec3<D>) {
        let gam = self::gamma(x.q);
        // The mass matrix is symmetric, so λ_Ωᵀ A⁻¹ v = (A⁻¹ λ_Ω) · v with one solve for all i.
        let points = self.points(x, &[D::zero(); N]);
        let w = vec3::solve(self.mass_matrix(&points, gam), lambda.omega);
        let r_gamma = vec3::scale(gam, self.radius);
        let pi = std::array::from_fn(|i| {
            let p = &points.on_rails[i].rail;
            let s = vec3::add(r_gamma, p.zeta);
            let b = vec3::scale(vec3::cross(s, p.dzeta), self.masses[i]);
            -(lambda.theta_dot[i] + vec3::dot(w, b)) / gamma[i]
        });
        (pi, w)
    }

    /// Total system centre of mass `(1/M) Σ_{i=0}^N m_i ζ_i(θ_i)` in the body frame translated
    /// to the GC (3.12).
    pub fn system_cm<D: Scalar>(&self, theta: &[D; N]) -> Vec3<D> {
        let sum = (0..N).fold(vec3::scale(vec3::lift(self.zeta0), self.m0), |acc, i| {
            let zeta = self.rails[i].point(theta[i]).zeta;
            vec3::add(acc, vec3::scale(zeta, self.masses[i]))
        });
        vec3::scale(sum, self.total_mass().recip())
    }

    /// First two rows of the final conditions (3.11): the `e_1`-`e_2` components of the system
    /// CM relative to the GC in the spatial frame (3.13); zero when the CM is on the vertical
    /// through the GC.
    pub fn final_cm_projection<D: Scalar>(&self, x: &BallState<D, N>) -> [D; 2] {
        let cm = quaternion::rotate(x.q, self.system_cm(&x.theta));
        [cm[0], cm[1]]
    }
}

/// The spatial vertical in the body frame, `Γ = Λ⁻¹ e_3` (Section 1.2).
pub fn gamma<D: Scalar>(q: Quaternion<D>) -> Vec3<D> {
    quaternion::rotate_inverse(q, [D::zero(), D::zero(), D::one()])
}
