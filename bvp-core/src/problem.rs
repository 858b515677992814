//! The problem-agnostic interface of a two-point boundary value problem (C.1)
//! extended with unknown constant parameters:
//!
//! ```text
//! y'(s) = F(s, y(s), p, λ),          s ∈ [a, b],  y ∈ Rⁿ, p ∈ R^{n_p}
//! G(y(a), y(b), p, λ) = 0,           G ∈ R^{n + n_p}
//! ```
//!
//! λ is the scalar continuation parameter: the BVP solver holds it fixed, the
//! continuation layer moves it. Unknown constants are parameters, not dummy
//! ODE components, so the collocation blocks stay n×n.

use std::ops::{Index, IndexMut};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The error a problem's function returns when it cannot be evaluated at a
/// point (a model that is undefined there, an inner iteration that did not
/// converge): any error type, boxed. The solver stops and hands it back
/// inside [`crate::SolveError::Problem`] with the point and the function.
pub type ProblemError = Box<dyn std::error::Error + Send + Sync>;

/// What a problem's function returns: `Ok(())` once it has written its
/// output, or why it could not.
pub type Evaluated = Result<(), ProblemError>;

/// Sizes of a problem: `n` ODE components and `n_params` unknown constants.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Dims {
    /// Number of ODE components n.
    pub n: usize,
    /// Number of unknown constant parameters n_p.
    pub n_params: usize,
}

impl Dims {
    /// Number of boundary residuals, n + n_p.
    pub fn n_bc(&self) -> usize {
        self.n + self.n_params
    }
}

/// Whether F is affine in (y, p) and G affine in (y(a), y(b), p).
///
/// A declared linear problem is solved with a single factorization per mesh
/// and no damping.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Linearity {
    /// F or G is nonlinear (the default).
    #[default]
    Nonlinear,
    /// F and G are affine in the unknowns.
    Linear,
}

/// F and G of (C.1) with unknown parameters; the values only.
///
/// Every method writes into a caller-owned buffer so that the solver's hot
/// loops never allocate, and returns [`Evaluated`]: an error stops the
/// solve and comes back as [`crate::SolveError::Problem`] with the point.
/// The solver may evaluate F and its Jacobian at several points at once on
/// different threads (see [`crate::Threading`]), hence `Sync`: scratch
/// space a problem needs belongs in the call or in thread-local storage,
/// not in a `RefCell`. A non-finite value written by the user, or an entry
/// left unwritten (the buffers arrive filled with NaN), is reported as
/// [`crate::SolveError::NonFinite`] with the point and the component.
pub trait BvpFunctions: Sync {
    /// Problem sizes.
    fn dims(&self) -> Dims;

    /// The interval [a, b], a < b.
    fn interval(&self) -> (f64, f64);

    /// Writes F(s, y, p, λ) into `f` (length n).
    fn ode(&self, s: f64, y: &[f64], p: &[f64], lambda: f64, f: &mut [f64]) -> Evaluated;

    /// Writes G(y(a), y(b), p, λ) into `g` (length n + n_p).
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], lambda: f64, g: &mut [f64]) -> Evaluated;

    /// Writes F at every point of `points` into `f`, point-major (n values
    /// per point, `f` arrives filled with NaN): the solver's passes over the
    /// collocation points and the quadrature points of the error indicators
    /// each make one call.
    ///
    /// The default calls [`Self::ode`] at each point, on the pool when the
    /// pass is threaded. Override it when one call over all points is
    /// cheaper than one per point (a problem defined in an interpreted
    /// language, vectorized over points); the override runs on the
    /// solver's thread.
    fn ode_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        f: &mut [f64],
    ) -> Result<(), PointError> {
        points.for_each(f, |s, y, out| self.ode(s, y, p, lambda, out))
    }

    /// [`Self::ode_batch`] for the error indicators' pass, which reads only
    /// the components that [`Self::error_controlled`] counts: the others
    /// may be written as 0 instead of evaluated. The default evaluates
    /// them all; a problem whose uncontrolled rows cost more than the rest
    /// (continuation's accumulators, which evaluate the reference point
    /// and tangent at every point) overrides it.
    fn ode_batch_controlled(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        f: &mut [f64],
    ) -> Result<(), PointError> {
        self.ode_batch(points, p, lambda, f)
    }

    /// Declares the problem linear; the default is nonlinear.
    fn linearity(&self) -> Linearity {
        Linearity::Nonlinear
    }

    /// Whether the solver's error control counts component `component` of
    /// y (0 ≤ `component` < n); the default counts every component.
    ///
    /// A component left out takes no part in the residual indicators, the
    /// mesh-halving estimate or the mesh placement; Newton's iteration and
    /// the parameters are unaffected. Leave out a component that only
    /// carries an auxiliary integral whose accuracy nobody reads, such as
    /// the arclength constraint that continuation appends: its integrand
    /// may be far harder to resolve than the solution (COLNEW's LTOL
    /// selects the controlled components the same way).
    fn error_controlled(&self, component: usize) -> bool {
        let _ = component;
        true
    }
}

