//! A traced branch as Python sees it: its points as dictionaries whose
//! solutions are interpolants, and the same JSON files as the Rust side
//! ([`Branch::to_json`], [`Branch::read_json`], [`Branch::write_json`]).

use std::path::PathBuf;

use continuation::{Branch, BranchPoint};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::solution::Interpolant;

/// The Rust branch behind `contbvp.Branch`.
#[pyclass(frozen, module = "contbvp")]
pub struct RustBranch {
    pub branch: Branch,
}

/// A point kind's name as the branch file writes it ("Regular", "Fold",
/// "Lambda", "Monitor", and any kind the continuation crate adds).
fn kind_name<T: serde::Serialize + std::fmt::Debug>(kind: &T) -> String {
    match serde_json::to_value(kind) {
        Ok(serde_json::Value::String(name)) => name,
        _ => format!("{kind:?}"),
    }
}

fn point_dict<'py>(
    py: Python<'py>,
    point: &BranchPoint,
    monitor_names: &[String],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kind", kind_name(&point.kind))?;
    d.set_item("index", point.index)?;
    d.set_item("lam", point.lambda)?;
    d.set_item("sigma", point.sigma)?;
    d.set_item("tau", point.tau)?;
    let monitors = PyDict::new(py);
    for (name, value) in monitor_names.iter().zip(&point.monitors) {
        monitors.set_item(name, value)?;
    }
    d.set_item("monitors", monitors)?;
    d.set_item("newton_iterations", point.newton_iterations)?;
    d.set_item("substeps", point.substeps)?;
    d.set_item("seconds", point.seconds)?;
    d.set_item("determinant_sign", point.diagnostics.determinant_sign)?;
    d.set_item(
        "sol",
        Interpolant {
            solution: point.solution.clone(),
        },
    )?;
    Ok(d)
}

#[pymethods]
impl RustBranch {
    /// The branch in `text` (JSON as `Branch::to_json` writes it), validated.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Branch::from_json(text)
            .map(|branch| Self { branch })
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The branch file at `path`, validated.
    #[staticmethod]
    fn read_json(path: PathBuf) -> PyResult<Self> {
        Branch::read_json(&path)
            .map(|branch| Self { branch })
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    fn to_json(&self) -> PyResult<String> {
        self.branch
            .to_json()
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    fn write_json(&self, path: PathBuf) -> PyResult<()> {
        self.branch
            .write_json(&path)
            .map_err(|e| PyOSError::new_err(e.to_string()))
    }

    fn to_csv(&self) -> String {
        self.branch.to_csv()
    }

    #[getter]
    fn monitor_names(&self) -> Vec<String> {
        self.branch.monitor_names.clone()
    }

    /// The regular points, in order.
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let names = &self.branch.monitor_names;
        self.branch
            .points
            .iter()
            .map(|p| point_dict(py, p, names))
            .collect()
    }

    /// The located special points, in the order found.
    fn special<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let names = &self.branch.monitor_names;
        self.branch
            .special
            .iter()
            .map(|p| point_dict(py, p, names))
            .collect()
    }

    /// Pairs of consecutive regular points between which the sign of the
    /// bordered Newton determinant changed (a branch point lies between).
    fn determinant_changes(&self) -> Vec<(usize, usize)> {
        self.branch.determinant_changes()
    }
}
