//! Conditioning, capabilities, the workspace and a design's metrics.

use nalgebra::Vector3;
use numpy::PyArray1;
use pardyn::PoseKinematics;
use pardyn::analysis::sweep::metrics;
use pardyn::analysis::workspace::{self as library_workspace, cone_orientations};
use pardyn::analysis::{
    ActuatorLimits, Criteria, Extreme, capability as library_capability, conditioning as library_conditioning,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{Rows, flat, map_rows, output, vector6};
use crate::errors;
use crate::model::PyModel;

/// The conditioning of poses `x` ((6,) or (N, 6)): a dict of `condition` (κ of J_C D, D scaling
/// the angular columns by the characteristic length ℓ), `line_condition` (κ of the legs' unit
/// lines of action, the Type-II measure), `leg_measure` (μ_i per leg, the Type-I measure: 1 far
/// from the leg's singularity, 0 at it) and `characteristic_length` (ℓ, m). Raises where the pose
/// is unreachable or singular.
#[pyfunction]
pub fn conditioning<'py>(
    py: Python<'py>,
    model: &PyModel,
    x: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let x = Rows::new(x, "x", 6)?;
    let x = x.slab();
    let m = &*model.inner;
    let out = map_rows(py, x.n, x.single, 8, |r, o| {
        let c = library_conditioning(m, &PoseKinematics::new(m, &vector6(x.row(r)))?);
        o[0] = c.condition;
        o[1] = c.line_condition;
        o[2..].copy_from_slice(&c.leg_measure);
        Ok(())
    })?;
    let d = PyDict::new(py);
    let column = |k: usize| -> Vec<f64> { out.chunks(8).map(|row| row[k]).collect() };
    d.set_item("condition", output(py, column(0), x.n, x.single, &[]))?;
    d.set_item("line_condition", output(py, column(1), x.n, x.single, &[]))?;
    let legs: Vec<f64> = out.chunks(8).flat_map(|row| row[2..].iter().copied()).collect();
    d.set_item("leg_measure", output(py, legs, x.n, x.single, &[6]))?;
    d.set_item("characteristic_length", m.mechanism().characteristic_length)?;
    Ok(d)
}

/// A rating per actuator: one number for all six or six numbers.
fn per_actuator(py: Python<'_>, v: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<[f64; 6]>> {
    let Some(v) = v else { return Ok(None) };
    let values = match v.extract::<f64>() {
        Ok(one) => [one; 6],
        Err(_) => v
            .extract::<[f64; 6]>()
            .map_err(|_| errors::input(py, format!("`{name}` must be one number or six")))?,
    };
    if let Some(bad) = values.iter().find(|&&a| !(a > 0.0 && a.is_finite())) {
        return Err(errors::input(py, format!("`{name}` must be positive and finite; it has {bad}")));
    }
    Ok(Some(values))
}

/// `hold_weight` without a force rating.
const HOLD_WEIGHT_NEEDS_FORCE: &str =
    "`hold_weight` needs a `force_limit`, or `force` in the model file's [limits]";

