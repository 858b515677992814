//! Following a branch of periodic orbits in λ with Algorithm 1, AUTO-07p's
//! way: the phase reference moves to every accepted orbit, each orbit's
//! Floquet multipliers come from its condensed collocation system, and
//! folds of cycles, period doublings and Neimark–Sacker points are located
//! as events on the multipliers' test functions.

use std::cell::RefCell;

use bvp_core::{AutoDiff, PiecewisePolynomial, Solution, SolverOptions};
use continuation::{
    Algorithm, Branch, BranchPoint, Continuation, Direction, Event, EventKind, PointKind,
    PredictorCorrectorOptions, Stepper, StopReason, Tangent,
};
use faer::linalg::solvers::Solve;
use faer::Mat;
use serde::{Deserialize, Serialize};

use crate::error::PeriodicError;
use crate::floquet::{floquet, transfer, Floquet};
use crate::orbit_problem::{OrbitGuess, PeriodicOrbit};
use crate::vector_field::{jacobian, VectorField};

/// The monitors every orbit branch records, in [`Branch::monitor_names`]
/// order.
pub const PERIOD: &str = "period";
/// max_s x₁(s) − min_s x₁(s) over the mesh nodes (AUTO's amplitude of the
/// first component).
pub const AMPLITUDE: &str = "amplitude";
/// [`Floquet::period_doubling_test`].
pub const PERIOD_DOUBLING_TEST: &str = "period-doubling test";
/// [`Floquet::neimark_sacker_test`].
pub const NEIMARK_SACKER_TEST: &str = "Neimark-Sacker test";

/// How far a located multiplier may be from −1 (period doubling) or from
/// the unit circle (Neimark–Sacker) for the point to count: the test
/// functions also vanish at neutral saddle cycles, and a location to the
/// continuation's tolerances puts a true crossing much closer than this.
const CROSSING_TOLERANCE: f64 = 1e-3;

/// The guard on ln T: no step may change the period by more than a factor
/// 1.5, so that a corrector that lands on an orbit of a multiple of the
/// period (the doubled orbits cross the branch at a period doubling) is
/// rejected and the step shortened. Near a homoclinic orbit, where T grows
/// without bound, the steps shorten instead.
const LOG_PERIOD: &str = "ln(period)";
/// ln 1.5.
const MAX_LOG_PERIOD_CHANGE: f64 = 0.405;

/// What happens to a cycle at a special point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum CycleBifurcationKind {
    /// A fold of cycles: λ turns, a second multiplier passes through 1.
    Fold,
    /// A real multiplier passes through −1; a branch of orbits of twice
    /// the period crosses here.
    PeriodDoubling,
    /// A complex pair of multipliers crosses the unit circle; an invariant
    /// torus branches off.
    NeimarkSacker,
}

/// A located bifurcation of cycles.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CycleBifurcation {
    /// What it is.
    pub kind: CycleBifurcationKind,
    /// The located point (a special point of the branch).
    pub point: BranchPoint,
    /// Its Floquet multipliers.
    pub floquet: Floquet,
}

/// A traced branch of periodic orbits.
#[derive(Debug)]
pub struct OrbitBranch {
    /// The branch, with the monitors [`PERIOD`], [`AMPLITUDE`],
    /// [`PERIOD_DOUBLING_TEST`] and [`NEIMARK_SACKER_TEST`].
    pub branch: Branch,
    /// The Floquet multipliers of every regular point, in
    /// [`Branch::points`] order.
    pub floquet: Vec<Floquet>,
    /// The located bifurcations of cycles, in branch order.
    pub bifurcations: Vec<CycleBifurcation>,
    /// Why the run ended.
    pub stop: StopReason,
}

impl OrbitBranch {
    /// The periods of the regular points.
    pub fn periods(&self) -> impl Iterator<Item = f64> + '_ {
        self.branch.points.iter().map(|p| p.solution.params()[0])
    }

    /// Whether each regular point's orbit is stable.
    pub fn stability(&self) -> impl Iterator<Item = bool> + '_ {
        self.floquet.iter().map(Floquet::is_stable)
    }
}

