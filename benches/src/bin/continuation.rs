//! Our side of the continuation benchmark against AUTO-07p, and a
//! measurement of the defaults.
//!
//! Runs Algorithm 1 (`continuation`, pseudo-arclength predictor-corrector)
//! on the three problems of `benches/auto/problems.py` and prints them
//! beside AUTO's stored results (`benches/auto/results/<problem>.json`,
//! variants `native_O2` and `native`):
//!
//! 1. Bratu u'' + λ eᵘ = 0, u(0) = u(1) = 0, from λ = 0 round the fold to
//!    u(1/2) = max u = 5 (a stopping monitor event);
//! 2. the catenary u'' = (L² + u'²)/u, u(±1) = 1, from the shallow
//!    catenary at L = 0.3 through the fold to u(0) = min u = 0.3 on the deep
//!    branch;
//! 3. the `tim`-type system: NDIM/2 uncoupled Bratu pairs with
//!    λ(1 + ε_i), 10 steps from λ = 0 at the fixed steplength 0.01 on a
//!    fixed uniform mesh, NDIM ∈ {10, 20, 40} × NTST ∈ {100, 200, 400}.
//!
//! For 1 and 2 it measures a grid of settings (scheme, error control,
//! tolerance, σ_max): fold error, wall time (best of `--reps`), steps,
//! Newton iterations and the largest mesh along the branch against the mesh
//! a direct `bvp_core::solve` needs at the same λ and tolerance. It writes
//! `benches/results/continuation.json` and `benches/results/continuation.md`.
//!
//! ```text
//! cargo run --profile quick -p contbvp-benches --bin continuation [-- --only bratu,catenary,tim --reps 3 --max-seconds 10 --tim-threading sequential[,auto] --tim-polish true[,false] --tim-corrections 5[,0] --tim-max-ndim 40 --tim-max-ntst 400 --no-grid --scheme 4|6 --auto-dir DIR --out-dir DIR]
//! ```
//!
//! A cell whose first run takes longer than `--max-seconds` is not
//! repeated (its one time is reported). `--scheme` keeps the fold grid's
//! cells of one scheme. `--no-grid` runs only the default
//! row of problems 1 and 2 and the order-4 row that was the default before
//! commit 9dd181d; instructions of one run can be counted with
//! `RAYON_NUM_THREADS=1 valgrind --tool=callgrind --toggle-collect='*fold_once*'`
//! and `--reps 1 --no-grid --scheme 6 --only bratu` (AUTO's `native_O2` count is
//! in its JSON). One thread, because valgrind slows every pass enough for
//! `Threading::Auto` to move it onto the pool, whose threads the toggle does
//! not count.

use std::error::Error;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use bvp_core::{
    solve, uniform_mesh, work_totals, AdFunctions, AutoDiff, BvpProblem, Dims, ErrorControl,
    Evaluated, InitialGuess, Scalar, Scheme, Solution, SolverOptions, Threading, WorkTotals,
};
use bvp_testset::{Bratu, Catenary};
use contbvp_benches::{scheme_name, Message};
use continuation::{
    Algorithm, Branch, Continuation, ContinuationResult, Event, PredictorCorrectorOptions,
    StopReason,
};
use serde::Serialize;
use serde_json::Value;

/// Bratu's fold λ_c, as `benches/auto/problems.py` computes it (mpmath).
const BRATU_FOLD: f64 = 3.513_830_719_125_161;
/// The catenary's fold L*, same source.
const CATENARY_FOLD: f64 = 0.662_743_419_349_181_6;
/// Steps allowed to the fold problems: enough that every run ends at its
/// event.
const FOLD_MAX_STEPS: usize = 500;
/// AUTO's NCOL in every problem of `problems.py`.
const AUTO_NCOL: usize = 4;
/// The tim runs: AUTO's DS = DSMIN, IADS = 0, and NMX − 1 steps.
const TIM_STEP: f64 = 0.01;
const TIM_STEPS: usize = 10;
const TIM_NDIMS: [usize; 3] = [10, 20, 40];
const TIM_NTSTS: [usize; 3] = [100, 200, 400];

// ---------------------------------------------------------------------------
// Command line
// ---------------------------------------------------------------------------

struct Args {
    only: Vec<String>,
    reps: usize,
    max_seconds: f64,
    tim_threading: Vec<Threading>,
    tim_polish: Vec<bool>,
    /// K of Algorithm 1 for the tim cells (0: the polish corrects alone).
    tim_corrections: Vec<usize>,
    tim_max_ndim: usize,
    tim_max_ntst: usize,
    grid: bool,
    scheme: Option<Scheme>,
    auto_dir: PathBuf,
    out_dir: PathBuf,
}

fn parse_args() -> Result<Args, Message> {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut args = Args {
        only: vec!["bratu".into(), "catenary".into(), "tim".into()],
        reps: 3,
        max_seconds: 10.0,
        tim_threading: vec![Threading::Sequential],
        tim_polish: vec![true],
        tim_corrections: vec![PredictorCorrectorOptions::default().max_corrections],
        tim_max_ndim: 40,
        tim_max_ntst: 400,
        grid: true,
        scheme: None,
        auto_dir: manifest.join("auto/results"),
        out_dir: manifest.join("results"),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        if flag == "--no-grid" {
            args.grid = false;
            continue;
        }
        let value = it
            .next()
            .ok_or_else(|| Message(format!("{flag} needs a value")))?;
        let bad = |e: &dyn std::fmt::Display| Message(format!("{flag} {value}: {e}"));
        match flag.as_str() {
            "--only" => {
                args.only = value.split(',').map(|s| s.trim().to_string()).collect();
                if let Some(w) = args
                    .only
                    .iter()
                    .find(|w| !["bratu", "catenary", "tim"].contains(&w.as_str()))
                {
                    return Err(bad(&format!("unknown problem {w}")));
                }
            }
            "--reps" => args.reps = value.parse::<usize>().map_err(|e| bad(&e))?.max(1),
            "--max-seconds" => args.max_seconds = value.parse().map_err(|e| bad(&e))?,
            "--tim-threading" => {
                args.tim_threading = value
                    .split(',')
                    .map(|w| match w.trim() {
                        "sequential" => Ok(Threading::Sequential),
                        "auto" => Ok(Threading::Auto),
                        "parallel" => Ok(Threading::Parallel),
                        _ => Err(bad(&"expected sequential, auto or parallel")),
                    })
                    .collect::<Result<_, _>>()?;
            }
            "--tim-polish" => {
                args.tim_polish = value
                    .split(',')
                    .map(|w| w.trim().parse::<bool>().map_err(|e| bad(&e)))
                    .collect::<Result<_, _>>()?;
            }
            "--tim-corrections" => {
                args.tim_corrections = value
                    .split(',')
                    .map(|w| w.trim().parse::<usize>().map_err(|e| bad(&e)))
                    .collect::<Result<_, _>>()?;
            }
            "--tim-max-ndim" => args.tim_max_ndim = value.parse().map_err(|e| bad(&e))?,
            "--tim-max-ntst" => args.tim_max_ntst = value.parse().map_err(|e| bad(&e))?,
            "--scheme" => {
                args.scheme = Some(match value.as_str() {
                    "4" => Scheme::Order4,
                    "6" => Scheme::Order6,
                    _ => return Err(bad(&"expected 4 or 6")),
                })
            }
            "--auto-dir" => args.auto_dir = PathBuf::from(value),
            "--out-dir" => args.out_dir = PathBuf::from(value),
            _ => return Err(Message(format!("unknown flag {flag}"))),
        }
    }
    Ok(args)
}

// ---------------------------------------------------------------------------
// AUTO's stored results
// ---------------------------------------------------------------------------

