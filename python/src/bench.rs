//! Timers of the Rust calls themselves, inside the extension (the same compiled code and the
//! same machine as the Python calls they are compared with, no Python in the loop), for the
//! benchmark script `python/bench.py`.

use std::time::Instant;

use pardyn::dynamics::batch::{Query, inverse_dynamics_batch};
use pardyn::inverse_dynamics_fast;
use pyo3::prelude::*;

use crate::arrays::vector6;
use crate::errors;
use crate::kinematics::states;
use crate::model::PyModel;

/// The states as the library's batch takes them, copied into Rust memory.
fn queries(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    x_dot: &Bound<'_, PyAny>,
    x_ddot: &Bound<'_, PyAny>,
) -> PyResult<Vec<Query>> {
    let rows = states(py, [("x", x), ("x_dot", x_dot), ("x_ddot", x_ddot)])?;
    let [a, b, c] = [rows[0].slab(), rows[1].slab(), rows[2].slab()];
    Ok((0..a.n).map(|r| (vector6(a.row(r)), vector6(b.row(r)), vector6(c.row(r)))).collect())
}

/// Seconds per call of the library's parallel batch (`inverse_dynamics_batch`) on the states
/// given, the queries and the output already in Rust memory: the median of `rounds` calls.
#[pyfunction]
pub fn rust_batch_seconds(
    py: Python<'_>,
    model: &PyModel,
    x: &Bound<'_, PyAny>,
    x_dot: &Bound<'_, PyAny>,
    x_ddot: &Bound<'_, PyAny>,
    rounds: &Bound<'_, PyAny>,
) -> PyResult<f64> {
    let rounds = crate::arrays::count(Some(rounds), "rounds", 1, 1)?;
    let queries = queries(py, x, x_dot, x_ddot)?;
    let mut out = vec![nalgebra::Vector6::zeros(); queries.len()];
    let m = &*model.inner;
    let mut times = Vec::with_capacity(rounds.max(1));
    for _ in 0..rounds.max(1) {
        let t = Instant::now();
        py.detach(|| inverse_dynamics_batch(m, &queries, &mut out))
            .map_err(|e| errors::to_py(py, &e, None))?;
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

/// Seconds per call of one inverse dynamics (`inverse_dynamics_fast`) in Rust, cycling through
/// the states given, over `calls` calls.
#[pyfunction]
pub fn rust_single_seconds(
    py: Python<'_>,
    model: &PyModel,
    x: &Bound<'_, PyAny>,
    x_dot: &Bound<'_, PyAny>,
    x_ddot: &Bound<'_, PyAny>,
    calls: &Bound<'_, PyAny>,
) -> PyResult<f64> {
    let calls = crate::arrays::count(Some(calls), "calls", 1, 1)?;
    let queries = queries(py, x, x_dot, x_ddot)?;
    if queries.is_empty() {
        return Err(errors::input(py, "give at least one state".into()));
    }
    let m = &*model.inner;
    let t = Instant::now();
    let mut sink = 0.0;
    for k in 0..calls {
        let (x, xd, xdd) = &queries[k % queries.len()];
        sink += inverse_dynamics_fast(m, x, xd, xdd, None).map_err(|e| errors::to_py(py, &e, None))?[0];
    }
    std::hint::black_box(sink);
    Ok(t.elapsed().as_secs_f64() / calls.max(1) as f64)
}

/// Adds the timers (as `pardyn._pardyn.rust_batch_seconds` and `rust_single_seconds`).
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(rust_batch_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(rust_single_seconds, m)?)?;
    Ok(())
}
