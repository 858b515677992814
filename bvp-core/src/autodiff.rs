//! Exact Jacobians by forward-mode automatic differentiation.
//!
//! The user writes F and G once, generically over a num-dual scalar; the
//! adaptor differentiates them with the chunked forward mode of
//! [`crate::ad`], without allocation after the first call on a thread.

use std::cell::RefCell;

use num_dual::{Dual64, DualNum};

use crate::ad::{self, VectorFunction};
use crate::problem::{
    BcJacobian, BvpFunctions, BvpProblem, Dims, Evaluated, Linearity, OdeDirection, OdeJacobian,
    PointError, Points, ProblemError,
};

/// The scalar type of functions written once for values and derivatives:
/// `f64`, or a forward-mode dual number over `f64` (possibly nested) from
/// the re-exported [`num_dual`](crate::num_dual). Constants enter as
/// `D::from(2.0)`, and arithmetic with plain `f64` works with the `f64` on
/// the right only (`x * 2.0`, not `2.0 * x`: the dual types cannot
/// implement `Mul<D> for f64` for every `D`).
pub trait Scalar: DualNum<Primitive = f64> + Copy {}

impl<D: DualNum<Primitive = f64> + Copy> Scalar for D {}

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
    /// Whether the error control counts this component of y
    /// ([`BvpFunctions::error_controlled`]); the default counts every one.
    fn error_controlled(&self, component: usize) -> bool {
        let _ = component;
        true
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

/// F at a fixed s as a function of z = (y, p, λ).
struct OdeAt<'a, P> {
    problem: &'a P,
    s: f64,
    dims: Dims,
}

impl<P: AdFunctions> VectorFunction for OdeAt<'_, P> {
    type Error = ProblemError;

    fn n_out(&self) -> usize {
        self.dims.n
    }
    fn eval<D: Scalar>(&self, z: &[D], out: &mut [D]) -> Evaluated {
        let Dims { n, n_params: np } = self.dims;
        self.problem
            .ode(D::from(self.s), &z[..n], &z[n..n + np], z[n + np], out)
    }
}

/// G as a function of z = (y(a), y(b), p, λ).
struct BcOf<'a, P> {
    problem: &'a P,
    dims: Dims,
}

impl<P: AdFunctions> VectorFunction for BcOf<'_, P> {
    type Error = ProblemError;

    fn n_out(&self) -> usize {
        self.dims.n_bc()
    }
    fn eval<D: Scalar>(&self, z: &[D], out: &mut [D]) -> Evaluated {
        let Dims { n, n_params: np } = self.dims;
        let (ya, rest) = z.split_at(n);
        let (yb, rest) = rest.split_at(n);
        self.problem.bc(ya, yb, &rest[..np], rest[np], out)
    }
}

/// Scratch of the Jacobian passes: the values, and the scalar duals of
/// dF/ds.
#[derive(Default)]
struct Scratch {
    values: Vec<f64>,
    scalar_inputs: Vec<Dual64>,
    scalar_outputs: Vec<Dual64>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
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
    fn error_controlled(&self, component: usize) -> bool {
        self.problem.error_controlled(component)
    }
}

impl<P: AdFunctions> AutoDiff<P> {
    /// d/dε F(s + ε d_s, y + ε d_y, p + ε d_p, λ + ε d_λ) at ε = 0 into
    /// `out`, one dual number carrying the direction (absent d_y or d_p:
    /// zero), with each argument given as (value, derivative).
    #[allow(clippy::too_many_arguments)]
    fn derivative_along(
        &self,
        (s, ds): (f64, f64),
        y: &[f64],
        dy: Option<&[f64]>,
        p: &[f64],
        dp: Option<&[f64]>,
        (lambda, dl): (f64, f64),
        out: &mut [f64],
    ) -> Evaluated {
        let n = self.problem.dims().n;
        let dual =
            |v: &[f64], d: Option<&[f64]>, k: usize| Dual64::new(v[k], d.map_or(0.0, |d| d[k]));
        SCRATCH.with(|cell| {
            let mut scratch = cell.borrow_mut();
            let Scratch {
                scalar_inputs,
                scalar_outputs,
                ..
            } = &mut *scratch;
            scalar_inputs.clear();
            scalar_inputs.extend((0..y.len()).map(|k| dual(y, dy, k)));
            scalar_inputs.extend((0..p.len()).map(|k| dual(p, dp, k)));
            scalar_outputs.resize(n, Dual64::from_re(0.0));
            let (yd, pd) = scalar_inputs.split_at(n);
            self.problem.ode(
                Dual64::new(s, ds),
                yd,
                pd,
                Dual64::new(lambda, dl),
                scalar_outputs,
            )?;
            for (o, d) in out.iter_mut().zip(scalar_outputs.iter()) {
                *o = d.eps;
            }
            Ok(())
        })
    }
}

