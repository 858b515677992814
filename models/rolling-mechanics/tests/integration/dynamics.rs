//! Physical checks of the uncontrolled and controlled equations of motion: conservation laws,
//! momentum balance for the contact forces, the planar reduction of the ball to the disk, rest
//! states, versor norm and the Table 3.4 initial configuration.

use proptest::prelude::*;
use rolling_mechanics::ball::{self, SECTION_3_1_THETA_A};
use rolling_mechanics::disk::{body_to_spatial, SECTION_2_1_THETA_A};
use rolling_mechanics::quaternion::{self, Quaternion};
use rolling_mechanics::rail::{CircularRail, Rail};
use rolling_mechanics::vec3::{self, Vec3};
use rolling_mechanics::{Ball, BallState, Disk, DiskState};

/// One classical fourth-order Runge-Kutta step of `ẏ = f(t, y)`.
fn rk4_step(f: &impl Fn(f64, &[f64]) -> Vec<f64>, t: f64, y: &[f64], h: f64) -> Vec<f64> {
    let shifted =
        |k: &[f64], c: f64| -> Vec<f64> { y.iter().zip(k).map(|(a, b)| a + c * b).collect() };
    let k1 = f(t, y);
    let k2 = f(t + 0.5 * h, &shifted(&k1, 0.5 * h));
    let k3 = f(t + 0.5 * h, &shifted(&k2, 0.5 * h));
    let k4 = f(t + h, &shifted(&k3, h));
    (0..y.len())
        .map(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        .collect()
}

/// Integrates `steps` RK4 steps of size `h` from `y0`, calling `observe(t, y)` at every node.
fn integrate(
    f: impl Fn(f64, &[f64]) -> Vec<f64>,
    y0: Vec<f64>,
    h: f64,
    steps: usize,
    mut observe: impl FnMut(f64, &[f64]),
) -> Vec<f64> {
    let mut y = y0;
    observe(0.0, &y);
    for k in 0..steps {
        let t = k as f64 * h;
        y = rk4_step(&f, t, &y, h);
        observe(t + h, &y);
    }
    y
}

/// `(m_i, ζ_i, ζ'_i, θ̇_i)` for `i = 0..=N`, the body first with no rail motion.
fn mass_list<const N: usize, R: Rail>(
    m0: f64,
    zeta0: [f64; 3],
    masses: &[f64; N],
    rails: &[R; N],
    theta: &[f64; N],
    theta_dot: &[f64; N],
) -> Vec<(f64, Vec3<f64>, Vec3<f64>, f64)> {
    let mut v = vec![(m0, zeta0, [0.0; 3], 0.0)];
    for i in 0..N {
        let p = rails[i].point(theta[i]);
        v.push((masses[i], p.zeta, p.dzeta, theta_dot[i]));
    }
    v
}

/// Disk energy from spatial positions: GC at `z = -rφ`, mass `i` at
/// `z e_1 + Λ̃(φ) ζ_i(θ_i)`, velocities by the chain rule; rotational energy `½ d_2 φ̇²`.
fn disk_energy<const N: usize>(disk: &Disk<N>, x: &DiskState<f64, N>) -> f64 {
    let (s, c) = x.phi.sin_cos();
    let w = x.phi_dot;
    let r = disk.radius();
    let mut e = 0.5 * disk.d2() * w * w;
    for (m, z, dz, td) in mass_list(
        disk.m0(),
        disk.zeta0(),
        disk.masses(),
        disk.rails(),
        &x.theta,
        &x.theta_dot,
    ) {
        let vx = -r * w + w * (-s * z[0] - c * z[2]) + td * (c * dz[0] - s * dz[2]);
        let vy = w * (c * z[0] - s * z[2]) + td * (s * dz[0] + c * dz[2]);
        let height = s * z[0] + c * z[2];
        e += 0.5 * m * (vx * vx + vy * vy) + m * disk.g() * height;
    }
    e
}

/// Disk spatial momentum `[P_1, P_3]`.
fn disk_momentum<const N: usize>(disk: &Disk<N>, x: &DiskState<f64, N>) -> [f64; 2] {
    let (s, c) = x.phi.sin_cos();
    let w = x.phi_dot;
    let r = disk.radius();
    let mut p = [0.0; 2];
    for (m, z, dz, td) in mass_list(
        disk.m0(),
        disk.zeta0(),
        disk.masses(),
        disk.rails(),
        &x.theta,
        &x.theta_dot,
    ) {
        p[0] += m * (-r * w + w * (-s * z[0] - c * z[2]) + td * (c * dz[0] - s * dz[2]));
        p[1] += m * (w * (c * z[0] - s * z[2]) + td * (s * dz[0] + c * dz[2]));
    }
    p
}

/// Body-frame velocity of each mass with the contact point at rest: `Ω × s_i + θ̇_i ζ'_i`.
fn ball_velocities<const N: usize>(
    b: &Ball<N>,
    x: &BallState<f64, N>,
) -> Vec<(f64, Vec3<f64>, Vec3<f64>)> {
    let gamma = ball::gamma(x.q);
    mass_list(
        b.m0(),
        b.zeta0(),
        b.masses(),
        b.rails(),
        &x.theta,
        &x.theta_dot,
    )
    .into_iter()
    .map(|(m, z, dz, td)| {
        let s = vec3::add(vec3::scale(gamma, b.radius()), z);
        (
            m,
            z,
            vec3::add(vec3::cross(x.omega, s), vec3::scale(dz, td)),
        )
    })
    .collect()
}

/// `E = ½ Ω·𝕀Ω + ½ Σ m_i |Ω × s_i + θ̇_i ζ'_i|² + g Σ m_i ⟨ζ_i, Γ⟩`.
fn ball_energy<const N: usize>(b: &Ball<N>, x: &BallState<f64, N>) -> f64 {
    let d = b.inertia();
    let o = x.omega;
    let gamma = ball::gamma(x.q);
    let rot = 0.5 * (d[0] * o[0] * o[0] + d[1] * o[1] * o[1] + d[2] * o[2] * o[2]);
    ball_velocities(b, x).into_iter().fold(rot, |e, (m, z, v)| {
        e + 0.5 * m * vec3::norm_squared(v) + m * b.g() * vec3::dot(z, gamma)
    })
}

/// Spatial momentum `Λ Σ m_i (Ω × s_i + θ̇_i ζ'_i)`.
fn ball_momentum<const N: usize>(b: &Ball<N>, x: &BallState<f64, N>) -> Vec3<f64> {
    let body = ball_velocities(b, x)
        .into_iter()
        .fold([0.0; 3], |p, (m, _, v)| vec3::add(p, vec3::scale(v, m)));
    quaternion::rotate(x.q, body)
}

fn off_centre_disk() -> Disk<4> {
    let rails = [0.9, 0.6, 0.4, 0.2].map(|r| CircularRail::planar(r).unwrap());
    Disk::new(
        3.0,
        1.2,
        1.7,
        [0.15, 0.0, -0.1],
        9.81,
        [1.0, 0.5, 2.0, 0.7],
        rails,
    )
    .unwrap()
}

fn asymmetric_ball() -> Ball<3> {
    let rails = [
        CircularRail::from_normal(0.9, [1.0, 0.0, 0.0]).unwrap(),
        CircularRail::from_normal(0.8, [0.0, 0.6, 0.8]).unwrap(),
        CircularRail::from_normal(0.7, [0.48, -0.6, 0.64]).unwrap(),
    ];
    Ball::new(
        4.0,
        1.1,
        [1.0, 1.6, 0.8],
        [0.05, -0.1, 0.2],
        9.81,
        [1.0, 0.6, 1.4],
        rails,
    )
    .unwrap()
}

fn unit(q: [f64; 4]) -> Quaternion<f64> {
    let n = quaternion::norm_squared(q).sqrt();
    q.map(|c| c / n)
}

/// A moving state of [`asymmetric_ball`] with every rate nonzero.
fn moving_ball_state() -> BallState<f64, 3> {
    BallState {
        theta: [0.5, 1.0, -1.5],
        theta_dot: [0.9, -0.6, 1.3],
        q: unit([0.9, 0.2, -0.3, 0.1]),
        omega: [0.7, -0.4, 1.1],
        z: [0.2, -0.3],
    }
}

/// Largest relative energy drift over 10 time units of RK4 with `h = 1e-3`, masses fixed.
fn disk_drift<const N: usize>(disk: &Disk<N>, x0: DiskState<f64, N>, fe1: f64) -> f64 {
    let work = |x: &DiskState<f64, N>| {
        let z = disk.gc_position(x.phi, 0.0, 0.0);
        disk_energy(disk, x) - fe1 * z
    };
    let e0 = work(&x0);
    let mut drift = 0.0f64;
    let f = |_t: f64, y: &[f64]| {
        let x = DiskState::<f64, N>::from_slice(y).unwrap();
        disk.dynamics_forced(&x, &[0.0; N], fe1).to_vec()
    };
    integrate(f, x0.to_vec(), 1e-3, 10_000, |_, y| {
        let x = DiskState::<f64, N>::from_slice(y).unwrap();
        drift = drift.max(((work(&x) - e0) / e0).abs());
    });
    drift
}

fn ball_drift<const N: usize>(b: &Ball<N>, x0: BallState<f64, N>, fe: Vec3<f64>) -> f64 {
    let work = |x: &BallState<f64, N>| ball_energy(b, x) - fe[0] * x.z[0] - fe[1] * x.z[1];
    let e0 = work(&x0);
    let mut drift = 0.0f64;
    let f = |_t: f64, y: &[f64]| {
        let x = BallState::<f64, N>::from_slice(y).unwrap();
        b.dynamics_forced(&x, &[0.0; N], fe).to_vec()
    };
    integrate(f, x0.to_vec(), 1e-3, 10_000, |_, y| {
        let x = BallState::<f64, N>::from_slice(y).unwrap();
        drift = drift.max(((work(&x) - e0) / e0).abs());
    });
    drift
}

#[test]
fn disk_conserves_energy_with_masses_fixed() {
    let x0 = DiskState {
        theta: [0.3, 1.2, -2.0, 2.5],
        theta_dot: [0.0; 4],
        phi: 0.4,
        phi_dot: 1.5,
    };
    let paper = disk_drift(&Disk::section_2_1().unwrap(), x0, 0.0);
    let general = disk_drift(&off_centre_disk(), x0, 0.0);
    println!("disk energy drift: paper {paper:e}, off-centre body {general:e}");
    assert!(paper < 1e-8 && general < 1e-8);
}

#[test]
fn disk_energy_balances_work_of_external_force() {
    let x0 = DiskState {
        theta: [0.3, 1.2, -2.0, 2.5],
        theta_dot: [0.0; 4],
        phi: -0.7,
        phi_dot: -0.8,
    };
    let drift = disk_drift(&off_centre_disk(), x0, 2.5);
    println!("disk energy minus work drift, F_e1 = 2.5: {drift:e}");
    assert!(drift < 1e-8);
}

#[test]
fn ball_conserves_energy_with_masses_fixed() {
    let x0 = BallState {
        theta: [0.5, 1.0, -1.5],
        theta_dot: [0.0; 3],
        q: unit([0.9, 0.2, -0.3, 0.1]),
        omega: [0.7, -0.4, 1.1],
        z: [0.0; 2],
    };
    let paper = ball_drift(&Ball::section_3_1().unwrap(), x0, [0.0; 3]);
    let general = ball_drift(&asymmetric_ball(), x0, [0.0; 3]);
    println!("ball energy drift: paper {paper:e}, asymmetric off-centre {general:e}");
    assert!(paper < 1e-8 && general < 1e-8);
}

#[test]
fn ball_energy_balances_work_of_external_force() {
    let x0 = BallState {
        theta: [2.5, -1.0, 0.3],
        theta_dot: [0.0; 3],
        q: unit([0.3, -0.5, 0.6, 0.2]),
        omega: [-0.3, 0.9, 0.4],
        z: [0.0; 2],
    };
    let drift = ball_drift(&asymmetric_ball(), x0, [1.5, -2.0, 3.0]);
    println!("ball energy minus work drift, F_e = [1.5, -2, 3]: {drift:e}");
    assert!(drift < 1e-8);
}

/// Central difference of the momentum along the flow with the control held fixed.
fn momentum_rate(
    f: impl Fn(f64, &[f64]) -> Vec<f64>,
    p: impl Fn(&[f64]) -> Vec<f64>,
    y: &[f64],
) -> Vec<f64> {
    let h = 1e-4;
    let forward = rk4_step(&f, 0.0, y, h);
    let backward = rk4_step(&f, 0.0, y, -h);
    let (pf, pb) = (p(&forward), p(&backward));
    pf.iter()
        .zip(&pb)
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect()
}

#[test]
fn disk_contact_forces_balance_momentum() {
    let disk = off_centre_disk();
    let x = DiskState {
        theta: [0.3, 1.2, -2.0, 2.5],
        theta_dot: [0.4, -1.1, 0.8, 2.0],
        phi: 0.9,
        phi_dot: -1.3,
    };
    let u = [0.7, -0.2, 1.5, -0.9];
    let fe = [1.2, -3.4];
    let f = |_t: f64, y: &[f64]| {
        let x = DiskState::<f64, 4>::from_slice(y).unwrap();
        disk.dynamics_forced(&x, &u, fe[0]).to_vec()
    };
    let p = |y: &[f64]| disk_momentum(&disk, &DiskState::<f64, 4>::from_slice(y).unwrap()).to_vec();
    let dp = momentum_rate(f, p, &x.to_vec());
    let m = disk.total_mass();
    let friction = disk.friction(&x, &u, fe);
    let normal = disk.normal_force(&x, &u, fe);
    println!(
        "disk: friction {friction} vs dP1 - Fe1 {}, N {normal} vs dP3 + Mg - Fe3 {}",
        dp[0] - fe[0],
        dp[1] + m * disk.g() - fe[1]
    );
    assert!((friction - (dp[0] - fe[0])).abs() < 1e-6);
    assert!((normal - (dp[1] + m * disk.g() - fe[1])).abs() < 1e-6);
    let ratio = disk.friction_ratio(&x, &u, fe);
    assert!((ratio - friction.abs() / normal).abs() < 1e-14);
}

#[test]
fn ball_contact_forces_balance_momentum() {
    let b = asymmetric_ball();
    let x = moving_ball_state();
    let u = [0.7, -1.2, 0.4];
    let fe = [1.5, -2.0, 3.0];
    let f = |_t: f64, y: &[f64]| {
        let x = BallState::<f64, 3>::from_slice(y).unwrap();
        b.dynamics_forced(&x, &u, fe).to_vec()
    };
    let p = |y: &[f64]| ball_momentum(&b, &BallState::<f64, 3>::from_slice(y).unwrap()).to_vec();
    let dp = momentum_rate(f, p, &x.to_vec());
    let friction = b.friction(&x, &u, fe);
    let normal = b.normal_force(&x, &u, fe);
    let expected_normal = dp[2] + b.total_mass() * b.g() - fe[2];
    println!(
        "ball: friction {friction:?} vs dP12 - Fe12 [{}, {}], N {normal} vs {expected_normal}",
        dp[0] - fe[0],
        dp[1] - fe[1]
    );
    assert!((friction[0] - (dp[0] - fe[0])).abs() < 1e-6);
    assert!((friction[1] - (dp[1] - fe[1])).abs() < 1e-6);
    assert!((normal - expected_normal).abs() < 1e-6);
}

/// Spatial angular momentum about the geometric contact point,
/// `Λ [𝕀Ω + Σ m_i s_i × (Ω × s_i + θ̇_i ζ'_i)]`.
fn ball_angular_momentum<const N: usize>(b: &Ball<N>, x: &BallState<f64, N>) -> Vec3<f64> {
    let d = b.inertia();
    let o = x.omega;
    let gamma = ball::gamma(x.q);
    let spin = [d[0] * o[0], d[1] * o[1], d[2] * o[2]];
    let body = ball_velocities(b, x)
        .into_iter()
        .fold(spin, |l, (m, z, v)| {
            let s = vec3::add(vec3::scale(gamma, b.radius()), z);
            vec3::add(l, vec3::scale(vec3::cross(s, v), m))
        });
    quaternion::rotate(x.q, body)
}

/// `τ_gravity + τ_e - v_CP × P`: the rate of the angular momentum about the moving
/// geometric contact point, gravity acting at each mass and `τ_e` the moment of the external
/// loads about it (the contact forces have none).
fn expected_angular_momentum_rate<const N: usize>(
    b: &Ball<N>,
    x: &BallState<f64, N>,
    external: Vec3<f64>,
) -> Vec3<f64> {
    let gamma = ball::gamma(x.q);
    let gravity = [0.0, 0.0, -b.g()];
    let mut torque = external;
    for (m, z, _) in ball_velocities(b, x) {
        let arm = quaternion::rotate(x.q, vec3::add(vec3::scale(gamma, b.radius()), z));
        torque = vec3::add(torque, vec3::scale(vec3::cross(arm, gravity), m));
    }
    let zdot = b.gc_velocity(x.q, x.omega);
    let transport = vec3::cross([zdot[0], zdot[1], 0.0], ball_momentum(b, x));
    vec3::sub(torque, transport)
}

/// `dL/dt = τ - v_CP × P` about the moving geometric contact point: gravity acts at each
/// mass, `F_e` at the GC, the contact forces have no moment. This is the only check that sees
/// the gyroscopic term `Ω × 𝕀Ω` of (1.3), which does no work and so escapes the energy test.
#[test]
fn ball_angular_momentum_balance_about_contact_point() {
    let b = asymmetric_ball();
    let x = moving_ball_state();
    let u = [0.7, -1.2, 0.4];
    let fe = [1.5, -2.0, 3.0];
    let f = |_t: f64, y: &[f64]| {
        let x = BallState::<f64, 3>::from_slice(y).unwrap();
        b.dynamics_forced(&x, &u, fe).to_vec()
    };
    let l = |y: &[f64]| {
        ball_angular_momentum(&b, &BallState::<f64, 3>::from_slice(y).unwrap()).to_vec()
    };
    let dl = momentum_rate(f, l, &x.to_vec());
    let expected = expected_angular_momentum_rate(&b, &x, vec3::cross([0.0, 0.0, b.radius()], fe));
    println!("ball dL/dt {dl:?} vs torque - v_CP x P {expected:?}");
    for k in 0..3 {
        assert!((dl[k] - expected[k]).abs() < 1e-6);
    }
}

/// The balance about the contact point with an external torque `T` on the body:
/// `dL/dt = τ_gravity + T - v_CP × P`.
#[test]
fn ball_external_torque_enters_angular_momentum_balance() {
    let b = asymmetric_ball();
    let x = moving_ball_state();
    let u = [0.7, -1.2, 0.4];
    let torque = [0.3, -0.8, 2.5];
    let f = |_t: f64, y: &[f64]| {
        let x = BallState::<f64, 3>::from_slice(y).unwrap();
        b.dynamics_with_torque(&x, &u, b.g(), torque).to_vec()
    };
    let l = |y: &[f64]| {
        ball_angular_momentum(&b, &BallState::<f64, 3>::from_slice(y).unwrap()).to_vec()
    };
    let dl = momentum_rate(f, l, &x.to_vec());
    let expected = expected_angular_momentum_rate(&b, &x, torque);
    println!("ball with torque: dL/dt {dl:?} vs expected {expected:?}");
    for k in 0..3 {
        assert!((dl[k] - expected[k]).abs() < 1e-6);
    }
}

/// `∂(λ_Ω·Ω̇)/∂T` against dual numbers along each spatial axis of the torque.
#[test]
fn ball_torque_sensitivity_matches_dual_numbers() {
    use bvp_core::num_dual::Dual64;
    let b = asymmetric_ball();
    let x = moving_ball_state();
    let lambda_omega = [0.4, -1.3, 0.8];
    let sens = b.torque_sensitivity(&x, lambda_omega);
    let mut costate = x;
    costate.omega = lambda_omega;
    let gammas = [1.0, 2.0, 0.5];
    let (pi, together) = b.control_law_and_torque_sensitivity(&x, &costate, &gammas);
    assert_eq!(together, sens);
    assert_eq!(pi, b.control_law(&x, &costate, &gammas));
    let lift = |v: f64| Dual64::from_re(v);
    let xd = BallState {
        theta: x.theta.map(lift),
        theta_dot: x.theta_dot.map(lift),
        q: x.q.map(lift),
        omega: x.omega.map(lift),
        z: x.z.map(lift),
    };
    for (k, &expected) in sens.iter().enumerate() {
        let torque: [Dual64; 3] = std::array::from_fn(|j| {
            if j == k {
                lift(0.0).derivative()
            } else {
                lift(0.0)
            }
        });
        let od = b
            .dynamics_with_torque(&xd, &[lift(0.2); 3], lift(b.g()), torque)
            .omega;
        let d: f64 = (0..3).map(|j| lambda_omega[j] * od[j].eps).sum();
        assert!((d - expected).abs() < 1e-13, "axis {k}: {d} vs {expected}");
    }
}

#[test]
fn disk_at_rest_with_cm_on_vertical() {
    let disk = Disk::section_2_1().unwrap();
    let x = DiskState {
        theta: SECTION_2_1_THETA_A,
        theta_dot: [0.0; 4],
        phi: 0.0,
        phi_dot: 0.0,
    };
    let u = [0.0; 4];
    let n = disk.normal_force(&x, &u, [0.0; 2]);
    let f = disk.friction(&x, &u, [0.0; 2]);
    println!(
        "disk at rest: N = {n}, Mg = {}, friction {f:e}",
        disk.total_mass() * 9.81
    );
    assert!((n - 8.0 * 9.81).abs() < 1e-12);
    assert!(f.abs() < 1e-14);
    assert!(disk.phi_ddot(&x, &u, 0.0).abs() < 1e-15);
    assert!(disk.final_cm_projection(&x).abs() < 1e-15);
}

/// The versor turning the unit vector `c` onto `e_3`, so that `Λ c` is vertical.
fn align_with_vertical(c: Vec3<f64>) -> Quaternion<f64> {
    let axis = vec3::cross(c, [0.0, 0.0, 1.0]);
    let s = vec3::norm_squared(axis).sqrt();
    let angle = s.atan2(c[2]);
    quaternion::from_axis_angle(vec3::scale(axis, 1.0 / s), angle)
}

proptest! {
    #[test]
    fn ball_at_rest_with_cm_on_vertical(theta in prop::array::uniform3(-3.2..3.2f64), below in any::<bool>()) {
        let b = Ball::section_3_1().unwrap();
        let mut c = b.system_cm(&theta);
        if below {
            c = vec3::scale(c, -1.0);
        }
        let norm = vec3::norm_squared(c).sqrt();
        prop_assume!(norm > 1e-3);
        let q = align_with_vertical(vec3::scale(c, 1.0 / norm));
        let x = BallState { theta, theta_dot: [0.0; 3], q, omega: [0.0; 3], z: [0.0; 2] };
        let u = [0.0; 3];
        let n = b.normal_force(&x, &u, [0.0; 3]);
        let f = b.friction(&x, &u, [0.0; 3]);
        prop_assert!((n - 7.0 * 9.81).abs() < 1e-12);
        prop_assert!(f[0].abs() < 1e-13 && f[1].abs() < 1e-13);
        let [p1, p2] = b.final_cm_projection(&x);
        prop_assert!(p1.abs() < 1e-14 && p2.abs() < 1e-14);
    }

    /// Ball with planar rails, `E_2` principal axis and rotation about `e_2` by `-φ`
    /// (so that `Ω = -φ̇ e_2`) reproduces the disk's `φ̈` (1.8), `N`, friction and `ż`.
    #[test]
    fn planar_ball_reduces_to_disk(
        theta in prop::array::uniform4(-3.2..3.2f64),
        theta_dot in prop::array::uniform4(-2.0..2.0f64),
        u in prop::array::uniform4(-2.0..2.0f64),
        phi in -3.2..3.2f64,
        phi_dot in -2.0..2.0f64,
        d13 in prop::array::uniform2(0.2..2.0f64),
        fe in prop::array::uniform2(-3.0..3.0f64),
    ) {
        let radii = [0.9, 0.7, 0.4, 0.2];
        let masses = [1.0, 0.5, 2.0, 0.7];
        let zeta0 = [0.15, 0.0, -0.1];
        let rails = radii.map(|r| CircularRail::planar(r).unwrap());
        let disk = Disk::new(3.0, 1.2, 1.7, zeta0, 9.81, masses, rails).unwrap();
        let b = Ball::new(3.0, 1.2, [d13[0], 1.7, d13[1]], zeta0, 9.81, masses, rails).unwrap();
        let xd = DiskState { theta, theta_dot, phi, phi_dot };
        let xb = BallState {
            theta,
            theta_dot,
            q: quaternion::from_axis_angle([0.0, 1.0, 0.0], -phi),
            omega: [0.0, -phi_dot, 0.0],
            z: [0.0; 2],
        };
        let fe_ball = [fe[0], 0.0, fe[1]];
        let od = b.omega_dot(&xb, &u, fe_ball);
        let phi_ddot = disk.phi_ddot(&xd, &u, fe[0]);
        prop_assert!((od[1] + phi_ddot).abs() < 1e-10, "{} vs {}", od[1], -phi_ddot);
        prop_assert!(od[0].abs() < 1e-10 && od[2].abs() < 1e-10);
        let (nb, nd) = (b.normal_force(&xb, &u, fe_ball), disk.normal_force(&xd, &u, fe));
        prop_assert!((nb - nd).abs() < 1e-9, "{} vs {}", nb, nd);
        let (fb, fd) = (b.friction(&xb, &u, fe_ball), disk.friction(&xd, &u, fe));
        prop_assert!((fb[0] - fd).abs() < 1e-9 && fb[1].abs() < 1e-9, "{:?} vs {}", fb, fd);
        let zdot = b.gc_velocity(xb.q, xb.omega);
        prop_assert!((zdot[0] + 1.2 * phi_dot).abs() < 1e-12 && zdot[1].abs() < 1e-12);
        let cm = b.final_cm_projection(&xb);
        prop_assert!((cm[0] - disk.final_cm_projection(&xd)).abs() < 1e-12 && cm[1].abs() < 1e-12);
        let spatial = body_to_spatial(phi, [0.3, 0.0, -0.8]);
        let via_q = quaternion::rotate(xb.q, [0.3, 0.0, -0.8]);
        for k in 0..3 {
            prop_assert!((spatial[k] - via_q[k]).abs() < 1e-12);
        }
    }

    /// At rest, whatever the masses' accelerations and the attitude, the vertical angular
    /// momentum about the contact point does not change: gravity's moment is horizontal and
    /// the transport term is quadratic in the velocities. So the linearized ball cannot be
    /// spun about the vertical, and a rest solution of the TPBVP is a singular point (its
    /// costates may be shifted along the gradient of this momentum).
    #[test]
    fn ball_at_rest_cannot_change_its_vertical_angular_momentum(
        theta in prop::array::uniform3(-3.2..3.2f64),
        q in prop::array::uniform4(-1.0..1.0f64),
        u in prop::array::uniform3(-3.0..3.0f64),
    ) {
        prop_assume!(quaternion::norm_squared(q) > 0.1);
        let b = Ball::section_3_1().unwrap();
        let x = BallState { theta, theta_dot: [0.0; 3], q: unit(q), omega: [0.0; 3], z: [0.0; 2] };
        let f = |_t: f64, y: &[f64]| {
            let x = BallState::<f64, 3>::from_slice(y).unwrap();
            b.dynamics(&x, &u).to_vec()
        };
        let l = |y: &[f64]| {
            ball_angular_momentum(&b, &BallState::<f64, 3>::from_slice(y).unwrap()).to_vec()
        };
        let dl = momentum_rate(f, l, &x.to_vec());
        prop_assert!(dl[2].abs() < 1e-7, "vertical rate {}", dl[2]);
    }

    /// `d|q|²/dt = 2 q · q̇ = 0` under (3.9), for any `q`, not only unit ones.
    #[test]
    fn versor_kinematics_is_norm_preserving(q in prop::array::uniform4(-2.0..2.0f64), omega in prop::array::uniform3(-3.0..3.0f64)) {
        let qd = quaternion::kinematics(q, omega);
        let rate: f64 = (0..4).map(|k| q[k] * qd[k]).sum();
        prop_assert!(rate.abs() < 1e-13);
    }
}

#[test]
fn controlled_flow_preserves_versor_norm() {
    let b = Ball::section_3_1().unwrap();
    let x0 = BallState {
        theta: SECTION_3_1_THETA_A,
        theta_dot: [0.0; 3],
        q: quaternion::identity(),
        omega: [0.0; 3],
        z: [0.0; 2],
    };
    let f = |t: f64, y: &[f64]| {
        let x = BallState::<f64, 3>::from_slice(y).unwrap();
        let u = [3.0 * t.sin(), 2.0 * (2.0 * t).cos(), -4.0 * (3.0 * t).sin()];
        b.dynamics(&x, &u).to_vec()
    };
    let mut worst = 0.0f64;
    let mut spin = 0.0f64;
    integrate(f, x0.to_vec(), 1e-3, 10_000, |_, y| {
        let x = BallState::<f64, 3>::from_slice(y).unwrap();
        worst = worst.max((quaternion::norm_squared(x.q).sqrt() - 1.0).abs());
        spin = spin.max(vec3::norm_squared(x.omega).sqrt());
    });
    println!("controlled ball: max ||q| - 1| = {worst:e}, max |Ω| = {spin}");
    assert!(spin > 0.1, "the controls must actually turn the ball");
    assert!(worst < 1e-10);
}

#[test]
fn table_3_4_puts_system_cm_on_vertical() {
    let b = Ball::section_3_1().unwrap();
    let cm = b.system_cm(&SECTION_3_1_THETA_A);
    println!("Table 3.4 system CM (body frame, GC origin): {cm:?}");
    assert!(cm[0].abs() < 1e-4 && cm[1].abs() < 1e-4);
    assert!((cm[2] - 0.105).abs() < 1e-3);
    let x = BallState {
        theta: SECTION_3_1_THETA_A,
        theta_dot: [0.0; 3],
        q: quaternion::identity(),
        omega: [0.0; 3],
        z: [0.0; 2],
    };
    let [p1, p2] = b.final_cm_projection(&x);
    assert!(p1.abs() < 1e-4 && p2.abs() < 1e-4);
}
