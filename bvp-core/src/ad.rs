//! Chunked forward-mode differentiation without allocation in steady state:
//! the one engine behind [`crate::AutoDiff`]'s Jacobians and the
//! optimal-control layer's gradients and Hessians of H.
//!
//! Directions are seeded `CHUNK` at a time into fixed-size dual numbers
//! (`Dual<CHUNK>` for first derivatives, ForwardDiff.jl's chunking), and
//! `BLOCK` × `BLOCK` at a time into hyper-dual numbers
//! (`HyperDual<BLOCK, BLOCK>` for blocks of second derivatives), so
//! the types are `Copy` and the sizes of the user's problem stay runtime
//! values: a Jacobian along k directions costs ⌈k / CHUNK⌉ evaluations. The
//! dual-valued argument and work vectors live in thread-local buffers that
//! grow once.

use std::cell::RefCell;
use std::ops::Range;
use std::thread::LocalKey;

use crate::hyperdual::{Dual, HyperDual};
use crate::Scalar;

/// Number of directions seeded per evaluation.
const CHUNK: usize = 8;

/// Number of directions per side of a hyper-dual block. Small blocks mean
/// more passes of the user's functions, large ones bigger values to copy;
/// 4 (one AVX2 register per row) is the fastest on the paper's problems
/// (docs/performance.md). Each entry of a block is formed by the same
/// operations whatever its size, so the size changes no value.
const BLOCK: usize = 4;

type First = Dual<CHUNK>;
type Second = HyperDual<BLOCK, BLOCK>;

/// A scalar function of a vector, generic over the scalar type.
pub trait ScalarFunction {
    /// Length of the work vector `eval` needs.
    fn work_len(&self) -> usize;

    /// The value at `z`; `work` is scratch of length [`Self::work_len`].
    fn eval<D: Scalar>(&self, z: &[D], work: &mut [D]) -> D;
}

/// A scalar function h(z) = c(z) + Σᵢ z[k + i] gᵢ(z) that is affine in the
/// block k.. of coefficient slots of z, c and g not depending on it — as
/// H = L + λᵀf is in λ. Its derivatives along the coefficients are g and
/// g's derivatives, so the coefficients need never be seeded: they enter
/// as plain `f64` constants.
pub trait AffineFunction {
    /// The coefficient slots of z; their number is the length of g.
    fn coefficients(&self) -> Range<usize>;

    /// h at `z` with the coefficients taken from `lambda` (the coefficient
    /// slots of `z` are not read), writing g(z) into `g`.
    fn eval<D: Scalar>(&self, z: &[D], lambda: &[f64], g: &mut [D]) -> D;
}

/// A vector function of a vector, generic over the scalar type.
pub trait VectorFunction {
    /// Why an evaluation may fail (`std::convert::Infallible` if it cannot).
    type Error;

    /// Number of outputs.
    fn n_out(&self) -> usize;

    /// Writes the value at `z` into `out`.
    fn eval<D: Scalar>(&self, z: &[D], out: &mut [D]) -> Result<(), Self::Error>;
}

thread_local! {
    static REAL: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
    static FIRST: RefCell<Vec<First>> = const { RefCell::new(Vec::new()) };
    static SECOND: RefCell<Vec<Second>> = const { RefCell::new(Vec::new()) };
}

/// Runs `body` on a thread-local buffer of `len` elements; a re-entrant call
/// (the buffer already borrowed) gets a fresh one instead of panicking.
pub fn with_buffer<T: Copy + 'static, R>(
    key: &'static LocalKey<RefCell<Vec<T>>>,
    len: usize,
    fill: T,
    body: impl FnOnce(&mut [T]) -> R,
) -> R {
    key.with(|cell| match cell.try_borrow_mut() {
        Ok(mut buf) => {
            if buf.len() < len {
                buf.resize(len, fill);
            }
            body(&mut buf[..len])
        }
        Err(_) => body(&mut vec![fill; len]),
    })
}

/// The `part`-th run of `size` consecutive indices below `len`.
fn seed_range(part: usize, size: usize, len: usize) -> Range<usize> {
    part * size..((part + 1) * size).min(len)
}

