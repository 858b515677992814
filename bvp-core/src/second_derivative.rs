//! y'' = F_s + F_y y' at the nodes: the second derivatives of the quintic
//! Hermite interpolant of [`crate::Scheme::Order6`].

use crate::collocation::{check_chunks, point_error, Collocation, Iterate};
use crate::error::{Evaluation, SolveError};
use crate::piecewise::PiecewisePolynomial;
use crate::problem::{BvpProblem, OdeDirection, Points};

/// y'' = F_s + F_y F at every node of a converged iterate.
pub(crate) fn second_derivatives(
    problem: &dyn BvpProblem,
    colloc: &mut Collocation,
    x: &Iterate,
    lambda: f64,
) -> Result<Vec<f64>, SolveError> {
    let n = colloc.dims.n;
    colloc.point_jacobians(problem, x, lambda, true)?;
    let mut ypp = vec![0.0; colloc.mesh.len() * n];
    colloc
        .node_ds(problem, &x.params, lambda, &mut ypp)
        .map_err(|e| point_error(Evaluation::OdeDs, &colloc.mesh, e))?;
    check_chunks(
        &ypp,
        n,
        n,
        Evaluation::OdeDs,
        |k| colloc.mesh[k],
        usize::MAX,
    )?;
    let node_f = colloc.node_f();
    for (k, out) in ypp.chunks_exact_mut(n).enumerate() {
        add_product(out, colloc.node_jacobian(k), &node_f[k * n..(k + 1) * n]);
    }
    Ok(ypp)
}

/// y'' = F_s + F_y y' at every node of `function`, from its values and
/// slopes there, in one batched call each of [`BvpProblem::ode_ds_batch`]
/// and [`BvpProblem::ode_directional_batch`]: the second derivatives that
/// make the quintic interpolant of a function which solves y' = F(s, y, p,
/// λ) at its nodes but came without them (a solution's derivative
/// [`crate::Solution::parameter_derivative`] solves its linearization).
pub fn node_second_derivatives(
    problem: &dyn BvpProblem,
    function: &PiecewisePolynomial,
    lambda: f64,
) -> Result<Vec<f64>, SolveError> {
    let d = problem.dims();
    function.validate(d)?;
    let n = d.n;
    let mesh = &function.mesh;
    let points = Points::new(mesh, &function.y, n);
    let mut ypp = vec![0.0; mesh.len() * n];
    problem
        .ode_ds_batch(points, &function.params, lambda, &mut ypp)
        .map_err(|e| point_error(Evaluation::OdeDs, mesh, e))?;
    check_chunks(&ypp, n, n, Evaluation::OdeDs, |k| mesh[k], usize::MAX)?;
    // F_y y', the derivative of F along (y', 0, 0).
    let mut along = vec![0.0; mesh.len() * n];
    let zeros = vec![0.0; d.n_params];
    let direction = OdeDirection {
        y: &function.yp,
        p: &zeros,
        lambda: 0.0,
    };
    problem
        .ode_directional_batch(points, &function.params, lambda, direction, &mut along)
        .map_err(|e| point_error(Evaluation::OdeJacobian, mesh, e))?;
    check_chunks(
        &along,
        n,
        n,
        Evaluation::OdeJacobian,
        |k| mesh[k],
        usize::MAX,
    )?;
    for (out, a) in ypp.iter_mut().zip(&along) {
        *out += a;
    }
    Ok(ypp)
}

/// out += F_y f for the column-major n×n F_y.
fn add_product(out: &mut [f64], fy: &[f64], f: &[f64]) {
    let n = out.len();
    for (column, fc) in fy.chunks_exact(n).zip(f) {
        for (o, a) in out.iter_mut().zip(column) {
            *o += a * fc;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        uniform_mesh, AdFunctions, AutoDiff, Dims, Evaluated, InitialGuess, Scalar, Scheme,
        SolverOptions,
    };

    /// y' = s² y on [0, 1.5], y(0) = 1: y = exp(s³/3), y'' = (2s + s⁴) y.
    struct Cubic;

    impl AdFunctions for Cubic {
        fn dims(&self) -> Dims {
            Dims { n: 1, n_params: 0 }
        }
        fn interval(&self) -> (f64, f64) {
            (0.0, 1.5)
        }
        fn ode<D: Scalar>(&self, s: D, y: &[D], _p: &[D], _l: D, f: &mut [D]) -> Evaluated {
            f[0] = s * s * y[0];
            Ok(())
        }
        fn bc<D: Scalar>(&self, ya: &[D], _yb: &[D], _p: &[D], _l: D, g: &mut [D]) -> Evaluated {
            g[0] = ya[0] - 1.0;
            Ok(())
        }
    }

    #[test]
    fn second_derivatives_of_the_exact_solution() {
        let mesh = uniform_mesh(0.0, 1.5, 6);
        let y: Vec<f64> = mesh.iter().map(|s| (s * s * s / 3.0).exp()).collect();
        let function = PiecewisePolynomial {
            dims: Cubic.dims(),
            yp: mesh.iter().zip(&y).map(|(s, y)| s * s * y).collect(),
            y: y.clone(),
            mesh: mesh.clone(),
            ypp: vec![],
            params: vec![],
        };
        let ypp = node_second_derivatives(&AutoDiff::new(Cubic), &function, 0.0).unwrap();
        for ((s, y), ypp) in mesh.iter().zip(&y).zip(&ypp) {
            let exact = (2.0 * s + s.powi(4)) * y;
            assert!(
                (ypp - exact).abs() <= 1e-8 * exact.abs().max(1.0),
                "s = {s}: {ypp} against {exact}"
            );
        }
    }

    #[test]
    fn a_solution_keeps_its_own_second_derivatives() {
        let problem = AutoDiff::new(Cubic);
        let one = |_s: f64, y: &mut [f64]| y.fill(1.0);
        let sol = crate::solve(
            &problem,
            0.0,
            InitialGuess::Function {
                mesh: uniform_mesh(0.0, 1.5, 8),
                y: &one,
                params: vec![],
            },
            &SolverOptions::with_tolerance(Scheme::Order6, 1e-8),
        )
        .unwrap();
        assert!(!sol.function.ypp.is_empty());
        let ypp = node_second_derivatives(&problem, &sol.function, 0.0).unwrap();
        assert_eq!(ypp, sol.function.ypp);
    }

    #[test]
    fn a_function_of_other_sizes_is_refused() {
        let function = PiecewisePolynomial::zero(Dims { n: 2, n_params: 0 }, vec![0.0, 1.5]);
        assert!(matches!(
            node_second_derivatives(&AutoDiff::new(Cubic), &function, 0.0),
            Err(SolveError::InvalidSolution(_))
        ));
    }
}
