//! The control laws (2.19) and (3.26) against automatic differentiation of the Hamiltonians
//! `H = L + λᵀ f(x, u)` ((2.18), (3.25)), including nested duals for second derivatives.

use bvp_core::num_dual::{gradient, hessian, jacobian, DualSVec64};
use bvp_core::Scalar;
use nalgebra::SVector;
use proptest::prelude::*;
use rolling_mechanics::quaternion;
use rolling_mechanics::{Ball, BallState, Disk, DiskState};

const ALPHA: f64 = 272.0;
const Z_D: f64 = 0.37;

fn lift_disk<D: Scalar>(x: &DiskState<f64, 4>) -> DiskState<D, 4> {
    let flat: Vec<D> = x.to_vec().into_iter().map(D::from).collect();
    DiskState::from_slice(&flat).unwrap()
}

fn lift_ball<D: Scalar>(x: &BallState<f64, 3>) -> BallState<D, 3> {
    let flat: Vec<D> = x.to_vec().into_iter().map(D::from).collect();
    BallState::from_slice(&flat).unwrap()
}

fn dot<D: Scalar>(a: &[D], b: &[D]) -> D {
    a.iter().zip(b).fold(D::zero(), |acc, (x, y)| acc + *x * *y)
}

/// Disk Hamiltonian (2.18) with a fixed tracking target `z_d`, `z_a = φ_a = 0`.
fn disk_hamiltonian<D: Scalar>(
    disk: &Disk<4>,
    x: &DiskState<D, 4>,
    lambda: &DiskState<D, 4>,
    u: &[D; 4],
    gamma: &[f64; 4],
) -> D {
    let e = disk.gc_position(x.phi, 0.0, 0.0) - Z_D;
    let running = u
        .iter()
        .zip(gamma)
        .fold(e * e * (ALPHA / 2.0), |acc, (ui, g)| {
            acc + *ui * *ui * (g / 2.0)
        });
    running + dot(&lambda.to_vec(), &disk.dynamics(x, u).to_vec())
}

/// Ball Hamiltonian (3.25) without the obstacle terms, which do not depend on `u`.
fn ball_hamiltonian<D: Scalar>(
    b: &Ball<3>,
    x: &BallState<D, 3>,
    lambda: &BallState<D, 3>,
    u: &[D; 3],
    gamma: &[f64; 3],
) -> D {
    let running = u
        .iter()
        .zip(gamma)
        .fold(D::zero(), |acc, (ui, g)| acc + *ui * *ui * (g / 2.0));
    running + dot(&lambda.to_vec(), &b.dynamics(x, u).to_vec())
}

fn arb_disk_state() -> impl Strategy<Value = DiskState<f64, 4>> {
    (
        prop::array::uniform4(-3.2..3.2f64),
        prop::array::uniform4(-2.0..2.0f64),
        -3.2..3.2f64,
        -2.0..2.0f64,
    )
        .prop_map(|(theta, theta_dot, phi, phi_dot)| DiskState {
            theta,
            theta_dot,
            phi,
            phi_dot,
        })
}

fn arb_ball_state(unit_q: bool) -> impl Strategy<Value = BallState<f64, 3>> {
    (
        prop::array::uniform3(-3.2..3.2f64),
        prop::array::uniform3(-2.0..2.0f64),
        prop::array::uniform4(-1.0..1.0f64)
            .prop_filter("nonzero", |q| quaternion::norm_squared(*q) > 0.05),
        prop::array::uniform3(-2.0..2.0f64),
        prop::array::uniform2(-1.0..1.0f64),
    )
        .prop_map(move |(theta, theta_dot, q, omega, z)| {
            let n = if unit_q {
                quaternion::norm_squared(q).sqrt()
            } else {
                1.0
            };
            BallState {
                theta,
                theta_dot,
                q: q.map(|c| c / n),
                omega,
                z,
            }
        })
}