/// A run along a branch of periodic orbits, configured builder-style.
pub struct OrbitContinuation<'a, F> {
    problem: &'a AutoDiff<PeriodicOrbit<F>>,
    solver: SolverOptions,
    steps: PredictorCorrectorOptions,
    lambda_bounds: Option<(f64, f64)>,
    max_period: Option<f64>,
    period_doubling: bool,
    neimark_sacker: bool,
    quiet: bool,
}

impl<'a, F: VectorField> OrbitContinuation<'a, F> {
    /// A run on `problem` whose solves use `solver`. Defaults: Algorithm 1
    /// with its default options, no λ bounds, no period bound, folds,
    /// period doublings and Neimark–Sacker points located, progress on
    /// stderr.
    pub fn new(problem: &'a AutoDiff<PeriodicOrbit<F>>, solver: SolverOptions) -> Self {
        Self {
            problem,
            solver,
            steps: PredictorCorrectorOptions::default(),
            lambda_bounds: None,
            max_period: None,
            period_doubling: true,
            neimark_sacker: true,
            quiet: false,
        }
    }

    /// Algorithm 1's options (steps, steplengths, first direction).
    pub fn steps(mut self, steps: PredictorCorrectorOptions) -> Self {
        self.steps = steps;
        self
    }

    /// Ends the run where λ leaves [lo, hi].
    pub fn lambda_bounds(mut self, lo: f64, hi: f64) -> Self {
        self.lambda_bounds = Some((lo, hi));
        self
    }

    /// Ends the run where the period reaches `period` (the approach to a
    /// homoclinic orbit, where it grows without bound).
    pub fn max_period(mut self, period: f64) -> Self {
        self.max_period = Some(period);
        self
    }

    /// Whether period doublings are located (default true).
    pub fn period_doubling(mut self, on: bool) -> Self {
        self.period_doubling = on;
        self
    }

    /// Whether Neimark–Sacker points are located (default true).
    pub fn neimark_sacker(mut self, on: bool) -> Self {
        self.neimark_sacker = on;
        self
    }

    /// Silences the progress notes.
    pub fn quiet(mut self, on: bool) -> Self {
        self.quiet = on;
        self
    }

    /// Follows the branch from `start` (an orbit of the problem, or a
    /// guess that the run re-solves). The phase reference is `start`, then
    /// each accepted orbit in turn.
    pub fn run(&self, start: &Solution) -> Result<OrbitBranch, PeriodicError> {
        self.problem.inner().set_reference(start)?;
        let cache = FloquetCache::default();
        let run = self.configure(&cache);
        let stepper = run.start(start, Algorithm::PredictorCorrector(self.steps.clone()))?;
        self.follow(stepper, &cache)
    }

    /// Switches at the period doubling `at` (located on a branch of the
    /// same vector field, at period T) onto the branch of orbits of period
    /// 2T, and follows it with this run's options. This run's problem is
    /// the one of the doubled orbits: built from [`period_doubled`] of any
    /// orbit of that branch.
    ///
    /// On the doubled problem the orbit traversed twice is a branch too,
    /// and at the period doubling its multiplier (−1)² = 1 makes it a
    /// simple branch point whose other branch leaves along the flip
    /// eigenfunction (AUTO-07p's switch): the eigenvector of M for the
    /// multiplier −1 carried over two periods by the discrete variational
    /// flow. Continuation's branch switch takes the first step along it.
    pub fn switch_at_period_doubling(
        &self,
        at: &CycleBifurcation,
    ) -> Result<OrbitBranch, PeriodicError> {
        if at.kind != CycleBifurcationKind::PeriodDoubling {
            return Err(PeriodicError::InvalidOrbit(format!(
                "a switch onto the doubled branch needs a period doubling, not a {:?} point",
                at.kind
            )));
        }
        let doubled = self.problem.inner();
        let n = doubled.dim();
        // Not re-solved: the doubled problem is singular here.
        let base = traversed_twice(&at.point.solution)?;
        doubled.set_reference(&base)?;
        let flip = flip_eigenvector(&at.floquet, n)?;
        let null = flip_eigenfunction(self.problem, &base, &flip, &self.solver)?;
        let point = BranchPoint {
            kind: PointKind::Bifurcation,
            index: 0,
            lambda: base.lambda,
            sigma: 0.0,
            tau: 0.0,
            mesh_intervals: base.n_intervals(),
            solution: base,
            newton_iterations: 0,
            substeps: 0,
            monitors: Vec::new(),
            seconds: 0.0,
            diagnostics: Default::default(),
            null_direction: Some(null),
            event: None,
        };
        let cache = FloquetCache::default();
        let run = self.configure(&cache);
        let stepper = run.switch_branch(
            &point,
            Direction::Forward,
            Algorithm::PredictorCorrector(self.steps.clone()),
        )?;
        self.follow(stepper, &cache)
    }

