//! The regressor τ = Y π, the standard parameters π of a model, exciting trajectories, and the
//! identification of a robot's parameters from its log.

use numpy::PyArray1;
use pardyn::identification::{
    ExciteError, ExciteSettings, ForceTiming, IdentificationError, Log, Settings, check_search_size,
    excite as library_excite, identify as library_identify, model_with_parameters, names, prepare,
    regressor as library_regressor, standard_parameters,
};
use pardyn::trajectory::sampled;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{Rows, flat, map_rows, output, vector6};
use crate::errors;
use crate::kinematics::states;
use crate::model::PyModel;

/// The names of the standard parameters π, in the order of the regressor's columns: the
/// platform's ten inertial parameters about P, each leg body's, then the friction terms.
#[pyfunction]
pub fn parameter_names(model: &PyModel) -> Vec<String> {
    names(model.inner.kind())
}

/// The model's standard parameters π (SI units), shape (P,).
#[pyfunction]
pub fn parameters<'py>(py: Python<'py>, model: &PyModel) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, standard_parameters(&model.inner).as_slice().to_vec())
}

/// The model with standard parameters `pi` (shape (P,)) in place of its own.
#[pyfunction]
pub fn with_parameters(py: Python<'_>, model: &PyModel, pi: Vec<f64>) -> PyResult<PyModel> {
    let want = names(model.inner.kind()).len();
    if pi.len() != want {
        return Err(errors::input(py, format!("`pi` has {} parameters; this type has {want}", pi.len())));
    }
    model_with_parameters(&model.inner, &pi)
        .map(|m| PyModel { inner: std::sync::Arc::new(m) })
        .map_err(|e| errors::to_py(py, &e, None))
}

/// The regressor Y at states (x, ẋ, ẍ) (shapes (6,) or (N, 6)): τ = Y π + τ_w, with π the
/// standard parameters (`parameters`) and τ_w the wrench's share. Y has shape (6, P) for one
/// state, else (N, 6, P).
#[pyfunction]
pub fn regressor<'py>(
    py: Python<'py>,
    model: &PyModel,
    x: &Bound<'py, PyAny>,
    x_dot: &Bound<'py, PyAny>,
    x_ddot: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let rows = states(py, [("x", x), ("x_dot", x_dot), ("x_ddot", x_ddot)])?;
    let [x, xd, xdd] = [rows[0].slab(), rows[1].slab(), rows[2].slab()];
    let m = &*model.inner;
    let p = names(m.kind()).len();
    let out = map_rows(py, x.n, x.single, 6 * p, |r, o| {
        let y = library_regressor(m, &vector6(x.row(r)), &vector6(xd.row(r)), &vector6(xdd.row(r)), None)?.y;
        for i in 0..6 {
            for j in 0..p {
                o[i * p + j] = y[(i, j)];
            }
        }
        Ok(())
    })?;
    Ok(output(py, out, x.n, x.single, &[6, p]).into_any())
}

fn identification_error(py: Python<'_>, e: IdentificationError) -> PyErr {
    match e {
        IdentificationError::Setting(s) => errors::input(py, s),
        other => errors::raise(py, "IdentificationError", other.to_string(), None, None),
    }
}

/// Identifies the robot's parameters from its log: times `t` (s, uniform), encoder positions
/// `q` (N, 6) and actuator forces `tau` (N, 6), optionally the platform's measured `wrench`
/// (N, 6), starting from the `model`'s nominal parameters (as `pardyn identify`). `forces` is
/// `"held"` (commands held between samples) or `"sampled"`; `cutoff` (Hz) and `order` set the
/// zero-phase Butterworth filter.
///
/// Returns a dict: `model` (the identified, physically consistent `Model`), `nominal` and
/// `identified` (standard parameters), `base` (a list of dicts per base parameter: expression,
/// unit, nominal, estimate, std, determined), `residual_rms` (6,) and `clamped` (friction terms
/// the fit holds at zero, which an unconstrained fit makes negative).
#[pyfunction]
#[pyo3(signature = (model, t, q, tau, wrench = None, *, forces = "held", cutoff = 20.0, order = None))]
pub fn identify<'py>(
    py: Python<'py>,
    model: &PyModel,
    t: Vec<f64>,
    q: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
    wrench: Option<&Bound<'py, PyAny>>,
    forces: &str,
    cutoff: f64,
    order: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let order = crate::arrays::count(order, "order", 4, 1)?;
    let (q, tau) = (Rows::new(q, "q", 6)?, Rows::new(tau, "tau", 6)?);
    let (q, tau) = (q.slab(), tau.slab());
    crate::arrays::same_shape(py, &[("q", q), ("tau", tau)])?;
    if t.len() != q.n {
        return Err(errors::input(py, format!("`t` has {} times for {} rows", t.len(), q.n)));
    }
    let wrench = match wrench {
        Some(w) => {
            let w = Rows::new(w, "wrench", 6)?;
            crate::arrays::same_shape(py, &[("q", q), ("wrench", w.slab())])?;
            Some(w.slab().vectors())
        }
        None => None,
    };
    let forces = match forces {
        "held" => ForceTiming::Held,
        "sampled" => ForceTiming::Sampled,
        other => return Err(errors::input(py, format!("no force timing `{other}` (held, sampled)"))),
    };
    let log = Log { t, q: q.vectors(), tau: tau.vectors(), wrench };
    let settings = Settings { cutoff, order, forces, ..Settings::default() };
    let nominal = model.inner.clone();
    let result = py
        .detach(|| prepare(&nominal, &log, &settings).and_then(|s| library_identify(&nominal, s)))
        .map_err(|e| identification_error(py, e))?;
    let d = PyDict::new(py);
    d.set_item("model", PyModel { inner: std::sync::Arc::new(result.model.clone()) })?;
    d.set_item("nominal", PyArray1::from_vec(py, result.nominal.as_slice().to_vec()))?;
    d.set_item("identified", PyArray1::from_vec(py, result.identified.as_slice().to_vec()))?;
    let base = pyo3::types::PyList::empty(py);
    for e in &result.estimates {
        let b = PyDict::new(py);
        b.set_item("expression", &e.expression)?;
        b.set_item("unit", e.unit)?;
        b.set_item("nominal", e.nominal)?;
        b.set_item("estimate", e.estimate)?;
        b.set_item("std", e.std)?;
        b.set_item("determined", e.determined)?;
        base.append(b)?;
    }
    d.set_item("base", base)?;
    d.set_item("residual_rms", PyArray1::from_slice(py, result.residual_rms.as_slice()))?;
    d.set_item("clamped", result.clamped.clone())?;
    Ok(d)
}