/// Value of `f` at `z`.
pub fn value<F: ScalarFunction>(f: &F, z: &[f64]) -> f64 {
    with_buffer(&REAL, f.work_len(), 0.0, |work| f.eval(z, work))
}

/// Value of `f` at `z` and its gradient along the coordinates `dirs`.
pub fn gradient<F: ScalarFunction>(f: &F, z: &[f64], dirs: &[usize], grad: &mut [f64]) -> f64 {
    let nz = z.len();
    with_buffer(&FIRST, nz + f.work_len(), First::constant(0.0), |buf| {
        let (zd, work) = buf.split_at_mut(nz);
        let mut val = f64::NAN;
        for chunk in 0..dirs.len().div_ceil(CHUNK).max(1) {
            let range = seed_range(chunk, CHUNK, dirs.len());
            for (zi, &v) in zd.iter_mut().zip(z) {
                *zi = First::constant(v);
            }
            for (j, &d) in dirs[range.clone()].iter().enumerate() {
                zd[d] = zd[d].seeded1(j);
            }
            let r = f.eval(zd, work);
            val = r.re;
            for (j, g) in grad[range].iter_mut().enumerate() {
                *g = r.eps1[j];
            }
        }
        val
    })
}

/// Value, gradient and Hessian (row-major, `dirs.len()²`) of `f` at `z`
/// along the coordinates `dirs`; only the blocks on and above the diagonal
/// are evaluated, the rest by symmetry.
pub fn hessian<F: ScalarFunction>(
    f: &F,
    z: &[f64],
    dirs: &[usize],
    grad: &mut [f64],
    hess: &mut [f64],
) -> f64 {
    let nz = z.len();
    let k = dirs.len();
    with_buffer(&SECOND, nz + f.work_len(), Second::constant(0.0), |buf| {
        let (zd, work) = buf.split_at_mut(nz);
        let mut val = f64::NAN;
        let chunks = k.div_ceil(BLOCK).max(1);
        for ci in 0..chunks {
            let ri = seed_range(ci, BLOCK, k);
            for cj in ci..chunks {
                let rj = seed_range(cj, BLOCK, k);
                for (zi, &v) in zd.iter_mut().zip(z) {
                    *zi = Second::constant(v);
                }
                for (a, &d) in dirs[ri.clone()].iter().enumerate() {
                    zd[d] = zd[d].seeded1(a);
                }
                for (b, &d) in dirs[rj.clone()].iter().enumerate() {
                    zd[d] = zd[d].seeded2(b);
                }
                let r = f.eval(zd, work);
                val = r.re;
                if ci == cj {
                    for (a, g) in grad[ri.clone()].iter_mut().enumerate() {
                        *g = r.eps1[a];
                    }
                }
                for (a, i) in ri.clone().enumerate() {
                    for (b, j) in rj.clone().enumerate() {
                        let h = r.eps12[a][b];
                        hess[i * k + j] = h;
                        hess[j * k + i] = h;
                    }
                }
            }
        }
        val
    })
}

/// Gradient of the affine `f` at `z` (length `z.len()`, in z's indexing):
/// along `dirs` by dual numbers, along the coefficients as g. Other entries
/// are left as they are.
pub fn affine_gradient<F: AffineFunction>(f: &F, z: &[f64], dirs: &[usize], grad: &mut [f64]) {
    let nz = z.len();
    let coef = f.coefficients();
    let lambda = &z[coef.clone()];
    with_buffer(&FIRST, nz + coef.len(), First::constant(0.0), |buf| {
        let (zd, gd) = buf.split_at_mut(nz);
        for chunk in 0..dirs.len().div_ceil(CHUNK).max(1) {
            let range = seed_range(chunk, CHUNK, dirs.len());
            for (zi, &v) in zd.iter_mut().zip(z) {
                *zi = First::constant(v);
            }
            for (j, &d) in dirs[range.clone()].iter().enumerate() {
                zd[d] = zd[d].seeded1(j);
            }
            let r = f.eval(zd, lambda, gd);
            for (j, &d) in dirs[range].iter().enumerate() {
                grad[d] = r.eps1[j];
            }
        }
        for (g, d) in gd.iter().zip(coef) {
            grad[d] = g.re;
        }
    })
}

