//! pardyn for Python: the library's kinematics, dynamics, simulation, analysis and
//! identification on numpy arrays. One state is an array of shape (6,), many are (N, 6) and run
//! in parallel (rayon) with the GIL released. Errors are the exceptions of `pardyn.errors`.
//!
//! The Python package (`pardyn/`) re-exports this extension module (`pardyn._pardyn`) and adds
//! the exceptions and the Dask design sweep.

// Python-facing functions take many keyword arguments (numpy style), and `!(x >= limit)` is how
// the checks reject NaN along with values below the limit.
#![allow(clippy::too_many_arguments, clippy::neg_cmp_op_on_partial_ord)]

mod analysis;
mod arrays;
mod bench;
mod dynamics;
mod errors;
mod identification;
mod kinematics;
mod model;
mod simulate;

use pyo3::prelude::*;

#[pymodule]
fn _pardyn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::PyModel>()?;
    m.add_function(wrap_pyfunction!(model::presets, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::inverse_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::forward_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::assembly_modes, m)?)?;
    m.add_function(wrap_pyfunction!(kinematics::jacobians, m)?)?;
    m.add_function(wrap_pyfunction!(dynamics::inverse_dynamics, m)?)?;
    m.add_function(wrap_pyfunction!(dynamics::forward_dynamics, m)?)?;
    simulate::register(m)?;
    analysis::register(m)?;
    identification::register(m)?;
    bench::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
