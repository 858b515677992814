//! Jacobians by central finite differences: the fallback for problems whose
//! F and G cannot be written generically, and the reference of
//! [`crate::check_jacobians`].

use std::cell::RefCell;

use crate::problem::{
    BcJacobian, BvpFunctions, BvpProblem, Dims, Evaluated, Linearity, OdeJacobian, PointError,
    Points,
};

/// Relative step of the central differences, ε^{1/3} (balances truncation
/// O(h²) against rounding O(ε/h)): about 6e-6.
const STEP: f64 = 6.055_454_452_393_343e-6;

/// Wraps a [`BvpFunctions`] problem into a [`BvpProblem`] whose Jacobians
/// are central differences with step 6e-6·max(1, |x_j|) (about 1e-10
/// relative accuracy for well-scaled smooth functions).
#[derive(Clone, Debug)]
pub struct FiniteDiff<P> {
    problem: P,
}

impl<P> FiniteDiff<P> {
    /// Wraps `problem`.
    pub fn new(problem: P) -> Self {
        Self { problem }
    }

    /// The wrapped problem.
    pub fn inner(&self) -> &P {
        &self.problem
    }

    /// The wrapped problem, to change.
    pub(crate) fn inner_mut(&mut self) -> &mut P {
        &mut self.problem
    }
}

#[derive(Default)]
struct Scratch {
    x: Vec<f64>,
    plus: Vec<f64>,
    minus: Vec<f64>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

fn step(x: f64) -> f64 {
    STEP * x.abs().max(1.0)
}

impl<P: BvpFunctions> BvpFunctions for FiniteDiff<P> {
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
    fn ode_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        f: &mut [f64],
    ) -> Result<(), PointError> {
        self.problem.ode_batch(points, p, lambda, f)
    }
    fn ode_batch_controlled(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        f: &mut [f64],
    ) -> Result<(), PointError> {
        self.problem.ode_batch_controlled(points, p, lambda, f)
    }
    fn linearity(&self) -> Linearity {
        self.problem.linearity()
    }
    fn error_controlled(&self, component: usize) -> bool {
        self.problem.error_controlled(component)
    }
}

impl<P: BvpFunctions> BvpProblem for FiniteDiff<P> {
    fn ode_jacobian(
        &self,
        s: f64,
        y: &[f64],
        p: &[f64],
        lambda: f64,
        mut jac: OdeJacobian<'_>,
    ) -> Evaluated {
        let Dims { n, n_params: np } = self.problem.dims();
        SCRATCH.with(|cell| {
            let mut scratch = cell.borrow_mut();
            let Scratch { x, plus, minus } = &mut *scratch;
            x.clear();
            x.extend_from_slice(y);
            x.extend_from_slice(p);
            x.push(lambda);
            plus.resize(n, 0.0);
            minus.resize(n, 0.0);
            for v in 0..n + np + 1 {
                let original = x[v];
                let h = step(original);
                x[v] = original + h;
                self.problem
                    .ode(s, &x[..n], &x[n..n + np], x[n + np], plus)?;
                x[v] = original - h;
                self.problem
                    .ode(s, &x[..n], &x[n..n + np], x[n + np], minus)?;
                x[v] = original;
                for i in 0..n {
                    let d = (plus[i] - minus[i]) / (2.0 * h);
                    if v < n {
                        jac.dy[(i, v)] = d;
                    } else if v < n + np {
                        jac.dp[(i, v - n)] = d;
                    } else {
                        jac.dlambda[i] = d;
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
        SCRATCH.with(|cell| {
            let mut scratch = cell.borrow_mut();
            let Scratch { x, plus, minus } = &mut *scratch;
            x.clear();
            x.extend_from_slice(ya);
            x.extend_from_slice(yb);
            x.extend_from_slice(p);
            x.push(lambda);
            plus.resize(n + np, 0.0);
            minus.resize(n + np, 0.0);
            let split = 2 * n + np;
            for v in 0..split + 1 {
                let original = x[v];
                let h = step(original);
                x[v] = original + h;
                self.problem
                    .bc(&x[..n], &x[n..2 * n], &x[2 * n..split], x[split], plus)?;
                x[v] = original - h;
                self.problem
                    .bc(&x[..n], &x[n..2 * n], &x[2 * n..split], x[split], minus)?;
                x[v] = original;
                for i in 0..n + np {
                    let d = (plus[i] - minus[i]) / (2.0 * h);
                    if v < n {
                        jac.dya[(i, v)] = d;
                    } else if v < 2 * n {
                        jac.dyb[(i, v - n)] = d;
                    } else if v < split {
                        jac.dp[(i, v - 2 * n)] = d;
                    } else {
                        jac.dlambda[i] = d;
                    }
                }
            }
            Ok(())
        })
    }
}
