//! Inverse dynamics (with the share of every body group) and forward dynamics, one state or many.

use nalgebra::Vector6;
use pardyn::{
    Workspace, forward_dynamics_fast, inverse_dynamics as library_breakdown, inverse_dynamics_fast,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{Rows, Slab, into_out, map_rows, out6, output, shape_of, single6, vector6};
use crate::errors;
use crate::kinematics::states;
use crate::model::PyModel;

/// The external wrench argument: none, one [F; M] for every row, or one per row.
fn wrench_rows<'py>(py: Python<'py>, w: Option<&Bound<'py, PyAny>>, x: &Slab) -> PyResult<Option<Rows<'py>>> {
    let Some(w) = w else { return Ok(None) };
    let rows = Rows::new(w, "wrench", 6)?;
    let s = rows.slab();
    if !(s.single || (s.n == x.n && !x.single)) {
        return Err(errors::input(py, format!("`wrench` must have shape (6,) or ({}, 6)", x.n)));
    }
    Ok(Some(rows))
}

/// The wrench of row `r`.
fn wrench_at(w: Option<Slab>, r: usize) -> Option<Vector6<f64>> {
    w.map(|w| vector6(w.row_or_only(r)))
}

/// Inverse dynamics (eq. 27): the actuator forces τ (N, or N·m for 6-RUS) that give the pose
/// acceleration `x_ddot` at pose `x` and rate `x_dot` (m, rad, m/s, rad/s, m/s², rad/s²) under
/// the external `wrench` [F; M] on the platform (N, N·m, in {B} at P; shape (6,) for every row,
/// or one per row). Each state has shape (6,) or (N, 6); τ has the same shape. Many states run in
/// parallel without the GIL.
///
/// With `breakdown=True` it returns a dict of arrays of τ's shape: `tau`, and the shares that
/// add up to it: `platform`, the type's leg body groups (`Model.groups`), `gravity`, `wrench` and,
/// with friction, `friction`.
///
/// `out`, a float64 array of τ's shape in C order, receives τ in place of a new array (no
/// allocation in a control loop); it is returned.
#[pyfunction]
#[pyo3(signature = (model, x, x_dot, x_ddot, wrench = None, breakdown = false, out = None))]
pub fn inverse_dynamics<'py>(
    py: Python<'py>,
    model: &PyModel,
    x: &Bound<'py, PyAny>,
    x_dot: &Bound<'py, PyAny>,
    x_ddot: &Bound<'py, PyAny>,
    wrench: Option<&Bound<'py, PyAny>>,
    breakdown: bool,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    if let (false, None, Some(a), Some(b), Some(c)) =
        (breakdown, wrench, single6(x), single6(x_dot), single6(x_ddot))
    {
        let tau = inverse_dynamics_fast(&model.inner, &a.into(), &b.into(), &c.into(), None);
        return out6(py, out, &tau.map_err(|e| errors::to_py(py, &e, None))?);
    }
    if breakdown && out.is_some() {
        return Err(errors::input(py, "`out` receives τ alone: give it without `breakdown`".into()));
    }
    let rows = states(py, [("x", x), ("x_dot", x_dot), ("x_ddot", x_ddot)])?;
    let [x, xd, xdd] = [rows[0].slab(), rows[1].slab(), rows[2].slab()];
    let w = wrench_rows(py, wrench, &x)?;
    let w = w.as_ref().map(Rows::slab);
    let m = &*model.inner;
    if !breakdown {
        let data = map_rows(py, x.n, x.single, 6, |r, o| {
            let (a, b, c) = (vector6(x.row(r)), vector6(xd.row(r)), vector6(xdd.row(r)));
            let tau = inverse_dynamics_fast(m, &a, &b, &c, wrench_at(w, r).as_ref())?;
            o.copy_from_slice(tau.as_slice());
            Ok(())
        })?;
        let (n, single) = (x.n, x.single);
        drop(rows); // `out` may be one of the inputs
        return into_out(py, out, data, &shape_of(n, single, &[6]), |d| {
            output(py, d, n, single, &[6]).into_any()
        });
    }
    let names: Vec<&str> = ["tau"]
        .into_iter()
        .chain(pardyn::ActuatorForces::<f64>::default().shares(m).map(|(n, _)| n))
        .collect();
    let width = 6 * names.len();
    // Made once (it solves home's kinematics) and copied per row: plain stack data.
    let fresh = Workspace::<f64>::new(m);
    let out = map_rows(py, x.n, x.single, width, |r, o| {
        let mut ws = fresh;
        let (a, b, c) = (vector6(x.row(r)), vector6(xd.row(r)), vector6(xdd.row(r)));
        let f = library_breakdown(m, &mut ws, &a, &b, &c, wrench_at(w, r).as_ref())?;
        o[..6].copy_from_slice(f.tau.as_slice());
        for (k, (_, share)) in f.shares(m).enumerate() {
            o[6 * (k + 1)..6 * (k + 2)].copy_from_slice(share.as_slice());
        }
        Ok(())
    })?;
    let d = PyDict::new(py);
    for (k, name) in names.iter().enumerate() {
        let column: Vec<f64> =
            out.chunks(width).flat_map(|row| row[6 * k..6 * (k + 1)].iter().copied()).collect();
        d.set_item(*name, output(py, column, x.n, x.single, &[6]))?;
    }
    Ok(d.into_any())
}

/// Forward dynamics: the pose acceleration ẍ (m/s², rad/s²) at pose `x` and rate `x_dot` under
/// actuator forces `tau` (N, or N·m for 6-RUS, less the model's friction) and the external
/// `wrench` (as in `inverse_dynamics`). Shapes (6,) or (N, 6). `out` as in `inverse_dynamics`.
#[pyfunction]
#[pyo3(signature = (model, x, x_dot, tau, wrench = None, out = None))]
pub fn forward_dynamics<'py>(
    py: Python<'py>,
    model: &PyModel,
    x: &Bound<'py, PyAny>,
    x_dot: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
    wrench: Option<&Bound<'py, PyAny>>,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    if let (None, Some(a), Some(b), Some(c)) = (wrench, single6(x), single6(x_dot), single6(tau)) {
        let x_ddot = forward_dynamics_fast(&model.inner, &a.into(), &b.into(), &c.into(), None);
        return out6(py, out, &x_ddot.map_err(|e| errors::to_py(py, &e, None))?);
    }
    let rows = states(py, [("x", x), ("x_dot", x_dot), ("tau", tau)])?;
    let [x, xd, tau] = [rows[0].slab(), rows[1].slab(), rows[2].slab()];
    let w = wrench_rows(py, wrench, &x)?;
    let w = w.as_ref().map(Rows::slab);
    let m = &*model.inner;
    let data = map_rows(py, x.n, x.single, 6, |r, o| {
        let (a, b, c) = (vector6(x.row(r)), vector6(xd.row(r)), vector6(tau.row(r)));
        o.copy_from_slice(forward_dynamics_fast(m, &a, &b, &c, wrench_at(w, r).as_ref())?.as_slice());
        Ok(())
    })?;
    let (n, single) = (x.n, x.single);
    drop(rows); // `out` may be one of the inputs
    into_out(py, out, data, &shape_of(n, single, &[6]), |d| output(py, d, n, single, &[6]).into_any())
}