impl<P: AdFunctions> AutoDiff<P> {
    /// The Jacobian of F at (s, y, p, λ) along (y, p, λ), handing each
    /// entry ∂F_i/∂z_c to `entry(i, c, value)`.
    fn ode_jacobian_entries(
        &self,
        s: f64,
        y: &[f64],
        p: &[f64],
        lambda: f64,
        entry: impl FnMut(usize, usize, f64),
    ) -> Evaluated {
        let dims = self.problem.dims();
        let f = OdeAt {
            problem: &self.problem,
            s,
            dims,
        };
        SCRATCH.with(|cell| {
            let values = &mut cell.borrow_mut().values;
            values.resize(dims.n, 0.0);
            ad::jacobian_entries_of_parts(&f, &[y, p, &[lambda]], values, entry)
        })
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
        let dims = self.problem.dims();
        let (n, np) = (dims.n, dims.n_params);
        self.ode_jacobian_entries(s, y, p, lambda, |i, v, d| {
            if v < n {
                jac.dy[(i, v)] = d;
            } else if v < n + np {
                jac.dp[(i, v - n)] = d;
            } else {
                jac.dlambda[i] = d;
            }
        })
    }

    /// A batch lays out each point's F_y, F_p and F_λ as one column-major
    /// n × (n + n_p + 1) matrix whose column c is direction c, so each
    /// entry is stored where it goes, without choosing a block.
    fn ode_jacobian_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        jac: &mut [f64],
    ) -> Result<(), PointError> {
        let n = self.problem.dims().n;
        points.for_each(jac, |s, y, chunk| {
            self.ode_jacobian_entries(s, y, p, lambda, |i, c, d| chunk[c * n + i] = d)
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
        let dims = self.problem.dims();
        let (n, np) = (dims.n, dims.n_params);
        let g = BcOf {
            problem: &self.problem,
            dims,
        };
        SCRATCH.with(|cell| {
            let values = &mut cell.borrow_mut().values;
            values.resize(dims.n_bc(), 0.0);
            ad::jacobian_entries_of_parts(&g, &[ya, yb, p, &[lambda]], values, |i, v, d| {
                if v < n {
                    jac.dya[(i, v)] = d;
                } else if v < 2 * n {
                    jac.dyb[(i, v - n)] = d;
                } else if v < 2 * n + np {
                    jac.dp[(i, v - 2 * n)] = d;
                } else {
                    jac.dlambda[i] = d;
                }
            })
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
        self.derivative_along((s, 1.0), y, None, p, None, (lambda, 0.0), out)
    }

    fn cheap_directional_derivative(&self) -> bool {
        true
    }

    /// One dual number per point carries the direction through F.
    fn ode_directional_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        direction: OdeDirection<'_>,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        let n = self.problem.dims().n;
        points.for_each_indexed(out, |i, s, y, out| {
            let dy = &direction.y[i * n..(i + 1) * n];
            self.derivative_along(
                (s, 0.0),
                y,
                Some(dy),
                p,
                Some(direction.p),
                (lambda, direction.lambda),
                out,
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::Block;

    /// Nonlinear in y, p and λ, with s explicit.
    struct Mixed;

    impl AdFunctions for Mixed {
        fn dims(&self) -> Dims {
            Dims { n: 2, n_params: 1 }
        }
        fn interval(&self) -> (f64, f64) {
            (0.0, 1.0)
        }
        fn ode<D: Scalar>(&self, s: D, y: &[D], p: &[D], lambda: D, f: &mut [D]) -> Evaluated {
            f[0] = y[1] * y[0].sin() + p[0] * s;
            f[1] = lambda * y[0].exp() - p[0] * y[1] * y[1];
            Ok(())
        }
        fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], p: &[D], _l: D, g: &mut [D]) -> Evaluated {
            g[0] = ya[0];
            g[1] = yb[0] - 1.0;
            g[2] = ya[1] - p[0];
            Ok(())
        }
    }

    /// The batch's Jacobians at three points: the hand derivatives of
    /// `Mixed`, and bit for bit the per-point `ode_jacobian`'s.
    #[test]
    fn batched_jacobians_are_the_hand_derivatives_and_the_per_point_ones() {
        let problem = AutoDiff::new(Mixed);
        let s = [0.1, 0.5, 0.9];
        let y = [0.3, -0.2, 1.1, 0.4, -0.7, 0.8];
        let (p, lambda) = ([0.6], 1.3);
        // Per point: F_y (2×2, column-major), F_p, F_λ.
        let mut batch = [0.0; 3 * 8];
        assert!(problem
            .ode_jacobian_batch(Points::new(&s, &y, 2), &p, lambda, &mut batch)
            .is_ok());
        for (i, got) in batch.chunks_exact(8).enumerate() {
            let (y0, y1) = (y[2 * i], y[2 * i + 1]);
            let want = [
                y1 * y0.cos(),
                lambda * y0.exp(),
                y0.sin(),
                -2.0 * p[0] * y1,
                s[i],
                -y1 * y1,
                0.0,
                y0.exp(),
            ];
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g - w).abs() <= 1e-15 * w.abs().max(1.0),
                    "{got:?} {want:?}"
                );
            }
            let mut one = [0.0; 8];
            let (fy, rest) = one.split_at_mut(4);
            let (fp, fl) = rest.split_at_mut(2);
            let jac = OdeJacobian {
                dy: Block::new(fy, 2, 2),
                dp: Block::new(fp, 2, 1),
                dlambda: fl,
            };
            assert!(problem
                .ode_jacobian(s[i], &y[2 * i..2 * i + 2], &p, lambda, jac)
                .is_ok());
            assert_eq!(got, one);
        }
    }

    /// The forward-mode derivative along a direction against the
    /// Jacobians times the direction, at three points.
    #[test]
    fn directional_derivative_is_the_jacobians_times_the_direction() {
        let problem = AutoDiff::new(Mixed);
        let s = [0.1, 0.5, 0.9];
        let y = [0.3, -0.2, 1.1, 0.4, -0.7, 0.8];
        let (p, lambda) = ([0.6], 1.3);
        let dy = [0.5, 1.0, -0.25, 2.0, 0.0, -1.5];
        let direction = OdeDirection {
            y: &dy,
            p: &[0.75],
            lambda: -0.4,
        };
        let mut along = [f64::NAN; 6];
        assert!(problem
            .ode_directional_batch(Points::new(&s, &y, 2), &p, lambda, direction, &mut along)
            .is_ok());
        for i in 0..3 {
            let mut fy = [0.0; 4];
            let mut fp = [0.0; 2];
            let mut fl = [0.0; 2];
            let jac = OdeJacobian {
                dy: Block::new(&mut fy, 2, 2),
                dp: Block::new(&mut fp, 2, 1),
                dlambda: &mut fl,
            };
            assert!(problem
                .ode_jacobian(s[i], &y[2 * i..2 * i + 2], &p, lambda, jac)
                .is_ok());
            for r in 0..2 {
                let want =
                    fy[r] * dy[2 * i] + fy[2 + r] * dy[2 * i + 1] + fp[r] * 0.75 - 0.4 * fl[r];
                assert!(
                    (along[2 * i + r] - want).abs() <= 1e-14 * want.abs().max(1.0),
                    "point {i}, row {r}: {} against {want}",
                    along[2 * i + r]
                );
            }
        }
    }
}
