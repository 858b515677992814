//! Periodic orbits of autonomous ODEs x' = f(x, λ), continued in λ with the
//! period unknown, as AUTO-07p does: time rescaled to [0, 1], periodicity
//! conditions, the integral phase condition against the previous orbit,
//! Floquet multipliers from the condensed collocation system, Hopf points
//! on branches of equilibria, and the bifurcations of cycles (folds,
//! period doubling, Neimark–Sacker) as events. docs/periodic.md has the
//! formulation and the checks.
//!
//! The Hopf normal form ż = (λ + 2i) z − z|z|² in real coordinates: its
//! equilibrium 0 loses stability at λ = 0, where stable cycles of radius
//! √λ and period π are born.
//!
//! ```
//! use bvp_core::{solve, AutoDiff, Evaluated, Scalar, Scheme, SolverOptions};
//! use continuation::{Direction, PredictorCorrectorOptions};
//! use periodic::{Equilibria, EquilibriumContinuation, OrbitContinuation, PeriodicOrbit, VectorField};
//!
//! struct Hopf;
//! impl VectorField for Hopf {
//!     fn dim(&self) -> usize { 2 }
//!     fn eval<D: Scalar>(&self, x: &[D], lambda: D, f: &mut [D]) -> Evaluated {
//!         let r2 = x[0] * x[0] + x[1] * x[1];
//!         f[0] = lambda * x[0] - x[1] * 2.0 - x[0] * r2;
//!         f[1] = x[0] * 2.0 + lambda * x[1] - x[1] * r2;
//!         Ok(())
//!     }
//! }
//!
//! let options = SolverOptions::with_tolerance(Scheme::Order6, 1e-9);
//! let steps = PredictorCorrectorOptions {
//!     direction: Direction::IncreasingLambda,
//!     ..PredictorCorrectorOptions::default()
//! };
//! let equilibria = AutoDiff::new(Equilibria::new(Hopf));
//! let rest = solve(&equilibria, -0.5, equilibria.inner().initial_guess(&[0.0, 0.0])?, &options)?;
//! let branch = EquilibriumContinuation::new(&equilibria, options.clone())
//!     .quiet(true)
//!     .lambda_bounds(-1.0, 0.5)
//!     .steps(steps.clone())
//!     .run(&rest)?;
//! let hopf = &branch.hopf[0].normal_form;
//! assert!(hopf.lambda.abs() < 1e-9 && hopf.is_supercritical());
//!
//! // The cycles, from the normal form's first-order orbit.
//! let (lambda, guess) = hopf.orbit_guess(0.05, 16);
//! let orbits = AutoDiff::new(PeriodicOrbit::new(Hopf, &guess)?);
//! let first = solve(&orbits, lambda, orbits.inner().initial_guess(&guess)?, &options)?;
//! let cycles = OrbitContinuation::new(&orbits, options)
//!     .quiet(true)
//!     .lambda_bounds(0.0, 1.0)
//!     .steps(steps)
//!     .run(&first)?;
//! let last = cycles.branch.points.last().ok_or("no points")?;
//! assert!((last.lambda - 1.0).abs() < 1e-12);
//! assert!((last.solution.params()[0] - std::f64::consts::PI).abs() < 1e-8); // period
//! assert!((last.solution.node(0)[0].hypot(last.solution.node(0)[1]) - 1.0).abs() < 1e-8);
//! assert!(cycles.stability().all(|stable| stable));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod complex;
mod equilibrium;
mod error;
mod floquet;
mod integrate;
mod normal_form;
mod orbit_branch;
mod orbit_problem;
mod shooting;
mod vector_field;

pub use complex::Complex;
pub use equilibrium::{
    hopf_test, Equilibria, EquilibriumBranch, EquilibriumContinuation, HopfPoint, HOPF_TEST,
};
pub use error::{NormalFormError, PeriodicError};
pub use floquet::{floquet, Floquet};
pub use integrate::{
    flow_with_monodromy, integrate, Integrated, IntegrationError, IntegrationStats,
    IntegratorOptions, StepInterpolant,
};
pub use normal_form::{hopf_normal_form, HopfNormalForm};
pub use orbit_branch::{
    period_doubled, CycleBifurcation, CycleBifurcationKind, OrbitBranch, OrbitContinuation,
    AMPLITUDE, NEIMARK_SACKER_TEST, PERIOD, PERIOD_DOUBLING_TEST,
};
pub use orbit_problem::{OrbitGuess, PeriodicOrbit};
pub use shooting::{
    orbit_from_integration, shoot_periodic_orbit, IntegratedOrbit, ShootingError, ShootingOptions,
    ShotOrbit, TransientOptions,
};
pub use vector_field::{eigenvalues, jacobian, lambda_derivative, VectorField};
