//! `simulate` (closed loop along a tabulated trajectory) and `simulate_forces` (a force history
//! replayed open loop), returning the records as arrays.

use std::ops::ControlFlow;

use nalgebra::Vector6;
use numpy::PyArray1;
use pardyn::simulate::{
    Config, Controller, ControllerKind, ForceTable, FreeSpace, Gains, Integrator, Record, State, Tolerances,
    build_controller, simulate_streaming,
};
use pardyn::trajectory::{Table, Trajectory, Waypoints};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{Rows, flat, output};
use crate::errors;
use crate::model::PyModel;

/// Records between two looks for Ctrl-C.
const SIGNAL_CHECK_RECORDS: u64 = 4096;

fn input<T>(py: Python<'_>, r: Result<T, String>) -> PyResult<T> {
    r.map_err(|e| errors::input(py, e))
}

fn positive(py: Python<'_>, name: &str, v: f64) -> PyResult<f64> {
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(errors::input(py, format!("`{name}` must be positive and finite; it is {v}")))
    }
}

fn times(py: Python<'_>, t: &Bound<'_, PyAny>, rows: usize, name: &str) -> PyResult<Vec<f64>> {
    let t: Vec<f64> =
        t.extract().map_err(|_| errors::input(py, format!("`{name}` must be a 1-d array of times")))?;
    if t.len() != rows {
        return Err(errors::input(py, format!("`{name}` has {} times for {rows} rows", t.len())));
    }
    Ok(t)
}

/// The integrator and the run's settings.
struct Settings {
    rate: f64,
    integrator: String,
    step: Option<f64>,
    rtol: f64,
    force_limit: Option<f64>,
}

impl Settings {
    fn config(&self, py: Python<'_>, duration: f64) -> PyResult<Config> {
        let period = 1.0 / positive(py, "rate", self.rate)?;
        let integrator = match self.integrator.as_str() {
            "rk4" => {
                let step = positive(py, "step", self.step.unwrap_or(period / 4.0))?;
                if step > period {
                    return Err(errors::input(
                        py,
                        format!("`step` ({step} s) exceeds the control period ({period} s)"),
                    ));
                }
                Integrator::Rk4 { step }
            }
            "dopri5" => {
                Integrator::Dopri5(Tolerances { relative: positive(py, "rtol", self.rtol)?, absolute: 1e-12 })
            }
            other => return Err(errors::input(py, format!("no integrator `{other}` (rk4, dopri5)"))),
        };
        if let Some(l) = self.force_limit {
            positive(py, "force_limit", l)?;
        }
        Ok(Config {
            duration: positive(py, "duration", duration)?,
            control_period: period,
            integrator,
            force_limit: self.force_limit,
        })
    }
}

/// Runs the loop without the GIL and gathers the records into a dict of arrays.
fn run<'py>(
    py: Python<'py>,
    plant: &pardyn::Model,
    trajectory: &dyn Trajectory,
    controller: &mut dyn Controller,
    initial: State,
    config: &Config,
) -> PyResult<Bound<'py, PyDict>> {
    let mut records: Vec<Record> = Vec::new();
    let mut interrupted = None;
    let outcome = py.detach(|| {
        simulate_streaming(plant, trajectory, controller, &FreeSpace, initial, config, &mut |r| {
            records.push(*r);
            if (records.len() as u64).is_multiple_of(SIGNAL_CHECK_RECORDS)
                && let Err(e) = Python::attach(|py| py.check_signals())
            {
                interrupted = Some(e);
                return ControlFlow::Break(());
            }
            ControlFlow::Continue(())
        })
    });
    if let Some(e) = interrupted {
        return Err(e);
    }
    let d = PyDict::new(py);
    let n = records.len();
    d.set_item("t", PyArray1::from_vec(py, records.iter().map(|r| r.t).collect()))?;
    type Column = (&'static str, fn(&Record) -> Vector6<f64>);
    let columns: [Column; 7] = [
        ("x", |r| r.state.x),
        ("x_dot", |r| r.state.x_dot),
        ("x_ref", |r| r.reference.x),
        ("tau", |r| r.tau),
        ("q", |r| r.l),
        ("q_dot", |r| r.l_dot),
        ("wrench", |r| r.wrench),
    ];
    for (name, f) in columns {
        let data = flat(records.iter().map(f));
        d.set_item(name, output(py, data, n, false, &[6]))?;
    }
    d.set_item("stop", outcome.stop.as_ref().map(|s| s.to_string()))?;
    d.set_item("controller", controller.name())?;
    Ok(d)
}

