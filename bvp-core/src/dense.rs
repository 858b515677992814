//! Small dense kernels for the per-interval blocks, column-major, written
//! into caller-owned buffers so that assembly never allocates.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// LU factorization with partial pivoting in place (a = P L U, column-major
/// n×n). Returns the first column whose pivot is zero or non-finite.
pub(crate) fn lu_factor(a: &mut [f64], n: usize, piv: &mut [usize]) -> Result<(), usize> {
    for k in 0..n {
        let mut p = k;
        let mut best = a[k * n + k].abs();
        for i in k + 1..n {
            let v = a[k * n + i].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        piv[k] = p;
        if best == 0.0 || !best.is_finite() {
            return Err(k);
        }
        if p != k {
            for j in 0..n {
                a.swap(j * n + k, j * n + p);
            }
        }
        let inv = 1.0 / a[k * n + k];
        for i in k + 1..n {
            a[k * n + i] *= inv;
        }
        for j in k + 1..n {
            let akj = a[j * n + k];
            if akj != 0.0 {
                for i in k + 1..n {
                    a[j * n + i] -= a[k * n + i] * akj;
                }
            }
        }
    }
    Ok(())
}

/// Solves (P L U) x = b in place for `nrhs` column-major right-hand sides.
pub(crate) fn lu_solve(lu: &[f64], n: usize, piv: &[usize], b: &mut [f64], nrhs: usize) {
    for r in 0..nrhs {
        let x = &mut b[r * n..(r + 1) * n];
        for (k, p) in piv.iter().enumerate().take(n) {
            x.swap(k, *p);
        }
        for k in 0..n {
            let xk = x[k];
            if xk != 0.0 {
                for i in k + 1..n {
                    x[i] -= lu[k * n + i] * xk;
                }
            }
        }
        for k in (0..n).rev() {
            x[k] /= lu[k * n + k];
            let xk = x[k];
            if xk != 0.0 {
                for i in 0..k {
                    x[i] -= lu[k * n + i] * xk;
                }
            }
        }
    }
}

/// c ← c + alpha · a b with a m×k, b k×nc, c m×nc, all column-major.
pub(crate) fn gemm_acc(
    c: &mut [f64],
    m: usize,
    nc: usize,
    a: &[f64],
    k: usize,
    b: &[f64],
    alpha: f64,
) {
    if m == 0 || nc == 0 || k == 0 {
        return;
    }
    matmul(
        MatMut::from_column_major_slice_mut(c, m, nc),
        Accum::Add,
        MatRef::from_column_major_slice(a, m, k),
        MatRef::from_column_major_slice(b, k, nc),
        alpha,
        Par::Seq,
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn lu_solves_random_systems(n in 1usize..40, nrhs in 1usize..7, seed in 0u64..1000) {
            let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
            let mut next = || {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
            };
            let a: Vec<f64> = (0..n * n).map(|_| next()).collect();
            let x: Vec<f64> = (0..n * nrhs).map(|_| next()).collect();
            let mut b = vec![0.0; n * nrhs];
            for r in 0..nrhs {
                for j in 0..n {
                    for i in 0..n {
                        b[r * n + i] += a[j * n + i] * x[r * n + j];
                    }
                }
            }
            let mut lu = a.clone();
            let mut piv = vec![0; n];
            prop_assume!(lu_factor(&mut lu, n, &mut piv).is_ok());
            lu_solve(&lu, n, &piv, &mut b, nrhs);
            // Backward error: residual against ‖A‖·‖x‖, which rounding bounds.
            let norm_a = a.iter().fold(0.0f64, |m, v| m.max(v.abs())) * n as f64;
            for r in 0..nrhs {
                let sol = &b[r * n..(r + 1) * n];
                let norm_x = sol.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let mut residual = 0.0f64;
                for i in 0..n {
                    let ax: f64 = (0..n).map(|j| a[j * n + i] * sol[j]).sum();
                    let rhs: f64 = (0..n).map(|j| a[j * n + i] * x[r * n + j]).sum();
                    residual = residual.max((ax - rhs).abs());
                }
                prop_assert!(residual <= 1e-12 * norm_a * norm_x.max(1.0), "residual {residual}");
            }
        }
    }

    #[test]
    fn lu_reports_singular_column() {
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        let mut piv = vec![0; 2];
        assert_eq!(lu_factor(&mut a, 2, &mut piv), Err(1));
    }

    #[test]
    fn gemm_accumulates() {
        let a = [1.0, 2.0, 3.0, 4.0];
        let b = [1.0, 1.0];
        let mut c = [10.0, 20.0];
        gemm_acc(&mut c, 2, 1, &a, 2, &b, -1.0);
        assert_eq!(c, [6.0, 14.0]);
    }
}
