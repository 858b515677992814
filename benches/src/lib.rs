//! Shared definitions of the benchmark harness: the standard problem set
//! with its fixed initial meshes and guesses, the reference errors, the
//! seeded linear system of the scaling study, and a best-of-k timer.
//!
//! Everything here is mirrored by `benches/scipy/standard_set.py`; a change
//! to a case (interval, λ, initial mesh, guess, error measure) must be made
//! in both places.

pub mod scaling;

use std::error::Error;
use std::fmt;
use std::time::Instant;

use bvp_core::{
    solve, uniform_mesh, AdFunctions, AutoDiff, InitialGuess, Scheme, Solution, SolveError,
    SolverOptions,
};
use bvp_testset::{
    BoundaryLayer, Bratu, Cubic, Eigenvalue, LinearSystem, Periodic, Troesch, TROESCH_SLOPE_MU5,
};
use serde::{Deserialize, Serialize};

/// Tolerances of the standard set.
pub const TOLERANCES: [f64; 2] = [1e-6, 1e-8];

/// Seed of the random linear systems (standard set and scaling study).
pub const LINEAR_SEED: u64 = 20_240_917;

/// The problems of the standard set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Case {
    /// Bratu, λ = 1, lower branch; error: max nodal |u − u*|.
    Bratu,
    /// Troesch, μ = 5; error: |y'(0) − published|.
    Troesch,
    /// Boundary layer ε = 1e-3; error: max nodal |y − y*|.
    Layer3,
    /// Boundary layer ε = 1e-4; error: max nodal |y − y*|.
    Layer4,
    /// First eigenpair of y'' + p y = 0; error: |p − π²|.
    Eigenvalue,
    /// Periodic Duffing-type oscillator; error: max nodal |y − sin s|.
    Periodic,
    /// y'' = 2y³; error: max nodal |y − 1/(1+s)|.
    Cubic,
    /// Random linear system of dimension 8 (seed [`LINEAR_SEED`]); error:
    /// max nodal max-component |y − y*|.
    Linear8,
}

impl Case {
    /// All cases in table order.
    pub const ALL: [Case; 8] = [
        Case::Bratu,
        Case::Troesch,
        Case::Layer3,
        Case::Layer4,
        Case::Eigenvalue,
        Case::Periodic,
        Case::Cubic,
        Case::Linear8,
    ];