    /// The continuation with the orbit monitors and this run's events.
    fn configure<'s>(&'s self, cache: &'s FloquetCache) -> Continuation<'s> {
        let multipliers = move |sol: &Solution| cache.get(self.problem, sol, &self.solver);
        let mut run = Continuation::new(self.problem, self.solver.clone())
            .quiet(self.quiet)
            .guard(LOG_PERIOD, MAX_LOG_PERIOD_CHANGE, |sol| {
                sol.params()[0].ln()
            })
            .monitor(PERIOD, |sol| sol.params()[0])
            .monitor(AMPLITUDE, amplitude)
            .monitor(PERIOD_DOUBLING_TEST, move |sol| {
                multipliers(sol).map_or(f64::NAN, |f| f.period_doubling_test())
            })
            .monitor(NEIMARK_SACKER_TEST, move |sol| {
                multipliers(sol).map_or(f64::NAN, |f| f.neimark_sacker_test())
            });
        if self.period_doubling {
            run = run.event(Event::monitor(PERIOD_DOUBLING_TEST, 0.0));
        }
        if self.neimark_sacker {
            run = run.event(Event::monitor(NEIMARK_SACKER_TEST, 0.0));
        }
        if let Some(period) = self.max_period {
            run = run.event(Event::monitor(PERIOD, period).and_stop());
        }
        if let Some((lo, hi)) = self.lambda_bounds {
            run = run.lambda_bounds(lo, hi);
        }
        run
    }

    /// Steps the run to its end, moving the phase reference to each
    /// accepted orbit, and classifies its special points.
    fn follow(
        &self,
        mut stepper: Stepper<'_, '_>,
        cache: &FloquetCache,
    ) -> Result<OrbitBranch, PeriodicError> {
        let orbits = self.problem.inner();
        if let Some(first) = stepper.branch().points.first() {
            orbits.set_reference(&first.solution)?;
        }
        while stepper.next().is_some() {
            if let Some(last) = stepper.branch().points.last() {
                orbits.set_reference(&last.solution)?;
            }
        }
        let result = stepper.finish();
        let floquet = result
            .branch
            .points
            .iter()
            .map(|p| cache.get(self.problem, &p.solution, &self.solver))
            .collect::<Result<Vec<_>, _>>()?;
        let mut bifurcations = Vec::new();
        for point in &result.branch.special {
            let kind = match (&point.kind, &point.event) {
                (PointKind::Fold, _) => CycleBifurcationKind::Fold,
                (PointKind::Monitor, Some(EventKind::Monitor { name, .. }))
                    if name == PERIOD_DOUBLING_TEST =>
                {
                    CycleBifurcationKind::PeriodDoubling
                }
                (PointKind::Monitor, Some(EventKind::Monitor { name, .. }))
                    if name == NEIMARK_SACKER_TEST =>
                {
                    CycleBifurcationKind::NeimarkSacker
                }
                _ => continue,
            };
            let at = cache.get(self.problem, &point.solution, &self.solver)?;
            let genuine = match kind {
                CycleBifurcationKind::Fold => true,
                CycleBifurcationKind::PeriodDoubling => at
                    .flip_multiplier()
                    .is_some_and(|m| (m + 1.0).abs() < CROSSING_TOLERANCE),
                CycleBifurcationKind::NeimarkSacker => at
                    .unit_pair()
                    .is_some_and(|m| (m.modulus() - 1.0).abs() < CROSSING_TOLERANCE),
            };
            if genuine {
                bifurcations.push(CycleBifurcation {
                    kind,
                    point: point.clone(),
                    floquet: at,
                });
            }
        }
        Ok(OrbitBranch {
            branch: result.branch,
            floquet,
            bifurcations,
            stop: result.stop,
        })
    }
}