/// Gradient and Hessian of the affine `f` at `z`, both in z's indexing
/// (`hess` row-major `z.len()²`).
///
/// Only the rows `dirs[..rows]` and the coefficient rows are wanted, with
/// every column of `dirs` and of the coefficients: second derivatives come
/// from hyper-dual blocks along `dirs` on and above the diagonal (blocks
/// lying wholly in `dirs[rows..]` are skipped), the coefficient rows and
/// columns from the first derivatives of g in the same passes, and the
/// coefficient block is zero. Entries not computed are NaN.
pub fn affine_hessian<F: AffineFunction>(
    f: &F,
    z: &[f64],
    dirs: &[usize],
    rows: usize,
    grad: &mut [f64],
    hess: &mut [f64],
) {
    let nz = z.len();
    let k = dirs.len();
    let coef = f.coefficients();
    let lambda = &z[coef.clone()];
    hess.fill(f64::NAN);
    for i in coef.clone() {
        for j in coef.clone() {
            hess[i * nz + j] = 0.0;
        }
    }
    with_buffer(&SECOND, nz + coef.len(), Second::constant(0.0), |buf| {
        let (zd, gd) = buf.split_at_mut(nz);
        let chunks = k.div_ceil(BLOCK).max(1);
        // Chunk 0 holds a wanted row, so the passes (0, cj) reach every
        // column chunk and give the first derivatives through eps2.
        for ci in (0..chunks).take_while(|&ci| ci * BLOCK < rows.max(1)) {
            let ri = seed_range(ci, BLOCK, k);
            for cj in ci..chunks {
                let rj = seed_range(cj, BLOCK, k);
                for (zi, &v) in zd.iter_mut().zip(z) {
                    *zi = Second::constant(v);
                }
                for (a, &d) in dirs[ri.clone()].iter().enumerate() {
                    zd[d] = zd[d].seeded1(a);
                }
                for (b, &d) in dirs[rj.clone()].iter().enumerate() {
                    zd[d] = zd[d].seeded2(b);
                }
                let r = f.eval(zd, lambda, gd);
                if ci == 0 {
                    for (b, &d) in dirs[rj.clone()].iter().enumerate() {
                        grad[d] = r.eps2[b];
                        for (g, c) in gd.iter().zip(coef.clone()) {
                            let v = g.eps2[b];
                            hess[c * nz + d] = v;
                            hess[d * nz + c] = v;
                        }
                    }
                }
                for (a, &di) in dirs[ri.clone()].iter().enumerate() {
                    for (b, &dj) in dirs[rj.clone()].iter().enumerate() {
                        let h = r.eps12[a][b];
                        hess[di * nz + dj] = h;
                        hess[dj * nz + di] = h;
                    }
                }
            }
        }
        for (g, c) in gd.iter().zip(coef) {
            grad[c] = g.re;
        }
    })
}

/// Value (into `out`) and Jacobian (row-major, `n_out × dirs.len()`) of `f`
/// at `z` along the coordinates `dirs`.
pub fn jacobian<F: VectorFunction>(
    f: &F,
    z: &[f64],
    dirs: &[usize],
    out: &mut [f64],
    jac: &mut [f64],
) -> Result<(), F::Error> {
    let k = dirs.len();
    jacobian_entries(f, z, dirs, out, |i, c, d| jac[i * k + c] = d)
}

/// Value (into `out`) and Jacobian of `f` at `z` along the coordinates
/// `dirs`, handing each entry ∂f_i/∂z_{dirs\[c\]} to `entry(i, c, value)`.
pub fn jacobian_entries<F: VectorFunction>(
    f: &F,
    z: &[f64],
    dirs: &[usize],
    out: &mut [f64],
    entry: impl FnMut(usize, usize, f64),
) -> Result<(), F::Error> {
    let load = |zd: &mut [First]| {
        for (zi, &v) in zd.iter_mut().zip(z) {
            *zi = First::constant(v);
        }
    };
    chunked_jacobian(f, z.len(), dirs.len(), load, |c| dirs[c], out, entry)
}

