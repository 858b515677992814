//! Exact Jacobians by forward-mode automatic differentiation.
//!
//! The user writes F and G once, generically over a num-dual scalar; the
//! adaptor evaluates them with vector dual numbers carrying `CHUNK`
//! directional derivatives at a time (ForwardDiff.jl's chunking), so a
//! Jacobian with v input variables costs ⌈v / CHUNK⌉ evaluations and no
//! allocation after the first call on a thread.

use std::cell::RefCell;

use num_dual::{Dual64, DualNum, DualSVec64};

use crate::problem::{
    BcJacobian, BvpFunctions, BvpProblem, Dims, Evaluated, Linearity, OdeJacobian,
};

/// The scalar type of functions written once for values and derivatives:
/// `f64`, or a forward-mode dual number over `f64` (possibly nested) from
/// the re-exported [`num_dual`](crate::num_dual). Constants enter as
/// `D::from(2.0)`, and arithmetic with plain `f64` works with the `f64` on
/// the right only (`x * 2.0`, not `2.0 * x`: the dual types cannot
/// implement `Mul<D> for f64` for every `D`).
pub trait Scalar: DualNum<Primitive = f64> + Copy {}

impl<D: DualNum<Primitive = f64> + Copy> Scalar for D {}

/// Directions carried per evaluation.
const CHUNK: usize = 8;
type Chunk = DualSVec64<CHUNK>;

/// F and G of a BVP written generically over a [`Scalar`] `D`.
///
/// `D` supports the arithmetic operators (with `f64` on the right) and the
/// elementary functions of [`DualNum`]. `Sync` as [`BvpFunctions`] is, and
/// fallible as it is.
pub trait AdFunctions: Sync {
    /// Problem sizes.
    fn dims(&self) -> Dims;
    /// The interval [a, b].
    fn interval(&self) -> (f64, f64);
    /// Writes F(s, y, p, λ) into `f`.
    fn ode<D: Scalar>(&self, s: D, y: &[D], p: &[D], lambda: D, f: &mut [D]) -> Evaluated;
    /// Writes G(y(a), y(b), p, λ) into `g`.
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], p: &[D], lambda: D, g: &mut [D]) -> Evaluated;
    /// Declares the problem linear; the default is nonlinear.
    fn linearity(&self) -> Linearity {
        Linearity::Nonlinear
    }
}

/// Wraps an [`AdFunctions`] problem into a [`BvpProblem`] with exact
/// Jacobians.
#[derive(Clone, Debug)]
pub struct AutoDiff<P> {
    problem: P,
}

impl<P> AutoDiff<P> {
    /// Wraps `problem`.
    pub fn new(problem: P) -> Self {
        Self { problem }
    }

    /// The wrapped problem.
    pub fn inner(&self) -> &P {
        &self.problem
    }
}

#[derive(Default)]
struct Scratch {
    inputs: Vec<Chunk>,
    outputs: Vec<Chunk>,
    scalar_inputs: Vec<Dual64>,
    scalar_outputs: Vec<Dual64>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// Seeds `values` as dual numbers, marking the variables with global index
/// in [first, first + CHUNK) (global index = `offset` + position).
fn seed(out: &mut [Chunk], values: &[f64], offset: usize, first: usize) {
    for (i, (o, v)) in out.iter_mut().zip(values).enumerate() {
        let g = offset + i;
        *o = if g >= first && g < first + CHUNK {
            Chunk::from_re(*v).derivative(g - first)
        } else {
            Chunk::from_re(*v)
        };
    }
}

fn derivative(x: &Chunk, k: usize) -> f64 {
    x.eps.0.as_ref().map_or(0.0, |m| m[k])
}

impl<P: AdFunctions> BvpFunctions for AutoDiff<P> {
    fn dims(&self) -> Dims {
        self.problem.dims()
    }
    fn interval(&self) -> (f64, f64) {
        self.problem.interval()
    }
    fn ode(&self, s: f64, y: &[f64], p: &[f64], lambda: f64, f: &mut [f64]) -> Evaluated {
        self.problem.ode(s, y, p, lambda, f)
    }
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], lambda: f64, g: &mut [f64]) -> Evaluated {
        self.problem.bc(ya, yb, p, lambda, g)
    }
    fn linearity(&self) -> Linearity {
        self.problem.linearity()
    }
}