/// One variant of an AUTO run, as `run_auto.py` stored it.
#[derive(Clone, Debug, Serialize)]
struct AutoVariant {
    /// Best wall time of its runs, s.
    wall_seconds_best: Option<f64>,
    /// Continuation steps (points after the first, the end point included).
    steps: Option<u64>,
    /// Corrector iterations in fort.9, those of the fold location included.
    newton_iterations: Option<u64>,
    /// PAR at the LP label (11 significant digits).
    fold_par: Option<f64>,
    /// |fold_par − exact|.
    fold_error: Option<f64>,
    /// PAR at the last point.
    end_par: Option<f64>,
    /// Max nodal error of the last solution against the exact one at
    /// end_par.
    end_nodal_error: Option<f64>,
    /// NTST·NCOL + 1.
    end_mesh_points: Option<u64>,
    /// valgrind instruction count (native_O2 only).
    instructions: Option<u64>,
}

/// AUTO's side of one problem.
#[derive(Clone, Debug, Serialize)]
struct AutoRef {
    file: String,
    ntst: Option<u64>,
    ds: Option<f64>,
    dsmax: Option<f64>,
    fold_exact: Option<f64>,
    loadavg_before: Option<Value>,
    native_o2: Option<AutoVariant>,
    native: Option<AutoVariant>,
}

fn read_auto(dir: &Path, name: &str) -> Option<AutoRef> {
    let path = dir.join(format!("{name}.json"));
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("AUTO: no {} ({e})", path.display());
            return None;
        }
    };
    let v: Value = match serde_json::from_str(&text) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("AUTO: {} is not JSON ({e})", path.display());
            return None;
        }
    };
    let variant = |key: &str| {
        let x = v.get("variants")?.get(key)?;
        let f = |k: &str| x.get(k).and_then(Value::as_f64);
        let u = |k: &str| x.get(k).and_then(Value::as_u64);
        Some(AutoVariant {
            wall_seconds_best: f("wall_seconds_best"),
            steps: u("steps"),
            newton_iterations: u("newton_iterations_fort9_rows"),
            fold_par: f("fold_par"),
            fold_error: f("fold_error"),
            end_par: f("end_par"),
            end_nodal_error: f("end_nodal_error"),
            end_mesh_points: u("end_mesh_points"),
            instructions: u("callgrind_instructions"),
        })
    };
    let setting = |k: &str| v.get("settings").and_then(|s| s.get(k)).cloned();
    Some(AutoRef {
        file: path.display().to_string(),
        ntst: setting("ntst").and_then(|x| x.as_u64()),
        ds: setting("ds").and_then(|x| x.as_f64()),
        dsmax: setting("dsmax").and_then(|x| x.as_f64()),
        fold_exact: v
            .get("reference")
            .and_then(|r| r.get("fold_lambda_exact"))
            .and_then(Value::as_f64),
        loadavg_before: v.get("loadavg_before").cloned(),
        native_o2: variant("native_O2"),
        native: variant("native"),
    })
}

// ---------------------------------------------------------------------------
// The fold problems
// ---------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FoldCase {
    Bratu,
    Catenary,
}

impl FoldCase {
    fn name(self) -> &'static str {
        match self {
            FoldCase::Bratu => "bratu",
            FoldCase::Catenary => "catenary",
        }
    }

    fn fold_exact(self) -> f64 {
        match self {
            FoldCase::Bratu => BRATU_FOLD,
            FoldCase::Catenary => CATENARY_FOLD,
        }
    }

    fn start_lambda(self) -> f64 {
        match self {
            FoldCase::Bratu => 0.0,
            FoldCase::Catenary => 0.3,
        }
    }

    /// The start's guess: u = 0 for Bratu (exact at λ = 0), the exact
    /// shallow catenary u = c cosh(Ls/c), c cosh(L/c) = 1, at L = 0.3.
    fn start_guess(self, s: f64, y: &mut [f64]) {
        match self {
            FoldCase::Bratu => y.fill(0.0),
            FoldCase::Catenary => {
                let l = self.start_lambda();
                let c = Catenary::shallow_sag(l);
                y[0] = c * (l * s / c).cosh();
                y[1] = l * (l * s / c).sinh();
            }
        }
    }

    /// The monitor the run stops on: u(1/2) = max u (Bratu), u(0) = min u
    /// (catenary), both by symmetry.
    fn monitor(self) -> (&'static str, f64) {
        match self {
            FoldCase::Bratu => ("u(1/2)", 0.5),
            FoldCase::Catenary => ("u(0)", 0.0),
        }
    }

    /// The monitor value that ends the run: AUTO's A1 = 5 (max u) and
    /// A0 = 0.3 (min u).
    fn stop_value(self) -> f64 {
        match self {
            FoldCase::Bratu => 5.0,
            FoldCase::Catenary => 0.3,
        }
    }

    /// λ where the monitor reaches the stop value, exactly: Bratu
    /// u(1/2) = 2 ln cosh(θ/4) = 5, the catenary c = 0.3 with
    /// L = c acosh(1/c).
    fn end_lambda_exact(self) -> f64 {
        match self {
            FoldCase::Bratu => {
                let theta = 4.0 * (self.stop_value() / 2.0).exp().acosh();
                Bratu::lambda_of_theta(theta)
            }
            FoldCase::Catenary => {
                let c = self.stop_value();
                c * (1.0 / c).acosh()
            }
        }
    }

    /// Exact u at λ on the branch of `sol`: Bratu's lower or upper branch
    /// by u(1/2) against its value at the fold, 2 ln cosh(θ_c/4); the
    /// shallow or deep catenary by u(0) = c against the fold's
    /// c* = 1/cosh z*.
    fn exact(self, lambda: f64, sol: &Solution) -> Box<dyn Fn(f64) -> f64> {
        match self {
            FoldCase::Bratu => {
                let fold_max = 2.0 * (Bratu::theta_fold() / 4.0).cosh().ln();
                let lower = sol.eval(0.5)[0] <= fold_max;
                let theta = Bratu::theta(lambda, lower);
                Box::new(move |x| {
                    let arg = (x - 0.5) * theta / 2.0;
                    -2.0 * (arg.cosh() / (theta / 4.0).cosh()).ln()
                })
            }
            FoldCase::Catenary => {
                let deep = sol.eval(0.0)[0] < 1.0 / Catenary::z_fold().cosh();
                let c = if deep {
                    lambda / deep_catenary_z(lambda)
                } else {
                    Catenary::shallow_sag(lambda)
                };
                Box::new(move |s| c * (lambda * s / c).cosh())
            }
        }
    }

    /// Max nodal |u − u*| of `sol` against the exact solution of its branch.
    fn nodal_error(self, sol: &Solution) -> f64 {
        let exact = self.exact(sol.lambda, sol);
        sol.function
            .mesh
            .iter()
            .enumerate()
            .map(|(k, s)| (sol.node(k)[0] - exact(*s)).abs())
            .fold(0.0, f64::max)
    }
}

