//! The rolling disk of Section 1.3 and its optimal control problem of Section 2.1.

use crate::rail::{CircularRail, Rail};
use crate::vec3::{self, Vec3};
use crate::{check_length, finite, mass_points, positive, positive_masses, MassPoints};
use crate::{first_n, MechanicsError, Scalar};

/// Table 2.1's initial rail coordinates `θ_a`: all four masses directly below the GC.
pub const SECTION_2_1_THETA_A: [f64; 4] = [-std::f64::consts::FRAC_PI_2; 4];

/// The disk's state `x = [θ, θ̇, φ, φ̇]` (2.8), `n = N` moving masses.
///
/// A costate `λ ∈ R^(2N+2)` uses the same layout, so `λ_{N+i}` pairs with `θ̇_i` and the last
/// entry with `φ̇` (the paper's `λ_{4+i}` and `λ_10` for `N = 4`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskState<D, const N: usize> {
    /// Rail coordinates `θ`.
    pub theta: [D; N],
    /// Rail rates `θ̇`.
    pub theta_dot: [D; N],
    /// Orientation `φ`, counterclockwise from `e_1` to `E_1`.
    pub phi: D,
    /// Angular rate `φ̇`; `φ̇ > 0` rolls the disk in `-e_1`.
    pub phi_dot: D,
}

impl<D: Scalar, const N: usize> DiskState<D, N> {
    /// Length of the flat vector, `2N + 2`.
    pub const DIM: usize = 2 * N + 2;

    /// Reads a flat vector ordered `[θ_1..θ_N, θ̇_1..θ̇_N, φ, φ̇]`.
    pub fn from_slice(x: &[D]) -> Result<Self, MechanicsError> {
        check_length(Self::DIM, x.len())?;
        Ok(Self {
            theta: first_n(x),
            theta_dot: first_n(&x[N..]),
            phi: x[2 * N],
            phi_dot: x[2 * N + 1],
        })
    }

    /// The flat vector `[θ_1..θ_N, θ̇_1..θ̇_N, φ, φ̇]`.
    pub fn to_vec(&self) -> Vec<D> {
        let mut v = Vec::with_capacity(Self::DIM);
        v.extend_from_slice(&self.theta);
        v.extend_from_slice(&self.theta_dot);
        v.push(self.phi);
        v.push(self.phi_dot);
        v
    }
}

/// A disk of radius `r`, mass `m_0` and polar moment of inertia `d_2`, with `N` point masses on
/// rails in the `E_1`-`E_3` plane, rolling without slipping in the `e_1`-`e_3` plane.
///
/// Only the `E_1` and `E_3` components of the rails enter the disk's equations.
#[derive(Debug, Clone, PartialEq)]
pub struct Disk<const N: usize, R: Rail = CircularRail> {
    m0: f64,
    radius: f64,
    d2: f64,
    zeta0: [f64; 3],
    g: f64,
    masses: [f64; N],
    rails: [R; N],
}

impl Disk<4, CircularRail> {
    /// The disk of Section 2.1: `m_0 = 4`, `r = 1`, `d_2 = 1`, `ζ_0 = 0`, four unit masses on
    /// concentric rails of radii `[0.9, 19/30, 11/30, 0.1]` (paper notes §4, `docs/paper-notes.md`), `g = 9.81`.
    pub fn section_2_1() -> Result<Self, MechanicsError> {
        let radii = [0.9, 19.0 / 30.0, 11.0 / 30.0, 0.1];
        let rails = [
            CircularRail::planar(radii[0])?,
            CircularRail::planar(radii[1])?,
            CircularRail::planar(radii[2])?,
            CircularRail::planar(radii[3])?,
        ];
        Self::new(4.0, 1.0, 1.0, [0.0; 3], 9.81, [1.0; 4], rails)
    }
}