    /// Name used in tables and in the scipy JSON.
    pub fn name(self) -> &'static str {
        match self {
            Case::Bratu => "bratu",
            Case::Troesch => "troesch",
            Case::Layer3 => "layer-1e-3",
            Case::Layer4 => "layer-1e-4",
            Case::Eigenvalue => "eigenvalue",
            Case::Periodic => "periodic",
            Case::Cubic => "cubic",
            Case::Linear8 => "linear-8",
        }
    }

    /// Continuation parameter λ passed to the solver.
    pub fn lambda(self) -> f64 {
        match self {
            Case::Bratu => 1.0,
            Case::Troesch => 5.0,
            Case::Layer3 => 1e-3,
            Case::Layer4 => 1e-4,
            _ => 0.0,
        }
    }

    /// Number of intervals of the uniform initial mesh.
    pub fn initial_intervals(self) -> usize {
        match self {
            Case::Periodic => 20,
            _ => 10,
        }
    }

    /// The fixed initial guess y(s) (documented in the README).
    pub fn guess(self, s: f64, y: &mut [f64]) {
        match self {
            Case::Bratu | Case::Periodic | Case::Linear8 => y.iter_mut().for_each(|v| *v = 0.0),
            Case::Troesch | Case::Layer3 | Case::Layer4 => {
                y[0] = s;
                y[1] = 1.0;
            }
            Case::Eigenvalue => {
                y[0] = s * (1.0 - s);
                y[1] = 1.0 - 2.0 * s;
            }
            Case::Cubic => {
                y[0] = 1.0 - 0.5 * s;
                y[1] = -0.5;
            }
        }
    }

    /// Initial guess of the unknown parameters.
    pub fn guess_params(self) -> Vec<f64> {
        match self {
            Case::Eigenvalue => vec![8.0],
            _ => vec![],
        }
    }

    /// Solves the case with a fresh solver.
    pub fn solve(self, scheme: Scheme, rtol: f64) -> Result<Solution, SolveError> {
        let opts = SolverOptions::with_tolerance(scheme, rtol);
        match self {
            Case::Bratu => self.run(&Bratu, &opts),
            Case::Troesch => self.run(&Troesch, &opts),
            Case::Layer3 | Case::Layer4 => self.run(&BoundaryLayer, &opts),
            Case::Eigenvalue => self.run(&Eigenvalue, &opts),
            Case::Periodic => self.run(&Periodic, &opts),
            Case::Cubic => self.run(&Cubic, &opts),
            Case::Linear8 => self.run(&linear_system(8, LINEAR_SEED), &opts),
        }
    }

    fn run<P: AdFunctions + Clone>(
        self,
        problem: &P,
        opts: &SolverOptions,
    ) -> Result<Solution, SolveError> {
        let (a, b) = problem.interval();
        let p = AutoDiff::new(problem.clone());
        let guess = |s: f64, y: &mut [f64]| self.guess(s, y);
        solve(
            &p,
            self.lambda(),
            InitialGuess::Function {
                mesh: uniform_mesh(a, b, self.initial_intervals()),
                y: &guess,
                params: self.guess_params(),
            },
            opts,
        )
    }

    /// The true error of a solution against the exact or published
    /// reference (see the variant docs).
    pub fn error(self, sol: &Solution) -> f64 {
        let nodal = |exact: &dyn Fn(f64) -> f64| {
            sol.function
                .mesh
                .iter()
                .enumerate()
                .map(|(k, s)| (sol.node(k)[0] - exact(*s)).abs())
                .fold(0.0, f64::max)
        };
        match self {
            Case::Bratu => nodal(&|s| Bratu::exact(1.0, true, s)[0]),
            Case::Troesch => (sol.node(0)[1] - TROESCH_SLOPE_MU5).abs(),
            Case::Layer3 | Case::Layer4 => {
                let eps = self.lambda();
                nodal(&|s| BoundaryLayer::exact(eps, s))
            }
            Case::Eigenvalue => sol
                .function
                .params
                .first()
                .map_or(f64::NAN, |p| (p - std::f64::consts::PI.powi(2)).abs()),
            Case::Periodic => nodal(&f64::sin),
            Case::Cubic => nodal(&|s| Cubic::exact(s)[0]),
            Case::Linear8 => {
                let sys = linear_system(8, LINEAR_SEED);
                sol.function
                    .mesh
                    .iter()
                    .enumerate()
                    .flat_map(|(k, s)| {
                        let sys = &sys;
                        sol.node(k)
                            .iter()
                            .enumerate()
                            .map(move |(i, v)| (v - sys.exact(i, *s)).abs())
                    })
                    .fold(0.0, f64::max)
            }
        }
    }
}

/// SplitMix64, reproduced bit for bit by the Python side.
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), 53 bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [−1, 1).
    pub fn symmetric(&mut self) -> f64 {
        2.0 * self.uniform() - 1.0
    }
}

/// The seeded, well-conditioned linear system of dimension n: A entries in
/// [−1, 1), B_a = I + 0.05·U, B_b = 0.05·U (U entries in [−1, 1)), exact
/// solution y_i = c_i + d_i sin(ω_i s) with c_i, d_i in [−1, 1), ω_i in
/// [1, 5). Drawn in that order (A, B_a, B_b, c, d, ω), row-major.
pub fn linear_system(n: usize, seed: u64) -> LinearSystem {
    let mut rng = SplitMix64::new(seed);
    let a: Vec<f64> = (0..n * n).map(|_| rng.symmetric()).collect();
    let ba: Vec<f64> = (0..n * n)
        .map(|k| {
            let identity = if k / n == k % n { 1.0 } else { 0.0 };
            identity + 0.05 * rng.symmetric()
        })
        .collect();
    let bb: Vec<f64> = (0..n * n).map(|_| 0.05 * rng.symmetric()).collect();
    let c: Vec<f64> = (0..n).map(|_| rng.symmetric()).collect();
    let d: Vec<f64> = (0..n).map(|_| rng.symmetric()).collect();
    let omega: Vec<f64> = (0..n).map(|_| 1.0 + 4.0 * rng.uniform()).collect();
    LinearSystem {
        n,
        a,
        ba,
        bb,
        c,
        d,
        omega,
    }
}

/// Short label of a scheme.
pub fn scheme_name(scheme: Scheme) -> &'static str {
    match scheme {
        Scheme::Order4 => "order4",
        Scheme::Order6 => "order6",
    }
}

