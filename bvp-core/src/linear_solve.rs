//! The condensed Newton matrix and its structured LU factorization.
//!
//! After each interval's interior stages are eliminated locally, the Newton
//! matrix is almost block diagonal: one n×(2n) block row per interval in
//! (y_k, y_{k+1}), bordered by the n + n_p boundary rows and the n_p
//! parameter columns.
//!
//! Unknown order: y_0, …, y_N, p. Row order: boundary rows, then interval
//! rows. With m = n + n_p:
//!
//! ```text
//!          y_0  y_1  y_2  …  y_N  p
//! bc     [ G_a                G_b G_p ]   m rows
//! k = 0  [ A_0  B_0               C_0 ]   n rows
//! k = 1  [      A_1  B_1          C_1 ]
//!   …
//! ```
//!
//! It is factorized by Gaussian elimination with row partial pivoting in the
//! natural column order, organized as a frontal sweep. The front at step k
//! holds the m rows not yet used as pivots (the boundary rows with what the
//! earlier eliminations added to them) and the n rows of interval k, over
//! the columns y_k, the border [y_N | p] and y_{k+1} (merged into the
//! border's y_N part when k = N − 1). Its n columns of y_k are eliminated
//! with pivots searched among all 2n + n_p rows of the front, which are the
//! only rows with entries in those columns, so the pivots are those of dense
//! GEPP (up to ties in the pivot search), with its stability, at
//! O(N n (n + m)²) operations and without any symbolic analysis. Each step
//! is an unblocked LU of the (2n + n_p)×n panel, its row swaps on the other
//! columns, a unit-lower triangular solve for the n pivot rows and one
//! matrix product for the Schur complement (faer's dense kernels). The n
//! pivot rows are stored; the m other rows carry on to step k + 1. The m×m
//! system left in [y_N | p] is factorized densely, also with partial
//! pivoting.
//!
//! Separated boundary conditions need no y_N border. When no boundary row
//! with entries in y_0 has entries in y_N, the rows without entries in y_0
//! (conditions at b alone, with p) are held out of the sweep and join the
//! m×m block at its end, and the front carries only the rows with entries
//! in y_0, over the columns y_k, p and y_{k+1}: each step's panel has fewer
//! rows and its update n columns fewer. The held rows' entries in the
//! eliminated columns are zero, so no pivot search would pick them and no
//! multiplier would change them: the factors are those of the bordered
//! sweep, on a row permutation whose sign the determinant takes in.
//!
//! The solve replays each step's swaps and multipliers on the right-hand
//! side, solves the final block for [y_N | p], then back-substitutes
//! interval by interval from k = N − 1 down to 0.
//!
//! All storage (three n×(2n + n_p) blocks per interval: the input, L and U)
//! is allocated by [`LinearSystem::new`]; `factorize` and `solve_in_place`
//! do not allocate.

use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::solve_unit_lower_triangular_in_place;
use faer::{Accum, MatMut, MatRef, Par};

use crate::dense::{clear_upper_simd_state, lu_factor, lu_solve, panel_lu};
use crate::determinant::Determinant;
use crate::problem::Dims;

/// Why a factorization failed.
#[derive(Debug)]
pub(crate) enum LinearSolveError {
    /// A zero or non-finite pivot: the matrix is (numerically) singular.
    Singular(String),
    /// Misuse or resource failure (memory, size overflow).
    Internal(String),
}

pub(crate) struct LinearSystem {
    dims: Dims,
    intervals: usize,
    /// [G_ya | G_yb | G_p], m×(2n+n_p) column-major.
    bc: Vec<f64>,
    /// Per interval [A_k | B_k | C_k], n×(2n+n_p) column-major.
    blocks: Vec<f64>,
    /// The front outside y_k, (2n+n_p)×(2n+n_p) column-major, columns
    /// [y_N p | y_{k+1}].
    front: Vec<f64>,
    /// Per interval the front's y_k columns, (2n+n_p)×n, factorized in
    /// place: unit lower L (multipliers) below U_kk.
    lower: Vec<f64>,
    /// Per interval the pivot rows outside y_k, n×(2n+n_p) column-major,
    /// columns [y_N p | y_{k+1}] (only [y_N p] for the last interval).
    upper: Vec<f64>,
    /// Per interval and eliminated column, the front row swapped into the
    /// pivot position.
    piv: Vec<usize>,
    /// LU of the final m×m block in [y_N | p].
    last_lu: Vec<f64>,
    last_piv: Vec<usize>,
    /// The boundary rows the sweep carries from step 0 on, in order: all of
    /// them, or with separated conditions those with entries in y_0.
    carried: Vec<usize>,
    /// The boundary rows held out until the final block, in order.
    held: Vec<usize>,
    /// Whether the front carries the y_N border (conditions not separated).
    end_border: bool,
    /// Right-hand side of the front during the solve.
    front_rhs: Vec<f64>,
    /// The held rows' right-hand side during the solve.
    held_rhs: Vec<f64>,
    /// Determinant of the last factorization.
    determinant: Determinant,
    factorized: bool,
}