/// The points of one evaluation pass, all at once: point i lies at `s()[i]`
/// with the value `y()[i·n..(i + 1)·n]`. See [`BvpFunctions::ode_batch`].
#[derive(Clone, Copy, Debug)]
pub struct Points<'a> {
    s: &'a [f64],
    y: &'a [f64],
    n: usize,
    min_len: usize,
}

impl<'a> Points<'a> {
    /// The points `s` with their values `y` (point-major, n per point),
    /// evaluated on the calling thread by [`Points::for_each`].
    pub fn new(s: &'a [f64], y: &'a [f64], n: usize) -> Self {
        Self::with_min_len(s, y, n, usize::MAX)
    }

    /// The same, with pool tasks of at least `min_len` points
    /// (`usize::MAX`: one task on the calling thread).
    pub(crate) fn with_min_len(s: &'a [f64], y: &'a [f64], n: usize, min_len: usize) -> Self {
        debug_assert_eq!(y.len(), s.len() * n);
        Self { s, y, n, min_len }
    }

    /// The same points with the values `y` (point-major, `n` per point),
    /// evaluated as these are (on the pool when the pass is threaded): how
    /// a problem that wraps another passes its batch on.
    pub fn with_values<'b>(&self, y: &'b [f64], n: usize) -> Points<'b>
    where
        'a: 'b,
    {
        debug_assert_eq!(y.len(), self.s.len() * n);
        Points {
            s: self.s,
            y,
            n,
            min_len: self.min_len,
        }
    }

    /// Other points `s` with their values `y` (point-major, `n` per
    /// point), evaluated as these are: how a problem that wraps another
    /// asks it for values elsewhere, such as a difference quotient's.
    pub fn elsewhere<'b>(&self, s: &'b [f64], y: &'b [f64], n: usize) -> Points<'b> {
        debug_assert_eq!(y.len(), s.len() * n);
        Points {
            s,
            y,
            n,
            min_len: self.min_len,
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }

    /// Number of components n of each value.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The points s.
    pub fn s(&self) -> &'a [f64] {
        self.s
    }

    /// The values, point-major.
    pub fn y(&self) -> &'a [f64] {
        self.y
    }

    /// Runs `eval(s, y, out)` at every point, `out` the point's chunk of
    /// `out_all` (`out_all.len() / self.len()` entries each), in parallel
    /// when the pass is threaded. The error is that of the failing point
    /// with the smallest s (the first at equal s).
    pub fn for_each(
        &self,
        out_all: &mut [f64],
        eval: impl Fn(f64, &[f64], &mut [f64]) -> Evaluated + Sync,
    ) -> Result<(), PointError> {
        self.for_each_indexed(out_all, |_, s, y, out| eval(s, y, out))
    }

    /// [`Points::for_each`] with the point's index first, `eval(i, s, y,
    /// out)`: how a problem that wraps another reads what it computed for
    /// point i in one batch before.
    pub fn for_each_indexed(
        &self,
        out_all: &mut [f64],
        eval: impl Fn(usize, f64, &[f64], &mut [f64]) -> Evaluated + Sync,
    ) -> Result<(), PointError> {
        if self.is_empty() {
            return Ok(());
        }
        let len = out_all.len() / self.len();
        let n = self.n;
        let at = |(i, out): (usize, &mut [f64])| {
            eval(i, self.s[i], &self.y[i * n..(i + 1) * n], out)
                .err()
                .map(|e| (i, e))
        };
        let first = |a: (usize, ProblemError), b: (usize, ProblemError)| {
            if (self.s[b.0], b.0) < (self.s[a.0], a.0) {
                b
            } else {
                a
            }
        };
        // On the calling thread without rayon's adaptors, whose cost per
        // point is not small beside a cheap F.
        let failed = if self.min_len == usize::MAX {
            out_all
                .chunks_mut(len.max(1))
                .enumerate()
                .filter_map(at)
                .reduce(first)
        } else {
            out_all
                .par_chunks_mut(len.max(1))
                .with_min_len(self.min_len)
                .enumerate()
                .filter_map(at)
                .reduce_with(first)
        };
        match failed {
            Some((i, source)) => Err(PointError {
                point: Some(i),
                source,
            }),
            None => Ok(()),
        }
    }
}

