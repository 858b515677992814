//! Three-vectors and 3×3 matrices over plain arrays, generic over [`Scalar`].
//!
//! Matrices are row-major: `m[row][col]`.

use std::ops::Mul;

use bvp_core::Scalar;

/// A 3-vector.
pub type Vec3<D> = [D; 3];

/// A row-major 3×3 matrix.
pub type Mat3<D> = [[D; 3]; 3];

/// Lifts a constant `f64` vector into the scalar type `D`.
pub fn lift<D: Scalar>(v: [f64; 3]) -> Vec3<D> {
    v.map(D::from)
}

/// The zero vector.
pub fn zero<D: Scalar>() -> Vec3<D> {
    [D::zero(); 3]
}

/// `a + b`.
pub fn add<D: Scalar>(a: Vec3<D>, b: Vec3<D>) -> Vec3<D> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a - b`.
pub fn sub<D: Scalar>(a: Vec3<D>, b: Vec3<D>) -> Vec3<D> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `s a`, with `s` a scalar of the same type or a plain `f64` (far cheaper for duals).
pub fn scale<D: Scalar + Mul<S, Output = D>, S: Copy>(a: Vec3<D>, s: S) -> Vec3<D> {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `⟨a, b⟩`.
pub fn dot<D: Scalar>(a: Vec3<D>, b: Vec3<D>) -> D {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `|a|²`.
pub fn norm_squared<D: Scalar>(a: Vec3<D>) -> D {
    dot(a, a)
}

/// `a × b`.
pub fn cross<D: Scalar>(a: Vec3<D>, b: Vec3<D>) -> Vec3<D> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The squared hat map `v̂² = v̂ v̂` (1.4), i.e. `v vᵀ - |v|² I`.
pub fn hat_squared<D: Scalar>(v: Vec3<D>) -> Mat3<D> {
    let [v1, v2, v3] = v;
    [
        [-(v2 * v2 + v3 * v3), v1 * v2, v1 * v3],
        [v1 * v2, -(v1 * v1 + v3 * v3), v2 * v3],
        [v1 * v3, v2 * v3, -(v1 * v1 + v2 * v2)],
    ]
}

/// `a + b` for matrices.
pub fn mat_add<D: Scalar>(a: Mat3<D>, b: Mat3<D>) -> Mat3<D> {
    [add(a[0], b[0]), add(a[1], b[1]), add(a[2], b[2])]
}

/// `s a` for matrices, `s` as in [`scale`].
pub fn mat_scale<D: Scalar + Mul<S, Output = D>, S: Copy>(a: Mat3<D>, s: S) -> Mat3<D> {
    [scale(a[0], s), scale(a[1], s), scale(a[2], s)]
}

/// `m v`.
pub fn mat_vec<D: Scalar>(m: Mat3<D>, v: Vec3<D>) -> Vec3<D> {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// `det m`.
pub fn determinant<D: Scalar>(m: Mat3<D>) -> D {
    dot(m[0], cross(m[1], m[2]))
}

/// Solves `m x = b` by the adjugate (Cramer's rule).
///
/// Exact arithmetic on the dual parts, no pivoting: meant for the small, well-conditioned
/// mass matrices of the models, which are definite whenever the inertia is positive. A
/// singular `m` yields non-finite entries rather than a panic.
pub fn solve<D: Scalar>(m: Mat3<D>, b: Vec3<D>) -> Vec3<D> {
    // The columns of m⁻¹ det(m) are cross products of pairs of rows of m.
    let c0 = cross(m[1], m[2]);
    let c1 = cross(m[2], m[0]);
    let c2 = cross(m[0], m[1]);
    let det = dot(m[0], c0);
    let x = add(add(scale(c0, b[0]), scale(c1, b[1])), scale(c2, b[2]));
    scale(x, det.recip())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn arb_vec() -> impl Strategy<Value = [f64; 3]> {
        prop::array::uniform3(-3.0..3.0f64)
    }

    proptest! {
        #[test]
        fn hat_squared_is_double_cross(v in arb_vec(), w in arb_vec()) {
            let lhs = mat_vec(hat_squared(v), w);
            let rhs = cross(v, cross(v, w));
            for k in 0..3 {
                prop_assert!((lhs[k] - rhs[k]).abs() < 1e-12);
            }
        }

        #[test]
        fn solve_inverts_diagonally_dominant(a in prop::array::uniform3(arb_vec()), b in arb_vec()) {
            let mut m = a;
            for (k, row) in m.iter_mut().enumerate() {
                row[k] += 10.0;
            }
            let x = solve(m, b);
            let back = mat_vec(m, x);
            for k in 0..3 {
                prop_assert!((back[k] - b[k]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn cross_is_right_handed() {
        assert_eq!(cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
        assert_relative_eq!(
            determinant([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
            1.0
        );
    }
}
