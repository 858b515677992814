//! A problem written as two closures, F and G, for the common case where
//! defining a type and implementing a trait is more ceremony than the
//! problem itself. Its Jacobians are central differences ([`FiniteDiff`]);
//! a problem whose F and G can be written generically over a
//! [`crate::Scalar`] gets exact ones from [`crate::AutoDiff`] instead
//! (closures cannot be generic, hence two ways).

use crate::finite_diff::FiniteDiff;
use crate::problem::{BvpFunctions, Dims, Evaluated, Linearity, ProblemError};

/// What a closure of [`from_closures`] may return: nothing, for a function
/// that cannot fail, or a `Result` whose error says why it could not be
/// evaluated (any error type, or a message).
pub trait ClosureOutput {
    /// The outcome as the solver takes it.
    fn into_evaluated(self) -> Evaluated;
}

impl ClosureOutput for () {
    fn into_evaluated(self) -> Evaluated {
        Ok(())
    }
}

impl<E: Into<ProblemError>> ClosureOutput for Result<(), E> {
    fn into_evaluated(self) -> Evaluated {
        self.map_err(Into::into)
    }
}

/// F and G of (C.1) as closures; build one with [`from_closures`].
#[derive(Clone, Debug)]
pub struct ClosureFunctions<F, G> {
    dims: Dims,
    interval: (f64, f64),
    ode: F,
    bc: G,
    linearity: Linearity,
    uncounted: Vec<usize>,
}

impl<F, G> FiniteDiff<ClosureFunctions<F, G>> {
    /// Declares the problem linear (one factorization per mesh, no
    /// damping); the default is nonlinear.
    pub fn linear(mut self) -> Self {
        self.inner_mut().linearity = Linearity::Linear;
        self
    }

    /// Leaves component `component` of y out of the error control
    /// ([`BvpFunctions::error_controlled`]), as for an accumulator of an
    /// auxiliary integral; every component counts by default.
    pub fn exclude_from_error_control(mut self, component: usize) -> Self {
        self.inner_mut().uncounted.push(component);
        self
    }
}

/// The problem y' = F(s, y, p, λ) on `interval`, G(y(a), y(b), p, λ) = 0,
/// with `dims.n` components and `dims.n_params` unknown constants, from
/// `ode(s, y, p, λ, f)` writing F into `f` and `bc(y(a), y(b), p, λ, g)`
/// writing the n + n_p residuals of G into `g`. Jacobians by central
/// differences (about 1e-10 relative accuracy for smooth, well-scaled F
/// and G).
///
/// ```
/// use bvp_core::Dims;
/// // Bratu: u'' + λ e^u = 0, u(0) = u(1) = 0, as y = (u, u').
/// let bratu = bvp_core::from_closures(
///     Dims { n: 2, n_params: 0 },
///     (0.0, 1.0),
///     |_s, y, _p, lambda, f| {
///         f[0] = y[1];
///         f[1] = -lambda * y[0].exp();
///     },
///     |ya, yb, _p, _lambda, g| {
///         g[0] = ya[0];
///         g[1] = yb[0];
///     },
/// );
/// # let _ = bratu;
/// ```
pub fn from_closures<F, G, RF, RG>(
    dims: Dims,
    interval: (f64, f64),
    ode: F,
    bc: G,
) -> FiniteDiff<ClosureFunctions<F, G>>
where
    F: Fn(f64, &[f64], &[f64], f64, &mut [f64]) -> RF + Sync,
    G: Fn(&[f64], &[f64], &[f64], f64, &mut [f64]) -> RG + Sync,
    RF: ClosureOutput,
    RG: ClosureOutput,
{
    FiniteDiff::new(ClosureFunctions {
        dims,
        interval,
        ode,
        bc,
        linearity: Linearity::Nonlinear,
        uncounted: Vec::new(),
    })
}