/// Why a batched evaluation failed: the problem's error and the index of
/// the point it belongs to, when the problem knows it (the solver reports
/// an error without a point at the pass's first point).
#[derive(Debug)]
pub struct PointError {
    /// The failing point's index in the [`Points`].
    pub point: Option<usize>,
    /// The problem's error.
    pub source: ProblemError,
}

impl PointError {
    /// An error of the whole batch, with no point.
    pub fn batch(source: impl Into<ProblemError>) -> Self {
        Self {
            point: None,
            source: source.into(),
        }
    }
}

/// A column-major block of a Jacobian in a buffer the solver owns: entry
/// (i, j) is `block[(i, j)]`.
pub struct Block<'a> {
    data: &'a mut [f64],
    rows: usize,
    cols: usize,
}

impl<'a> Block<'a> {
    /// The `rows`×`cols` block stored column by column in `data`, which must
    /// hold exactly rows·cols entries.
    pub fn new(data: &'a mut [f64], rows: usize, cols: usize) -> Self {
        debug_assert_eq!(data.len(), rows * cols);
        Self { data, rows, cols }
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Sets every entry to `value`.
    pub fn fill(&mut self, value: f64) {
        self.data.fill(value);
    }

    /// The entries, column by column.
    pub fn as_slice(&self) -> &[f64] {
        self.data
    }

    /// Column j, as a slice of `rows` entries.
    #[inline]
    pub fn column_mut(&mut self, j: usize) -> &mut [f64] {
        assert!(
            j < self.cols,
            "column {j} of a {}×{} block",
            self.rows,
            self.cols
        );
        &mut self.data[j * self.rows..(j + 1) * self.rows]
    }
}

impl Index<(usize, usize)> for Block<'_> {
    type Output = f64;
    #[inline]
    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        assert!(
            i < self.rows && j < self.cols,
            "entry ({i}, {j}) of a {}×{} block",
            self.rows,
            self.cols
        );
        &self.data[j * self.rows + i]
    }
}

impl IndexMut<(usize, usize)> for Block<'_> {
    #[inline]
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut f64 {
        assert!(
            i < self.rows && j < self.cols,
            "entry ({i}, {j}) of a {}×{} block",
            self.rows,
            self.cols
        );
        &mut self.data[j * self.rows + i]
    }
}

/// The Jacobians of F at one point: n×n, n×n_p and n×1 blocks.
///
/// The solver zeroes every block before the call, so an implementation only
/// writes the nonzero entries.
pub struct OdeJacobian<'a> {
    /// F_y (n×n).
    pub dy: Block<'a>,
    /// F_p (n×n_p).
    pub dp: Block<'a>,
    /// F_λ (n).
    pub dlambda: &'a mut [f64],
}

/// The Jacobians of G, blocks of (n + n_p) rows; zeroed before the call.
pub struct BcJacobian<'a> {
    /// G_{y(a)} ((n + n_p)×n).
    pub dya: Block<'a>,
    /// G_{y(b)} ((n + n_p)×n).
    pub dyb: Block<'a>,
    /// G_p ((n + n_p)×n_p).
    pub dp: Block<'a>,
    /// G_λ (n + n_p).
    pub dlambda: &'a mut [f64],
}

/// A direction (d_y at every point, d_p, d_λ) in which
/// [`BvpProblem::ode_directional_batch`] differentiates F.
#[derive(Clone, Copy, Debug)]
pub struct OdeDirection<'a> {
    /// d_y at every point, n entries each.
    pub y: &'a [f64],
    /// d_p, n_p entries.
    pub p: &'a [f64],
    /// d_λ.
    pub lambda: f64,
}

/// A BVP with its Jacobians F_y, F_p, F_λ, G_{y(a)}, G_{y(b)}, G_p, G_λ.
///
/// Implement it by hand, or write F and G once generically and wrap them in
/// [`crate::AutoDiff`] (exact forward-mode derivatives), or wrap a plain
/// [`BvpFunctions`] in [`crate::FiniteDiff`].
pub trait BvpProblem: BvpFunctions {
    /// Writes the Jacobians of F at (s, y, p, λ).
    fn ode_jacobian(
        &self,
        s: f64,
        y: &[f64],
        p: &[f64],
        lambda: f64,
        jac: OdeJacobian<'_>,
    ) -> Evaluated;

    /// Writes the Jacobians of G.
    fn bc_jacobian(
        &self,
        ya: &[f64],
        yb: &[f64],
        p: &[f64],
        lambda: f64,
        jac: BcJacobian<'_>,
    ) -> Evaluated;

