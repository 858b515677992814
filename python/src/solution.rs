//! A solution as Python sees it: a callable interpolant, vectorized over
//! points, with the mesh, values, parameters and error estimates.

use bvp_core::{Dims, PiecewisePolynomial, Scheme, Solution, SolveStats};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The solution's interpolant: ``sol(x)`` gives y at the points ``x``
/// (shape (n,) for a scalar, (n, len(x)) for an array), ``sol(x, 1)`` its
/// derivative. Order 4 solutions interpolate with cubic, order 6 with
/// quintic Hermite polynomials.
#[pyclass(frozen, module = "contbvp")]
pub struct Interpolant {
    pub solution: Solution,
}

/// Node-major values (N+1)·n as an (n, N+1) array.
pub fn by_component<'py>(py: Python<'py>, values: &[f64], n: usize) -> PyResult<Bound<'py, PyAny>> {
    let nodes = values.len() / n.max(1);
    PyArray1::from_slice(py, values)
        .reshape([nodes, n])?
        .transpose()?
        .call_method0("copy")
}

pub fn stats_dict<'py>(py: Python<'py>, stats: &SolveStats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("newton_iterations", stats.newton_iterations)?;
    d.set_item("jacobian_evaluations", stats.jacobian_evaluations)?;
    d.set_item("factorizations", stats.factorizations)?;
    d.set_item("residual_evaluations", stats.residual_evaluations)?;
    d.set_item("seconds", stats.seconds)?;
    let history = stats
        .mesh_history
        .iter()
        .map(|m| {
            let r = PyDict::new(py);
            r.set_item("intervals", m.intervals)?;
            r.set_item("newton_iterations", m.newton_iterations)?;
            r.set_item("max_error", m.max_error)?;
            r.set_item("max_local_error", m.max_local_error)?;
            r.set_item("accepted", m.accepted)?;
            Ok(r)
        })
        .collect::<PyResult<Vec<_>>>()?;
    d.set_item("mesh_history", history)?;
    Ok(d)
}

#[pymethods]
impl Interpolant {
    /// A cubic Hermite interpolant through nodal values ``y`` (n, m) with
    /// slopes ``yp`` at the nodes ``x`` and parameters ``p``.
    #[staticmethod]
    fn hermite(
        x: Vec<f64>,
        y: PyReadonlyArrayDyn<'_, f64>,
        yp: PyReadonlyArrayDyn<'_, f64>,
        p: Vec<f64>,
    ) -> PyResult<Self> {
        let (y, yp) = (y.as_array(), yp.as_array());
        if y.ndim() != 2 || y.shape() != yp.shape() || y.shape()[1] != x.len() || x.len() < 2 {
            return Err(PyValueError::new_err(format!(
                "hermite: y {:?} and yp {:?} must both be (n, {})",
                y.shape(),
                yp.shape(),
                x.len()
            )));
        }
        let n = y.shape()[0];
        let node_major = |a: &numpy::ndarray::ArrayViewD<'_, f64>| {
            (0..x.len())
                .flat_map(|j| (0..n).map(move |i| (i, j)))
                .map(|(i, j)| a[[i, j]])
                .collect::<Vec<f64>>()
        };
        let function = PiecewisePolynomial {
            dims: Dims {
                n,
                n_params: p.len(),
            },
            y: node_major(&y),
            yp: node_major(&yp),
            ypp: Vec::new(),
            mesh: x,
            params: p,
        };
        function
            .validate(function.dims)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let intervals = function.n_intervals();
        Ok(Self {
            solution: Solution {
                scheme: Scheme::Order4,
                lambda: 0.0,
                function,
                interval_errors: vec![f64::NAN; intervals],
                parameter_errors: Vec::new(),
                max_error: f64::NAN,
                bc_residual: f64::NAN,
                verified: None,
                newton_determinant: None,
                parameter_derivative: None,
                stats: SolveStats::default(),
            },
        })
    }

    /// y (``nu=0``) or y' (``nu=1``) at ``x``.
    #[pyo3(signature = (x, nu = 0))]
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        nu: u32,
    ) -> PyResult<Bound<'py, PyAny>> {
        if nu > 1 {
            return Err(PyValueError::new_err(format!(
                "nu = {nu}: only the values (0) and first derivatives (1) are available"
            )));
        }
        let numpy = py.import("numpy")?;
        let arr = numpy
            .call_method1("asarray", (x, numpy.getattr("float64")?))?
            .cast_into::<numpy::PyArrayDyn<f64>>()?;
        let shape = arr.shape().to_vec();
        let ro = arr.readonly();
        let points: Vec<f64> = ro.as_array().iter().copied().collect();
        let n = self.solution.dims().n;
        let mut out = vec![0.0; n * points.len()];
        for (j, &s) in points.iter().enumerate() {
            let at = &mut out[j * n..(j + 1) * n];
            if nu == 0 {
                self.solution.eval_into(s, at);
            } else {
                self.solution.eval_derivative_into(s, at);
            }
        }
        let values = PyArray1::from_vec(py, out).reshape([points.len(), n])?;
        let mut result_shape = vec![n];
        result_shape.extend_from_slice(&shape);
        values
            .transpose()?
            .call_method1("reshape", (result_shape,))?
            .call_method0("copy")
    }

    /// The mesh nodes, shape (m,).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.solution.mesh())
    }

    /// The values at the nodes, shape (n, m).
    #[getter]
    fn y<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        by_component(py, &self.solution.function.y, self.solution.dims().n)
    }

    /// The derivatives at the nodes, shape (n, m).
    #[getter]
    fn yp<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        by_component(py, &self.solution.function.yp, self.solution.dims().n)
    }

    /// The unknown parameters, shape (k,).
    #[getter]
    fn p<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.solution.params())
    }

    /// The continuation parameter λ of the solution.
    #[getter]
    fn lam(&self) -> f64 {
        self.solution.lambda
    }

    /// The scaled error estimate (1 = the tolerance): the verified global
    /// error under error control "error", the largest residual indicator
    /// under "residual".
    #[getter]
    fn max_error(&self) -> f64 {
        self.solution.max_error
    }

    /// The estimated absolute error of each unknown parameter, shape
    /// (k,): the mesh-halving estimate of the verification (error control
    /// "error"); empty when none ran.
    #[getter]
    fn parameter_errors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.solution.parameter_errors)
    }

    /// The max norm of the boundary residual.
    #[getter]
    fn bc_residual(&self) -> f64 {
        self.solution.bc_residual
    }

    /// The scaled local error indicator of each interval, shape (m − 1,).
    #[getter]
    fn interval_errors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.solution.interval_errors)
    }

    /// The collocation order, 4 or 6.
    #[getter]
    fn order(&self) -> usize {
        self.solution.scheme.order()
    }

    /// The solver's work: iterations, evaluations, meshes, seconds.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        stats_dict(py, &self.solution.stats)
    }

    /// The number of components n.
    #[getter]
    fn n(&self) -> usize {
        self.solution.dims().n
    }

    fn __repr__(&self) -> String {
        format!(
            "<contbvp interpolant: n = {}, {} nodes on [{}, {}], order {}>",
            self.solution.dims().n,
            self.solution.mesh().len(),
            self.solution.interval().0,
            self.solution.interval().1,
            self.solution.scheme.order()
        )
    }
}