/// Best wall time of repeated calls, seconds, with the repetition count:
/// one untimed warm-up call, then k = clamp(⌈budget / t₁⌉, min_reps,
/// max_reps) timed calls, t₁ the warm-up time.
pub fn best_of<T, E>(
    budget: f64,
    min_reps: usize,
    max_reps: usize,
    mut f: impl FnMut() -> Result<T, E>,
) -> Result<(f64, usize, T), E> {
    let start = Instant::now();
    let mut last = f()?;
    let first = start.elapsed().as_secs_f64();
    let reps = ((budget / first.max(1e-9)).ceil() as usize).clamp(min_reps, max_reps);
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let start = Instant::now();
        last = f()?;
        best = best.min(start.elapsed().as_secs_f64());
    }
    Ok((best, reps, last))
}

/// One mesh of a solve: (intervals, Newton iterations, scaled global error
/// estimate (None: not verified), scaled max local residual indicator,
/// accepted).
pub type MeshRow = (usize, usize, Option<f64>, Option<f64>, bool);

/// One row of our side of the comparison.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RustRow {
    /// Case name.
    pub problem: String,
    /// "order4" or "order6".
    pub scheme: String,
    /// rtol.
    pub tol: f64,
    /// Mesh nodes N + 1 of the returned solution.
    pub nodes: usize,
    /// True error against the reference.
    pub error: f64,
    /// Best wall time, seconds.
    pub time: f64,
    /// Timed repetitions.
    pub reps: usize,
    /// Newton iterations over all meshes.
    pub newton_iterations: usize,
    /// Jacobian evaluations.
    pub jacobians: usize,
    /// Meshes tried.
    pub meshes: usize,
    /// Mesh sizes (intervals) tried, in order.
    pub mesh_history: Vec<usize>,
    /// Per mesh: (intervals, Newton iterations, scaled global error
    /// estimate (None: not verified), scaled max local residual indicator,
    /// accepted).
    pub mesh_records: Vec<MeshRow>,
    /// The solver's own scaled global error estimate of the result.
    pub estimate: f64,
}

/// One row of the scipy JSON written by `benches/scipy/standard_set.py`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ScipyRow {
    /// Case name.
    pub problem: String,
    /// solve_bvp tol.
    pub tol: f64,
    /// len(sol.x).
    pub nodes: usize,
    /// True error against the reference.
    pub error: f64,
    /// Best wall time, seconds.
    pub time: f64,
    /// Timed repetitions.
    pub reps: usize,
    /// sol.status (0 = converged).
    pub status: i64,
    /// sol.niter (mesh refinements).
    pub niter: usize,
}

/// The scipy JSON file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ScipyReport {
    /// numpy, scipy and Python versions, BLAS kernel from threadpoolctl.
    pub environment: serde_json::Value,
    /// One row per case and tolerance.
    pub rows: Vec<ScipyRow>,
}

/// A plain error message for the drivers.
#[derive(Debug)]
pub struct Message(pub String);

impl fmt::Display for Message {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl Error for Message {}

/// Peak resident set size of this process, bytes (Linux `VmHWM`), if known.
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Least-squares slope of log y against log x.
pub fn loglog_slope(points: &[(f64, f64)]) -> f64 {
    let logs: Vec<(f64, f64)> = points.iter().map(|(x, y)| (x.ln(), y.ln())).collect();
    let m = logs.len() as f64;
    let mx = logs.iter().map(|p| p.0).sum::<f64>() / m;
    let my = logs.iter().map(|p| p.1).sum::<f64>() / m;
    let sxy: f64 = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_reference_values() {
        // First outputs of SplitMix64 with seed 0 (Vigna's reference code).
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn slope_of_a_power_law() {
        let pts: Vec<(f64, f64)> = [1.0, 10.0, 100.0]
            .iter()
            .map(|x| (*x, 3.0 * x * x))
            .collect();
        assert!((loglog_slope(&pts) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn linear_system_is_well_formed() {
        let sys = linear_system(4, LINEAR_SEED);
        assert_eq!(sys.a.len(), 16);
        assert!(sys.a.iter().all(|v| v.abs() <= 1.0));
        assert!((sys.ba[0] - 1.0).abs() <= 0.05);
        assert!(sys.omega.iter().all(|w| (1.0..5.0).contains(w)));
    }
}