/// The capabilities at poses `x` ((6,) or (N, 6)) under the actuators' ratings (each one number
/// or six; a rating not given is the model file's `[limits]` value, if any): `force_limit` (N,
/// or N·m for 6-RUS), `speed_limit` (m/s or rad/s), `resolution` (m or rad). A dict with, for each rating given: `force`, `moment` (the largest pure force through P
/// and moment about P in the worst direction, N and N·m), `speed`, `angular_speed` (m/s,
/// rad/s), each with `<name>_direction` (the worst direction, a unit vector in {B}) and
/// `<name>_leg` (the actuator that saturates first, 1..6); `position_error` (m) and
/// `orientation_error` (rad), the largest pose errors from the resolution. With
/// `hold_weight=True` the force ratings first hold the robot's own weight at rest: `force` and
/// `moment` are what is left (in a signed worst direction), and under gravity `payload` (kg, the
/// largest mass at P held at rest) and `payload_leg` are added.
#[pyfunction]
#[pyo3(signature = (model, x, force_limit = None, speed_limit = None, resolution = None, hold_weight = false))]
pub fn capability<'py>(
    py: Python<'py>,
    model: &PyModel,
    x: &Bound<'py, PyAny>,
    force_limit: Option<&Bound<'py, PyAny>>,
    speed_limit: Option<&Bound<'py, PyAny>>,
    resolution: Option<&Bound<'py, PyAny>>,
    hold_weight: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let file = model.inner.ratings();
    let limits = ActuatorLimits {
        force: per_actuator(py, force_limit, "force_limit")?.or(file.force),
        speed: per_actuator(py, speed_limit, "speed_limit")?.or(file.speed),
        resolution: per_actuator(py, resolution, "resolution")?.or(file.resolution),
        hold_weight,
    };
    if hold_weight && limits.force.is_none() {
        return Err(errors::input(py, HOLD_WEIGHT_NEEDS_FORCE.into()));
    }
    let x = Rows::new(x, "x", 6)?;
    let x = x.slab();
    let m = &*model.inner;
    // Per row: four extremes of 5 numbers (value, direction, leg), the two errors, the payload
    // and its actuator.
    const WIDTH: usize = 24;
    let out = map_rows(py, x.n, x.single, WIDTH, |r, o| {
        let c = library_capability(m, &PoseKinematics::new(m, &vector6(x.row(r)))?, &limits);
        for (k, e) in [c.force, c.moment, c.speed, c.angular_speed].iter().enumerate() {
            if let Some(Extreme { value, direction, leg }) = e {
                o[5 * k] = *value;
                o[5 * k + 1..5 * k + 4].copy_from_slice(direction.as_slice());
                o[5 * k + 4] = *leg as f64;
            }
        }
        o[20] = c.position_error.unwrap_or(0.0);
        o[21] = c.orientation_error.unwrap_or(0.0);
        if let Some((mass, leg)) = c.payload {
            o[22] = mass;
            o[23] = leg as f64;
        }
        Ok(())
    })?;
    let d = PyDict::new(py);
    let rows = || out.chunks(WIDTH);
    let names = ["force", "moment", "speed", "angular_speed"];
    let given =
        [limits.force.is_some(), limits.force.is_some(), limits.speed.is_some(), limits.speed.is_some()];
    for (k, name) in names.iter().enumerate().filter(|(k, _)| given[*k]) {
        d.set_item(*name, output(py, rows().map(|row| row[5 * k]).collect(), x.n, x.single, &[]))?;
        let dir: Vec<f64> = rows().flat_map(|row| row[5 * k + 1..5 * k + 4].iter().copied()).collect();
        d.set_item(format!("{name}_direction"), output(py, dir, x.n, x.single, &[3]))?;
        let leg: Vec<i64> = rows().map(|row| row[5 * k + 4] as i64).collect();
        let leg = PyArray1::from_vec(py, leg);
        d.set_item(format!("{name}_leg"), if x.single { leg.get_item(0)? } else { leg.into_any() })?;
    }
    if limits.resolution.is_some() {
        d.set_item("position_error", output(py, rows().map(|row| row[20]).collect(), x.n, x.single, &[]))?;
        d.set_item("orientation_error", output(py, rows().map(|row| row[21]).collect(), x.n, x.single, &[]))?;
    }
    if limits.gives_payload(m) {
        d.set_item("payload", output(py, rows().map(|row| row[22]).collect(), x.n, x.single, &[]))?;
        let leg = PyArray1::from_vec(py, rows().map(|row| row[23] as i64).collect());
        d.set_item("payload_leg", if x.single { leg.get_item(0)? } else { leg.into_any() })?;
    }
    Ok(d)
}

fn criteria(py: Python<'_>, max_condition: f64, strokes: bool) -> PyResult<Criteria> {
    Criteria::new(max_condition, strokes).map_err(|e| errors::to_py(py, &e, None))
}

/// The workspace connected to home: with `tilt` = None the constant-orientation workspace at
/// `orientation` (ψ, θ, φ; default home's), else the positions reachable with every orientation
/// in a cone of half-angle `tilt` (rad) about it. On a grid of about `cells` cells sized to hold
/// it; a cell belongs when its pose is reachable, inside the strokes (unless `strokes=False`),
/// away from every singularity and with κ ≤ `max_condition`.
///
/// Returns a dict: `volume` (m³), `volume_bound` (the volume of the boundary cells, a bound of
/// the volume's error, m³), `step` (the cell edge, m), `points` (M, 3) the usable cells' centres
/// in {B} (m) and `condition` (M,) their (worst) κ.
///
/// With actuator ratings (`force_limit`, `speed_limit`: one number or six; by default the model
/// file's `[limits]`) it maps the capabilities over the usable cells at the base orientation:
/// `force`, `moment`, `speed` and `angular_speed` (M,), the worst-direction values of
/// `capability` (with `hold_weight=True`, after holding the robot's own weight, and `payload`
/// (M,), kg).
#[pyfunction]
#[pyo3(signature = (model, cells = 20000.0, orientation = None, tilt = None, max_condition = 1e3, strokes = true,
    force_limit = None, speed_limit = None, hold_weight = false))]