/// `orbit` (a solution of a periodic-orbit problem) traversed twice, as a
/// guess of period 2T: the start of the doubled orbits' problem.
pub fn period_doubled(orbit: &Solution) -> Result<OrbitGuess, PeriodicError> {
    let twice = traversed_twice(orbit)?;
    let m = twice.dims().n;
    let x = twice
        .function
        .y
        .chunks_exact(m)
        .flat_map(|node| node[..m - 1].iter().copied())
        .collect();
    Ok(OrbitGuess {
        mesh: twice.function.mesh,
        x,
        period: twice.function.params[0],
    })
}

/// `orbit` traversed twice, as a solution of the doubled orbits' problem
/// with itself as the reference (z = 0): the mesh halved onto [0, 1/2]
/// and [1/2, 1], the s-derivatives doubled and quadrupled, the period 2T.
fn traversed_twice(orbit: &Solution) -> Result<Solution, PeriodicError> {
    let dims = orbit.dims();
    if dims.n < 2 || dims.n_params != 1 {
        return Err(PeriodicError::InvalidOrbit(format!(
            "not an orbit of a periodic-orbit problem (n = {}, n_p = {})",
            dims.n, dims.n_params
        )));
    }
    orbit
        .validate(dims)
        .map_err(|e| PeriodicError::InvalidOrbit(e.to_string()))?;
    let f = &orbit.function;
    let m = dims.n;
    let last = f.mesh.len() - 1;
    let nodes = 2 * last + 1;
    let mut function = PiecewisePolynomial {
        dims,
        mesh: Vec::with_capacity(nodes),
        y: Vec::with_capacity(nodes * m),
        yp: Vec::with_capacity(nodes * m),
        ypp: Vec::with_capacity(if f.ypp.is_empty() { 0 } else { nodes * m }),
        params: vec![2.0 * f.params[0]],
    };
    for turn in 0..2 {
        for k in usize::from(turn == 1)..=last {
            function.mesh.push((turn as f64 + f.mesh[k]) / 2.0);
            let node = k * m..(k + 1) * m;
            function.y.extend_from_slice(&f.y[node.clone()]);
            function
                .yp
                .extend(f.yp[node.clone()].iter().map(|v| 2.0 * v));
            if !f.ypp.is_empty() {
                function.ypp.extend(f.ypp[node].iter().map(|v| 4.0 * v));
            }
        }
    }
    // The accumulator is zero against the orbit itself.
    for k in 0..nodes {
        function.y[k * m + m - 1] = 0.0;
        function.yp[k * m + m - 1] = 0.0;
        if !function.ypp.is_empty() {
            function.ypp[k * m + m - 1] = 0.0;
        }
    }
    let interval_errors = [
        orbit.interval_errors.as_slice(),
        orbit.interval_errors.as_slice(),
    ]
    .concat();
    Ok(Solution {
        scheme: orbit.scheme,
        lambda: orbit.lambda,
        function,
        interval_errors,
        max_error: orbit.max_error,
        parameter_errors: Vec::new(),
        bc_residual: orbit.bc_residual,
        verified: None,
        newton_determinant: None,
        parameter_derivative: None,
        stats: Default::default(),
    })
}

/// The real eigenvector of the monodromy matrix for the multiplier
/// nearest −1, by two steps of shifted inverse iteration.
fn flip_eigenvector(floquet: &Floquet, n: usize) -> Result<Vec<f64>, PeriodicError> {
    let flip = floquet
        .flip_multiplier()
        .ok_or_else(|| PeriodicError::Floquet("no real multiplier near −1".into()))?;
    let m = &floquet.monodromy;
    if m.len() != n * n {
        return Err(PeriodicError::Floquet(format!(
            "a monodromy matrix of {} entries for n = {n}",
            m.len()
        )));
    }
    // The shift keeps the factorization regular when the multiplier is −1
    // to rounding.
    let shift = flip * (1.0 + 1e-10);
    let a = Mat::<f64>::from_fn(n, n, |i, j| m[j * n + i] - if i == j { shift } else { 0.0 });
    let lu = a.partial_piv_lu();
    let mut v = Mat::<f64>::from_fn(n, 1, |i, _| 1.0 / (1.0 + i as f64));
    for _ in 0..2 {
        v = lu.solve(&v);
        let norm = (0..n).map(|i| v[(i, 0)] * v[(i, 0)]).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(PeriodicError::Floquet(
                "inverse iteration for the flip eigenvector broke down".into(),
            ));
        }
        v *= faer::Scale(1.0 / norm);
    }
    Ok((0..n).map(|i| v[(i, 0)]).collect())
}

