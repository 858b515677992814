//! Jacobian adaptors against each other and against a planted error.

use bvp_core::{
    check_jacobians, AdFunctions, AutoDiff, BcJacobian, BvpFunctions, BvpProblem, CheckPoint, Dims,
    Evaluated, FiniteDiff, OdeJacobian,
};
use bvp_testset::{Eigenvalue, Periodic, Troesch};

fn points(dims: Dims) -> Vec<CheckPoint> {
    (0..3)
        .map(|k| {
            let t = 0.3 + 0.2 * k as f64;
            CheckPoint {
                s: t,
                y: (0..dims.n).map(|i| (t + i as f64).sin()).collect(),
                ya: (0..dims.n).map(|i| (2.0 * t + i as f64).cos()).collect(),
                yb: (0..dims.n).map(|i| 0.5 - t * i as f64).collect(),
                params: (0..dims.n_params).map(|i| 1.0 + t + i as f64).collect(),
                lambda: 1.5 + t,
            }
        })
        .collect()
}

fn assert_exact<P: AdFunctions>(p: P) {
    let ad = AutoDiff::new(p);
    let report = match check_jacobians(&ad, &points(ad.dims())) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert!(report.max_error < 1e-7, "{report}");
    let fd = FiniteDiff::new(&ad);
    let self_check = match check_jacobians(&fd, &points(ad.dims())) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert!(
        self_check.max_error < 1e-12,
        "finite differences against themselves: {self_check}"
    );
}

#[test]
fn autodiff_jacobians_agree_with_finite_differences() {
    assert_exact(Troesch);
    assert_exact(Eigenvalue);
    assert_exact(Periodic);
}

/// A hand-coded Troesch Jacobian with one wrong entry.
struct WrongTroesch(AutoDiff<Troesch>);

impl BvpFunctions for WrongTroesch {
    fn dims(&self) -> Dims {
        self.0.dims()
    }
    fn interval(&self) -> (f64, f64) {
        self.0.interval()
    }
    fn ode(&self, s: f64, y: &[f64], p: &[f64], l: f64, f: &mut [f64]) -> Evaluated {
        self.0.ode(s, y, p, l, f)
    }
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], l: f64, g: &mut [f64]) -> Evaluated {
        self.0.bc(ya, yb, p, l, g)
    }
}

impl BvpProblem for WrongTroesch {
    fn ode_jacobian(
        &self,
        _s: f64,
        y: &[f64],
        _p: &[f64],
        mu: f64,
        jac: OdeJacobian<'_>,
    ) -> Evaluated {
        let mut jac = jac;
        jac.dy[(0, 1)] = 1.0;
        // Correct: μ² cosh(μ y); the planted error drops a factor μ.
        jac.dy[(1, 0)] = mu * (mu * y[0]).cosh();
        jac.dlambda[1] = (mu * y[0]).sinh() + mu * y[0] * (mu * y[0]).cosh();
        Ok(())
    }
    fn bc_jacobian(
        &self,
        ya: &[f64],
        yb: &[f64],
        p: &[f64],
        l: f64,
        jac: BcJacobian<'_>,
    ) -> Evaluated {
        self.0.bc_jacobian(ya, yb, p, l, jac)
    }
}

#[test]
fn check_jacobians_names_the_wrong_entry() {
    let report = match check_jacobians(
        &WrongTroesch(AutoDiff::new(Troesch)),
        &points(Dims { n: 2, n_params: 0 }),
    ) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    let worst = &report.worst[0];
    assert_eq!(
        (worst.block, worst.row, worst.col),
        ("F_y", 1, 0),
        "{report}"
    );
    assert!(worst.error > 0.1);
    // Everything else is right.
    assert!(
        report
            .worst
            .iter()
            .filter(|e| e.error > 1e-7)
            .all(|e| (e.block, e.row, e.col) == ("F_y", 1, 0)),
        "{report}"
    );
}
