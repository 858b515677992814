//! A BVP whose F, G and Jacobians are Python callables, vectorized over
//! points as in scipy's `solve_bvp`: `fun(x, y[, p][, lam])` with `x` of
//! shape (m,) and `y` of shape (n, m) returns shape (n, m). The solver's
//! batched evaluations ([`BvpFunctions::ode_batch`]) make one call per
//! pass; Jacobians not given are central differences, one vectorized call
//! per perturbed unknown.
//!
//! The solver runs with the GIL released; every evaluation takes it. The
//! first Python exception (or malformed return) is kept and every later
//! evaluation fails at once, so that the solve or the continuation run
//! stops; the caller re-raises it with its traceback.

use std::sync::Mutex;

use bvp_core::{
    ode_ds_central_difference, BcJacobian, BvpFunctions, BvpProblem, Dims, Evaluated, OdeJacobian,
    PointError, Points,
};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// Relative step of the central differences, ε^{1/3} (as bvp_core's
/// FiniteDiff).
const STEP: f64 = 6.055_454_452_393_343e-6;

fn step(x: f64) -> f64 {
    STEP * x.abs().max(1.0)
}

/// The error the solver sees when a Python callable failed; the Python
/// exception itself is kept by the problem.
#[derive(Debug)]
struct CallbackFailed(String);

impl std::fmt::Display for CallbackFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "a Python callback raised: {}", self.0)
    }
}

impl std::error::Error for CallbackFailed {}

/// The Python callables of a problem and how they are called.
pub struct PyProblem {
    pub fun: Py<PyAny>,
    pub bc: Py<PyAny>,
    pub fun_jac: Option<Py<PyAny>>,
    pub bc_jac: Option<Py<PyAny>>,
    pub dims: Dims,
    pub interval: (f64, f64),
    /// Whether the callables take p (scipy passes it when p was given).
    pub with_params: bool,
    /// Whether the callables take λ as their last argument (continuation).
    pub with_lambda: bool,
    /// The first Python error of the run.
    error: Mutex<Option<PyErr>>,
}

