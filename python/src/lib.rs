//! The `contbvp._contbvp` extension: the solver and the continuation
//! behind the Python package `contbvp`, on problems whose F, G and
//! Jacobians are Python callables vectorized over points as in scipy's
//! `solve_bvp`. The package's Python layer validates the arguments and
//! shapes the results; this module does the work.

mod branch;
mod problem;
mod run;
mod solution;

use pyo3::prelude::*;

#[pymodule]
fn _contbvp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<solution::Interpolant>()?;
    m.add_class::<branch::RustBranch>()?;
    m.add_function(wrap_pyfunction!(run::solve, m)?)?;
    m.add_function(wrap_pyfunction!(run::follow, m)?)?;
    Ok(())
}
