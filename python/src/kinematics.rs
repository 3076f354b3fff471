//! Inverse and forward kinematics, every assembly mode, and the Jacobians.

use nalgebra::Vector6;
use numpy::{PyArray1, PyArrayDyn};
use pardyn::kinematics::assembly::assembly_modes as library_assembly_modes;
use pardyn::kinematics::{ForwardKinematicsOptions, forward_kinematics_from};
use pardyn::{PoseKinematics, inverse_kinematics as library_ik};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{Rows, array6, map_rows, output, same_shape, single6, vector6};
use crate::errors;
use crate::model::PyModel;

/// Inverse kinematics: the actuator coordinates q (m, or rad for 6-RUS) of pose x = [x, y, z,
/// ψ, θ, φ] (m, rad). `x` has shape (6,) or (N, 6); q has the same shape. Raises
/// `UnreachableError`, `OutsideStrokeError` or a `SingularityError` naming the leg (and the row).
#[pyfunction]
pub fn inverse_kinematics<'py>(
    py: Python<'py>,
    model: &PyModel,
    x: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    if let Some(one) = single6(x) {
        return library_ik(&*model.inner, &one.into())
            .map(|q| array6(py, &q))
            .map_err(|e| errors::to_py(py, &e, None));
    }
    let x = Rows::new(x, "x", 6)?;
    let x = x.slab();
    let m = &*model.inner;
    let out = map_rows(py, x.n, x.single, 6, |r, o| {
        o.copy_from_slice(library_ik(m, &vector6(x.row(r)))?.as_slice());
        Ok(())
    })?;
    Ok(output(py, out, x.n, x.single, &[6]).into_any())
}

/// Forward kinematics: the pose x (m, rad) with actuator coordinates q, by Newton's method from
/// `guess` (default: the home pose; shape (6,) or the shape of q), converged to `tolerance` in q.
/// The solution is the assembly mode Newton reaches (`assembly_modes` gives them all).
#[pyfunction]
#[pyo3(signature = (model, q, guess = None, tolerance = 1e-12, max_iterations = None))]
pub fn forward_kinematics<'py>(
    py: Python<'py>,
    model: &PyModel,
    q: &Bound<'py, PyAny>,
    guess: Option<&Bound<'py, PyAny>>,
    tolerance: f64,
    max_iterations: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let max_iterations = crate::arrays::count(max_iterations, "max_iterations", 50, 1)?;
    let q = Rows::new(q, "q", 6)?;
    let q = q.slab();
    let guess = guess.map(|g| Rows::new(g, "guess", 6)).transpose()?;
    let guess = guess.as_ref().map(Rows::slab);
    if let Some(g) = &guess
        && !(g.single || (g.n == q.n && !q.single))
    {
        return Err(errors::input(py, format!("`guess` must have shape (6,) or ({}, 6)", q.n)));
    }
    if !(tolerance > 0.0) {
        return Err(errors::input(py, format!("`tolerance` must be positive; it is {tolerance}")));
    }
    let m = &*model.inner;
    let options = ForwardKinematicsOptions { tolerance, max_iterations };
    let home = m.home_pose();
    let out = map_rows(py, q.n, q.single, 6, |r, o| {
        let start = guess.map_or(home, |g| vector6(g.row_or_only(r)));
        o.copy_from_slice(forward_kinematics_from(m, &vector6(q.row(r)), &start, &options)?.as_slice());
        Ok(())
    })?;
    Ok(output(py, out, q.n, q.single, &[6]))
}

/// Every assembly mode at actuator coordinates q (shape (6,)): a dict of `x` (M, 6), the real
/// solutions (m, rad), `branch_ok` (M,) (every leg's elbow matches the model, so that inverse
/// kinematics gives q back), `condition` (M,) (the conditioning index) and `residual` (M,)
/// (max |q(x) − q| of the 6-6 platform, m). Home's mode comes first where it is among them.
#[pyfunction]
pub fn assembly_modes<'py>(py: Python<'py>, model: &PyModel, q: [f64; 6]) -> PyResult<Bound<'py, PyDict>> {
    let m = model.inner.clone();
    let q = Vector6::from(q);
    let (modes, _) = py.detach(|| library_assembly_modes(&m, &q)).map_err(|e| errors::to_py(py, &e, None))?;
    let d = PyDict::new(py);
    let x: Vec<f64> = modes.iter().flat_map(|a| a.x.iter().copied()).collect();
    d.set_item("x", output(py, x, modes.len(), false, &[6]))?;
    let branch: Vec<bool> = modes.iter().map(|a| a.branch_ok).collect();
    d.set_item("branch_ok", PyArray1::from_vec(py, branch))?;
    let condition: Vec<f64> = modes.iter().map(|a| a.condition).collect();
    d.set_item("condition", PyArray1::from_vec(py, condition))?;
    let residual: Vec<f64> = modes.iter().map(|a| a.assembly.residual).collect();
    d.set_item("residual", PyArray1::from_vec(py, residual))?;
    Ok(d)
}

/// A float64 array of any shape.
type Array<'py> = Bound<'py, PyArrayDyn<f64>>;

/// The Jacobians at pose x: `(j_c, j_e)`, with q̇ = J_C [v; ω] (v, ω the platform's velocity
/// and angular velocity in {B}) and q̇ = J_E ẋ (eqs. 5–6). Shape (6, 6) each for one pose, else
/// (N, 6, 6).
#[pyfunction]
pub fn jacobians<'py>(
    py: Python<'py>,
    model: &PyModel,
    x: &Bound<'py, PyAny>,
) -> PyResult<(Array<'py>, Array<'py>)> {
    let x = Rows::new(x, "x", 6)?;
    let x = x.slab();
    let m = &*model.inner;
    let out = map_rows(py, x.n, x.single, 72, |r, o| {
        let pk = PoseKinematics::new(m, &vector6(x.row(r)))?;
        // Row-major, as numpy reads them.
        for (k, j) in [pk.j_c, pk.j_e()].iter().enumerate() {
            for i in 0..6 {
                for c in 0..6 {
                    o[36 * k + 6 * i + c] = j[(i, c)];
                }
            }
        }
        Ok(())
    })?;
    let (mut j_c, mut j_e) = (Vec::with_capacity(36 * x.n), Vec::with_capacity(36 * x.n));
    for row in out.chunks(72) {
        j_c.extend_from_slice(&row[..36]);
        j_e.extend_from_slice(&row[36..]);
    }
    Ok((output(py, j_c, x.n, x.single, &[6, 6]), output(py, j_e, x.n, x.single, &[6, 6])))
}

/// The three state arrays of a dynamics call (x, ẋ and ẍ or τ), checked to agree in shape.
pub fn states<'py>(py: Python<'py>, named: [(&str, &Bound<'py, PyAny>); 3]) -> PyResult<[Rows<'py>; 3]> {
    let [a, b, c] = named;
    let rows = [Rows::new(a.1, a.0, 6)?, Rows::new(b.1, b.0, 6)?, Rows::new(c.1, c.0, 6)?];
    same_shape(py, &[(a.0, rows[0].slab()), (b.0, rows[1].slab()), (c.0, rows[2].slab())])?;
    Ok(rows)
}