impl PyProblem {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        fun: Py<PyAny>,
        bc: Py<PyAny>,
        fun_jac: Option<Py<PyAny>>,
        bc_jac: Option<Py<PyAny>>,
        dims: Dims,
        interval: (f64, f64),
        with_params: bool,
        with_lambda: bool,
    ) -> Self {
        Self {
            fun,
            bc,
            fun_jac,
            bc_jac,
            dims,
            interval,
            with_params,
            with_lambda,
            error: Mutex::new(None),
        }
    }

    /// The first Python error raised during the run, taken.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().ok().and_then(|mut e| e.take())
    }

    /// Keeps the first error and returns what the solver sees.
    pub fn fail(&self, py: Python<'_>, err: PyErr) -> bvp_core::ProblemError {
        let message = err.value(py).to_string();
        if let Ok(mut slot) = self.error.lock() {
            if slot.is_none() {
                *slot = Some(err);
            }
        }
        Box::new(CallbackFailed(message))
    }

    /// Fails at once once an error is kept.
    fn check_poisoned(&self) -> Result<(), bvp_core::ProblemError> {
        match self.error.lock() {
            Ok(slot) if slot.is_none() => Ok(()),
            _ => Err(Box::new(CallbackFailed(
                "an earlier callback failed".into(),
            ))),
        }
    }

    /// The arguments after the problem's own: p if the callables take it,
    /// then λ if they take it.
    fn call<'py>(
        &self,
        py: Python<'py>,
        f: &Py<PyAny>,
        head: Vec<Bound<'py, PyAny>>,
        p: &[f64],
        lambda: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut args = head;
        if self.with_params {
            args.push(PyArray1::from_slice(py, p).into_any());
        }
        if self.with_lambda {
            args.push(lambda.into_pyobject(py)?.into_any());
        }
        f.bind(py).call1(PyTuple::new(py, args)?)
    }

    /// x (m,) and y (n, m) arrays of a batch of points.
    fn point_arrays<'py>(
        &self,
        py: Python<'py>,
        s: &[f64],
        y: &[f64],
    ) -> PyResult<Vec<Bound<'py, PyAny>>> {
        let n = self.dims.n;
        let x = PyArray1::from_slice(py, s);
        let y = PyArray1::from_slice(py, y)
            .reshape([s.len(), n])?
            .transpose()?;
        Ok(vec![x.into_any(), y.into_any()])
    }

    /// F at the points `s` with values `y` (point-major) into `f`.
    fn eval_ode(
        &self,
        py: Python<'_>,
        s: &[f64],
        y: &[f64],
        p: &[f64],
        lambda: f64,
        f: &mut [f64],
    ) -> PyResult<()> {
        let args = self.point_arrays(py, s, y)?;
        let out = self.call(py, &self.fun, args, p, lambda)?;
        read_points(&out, "fun", &[self.dims.n], s.len(), f, |i, _, j| {
            j * self.dims.n + i
        })
    }

    /// G into `g`.
    fn eval_bc(
        &self,
        py: Python<'_>,
        ya: &[f64],
        yb: &[f64],
        p: &[f64],
        lambda: f64,
        g: &mut [f64],
    ) -> PyResult<()> {
        let args = vec![
            PyArray1::from_slice(py, ya).into_any(),
            PyArray1::from_slice(py, yb).into_any(),
        ];
        let out = self.call(py, &self.bc, args, p, lambda)?;
        let arr = as_float_array(&out, "bc")?;
        let expected = [self.dims.n_bc()];
        check_shape(&arr, "bc", &expected)?;
        let ro = arr.readonly();
        let view = ro.as_array();
        for (k, v) in g.iter_mut().enumerate() {
            *v = view[[k]];
        }
        Ok(())
    }

    /// The Jacobians of F at a batch of points into `jac` (per point the
    /// column-major [F_y | F_p | F_λ]): from `fun_jac` when given, else
    /// central differences; F_λ always by differences (when λ is taken).
    fn eval_ode_jacobian(
        &self,
        py: Python<'_>,
        s: &[f64],
        y: &[f64],
        p: &[f64],
        lambda: f64,
        jac: &mut [f64],
    ) -> PyResult<()> {
        let Dims { n, n_params: np } = self.dims;
        let m = s.len();
        let len = n * (n + np + 1);
        let mut plus = vec![0.0; m * n];
        let mut minus = vec![0.0; m * n];
        let write =
            |jac: &mut [f64], col: usize, plus: &[f64], minus: &[f64], h: &dyn Fn(usize) -> f64| {
                for j in 0..m {
                    let d = 2.0 * h(j);
                    for i in 0..n {
                        jac[j * len + col * n + i] = (plus[j * n + i] - minus[j * n + i]) / d;
                    }
                }
            };
        if let Some(fun_jac) = &self.fun_jac {
            let args = self.point_arrays(py, s, y)?;
            let out = self.call(py, fun_jac, args, p, lambda)?;
            let (dy, dp) = if np > 0 {
                let pair = out.cast::<PyTuple>().map_err(|_| {
                    PyTypeError::new_err(
                        "`fun_jac` must return a tuple (df_dy, df_dp) when p is given",
                    )
                })?;
                if pair.len() != 2 {
                    return Err(PyValueError::new_err(format!(
                        "`fun_jac` must return (df_dy, df_dp), but returned {} items",
                        pair.len()
                    )));
                }
                (pair.get_item(0)?, Some(pair.get_item(1)?))
            } else {
                (out, None)
            };
            read_points(&dy, "fun_jac's df_dy", &[n, n], m, jac, |i, c, j| {
                j * len + c * n + i
            })?;
            if let Some(dp) = dp {
                read_points(&dp, "fun_jac's df_dp", &[n, np], m, jac, |i, c, j| {
                    j * len + n * n + c * n + i
                })?;
            }
        } else {
            let mut yv = y.to_vec();
            for c in 0..n {
                let h = |j: usize| step(y[j * n + c]);
                for j in 0..m {
                    yv[j * n + c] = y[j * n + c] + h(j);
                }
                self.eval_ode(py, s, &yv, p, lambda, &mut plus)?;
                for j in 0..m {
                    yv[j * n + c] = y[j * n + c] - h(j);
                }
                self.eval_ode(py, s, &yv, p, lambda, &mut minus)?;
                for j in 0..m {
                    yv[j * n + c] = y[j * n + c];
                }
                write(jac, c, &plus, &minus, &h);
            }
            let mut pv = p.to_vec();
            for c in 0..np {
                let h = step(p[c]);
                pv[c] = p[c] + h;
                self.eval_ode(py, s, y, &pv, lambda, &mut plus)?;
                pv[c] = p[c] - h;
                self.eval_ode(py, s, y, &pv, lambda, &mut minus)?;
                pv[c] = p[c];
                write(jac, n + c, &plus, &minus, &|_| h);
            }
        }
        if self.with_lambda {
            let h = step(lambda);
            self.eval_ode(py, s, y, p, lambda + h, &mut plus)?;
            self.eval_ode(py, s, y, p, lambda - h, &mut minus)?;
            write(jac, n + np, &plus, &minus, &|_| h);
        }
        Ok(())
    }

    /// The Jacobians of G into the blocks of `jac`.
    fn eval_bc_jacobian(
        &self,
        py: Python<'_>,
        ya: &[f64],
        yb: &[f64],
        p: &[f64],
        lambda: f64,
        jac: &mut BcJacobian<'_>,
    ) -> PyResult<()> {
        let Dims { n, n_params: np } = self.dims;
        let nbc = n + np;
        let mut plus = vec![0.0; nbc];
        let mut minus = vec![0.0; nbc];
        if let Some(bc_jac) = &self.bc_jac {
            let args = vec![
                PyArray1::from_slice(py, ya).into_any(),
                PyArray1::from_slice(py, yb).into_any(),
            ];
            let out = self.call(py, bc_jac, args, p, lambda)?;
            let parts = out.cast::<PyTuple>().map_err(|_| {
                PyTypeError::new_err("`bc_jac` must return a tuple (dbc_dya, dbc_dyb[, dbc_dp])")
            })?;
            let expected = 2 + usize::from(np > 0);
            if parts.len() != expected {
                return Err(PyValueError::new_err(format!(
                    "`bc_jac` must return {expected} arrays, but returned {}",
                    parts.len()
                )));
            }
            let blocks: [(&str, usize); 3] = [("dbc_dya", n), ("dbc_dyb", n), ("dbc_dp", np)];
            for (k, (name, cols)) in blocks.iter().enumerate().take(expected) {
                let arr = as_float_array(&parts.get_item(k)?, name)?;
                check_shape(&arr, name, &[nbc, *cols])?;
                let ro = arr.readonly();
                let view = ro.as_array();
                let block = match k {
                    0 => &mut jac.dya,
                    1 => &mut jac.dyb,
                    _ => &mut jac.dp,
                };
                for i in 0..nbc {
                    for c in 0..*cols {
                        block[(i, c)] = view[[i, c]];
                    }
                }
            }
        } else {
            let mut x: Vec<f64> = ya.iter().chain(yb).chain(p).copied().collect();
            let split = 2 * n + np;
            for v in 0..split {
                let original = x[v];
                let h = step(original);
                x[v] = original + h;
                self.eval_bc(py, &x[..n], &x[n..2 * n], &x[2 * n..], lambda, &mut plus)?;
                x[v] = original - h;
                self.eval_bc(py, &x[..n], &x[n..2 * n], &x[2 * n..], lambda, &mut minus)?;
                x[v] = original;
                for i in 0..nbc {
                    let d = (plus[i] - minus[i]) / (2.0 * h);
                    if v < n {
                        jac.dya[(i, v)] = d;
                    } else if v < 2 * n {
                        jac.dyb[(i, v - n)] = d;
                    } else {
                        jac.dp[(i, v - 2 * n)] = d;
                    }
                }
            }
        }
        if self.with_lambda {
            let h = step(lambda);
            self.eval_bc(py, ya, yb, p, lambda + h, &mut plus)?;
            self.eval_bc(py, ya, yb, p, lambda - h, &mut minus)?;
            for i in 0..nbc {
                jac.dlambda[i] = (plus[i] - minus[i]) / (2.0 * h);
            }
        }
        Ok(())
    }

    /// Runs `body` with the GIL, failing at once after an earlier error and
    /// keeping a new one.
    fn with_gil(
        &self,
        body: impl FnOnce(Python<'_>) -> PyResult<()>,
    ) -> Result<(), bvp_core::ProblemError> {
        self.check_poisoned()?;
        Python::attach(|py| body(py).map_err(|e| self.fail(py, e)))
    }
}

