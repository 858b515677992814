//! The two entry points: one BVP solve, and a continuation run.

use bvp_core::{
    Dims, ErrorControl, InitialGuess, Scheme, Solution, SolveError, SolverOptions, Threading,
};
use continuation::{
    Algorithm, Continuation, ContinuationError, Event, PredictorCorrectorOptions, SweepOptions,
};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use crate::branch::RustBranch;
use crate::problem::PyProblem;
use crate::solution::Interpolant;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The solver's options from the package's arguments.
fn solver_options(
    order: usize,
    error_control: &str,
    tolerances: (f64, f64, f64),
    max_intervals: usize,
    threads: Option<usize>,
) -> PyResult<SolverOptions> {
    let scheme = match order {
        4 => Scheme::Order4,
        6 => Scheme::Order6,
        _ => return Err(value_error(format!("`order` must be 4 or 6, got {order}"))),
    };
    let error_control = match error_control {
        "residual" => ErrorControl::Residual,
        "error" => ErrorControl::GlobalError,
        other => {
            return Err(value_error(format!(
                "`error_control` must be \"residual\" or \"error\", got {other:?}"
            )))
        }
    };
    let (rtol, atol, bc_tol) = tolerances;
    Ok(SolverOptions {
        rtol,
        atol,
        bc_tol,
        max_intervals,
        error_control,
        threading: match threads {
            Some(1) => Threading::Sequential,
            _ => Threading::Auto,
        },
        ..SolverOptions::with_tolerance(scheme, rtol)
    })
}

/// Runs `body` with the GIL released, on a pool of `threads` threads when
/// more than one is asked for (else rayon's global pool).
fn without_gil<R: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    body: impl FnOnce() -> R + Send,
) -> PyResult<R> {
    match threads {
        Some(k) if k > 1 => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(k)
                .build()
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            Ok(py.detach(|| pool.install(body)))
        }
        _ => Ok(py.detach(body)),
    }
}

/// The initial guess: nodal values `y` (node-major) on `x`, or an earlier
/// solution.
fn guess<'a>(x: &[f64], y: &[f64], p: &[f64], start: Option<&'a Solution>) -> InitialGuess<'a> {
    match start {
        Some(solution) => InitialGuess::Solution(solution),
        None => InitialGuess::Table {
            mesh: x.to_vec(),
            y: y.to_vec(),
            params: p.to_vec(),
        },
    }
}

/// How a solve ended, for the Python layer's status codes.
fn outcome(
    result: Result<Solution, SolveError>,
) -> PyResult<(&'static str, String, Option<Solution>)> {
    match result {
        Ok(solution) => Ok(("success", String::new(), Some(solution))),
        Err(e) => {
            let message = e.to_string();
            let partial = e.partial_solution().cloned();
            let kind = match e {
                SolveError::MeshLimit { .. } => "mesh_limit",
                SolveError::PassLimit { .. } => "pass_limit",
                SolveError::SingularJacobian { .. } | SolveError::LinearAlgebra { .. } => {
                    "singular"
                }
                SolveError::NewtonFailed { .. } => "newton",
                SolveError::NonFinite { .. } => "nonfinite",
                SolveError::Problem { .. } => return Err(PyRuntimeError::new_err(message)),
                _ => return Err(value_error(message)),
            };
            Ok((kind, message, partial))
        }
    }
}

/// Solves the BVP once. Returns (outcome, message, interpolant or None);
/// a Python exception raised in a callback is re-raised.
#[pyfunction]
#[pyo3(signature = (fun, bc, fun_jac, bc_jac, x, y, n, p, with_params, order, error_control, rtol, atol, bc_tol, max_intervals, threads, start = None))]
#[allow(clippy::too_many_arguments)]
pub fn solve(
    py: Python<'_>,
    fun: Py<PyAny>,
    bc: Py<PyAny>,
    fun_jac: Option<Py<PyAny>>,
    bc_jac: Option<Py<PyAny>>,
    x: Vec<f64>,
    y: Vec<f64>,
    n: usize,
    p: Vec<f64>,
    with_params: bool,
    order: usize,
    error_control: &str,
    rtol: f64,
    atol: f64,
    bc_tol: f64,
    max_intervals: usize,
    threads: Option<usize>,
    start: Option<PyRef<'_, Interpolant>>,
) -> PyResult<(&'static str, String, Option<Interpolant>)> {
    let options = solver_options(
        order,
        error_control,
        (rtol, atol, bc_tol),
        max_intervals,
        threads,
    )?;
    let (a, b) = match (x.first(), x.last()) {
        (Some(&a), Some(&b)) => (a, b),
        _ => return Err(value_error("`x` must have at least two nodes")),
    };
    let problem = PyProblem::new(
        fun,
        bc,
        fun_jac,
        bc_jac,
        Dims {
            n,
            n_params: p.len(),
        },
        (a, b),
        with_params,
        false,
    );
    let start = start.map(|s| s.solution.clone());
    let result = without_gil(py, threads, || {
        bvp_core::solve(&problem, 0.0, guess(&x, &y, &p, start.as_ref()), &options)
    })?;
    if let Some(err) = problem.take_error() {
        return Err(err);
    }
    let (kind, message, solution) = outcome(result)?;
    Ok((
        kind,
        message,
        solution.map(|solution| Interpolant { solution }),
    ))
}

