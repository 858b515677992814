//! Branches of equilibria f(x, λ) = 0, followed by the same continuation
//! engine as every other problem, with Hopf points detected on the
//! eigenvalues of f_x and located as events.

use bvp_core::{
    AdFunctions, AutoDiff, Dims, Evaluated, InitialGuess, Scalar, Solution, SolverOptions,
};
use continuation::{
    Algorithm, Branch, BranchPoint, Continuation, Event, EventKind, PointKind,
    PredictorCorrectorOptions, StopReason,
};

use crate::complex::Complex;
use crate::error::NormalFormError;
use crate::error::PeriodicError;
use crate::normal_form::{hopf_normal_form, HopfNormalForm};
use crate::vector_field::{eigenvalues, VectorField};

/// The monitor of an equilibrium branch: [`hopf_test`] at each point.
pub const HOPF_TEST: &str = "Hopf test";

/// The equilibria of a vector field as a BVP: y ∈ Rⁿ on [0, 1] with
/// y' = 0 and f(y(0), λ) = 0, so that the solution is the constant
/// equilibrium and the continuation's inner product is the Euclidean one.
/// Wrap it in [`bvp_core::AutoDiff`].
#[derive(Clone, Debug)]
pub struct Equilibria<F> {
    field: F,
}

impl<F: VectorField> Equilibria<F> {
    /// The equilibria of `field`.
    pub fn new(field: F) -> Self {
        Self { field }
    }

    /// The vector field.
    pub fn field(&self) -> &F {
        &self.field
    }

    /// `x` as an initial guess (one mesh interval).
    pub fn initial_guess(&self, x: &[f64]) -> Result<InitialGuess<'static>, PeriodicError> {
        if x.len() != self.field.dim() {
            return Err(PeriodicError::InvalidOrbit(format!(
                "an equilibrium of this field has {} components, not {}",
                self.field.dim(),
                x.len()
            )));
        }
        Ok(InitialGuess::Table {
            mesh: vec![0.0, 1.0],
            y: [x, x].concat(),
            params: Vec::new(),
        })
    }
}

impl<F: VectorField> AdFunctions for Equilibria<F> {
    fn dims(&self) -> Dims {
        Dims {
            n: self.field.dim(),
            n_params: 0,
        }
    }

    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }

    /// y' = 0.
    fn ode<D: Scalar>(&self, _s: D, _y: &[D], _p: &[D], _lambda: D, f: &mut [D]) -> Evaluated {
        f.fill(D::from(0.0));
        Ok(())
    }

    /// f(y(0), λ) = 0.
    fn bc<D: Scalar>(&self, ya: &[D], _yb: &[D], _p: &[D], lambda: D, g: &mut [D]) -> Evaluated {
        self.field.eval(ya, lambda, g)
    }
}

/// Hopf test function ∏_{i<j} (μ_i + μ_j) over the eigenvalues of f_x
/// (the determinant of its bialternate sum, AUTO-07p's and Kuznetsov's
/// test): zero where a complex pair crosses the imaginary axis, and also
/// at a neutral saddle (real μ and −μ), which the location tells apart.
pub fn hopf_test(values: &[Complex]) -> f64 {
    let mut re = 1.0;
    let mut im = 0.0;
    for i in 0..values.len() {
        for j in i + 1..values.len() {
            let (a, b) = (values[i].re + values[j].re, values[i].im + values[j].im);
            (re, im) = (re * a - im * b, re * b + im * a);
        }
    }
    re
}

/// A located Hopf point with its normal form.
#[derive(Clone, Debug)]
pub struct HopfPoint {
    /// The located point (a special point of the branch).
    pub point: BranchPoint,
    /// The normal form there: ω, the eigenvectors, l1 and μ'.
    pub normal_form: HopfNormalForm,
}