/// `value` as a float64 array (lists and integer arrays converted), with a
/// TypeError naming `what` when it cannot be.
fn as_float_array<'py>(
    value: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let py = value.py();
    let numpy = py.import("numpy")?;
    let arr = numpy
        .call_method1("asarray", (value, numpy.getattr("float64")?))
        .map_err(|e| {
            PyTypeError::new_err(format!(
                "`{what}` must return real floating-point values: {}",
                e.value(py)
            ))
        })?;
    Ok(arr.cast_into::<PyArrayDyn<f64>>()?)
}

fn check_shape(arr: &Bound<'_, PyArrayDyn<f64>>, what: &str, expected: &[usize]) -> PyResult<()> {
    if arr.shape() != expected {
        return Err(PyValueError::new_err(format!(
            "`{what}` return is expected to have shape {}, but actually has {}",
            shape_str(expected),
            shape_str(arr.shape())
        )));
    }
    Ok(())
}

pub fn shape_str(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Reads an array of shape `leading` + (m,) into `out`, entry
/// (i[, c], j) to `at(i, c, j)`.
fn read_points(
    value: &Bound<'_, PyAny>,
    what: &str,
    leading: &[usize],
    m: usize,
    out: &mut [f64],
    at: impl Fn(usize, usize, usize) -> usize,
) -> PyResult<()> {
    let arr = as_float_array(value, what)?;
    let mut expected = leading.to_vec();
    expected.push(m);
    check_shape(&arr, what, &expected)?;
    let ro = arr.readonly();
    let view = ro.as_array();
    match leading {
        [rows] => {
            for j in 0..m {
                for i in 0..*rows {
                    out[at(i, 0, j)] = view[[i, j]];
                }
            }
        }
        [rows, cols] => {
            for j in 0..m {
                for c in 0..*cols {
                    for i in 0..*rows {
                        out[at(i, c, j)] = view[[i, c, j]];
                    }
                }
            }
        }
        _ => {
            return Err(PyValueError::new_err(format!(
                "`{what}`: {} leading dimensions, expected one or two",
                leading.len()
            )))
        }
    }
    Ok(())
}

impl BvpFunctions for PyProblem {
    fn dims(&self) -> Dims {
        self.dims
    }

    fn interval(&self) -> (f64, f64) {
        self.interval
    }

    fn ode(&self, s: f64, y: &[f64], p: &[f64], lambda: f64, f: &mut [f64]) -> Evaluated {
        self.with_gil(|py| self.eval_ode(py, &[s], y, p, lambda, f))
    }

    fn bc(&self, ya: &[f64], yb: &[f64], p: &[f64], lambda: f64, g: &mut [f64]) -> Evaluated {
        self.with_gil(|py| self.eval_bc(py, ya, yb, p, lambda, g))
    }

    fn ode_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        f: &mut [f64],
    ) -> Result<(), PointError> {
        self.with_gil(|py| self.eval_ode(py, points.s(), points.y(), p, lambda, f))
            .map_err(PointError::batch)
    }
}

