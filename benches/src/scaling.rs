//! The cost-scaling study: the seeded linear system of dimension 20 on a
//! uniform mesh of N intervals, solved on that fixed mesh.
//!
//! The problem is declared linear, so one solve on one mesh is exactly one
//! Newton step: one Jacobian evaluation, one sparse LU factorization, one
//! solve, plus the error estimate (one residual quadrature and one more
//! back-substitution). The tolerance is loose enough that the first mesh is
//! accepted, and coarsening is off, so no second mesh is tried; the stats of
//! each run are checked for exactly one factorization.
//!
//! Two problem implementations are timed:
//! - `ad`: `AutoDiff<bvp_testset::LinearSystem>`, the test set's generic
//!   F with forward-mode AD Jacobians (⌈21/8⌉ = 3 dual passes per point);
//! - `hand`: [`HandLinear`], the same F and G written directly (n sin/cos
//!   per point, F_y = A copied), isolating the solver's own cost.

use bvp_core::{
    AdFunctions, AutoDiff, BcJacobian, BvpFunctions, BvpProblem, Dims, Evaluated, Linearity,
    OdeJacobian,
};
use bvp_testset::LinearSystem;

/// The linear system with hand-written F, G and Jacobians.
#[derive(Clone, Debug)]
pub struct HandLinear {
    sys: LinearSystem,
}

impl HandLinear {
    /// Wraps `sys`; `None` when its dimension exceeds
    /// [`LinearSystem::MAX_N`] (its F works on stack arrays, as the test
    /// set's does).
    pub fn new(sys: LinearSystem) -> Option<Self> {
        (sys.n <= LinearSystem::MAX_N).then_some(Self { sys })
    }

    fn exact_and_slope(&self, s: f64, y: &mut [f64], yp: &mut [f64]) {
        let sys = &self.sys;
        for i in 0..sys.n {
            let (sin, cos) = (sys.omega[i] * s).sin_cos();
            y[i] = sys.c[i] + sys.d[i] * sin;
            yp[i] = sys.d[i] * sys.omega[i] * cos;
        }
    }
}

impl BvpFunctions for HandLinear {
    fn dims(&self) -> Dims {
        Dims {
            n: self.sys.n,
            n_params: 0,
        }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode(&self, s: f64, y: &[f64], _p: &[f64], _lambda: f64, f: &mut [f64]) -> Evaluated {
        // f = y*' + A (y − y*), with y* and y*' evaluated once per point.
        let n = self.sys.n;
        let mut diff = [0.0f64; LinearSystem::MAX_N];
        let mut slope = [0.0f64; LinearSystem::MAX_N];
        self.exact_and_slope(s, &mut diff[..n], &mut slope[..n]);
        for (d, yj) in diff[..n].iter_mut().zip(y) {
            *d = yj - *d;
        }
        for (i, fi) in f.iter_mut().enumerate() {
            let row = &self.sys.a[i * n..(i + 1) * n];
            *fi = slope[i] + row.iter().zip(&diff[..n]).map(|(a, v)| a * v).sum::<f64>();
        }
        Ok(())
    }
    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], lambda: f64, g: &mut [f64]) -> Evaluated {
        AdFunctions::bc(&self.sys, ya, yb, p, lambda, g)
    }
    fn linearity(&self) -> Linearity {
        Linearity::Linear
    }
}

impl BvpProblem for HandLinear {
    fn ode_jacobian(
        &self,
        _s: f64,
        _y: &[f64],
        _p: &[f64],
        _l: f64,
        mut jac: OdeJacobian<'_>,
    ) -> Evaluated {
        let n = self.sys.n;
        for i in 0..n {
            for j in 0..n {
                jac.dy[(i, j)] = self.sys.a[i * n + j];
            }
        }
        Ok(())
    }
    fn bc_jacobian(
        &self,
        _ya: &[f64],
        _yb: &[f64],
        _p: &[f64],
        _l: f64,
        mut jac: BcJacobian<'_>,
    ) -> Evaluated {
        let n = self.sys.n;
        for i in 0..n {
            for j in 0..n {
                jac.dya[(i, j)] = self.sys.ba[i * n + j];
                jac.dyb[(i, j)] = self.sys.bb[i * n + j];
            }
        }
        Ok(())
    }
}

/// The AD-wrapped test-set problem.
pub fn ad_linear(sys: &LinearSystem) -> AutoDiff<LinearSystem> {
    AutoDiff::new(sys.clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{linear_system, LINEAR_SEED};

    #[test]
    fn hand_written_problem_matches_the_test_set() {
        let sys = linear_system(20, LINEAR_SEED);
        let hand = HandLinear::new(sys.clone()).expect("n = 20 <= LinearSystem::MAX_N");
        let ad = ad_linear(&sys);
        let y: Vec<f64> = (0..20).map(|i| 0.1 * i as f64 - 0.7).collect();
        let (mut f1, mut f2) = (vec![0.0; 20], vec![0.0; 20]);
        for s in [0.0, 0.3, 1.0] {
            BvpFunctions::ode(&hand, s, &y, &[], 0.0, &mut f1).expect("evaluates");
            BvpFunctions::ode(&ad, s, &y, &[], 0.0, &mut f2).expect("evaluates");
            for (a, b) in f1.iter().zip(&f2) {
                assert!((a - b).abs() <= 1e-12 * (1.0 + b.abs()), "{a} vs {b}");
            }
        }
        let (mut g1, mut g2) = (vec![0.0; 20], vec![0.0; 20]);
        BvpFunctions::bc(&hand, &y, &f1, &[], 0.0, &mut g1).expect("evaluates");
        BvpFunctions::bc(&ad, &y, &f1, &[], 0.0, &mut g2).expect("evaluates");
        assert_eq!(g1, g2);
    }
}