pub fn workspace<'py>(
    py: Python<'py>,
    model: &PyModel,
    cells: f64,
    orientation: Option<[f64; 3]>,
    tilt: Option<f64>,
    max_condition: f64,
    strokes: bool,
    force_limit: Option<&Bound<'py, PyAny>>,
    speed_limit: Option<&Bound<'py, PyAny>>,
    hold_weight: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let criteria = criteria(py, max_condition, strokes)?;
    let file = model.inner.ratings();
    let limits = ActuatorLimits {
        force: per_actuator(py, force_limit, "force_limit")?.or(file.force),
        speed: per_actuator(py, speed_limit, "speed_limit")?.or(file.speed),
        resolution: None,
        hold_weight,
    };
    if hold_weight && limits.force.is_none() {
        return Err(errors::input(py, HOLD_WEIGHT_NEEDS_FORCE.into()));
    }
    if !(1.0..=1e9).contains(&cells) {
        return Err(errors::input(py, format!("`cells` must be in [1, 1e9]; it is {cells}")));
    }
    let m = model.inner.clone();
    let home = m.home_pose();
    let base = orientation.map_or(Vector3::new(home[3], home[4], home[5]), Vector3::from);
    let orientations = match tilt {
        None => vec![base],
        Some(a) if a > 0.0 && a < std::f64::consts::FRAC_PI_2 => cone_orientations(&base, a),
        Some(a) => return Err(errors::input(py, format!("`tilt` must be in (0, π/2) rad; it is {a}"))),
    };
    let centre = Vector3::new(home[0], home[1], home[2]);
    let map = py
        .detach(|| {
            let grid = library_workspace::grid_of_about(&m, &orientations, &criteria, cells)?;
            library_workspace::map(&m, &grid, &orientations, &criteria).map(|map| map.connected_to(&centre).0)
        })
        .map_err(|e| errors::to_py(py, &e, None))?;
    let usable: Vec<usize> = (0..map.cells.len()).filter(|&n| map.usable(n)).collect();
    let points = flat(usable.iter().map(|&n| map.grid.centre(map.grid.cell(n))));
    let condition: Vec<f64> =
        usable.iter().map(|&n| map.cells[n].condition.unwrap_or(f64::INFINITY)).collect();
    let d = PyDict::new(py);
    d.set_item("volume", map.volume())?;
    d.set_item("volume_bound", map.boundary_volume())?;
    d.set_item("step", map.grid.step)?;
    d.set_item("points", output(py, points, usable.len(), false, &[3]))?;
    d.set_item("condition", PyArray1::from_vec(py, condition))?;
    if limits.force.is_some() || limits.speed.is_some() {
        let caps = py.detach(|| library_workspace::capabilities(&m, &map, &base, &criteria, &limits));
        // Every usable cell is usable at the base orientation, so each has its capabilities.
        let usable_caps: Option<Vec<_>> = usable.iter().map(|&n| caps[n]).collect();
        let usable_caps = usable_caps.ok_or_else(|| {
            errors::raise(py, "PardynError", "a usable cell has no capabilities".into(), None, None)
        })?;
        type Pick = fn(&pardyn::analysis::Capability) -> Option<Extreme>;
        let picks: [(&str, Pick); 4] = [
            ("force", |c| c.force),
            ("moment", |c| c.moment),
            ("speed", |c| c.speed),
            ("angular_speed", |c| c.angular_speed),
        ];
        for (name, pick) in picks {
            let values: Option<Vec<f64>> = usable_caps.iter().map(|c| pick(c).map(|e| e.value)).collect();
            if let Some(values) = values {
                d.set_item(name, PyArray1::from_vec(py, values))?;
            }
        }
        if limits.gives_payload(&m) {
            let payload: Option<Vec<f64>> =
                usable_caps.iter().map(|c| c.payload.map(|(mass, _)| mass)).collect();
            let payload = payload.ok_or_else(|| {
                errors::raise(py, "PardynError", "a usable cell has no payload".into(), None, None)
            })?;
            d.set_item("payload", PyArray1::from_vec(py, payload))?;
        }
    }
    Ok(d)
}

/// A design's metrics, as `pardyn sweep` computes them: on a grid of about `cells` cells, the
/// constant-orientation workspace at home's orientation connected to home. A dict of `volume`
/// and `volume_bound` (m³), `condition_home` and `condition_worst` (κ at home and the worst over
/// the workspace) and, with a `force_limit` (one number or six; by default the model file's
/// `[limits]` force), `force_min` (the smallest worst-direction force over the workspace, N).
#[pyfunction]
#[pyo3(signature = (model, cells = 20000.0, max_condition = 1e3, force_limit = None))]
pub fn design_metrics<'py>(
    py: Python<'py>,
    model: &PyModel,
    cells: f64,
    max_condition: f64,
    force_limit: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let criteria = criteria(py, max_condition, true)?;
    let limits = ActuatorLimits {
        force: per_actuator(py, force_limit, "force_limit")?.or(model.inner.ratings().force),
        ..Default::default()
    };
    let m = model.inner.clone();
    let r = py.detach(|| metrics(&m, cells, &criteria, &limits)).map_err(|e| errors::to_py(py, &e, None))?;
    let d = PyDict::new(py);
    d.set_item("volume", r.volume)?;
    d.set_item("volume_bound", r.volume_bound)?;
    d.set_item("condition_home", r.condition_home)?;
    d.set_item("condition_worst", r.condition_worst)?;
    if let Some(f) = r.force_min {
        d.set_item("force_min", f)?;
    }
    Ok(d)
}

/// Adds the functions of this module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(conditioning, m)?)?;
    m.add_function(wrap_pyfunction!(capability, m)?)?;
    m.add_function(wrap_pyfunction!(workspace, m)?)?;
    m.add_function(wrap_pyfunction!(design_metrics, m)?)?;
    Ok(())
}