impl BvpProblem for PyProblem {
    fn ode_jacobian(
        &self,
        s: f64,
        y: &[f64],
        p: &[f64],
        lambda: f64,
        mut jac: OdeJacobian<'_>,
    ) -> Evaluated {
        let Dims { n, n_params: np } = self.dims;
        let mut chunk = vec![0.0; n * (n + np + 1)];
        self.with_gil(|py| self.eval_ode_jacobian(py, &[s], y, p, lambda, &mut chunk))?;
        for c in 0..n {
            for i in 0..n {
                jac.dy[(i, c)] = chunk[c * n + i];
            }
        }
        for c in 0..np {
            for i in 0..n {
                jac.dp[(i, c)] = chunk[n * n + c * n + i];
            }
        }
        jac.dlambda.copy_from_slice(&chunk[n * (n + np)..]);
        Ok(())
    }

    fn bc_jacobian(
        &self,
        ya: &[f64],
        yb: &[f64],
        p: &[f64],
        lambda: f64,
        mut jac: BcJacobian<'_>,
    ) -> Evaluated {
        self.with_gil(|py| self.eval_bc_jacobian(py, ya, yb, p, lambda, &mut jac))
    }

    fn ode_jacobian_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        jac: &mut [f64],
    ) -> Result<(), PointError> {
        self.with_gil(|py| self.eval_ode_jacobian(py, points.s(), points.y(), p, lambda, jac))
            .map_err(PointError::batch)
    }

    fn ode_ds_batch(
        &self,
        points: Points<'_>,
        p: &[f64],
        lambda: f64,
        out: &mut [f64],
    ) -> Result<(), PointError> {
        ode_ds_central_difference(&points, out, |s, f| {
            self.with_gil(|py| self.eval_ode(py, s, points.y(), p, lambda, f))
                .map_err(PointError::batch)
        })
    }
}