/// `defaults` with the entries of the JSON object `overrides`; a key the
/// options do not have is an error naming the ones they do.
fn with_overrides<T: serde::Serialize + serde::de::DeserializeOwned>(
    defaults: T,
    overrides: &str,
    what: &str,
) -> PyResult<T> {
    let mut value = serde_json::to_value(defaults).map_err(value_error)?;
    let overrides: serde_json::Value = serde_json::from_str(overrides).map_err(value_error)?;
    if let (Some(fields), Some(given)) = (value.as_object_mut(), overrides.as_object()) {
        for (key, v) in given {
            if !fields.contains_key(key) {
                let known: Vec<&String> = fields.keys().collect();
                return Err(value_error(format!(
                    "unknown {what} option {key:?}; the options are {known:?}"
                )));
            }
            fields.insert(key.clone(), v.clone());
        }
    }
    serde_json::from_value(value).map_err(|e| value_error(format!("{what} options: {e}")))
}

/// Why a continuation run produced no branch.
enum RunError {
    /// The BVP at the first λ could not be solved.
    Start(String),
    /// The run could not start.
    Continuation(ContinuationError),
}

fn continuation_error(e: ContinuationError) -> PyErr {
    match e {
        ContinuationError::InvalidOption { .. } | ContinuationError::UnknownMonitor { .. } => {
            value_error(e)
        }
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// The variant name of a stop reason ("Completed", "Event", …).
fn variant_name(debug: &str) -> String {
    debug
        .split(|c: char| !c.is_alphanumeric() && c != '_')
        .next()
        .unwrap_or_default()
        .to_string()
}

/// Solves the BVP at `lam` from the guess, then follows its branch with
/// Algorithm 1 (`algorithm` "pseudo-arclength") or 2 ("sweep"). Returns
/// (branch, stop reason's name, stop message, whether the run ended as
/// configured); a Python exception raised in a callback is re-raised.
#[pyfunction]
#[pyo3(name = "continuation", signature = (fun, bc, x, y, n, p, with_params, lam, order, error_control, rtol, atol, bc_tol, max_intervals, threads, algorithm, algorithm_options, monitors, events, turning_points, lambda_bounds, quiet))]
#[allow(clippy::too_many_arguments)]
pub fn follow(
    py: Python<'_>,
    fun: Py<PyAny>,
    bc: Py<PyAny>,
    x: Vec<f64>,
    y: Vec<f64>,
    n: usize,
    p: Vec<f64>,
    with_params: bool,
    lam: f64,
    order: usize,
    error_control: &str,
    rtol: f64,
    atol: f64,
    bc_tol: f64,
    max_intervals: usize,
    threads: Option<usize>,
    algorithm: &str,
    algorithm_options: &str,
    monitors: Vec<(String, Py<PyAny>)>,
    events: Vec<String>,
    turning_points: bool,
    lambda_bounds: Option<(f64, f64)>,
    quiet: bool,
) -> PyResult<(RustBranch, String, String, bool)> {
    let options = solver_options(
        order,
        error_control,
        (rtol, atol, bc_tol),
        max_intervals,
        threads,
    )?;
    let algorithm = match algorithm {
        "pseudo-arclength" => Algorithm::PredictorCorrector(with_overrides(
            PredictorCorrectorOptions::default(),
            algorithm_options,
            "pseudo-arclength",
        )?),
        "sweep" => Algorithm::Sweep(with_overrides(
            SweepOptions::new(vec![1.0]),
            algorithm_options,
            "sweep",
        )?),
        other => {
            return Err(value_error(format!(
                "`algorithm` must be \"pseudo-arclength\" or \"sweep\", got {other:?}"
            )))
        }
    };
    let events = events
        .iter()
        .map(|e| {
            serde_json::from_str::<Event>(e).map_err(|err| value_error(format!("event {e}: {err}")))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let (a, b) = match (x.first(), x.last()) {
        (Some(&a), Some(&b)) => (a, b),
        _ => return Err(value_error("`x` must have at least two nodes")),
    };
    let problem = PyProblem::new(
        fun,
        bc,
        None,
        None,
        Dims {
            n,
            n_params: p.len(),
        },
        (a, b),
        with_params,
        true,
    );
    let outcome = without_gil(py, threads, || {
        let start =
            bvp_core::solve(&problem, lam, guess(&x, &y, &p, None), &options).map_err(|e| {
                RunError::Start(format!("the start at λ = {lam} could not be solved: {e}"))
            })?;
        let mut run = Continuation::new(&problem, options.clone())
            .quiet(quiet)
            .turning_points(turning_points);
        for (name, f) in &monitors {
            let problem = &problem;
            run = run.monitor(name, move |sol: &Solution| {
                Python::attach(|py| {
                    let value = f
                        .bind(py)
                        .call1((Interpolant {
                            solution: sol.clone(),
                        },))
                        .and_then(|v| v.extract::<f64>());
                    value.unwrap_or_else(|e| {
                        problem.fail(py, e);
                        f64::NAN
                    })
                })
            });
        }
        for event in events {
            run = run.event(event);
        }
        if let Some((lo, hi)) = lambda_bounds {
            run = run.lambda_bounds(lo, hi);
        }
        run.run(&start, algorithm).map_err(RunError::Continuation)
    })?;
    if let Some(err) = problem.take_error() {
        return Err(err);
    }
    let result = outcome.map_err(|e| match e {
        RunError::Start(message) => PyRuntimeError::new_err(message),
        RunError::Continuation(e) => continuation_error(e),
    })?;
    let success = result.stop.is_success();
    Ok((
        RustBranch {
            branch: result.branch,
        },
        variant_name(&format!("{:?}", result.stop)),
        result.stop.to_string(),
        success,
    ))
}