/// A traced branch of equilibria.
#[derive(Debug)]
pub struct EquilibriumBranch {
    /// The branch, with the monitor [`HOPF_TEST`].
    pub branch: Branch,
    /// The eigenvalues of f_x at every regular point, by decreasing real
    /// part.
    pub eigenvalues: Vec<Vec<Complex>>,
    /// The located Hopf points (neutral saddles left out), in branch order.
    pub hopf: Vec<HopfPoint>,
    /// Why the run ended.
    pub stop: StopReason,
}

impl EquilibriumBranch {
    /// Whether each regular point is stable (every eigenvalue in the open
    /// left half-plane).
    pub fn stability(&self) -> impl Iterator<Item = bool> + '_ {
        self.eigenvalues
            .iter()
            .map(|values| values.iter().all(|v| v.re < 0.0))
    }
}

/// A run along a branch of equilibria, configured builder-style.
pub struct EquilibriumContinuation<'a, F> {
    problem: &'a AutoDiff<Equilibria<F>>,
    solver: SolverOptions,
    steps: PredictorCorrectorOptions,
    lambda_bounds: Option<(f64, f64)>,
    quiet: bool,
}

impl<'a, F: VectorField> EquilibriumContinuation<'a, F> {
    /// A run on `problem` whose solves use `solver`. Defaults: Algorithm 1
    /// with its default options, no λ bounds, progress on stderr.
    pub fn new(problem: &'a AutoDiff<Equilibria<F>>, solver: SolverOptions) -> Self {
        Self {
            problem,
            solver,
            steps: PredictorCorrectorOptions::default(),
            lambda_bounds: None,
            quiet: false,
        }
    }

    /// Algorithm 1's options.
    pub fn steps(mut self, steps: PredictorCorrectorOptions) -> Self {
        self.steps = steps;
        self
    }

    /// Ends the run where λ leaves [lo, hi].
    pub fn lambda_bounds(mut self, lo: f64, hi: f64) -> Self {
        self.lambda_bounds = Some((lo, hi));
        self
    }

    /// Silences the progress notes.
    pub fn quiet(mut self, on: bool) -> Self {
        self.quiet = on;
        self
    }

    /// Follows the branch from `start`, locating folds (turning points)
    /// and Hopf points.
    pub fn run(&self, start: &Solution) -> Result<EquilibriumBranch, PeriodicError> {
        let field = self.problem.inner().field();
        let mut run = Continuation::new(self.problem, self.solver.clone())
            .quiet(self.quiet)
            .monitor(HOPF_TEST, |sol| {
                eigenvalues(field, sol.node(0), sol.lambda).map_or(f64::NAN, |v| hopf_test(&v))
            })
            .event(Event::monitor(HOPF_TEST, 0.0));
        if let Some((lo, hi)) = self.lambda_bounds {
            run = run.lambda_bounds(lo, hi);
        }
        let result = run.run(start, Algorithm::PredictorCorrector(self.steps.clone()))?;
        let eigen = result
            .branch
            .points
            .iter()
            .map(|p| eigenvalues(field, p.solution.node(0), p.lambda))
            .collect::<Result<Vec<_>, _>>()?;
        let mut hopf = Vec::new();
        for p in &result.branch.special {
            let located = p.kind == PointKind::Monitor
                && matches!(&p.event, Some(EventKind::Monitor { name, .. }) if name == HOPF_TEST);
            if !located {
                continue;
            }
            match hopf_normal_form(field, p.solution.node(0), p.lambda) {
                Ok(normal_form) => hopf.push(HopfPoint {
                    point: p.clone(),
                    normal_form,
                }),
                // A neutral saddle: the test vanished without a complex
                // pair on the imaginary axis.
                Err(
                    NormalFormError::NoComplexPair | NormalFormError::NotOnImaginaryAxis { .. },
                ) => {}
                Err(e) => return Err(e.into()),
            }
        }
        Ok(EquilibriumBranch {
            branch: result.branch,
            eigenvalues: eigen,
            hopf,
            stop: result.stop,
        })
    }
}