impl<const N: usize, R: Rail> Disk<N, R> {
    /// Validates and builds a disk: `m_0`, `r`, `d_2` and the masses positive, `g` finite,
    /// `ζ_0` finite and in the `E_1`-`E_3` plane.
    pub fn new(
        m0: f64,
        radius: f64,
        d2: f64,
        zeta0: [f64; 3],
        g: f64,
        masses: [f64; N],
        rails: [R; N],
    ) -> Result<Self, MechanicsError> {
        positive("body mass m_0", m0)?;
        positive("disk radius r", radius)?;
        positive("polar moment of inertia d_2", d2)?;
        finite("gravity g", g)?;
        for &c in &zeta0 {
            finite("body offset zeta_0", c)?;
        }
        if zeta0[1] != 0.0 {
            return Err(MechanicsError::NonPlanarOffset { value: zeta0[1] });
        }
        positive_masses(&masses)?;
        Ok(Self {
            m0,
            radius,
            d2,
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

    /// Polar moment of inertia `d_2`.
    pub fn d2(&self) -> f64 {
        self.d2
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

    fn points<D: Scalar>(&self, x: &DiskState<D, N>, u: &[D; N]) -> MassPoints<D, N> {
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

    /// The denominator of (1.8), `d_2 + Σ m_i [(r sin φ + ζ_{i,1})² + (r cos φ + ζ_{i,3})²]`,
    /// the moment of inertia about the contact point.
    fn contact_inertia<D: Scalar>(&self, x: &DiskState<D, N>, points: &MassPoints<D, N>) -> D {
        let (s, c) = x.phi.sin_cos();
        let r = self.radius;
        points.iter().fold(D::from(self.d2), |acc, p| {
            let a = s * r + p.rail.zeta[0];
            let b = c * r + p.rail.zeta[2];
            acc + (a * a + b * b) * p.mass
        })
    }

    /// Angular acceleration `φ̈ = κ` (1.8)-(1.9), with external force `F_{e,1}` at the GC.
    pub fn phi_ddot<D: Scalar>(&self, x: &DiskState<D, N>, u: &[D; N], fe1: D) -> D {
        self.phi_ddot_at(x, &self.points(x, u), fe1)
    }

    /// [`Self::phi_ddot`] from the mass points of the state.
    fn phi_ddot_at<D: Scalar>(&self, x: &DiskState<D, N>, points: &MassPoints<D, N>, fe1: D) -> D {
        let (s, c) = x.phi.sin_cos();
        let r = self.radius;
        let w = x.phi_dot;
        let numerator = points.iter().fold(-fe1 * r, |acc, p| {
            let [z1, _, z3] = p.rail.zeta;
            let [d1, _, d3] = p.rail.dzeta;
            let [dd1, _, dd3] = p.rail.ddzeta;
            let (td, tdd) = (p.theta_dot, p.theta_ddot);
            let k = (w * w * r + self.g) * (z3 * s - z1 * c)
                + (c * r + z3) * (-w * td * d3 * 2.0 + td * td * dd1 + tdd * d1)
                - (s * r + z1) * (w * td * d1 * 2.0 + td * td * dd3 + tdd * d3);
            acc + k * p.mass
        });
        numerator / self.contact_inertia(x, points)
    }

    /// GC position `z = z_a - r (φ - φ_a)` along `e_1` (1.10).
    pub fn gc_position<D: Scalar>(&self, phi: D, z_a: f64, phi_a: f64) -> D {
        -(phi - phi_a) * self.radius + z_a
    }

    /// The per-mass brackets of (1.11)/(1.12): `(A_i, B_i)` with
    /// `A_i = -φ̈ζ_3 - φ̇²ζ_1 - 2φ̇θ̇ζ'_3 + θ̇²ζ''_1 + θ̈ζ'_1` and
    /// `B_i = φ̈ζ_1 - φ̇²ζ_3 + 2φ̇θ̇ζ'_1 + θ̇²ζ''_3 + θ̈ζ'_3`, summed with weights `m_i`.
    fn acceleration_sums<D: Scalar>(
        &self,
        x: &DiskState<D, N>,
        points: &MassPoints<D, N>,
        phi_ddot: D,
    ) -> (D, D) {
        let w = x.phi_dot;
        points.iter().fold((D::zero(), D::zero()), |(sa, sb), p| {
            let [z1, _, z3] = p.rail.zeta;
            let [d1, _, d3] = p.rail.dzeta;
            let [dd1, _, dd3] = p.rail.ddzeta;
            let (td, tdd) = (p.theta_dot, p.theta_ddot);
            let a = -phi_ddot * z3 - w * w * z1 - w * td * d3 * 2.0 + td * td * dd1 + tdd * d1;
            let b = phi_ddot * z1 - w * w * z3 + w * td * d1 * 2.0 + td * td * dd3 + tdd * d3;
            (sa + a * p.mass, sb + b * p.mass)
        })
    }

    /// Normal force magnitude `N` (1.11), external force `fe = [F_{e,1}, F_{e,3}]`.
    pub fn normal_force<D: Scalar>(&self, x: &DiskState<D, N>, u: &[D; N], fe: [D; 2]) -> D {
        let points = self.points(x, u);
        let phi_ddot = self.phi_ddot_at(x, &points, fe[0]);
        let (s, c) = x.phi.sin_cos();
        let (sa, sb) = self.acceleration_sums(x, &points, phi_ddot);
        sa * s + sb * c + self.total_mass() * self.g - fe[1]
    }

    /// Static friction `-f_s σ` (1.12) as its signed `e_1` component.
    pub fn friction<D: Scalar>(&self, x: &DiskState<D, N>, u: &[D; N], fe: [D; 2]) -> D {
        let points = self.points(x, u);
        let phi_ddot = self.phi_ddot_at(x, &points, fe[0]);
        let (s, c) = x.phi.sin_cos();
        let (sa, sb) = self.acceleration_sums(x, &points, phi_ddot);
        -(phi_ddot * (self.total_mass() * self.radius) - sa * c + sb * s + fe[0])
    }

    /// Friction ratio `f_s / N`, the least static friction coefficient that prevents slipping.
    pub fn friction_ratio<D: Scalar>(&self, x: &DiskState<D, N>, u: &[D; N], fe: [D; 2]) -> D {
        self.friction(x, u, fe).abs() / self.normal_force(x, u, fe)
    }

    /// The dynamics `ẋ = f(x, u)` (2.9) under an external force `F_{e,1}` at the GC.
    pub fn dynamics_forced<D: Scalar>(
        &self,
        x: &DiskState<D, N>,
        u: &[D; N],
        fe1: D,
    ) -> DiskState<D, N> {
        DiskState {
            theta: x.theta_dot,
            theta_dot: *u,
            phi: x.phi_dot,
            phi_dot: self.phi_ddot(x, u, fe1),
        }
    }

    /// The dynamics `ẋ = f(x, u)` (2.9) with `u = θ̈` and `F_e = 0`, as in the paper.
    pub fn dynamics<D: Scalar>(&self, x: &DiskState<D, N>, u: &[D; N]) -> DiskState<D, N> {
        self.dynamics_forced(x, u, D::zero())
    }

    /// The optimal control `θ̈ = π(x, λ)` (2.19) for the cost
    /// `L = α/2 (…)² + Σ γ_i/2 θ̈_i²` (2.15); `λ` has the state's layout, `γ_i > 0`.
    pub fn control_law<D: Scalar>(
        &self,
        x: &DiskState<D, N>,
        lambda: &DiskState<D, N>,
        gamma: &[f64; N],
    ) -> [D; N] {
        let (s, c) = x.phi.sin_cos();
        let r = self.radius;
        // The denominator does not depend on θ̈, so any control serves to evaluate it.
        let points = self.points(x, &[D::zero(); N]);
        let inertia = self.contact_inertia(x, &points);
        let weight = lambda.phi_dot / inertia;
        std::array::from_fn(|i| {
            let p = &points.on_rails[i].rail;
            let [z1, _, z3] = p.zeta;
            let [d1, _, d3] = p.dzeta;
            let dkappa = ((c * r + z3) * d1 - (s * r + z1) * d3) * self.masses[i];
            -(lambda.theta_dot[i] + weight * dkappa) / gamma[i]
        })
    }

    /// Total system centre of mass `(1/M) Σ_{i=0}^N m_i ζ_i(θ_i)` in the body frame translated
    /// to the GC (2.12).
    pub fn system_cm<D: Scalar>(&self, theta: &[D; N]) -> Vec3<D> {
        let sum = (0..N).fold(vec3::scale(vec3::lift(self.zeta0), self.m0), |acc, i| {
            let zeta = self.rails[i].point(theta[i]).zeta;
            vec3::add(acc, vec3::scale(zeta, self.masses[i]))
        });
        vec3::scale(sum, self.total_mass().recip())
    }

    /// First row of the final conditions (2.11): the `e_1` component of the system CM relative
    /// to the GC in the spatial frame, `Π(Λ̃(φ) (1/M) Σ m_i ζ_i)`; zero when the CM is on the
    /// vertical through the GC.
    pub fn final_cm_projection<D: Scalar>(&self, x: &DiskState<D, N>) -> D {
        body_to_spatial(x.phi, self.system_cm(&x.theta))[0]
    }
}

/// The body-to-spatial rotation `Λ̃(φ) Y` of (2.13).
pub fn body_to_spatial<D: Scalar>(phi: D, y: Vec3<D>) -> Vec3<D> {
    let (s, c) = phi.sin_cos();
    [c * y[0] - s * y[2], y[1], s * y[0] + c * y[2]]
}