impl<P: AdFunctions> BvpProblem for AutoDiff<P> {
    fn ode_jacobian(
        &self,
        s: f64,
        y: &[f64],
        p: &[f64],
        lambda: f64,
        mut jac: OdeJacobian<'_>,
    ) -> Evaluated {
        let Dims { n, n_params: np } = self.problem.dims();
        let vars = n + np + 1;
        SCRATCH.with(|cell| {
            let mut scratch = cell.borrow_mut();
            let Scratch {
                inputs, outputs, ..
            } = &mut *scratch;
            inputs.resize(n + np + 1, Chunk::from_re(0.0));
            outputs.resize(n, Chunk::from_re(0.0));
            for first in (0..vars).step_by(CHUNK) {
                let (yd, rest) = inputs.split_at_mut(n);
                let (pd, ld) = rest.split_at_mut(np);
                seed(yd, y, 0, first);
                seed(pd, p, n, first);
                seed(ld, &[lambda], n + np, first);
                self.problem
                    .ode(Chunk::from_re(s), yd, pd, ld[0], outputs)?;
                for v in first..(first + CHUNK).min(vars) {
                    for (i, out) in outputs.iter().enumerate() {
                        let d = derivative(out, v - first);
                        if v < n {
                            jac.dy[(i, v)] = d;
                        } else if v < n + np {
                            jac.dp[(i, v - n)] = d;
                        } else {
                            jac.dlambda[i] = d;
                        }
                    }
                }
            }
            Ok(())
        })
    }

    fn bc_jacobian(
        &self,
        ya: &[f64],
        yb: &[f64],
        p: &[f64],
        lambda: f64,
        mut jac: BcJacobian<'_>,
    ) -> Evaluated {
        let Dims { n, n_params: np } = self.problem.dims();
        let vars = 2 * n + np + 1;
        SCRATCH.with(|cell| {
            let mut scratch = cell.borrow_mut();
            let Scratch {
                inputs, outputs, ..
            } = &mut *scratch;
            inputs.resize(vars, Chunk::from_re(0.0));
            outputs.resize(n + np, Chunk::from_re(0.0));
            for first in (0..vars).step_by(CHUNK) {
                let (ad, rest) = inputs.split_at_mut(n);
                let (bd, rest) = rest.split_at_mut(n);
                let (pd, ld) = rest.split_at_mut(np);
                seed(ad, ya, 0, first);
                seed(bd, yb, n, first);
                seed(pd, p, 2 * n, first);
                seed(ld, &[lambda], 2 * n + np, first);
                self.problem.bc(ad, bd, pd, ld[0], outputs)?;
                for v in first..(first + CHUNK).min(vars) {
                    for (i, out) in outputs.iter().enumerate() {
                        let d = derivative(out, v - first);
                        if v < n {
                            jac.dya[(i, v)] = d;
                        } else if v < 2 * n {
                            jac.dyb[(i, v - n)] = d;
                        } else if v < 2 * n + np {
                            jac.dp[(i, v - 2 * n)] = d;
                        } else {
                            jac.dlambda[i] = d;
                        }
                    }
                }
            }
            Ok(())
        })
    }

    fn ode_ds(
        &self,
        s: f64,
        y: &[f64],
        p: &[f64],
        lambda: f64,
        out: &mut [f64],
        _scratch: &mut [f64],
    ) -> Evaluated {
        let Dims { n, n_params: np } = self.problem.dims();
        SCRATCH.with(|cell| {
            let mut scratch = cell.borrow_mut();
            let Scratch {
                scalar_inputs,
                scalar_outputs,
                ..
            } = &mut *scratch;
            scalar_inputs.clear();
            scalar_inputs.extend(y.iter().chain(p).map(|v| Dual64::from_re(*v)));
            scalar_outputs.resize(n, Dual64::from_re(0.0));
            let (yd, pd) = scalar_inputs.split_at(n);
            debug_assert_eq!(pd.len(), np);
            self.problem.ode(
                Dual64::from_re(s).derivative(),
                yd,
                pd,
                Dual64::from_re(lambda),
                scalar_outputs,
            )?;
            for (o, d) in out.iter_mut().zip(scalar_outputs.iter()) {
                *o = d.eps;
            }
            Ok(())
        })
    }
}