/// A zero-filled vector of `len` entries, or an error if it cannot be
/// allocated.
fn zeros<T: Clone + Default>(len: Option<usize>, what: &str) -> Result<Vec<T>, LinearSolveError> {
    let mut v = Vec::new();
    resize_zeroed(&mut v, len, what)?;
    Ok(v)
}

/// Resizes `v` to `len` entries (`None`: the size overflowed), zero-filling
/// any new ones and reserving exactly, or errs if the growth cannot be
/// allocated. The reservation and the fill stay two steps (no calloc):
/// glibc would clear recycled heap chunks anyway (docs/performance.md).
#[inline]
pub(crate) fn resize_zeroed<T: Clone + Default>(
    v: &mut Vec<T>,
    len: Option<usize>,
    what: &str,
) -> Result<(), LinearSolveError> {
    let len = len.ok_or_else(|| LinearSolveError::Internal(format!("{what}: size overflow")))?;
    v.try_reserve_exact(len.saturating_sub(v.len()))
        .map_err(|e| LinearSolveError::Internal(format!("{what}: {e}")))?;
    v.resize(len, T::default());
    Ok(())
}

impl LinearSystem {
    /// Allocates the blocks and the factors for N intervals.
    pub fn new(dims: Dims, intervals: usize) -> Result<Self, LinearSolveError> {
        let (n, np) = (dims.n, dims.n_params);
        let m = n + np;
        let ld = n + m;
        let mut system = Self {
            dims,
            intervals: 0,
            bc: zeros(Some(m * ld), "boundary block")?,
            blocks: Vec::new(),
            front: zeros(Some(ld * ld), "front")?,
            lower: Vec::new(),
            upper: Vec::new(),
            piv: Vec::new(),
            last_lu: zeros(Some(m * m), "final block")?,
            last_piv: zeros(Some(m), "final pivots")?,
            carried: zeros(Some(m), "carried rows")?,
            held: zeros(Some(m), "held rows")?,
            end_border: true,
            front_rhs: zeros(Some(ld), "front right-hand side")?,
            held_rhs: zeros(Some(m), "held right-hand side")?,
            determinant: Determinant::ONE,
            factorized: false,
        };
        system.resize(intervals)?;
        Ok(system)
    }

    /// Re-dimensions the system for N intervals, keeping the allocations
    /// (shrinking never frees, growing within the capacity never allocates).
    pub fn resize(&mut self, intervals: usize) -> Result<(), LinearSolveError> {
        let (n, np) = (self.dims.n, self.dims.n_params);
        if n == 0 || intervals == 0 {
            return Err(LinearSolveError::Internal(format!(
                "need n ≥ 1 and at least one interval (n = {n}, N = {intervals})"
            )));
        }
        let per_interval = n * (2 * n + np);
        let len = intervals.checked_mul(per_interval);
        resize_zeroed(&mut self.blocks, len, "interval blocks")?;
        resize_zeroed(&mut self.lower, len, "lower factors")?;
        resize_zeroed(&mut self.upper, len, "upper factors")?;
        resize_zeroed(&mut self.piv, intervals.checked_mul(n), "pivots")?;
        self.intervals = intervals;
        self.factorized = false;
        Ok(())
    }

    /// Number of unknowns n(N+1) + n_p.
    pub fn size(&self) -> usize {
        self.dims.n * (self.intervals + 1) + self.dims.n_params
    }

    /// Stores the boundary block [G_ya | G_yb | G_p], (n+n_p)×(2n+n_p)
    /// column-major.
    pub fn set_bc_block(&mut self, block: &[f64]) {
        self.bc.copy_from_slice(block);
        self.factorized = false;
    }

    /// The condensed blocks [A_k | B_k | C_k] of the intervals, each
    /// n×(2n+n_p) column-major, one after the other, to be written.
    pub fn interval_blocks_mut(&mut self) -> &mut [f64] {
        let len = self.dims.n * (2 * self.dims.n + self.dims.n_params);
        self.factorized = false;
        &mut self.blocks[..self.intervals * len]
    }

    /// The condensed blocks as stored (read-only view of
    /// [`Self::interval_blocks_mut`]'s layout).
    pub fn interval_blocks(&self) -> &[f64] {
        let len = self.dims.n * (2 * self.dims.n + self.dims.n_params);
        &self.blocks[..self.intervals * len]
    }

    /// Stores the condensed block of interval k.
    #[cfg(test)]
    pub fn set_interval_block(&mut self, k: usize, block: &[f64]) {
        let len = block.len();
        self.interval_blocks_mut()[k * len..(k + 1) * len].copy_from_slice(block);
    }

