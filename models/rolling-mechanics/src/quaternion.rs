//! Quaternions, scalar first, with the Hamilton product (paper notes §5, `docs/paper-notes.md`), generic over
//! [`Scalar`].

use crate::vec3::{self, Vec3};
use bvp_core::Scalar;

/// A quaternion `[q_0, q_1, q_2, q_3]`, scalar part first.
pub type Quaternion<D> = [D; 4];

/// The identity versor `[1, 0, 0, 0]`.
pub fn identity<D: Scalar>() -> Quaternion<D> {
    [D::one(), D::zero(), D::zero(), D::zero()]
}

/// Hamilton product `p q`.
pub fn mul<D: Scalar>(p: Quaternion<D>, q: Quaternion<D>) -> Quaternion<D> {
    let [p0, p1, p2, p3] = p;
    let [q0, q1, q2, q3] = q;
    [
        p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3,
        p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2,
        p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1,
        p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0,
    ]
}

/// Conjugate `[q_0, -q_1, -q_2, -q_3]`.
pub fn conjugate<D: Scalar>(q: Quaternion<D>) -> Quaternion<D> {
    [q[0], -q[1], -q[2], -q[3]]
}

/// `|q|²`.
pub fn norm_squared<D: Scalar>(q: Quaternion<D>) -> D {
    q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]
}

/// Multiplicative inverse `q* / |q|²`.
///
/// The true inverse rather than the conjugate, so that (3.8) stays a rotation (and its
/// derivatives stay those of a rotation) when an integrator lets `|q|` drift from 1.
pub fn inverse<D: Scalar>(q: Quaternion<D>) -> Quaternion<D> {
    let s = norm_squared(q).recip();
    let c = conjugate(q);
    [c[0] * s, c[1] * s, c[2] * s, c[3] * s]
}

/// The pure quaternion `v^# = [0, v]` (3.6).
pub fn pure<D: Scalar>(v: Vec3<D>) -> Quaternion<D> {
    [D::zero(), v[0], v[1], v[2]]
}

/// The vector part `p^♭` (3.7).
pub fn vector_part<D: Scalar>(p: Quaternion<D>) -> Vec3<D> {
    [p[1], p[2], p[3]]
}

/// Body-to-spatial rotation `ΛY = [q Y^# q⁻¹]^♭` (3.8).
pub fn rotate<D: Scalar>(q: Quaternion<D>, y: Vec3<D>) -> Vec3<D> {
    vector_part(mul(mul(q, pure(y)), inverse(q)))
}

/// Spatial-to-body rotation `Λ⁻¹y = [q⁻¹ y^# q]^♭`.
pub fn rotate_inverse<D: Scalar>(q: Quaternion<D>, y: Vec3<D>) -> Vec3<D> {
    vector_part(mul(mul(inverse(q), pure(y)), q))
}

/// Versor kinematics `q̇ = ½ q Ω^#` (3.9), `Ω` the body angular velocity.
pub fn kinematics<D: Scalar>(q: Quaternion<D>, omega: Vec3<D>) -> Quaternion<D> {
    mul(q, pure(vec3::scale(omega, 0.5)))
}

/// The versor of a rotation by `angle` about the unit `axis`.
pub fn from_axis_angle<D: Scalar>(axis: Vec3<D>, angle: D) -> Quaternion<D> {
    let (s, c) = (angle * 0.5).sin_cos();
    let v = vec3::scale(axis, s);
    [c, v[0], v[1], v[2]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn arb_versor() -> impl Strategy<Value = Quaternion<f64>> {
        prop::array::uniform4(-1.0..1.0f64)
            .prop_filter("away from zero", |q| norm_squared(*q) > 1e-2)
            .prop_map(|q| {
                let n = norm_squared(q).sqrt();
                q.map(|c| c / n)
            })
    }

    proptest! {
        #[test]
        fn rotation_preserves_length(q in arb_versor(), y in prop::array::uniform3(-5.0..5.0f64)) {
            let ry = rotate(q, y);
            prop_assert!((vec3::norm_squared(ry) - vec3::norm_squared(y)).abs() < 1e-12);
        }

        #[test]
        fn rotate_inverse_undoes_rotate(q in arb_versor(), y in prop::array::uniform3(-5.0..5.0f64)) {
            let back = rotate_inverse(q, rotate(q, y));
            for k in 0..3 {
                prop_assert!((back[k] - y[k]).abs() < 1e-12);
            }
        }

        #[test]
        fn product_norm_is_multiplicative(p in arb_versor(), q in arb_versor()) {
            prop_assert!((norm_squared(mul(p, q)) - 1.0).abs() < 1e-12);
        }

        #[test]
        fn rotation_of_product_composes(p in arb_versor(), q in arb_versor(), y in prop::array::uniform3(-5.0..5.0f64)) {
            let lhs = rotate(mul(p, q), y);
            let rhs = rotate(p, rotate(q, y));
            for k in 0..3 {
                prop_assert!((lhs[k] - rhs[k]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn hamilton_convention() {
        let i = [0.0, 1.0, 0.0, 0.0];
        let j = [0.0, 0.0, 1.0, 0.0];
        assert_eq!(mul(i, j), [0.0, 0.0, 0.0, 1.0]);
        // A positive quarter turn about e_3 takes e_1 to e_2 (right-handed).
        let q = from_axis_angle([0.0, 0.0, 1.0], std::f64::consts::FRAC_PI_2);
        let r = rotate(q, [1.0, 0.0, 0.0]);
        assert_relative_eq!(r[0], 0.0, epsilon = 1e-15);
        assert_relative_eq!(r[1], 1.0, epsilon = 1e-15);
        assert_relative_eq!(r[2], 0.0, epsilon = 1e-15);
    }
}