proptest! {
    #[test]
    fn disk_control_law_makes_hamiltonian_stationary(
        x in arb_disk_state(),
        lam in prop::collection::vec(-5.0..5.0f64, 10),
        gamma in prop::array::uniform4(0.05..5.0f64),
    ) {
        let disk = Disk::section_2_1().unwrap();
        let lambda = DiskState::<f64, 4>::from_slice(&lam).unwrap();
        let u_star = disk.control_law(&x, &lambda, &gamma);
        let h_u = |u: &[f64; 4]| {
            let (_, g) = gradient(
                |v: SVector<DualSVec64<4>, 4>| {
                    let u = [v[0], v[1], v[2], v[3]];
                    disk_hamiltonian(&disk, &lift_disk(&x), &lift_disk(&lambda), &u, &gamma)
                },
                &SVector::from(*u),
            );
            g
        };
        let g = h_u(&u_star);
        prop_assert!(g.amax() < 1e-10, "H_u at pi = {}", g);
        // H is quadratic in u with Hessian diag(γ): a step δ e_k off π gives H_u = γ_k δ e_k.
        let mut off = u_star;
        off[1] += 0.1;
        let g = h_u(&off);
        prop_assert!((g[1] - 0.1 * gamma[1]).abs() < 1e-10 && g[0].abs() < 1e-10);
    }

    #[test]
    fn ball_control_law_makes_hamiltonian_stationary(
        x in any::<bool>().prop_flat_map(arb_ball_state),
        lam in prop::collection::vec(-5.0..5.0f64, 15),
        gamma in prop::array::uniform3(0.05..5.0f64),
    ) {
        let b = Ball::section_3_1().unwrap();
        let lambda = BallState::<f64, 3>::from_slice(&lam).unwrap();
        let u_star = b.control_law(&x, &lambda, &gamma);
        let (_, g) = gradient(
            |v: SVector<DualSVec64<3>, 3>| {
                let u = [v[0], v[1], v[2]];
                ball_hamiltonian(&b, &lift_ball(&x), &lift_ball(&lambda), &u, &gamma)
            },
            &SVector::from(u_star),
        );
        prop_assert!(g.amax() < 1e-10, "H_u at pi = {}", g);
        let (_, _, h) = hessian(
            |v| {
                let u = [v[0], v[1], v[2]];
                ball_hamiltonian(&b, &lift_ball(&x), &lift_ball(&lambda), &u, &gamma)
            },
            &SVector::from(u_star),
        );
        for i in 0..3 {
            for j in 0..3 {
                let expected = if i == j { gamma[i] } else { 0.0 };
                prop_assert!((h[(i, j)] - expected).abs() < 1e-10);
            }
        }
    }
}

/// The regular Hamiltonian `Ĥ(x, λ) = H(x, λ, π(x, λ))` (3.27) of the ball, in `x` only.
fn ball_regular_hamiltonian<D: Scalar>(
    b: &Ball<3>,
    x: &[D],
    lambda: &BallState<f64, 3>,
    gamma: &[f64; 3],
) -> D {
    let x = BallState::<D, 3>::from_slice(x).unwrap();
    let lambda = lift_ball(lambda);
    let u = b.control_law(&x, &lambda, gamma);
    ball_hamiltonian(b, &x, &lambda, &u, gamma)
}

/// Nested duals (a Jacobian of a gradient) through the whole ball model agree with the
/// second-order duals of `hessian`, and give a symmetric `Ĥ_xx`, off the unit sphere too.
#[test]
fn nested_duals_give_the_hessian_of_the_regular_hamiltonian() {
    let b = Ball::section_3_1().unwrap();
    let gamma = [0.7, 1.3, 2.1];
    let x0 = BallState {
        theta: [0.4, 2.0, -0.9],
        theta_dot: [0.3, -0.8, 1.1],
        q: [0.8, 0.3, -0.4, 0.5],
        omega: [0.6, -0.2, 0.9],
        z: [0.3, 0.1],
    };
    let lambda = BallState::<f64, 3>::from_slice(&[
        0.5, -1.0, 2.0, 0.3, -0.7, 1.1, 0.2, -0.4, 0.9, 1.5, -2.0, 0.8, 1.2, -0.6, 0.4,
    ])
    .unwrap();
    let x = SVector::<f64, 15>::from_column_slice(&x0.to_vec());
    let (_, nested) = jacobian(
        |v| {
            let (_, g) = gradient(
                |w| ball_regular_hamiltonian(&b, w.as_slice(), &lambda, &gamma),
                &v,
            );
            g
        },
        &x,
    );
    let (_, _, h) = hessian(
        |v| ball_regular_hamiltonian(&b, v.as_slice(), &lambda, &gamma),
        &x,
    );
    let scale = h.amax();
    let asymmetry = (h - h.transpose()).amax();
    let mismatch = (nested - h).amax();
    println!("|H_xx| = {scale}, asymmetry {asymmetry:e}, nested vs hessian {mismatch:e}");
    assert!(scale > 1.0);
    assert!(asymmetry < 1e-10 * scale);
    assert!(mismatch < 1e-10 * scale);
}