/// z > z* with z / cosh z = L (the deep catenary, c = L/z), by bisection:
/// z/cosh z decreases on (z*, ∞).
fn deep_catenary_z(lambda: f64) -> f64 {
    let (mut lo, mut hi) = (Catenary::z_fold(), 40.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid / mid.cosh() > lambda {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Tolerance of a grid cell. `Default` is `SolverOptions::default()` with
/// the cell's scheme: rtol 1e-6, atol 1e-9, bc_tol 1e-9, which is exactly
/// (bit for bit) `SolverOptions::with_tolerance(scheme, 1e-6)`, so the
/// grid's "1e-6" level is run once.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Tolerance {
    Default,
    Rtol(f64),
}

impl Tolerance {
    fn label(self) -> String {
        match self {
            Tolerance::Default => "default (1e-6)".into(),
            Tolerance::Rtol(t) => format!("{t:.0e}"),
        }
    }
}

/// One cell of the grid.
#[derive(Clone, Copy, Debug)]
struct Setting {
    scheme: Scheme,
    control: ErrorControl,
    tolerance: Tolerance,
    max_step: f64,
}

impl Setting {
    /// The fully default run: `SolverOptions::default()`,
    /// `PredictorCorrectorOptions::default()` but for `max_steps`.
    /// (Whatever the library's defaults are at build time: the default
    /// scheme became order 6 in commit 9dd181d, during this benchmark.)
    fn default_run() -> Setting {
        let d = SolverOptions::default();
        Setting {
            scheme: d.scheme,
            control: d.error_control,
            tolerance: Tolerance::Default,
            max_step: PredictorCorrectorOptions::default().max_step,
        }
    }

    fn is_default(&self) -> bool {
        let d = Setting::default_run();
        self.scheme == d.scheme
            && self.control == d.control
            && self.tolerance == d.tolerance
            && self.max_step == d.max_step
    }

    /// The default run as it was up to commit 9dd181d: order 4.
    fn is_order4_default(&self) -> bool {
        self.scheme == Scheme::Order4
            && self.control == ErrorControl::GlobalError
            && self.tolerance == Tolerance::Default
            && self.max_step == PredictorCorrectorOptions::default().max_step
    }

    fn solver_options(&self) -> SolverOptions {
        let base = match self.tolerance {
            Tolerance::Default => SolverOptions::default(),
            Tolerance::Rtol(t) => SolverOptions::with_tolerance(self.scheme, t),
        };
        SolverOptions {
            scheme: self.scheme,
            error_control: self.control,
            ..base
        }
    }

    fn pc_options(&self) -> PredictorCorrectorOptions {
        PredictorCorrectorOptions {
            max_steps: FOLD_MAX_STEPS,
            max_step: self.max_step,
            ..PredictorCorrectorOptions::default()
        }
    }
}

fn control_name(c: ErrorControl) -> &'static str {
    match c {
        ErrorControl::GlobalError => "global",
        ErrorControl::Residual => "residual",
        ErrorControl::Unmeasured => "unmeasured",
    }
}

fn grid(full: bool) -> Vec<Setting> {
    if !full {
        let order4 = Setting {
            scheme: Scheme::Order4,
            control: ErrorControl::GlobalError,
            tolerance: Tolerance::Default,
            max_step: PredictorCorrectorOptions::default().max_step,
        };
        let mut cells = vec![Setting::default_run()];
        if !cells[0].is_order4_default() {
            cells.push(order4);
        }
        return cells;
    }
    let mut cells = Vec::new();
    for scheme in [Scheme::Order4, Scheme::Order6] {
        for control in [ErrorControl::GlobalError, ErrorControl::Residual] {
            for tolerance in [Tolerance::Default, Tolerance::Rtol(1e-8)] {
                for max_step in [0.5, 2.0, 8.0] {
                    cells.push(Setting {
                        scheme,
                        control,
                        tolerance,
                        max_step,
                    });
                }
            }
        }
    }
    cells
}

/// A direct solve at a branch point's λ against the point's own mesh.
#[derive(Clone, Debug, Serialize)]
struct MeshPair {
    index: usize,
    lambda: f64,
    branch_intervals: usize,
    direct_intervals: Option<usize>,
}

/// The meshes along the branch against direct solves.
#[derive(Clone, Debug, Default, Serialize)]
struct MeshStudy {
    /// Every regular point: its mesh and a direct solve's at its λ.
    pairs: Vec<MeshPair>,
    /// Largest branch mesh and the direct solve's at that point.
    max_branch: usize,
    max_branch_lambda: f64,
    max_branch_direct: Option<usize>,
    /// The middle regular point of the branch (index len/2).
    mid_lambda: f64,
    mid_branch: usize,
    mid_direct: Option<usize>,
    /// Largest ratio branch/direct over the branch, and where.
    max_ratio: f64,
    max_ratio_lambda: f64,
    median_ratio: f64,
    /// Direct solves that failed, or converged to another solution.
    direct_failures: usize,
    /// Wall time of all direct solves, s, and their number.
    direct_seconds: f64,
    direct_solves: usize,
    /// Largest true nodal error of a direct solve, and of a branch point,
    /// over the branch's regular points.
    direct_max_error: f64,
    branch_max_error: f64,
}

/// Solves every regular point's λ directly, with `options`, from the point's
/// own solution sampled on a uniform 10-interval mesh, so that the solver
/// picks its own mesh; measures the true errors of both.
fn mesh_study<P: BvpProblem>(
    case: FoldCase,
    problem: &P,
    branch: &Branch,
    options: &SolverOptions,
) -> MeshStudy {
    let (a, b) = problem.interval();
    let mut study = MeshStudy::default();
    for (k, p) in branch.points.iter().enumerate() {
        let sol = &p.solution;
        study.branch_max_error = study.branch_max_error.max(case.nodal_error(sol));
        let guess = |s: f64, y: &mut [f64]| sol.eval_into(s, y);
        let t0 = Instant::now();
        let direct = solve(
            problem,
            p.lambda,
            InitialGuess::Function {
                mesh: uniform_mesh(a, b, 10),
                y: &guess,
                params: sol.function.params.clone(),
            },
            options,
        );
        study.direct_seconds += t0.elapsed().as_secs_f64();
        study.direct_solves += 1;
        // The same solution: nodal values within 1e-4 of the scale.
        let direct = direct.ok().filter(|d| {
            let scale = sol.function.y.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            d.function.mesh.iter().enumerate().all(|(j, s)| {
                let here = sol.eval(*s);
                d.node(j)
                    .iter()
                    .zip(&here)
                    .all(|(x, y)| (x - y).abs() <= 1e-4 * scale)
            })
        });
        match &direct {
            Some(d) => study.direct_max_error = study.direct_max_error.max(case.nodal_error(d)),
            None => study.direct_failures += 1,
        }
        study.pairs.push(MeshPair {
            index: k,
            lambda: p.lambda,
            branch_intervals: p.mesh_intervals,
            direct_intervals: direct.map(|d| d.n_intervals()),
        });
    }
    if let Some(m) = study.pairs.iter().max_by_key(|m| m.branch_intervals) {
        study.max_branch = m.branch_intervals;
        study.max_branch_lambda = m.lambda;
        study.max_branch_direct = m.direct_intervals;
    }
    if let Some(m) = study.pairs.get(study.pairs.len() / 2) {
        study.mid_lambda = m.lambda;
        study.mid_branch = m.branch_intervals;
        study.mid_direct = m.direct_intervals;
    }
    let mut ratios: Vec<(f64, f64)> = study
        .pairs
        .iter()
        .filter_map(|m| {
            m.direct_intervals
                .map(|d| (m.branch_intervals as f64 / d.max(1) as f64, m.lambda))
        })
        .collect();
    if let Some(&(r, l)) = ratios.iter().max_by(|x, y| x.0.total_cmp(&y.0)) {
        study.max_ratio = r;
        study.max_ratio_lambda = l;
    }
    ratios.sort_by(|x, y| x.0.total_cmp(&y.0));
    study.median_ratio = ratios.get(ratios.len() / 2).map_or(f64::NAN, |r| r.0);
    study
}

/// One row of the fold grid.
#[derive(Clone, Debug, Serialize)]
struct FoldRow {
    problem: String,
    /// `SolverOptions::default()` and `PredictorCorrectorOptions::default()`
    /// (but `max_steps`) of the library built.
    default_run: bool,
    /// Order 4, global error, default tolerances, σ_max 0.5: the default
    /// run before commit 9dd181d made order 6 the default scheme.
    order4_default_run: bool,
    scheme: String,
    error_control: String,
    tolerance: String,
    rtol: f64,
    atol: f64,
    bc_tol: f64,
    max_step: f64,
    stop: String,
    stopped_at_event: bool,
    folds_found: usize,
    fold_lambda: Option<f64>,
    fold_error: Option<f64>,
    /// Regular points after the start, the located end point included.
    steps: usize,
    /// Converged solves rejected by the continuity checks, over all steps.
    rejected: usize,
    /// Largest σ of an accepted step.
    largest_sigma: f64,
    end_lambda: f64,
    end_lambda_error: f64,
    end_nodal_error: f64,
    /// Work of the start solve and the whole run (tangents, correctors,
    /// polishes, event location), process-wide counters.
    solves: u64,
    newton_iterations: u64,
    jacobian_evaluations: u64,
    factorizations: u64,
    /// Newton iterations of the steps' correctors and polishes (the branch
    /// points' own counts).
    newton_in_steps: usize,
    /// Newton iterations of event location (fold and monitor).
    newton_in_location: usize,
    /// Best wall time of the start solve and the run, s.
    seconds_best: f64,
    /// CPU time (all threads) of that run, s (resolution 0.01 s).
    cpu_seconds_of_best: Option<f64>,
    seconds: Vec<f64>,
    meshes: MeshStudy,
}

/// Not inlined, so that `valgrind --tool=callgrind
/// --toggle-collect='*fold_once*'` counts exactly one run.
#[inline(never)]
fn fold_once<P: BvpProblem>(
    case: FoldCase,
    problem: &P,
    options: &SolverOptions,
    pc: &PredictorCorrectorOptions,
) -> Result<(ContinuationResult, WorkTotals), Box<dyn Error>> {
    let before = work_totals();
    let (a, b) = problem.interval();
    let guess = |s: f64, y: &mut [f64]| case.start_guess(s, y);
    let start = solve(
        problem,
        case.start_lambda(),
        InitialGuess::Function {
            mesh: uniform_mesh(a, b, 10),
            y: &guess,
            params: vec![],
        },
        options,
    )?;
    let (name, at) = case.monitor();
    let result = Continuation::new(problem, options.clone())
        .quiet(true)
        .monitor(name, move |s: &Solution| s.eval(at)[0])
        .event(Event::monitor(name, case.stop_value()).and_stop())
        .run(&start, Algorithm::PredictorCorrector(pc.clone()))?;
    Ok((result, work_totals().since(&before)))
}

/// CPU time (user + system, all threads) of this process so far, s, from
/// `/proc/self/stat` (clock ticks of 1/100 s, Linux's USER_HZ).
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

/// Wall and CPU times of repeated runs.
struct Timing {
    wall: Vec<f64>,
    cpu: Vec<Option<f64>>,
}

impl Timing {
    fn best(&self) -> f64 {
        self.wall.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// CPU seconds of the run with the best wall time.
    fn cpu_of_best(&self) -> Option<f64> {
        let k = (0..self.wall.len()).min_by(|&a, &b| self.wall[a].total_cmp(&self.wall[b]))?;
        self.cpu[k]
    }
}

/// Runs `f` `reps` times (once when the first run exceeds `max_seconds`)
/// and returns the wall and CPU times and the last result.
fn timed<T>(
    reps: usize,
    max_seconds: f64,
    mut f: impl FnMut() -> Result<T, Box<dyn Error>>,
) -> Result<(Timing, T), Box<dyn Error>> {
    let mut timing = Timing {
        wall: Vec::new(),
        cpu: Vec::new(),
    };
    loop {
        let c0 = process_cpu_seconds();
        let t0 = Instant::now();
        let out = f()?;
        let dt = t0.elapsed().as_secs_f64();
        timing.wall.push(dt);
        timing
            .cpu
            .push(c0.and_then(|c0| process_cpu_seconds().map(|c1| c1 - c0)));
        if timing.wall.len() >= reps || dt > max_seconds {
            return Ok((timing, out));
        }
    }
}

fn fold_row<P: BvpProblem>(
    case: FoldCase,
    problem: &P,
    setting: &Setting,
    args: &Args,
) -> Result<FoldRow, Box<dyn Error>> {
    let options = setting.solver_options();
    let pc = setting.pc_options();
    let (timing, (result, work)) = timed(args.reps, args.max_seconds, || {
        fold_once(case, problem, &options, &pc)
    })?;
    let branch = &result.branch;
    let fold = branch.folds().next().map(|p| p.lambda);
    let last = branch
        .points
        .last()
        .ok_or_else(|| Message("a branch without points".into()))?;
    let end_nodal_error = case.nodal_error(&last.solution);
    let meshes = mesh_study(case, problem, branch, &options);
    let newton_in_location: usize = branch.special.iter().map(|p| p.newton_iterations).sum();
    // The last regular point of a run stopped by an event counts the
    // location of that event too.
    let stop_location: usize = branch.monitor_points().map(|p| p.newton_iterations).sum();
    let newton_in_steps = branch
        .points
        .iter()
        .map(|p| p.newton_iterations)
        .sum::<usize>()
        .saturating_sub(stop_location);
    Ok(FoldRow {
        problem: case.name().into(),
        default_run: setting.is_default(),
        order4_default_run: setting.is_order4_default(),
        scheme: scheme_name(setting.scheme).into(),
        error_control: control_name(setting.control).into(),
        tolerance: setting.tolerance.label(),
        rtol: options.rtol,
        atol: options.atol,
        bc_tol: options.bc_tol,
        max_step: setting.max_step,
        stop: result.stop.to_string(),
        stopped_at_event: matches!(result.stop, StopReason::Event { .. }),
        folds_found: branch.folds().count(),
        fold_lambda: fold,
        fold_error: fold.map(|l| (l - case.fold_exact()).abs()),
        steps: branch.points.len().saturating_sub(1),
        rejected: branch.points.iter().map(|p| p.diagnostics.rejected).sum(),
        largest_sigma: branch.points.iter().map(|p| p.sigma).fold(0.0, f64::max),
        end_lambda: last.lambda,
        end_lambda_error: (last.lambda - case.end_lambda_exact()).abs(),
        end_nodal_error,
        solves: work.solves,
        newton_iterations: work.newton_iterations,
        jacobian_evaluations: work.jacobian_evaluations,
        factorizations: work.factorizations,
        newton_in_steps,
        newton_in_location,
        seconds_best: timing.best(),
        cpu_seconds_of_best: timing.cpu_of_best(),
        seconds: timing.wall,
        meshes,
    })
}

fn run_fold_case(
    case: FoldCase,
    args: &Args,
    rows: &mut Vec<FoldRow>,
) -> Result<(), Box<dyn Error>> {
    let bratu = AutoDiff::new(Bratu);
    let catenary = AutoDiff::new(Catenary);
    let cells = grid(args.grid)
        .into_iter()
        .filter(|c| args.scheme.is_none_or(|s| s == c.scheme));
    for setting in cells {
        let t0 = Instant::now();
        let row = match case {
            FoldCase::Bratu => fold_row(case, &bratu, &setting, args),
            FoldCase::Catenary => fold_row(case, &catenary, &setting, args),
        };
        match row {
            Ok(r) => {
                eprintln!(
                    "{} {} {} {} σ_max {}: {} steps, fold error {}, {:.1} ms best, {} (cell {:.1} s)",
                    r.problem,
                    r.scheme,
                    r.error_control,
                    r.tolerance,
                    r.max_step,
                    r.steps,
                    r.fold_error.map_or("none".into(), |e| format!("{e:.2e}")),
                    1e3 * r.seconds_best,
                    r.stop,
                    t0.elapsed().as_secs_f64()
                );
                rows.push(r);
            }
            Err(e) => {
                eprintln!(
                    "{} {:?}: the run failed to start: {e}",
                    case.name(),
                    setting
                );
            }
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// The tim-type system
// ---------------------------------------------------------------------------

/// NDIM/2 uncoupled Bratu pairs u_i'' + λ(1 + ε_i) e^{u_i} = 0,
/// u_i(0) = u_i(1) = 0, as y = (u_1, u_1', u_2, u_2', …), with
/// ε_i = 0.1 (i − 1)/(m − 1), i = 1…m, m = NDIM/2 (`problems.py`'s
/// `tim_eps`).
#[derive(Clone, Debug)]
struct Tim {
    eps: Vec<f64>,
}

impl Tim {
    fn new(ndim: usize) -> Self {
        let m = (ndim / 2).max(2);
        Self {
            eps: (0..m).map(|i| 0.1 * i as f64 / (m - 1) as f64).collect(),
        }
    }
}

impl AdFunctions for Tim {
    fn dims(&self) -> Dims {
        Dims {
            n: 2 * self.eps.len(),
            n_params: 0,
        }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: Scalar>(&self, _s: D, y: &[D], _p: &[D], lambda: D, f: &mut [D]) -> Evaluated {
        for (i, e) in self.eps.iter().enumerate() {
            f[2 * i] = y[2 * i + 1];
            f[2 * i + 1] = -(lambda * (1.0 + e)) * y[2 * i].exp();
        }
        Ok(())
    }
    fn bc<D: Scalar>(&self, ya: &[D], yb: &[D], _p: &[D], _lambda: D, g: &mut [D]) -> Evaluated {
        for i in 0..self.eps.len() {
            g[2 * i] = ya[2 * i];
            g[2 * i + 1] = yb[2 * i];
        }
        Ok(())
    }
}

/// One tim run.
#[derive(Clone, Debug, Serialize)]
struct TimRow {
    ndim: usize,
    ntst: usize,
    scheme: String,
    /// Our mesh intervals N.
    intervals: usize,
    /// Our unknowns: nodal values and interior stages, n (N (s − 1) + 1).
    unknowns: usize,
    /// After condensation of the interior stages: n (N + 1).
    unknowns_condensed: usize,
    /// AUTO's: NDIM (NTST·NCOL + 1), condensed NDIM (NTST + 1).
    auto_unknowns: usize,
    auto_unknowns_condensed: usize,
    /// "equal intervals" (N = NTST) or "equal unknowns" (N (s − 1) ≈
    /// NTST·NCOL).
    basis: String,
    threading: String,
    polish: bool,
    /// K, Algorithm 1's most corrections (C.24) per predictor.
    max_corrections: usize,
    stop: String,
    steps: usize,
    end_lambda: f64,
    auto_end_lambda: Option<f64>,
    end_nodal_error: f64,
    solves: u64,
    newton_iterations: u64,
    factorizations: u64,
    seconds_best: f64,
    cpu_seconds_of_best: Option<f64>,
    seconds: Vec<f64>,
    auto_o2_seconds: Option<f64>,
    auto_native_seconds: Option<f64>,
    /// AUTO native_O2 time / ours (> 1: we are faster).
    speedup_vs_o2: Option<f64>,
}

fn tim_once(
    problem: &AutoDiff<Tim>,
    intervals: usize,
    options: &SolverOptions,
    pc: &PredictorCorrectorOptions,
) -> Result<(ContinuationResult, WorkTotals), Box<dyn Error>> {
    let before = work_totals();
    let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
    let start = solve(
        problem,
        0.0,
        InitialGuess::Function {
            mesh: uniform_mesh(0.0, 1.0, intervals),
            y: &zero,
            params: vec![],
        },
        options,
    )?;
    let result = Continuation::new(problem, options.clone())
        .quiet(true)
        .run(&start, Algorithm::PredictorCorrector(pc.clone()))?;
    Ok((result, work_totals().since(&before)))
}

fn threading_name(t: Threading) -> &'static str {
    match t {
        Threading::Sequential => "sequential",
        Threading::Parallel => "parallel",
        Threading::Auto => "auto",
    }
}

/// One cell of the tim grid.
struct TimCell<'a> {
    tim: &'a Tim,
    problem: &'a AutoDiff<Tim>,
    ntst: usize,
    scheme: Scheme,
    basis: &'static str,
    intervals: usize,
    threading: Threading,
    polish: bool,
    corrections: usize,
    o2: Option<&'a AutoVariant>,
    native: Option<&'a AutoVariant>,
}

fn tim_row(cell: &TimCell<'_>, args: &Args) -> Result<TimRow, Box<dyn Error>> {
    let ndim = cell.tim.eps.len() * 2;
    let options = SolverOptions {
        scheme: cell.scheme,
        adapt_mesh: false,
        threading: cell.threading,
        ..SolverOptions::default()
    };
    let pc = PredictorCorrectorOptions {
        max_steps: TIM_STEPS,
        initial_step: TIM_STEP,
        min_step: TIM_STEP,
        max_step: TIM_STEP,
        polish: cell.polish,
        max_corrections: cell.corrections,
        ..PredictorCorrectorOptions::default()
    };
    let (timing, (result, work)) = timed(args.reps, args.max_seconds, || {
        tim_once(cell.problem, cell.intervals, &options, &pc)
    })?;
    let last = result
        .branch
        .points
        .last()
        .ok_or_else(|| Message("a branch without points".into()))?;
    let mut err = 0.0f64;
    for (i, e) in cell.tim.eps.iter().enumerate() {
        let l = last.lambda * (1.0 + e);
        for (k, s) in last.solution.function.mesh.iter().enumerate() {
            let exact = Bratu::exact(l, true, *s)[0];
            err = err.max((last.solution.node(k)[2 * i] - exact).abs());
        }
    }
    let gaps = cell.scheme.stages() - 1;
    let seconds_best = timing.best();
    let o2_seconds = cell.o2.and_then(|v| v.wall_seconds_best);
    Ok(TimRow {
        ndim,
        ntst: cell.ntst,
        scheme: scheme_name(cell.scheme).into(),
        intervals: cell.intervals,
        unknowns: ndim * (cell.intervals * gaps + 1),
        unknowns_condensed: ndim * (cell.intervals + 1),
        auto_unknowns: ndim * (cell.ntst * AUTO_NCOL + 1),
        auto_unknowns_condensed: ndim * (cell.ntst + 1),
        basis: cell.basis.into(),
        threading: threading_name(cell.threading).into(),
        polish: pc.polish,
        max_corrections: pc.max_corrections,
        stop: result.stop.to_string(),
        steps: result.branch.points.len().saturating_sub(1),
        end_lambda: last.lambda,
        auto_end_lambda: cell.o2.and_then(|v| v.end_par),
        end_nodal_error: err,
        solves: work.solves,
        newton_iterations: work.newton_iterations,
        factorizations: work.factorizations,
        seconds_best,
        cpu_seconds_of_best: timing.cpu_of_best(),
        seconds: timing.wall.clone(),
        auto_o2_seconds: o2_seconds,
        auto_native_seconds: cell.native.and_then(|v| v.wall_seconds_best),
        speedup_vs_o2: o2_seconds.map(|a| a / seconds_best),
    })
}

fn run_tim(args: &Args, rows: &mut Vec<TimRow>) -> Result<(), Box<dyn Error>> {
    for ndim in TIM_NDIMS.into_iter().filter(|&d| d <= args.tim_max_ndim) {
        let tim = Tim::new(ndim);
        let problem = AutoDiff::new(tim.clone());
        for ntst in TIM_NTSTS.into_iter().filter(|&t| t <= args.tim_max_ntst) {
            let auto = read_auto(&args.auto_dir, &format!("tim_ndim{ndim}_ntst{ntst}"));
            let o2 = auto.as_ref().and_then(|a| a.native_o2.as_ref());
            let native = auto.as_ref().and_then(|a| a.native.as_ref());
            let modes = args.tim_threading.iter().flat_map(|&t| {
                args.tim_polish.iter().flat_map(move |&p| {
                    args.tim_corrections
                        .iter()
                        // K = 0 corrects by the polish alone.
                        .filter(move |&&k| p || k > 0)
                        .map(move |&k| (t, p, k))
                })
            });
            for (threading, polish, corrections) in modes {
                for scheme in [Scheme::Order4, Scheme::Order6] {
                    let gaps = scheme.stages() - 1;
                    let equal = (ntst * AUTO_NCOL + gaps / 2) / gaps;
                    for (basis, intervals) in [("equal intervals", ntst), ("equal unknowns", equal)]
                    {
                        let t0 = Instant::now();
                        let cell = TimCell {
                            tim: &tim,
                            problem: &problem,
                            ntst,
                            scheme,
                            basis,
                            intervals,
                            threading,
                            polish,
                            corrections,
                            o2,
                            native,
                        };
                        let row = tim_row(&cell, args)?;
                        eprintln!(
                            "tim {ndim}/{ntst} {} N = {intervals} ({basis}, {}, polish {polish}, K = {corrections}): {} steps, λ_end {:.6} (AUTO {}), {:.3} s best, ×{} vs AUTO O2 (cell {:.1} s)",
                            row.scheme,
                            row.threading,
                            row.steps,
                            row.end_lambda,
                            row.auto_end_lambda.map_or("-".into(), |l| format!("{l:.6}")),
                            row.seconds_best,
                            row.speedup_vs_o2.map_or("-".into(), |s| format!("{s:.2}")),
                            t0.elapsed().as_secs_f64()
                        );
                        rows.push(row);
                    }
                }
            }
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------

#[derive(Serialize)]
struct Report {
    command: String,
    date: String,
    git: String,
    cpu: String,
    loadavg_start: String,
    loadavg_end: String,
    total_seconds: f64,
    reps: usize,
    notes: Vec<String>,
    auto: Vec<(String, Option<AutoRef>)>,
    fold_rows: Vec<FoldRow>,
    tim_rows: Vec<TimRow>,
}

fn command_output(program: &str, args: &[&str]) -> String {
    std::process::Command::new(program)
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into())
}

/// The commit the run's code comes from (`git describe`), with "-dirty"
/// when a tracked file other than the benchmarks' own results differs from
/// it: the AUTO side rewrites its results just before this side runs.
fn code_version() -> String {
    let describe = command_output("git", &["describe", "--always"]);
    let changed = command_output(
        "git",
        &[
            "status",
            "--porcelain",
            "--untracked-files=no",
            "--",
            ":/",
            ":(top,exclude)benches/results",
            ":(top,exclude)benches/auto/results",
        ],
    );
    match (describe.as_str(), changed.as_str()) {
        ("unknown", _) | (_, "") => describe,
        (_, "unknown") => format!("{describe} (working tree not read)"),
        _ => format!("{describe}-dirty"),
    }
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

fn opt_e(v: Option<f64>) -> String {
    v.map_or("–".into(), |x| format!("{x:.2e}"))
}

fn opt_ms(v: Option<f64>) -> String {
    v.map_or("–".into(), |x| format!("{:.1}", 1e3 * x))
}

fn opt_ratio(num: Option<f64>, den: Option<f64>) -> String {
    match (num, den) {
        (Some(a), Some(b)) if b > 0.0 => format!("{:.2}", a / b),
        _ => "–".into(),
    }
}

fn opt_usize(v: Option<usize>) -> String {
    v.map_or("–".into(), |x| x.to_string())
}

const NOTES: [&str; 9] = [
    "Wall times: best of the reps of (start solve + the whole continuation run), one process, our side measured now; AUTO's are its stored best of 3 (benches/auto/results, contended load, see auto/README.md). AUTO runs on one core; our fold runs use Threading::Auto (the default; the passes of these small problems stay sequential), the tim runs the threading in their column.",
    "The fully default run is SolverOptions::default() with PredictorCorrectorOptions::default() but max_steps = 500, of the library as built (git below): since commit 9dd181d (made during this benchmark, from its first run) the default scheme is order 6, so the default row is order6 / global / 1e-6 / σ_max 0.5; order4 / global / 1e-6 / σ_max 0.5 is the default before it. Tolerance 'default (1e-6)' is SolverOptions::default() with the cell's scheme and error control; it is bit for bit SolverOptions::with_tolerance(scheme, 1e-6) (rtol 1e-6, atol = bc_tol = 1e-9), so that level is run once.",
    "Steps: regular points after the start, the located end point included (AUTO: points after the first, its end point included). Newton iterations, solves, factorizations: every BVP solve of the start and the run (tangents, corrector (C.24), polish (C.35), event location), from bvp_core::work_totals. AUTO's Newton its: corrector iterations in fort.9, fold location included.",
    "Our run ends at the located point where the monitor (u(1/2) for Bratu, u(0) for the catenary) equals 5 or 0.3 exactly; AUTO stops at its first point past A1 = 5 / A0 = 0.3 (Bratu: max u = 5.018 at PAR 0.5421). End λ error: |λ_end − exact λ at the stop value|. End nodal error: max nodal |u − u*(λ_end)| on the upper/deep branch.",
    "Fold error: |λ of the located fold − exact| (Bratu λ_c = 3.513830719125161, catenary L* = 0.6627434193491816, problems.py). AUTO prints PAR with 11 digits: its fold errors below 5e-11 (Bratu) / 5e-12 (catenary) are unresolved.",
    "Meshes: every regular point's λ solved again directly with bvp_core::solve, the same SolverOptions, from the point's own solution sampled on a uniform 10-interval mesh (so the solver chooses the mesh); ratio = branch intervals / direct intervals; 'max true error' is the largest max-nodal |u − u*| over the branch's regular points (closed forms on the point's branch), of the branch points and of the direct solves; 'direct solve' is the mean wall time of one such direct solve (one call, warm caches, a good guess on 10 intervals: a single-solve cost). 'mid' is the regular point in the middle of the branch (index len/2). AUTO's mesh is fixed at NTST intervals (NTST·NCOL + 1 = 41 / 81 points).",
    "σ: our steplength is measured in the (C.3) norm, ‖(y, λ)‖² = ∫ y·y ds + λ², over the problem's interval. AUTO's DS is measured in ∫₀¹ Σ THU_i u_i² dt + THL λ² with THU = THL = 1 (mesh.f90 RNRMSQ, support.f90 INIT3): the same norm for Bratu and tim (both on [0, 1], same components), so σ and DS are comparable there (same λ after 10 fixed steps, see λ_end). The catenary here lives on s ∈ [−1, 1] and AUTO's on t ∈ [0, 1], so our σ weighs the function part by 2: σ_ours² = 2∫₀¹|u|² dt + λ².",
    "tim unknowns: AUTO (NCOL = 4 Gauss points per interval) carries u at NTST·NCOL + 1 points, NDIM (NTST·NCOL + 1) unknowns, condensed to NDIM (NTST + 1) mesh values. Our Lobatto IIIA order 4 has 3 points per interval (2 new per interval, the ends shared): n (2N + 1) unknowns; order 6 has 4 (3 new): n (3N + 1); both condensed to n (N + 1). 'equal unknowns' = N (s − 1) ≈ NTST·NCOL: N = 2·NTST (order 4), N = round(4·NTST/3) (order 6); 'equal intervals' = N = NTST (equal condensed systems). AUTO's 4-point Gauss collocation is of order 8 at the mesh points, ours of order 4 or 6, so equal unknowns is not equal accuracy.",
    "tim runs: fixed uniform mesh (adapt_mesh: false; AUTO keeps NTST but redistributes its mesh every IAD = 3 steps), Algorithm 1 with initial_step = min_step = max_step = 0.01 (AUTO's DS = DSMIN, IADS = 0), 10 steps, turning points located (AUTO's ILP = 1; none is reached), rtol 1e-6 for Newton (AUTO EPSU = EPSL = 1e-4), polish (C.35) as in the column (default on; off, the stored point is the corrector's iterate, as AUTO's); K the most corrections (C.24) per predictor (default 0: no corrections, the polish corrects the predictor itself, as AUTO's pseudo-arclength Newton does; K = 5 the paper's, the corrector before the polish).",
];

fn auto_of(report: &Report, name: &str) -> Option<AutoRef> {
    report
        .auto
        .iter()
        .find(|(n, _)| n == name)
        .and_then(|(_, a)| a.clone())
}

fn setting_label(r: &FoldRow) -> String {
    format!(
        "{} / {} / rtol {} / σ_max {}",
        r.scheme, r.error_control, r.tolerance, r.max_step
    )
}

/// The targets: the default run at most AUTO's time with a better fold; the
/// tim system ≥ 2× faster than AUTO at equal unknowns; meshes within 2× of
/// a direct solve.
fn summary(report: &Report, md: &mut String) {
    let _ = writeln!(md, "\n## Against the targets\n");
    let _ = writeln!(
        md,
        "| problem | run | time [ms] | ÷ AUTO native_O2 | fold error | AUTO fold error | ≤ AUTO time and better fold? | max mesh ratio to a direct solve | within 2×? |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|");
    for case in [FoldCase::Bratu, FoldCase::Catenary] {
        let rows: Vec<&FoldRow> = report
            .fold_rows
            .iter()
            .filter(|r| r.problem == case.name())
            .collect();
        if rows.is_empty() {
            continue;
        }
        let o2 = auto_of(report, case.name()).and_then(|a| a.native_o2);
        let t_auto = o2.as_ref().and_then(|v| v.wall_seconds_best);
        let e_auto = o2.as_ref().and_then(|v| v.fold_error);
        let meets = |r: &FoldRow| match (t_auto, e_auto, r.fold_error) {
            (Some(t), Some(e), Some(f)) => r.seconds_best <= t && f < e,
            _ => false,
        };
        let better_fold = |r: &FoldRow| match (e_auto, r.fold_error) {
            (Some(e), Some(f)) => f < e,
            _ => false,
        };
        let mut picks: Vec<(&str, &FoldRow)> = Vec::new();
        if let Some(r) = rows.iter().find(|r| r.default_run) {
            picks.push(("default", r));
        }
        if let Some(r) = rows.iter().find(|r| r.order4_default_run && !r.default_run) {
            picks.push(("order-4 default (before 9dd181d)", r));
        }
        if let Some(r) = rows
            .iter()
            .min_by(|a, b| a.seconds_best.total_cmp(&b.seconds_best))
        {
            picks.push(("fastest", r));
        }
        if let Some(r) = rows
            .iter()
            .filter(|r| better_fold(r))
            .min_by(|a, b| a.seconds_best.total_cmp(&b.seconds_best))
        {
            picks.push(("fastest with a better fold than AUTO", r));
        }
        if let Some(r) = rows
            .iter()
            .filter(|r| r.meshes.max_ratio <= 2.0)
            .min_by(|a, b| a.seconds_best.total_cmp(&b.seconds_best))
        {
            picks.push(("fastest with meshes within 2×", r));
        }
        for (what, r) in picks {
            let _ = writeln!(
                md,
                "| {} | {what}: {} | {:.1} | {} | {} | {} | {} | {:.2} | {} |",
                case.name(),
                setting_label(r),
                1e3 * r.seconds_best,
                opt_ratio(Some(r.seconds_best), t_auto),
                opt_e(r.fold_error),
                opt_e(e_auto),
                if meets(r) { "yes" } else { "no" },
                r.meshes.max_ratio,
                if r.meshes.max_ratio <= 2.0 {
                    "yes"
                } else {
                    "no"
                },
            );
        }
        let n_meet = rows.iter().filter(|r| meets(r)).count();
        let n_mesh = rows.iter().filter(|r| r.meshes.max_ratio <= 2.0).count();
        let n_fold = rows.iter().filter(|r| better_fold(r)).count();
        let _ = writeln!(
            md,
            "| {} | all {} rows | | | | | {n_meet} meet both; {n_fold} have the better fold | | {n_mesh} within 2× |",
            case.name(),
            rows.len()
        );
    }
    let equal: Vec<&TimRow> = report
        .tim_rows
        .iter()
        .filter(|r| r.basis == "equal unknowns")
        .collect();
    if !equal.is_empty() {
        let _ = writeln!(
            md,
            "\ntim at equal unknowns (target: AUTO native_O2 time ÷ ours ≥ 2):\n"
        );
        let _ = writeln!(
            md,
            "| scheme | threading | polish | K | cells | AUTO ÷ ours, min | max | cells ≥ 2 |"
        );
        let _ = writeln!(md, "|---|---|---|---|---|---|---|---|");
        let mut keys: Vec<(String, String, bool, usize)> = Vec::new();
        for r in &equal {
            let k = (
                r.scheme.clone(),
                r.threading.clone(),
                r.polish,
                r.max_corrections,
            );
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        for (scheme, threading, polish, corrections) in keys {
            let sp: Vec<f64> = equal
                .iter()
                .filter(|r| {
                    r.scheme == scheme
                        && r.threading == threading
                        && r.polish == polish
                        && r.max_corrections == corrections
                })
                .filter_map(|r| r.speedup_vs_o2)
                .collect();
            let lo = sp.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = sp.iter().copied().fold(0.0, f64::max);
            let _ = writeln!(
                md,
                "| {scheme} | {threading} | {polish} | {corrections} | {} | {lo:.2} | {hi:.2} | {} |",
                sp.len(),
                sp.iter().filter(|&&x| x >= 2.0).count()
            );
        }
    }
}

fn markdown(report: &Report) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Continuation benchmark, our side beside AUTO-07p\n\n`{}` — {} — git {} — {} — load average {} at start, {} at end — {:.0} s in all.\n",
        report.command,
        report.date,
        report.git,
        report.cpu,
        report.loadavg_start,
        report.loadavg_end,
        report.total_seconds
    );
    for n in &report.notes {
        let _ = writeln!(md, "- {n}");
    }
    summary(report, &mut md);
    for case in [FoldCase::Bratu, FoldCase::Catenary] {
        let rows: Vec<&FoldRow> = report
            .fold_rows
            .iter()
            .filter(|r| r.problem == case.name())
            .collect();
        if rows.is_empty() {
            continue;
        }
        let auto = auto_of(report, case.name());
        let o2 = auto.as_ref().and_then(|a| a.native_o2.clone());
        let native = auto.as_ref().and_then(|a| a.native.clone());
        let _ = writeln!(md, "\n## {}: every setting\n", case.name());
        if let (Some(a), Some(v)) = (&auto, &o2) {
            let _ = writeln!(
                md,
                "AUTO (NTST {}, NCOL 4, DS {}, DSMAX {}): {} steps, {} Newton its, native_O2 {} ms, native {} ms, fold {} (error {}), end PAR {}, end nodal error {}.\n",
                a.ntst.map_or("?".into(), |x| x.to_string()),
                a.ds.map_or("?".into(), |x| x.to_string()),
                a.dsmax.map_or("?".into(), |x| x.to_string()),
                v.steps.map_or("?".into(), |x| x.to_string()),
                v.newton_iterations.map_or("?".into(), |x| x.to_string()),
                opt_ms(v.wall_seconds_best),
                opt_ms(native.as_ref().and_then(|n| n.wall_seconds_best)),
                v.fold_par.map_or("?".into(), |x| x.to_string()),
                opt_e(v.fold_error),
                v.end_par.map_or("?".into(), |x| x.to_string()),
                opt_e(v.end_nodal_error),
            );
        }
        let _ = writeln!(
            md,
            "| scheme | error control | rtol | σ_max | steps | rejected | Newton its (steps + location + rest) | factorizations | time [ms] | CPU [ms] | ÷ AUTO O2 | ÷ AUTO native | fold error | ÷ AUTO | end λ error | end nodal error | largest N (direct) | mid λ: N (direct) | max N ratio (at λ) | max true error: branch / direct | direct solve [ms] | stop |"
        );
        let _ = writeln!(
            md,
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for r in rows {
            let mark = if r.default_run {
                " **(default)**"
            } else if r.order4_default_run {
                " (default before 9dd181d)"
            } else {
                ""
            };
            let stop = if r.stopped_at_event {
                "event".to_string()
            } else {
                r.stop.replace('|', "/")
            };
            let rest = (r.newton_iterations as usize)
                .saturating_sub(r.newton_in_steps + r.newton_in_location);
            let _ = writeln!(
                md,
                "| {}{mark} | {} | {} | {} | {} | {} | {} ({} + {} + {rest}) | {} | {:.1} | {} | {} | {} | {} | {} | {:.2e} | {:.2e} | {} ({}) | {:.3}: {} ({}) | {:.2} ({:.3}) | {:.1e} / {:.1e} | {:.2} | {} |",
                r.scheme,
                r.error_control,
                r.tolerance,
                r.max_step,
                r.steps,
                r.rejected,
                r.newton_iterations,
                r.newton_in_steps,
                r.newton_in_location,
                r.factorizations,
                1e3 * r.seconds_best,
                r.cpu_seconds_of_best.map_or("–".into(), |c| format!("{:.0}", 1e3 * c)),
                opt_ratio(Some(r.seconds_best), o2.as_ref().and_then(|v| v.wall_seconds_best)),
                opt_ratio(
                    Some(r.seconds_best),
                    native.as_ref().and_then(|v| v.wall_seconds_best)
                ),
                opt_e(r.fold_error),
                opt_ratio(r.fold_error, o2.as_ref().and_then(|v| v.fold_error)),
                r.end_lambda_error,
                r.end_nodal_error,
                r.meshes.max_branch,
                opt_usize(r.meshes.max_branch_direct),
                r.meshes.mid_lambda,
                r.meshes.mid_branch,
                opt_usize(r.meshes.mid_direct),
                r.meshes.max_ratio,
                r.meshes.max_ratio_lambda,
                r.meshes.branch_max_error,
                r.meshes.direct_max_error,
                1e3 * r.meshes.direct_seconds / r.meshes.direct_solves.max(1) as f64,
                stop,
            );
        }
        let failures: usize = report
            .fold_rows
            .iter()
            .filter(|r| r.problem == case.name())
            .map(|r| r.meshes.direct_failures)
            .sum();
        if failures > 0 {
            let _ = writeln!(
                md,
                "\n{failures} direct solves of the mesh comparison failed or converged elsewhere (their points are left out of the ratios)."
            );
        }
    }
    if !report.tim_rows.is_empty() {
        let _ = writeln!(
            md,
            "\n## tim-type system (10 fixed steps of 0.01 from λ = 0)\n"
        );
        let _ = writeln!(
            md,
            "| NDIM | NTST | AUTO unknowns (condensed) | AUTO O2 [s] | AUTO native [s] | AUTO λ_end | scheme | basis | N | unknowns (condensed) | threading | polish | K | steps | λ_end | Newton its | factorizations | end nodal error | time [s] | CPU [s] | AUTO O2 ÷ ours | stop |"
        );
        let _ = writeln!(
            md,
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for r in &report.tim_rows {
            let _ = writeln!(
                md,
                "| {} | {} | {} ({}) | {} | {} | {} | {} | {} | {} | {} ({}) | {} | {} | {} | {} | {:.6} | {} | {} | {:.1e} | {:.3} | {} | {} | {} |",
                r.ndim,
                r.ntst,
                r.auto_unknowns,
                r.auto_unknowns_condensed,
                r.auto_o2_seconds.map_or("–".into(), |x| format!("{x:.3}")),
                r.auto_native_seconds.map_or("–".into(), |x| format!("{x:.3}")),
                r.auto_end_lambda.map_or("–".into(), |x| format!("{x:.6}")),
                r.scheme,
                r.basis,
                r.intervals,
                r.unknowns,
                r.unknowns_condensed,
                r.threading,
                r.polish,
                r.max_corrections,
                r.steps,
                r.end_lambda,
                r.newton_iterations,
                r.factorizations,
                r.end_nodal_error,
                r.seconds_best,
                r.cpu_seconds_of_best.map_or("–".into(), |c| format!("{c:.2}")),
                r.speedup_vs_o2.map_or("–".into(), |x| format!("{x:.2}")),
                if r.stop.starts_with("completed") {
                    "completed".to_string()
                } else {
                    r.stop.replace('|', "/")
                },
            );
        }
    }
    md
}

fn main() -> Result<(), Box<dyn Error>> {
    let args = parse_args()?;
    let t_all = Instant::now();
    let loadavg_start = loadavg();
    let mut auto = Vec::new();
    for case in [FoldCase::Bratu, FoldCase::Catenary] {
        if !args.only.iter().any(|w| w == case.name()) {
            continue;
        }
        let a = read_auto(&args.auto_dir, case.name());
        if let Some(exact) = a.as_ref().and_then(|a| a.fold_exact) {
            if (exact - case.fold_exact()).abs() > 1e-14 {
                return Err(Box::new(Message(format!(
                    "{}: AUTO's exact fold {exact} differs from ours {}",
                    case.name(),
                    case.fold_exact()
                ))));
            }
        }
        auto.push((case.name().to_string(), a));
    }
    let mut fold_rows = Vec::new();
    for case in [FoldCase::Bratu, FoldCase::Catenary] {
        if args.only.iter().any(|w| w == case.name()) {
            run_fold_case(case, &args, &mut fold_rows)?;
        }
    }
    let mut tim_rows = Vec::new();
    if args.only.iter().any(|w| w == "tim") {
        run_tim(&args, &mut tim_rows)?;
    }
    let report = Report {
        command: std::iter::once("continuation".to_string())
            .chain(std::env::args().skip(1))
            .collect::<Vec<_>>()
            .join(" "),
        date: command_output("date", &["-u", "+%Y-%m-%dT%H:%M:%SZ"]),
        git: code_version(),
        cpu: cpu_model(),
        loadavg_start,
        loadavg_end: loadavg(),
        total_seconds: t_all.elapsed().as_secs_f64(),
        reps: args.reps,
        notes: NOTES.iter().map(|s| s.to_string()).collect(),
        auto,
        fold_rows,
        tim_rows,
    };
    std::fs::create_dir_all(&args.out_dir)?;
    let json_path = args.out_dir.join("continuation.json");
    let md_path = args.out_dir.join("continuation.md");
    std::fs::write(&json_path, serde_json::to_string_pretty(&report)?)?;
    let md = markdown(&report);
    std::fs::write(&md_path, &md)?;
    println!("{md}");
    eprintln!("written {} and {}", json_path.display(), md_path.display());
    Ok(())
}
