//! Rails along which the point masses move, in the body frame translated to the GC.

use crate::vec3::{self, Mat3, Vec3};
use crate::{positive, MechanicsError, Scalar};

/// Tolerance on `|BᵀB - I|` and on unit lengths of user-supplied frames and normals.
const FRAME_TOLERANCE: f64 = 1e-10;

/// Frisvad's construction divides by `1 + n_z`; below this `n_z` his Listing 2 switches to a
/// fixed basis instead.
const FRISVAD_MIN_NZ: f64 = -0.9999999;

/// A point of a rail: `ζ(θ)`, `ζ'(θ)` and `ζ''(θ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailPoint<D> {
    /// Position `ζ(θ)` relative to the GC, body frame.
    pub zeta: Vec3<D>,
    /// First derivative `ζ'(θ)`.
    pub dzeta: Vec3<D>,
    /// Second derivative `ζ''(θ)`.
    pub ddzeta: Vec3<D>,
}

impl<D: Scalar> RailPoint<D> {
    /// A fixed point (no rail coordinate), e.g. the body's own centre of mass `ζ_0`.
    pub fn fixed(zeta: Vec3<D>) -> Self {
        Self {
            zeta,
            dzeta: vec3::zero(),
            ddzeta: vec3::zero(),
        }
    }
}

/// The shape `ζ(θ)` of a rail, parameterized by the mass's rail coordinate `θ`.
///
/// Implement this for any rail shape; use an enum over shapes to mix shapes in one model.
pub trait Rail {
    /// `ζ(θ)`, `ζ'(θ)` and `ζ''(θ)` in the body frame translated to the GC.
    fn point<D: Scalar>(&self, theta: D) -> RailPoint<D>;
}

/// A circular rail centred on the GC: `ζ(θ) = r B [cos θ, 0, sin θ]ᵀ` ((2.1), (3.1)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircularRail {
    radius: f64,
    frame: Mat3<f64>,
}

impl CircularRail {
    /// A rail of the given radius in the plane spanned by the first and third columns of the
    /// rotation `frame` (row-major).
    pub fn new(radius: f64, frame: Mat3<f64>) -> Result<Self, MechanicsError> {
        positive("rail radius", radius)?;
        let mut deviation = 0.0f64;
        for (i, row) in frame.iter().enumerate() {
            for (j, &entry) in row.iter().enumerate() {
                if !entry.is_finite() {
                    return Err(MechanicsError::NonFinite {
                        what: "rail frame entry",
                        value: entry,
                    });
                }
                let gram: f64 = (0..3).map(|k| frame[k][i] * frame[k][j]).sum();
                let target = if i == j { 1.0 } else { 0.0 };
                deviation = deviation.max((gram - target).abs());
            }
        }
        if deviation > FRAME_TOLERANCE {
            return Err(MechanicsError::FrameNotOrthonormal { deviation });
        }
        let det = vec3::determinant(frame);
        if det < 0.0 {
            return Err(MechanicsError::FrameNotRotation { det });
        }
        Ok(Self { radius, frame })
    }

