//! Mechanics of the rolling disk and ball actuated by internal point masses, after
//! V. Putkaradze and S. M. Rogers, "Numerical Simulations of a Rolling Ball Robot Actuated by
//! Internal Point Masses" (2020). Equation numbers in the documentation are the paper's.
//!
//! Every model function is written once, generically over a [`Scalar`], so that the same code
//! evaluates in `f64` and in (nested) dual numbers of `num-dual` for first and second
//! derivatives. Nested duals do not implement nalgebra's `RealField`, which is why the small
//! linear algebra of [`vec3`] and [`quaternion`] works on plain arrays.
//!
//! Sums over masses run from `i = 0`, the body itself with its constant offset `ζ_0` and no
//! rail coordinate, to `i = n` (paper notes §3, `docs/paper-notes.md`).
//!
//! ```
//! use nalgebra::{SMatrix, SVector};
//! use bvp_core::num_dual::{jacobian, DualSVec64};
//! use rolling_mechanics::{Ball, BallState, MechanicsError};
//!
//! let ball = Ball::section_3_1()?;
//! let x0 = BallState {
//!     theta: rolling_mechanics::ball::SECTION_3_1_THETA_A,
//!     theta_dot: [0.0; 3],
//!     q: [1.0, 0.0, 0.0, 0.0],
//!     omega: [0.0; 3],
//!     z: [0.0; 2],
//! };
//! // ∂f/∂x of (3.9) at u = 0, by forward-mode AD through the same generic code.
//! let (f, dfdx): (SVector<f64, 15>, SMatrix<f64, 15, 15>) = jacobian(
//!     |v: SVector<DualSVec64<15>, 15>| {
//!         let x = BallState::<_, 3>::from_slice(v.as_slice())?;
//!         let u = [0.0; 3].map(DualSVec64::from);
//!         Ok::<_, MechanicsError>(SVector::from_column_slice(&ball.dynamics(&x, &u).to_vec()))
//!     },
//!     &SVector::from_column_slice(&x0.to_vec()),
//! )?;
//! assert!(f.amax() < 1e-3);
//! assert_eq!(dfdx[(0, 3)], 1.0); // θ̇_1 drives θ_1
//! # Ok::<(), MechanicsError>(())
//! ```

#![warn(missing_docs)]

pub mod ball;
pub mod disk;
pub mod quaternion;
pub mod rail;
pub mod vec3;

pub use ball::{Ball, BallState};
pub use disk::{Disk, DiskState};
pub use rail::{CircularRail, Rail, RailPoint};

use bvp_core::Scalar;

/// Invalid model data given to a constructor, or a flat vector of the wrong length.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MechanicsError {
    /// A physical parameter that must be positive (and finite) is not.
    #[error("{what} must be positive and finite, got {value}")]
    NonPositive {
        /// Which parameter, e.g. "body mass m_0".
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A point mass is not positive (and finite); `index` counts from 1 as in the paper.
    #[error("point mass m_{index} must be positive and finite, got {value}")]
    NonPositiveMass {
        /// Paper index of the mass, 1..=n.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A parameter that must be finite is not.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// Which parameter.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A rail frame's columns are not orthonormal.
    #[error("rail frame is not orthonormal: max |B^T B - I| = {deviation:e}")]
    FrameNotOrthonormal {
        /// Largest entry of `|B^T B - I|`.
        deviation: f64,
    },
    /// A rail frame is orthonormal but a reflection.
    #[error("rail frame must be a rotation (det +1), got det = {det}")]
    FrameNotRotation {
        /// Its determinant.
        det: f64,
    },
    /// A vector that must have unit length does not.
    #[error("expected a unit vector, got |n| = {norm}")]
    NotUnitVector {
        /// Its Euclidean norm.
        norm: f64,
    },
    /// The disk's body offset `ζ_0` must lie in the `E_1`-`E_3` plane.
    #[error("disk body offset zeta_0 must have zero E_2 component, got {value}")]
    NonPlanarOffset {
        /// The `E_2` component given.
        value: f64,
    },
    /// A flat state or costate vector has the wrong length.
    #[error("flat vector has length {found}, expected {expected}")]
    WrongLength {
        /// Length required by the model.
        expected: usize,
        /// Length given.
        found: usize,
    },
}

/// The first `N` values of `x` as an array, copied in place: an array of
/// hyper-dual numbers is kilobytes, and `std::array::from_fn` moves each
/// element several times on the way. Panics if `x` is shorter, as indexing
/// it would.
pub fn first_n<D: Scalar, const N: usize>(x: &[D]) -> [D; N] {
    let mut a = [D::zero(); N];
    a.copy_from_slice(&x[..N]);
    a
}

/// Checks that a parameter is positive and finite.
fn positive(what: &'static str, value: f64) -> Result<f64, MechanicsError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(MechanicsError::NonPositive { what, value })
    }
}

/// Checks that a parameter is finite.
fn finite(what: &'static str, value: f64) -> Result<f64, MechanicsError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(MechanicsError::NonFinite { what, value })
    }
}

/// Checks every point mass `m_1..m_n`.
fn positive_masses<const N: usize>(masses: &[f64; N]) -> Result<(), MechanicsError> {
    match masses
        .iter()
        .enumerate()
        .find(|(_, m)| !(m.is_finite() && **m > 0.0))
    {
        Some((i, &value)) => Err(MechanicsError::NonPositiveMass {
            index: i + 1,
            value,
        }),
        None => Ok(()),
    }
}

/// Checks that a flat vector has the expected length.
fn check_length(expected: usize, found: usize) -> Result<(), MechanicsError> {
    if expected == found {
        Ok(())
    } else {
        Err(MechanicsError::WrongLength { expected, found })
    }
}

/// One term of the sums over `i = 0..=n`: a mass with its rail point and rail rates.
#[derive(Clone, Copy)]
struct MassPoint<D> {
    mass: f64,
    rail: RailPoint<D>,
    theta_dot: D,
    theta_ddot: D,
}

/// The body (`i = 0`, fixed at `ζ_0`) and the `n` point masses on their rails, evaluated once
/// per state: the sums over `i` reuse them rather than re-evaluate the rails in dual arithmetic.
struct MassPoints<D, const N: usize> {
    body: MassPoint<D>,
    on_rails: [MassPoint<D>; N],
}

impl<D, const N: usize> MassPoints<D, N> {
    /// The terms `i = 0..=n`, body first.
    fn iter(&self) -> impl Iterator<Item = &MassPoint<D>> {
        std::iter::once(&self.body).chain(self.on_rails.iter())
    }
}

fn mass_points<D: Scalar, R: Rail, const N: usize>(
    m0: f64,
    zeta0: [f64; 3],
    masses: &[f64; N],
    rails: &[R; N],
    theta: &[D; N],
    theta_dot: &[D; N],
    theta_ddot: &[D; N],
) -> MassPoints<D, N> {
    let body = MassPoint {
        mass: m0,
        rail: RailPoint::fixed(vec3::lift(zeta0)),
        theta_dot: D::zero(),
        theta_ddot: D::zero(),
    };
    // Filled in place: `std::array::from_fn` moves each element through its
    // wrappers several times, and a mass point in hyper-dual numbers is
    // 2.5 kB (those moves took 10 % of rolling-disk's time).
    let mut points = MassPoints {
        body,
        on_rails: [body; N],
    };
    for (i, p) in points.on_rails.iter_mut().enumerate() {
        p.mass = masses[i];
        p.rail = rails[i].point(theta[i]);
        p.theta_dot = theta_dot[i];
        p.theta_ddot = theta_ddot[i];
    }
    points
}
