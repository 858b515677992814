//! The condensed Newton matrix and its sparse LU factorization.
//!
//! After each interval's interior stages are eliminated locally, the Newton
//! matrix is almost block diagonal: one n×(2n) block row per interval in
//! (y_k, y_{k+1}), bordered by the n + n_p boundary rows and the n_p
//! parameter columns. Its pattern depends only on (n, n_p, N), so the CSC
//! structure and the symbolic LU are built once per mesh size and reused by
//! every Newton iteration; each Jacobian costs one numeric factorization,
//! linear in N.
//!
//! Unknown order: y_0, …, y_N, p. Row order: boundary rows, then interval
//! rows. Columns are listed in increasing row order, so entry positions in
//! the CSC value array follow from the column pointers by arithmetic.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, NumericLu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par};

use crate::problem::Dims;

/// Why a factorization failed.
#[derive(Debug)]
pub(crate) enum LinearSolveError {
    /// The pattern or the numeric factorization is singular.
    Singular(String),
    /// The sparse library refused (memory, index overflow).
    Internal(String),
}

pub(crate) struct LinearSystem {
    dims: Dims,
    intervals: usize,
    symbolic: SymbolicSparseColMat<u32>,
    values: Vec<f64>,
    lu_symbolic: SymbolicLu<u32>,
    numeric: NumericLu<u32, f64>,
    factor_scratch: MemBuffer,
    solve_scratch: MemBuffer,
    factorized: bool,
}

impl LinearSystem {
    /// Builds the pattern and the symbolic factorization for N intervals.
    pub fn new(dims: Dims, intervals: usize) -> Result<Self, LinearSolveError> {
        let (n, np) = (dims.n, dims.n_params);
        let nbc = n + np;
        let size = n * (intervals + 1) + np;
        let mut col_ptr: Vec<u32> = Vec::with_capacity(size + 1);
        let mut row_idx: Vec<u32> = Vec::new();
        let idx = |v: usize| {
            u32::try_from(v)
                .map_err(|_| LinearSolveError::Internal(format!("index {v} overflows u32")))
        };
        col_ptr.push(0);
        for col in 0..size {
            if col < n * (intervals + 1) {
                let k = col / n;
                if k == 0 || k == intervals {
                    for r in 0..nbc {
                        row_idx.push(idx(r)?);
                    }
                }
                if k >= 1 {
                    for i in 0..n {
                        row_idx.push(idx(nbc + (k - 1) * n + i)?);
                    }
                }
                if k < intervals {
                    for i in 0..n {
                        row_idx.push(idx(nbc + k * n + i)?);
                    }
                }
            } else {
                for r in 0..nbc + intervals * n {
                    row_idx.push(idx(r)?);
                }
            }
            col_ptr.push(idx(row_idx.len())?);
        }
        let nnz = row_idx.len();
        let symbolic = SymbolicSparseColMat::new_checked(size, size, col_ptr, None, row_idx);
        let lu_symbolic = factorize_symbolic_lu(symbolic.as_ref(), Default::default())
            .map_err(|e| LinearSolveError::Internal(format!("{e:?}")))?;
        let factor_scratch = MemBuffer::try_new(
            lu_symbolic.factorize_numeric_lu_scratch::<f64>(Par::Seq, Default::default()),
        )
        .map_err(|e| LinearSolveError::Internal(format!("{e:?}")))?;
        let solve_scratch =
            MemBuffer::try_new(lu_symbolic.solve_in_place_scratch::<f64>(1, Par::Seq))
                .map_err(|e| LinearSolveError::Internal(format!("{e:?}")))?;
        Ok(Self {
            dims,
            intervals,
            symbolic,
            values: vec![0.0; nnz],
            lu_symbolic,
            numeric: NumericLu::new(),
            factor_scratch,
            solve_scratch,
            factorized: false,
        })
    }

    /// Number of unknowns n(N+1) + n_p.
    pub fn size(&self) -> usize {
        self.dims.n * (self.intervals + 1) + self.dims.n_params
    }

    fn col_start(&self, col: usize) -> usize {
        self.symbolic.col_ptr()[col] as usize
    }

    /// Stores the boundary block [G_ya | G_yb | G_p], (n+n_p)×(2n+n_p)
    /// column-major.
    pub fn set_bc_block(&mut self, block: &[f64]) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let nbc = n + np;
        let last = self.intervals * n;
        let pcol = n * (self.intervals + 1);
        for j in 0..2 * n + np {
            let col = if j < n {
                j
            } else if j < 2 * n {
                last + j - n
            } else {
                pcol + j - 2 * n
            };
            let start = self.col_start(col);
            self.values[start..start + nbc].copy_from_slice(&block[j * nbc..(j + 1) * nbc]);
        }
        self.factorized = false;
    }

    /// Stores the condensed block [A_k | B_k | C_k] of interval k,
    /// n×(2n+n_p) column-major.
    pub fn set_interval_block(&mut self, k: usize, block: &[f64]) {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let nbc = n + np;
        let pcol = n * (self.intervals + 1);
        for j in 0..2 * n + np {
            let pos = if j < n {
                let col = k * n + j;
                self.col_start(col) + if k == 0 { nbc } else { n }
            } else if j < 2 * n {
                let col = (k + 1) * n + j - n;
                self.col_start(col) + if k + 1 == self.intervals { nbc } else { 0 }
            } else {
                self.col_start(pcol + j - 2 * n) + nbc + k * n
            };
            self.values[pos..pos + n].copy_from_slice(&block[j * n..(j + 1) * n]);
        }
        self.factorized = false;
    }

    /// Numeric LU of the stored values.
    pub fn factorize(&mut self) -> Result<(), LinearSolveError> {
        self.factorized = false;
        let mat = SparseColMatRef::new(self.symbolic.as_ref(), &self.values);
        let stack = MemStack::new(&mut self.factor_scratch);
        self.lu_symbolic
            .factorize_numeric_lu(&mut self.numeric, mat, Par::Seq, stack, Default::default())
            .map_err(|e| LinearSolveError::Singular(format!("{e:?}")))?;
        self.factorized = true;
        Ok(())
    }

    /// Solves the factorized system in place; a non-finite result means the
    /// matrix is numerically singular.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), LinearSolveError> {
        if !self.factorized {
            return Err(LinearSolveError::Internal(
                "solve before factorization".into(),
            ));
        }
        let lu = LuRef::new_unchecked(&self.lu_symbolic, &self.numeric);
        let len = rhs.len();
        let stack = MemStack::new(&mut self.solve_scratch);
        lu.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, len, 1),
            Par::Seq,
            stack,
        );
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
}