    /// A disk rail (2.1): `B = I`, the rail lies in the `E_1`-`E_3` plane.
    pub fn planar(radius: f64) -> Result<Self, MechanicsError> {
        Self::new(radius, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    }

    /// A ball rail (3.1) whose frame is built from the unit vector `n` by
    /// [`ball_rail_frame`].
    pub fn from_normal(radius: f64, n: Vec3<f64>) -> Result<Self, MechanicsError> {
        Self::new(radius, ball_rail_frame(n)?)
    }

    /// The rail's radius `r_i`.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The rail's frame `B_i` (row-major).
    pub fn frame(&self) -> Mat3<f64> {
        self.frame
    }
}

impl Rail for CircularRail {
    fn point<D: Scalar>(&self, theta: D) -> RailPoint<D> {
        let (s, c) = theta.sin_cos();
        // Only the first and third columns of B enter, since the middle coordinate is 0. They
        // stay f64: a dual times an f64 costs a fraction of a dual times a lifted constant.
        let r = self.radius;
        let a = [0, 1, 2].map(|k| self.frame[k][0] * r);
        let b = [0, 1, 2].map(|k| self.frame[k][2] * r);
        // Written out: `map` over hyper-dual values moves each of them (224
        // bytes and more) through its wrappers.
        let along = |ca: D, cb: D| {
            [
                ca * a[0] + cb * b[0],
                ca * a[1] + cb * b[1],
                ca * a[2] + cb * b[2],
            ]
        };
        let zeta = along(c, s);
        RailPoint {
            zeta,
            dzeta: along(-s, c),
            ddzeta: [-zeta[0], -zeta[1], -zeta[2]],
        }
    }
}

/// Spherical to Cartesian coordinates `ς([φ, θ, ρ]) = ρ [cos θ cos φ, cos θ sin φ, sin θ]`
/// (3.2).
pub fn spherical_to_cartesian(v: Vec3<f64>) -> Vec3<f64> {
    let [phi, theta, rho] = v;
    [
        rho * theta.cos() * phi.cos(),
        rho * theta.cos() * phi.sin(),
        rho * theta.sin(),
    ]
}

/// Frisvad's orthonormal vectors `(b1, b2)` completing the unit vector `n`
/// (Section 4 and Listing 2 of J. R. Frisvad, "Building an orthonormal basis from a 3D unit
/// vector without normalization", the paper's reference 19).
pub fn frisvad_basis(n: Vec3<f64>) -> Result<(Vec3<f64>, Vec3<f64>), MechanicsError> {
    let norm = vec3::norm_squared(n).sqrt();
    if norm.is_nan() || (norm - 1.0).abs() > FRAME_TOLERANCE {
        return Err(MechanicsError::NotUnitVector { norm });
    }
    let [nx, ny, nz] = n;
    if nz < FRISVAD_MIN_NZ {
        return Ok(([0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]));
    }
    let a = 1.0 / (1.0 + nz);
    let b = -nx * ny * a;
    Ok(([1.0 - nx * nx * a, b, -nx], [b, 1.0 - ny * ny * a, -ny]))
}

/// The ball rail frame `B_i = [n, b2, -b1]` (columns; paper notes §1), a rotation, so that
/// `ζ(θ) = r (cos θ n - sin θ b1)`.
pub fn ball_rail_frame(n: Vec3<f64>) -> Result<Mat3<f64>, MechanicsError> {
    let (b1, b2) = frisvad_basis(n)?;
    Ok([
        [n[0], b2[0], -b1[0]],
        [n[1], b2[1], -b1[1]],
        [n[2], b2[2], -b1[2]],
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn arb_unit() -> impl Strategy<Value = Vec3<f64>> {
        (0.0..std::f64::consts::TAU, -1.0..1.0f64).prop_map(|(phi, z)| {
            let rho = (1.0 - z * z).sqrt();
            [rho * phi.cos(), rho * phi.sin(), z]
        })
    }

    proptest! {
        #[test]
        // Near n_z = -1 Frisvad's formulas lose digits as 1/(1 + n_z); keep to where they
        // are accurate to the frame tolerance.
        fn frisvad_frames_are_rotations(n in arb_unit().prop_filter("Frisvad domain", |n| n[2] > -0.999)) {
            let frame = ball_rail_frame(n).unwrap();
            prop_assert!(CircularRail::new(1.0, frame).is_ok());
            prop_assert!((vec3::determinant(frame) - 1.0).abs() < 1e-10);
            for k in 0..3 {
                prop_assert!((frame[k][0] - n[k]).abs() == 0.0);
            }
        }

        #[test]
        fn circular_rail_derivatives_match_finite_differences(
            n in arb_unit().prop_filter("Frisvad domain", |n| n[2] > -0.999),
            radius in 0.1..2.0f64,
            theta in -7.0..7.0f64,
        ) {
            let rail = CircularRail::from_normal(radius, n).unwrap();
            let p = rail.point(theta);
            let h = 1e-5;
            let (pp, pm) = (rail.point(theta + h), rail.point(theta - h));
            for k in 0..3 {
                prop_assert!(((pp.zeta[k] - pm.zeta[k]) / (2.0 * h) - p.dzeta[k]).abs() < 1e-8);
                prop_assert!(((pp.dzeta[k] - pm.dzeta[k]) / (2.0 * h) - p.ddzeta[k]).abs() < 1e-8);
            }
            prop_assert!((vec3::norm_squared(p.zeta).sqrt() - radius).abs() < 1e-12);
        }
    }

    #[test]
    fn frisvad_south_pole_is_a_rotation() {
        let frame = ball_rail_frame([0.0, 0.0, -1.0]).unwrap();
        assert_eq!(vec3::determinant(frame), 1.0);
        assert!(CircularRail::new(1.0, frame).is_ok());
    }

    #[test]
    fn planar_rail_is_paper_2_1() {
        let rail = CircularRail::planar(0.9).unwrap();
        let p = rail.point(0.3f64);
        assert_relative_eq!(p.zeta[0], 0.9 * 0.3f64.cos(), epsilon = 1e-15);
        assert_eq!(p.zeta[1], 0.0);
        assert_relative_eq!(p.zeta[2], 0.9 * 0.3f64.sin(), epsilon = 1e-15);
    }

    #[test]
    fn invalid_rails_are_rejected() {
        assert!(matches!(
            CircularRail::planar(0.0),
            Err(MechanicsError::NonPositive { .. })
        ));
        let skew = [[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(matches!(
            CircularRail::new(1.0, skew),
            Err(MechanicsError::FrameNotOrthonormal { .. })
        ));
        let mirror = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(matches!(
            CircularRail::new(1.0, mirror),
            Err(MechanicsError::FrameNotRotation { .. })
        ));
        assert!(matches!(
            CircularRail::from_normal(1.0, [0.0, 0.0, 2.0]),
            Err(MechanicsError::NotUnitVector { .. })
        ));
    }
}
