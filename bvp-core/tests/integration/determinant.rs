//! The sign of the Newton matrix's determinant against the characteristic
//! function of the continuous problem: independent of the mesh, of the
//! parity of its number of intervals, and of the scheme.

use bvp_core::{
    uniform_mesh, AdFunctions, AutoDiff, Dims, Evaluated, InitialGuess, Scalar, Scheme,
    SolverOptions,
};

/// y'' + λ y = 0, y(0) = y(π) = 0, at y = 0. The shooting function of the
/// linearization is sin(√λ π)/√λ: the determinant changes sign at λ = k²
/// and nowhere else.
struct Sturm {
    /// With a third component y₃' = 0 and an unknown q = y₃(0) multiplying
    /// λ (n = 3, n_p = 1, so that n·n_p is odd), same characteristic sign.
    with_parameter: bool,
}

impl AdFunctions for Sturm {
    fn dims(&self) -> Dims {
        if self.with_parameter {
            Dims { n: 3, n_params: 1 }
        } else {
            Dims { n: 2, n_params: 0 }
        }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, std::f64::consts::PI)
    }
    fn ode<D: Scalar>(&self, _s: D, y: &[D], p: &[D], l: D, f: &mut [D]) -> Evaluated {
        f[0] = y[1];
        if self.with_parameter {
            f[1] = -l * p[0] * y[0];
            f[2] = D::from(0.0);
        } else {
            f[1] = -l * y[0];
        }
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], p: &[D], _l: D, g: &mut [D]) -> Evaluated {
        g[0] = ya[0];
        g[1] = yb[0];
        if self.with_parameter {
            g[2] = ya[2] - 1.0;
            g[3] = p[0] - ya[2];
        }
        Ok(())
    }
}

fn sign_at(problem: &AutoDiff<Sturm>, lambda: f64, scheme: Scheme, intervals: usize) -> i8 {
    let with_parameter = problem.inner().with_parameter;
    let rest = move |_s: f64, y: &mut [f64]| {
        y.fill(0.0);
        if with_parameter {
            y[2] = 1.0;
        }
    };
    let options = SolverOptions {
        adapt_mesh: false,
        ..SolverOptions::with_tolerance(scheme, 1e-8)
    };
    let params = if with_parameter { vec![1.0] } else { vec![] };
    let sol = bvp_core::solve(
        problem,
        lambda,
        InitialGuess::Function {
            mesh: uniform_mesh(0.0, std::f64::consts::PI, intervals),
            y: &rest,
            params,
        },
        &options,
    );
    match sol {
        Ok(s) => match s.newton_determinant {
            Some(d) => {
                assert!(d.log_abs.is_finite(), "log |det| = {}", d.log_abs);
                d.sign
            }
            None => panic!("no determinant at λ = {lambda}"),
        },
        Err(e) => panic!("λ = {lambda}, N = {intervals}: {e}"),
    }
}

#[test]
fn determinant_sign_follows_the_characteristic_function() {
    // Away from the eigenvalues 1, 4, 9, 16, 25 by more than the
    // discretization moves them on these meshes.
    let lambdas: [f64; 5] = [0.5, 2.5, 6.0, 12.0, 20.0];
    for with_parameter in [false, true] {
        let problem = AutoDiff::new(Sturm { with_parameter });
        for scheme in [Scheme::Order4, Scheme::Order6] {
            let reference = sign_at(&problem, 0.5, scheme, 16);
            for intervals in [15, 16, 31, 40, 101] {
                for &lambda in &lambdas {
                    let exact = (lambda.sqrt() * std::f64::consts::PI).sin().signum() as i8;
                    let got = sign_at(&problem, lambda, scheme, intervals) * reference;
                    assert_eq!(
                        got, exact,
                        "parameter {with_parameter}, {scheme:?}, N = {intervals}, λ = {lambda}"
                    );
                }
            }
        }
    }
}