impl<F, G, RF, RG> BvpFunctions for ClosureFunctions<F, G>
where
    F: Fn(f64, &[f64], &[f64], f64, &mut [f64]) -> RF + Sync,
    G: Fn(&[f64], &[f64], &[f64], f64, &mut [f64]) -> RG + Sync,
    RF: ClosureOutput,
    RG: ClosureOutput,
{
    fn dims(&self) -> Dims {
        self.dims
    }
    fn interval(&self) -> (f64, f64) {
        self.interval
    }
    fn ode(&self, s: f64, y: &[f64], p: &[f64], lambda: f64, f: &mut [f64]) -> Evaluated {
        (self.ode)(s, y, p, lambda, f).into_evaluated()
    }
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], lambda: f64, g: &mut [f64]) -> Evaluated {
        (self.bc)(ya, yb, p, lambda, g).into_evaluated()
    }
    fn linearity(&self) -> Linearity {
        self.linearity
    }
    fn error_controlled(&self, component: usize) -> bool {
        !self.uncounted.contains(&component)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{uniform_mesh, InitialGuess, Scheme, SolveError, SolverOptions};

    /// A solve on [0, 1] at `lambda` from y = 0 on `intervals` uniform
    /// intervals.
    fn from_zero(
        problem: &dyn crate::BvpProblem,
        lambda: f64,
        intervals: usize,
        options: &SolverOptions,
    ) -> Result<crate::Solution, SolveError> {
        let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
        crate::solve(
            problem,
            lambda,
            InitialGuess::Function {
                mesh: uniform_mesh(0.0, 1.0, intervals),
                y: &zero,
                params: vec![],
            },
            options,
        )
    }

    #[test]
    fn closures_solve_bratu_to_its_closed_form() {
        let bratu = from_closures(
            Dims { n: 2, n_params: 0 },
            (0.0, 1.0),
            |_s, y, _p, lambda, f| {
                f[0] = y[1];
                f[1] = -lambda * y[0].exp();
            },
            |ya, yb, _p, _lambda, g| {
                g[0] = ya[0];
                g[1] = yb[0];
            },
        );
        let sol = from_zero(
            &bratu,
            1.0,
            10,
            &SolverOptions::with_tolerance(Scheme::Order6, 1e-8),
        )
        .unwrap();
        // u'(0) = θ tanh(θ/4) with θ = √(2λ) cosh(θ/4) (lower branch).
        let mut theta = 1.0_f64;
        for _ in 0..200 {
            theta = (2.0_f64).sqrt() * (theta / 4.0).cosh();
        }
        let exact = theta * (theta / 4.0).tanh();
        assert!((sol.node(0)[1] - exact).abs() < 1e-8, "{}", sol.node(0)[1]);
    }

    #[test]
    fn an_error_from_a_closure_stops_the_solve_with_its_message() {
        let failing = from_closures(
            Dims { n: 1, n_params: 0 },
            (0.0, 1.0),
            |s, y, _p, _lambda, f| {
                if s > 0.5 {
                    return Err("undefined beyond s = 0.5");
                }
                f[0] = -y[0];
                Ok(())
            },
            |ya, _yb, _p, _lambda, g| {
                g[0] = ya[0] - 1.0;
            },
        );
        let err = from_zero(&failing, 0.0, 4, &SolverOptions::default()).unwrap_err();
        assert!(matches!(err, SolveError::Problem { .. }), "{err}");
        assert!(
            err.to_string().contains("undefined beyond s = 0.5"),
            "{err}"
        );
    }

    /// y'' = −y + 1 on [0, 1], y(0) = y(1) = 0: declared linear, every mesh
    /// takes one Newton step, and the answer is the closed form.
    #[test]
    fn a_problem_declared_linear_takes_one_newton_step_per_mesh() {
        let problem = from_closures(
            Dims { n: 2, n_params: 0 },
            (0.0, 1.0),
            |_s, y, _p, _lambda, f| {
                f[0] = y[1];
                f[1] = 1.0 - y[0];
            },
            |ya, yb, _p, _lambda, g| {
                g[0] = ya[0];
                g[1] = yb[0];
            },
        )
        .linear();
        assert_eq!(problem.linearity(), Linearity::Linear);
        let sol = from_zero(
            &problem,
            0.0,
            10,
            &SolverOptions::with_tolerance(Scheme::Order6, 1e-8),
        )
        .unwrap();
        let meshes = sol.stats.mesh_history.len();
        assert!(meshes > 0);
        assert_eq!(sol.stats.newton_iterations, meshes);
        // y = 1 − cos s − (1 − cos 1)/sin 1 · sin s.
        let c = (1.0 - 1f64.cos()) / 1f64.sin();
        let exact = |s: f64| 1.0 - s.cos() - c * s.sin();
        for (k, s) in sol.function.mesh.iter().enumerate() {
            assert!((sol.node(k)[0] - exact(*s)).abs() < 1e-8, "at s = {s}");
        }
    }

    /// Bratu with an accumulator of a narrow pulse: excluded from the error
    /// control, the pulse leaves the mesh to u.
    #[test]
    fn an_excluded_component_leaves_the_mesh_to_the_others() {
        let with_pulse = || {
            from_closures(
                Dims { n: 3, n_params: 0 },
                (0.0, 1.0),
                |s, y, _p, lambda, f| {
                    f[0] = y[1];
                    f[1] = -lambda * y[0].exp();
                    f[2] = (-((s - 0.3) / 0.01).powi(2)).exp();
                },
                |ya, yb, _p, _lambda, g| {
                    g[0] = ya[0];
                    g[1] = yb[0];
                    g[2] = ya[2];
                },
            )
        };
        let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-8);
        let excluded = with_pulse().exclude_from_error_control(2);
        assert!(excluded.error_controlled(1) && !excluded.error_controlled(2));
        let left_out = from_zero(&excluded, 1.0, 4, &options).unwrap();
        let counted = from_zero(&with_pulse(), 1.0, 4, &options).unwrap();
        assert!(
            3 * left_out.n_intervals() <= counted.n_intervals(),
            "{} intervals left out, {} counted",
            left_out.n_intervals(),
            counted.n_intervals()
        );
    }
}