/// The flip eigenfunction on the doubled orbit `base`: `flip` at s = 0
/// carried node by node by the discrete transfer matrices −B_k⁻¹A_k, with
/// its derivative T f_x δ, as a unit tangent of the doubled problem (its
/// z, T and λ parts zero: the phase integral of a function that changes
/// sign after one period vanishes, and T and λ do not move at first order
/// along a pitchfork).
fn flip_eigenfunction<F: VectorField>(
    problem: &AutoDiff<PeriodicOrbit<F>>,
    base: &Solution,
    flip: &[f64],
    solver: &SolverOptions,
) -> Result<Tangent, PeriodicError> {
    let n = flip.len();
    let m = n + 1;
    let lin = bvp_core::linearize(problem, base, solver)?;
    let nodes = base.n_intervals() + 1;
    let mut y = vec![0.0; nodes * m];
    let mut yp = vec![0.0; nodes * m];
    let mut delta = Mat::<f64>::from_fn(n, 1, |i, _| flip[i]);
    let period = base.params()[0];
    let mut f = vec![0.0; n];
    let mut jac = vec![0.0; n * n];
    for k in 0..nodes {
        for i in 0..n {
            y[k * m + i] = delta[(i, 0)];
        }
        let x = &base.node(k)[..n];
        jacobian(problem.inner().field(), x, base.lambda, &mut f, &mut jac).map_err(|source| {
            PeriodicError::Field {
                x: x.to_vec(),
                lambda: base.lambda,
                source,
            }
        })?;
        for i in 0..n {
            yp[k * m + i] = period * (0..n).map(|j| jac[j * n + i] * delta[(j, 0)]).sum::<f64>();
        }
        if let Some(next) = transfer(&lin, k, n, &delta) {
            delta = next;
        }
    }
    let mut tangent = Tangent {
        function: PiecewisePolynomial {
            dims: base.dims(),
            mesh: base.mesh().to_vec(),
            y,
            yp,
            ypp: Vec::new(),
            params: vec![0.0],
        },
        tau: 0.0,
        determinant_sign: None,
    };
    let norm = tangent.norm()?;
    if !(norm.is_finite() && norm > 0.0) {
        return Err(PeriodicError::Floquet(format!(
            "the flip eigenfunction has norm {norm}"
        )));
    }
    tangent.scale(1.0 / norm);
    Ok(tangent)
}

/// max − min of x₁ over the nodes.
fn amplitude(sol: &Solution) -> f64 {
    let (lo, hi) = (0..=sol.n_intervals())
        .map(|k| sol.node(k)[0])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    hi - lo
}

/// The multipliers of the last few orbits, so that the two test monitors
/// and the branch's record share one computation per orbit.
#[derive(Default)]
struct FloquetCache {
    entries: RefCell<Vec<(u64, Floquet)>>,
}

/// Entries kept: a step's point and the event location's iterates.
const CACHED: usize = 8;

impl FloquetCache {
    fn get<F: VectorField>(
        &self,
        problem: &AutoDiff<PeriodicOrbit<F>>,
        orbit: &Solution,
        solver: &SolverOptions,
    ) -> Result<Floquet, PeriodicError> {
        let key = fingerprint(orbit);
        if let Some((_, f)) = self.entries.borrow().iter().find(|(k, _)| *k == key) {
            return Ok(f.clone());
        }
        let f = floquet(problem, orbit, solver)?;
        let mut entries = self.entries.borrow_mut();
        entries.insert(0, (key, f.clone()));
        entries.truncate(CACHED);
        Ok(f)
    }
}

/// FNV-1a over λ, the mesh, the nodal values and the parameters.
fn fingerprint(sol: &Solution) -> u64 {
    let f = &sol.function;
    std::iter::once(sol.lambda)
        .chain(f.mesh.iter().copied())
        .chain(f.y.iter().copied())
        .chain(f.params.iter().copied())
        .fold(0xcbf2_9ce4_8422_2325, |h, v| {
            (h ^ v.to_bits()).wrapping_mul(0x0000_0100_0000_01b3)
        })
}
