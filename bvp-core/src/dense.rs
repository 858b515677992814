//! Small dense kernels for the per-interval blocks, column-major, written
//! into caller-owned buffers so that assembly never allocates.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// LU factorization with partial pivoting in place (a = P L U, column-major
/// n×n). Returns the first column whose pivot is zero or non-finite.
pub(crate) fn lu_factor(a: &mut [f64], n: usize, piv: &mut [usize]) -> Result<(), usize> {
    panel_lu(a, n, n, piv, |_, _| ()).map_err(|(k, _)| k)
}

/// LU with partial pivoting in place of the column-major `rows`×`cols`
/// panel (rows ≥ cols), as LAPACK's unblocked getrf: per column k the
/// pivot among rows k.., that row swapped with row k across the panel,
/// the multipliers below the pivot, the update of the columns after it.
/// `on_pivot(swapped, pivot)` sees every pivot after its swap. The error
/// is the first column whose pivot is zero or non-finite, with that pivot.
pub(crate) fn panel_lu(
    a: &mut [f64],
    rows: usize,
    cols: usize,
    piv: &mut [usize],
    mut on_pivot: impl FnMut(bool, f64),
) -> Result<(), (usize, f64)> {
    let a = &mut a[..rows * cols];
    for k in 0..cols {
        let mut p = k;
        let mut best = a[k * rows + k].abs();
        for (i, v) in a[k * rows..(k + 1) * rows].iter().enumerate().skip(k + 1) {
            if v.abs() > best {
                best = v.abs();
                p = i;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return Err((k, best));
        }
        piv[k] = p;
        if p != k {
            for column in a.chunks_exact_mut(rows) {
                column.swap(k, p);
            }
        }
        on_pivot(p != k, a[k * rows + k]);
        // Columns as slices, so that the updates are bounds-check free and
        // vectorize.
        let (done, rest) = a.split_at_mut((k + 1) * rows);
        let pivot_column = &mut done[k * rows..];
        let inv = 1.0 / pivot_column[k];
        for v in &mut pivot_column[k + 1..] {
            *v *= inv;
        }
        let multipliers = &pivot_column[k + 1..];
        for column in rest.chunks_exact_mut(rows) {
            let akj = column[k];
            if akj != 0.0 {
                for (v, l) in column[k + 1..].iter_mut().zip(multipliers) {
                    *v -= l * akj;
                }
            }
        }
    }
    Ok(())
}

/// Solves (P L U) x = b in place for one right-hand side, by a column
/// sweep of L, then of U.
pub(crate) fn lu_solve(lu: &[f64], n: usize, piv: &[usize], x: &mut [f64]) {
    let x = &mut x[..n];
    for (k, p) in piv.iter().enumerate().take(n) {
        x.swap(k, *p);
    }
    for k in 0..n {
        eliminate(&lu[k * n + k + 1..(k + 1) * n], x[k], &mut x[k + 1..]);
    }
    for k in (0..n).rev() {
        x[k] /= lu[k * n + k];
        let (head, tail) = x.split_at_mut(k);
        eliminate(&lu[k * n..k * n + k], tail[0], head);
    }
}

/// b ← b A⁻¹ in place for the `nrows`×n column-major b, with A = P L U
/// factorized by [`lu_factor`]: b U⁻¹ column by column forward, then L⁻¹
/// backward, then A's row swaps as column swaps in reverse order. Every
/// update is an axpy on a contiguous column of b. For b = E it gives
/// E A⁻¹ with one triangular pair per row of E, where A⁻¹ K costs one per
/// column of K.
pub(crate) fn lu_solve_right(lu: &[f64], n: usize, piv: &[usize], b: &mut [f64], nrows: usize) {
    let b = &mut b[..n * nrows];
    // X U = B: X[:, c] = (B[:, c] − Σ_{i<c} X[:, i] U[i, c]) / U[c, c].
    for c in 0..n {
        let (done, rest) = b.split_at_mut(c * nrows);
        let col = &mut rest[..nrows];
        for (i, xi) in done.chunks_exact(nrows).enumerate() {
            eliminate(xi, lu[c * n + i], col);
        }
        let inv = 1.0 / lu[c * n + c];
        col.iter_mut().for_each(|v| *v *= inv);
    }
    // Y L = X: Y[:, c] = X[:, c] − Σ_{i>c} Y[:, i] L[i, c].
    for c in (0..n).rev() {
        let (head, done) = b.split_at_mut((c + 1) * nrows);
        let col = &mut head[c * nrows..];
        for (i, yi) in done.chunks_exact(nrows).enumerate() {
            eliminate(yi, lu[c * n + c + 1 + i], col);
        }
    }
    for (k, &p) in piv.iter().enumerate().take(n).rev() {
        if p != k {
            for r in 0..nrows {
                b.swap(k * nrows + r, p * nrows + r);
            }
        }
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
    if nc == 1 {
        // A matrix-vector product: column axpys, which for the per-interval
        // sizes here cost less than faer's dispatch.
        for (column, bc) in a[..m * k].chunks_exact(m).zip(b) {
            let scaled = alpha * bc;
            for (ci, ai) in c[..m].iter_mut().zip(column) {
                *ci += ai * scaled;
            }
        }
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

    /// Uniform numbers in [-1, 1) from a 64-bit LCG seeded by `seed`.
    fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
        move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    proptest! {
        #[test]
        fn lu_solves_random_systems(n in 1usize..40, nrhs in 1usize..12, seed in 0u64..1000) {
            let mut next = uniform(seed);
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
            for x in b.chunks_exact_mut(n) {
                lu_solve(&lu, n, &piv, x);
            }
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
        /// x A = b through the factors of A, against the product with the
        /// unfactorized A: the row swaps undone as column swaps.
        #[test]
        fn right_lu_solves_random_systems(n in 1usize..30, nrows in 1usize..8, seed in 0u64..1000) {
            let mut next = uniform(seed);
            let a: Vec<f64> = (0..n * n).map(|_| next()).collect();
            let b: Vec<f64> = (0..n * nrows).map(|_| next()).collect();
            let mut lu = a.clone();
            let mut piv = vec![0; n];
            prop_assume!(lu_factor(&mut lu, n, &mut piv).is_ok());
            let mut x = b.clone();
            lu_solve_right(&lu, n, &piv, &mut x, nrows);
            let norm_a = a.iter().fold(0.0f64, |m, v| m.max(v.abs())) * n as f64;
            let norm_x = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for r in 0..nrows {
                for c in 0..n {
                    // (x A)[r, c] = Σ_j x[r, j] A[j, c].
                    let xa: f64 = (0..n).map(|j| x[j * nrows + r] * a[c * n + j]).sum();
                    let residual = (xa - b[c * nrows + r]).abs();
                    prop_assert!(residual <= 1e-12 * norm_a * norm_x.max(1.0), "residual {residual}");
                }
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

    /// After `gemm_acc` on blocks large enough for faer's assembly kernels,
    /// the AVX upper state is back in its initial configuration: bits 2 (upper halves of ymm0-15) and 6 (upper halves
    /// of zmm0-15) of XINUSE, read by `xgetbv` with ecx = 1, are clear.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn faer_kernels_leave_avx_upper_state_clean() {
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
        assert_eq!(
            in_use & 0b100_0100,
            0,
            "after gemm_acc: XINUSE = {in_use:#b}"
        );
    }
}