/// Simulates the closed loop along the trajectory `t` (s, from 0, increasing), `x` (N, 6) (m,
/// rad) with optional `x_dot`, `x_ddot` (else a cubic spline through the poses), under
/// `controller`: `"computed-torque"` (`kp` 1/s², `kd` 1/s; default 400, 40), `"actuator-pd"`
/// (`kp` N/m, `kd` N·s/m; default the RCID's 3000, 60 scaled by the model's actuator-space
/// inertia), `"impedance"` (`stiffness` N/m, `damping` N·s/m, `mass` kg along the axes, times ℓ²
/// about them; default the RCID's scaled by the moving mass) or `"feedforward"`, as
/// `pardyn simulate` builds them; a gain the controller does not take is an `InputError`. `plant` is the simulated robot
/// (default: the controller's `model`). Control at `rate` Hz, integrated by `"rk4"` (`step`,
/// default a quarter of the period) or `"dopri5"` (`rtol`), for `duration` s (default the
/// trajectory's). A command above `force_limit` stops the run.
///
/// Returns a dict of arrays, one row per control tick: `t`, `x`, `x_dot`, `x_ref`, `tau`, `q`,
/// `q_dot`, `wrench`; `stop` is None, or why the run ended early (it names the leg).
#[pyfunction]
#[pyo3(signature = (model, t, x, x_dot = None, x_ddot = None, *, controller = "computed-torque",
    kp = None, kd = None, stiffness = None, damping = None, mass = None, plant = None, duration = None, rate = 1000.0, integrator = "rk4", step = None,
    rtol = 1e-8, force_limit = None))]
pub fn simulate<'py>(
    py: Python<'py>,
    model: &PyModel,
    t: &Bound<'py, PyAny>,
    x: &Bound<'py, PyAny>,
    x_dot: Option<&Bound<'py, PyAny>>,
    x_ddot: Option<&Bound<'py, PyAny>>,
    controller: &str,
    kp: Option<f64>,
    kd: Option<f64>,
    stiffness: Option<f64>,
    damping: Option<f64>,
    mass: Option<f64>,
    plant: Option<&PyModel>,
    duration: Option<f64>,
    rate: f64,
    integrator: &str,
    step: Option<f64>,
    rtol: f64,
    force_limit: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let x = Rows::new(x, "x", 6)?;
    let x = x.slab();
    let t = times(py, t, x.n, "t")?;
    let derivatives = match (x_dot, x_ddot) {
        (Some(a), Some(b)) => {
            let (a, b) = (Rows::new(a, "x_dot", 6)?, Rows::new(b, "x_ddot", 6)?);
            crate::arrays::same_shape(py, &[("x", x), ("x_dot", a.slab()), ("x_ddot", b.slab())])?;
            Some((a.slab().vectors(), b.slab().vectors()))
        }
        (None, None) => None,
        _ => return Err(errors::input(py, "give both `x_dot` and `x_ddot`, or neither".into())),
    };
    let trajectory = input(py, Table::new(t, x.vectors(), derivatives))?;
    let m = (*model.inner).clone();
    let Some(kind) = ControllerKind::from_name(controller) else {
        let names: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.name()).collect();
        return Err(errors::input(py, format!("no controller `{controller}` ({})", names.join(", "))));
    };
    let gains = Gains { kp, kd, stiffness, damping, mass };
    let mut law = build_controller(&m, kind, &gains).map_err(|e| errors::to_py(py, &e, None))?;
    let settings = Settings { rate, integrator: integrator.into(), step, rtol, force_limit };
    let config = settings.config(py, duration.unwrap_or(trajectory.duration()))?;
    let s0 = trajectory.sample(0.0);
    let plant = plant.map_or(&*model.inner, |p| &*p.inner);
    run(py, plant, &trajectory, law.as_mut(), State { x: s0.x, x_dot: s0.x_dot }, &config)
}

/// Replays the actuator forces `tau` (N, 6) (N, or N·m for 6-RUS) at times `t` (s, increasing;
/// each row held until the next) open loop from pose `x0` at rate `x_dot0` (default: home at
/// rest), for `duration` s (default: the last time), recording at `rate` Hz. Returns the dict of
/// `simulate` (`x_ref` holds x0).
#[pyfunction]
#[pyo3(signature = (model, t, tau, x0 = None, x_dot0 = None, *, duration = None, rate = 1000.0,
    integrator = "rk4", step = None, rtol = 1e-8))]
pub fn simulate_forces<'py>(
    py: Python<'py>,
    model: &PyModel,
    t: &Bound<'py, PyAny>,
    tau: &Bound<'py, PyAny>,
    x0: Option<[f64; 6]>,
    x_dot0: Option<[f64; 6]>,
    duration: Option<f64>,
    rate: f64,
    integrator: &str,
    step: Option<f64>,
    rtol: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let tau = Rows::new(tau, "tau", 6)?;
    let tau = tau.slab();
    let t = times(py, t, tau.n, "t")?;
    let mut table = input(py, ForceTable::new(t, tau.vectors()))?;
    let x0 = x0.map_or(model.inner.home_pose(), Vector6::from);
    let end = table.end();
    let hold = input(py, Waypoints::new(vec![(0.0, x0), (end.max(1e-3), x0)]))?;
    let settings = Settings { rate, integrator: integrator.into(), step, rtol, force_limit: None };
    let config = settings.config(py, duration.unwrap_or(end))?;
    let initial = State { x: x0, x_dot: x_dot0.map_or(Vector6::zeros(), Vector6::from) };
    run(py, &model.inner, &hold, &mut table, initial, &config)
}

/// Adds the functions of this module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_forces, m)?)?;
    Ok(())
}