    /// Writes ∂F/∂s at (s, y, p, λ) into `out`; `scratch` has length n.
    ///
    /// Only the sixth-order interpolant uses it (for y'' = F_s + F_y F). The
    /// default is a central difference with step 1e-6·max(1, |s|), whose
    /// error (about 1e-12 relative) is far below any tolerance the solver
    /// accepts; [`crate::AutoDiff`] overrides it with the exact derivative.
    fn ode_ds(
        &self,
        s: f64,
        y: &[f64],
        p: &[f64],
        lambda: f64,
        out: &mut [f64],
        scratch: &mut [f64],
    ) -> Evaluated {
        let step = s_step(s);
        self.ode(s + step, y, p, lambda, out)?;
        self.ode(s - step, y, p, lambda, scratch)?;
        for (o, m) in out.iter_mut().zip(scratch.iter()) {
            *o = (*o - m) / (2.0 * step);
        }
        Ok(())
    }

    /// Writes the Jacobians of F at every point of `points` into `jac`:
    /// per point, n·(n + n_p + 1) entries, the column-major n×n F_y, then
    /// the n×n_p F_p, then the n entries of F_λ; zeroed before the call.
    /// One call per pass, as [`BvpFunctions::ode_batch`]; the default calls
    /// [`Self::ode_jacobian`] at each point, on the pool when the pass is
    /// threaded.
    fn ode_jacobian_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        jac: &mut [f64],
    ) -> Result<(), PointError> {
        let Dims { n, n_params: np } = self.dims();
        points.for_each(jac, |s, y, chunk| {
            let (fy, rest) = chunk.split_at_mut(n * n);
            let (fp, dl) = rest.split_at_mut(n * np);
            self.ode_jacobian(
                s,
                y,
                p,
                lambda,
                OdeJacobian {
                    dy: Block::new(fy, n, n),
                    dp: Block::new(fp, n, np),
                    dlambda: dl,
                },
            )
        })
    }

    /// Writes ∂F/∂s at every point of `points` into `out` (n per point).
    /// The default calls [`Self::ode_ds`] at each point in turn.
    fn ode_ds_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        let n = points.n();
        let mut scratch = vec![0.0; n];
        for (i, (&s, o)) in points.s().iter().zip(out.chunks_exact_mut(n)).enumerate() {
            self.ode_ds(
                s,
                &points.y()[i * n..(i + 1) * n],
                p,
                lambda,
                o,
                &mut scratch,
            )
            .map_err(|source| PointError {
                point: Some(i),
                source,
            })?;
        }
        Ok(())
    }

    /// Writes F_y d_y + F_p d_p + F_λ d_λ, the derivative of F along
    /// `direction`, at every point of `points` into `out` (n per point,
    /// with the point's own d_y). The default forms the Jacobians by
    /// [`Self::ode_jacobian_batch`]; [`crate::AutoDiff`] takes one
    /// forward-mode direction per point instead, at about the cost of two
    /// evaluations of F.
    fn ode_directional_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        direction: OdeDirection<'_>,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        ode_directional_by_jacobians(self, points, p, lambda, direction, out)
    }

    /// Whether [`Self::ode_directional_batch`] costs about an evaluation of
    /// F rather than the Jacobians: a caller that keeps Jacobians it has
    /// formed takes the directional derivative instead only then. Default
    /// false; [`crate::AutoDiff`] says true.
    fn cheap_directional_derivative(&self) -> bool {
        false
    }
}

/// [`BvpProblem::ode_directional_batch`]'s default: the Jacobians by
/// [`BvpProblem::ode_jacobian_batch`], times the direction.
pub fn ode_directional_by_jacobians<P: BvpProblem + ?Sized>(
    problem: &P,
    points: Points<'_>,
    p: &[f64],
    lambda: f64,
    direction: OdeDirection<'_>,
    out: &mut [f64],
) -> Result<(), PointError> {
    let Dims { n, n_params: np } = problem.dims();
    let len = n * (n + np + 1);
    let mut jac = vec![0.0; points.len() * len];
    problem.ode_jacobian_batch(points, p, lambda, &mut jac)?;
    for ((o, j), dy) in out
        .chunks_exact_mut(n)
        .zip(jac.chunks_exact(len))
        .zip(direction.y.chunks_exact(n))
    {
        jacobian_times(j, n, np, dy, direction.p, direction.lambda, o);
    }
    Ok(())
}

