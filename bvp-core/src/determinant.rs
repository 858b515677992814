//! The determinant of a Newton matrix, kept as a sign and the logarithm of
//! its magnitude so that it neither overflows nor underflows on meshes of
//! any size.
//!
//! The collocation system's determinant is the product of the interior
//! stage blocks' determinants and the condensed matrix's (the stages of an
//! interval appear only in that interval's rows, so condensation is a Schur
//! complement). Its sign is what continuation reads: along a branch it
//! changes where the bordered problem is singular (a branch point, or a
//! turning point of the bordering hyperplanes), and nowhere else.

use serde::{Deserialize, Serialize};

/// A nonzero determinant as `sign · exp(log_abs)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Determinant {
    /// −1 or +1.
    pub sign: i8,
    /// ln |det|.
    pub log_abs: f64,
}

impl Default for Determinant {
    fn default() -> Self {
        Self::ONE
    }
}

impl Determinant {
    /// The determinant of an empty product.
    pub const ONE: Determinant = Determinant {
        sign: 1,
        log_abs: 0.0,
    };

    /// Multiplies by a nonzero factor.
    pub(crate) fn times(&mut self, factor: f64) {
        if factor < 0.0 {
            self.sign = -self.sign;
        }
        self.log_abs += factor.abs().ln();
    }

    /// Multiplies by −1 (a row swap, or a column permutation of odd parity).
    pub(crate) fn negate(&mut self) {
        self.sign = -self.sign;
    }

    /// Multiplies by the determinant of an n×n LU factorization in place
    /// (column-major, U on and above the diagonal) with the row swaps
    /// `piv` (row k was swapped with row piv[k]).
    pub(crate) fn times_lu(&mut self, lu: &[f64], n: usize, piv: &[usize]) {
        for (k, &p) in piv.iter().enumerate().take(n) {
            if p != k {
                self.negate();
            }
            self.times(lu[k * n + k]);
        }
    }

    /// The product of two determinants.
    pub fn product(self, other: Determinant) -> Determinant {
        Determinant {
            sign: self.sign * other.sign,
            log_abs: self.log_abs + other.log_abs,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dense::lu_factor;

    /// The determinant of a 3×3 matrix by LU against the rule of Sarrus,
    /// for matrices whose factorization swaps rows.
    #[test]
    fn lu_determinant_matches_the_rule_of_sarrus() {
        let mats: [[f64; 9]; 3] = [
            [0.0, 2.0, 1.0, 3.0, -1.0, 4.0, 1.0, 5.0, -2.0],
            [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0],
            [2.0, -1.0, 0.5, 7.0, 3.0, -4.0, -1.0, 2.0, 9.0],
        ];
        for m in mats {
            // Column-major a[c * 3 + r].
            let a = |r: usize, c: usize| m[c * 3 + r];
            let sarrus = a(0, 0) * a(1, 1) * a(2, 2)
                + a(0, 1) * a(1, 2) * a(2, 0)
                + a(0, 2) * a(1, 0) * a(2, 1)
                - a(0, 2) * a(1, 1) * a(2, 0)
                - a(0, 0) * a(1, 2) * a(2, 1)
                - a(0, 1) * a(1, 0) * a(2, 2);
            let mut lu = m;
            let mut piv = [0usize; 3];
            assert!(lu_factor(&mut lu, 3, &mut piv).is_ok());
            let mut det = Determinant::ONE;
            det.times_lu(&lu, 3, &piv);
            let value = f64::from(det.sign) * det.log_abs.exp();
            assert!(
                (value - sarrus).abs() < 1e-12 * sarrus.abs(),
                "{value} vs {sarrus}"
            );
        }
    }
}
