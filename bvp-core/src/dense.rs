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
///
/// Four right-hand sides at a time share each pass over a column of L and
/// U; every entry still receives its updates in the order of a solve one
/// column at a time (and a zero multiplier still skips its column's
/// update), so the result is the same bit for bit.
pub(crate) fn lu_solve(lu: &[f64], n: usize, piv: &[usize], b: &mut [f64], nrhs: usize) {
    let b = &mut b[..n * nrhs];
    for x in b.chunks_exact_mut(n) {
        for (k, p) in piv.iter().enumerate().take(n) {
            x.swap(k, *p);
        }
    }
    let mut quads = b.chunks_exact_mut(4 * n);
    for quad in &mut quads {
        let (x0, rest) = quad.split_at_mut(n);
        let (x1, rest) = rest.split_at_mut(n);
        let (x2, x3) = rest.split_at_mut(n);
        solve_four(lu, n, [x0, x1, x2, x3]);
    }
    for x in quads.into_remainder().chunks_exact_mut(n) {
        solve_one(lu, n, x);
    }
}

/// x ← U⁻¹ L⁻¹ x for one permuted right-hand side.
fn solve_one(lu: &[f64], n: usize, x: &mut [f64]) {
    for k in 0..n {
        eliminate(&lu[k * n + k + 1..(k + 1) * n], x[k], &mut x[k + 1..]);
    }
    for k in (0..n).rev() {
        x[k] /= lu[k * n + k];
        let (head, tail) = x.split_at_mut(k);
        eliminate(&lu[k * n..k * n + k], tail[0], head);
    }
}

/// [`solve_one`] for four right-hand sides at once.
fn solve_four(lu: &[f64], n: usize, x: [&mut [f64]; 4]) {
    let [x0, x1, x2, x3] = x;
    for k in 0..n {
        let col = &lu[k * n + k + 1..(k + 1) * n];
        let xk = [x0[k], x1[k], x2[k], x3[k]];
        let (t0, t1, t2, t3) = (
            &mut x0[k + 1..],
            &mut x1[k + 1..],
            &mut x2[k + 1..],
            &mut x3[k + 1..],
        );
        eliminate_four(col, xk, [t0, t1, t2, t3]);
    }
    for k in (0..n).rev() {
        let d = lu[k * n + k];
        x0[k] /= d;
        x1[k] /= d;
        x2[k] /= d;
        x3[k] /= d;
        let col = &lu[k * n..k * n + k];
        let xk = [x0[k], x1[k], x2[k], x3[k]];
        eliminate_four(
            col,
            xk,
            [&mut x0[..k], &mut x1[..k], &mut x2[..k], &mut x3[..k]],
        );
    }
}

/// x ← x − col·xk, skipped for xk = 0 (which would only flip signs of zeros).
fn eliminate(col: &[f64], xk: f64, x: &mut [f64]) {
    if xk != 0.0 {
        for (xi, l) in x.iter_mut().zip(col) {
            *xi -= l * xk;
        }
    }
}

/// [`eliminate`] on four right-hand sides, fused when no multiplier is zero.
fn eliminate_four(col: &[f64], xk: [f64; 4], x: [&mut [f64]; 4]) {
    let [x0, x1, x2, x3] = x;
    if xk.iter().all(|&v| v != 0.0) {
        let rows = x0
            .iter_mut()
            .zip(x1.iter_mut())
            .zip(x2.iter_mut())
            .zip(x3.iter_mut());
        for ((((a, b), c), d), l) in rows.zip(col) {
            *a -= l * xk[0];
            *b -= l * xk[1];
            *c -= l * xk[2];
            *d -= l * xk[3];
        }
    } else {
        eliminate(col, xk[0], x0);
        eliminate(col, xk[1], x1);
        eliminate(col, xk[2], x2);
        eliminate(col, xk[3], x3);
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
    clear_upper_simd_state();
}

/// Returns the AVX registers' upper halves to their initial (zero) state
/// after a call into faer's matrix kernels.
///
/// faer's x86 matrix-multiply kernels (the assembly of its
/// `private-gemm-x86` dependency, reached by the larger products only)
/// return without `vzeroupper`. Until something clears it, the dirty upper
/// state makes every legacy-SSE instruction after it pay a transition
/// penalty, in glibc's `sincos` called from Rust and in plain SSE
/// arithmetic, which slows the problem evaluations that follow a
/// condensation on the same thread (docs/performance.md). Code built for
/// x86-64-v3 (this workspace's default, VEX-encoded) pays no penalty; the
/// call keeps portable builds fast. A no-op off x86-64 and
/// on CPUs without AVX.
#[inline]
pub(crate) fn clear_upper_simd_state() {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX (checked above), the only requirement of
        // `vzeroupper`; it zeroes bits 128 and up of ymm0-15 / zmm0-15 and
        // keeps the low 128 bits, the only ones the SSE code of this
        // workspace uses.
        unsafe { std::arch::x86_64::_mm256_zeroupper() }
    }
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

    proptest! {
        /// Blocking four right-hand sides changes no bit: each column
        /// solved alone gives the same values, zeros in the right-hand
        /// sides (the skipped updates) included.
        #[test]
        fn blocked_solve_equals_column_solves(n in 1usize..30, nrhs in 1usize..11, seed in 0u64..1000, zeros in 0usize..4) {
            let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(7);
            let mut next = || {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
            };
            let mut lu: Vec<f64> = (0..n * n).map(|_| next()).collect();
            let mut piv = vec![0; n];
            prop_assume!(lu_factor(&mut lu, n, &mut piv).is_ok());
            let mut b: Vec<f64> = (0..n * nrhs).map(|_| next()).collect();
            for z in 0..zeros.min(n * nrhs) {
                b[(z * 7) % (n * nrhs)] = 0.0;
            }
            let mut one_by_one = b.clone();
            for x in one_by_one.chunks_exact_mut(n) {
                lu_solve(&lu, n, &piv, x, 1);
            }
            lu_solve(&lu, n, &piv, &mut b, nrhs);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(&b), bits(&one_by_one));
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

    /// After `gemm_acc` on blocks large enough for faer's assembly kernels,
    /// the AVX upper state is back in its initial configuration: bits 2
    /// (upper halves of ymm0-15) and 6 (upper halves of zmm0-15) of
    /// XINUSE, read by `xgetbv` with ecx = 1, are clear.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn gemm_leaves_avx_upper_state_clean() {
        use std::arch::x86_64::{__cpuid_count, _xgetbv};
        if !std::arch::is_x86_feature_detected!("avx") {
            eprintln!("skipped: no AVX, so no upper state to leave dirty");
            return;
        }
        // cpuid leaf 0xD, sub-leaf 1, eax bit 2: xgetbv with ecx = 1.
        let xgetbv1 = __cpuid_count(0xD, 1).eax & 0b100 != 0;
        if !xgetbv1 {
            eprintln!("skipped: xgetbv cannot read XINUSE on this CPU");
            return;
        }
        let m = 64;
        let a = vec![0.5; m * m];
        let b = vec![0.25; m * m];
        let mut c = vec![1.0; m * m];
        gemm_acc(&mut c, m, m, &a, m, &b, -1.0);
        // Read at once, before other code (vectorized in AVX builds) runs.
        // SAFETY: XSAVE and xgetbv with ecx = 1 are supported (checked).
        let in_use = unsafe { _xgetbv(1) };
        assert!(c.iter().all(|&v| v == 1.0 - 0.125 * m as f64));
        assert_eq!(in_use & 0b100_0100, 0, "XINUSE = {in_use:#b}");
    }
}