/// F_y d_y + F_p d_p + F_λ d_λ from one point's Jacobians `jac`, laid out
/// as [`BvpProblem::ode_jacobian_batch`] writes them.
fn jacobian_times(
    jac: &[f64],
    n: usize,
    np: usize,
    dy: &[f64],
    dp: &[f64],
    dl: f64,
    out: &mut [f64],
) {
    let (fy, rest) = jac.split_at(n * n);
    let (fp, fl) = rest.split_at(n * np);
    for (o, f) in out.iter_mut().zip(fl) {
        *o = f * dl;
    }
    for (column, d) in fy
        .chunks_exact(n)
        .chain(fp.chunks_exact(n))
        .zip(dy.iter().chain(dp))
    {
        for (o, f) in out.iter_mut().zip(column) {
            *o += f * d;
        }
    }
}

/// The step of [`BvpProblem::ode_ds`]'s default central difference at s.
fn s_step(s: f64) -> f64 {
    1e-6 * s.abs().max(1.0)
}

/// ∂F/∂s at every point of `points` into `out`: the central difference of
/// [`BvpProblem::ode_ds`]'s default, term for term, from two batched
/// evaluations. `eval(s, out)` writes F at the points shifted to `s`, with
/// their own values, into `out`; how a problem whose batched F is cheaper
/// than its points one by one overrides [`BvpProblem::ode_ds_batch`].
pub fn ode_ds_central_difference(
    points: &Points<'_>,
    out: &mut [f64],
    mut eval: impl FnMut(&[f64], &mut [f64]) -> Result<(), PointError>,
) -> Result<(), PointError> {
    let n = points.n();
    let steps: Vec<f64> = points.s().iter().map(|&s| s_step(s)).collect();
    let shifted = |sign: f64| -> Vec<f64> {
        points
            .s()
            .iter()
            .zip(&steps)
            .map(|(s, h)| s + sign * h)
            .collect()
    };
    eval(&shifted(1.0), out)?;
    let mut minus = vec![0.0; out.len()];
    eval(&shifted(-1.0), &mut minus)?;
    for ((o, m), h) in out
        .chunks_exact_mut(n)
        .zip(minus.chunks_exact(n))
        .zip(&steps)
    {
        for (o, m) in o.iter_mut().zip(m) {
            *o = (*o - m) / (2.0 * h);
        }
    }
    Ok(())
}

impl<T: BvpFunctions + ?Sized> BvpFunctions for &T {
    fn dims(&self) -> Dims {
        (**self).dims()
    }
    fn interval(&self) -> (f64, f64) {
        (**self).interval()
    }
    fn ode(&self, s: f64, y: &[f64], p: &[f64], lambda: f64, f: &mut [f64]) -> Evaluated {
        (**self).ode(s, y, p, lambda, f)
    }
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], lambda: f64, g: &mut [f64]) -> Evaluated {
        (**self).bc(ya, yb, p, lambda, g)
    }
    fn ode_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        f: &mut [f64],
    ) -> Result<(), PointError> {
        (**self).ode_batch(points, p, lambda, f)
    }
    fn ode_batch_controlled(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        f: &mut [f64],
    ) -> Result<(), PointError> {
        (**self).ode_batch_controlled(points, p, lambda, f)
    }
    fn linearity(&self) -> Linearity {
        (**self).linearity()
    }
    fn error_controlled(&self, component: usize) -> bool {
        (**self).error_controlled(component)
    }
}

impl<T: BvpProblem + ?Sized> BvpProblem for &T {
    fn ode_jacobian(
        &self,
        s: f64,
        y: &[f64],
        p: &[f64],
        lambda: f64,
        jac: OdeJacobian<'_>,
    ) -> Evaluated {
        (**self).ode_jacobian(s, y, p, lambda, jac)
    }
    fn bc_jacobian(
        &self,
        ya: &[f64],
        yb: &[f64],
        p: &[f64],
        lambda: f64,
        jac: BcJacobian<'_>,
    ) -> Evaluated {
        (**self).bc_jacobian(ya, yb, p, lambda, jac)
    }
    fn ode_ds(
        &self,
        s: f64,
        y: &[f64],
        p: &[f64],
        lambda: f64,
        out: &mut [f64],
        scratch: &mut [f64],
    ) -> Evaluated {
        (**self).ode_ds(s, y, p, lambda, out, scratch)
    }
    fn ode_jacobian_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        jac: &mut [f64],
    ) -> Result<(), PointError> {
        (**self).ode_jacobian_batch(points, p, lambda, jac)
    }
    fn ode_ds_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        (**self).ode_ds_batch(points, p, lambda, out)
    }
    fn ode_directional_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        direction: OdeDirection<'_>,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        (**self).ode_directional_batch(points, p, lambda, direction, out)
    }
    fn cheap_directional_derivative(&self) -> bool {
        (**self).cheap_directional_derivative()
    }
}
