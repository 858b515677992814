//! π by Newton's method (A.11) against the closed form (Cardano) for the
//! quartic cost, and the derived ODE/BC functions and Jacobians built on each.

use crate::common::{cardano, Quartic};
use bvp_core::{Block, BvpFunctions, BvpProblem, OdeJacobian};
use optimal_control::{ControlMethod, IndirectProblem};
use proptest::collection::vec;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn newton_control_matches_cardano(t in 0.0..1.0, y in vec(-5.0..5.0, 4), mu in -1.0..1.0) {
        let newton = IndirectProblem::new(Quartic { newton: true }).unwrap();
        prop_assert!(matches!(newton.control_method(), ControlMethod::Newton(_)));
        let u = newton.control(t, &y[..2], &y[2..], mu).unwrap();
        let exact = cardano(y[3]);
        // The cubic's root is a round-off-level fixed point of both.
        prop_assert!((u[0] - exact).abs() <= 1e-13 * (1.0 + exact.abs()), "{} vs {}", u[0], exact);
        // And it solves H_u = u + u³ + λ₂ = 0.
        prop_assert!((u[0] + u[0].powi(3) + y[3]).abs() < 1e-12 * (1.0 + y[3].abs()));
    }

    #[test]
    fn newton_and_analytic_tpbvp_agree(s in 0.0..1.0, y in vec(-3.0..3.0, 4), mu in -1.0..1.0) {
        let newton = IndirectProblem::new(Quartic { newton: true }).unwrap();
        let analytic = IndirectProblem::new(Quartic { newton: false }).unwrap();
        prop_assert_eq!(analytic.control_method(), ControlMethod::Analytic);
        let p = [0.0; 4];
        let (mut fa, mut fb) = (vec![0.0; 4], vec![0.0; 4]);
        newton.ode(s, &y, &p, mu, &mut fa).unwrap_or_else(|e| panic!("{e}"));
        analytic.ode(s, &y, &p, mu, &mut fb).unwrap_or_else(|e| panic!("{e}"));
        for (a, b) in fa.iter().zip(&fb) {
            prop_assert!((a - b).abs() < 1e-12 * (1.0 + b.abs()));
        }
        let jac = |prob: &IndirectProblem<Quartic>| {
            let mut dy = vec![0.0; 16];
            let mut dp = vec![0.0; 16];
            let mut dl = vec![0.0; 4];
            prob.ode_jacobian(s, &y, &p, mu, OdeJacobian { dy: Block::new(&mut dy, 4, 4), dp: Block::new(&mut dp, 4, 4), dlambda: &mut dl })
                .unwrap_or_else(|e| panic!("{e}"));
            dy
        };
        let (ja, jb) = (jac(&newton), jac(&analytic));
        // The only π-dependent entry: ∂u/∂λ₂ = −1/(1 + 3u²) in row x₂, column λ₂.
        let u = cardano(y[3]);
        prop_assert!((jb[3 * 4 + 1] + 1.0 / (1.0 + 3.0 * u * u)).abs() < 1e-12);
        for i in 0..4 {
            for j in 0..4 {
                prop_assert!((ja[j * 4 + i] - jb[j * 4 + i]).abs() < 1e-12 * (1.0 + jb[j * 4 + i].abs()));
            }
        }
    }
}