    /// Per interval, the entries of its input block, of its panel and of its
    /// pivot rows: n (2n + n_p), which every layout fits.
    fn interval_stride(&self) -> usize {
        self.dims.n * (2 * self.dims.n + self.dims.n_params)
    }

    /// The front's rows (the carried ones, then an interval's n) and the
    /// width of its border, [y_N | p] or [p].
    fn front_shape(&self) -> (usize, usize) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let border = if self.end_border { n + np } else { np };
        (self.carried.len() + n, border)
    }

    /// Sorts the boundary rows into carried and held ones: with separated
    /// conditions (no row with entries in y_0 has entries in y_N) the rows
    /// without entries in y_0 are held; otherwise every row is carried
    /// with the y_N border, as the general sweep does.
    fn sort_boundary_rows(&mut self) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let m = n + np;
        let bc = &self.bc;
        let touches = |row: usize, first: usize| (first..first + n).any(|c| bc[c * m + row] != 0.0);
        self.carried.clear();
        self.held.clear();
        for row in 0..m {
            if touches(row, 0) {
                self.carried.push(row);
            } else {
                self.held.push(row);
            }
        }
        self.end_border = self.carried.iter().any(|&row| touches(row, n));
        if self.end_border {
            self.carried.clear();
            self.carried.extend(0..m);
            self.held.clear();
        }
    }

    /// Sets up step k: the carried rows (the boundary rows for k = 0, else
    /// step k − 1's non-pivot rows) in the first rows, interval k's rows in
    /// the last n, of the panel (y_k, stored in place in `lower`) and of the
    /// front's other columns, [border | y_{k+1}] (y_{k+1} merged into the
    /// border's y_N part on the last interval when there is one).
    fn load_step(&mut self, k: usize) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let m = n + np;
        let (ld, border) = self.front_shape();
        let carried = self.carried.len();
        let stride = self.interval_stride();
        let last = k + 1 == self.intervals;
        let panel = &mut self.lower[k * stride..k * stride + n * ld];
        let front = &mut self.front;
        if k == 0 {
            for (r, &row) in self.carried.iter().enumerate() {
                for (c, g) in self.bc.chunks_exact(m).enumerate() {
                    let at = if c < n {
                        &mut panel[c * ld + r]
                    } else if c < 2 * n {
                        if !self.end_border {
                            continue;
                        }
                        &mut front[(c - n) * ld + r]
                    } else {
                        &mut front[(c - 2 * n + border - np) * ld + r]
                    };
                    *at = g[row];
                }
            }
        } else {
            // The previous y_{k+1} columns are this panel; the border keeps
            // its columns.
            for c in 0..n {
                let col = (border + c) * ld;
                panel[c * ld..c * ld + carried].copy_from_slice(&front[col + n..col + ld]);
            }
            for c in 0..border {
                front.copy_within(c * ld + n..(c + 1) * ld, c * ld);
            }
        }
        for c in border..border + n {
            front[c * ld..c * ld + carried].fill(0.0);
        }
        let block = &self.blocks[k * stride..(k + 1) * stride];
        for (j, b) in block.chunks_exact(n).enumerate() {
            // A → y_k, B → y_{k+1} (the border's y_N part on the last
            // interval, if there is one), C → the border's p part.
            let dest = if j < n {
                &mut panel[j * ld + carried..(j + 1) * ld]
            } else {
                let c = if j >= 2 * n {
                    j - 2 * n + border - np
                } else if self.end_border && last {
                    j - n
                } else {
                    j - n + border
                };
                &mut front[c * ld + carried..(c + 1) * ld]
            };
            dest.copy_from_slice(b);
        }
        if self.end_border && !last {
            for c in 0..n {
                front[c * ld + carried..(c + 1) * ld].fill(0.0);
            }
        }
    }

    /// Eliminates y_k with row partial pivoting: the panel's LU in place
    /// (swaps applied to whole panel rows, as LAPACK's getrf), then over
    /// the front's first `cols` columns R the swaps, the pivot rows
    /// U = L_kk⁻¹ R_top (stored) and the Schur complement R_bot − L_below U,
    /// left in the front's last m rows.
    fn eliminate(&mut self, k: usize, cols: usize) -> Result<(), LinearSolveError> {
        let n = self.dims.n;
        let (ld, _) = self.front_shape();
        let stride = self.interval_stride();
        let panel = &mut self.lower[k * stride..k * stride + n * ld];
        let piv = &mut self.piv[k * n..(k + 1) * n];
        let determinant = &mut self.determinant;
        panel_lu(panel, ld, n, piv, |swapped, pivot| {
            if swapped {
                determinant.negate();
            }
            determinant.times(pivot);
        })
        .map_err(|(j, best)| {
            LinearSolveError::Singular(format!(
                "{} pivot eliminating component {j} of y_{k} (interval {k} of {})",
                if best == 0.0 { "zero" } else { "non-finite" },
                self.intervals
            ))
        })?;
        let rest = &mut self.front[..cols * ld];
        let upper = &mut self.upper[k * stride..k * stride + cols * n];
        for (col, top) in rest.chunks_exact_mut(ld).zip(upper.chunks_exact_mut(n)) {
            for (j, &p) in piv.iter().enumerate() {
                col.swap(j, p);
            }
            top.copy_from_slice(&col[..n]);
        }
        let mut u = MatMut::from_column_major_slice_mut(upper, n, cols);
        let l_kk = MatRef::from_column_major_slice_with_stride(panel, n, n, ld);
        solve_unit_lower_triangular_in_place(l_kk, u.as_mut(), Par::Seq);
        let r_bot =
            MatMut::from_column_major_slice_with_stride_mut(&mut rest[n..], ld - n, cols, ld);
        let l_below = MatRef::from_column_major_slice_with_stride(&panel[n..], ld - n, n, ld);
        matmul(r_bot, Accum::Add, l_below, u.as_ref(), -1.0, Par::Seq);
        clear_upper_simd_state();
        Ok(())
    }

    /// GEPP of the stored blocks.
    pub fn factorize(&mut self) -> Result<(), LinearSolveError> {
        self.factorized = false;
        self.determinant = Determinant::ONE;
        let (n, np) = (self.dims.n, self.dims.n_params);
        let m = n + np;
        self.sort_boundary_rows();
        let (ld, border) = self.front_shape();
        for k in 0..self.intervals {
            self.load_step(k);
            let last = k + 1 == self.intervals;
            self.eliminate(
                k,
                if last && self.end_border {
                    m
                } else {
                    border + n
                },
            )?;
        }
        // The final block in the columns [y_N | p]: the carried rows left in
        // the front, then the held rows' G_yb and G_p.
        let carried = self.carried.len();
        for (j, lu) in self.last_lu.chunks_exact_mut(m).enumerate() {
            let c = match (self.end_border, j < n) {
                (true, _) => j,
                (false, true) => border + j,
                (false, false) => j - n,
            };
            lu[..carried].copy_from_slice(&self.front[c * ld + n..(c + 1) * ld]);
            for (v, &row) in lu[carried..].iter_mut().zip(&self.held) {
                *v = self.bc[(n + j) * m + row];
            }
        }
        lu_factor(&mut self.last_lu, m, &mut self.last_piv).map_err(|col| {
            LinearSolveError::Singular(format!(
                "zero or non-finite pivot in the final [y_N | p] block, column {col} of {m}"
            ))
        })?;
        self.determinant.times_lu(&self.last_lu, m, &self.last_piv);
        // Moving the n_p parameter columns from the end to just after y_0
        // passes them over the N n columns of y_1, …, y_N.
        if (np * n * self.intervals) % 2 == 1 {
            self.determinant.negate();
        }
        // The rows were eliminated in the order (carried, intervals, held):
        // each held row passed the carried rows after it and the N n
        // interval rows.
        let passed: usize = self
            .held
            .iter()
            .map(|&h| self.carried.iter().filter(|&&c| c > h).count() + n * self.intervals)
            .sum();
        if passed % 2 == 1 {
            self.determinant.negate();
        }
        self.factorized = true;
        Ok(())
    }

    /// The determinant of the last successful factorization, with the
    /// unknowns in the order y_0, p, y_1, …, y_N and the rows in the order
    /// (boundary rows, interval rows): in that order, refining the mesh of a
    /// regular problem does not change its sign.
    pub fn determinant(&self) -> Option<Determinant> {
        self.factorized.then_some(self.determinant)
    }

    /// Solves the factorized system in place: `rhs` comes in row order
    /// (boundary rows, interval rows) and leaves in unknown order
    /// (y_0, …, y_N, p). A non-finite result means the matrix is numerically
    /// singular.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), LinearSolveError> {
        if !self.factorized {
            return Err(LinearSolveError::Internal(
                "solve before factorization".into(),
            ));
        }
        if rhs.len() != self.size() {
            return Err(LinearSolveError::Internal(format!(
                "right-hand side of length {} for {} unknowns",
                rhs.len(),
                self.size()
            )));
        }
        let (n, np) = (self.dims.n, self.dims.n_params);
        let m = n + np;
        let (ld, border) = self.front_shape();
        let carried = self.carried.len();
        let stride = self.interval_stride();
        let big_n = self.intervals;
        let f = &mut self.front_rhs;
        for (v, &row) in self.held_rhs.iter_mut().zip(&self.held) {
            *v = rhs[row];
        }
        // Forward: each step's swaps, then its multipliers (the swaps were
        // applied to whole front rows, as in LAPACK's getrf). The pivot rows'
        // entries of step k go to rhs[kn..(k+1)n], already consumed.
        for (v, &row) in f.iter_mut().zip(&self.carried) {
            *v = rhs[row];
        }
        for k in 0..big_n {
            f[carried..ld].copy_from_slice(&rhs[m + k * n..m + (k + 1) * n]);
            let lower = &self.lower[k * stride..k * stride + n * ld];
            for (j, &p) in self.piv[k * n..(k + 1) * n].iter().enumerate() {
                f.swap(j, p);
            }
            for j in 0..n {
                let fj = f[j];
                if fj != 0.0 {
                    for (v, l) in f[j + 1..]
                        .iter_mut()
                        .zip(&lower[j * ld + j + 1..(j + 1) * ld])
                    {
                        *v -= fj * l;
                    }
                }
            }
            rhs[k * n..(k + 1) * n].copy_from_slice(&f[..n]);
            f.copy_within(n..ld, 0);
        }
        // The final block gives [y_N | p], the last m unknowns.
        f[carried..m].copy_from_slice(&self.held_rhs[..self.held.len()]);
        lu_solve(&self.last_lu, m, &self.last_piv, &mut f[..m]);
        rhs[big_n * n..].copy_from_slice(&f[..m]);
        // Backward: y_k = U_kk⁻¹ (z_k − U_k,border x_border − U_k,k+1 y_{k+1}),
        // the border [y_N; p] or [p].
        for k in (0..big_n).rev() {
            let (head, tail) = rhs.split_at_mut((k + 1) * n);
            let z = &mut head[k * n..];
            let upper = &self.upper[k * stride..(k + 1) * stride];
            let end = &tail[(big_n - k - 1) * n..];
            let border_values = &end[end.len() - border..];
            // y_{k+1}; on the last interval, y_N, unless the border holds it.
            let next: &[f64] = if k + 1 < big_n || !self.end_border {
                &tail[..n]
            } else {
                &[]
            };
            for (ucol, &x) in upper.chunks_exact(n).zip(border_values.iter().chain(next)) {
                if x != 0.0 {
                    for (zi, u) in z.iter_mut().zip(ucol) {
                        *zi -= x * u;
                    }
                }
            }
            let lower = &self.lower[k * stride..k * stride + n * ld];
            for j in (0..n).rev() {
                z[j] /= lower[j * ld + j];
                let zj = z[j];
                if zj != 0.0 {
                    for (zi, u) in z[..j].iter_mut().zip(&lower[j * ld..j * ld + j]) {
                        *zi -= zj * u;
                    }
                }
            }
        }
        if let Some(i) = rhs.iter().position(|v| !v.is_finite()) {
            return Err(LinearSolveError::Singular(format!(
                "non-finite solution component {i}"
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A 2-interval scalar system with a parameter, checked against the
    /// dense solution written out by hand.
    #[test]
    fn solves_bordered_system() {
        let dims = Dims { n: 1, n_params: 1 };
        let mut sys = match LinearSystem::new(dims, 2) {
            Ok(s) => s,
            Err(e) => panic!("{e:?}"),
        };
        // Unknowns y0, y1, y2, p. BC rows: y0 + y2 = 3, y0 - p = -1.
        sys.set_bc_block(&[1.0, 1.0, 1.0, 0.0, 0.0, -1.0]);
        // Intervals: -y0 + y1 + p = 1; -y1 + 2 y2 = 4.
        sys.set_interval_block(0, &[-1.0, 1.0, 1.0]);
        sys.set_interval_block(1, &[-1.0, 2.0, 0.0]);
        assert!(sys.factorize().is_ok());
        let mut rhs = vec![3.0, -1.0, 1.0, 4.0];
        assert!(sys.solve_in_place(&mut rhs).is_ok());
        let (y0, y1, y2, p) = (rhs[0], rhs[1], rhs[2], rhs[3]);
        assert!((y0 + y2 - 3.0).abs() < 1e-14);
        assert!((y0 - p + 1.0).abs() < 1e-14);
        assert!((-y0 + y1 + p - 1.0).abs() < 1e-14);
        assert!((-y1 + 2.0 * y2 - 4.0).abs() < 1e-14);
    }

    /// Uniform numbers in [-1, 1) from a 64-bit LCG.
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
    }

    /// The blocks of one system: the boundary block and N interval blocks.
    struct Blocks {
        dims: Dims,
        bc: Vec<f64>,
        intervals: Vec<Vec<f64>>,
    }

    impl Blocks {
        /// Random blocks. With `dominant`, every row gets a diagonal entry
        /// in one unknown of its own, larger than twice the sum of its other
        /// entries: forward (`backward` false) the boundary rows dominate
        /// y_0 and p and interval k's rows y_{k+1}, backward the boundary
        /// rows dominate y_N and p and interval k's rows y_k. The matrix is
        /// then a row permutation of a strictly diagonally dominant one,
        /// with condition number below 3 in the ∞-norm.
        fn random(dims: Dims, big_n: usize, rng: &mut Lcg, dominant: bool, backward: bool) -> Self {
            let (n, np) = (dims.n, dims.n_params);
            let (m, w) = (n + np, 2 * n + np);
            let off = if dominant { 0.5 / w as f64 } else { 1.0 };
            let diag = |rng: &mut Lcg| {
                let d = 1.0 + rng.next().abs();
                if rng.next() < 0.0 {
                    -d
                } else {
                    d
                }
            };
            let mut bc: Vec<f64> = (0..m * w).map(|_| off * rng.next()).collect();
            let mut intervals: Vec<Vec<f64>> = (0..big_n)
                .map(|_| (0..n * w).map(|_| off * rng.next()).collect())
                .collect();
            if dominant {
                for i in 0..m {
                    // Row i of the boundary block: component i of y_0 (or
                    // y_N), or parameter i − n.
                    let col = if i >= n {
                        2 * n + i - n
                    } else if backward {
                        n + i
                    } else {
                        i
                    };
                    bc[col * m + i] = diag(rng);
                }
                for block in &mut intervals {
                    for i in 0..n {
                        let col = if backward { i } else { n + i };
                        block[col * n + i] = diag(rng);
                    }
                }
            }
            Self {
                dims,
                bc,
                intervals,
            }
        }

        /// Separates the boundary conditions: the first `at_a` rows keep
        /// their entries in y(a) and p and lose those in y(b); the others
        /// lose those in y(a).
        fn separate(mut self, at_a: usize) -> Self {
            let (n, np) = (self.dims.n, self.dims.n_params);
            let m = n + np;
            for row in 0..m {
                let zeroed = if row < at_a { n..2 * n } else { 0..n };
                for c in zeroed {
                    self.bc[c * m + row] = 0.0;
                }
            }
            self
        }

        fn size(&self) -> usize {
            self.dims.n * (self.intervals.len() + 1) + self.dims.n_params
        }

        /// The full matrix, dense column-major, in the module's row and
        /// unknown order, assembled independently of `LinearSystem`.
        fn dense(&self) -> Vec<f64> {
            let (n, np) = (self.dims.n, self.dims.n_params);
            let (m, w) = (n + np, 2 * n + np);
            let big_n = self.intervals.len();
            let size = self.size();
            let pcol = n * (big_n + 1);
            let mut a = vec![0.0; size * size];
            for j in 0..w {
                let col = if j < n {
                    j
                } else if j < 2 * n {
                    big_n * n + j - n
                } else {
                    pcol + j - 2 * n
                };
                for i in 0..m {
                    // Accumulate: with N = 0 the two would coincide.
                    a[col * size + i] += self.bc[j * m + i];
                }
            }
            for (k, block) in self.intervals.iter().enumerate() {
                for j in 0..w {
                    let col = if j < 2 * n {
                        k * n + j
                    } else {
                        pcol + j - 2 * n
                    };
                    for i in 0..n {
                        a[col * size + m + k * n + i] += block[j * n + i];
                    }
                }
            }
            a
        }

        fn load(&self, sys: &mut LinearSystem) {
            sys.set_bc_block(&self.bc);
            for (k, block) in self.intervals.iter().enumerate() {
                sys.set_interval_block(k, block);
            }
        }
    }

    fn matvec(a: &[f64], x: &[f64]) -> Vec<f64> {
        let size = x.len();
        let mut y = vec![0.0; size];
        for (col, xj) in a.chunks_exact(size).zip(x) {
            for (yi, aij) in y.iter_mut().zip(col) {
                *yi += aij * xj;
            }
        }
        y
    }

    fn inf_norm(v: &[f64]) -> f64 {
        v.iter().fold(0.0, |acc, x| acc.max(x.abs()))
    }

    /// The ∞-norm of a dense column-major square matrix.
    fn matrix_inf_norm(a: &[f64], size: usize) -> f64 {
        (0..size)
            .map(|i| (0..size).map(|j| a[j * size + i].abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }

    /// Factorizes and solves A x = A x_true; returns x and the normwise
    /// backward error ‖A x − b‖ / (‖A‖ ‖x‖ + ‖b‖).
    fn solve_and_check(
        sys: &mut LinearSystem,
        blocks: &Blocks,
        x_true: &[f64],
    ) -> Result<(Vec<f64>, f64), TestCaseError> {
        let a = blocks.dense();
        let b = matvec(&a, x_true);
        blocks.load(sys);
        prop_assert!(sys.factorize().is_ok());
        let mut x = b.clone();
        prop_assert!(sys.solve_in_place(&mut x).is_ok());
        let r: Vec<f64> = matvec(&a, &x)
            .iter()
            .zip(&b)
            .map(|(ax, bi)| ax - bi)
            .collect();
        let size = x.len();
        let backward = inf_norm(&r) / (matrix_inf_norm(&a, size) * inf_norm(&x) + inf_norm(&b));
        Ok((x, backward))
    }

    /// The determinant of the dense matrix by LU, with the unknowns in
    /// [`LinearSystem::determinant`]'s order (p moved to just after y_0).
    fn dense_determinant(blocks: &Blocks) -> Option<Determinant> {
        let size = blocks.size();
        let mut a = blocks.dense();
        let mut piv = vec![0; size];
        lu_factor(&mut a, size, &mut piv).ok()?;
        let mut det = Determinant::ONE;
        det.times_lu(&a, size, &piv);
        let (n, np) = (blocks.dims.n, blocks.dims.n_params);
        if (np * n * blocks.intervals.len()) % 2 == 1 {
            det.negate();
        }
        Some(det)
    }

    /// The factorization's determinant against the dense one: the same
    /// sign, and ln |det| to rounding relative to the sum of the pivots'
    /// logarithms.
    fn check_determinant(sys: &LinearSystem, blocks: &Blocks) -> Result<(), TestCaseError> {
        let (Some(ours), Some(dense)) = (sys.determinant(), dense_determinant(blocks)) else {
            return Err(TestCaseError::fail("no determinant"));
        };
        prop_assert_eq!(ours.sign, dense.sign);
        let scale = blocks.size() as f64 * (1.0 + dense.log_abs.abs());
        prop_assert!(
            (ours.log_abs - dense.log_abs).abs() <= 1e-10 * scale,
            "ln|det| {} against {}",
            ours.log_abs,
            dense.log_abs
        );
        Ok(())
    }

    proptest! {
        /// Separated boundary conditions, any number of them at a, on
        /// general random blocks: the held rows' sweep solves with GEPP's
        /// backward error, and its determinant, row permutation included,
        /// is the dense matrix's.
        #[test]
        fn separated_conditions_solve_and_keep_the_determinant(
            n in 1usize..6,
            np in 0usize..3,
            big_n in 1usize..8,
            at_a_fraction in 0.0f64..=1.0,
            seed in any::<u64>(),
        ) {
            let dims = Dims { n, n_params: np };
            let m = n + np;
            let at_a = ((m as f64) * at_a_fraction).round() as usize;
            let mut rng = Lcg(seed);
            let blocks = Blocks::random(dims, big_n, &mut rng, false, false).separate(at_a);
            prop_assume!(dense_determinant(&blocks).is_some());
            let x_true: Vec<f64> = (0..blocks.size()).map(|_| rng.next()).collect();
            let mut sys = LinearSystem::new(dims, big_n).map_err(|e| TestCaseError::fail(format!("{e:?}")))?;
            let (_, backward_error) = solve_and_check(&mut sys, &blocks, &x_true)?;
            prop_assert!(!sys.end_border, "separated conditions swept with the y_N border");
            prop_assert!(backward_error < 1e-13, "backward error {backward_error:e}");
            check_determinant(&sys, &blocks)?;
        }

        /// Diagonally dominant systems (condition < 3): small residual and
        /// forward error. The same `LinearSystem` is refilled with a second
        /// system, and a factorization serves two solves.
        #[test]
        fn solves_dominant_systems(
            n in 1usize..6,
            np in 0usize..3,
            big_n in 1usize..8,
            backward in any::<bool>(),
            seed in any::<u64>(),
        ) {
            let dims = Dims { n, n_params: np };
            let mut rng = Lcg(seed);
            let mut sys = LinearSystem::new(dims, big_n).map_err(|e| TestCaseError::fail(format!("{e:?}")))?;
            for _ in 0..2 {
                let blocks = Blocks::random(dims, big_n, &mut rng, true, backward);
                prop_assert_eq!(sys.size(), blocks.size());
                let x_true: Vec<f64> = (0..blocks.size()).map(|_| rng.next()).collect();
                let (x, backward_error) = solve_and_check(&mut sys, &blocks, &x_true)?;
                prop_assert!(backward_error < 1e-14, "backward error {backward_error:e}");
                let forward = x.iter().zip(&x_true).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                prop_assert!(forward < 1e-13 * inf_norm(&x_true).max(1.0), "forward error {forward:e}");
                // A second solve with the same factors.
                let mut again = matvec(&blocks.dense(), &x_true);
                prop_assert!(sys.solve_in_place(&mut again).is_ok());
                prop_assert_eq!(&again, &x);
            }
        }

        /// General random blocks, entries in [-1, 1): nonsingular with
        /// probability one but of any conditioning, so the check is the
        /// normwise backward error, which GEPP keeps at rounding level
        /// whatever the condition number.
        #[test]
        fn backward_stable_on_random_systems(
            n in 1usize..6,
            np in 0usize..3,
            big_n in 1usize..8,
            seed in any::<u64>(),
        ) {
            let dims = Dims { n, n_params: np };
            let mut rng = Lcg(seed);
            let blocks = Blocks::random(dims, big_n, &mut rng, false, false);
            let x_true: Vec<f64> = (0..blocks.size()).map(|_| rng.next()).collect();
            let mut sys = LinearSystem::new(dims, big_n).map_err(|e| TestCaseError::fail(format!("{e:?}")))?;
            let (_, backward_error) = solve_and_check(&mut sys, &blocks, &x_true)?;
            prop_assert!(sys.end_border, "coupled conditions swept without the y_N border");
            prop_assert!(backward_error < 1e-13, "backward error {backward_error:e}");
            check_determinant(&sys, &blocks)?;
        }
    }

    fn system(dims: Dims, big_n: usize) -> LinearSystem {
        match LinearSystem::new(dims, big_n) {
            Ok(s) => s,
            Err(e) => panic!("{e:?}"),
        }
    }

    /// A zero interval block makes the matrix singular: an error naming the
    /// failure, no panic and no solve.
    #[test]
    fn zero_interval_block_is_singular() {
        let dims = Dims { n: 2, n_params: 1 };
        let blocks = Blocks::random(dims, 3, &mut Lcg(7), true, false);
        let mut sys = system(dims, 3);
        blocks.load(&mut sys);
        sys.set_interval_block(1, &[0.0; 10]);
        match sys.factorize() {
            Err(LinearSolveError::Singular(detail)) => {
                assert!(detail.contains("pivot"), "{detail}")
            }
            other => panic!("expected a singular factorization, got {other:?}"),
        }
        let mut rhs = vec![1.0; sys.size()];
        assert!(matches!(
            sys.solve_in_place(&mut rhs),
            Err(LinearSolveError::Internal(_))
        ));
        // Zero boundary rows leave a zero final block.
        blocks.load(&mut sys);
        sys.set_bc_block(&[0.0; 15]);
        assert!(matches!(
            sys.factorize(),
            Err(LinearSolveError::Singular(_))
        ));
        // And the original system factorizes again.
        blocks.load(&mut sys);
        assert!(sys.factorize().is_ok());
    }

    /// A NaN entry is reported as a singular system, not a panic.
    #[test]
    fn non_finite_entry_is_an_error() {
        let dims = Dims { n: 2, n_params: 0 };
        let blocks = Blocks::random(dims, 2, &mut Lcg(3), true, false);
        let mut sys = system(dims, 2);
        blocks.load(&mut sys);
        let mut block = blocks.intervals[0].clone();
        block[0] = f64::NAN;
        sys.set_interval_block(0, &block);
        let outcome = sys.factorize().and_then(|()| {
            let mut rhs = vec![1.0; sys.size()];
            sys.solve_in_place(&mut rhs)
        });
        assert!(
            matches!(outcome, Err(LinearSolveError::Singular(_))),
            "{outcome:?}"
        );
    }

    /// Every natural-order pivot of this system is zero (or, second case,
    /// 1e-20): the boundary rows only involve y_N and each interval row
    /// only y_{k+1} and a coupling to y_k's other component, so the first
    /// row of every front has a zero (tiny) entry in the column being
    /// eliminated. Elimination without pivoting fails (or loses every
    /// digit); with pivoting the exact solution comes out.
    #[test]
    fn pivoting_handles_zero_natural_pivots() {
        for tiny in [0.0, 1e-20] {
            let dims = Dims { n: 2, n_params: 1 };
            let big_n = 4;
            // BC rows: y_N,0 + p = 1, y_N,1 = 2, p + tiny·y_0,0 = 3.
            // Columns [G_ya (2) | G_yb (2) | G_p (1)], 3 rows.
            let bc = [
                0.0, 0.0, tiny, 0.0, 0.0, 0.0, // G_ya
                1.0, 0.0, 0.0, 0.0, 1.0, 0.0, // G_yb
                1.0, 0.0, 1.0, // G_p
            ];
            // Interval rows: y_{k+1},0 − y_k,1 + p = r, y_{k+1},1 − y_k,0 = r.
            // Columns [A (2) | B (2) | C (1)], 2 rows.
            let interval = [0.0, -1.0, -1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0];
            let blocks = Blocks {
                dims,
                bc: bc.to_vec(),
                intervals: vec![interval.to_vec(); big_n],
            };
            let size = blocks.size();
            let x_true: Vec<f64> = (0..size).map(|i| 1.0 + i as f64).collect();
            let b = matvec(&blocks.dense(), &x_true);
            let mut sys = system(dims, big_n);
            blocks.load(&mut sys);
            assert!(sys.factorize().is_ok());
            let mut x = b.clone();
            assert!(sys.solve_in_place(&mut x).is_ok());
            for (xi, ti) in x.iter().zip(&x_true) {
                assert!((xi - ti).abs() < 1e-12 * ti.abs(), "{x:?} vs {x_true:?}");
            }
        }
    }
}