/// [`jacobian_entries`] along every coordinate of z, the concatenation of
/// `parts` (as (y, p, λ)), without gathering z or listing its coordinates.
pub fn jacobian_entries_of_parts<F: VectorFunction>(
    f: &F,
    parts: &[&[f64]],
    out: &mut [f64],
    entry: impl FnMut(usize, usize, f64),
) -> Result<(), F::Error> {
    let nz = parts.iter().map(|part| part.len()).sum();
    let load = |zd: &mut [First]| {
        for (zi, &v) in zd.iter_mut().zip(parts.iter().flat_map(|part| part.iter())) {
            *zi = First::constant(v);
        }
    };
    chunked_jacobian(f, nz, nz, load, |c| c, out, entry)
}

/// The chunked passes of [`jacobian_entries`] over the `k` directions,
/// direction c the coordinate `coordinate(c)`, with z's `nz` constants
/// written by `load` before each chunk is seeded.
fn chunked_jacobian<F: VectorFunction>(
    f: &F,
    nz: usize,
    k: usize,
    load: impl Fn(&mut [First]),
    coordinate: impl Fn(usize) -> usize,
    out: &mut [f64],
    mut entry: impl FnMut(usize, usize, f64),
) -> Result<(), F::Error> {
    with_buffer(&FIRST, nz + f.n_out(), First::constant(0.0), |buf| {
        let (zd, od) = buf.split_at_mut(nz);
        for chunk in 0..k.div_ceil(CHUNK).max(1) {
            let range = seed_range(chunk, CHUNK, k);
            load(zd);
            for (j, c) in range.clone().enumerate() {
                let d = coordinate(c);
                zd[d] = zd[d].seeded1(j);
            }
            f.eval(zd, od)?;
            for (i, o) in od.iter().enumerate() {
                out[i] = o.re;
                for (j, c) in range.clone().enumerate() {
                    entry(i, c, o.eps1[j]);
                }
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    /// f(z) = (z₀ z₁₀ + z₅², sin(z₃) z₈, Σ zⱼ) on eleven coordinates: more
    /// directions than one chunk holds.
    struct Eleven;

    impl VectorFunction for Eleven {
        type Error = Infallible;
        fn n_out(&self) -> usize {
            3
        }
        fn eval<D: Scalar>(&self, z: &[D], out: &mut [D]) -> Result<(), Infallible> {
            out[0] = z[0] * z[10] + z[5] * z[5];
            out[1] = z[3].sin() * z[8];
            out[2] = z.iter().fold(D::from(0.0), |a, v| a + *v);
            Ok(())
        }
    }

    /// Along every coordinate of z given in parts, the hand derivatives,
    /// and bit for bit what `jacobian_entries` gives on the gathered z.
    #[test]
    fn a_jacobian_of_parts_is_the_gathered_one() {
        let z: Vec<f64> = (0..11).map(|i| 0.3 + 0.1 * i as f64).collect();
        let (y, rest) = z.split_at(8);
        let (p, lambda) = rest.split_at(2);
        let mut of_parts = [[f64::NAN; 11]; 3];
        let mut values = [f64::NAN; 3];
        let ok = jacobian_entries_of_parts(&Eleven, &[y, p, lambda], &mut values, |i, c, d| {
            of_parts[i][c] = d
        });
        assert!(ok.is_ok());
        let dirs: Vec<usize> = (0..11).collect();
        let mut gathered = [[f64::NAN; 11]; 3];
        let mut gathered_values = [f64::NAN; 3];
        let ok = jacobian_entries(&Eleven, &z, &dirs, &mut gathered_values, |i, c, d| {
            gathered[i][c] = d
        });
        assert!(ok.is_ok());
        assert_eq!(of_parts, gathered);
        assert_eq!(values, gathered_values);
        let mut want = [[0.0; 11]; 3];
        want[0][0] = z[10];
        want[0][10] = z[0];
        want[0][5] = 2.0 * z[5];
        want[1][3] = z[3].cos() * z[8];
        want[1][8] = z[3].sin();
        want[2] = [1.0; 11];
        for (got, want) in of_parts.iter().zip(&want) {
            for (g, w) in got.iter().zip(want) {
                assert!((g - w).abs() <= 1e-15, "{of_parts:?}");
            }
        }
    }
}