/// An exciting trajectory for identifying `model` (as `pardyn excite`): a Fourier series of
/// `harmonics` harmonics per pose coordinate with period `period` (s), within `amplitude` (a
/// fraction, in (0, 1]) of the task workspace, inside the strokes and under `speed_limit`
/// (m/s or rad/s) and `force_limit` (N or N·m, the nominal model's forces), chosen among
/// `candidates` random ones (and twice as many refinements of the best) for the condition number
/// of the stacked base regressor; `seed` fixes the search.
///
/// Returns a dict: `t`, `x`, `x_dot`, `x_ddot` sampled at `rate` Hz over `periods` periods
/// (exact derivatives of the series; `simulate` follows it), `condition`, `peak_speed`,
/// `peak_force` and `feasible` (the candidates that met every limit). More than 100 harmonics,
/// 10,000 candidates or 10 million samples are refused (an `InputError`) unless `allow_large`.
#[pyfunction]
#[pyo3(signature = (model, *, period = 10.0, harmonics = None, periods = None, amplitude = 0.8, speed_limit = None,
    force_limit = None, candidates = None, seed = None, rate = 1000.0, allow_large = false))]
pub fn excite<'py>(
    py: Python<'py>,
    model: &PyModel,
    period: f64,
    harmonics: Option<&Bound<'py, PyAny>>,
    periods: Option<&Bound<'py, PyAny>>,
    amplitude: f64,
    speed_limit: Option<f64>,
    force_limit: Option<f64>,
    candidates: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    rate: f64,
    allow_large: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let seed = crate::arrays::count(seed, "seed", 1, 0)? as u64;
    let harmonics = crate::arrays::count(harmonics, "harmonics", 5, 1)?;
    let periods = crate::arrays::count(periods, "periods", 2, 1)?;
    let candidates = crate::arrays::count(candidates, "candidates", 100, 1)?;
    if !(rate.is_finite() && rate > 0.0) || periods == 0 {
        return Err(errors::input(
            py,
            format!("`rate` must be positive and `periods` at least 1; got {rate} and {periods}"),
        ));
    }
    for (name, v) in [("speed_limit", speed_limit), ("force_limit", force_limit)] {
        if v.is_some_and(|v| !(v.is_finite() && v > 0.0)) {
            return Err(errors::input(py, format!("`{name}` must be a positive number")));
        }
    }
    check_search_size(harmonics, candidates, allow_large).map_err(|e| errors::input(py, e.to_string()))?;
    pardyn::trajectory::check_samples(period * periods as f64, rate, allow_large)
        .map_err(|e| errors::to_py(py, &e, None))?;
    let settings = ExciteSettings {
        period,
        harmonics,
        amplitude,
        speed_limit,
        force_limit,
        candidates,
        refinements: 2 * candidates,
        seed,
    };
    let m = model.inner.clone();
    let mut found = py.detach(|| library_excite(&m, &settings)).map_err(|e| match e {
        ExciteError::Setting(s) => errors::input(py, s),
        other => errors::raise(py, "IdentificationError", other.to_string(), None, None),
    })?;
    found.trajectory.duration = periods as f64 * period;
    let samples: Vec<_> = sampled(&found.trajectory, rate).collect();
    let n = samples.len();
    let d = PyDict::new(py);
    d.set_item("t", PyArray1::from_vec(py, samples.iter().map(|(t, _)| *t).collect()))?;
    type Part = fn(&pardyn::trajectory::Sample) -> nalgebra::Vector6<f64>;
    let parts: [(&str, Part); 3] = [("x", |s| s.x), ("x_dot", |s| s.x_dot), ("x_ddot", |s| s.x_ddot)];
    for (name, part) in parts {
        let data = flat(samples.iter().map(|(_, s)| part(s)));
        d.set_item(name, output(py, data, n, false, &[6]))?;
    }
    d.set_item("condition", found.condition)?;
    d.set_item("peak_speed", found.peak_speed)?;
    d.set_item("peak_force", found.peak_force)?;
    d.set_item("feasible", found.feasible)?;
    Ok(d)
}

/// Adds the functions of this module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(parameter_names, m)?)?;
    m.add_function(wrap_pyfunction!(parameters, m)?)?;
    m.add_function(wrap_pyfunction!(with_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(regressor, m)?)?;
    m.add_function(wrap_pyfunction!(identify, m)?)?;
    m.add_function(wrap_pyfunction!(excite, m)?)?;
    Ok(())
}
