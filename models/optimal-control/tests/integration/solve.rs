//! Extremals computed with the bvp-core solver against closed forms.

use crate::common;

use crate::common::{DoubleIntegrator, FreeFinalTime, Quartic};
use bvp_core::{solve, uniform_mesh, BvpFunctions, SolverOptions};
use optimal_control::{Extremal, IndirectProblem, OptimalControlProblem};

fn options() -> SolverOptions {
    SolverOptions {
        rtol: 1e-10,
        atol: 1e-12,
        bc_tol: 1e-11,
        ..SolverOptions::default()
    }
}

/// Solves from the straight-line state guess x₁ = t with all costates
/// equal to `costate` (the helper's default is zero).
fn solve_extremal<P: OptimalControlProblem>(
    problem: P,
    intervals: usize,
    costate: f64,
) -> (IndirectProblem<P>, bvp_core::Solution, Extremal) {
    let prob = IndirectProblem::new(problem).unwrap();
    let mut guess = prob
        .guess_from_states(&uniform_mesh(0.0, 1.0, intervals), &|t, x| {
            x.fill(0.0);
            x[0] = t;
        })
        .unwrap();
    guess.set_costates(&|_s, l| l.fill(costate));
    let sol = solve(&prob, 0.0, guess.to_initial_guess(), &options()).unwrap();
    let ext = prob.extremal_of(&sol).unwrap();
    (prob, sol, ext)
}

fn residual_max<P: OptimalControlProblem>(
    prob: &IndirectProblem<P>,
    sol: &bvp_core::Solution,
) -> f64 {
    let n = prob.dims().n;
    let mut g = vec![0.0; prob.dims().n_bc()];
    prob.bc(
        &sol.function.y[..n],
        &sol.function.y[sol.function.y.len() - n..],
        &sol.function.params,
        sol.lambda,
        &mut g,
    )
    .unwrap_or_else(|e| panic!("G: {e}"));
    g.iter().fold(0.0, |m, v| m.max(v.abs()))
}

#[test]
fn minimum_energy_double_integrator() {
    for newton in [false, true] {
        let (prob, sol, ext) = solve_extremal(DoubleIntegrator { newton }, 10, 0.0);
        // u = 6 − 12t, J = ∫(6 − 12t)²/2 = 6; λ₁ = −12, λ₂ = 12t − 6.
        let u_err = ext
            .points
            .iter()
            .map(|p| (p.control[0] - (6.0 - 12.0 * p.t)).abs())
            .fold(0.0, f64::max);
        let j_err = (ext.cost() - 6.0).abs();
        let h_var = ext.hamiltonian_variation();
        let res = residual_max(&prob, &sol);
        println!("double integrator (newton = {newton}): max|u − (6 − 12t)| = {u_err:e}, |J − 6| = {j_err:e}, Ĥ variation = {h_var:e}, max|G| = {res:e}, nodes = {}", sol.function.mesh.len());
        assert!(u_err < 1e-8, "{u_err}");
        assert!(j_err < 1e-8, "{j_err}");
        // Ĥ = u²/2 + λ₁x₂ + λ₂u is constant (−18) along the autonomous extremal.
        assert!(h_var < 1e-8, "{h_var}");
        assert!((ext.points[0].hamiltonian + 18.0).abs() < 1e-8);
        assert!(res < 1e-10, "{res}");
        // J with C = 50 added to L over T = 1.
        assert!((ext.cost_with_constant(50.0) - 56.0).abs() < 1e-8);
        // ξ = −λ(0) = (12, 6) by (A.8) with G = ξᵀx(a) + νᵀψ.
        assert!(
            (ext.xi[0] - 12.0).abs() < 1e-8 && (ext.xi[1] - 6.0).abs() < 1e-8,
            "{:?}",
            ext.xi
        );
    }
}

#[test]
fn free_final_time_from_zero_costates_names_the_stationary_condition() {
    let prob = IndirectProblem::new(FreeFinalTime { guess: 1.0 }).unwrap();
    let guess = prob
        .guess_from_states(&uniform_mesh(0.0, 1.0, 8), &|t, x| x[0] = t)
        .unwrap();
    let row = prob.layout().row_hamiltonian_b().unwrap();
    match solve(&prob, 0.0, guess.to_initial_guess(), &options()) {
        Err(bvp_core::SolveError::SingularJacobian { detail, .. }) => {
            assert!(
                detail.contains(&format!("boundary conditions [{row}]")),
                "{detail}"
            )
        }
        other => panic!("expected a singular Newton matrix, got {other:?}"),
    }
}

#[test]
fn free_final_time() {
    // Zero costates make the free-time row Ĥ(b) = 1 − λ(b)²/2 stationary
    // (its derivative f̂ = −λ vanishes), a singular Newton matrix; start
    // from λ = −1 instead.
    let (prob, sol, ext) = solve_extremal(FreeFinalTime { guess: 1.0 }, 8, -1.0);
    let sqrt2 = std::f64::consts::SQRT_2;
    let t_err = (ext.final_time - 1.0 / sqrt2).abs();
    let j_err = (ext.cost() - sqrt2).abs();
    let u_err = ext
        .points
        .iter()
        .map(|p| (p.control[0] - sqrt2).abs())
        .fold(0.0, f64::max);
    let res = residual_max(&prob, &sol);
    println!("free final time: |T − 1/√2| = {t_err:e}, |J − √2| = {j_err:e}, max|u − √2| = {u_err:e}, max|G| = {res:e}");
    assert!(t_err < 1e-9, "{t_err}");
    assert!(j_err < 1e-9, "{j_err}");
    assert!(u_err < 1e-9, "{u_err}");
    // Free b with ψ independent of b: Ĥ(b) = 0, hence Ĥ ≡ 0.
    assert!(ext.points.iter().all(|p| p.hamiltonian.abs() < 1e-9));
    assert!(res < 1e-10);
}

#[test]
fn quartic_cost_newton_matches_closed_form() {
    let (_, sol_n, ext_n) = solve_extremal(Quartic { newton: true }, 10, 0.0);
    let (_, sol_a, ext_a) = solve_extremal(Quartic { newton: false }, 10, 0.0);
    let j_diff = (ext_n.cost() - ext_a.cost()).abs();
    let u_diff = (0..=20)
        .map(|k| {
            let s = k as f64 / 20.0;
            let (yn, ya) = (sol_n.eval(s), sol_a.eval(s));
            (common::cardano(yn[3]) - common::cardano(ya[3])).abs()
        })
        .fold(0.0, f64::max);
    println!("quartic: J (Newton) = {:.12}, J (Cardano) = {:.12}, |ΔJ| = {j_diff:e}, max|Δu| = {u_diff:e}", ext_n.cost(), ext_a.cost());
    assert!(j_diff < 1e-9, "{j_diff}");
    assert!(u_diff < 1e-7, "{u_diff}");
    // The quartic term penalizes the double integrator's u = 6 − 12t, whose
    // J would be 6 + ∫(6 − 12t)⁴/4 = 6 + 6⁴/20 = 70.8; the optimum is
    // between the pure quadratic's 6 and that.
    assert!(
        ext_a.cost() > 6.0 && ext_a.cost() < 70.8,
        "{}",
        ext_a.cost()
    );
    assert!(ext_a.hamiltonian_variation() < 1e-7);
}
