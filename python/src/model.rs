//! `pardyn.Model`: an immutable, validated model (from a TOML file or text, or a preset), its
//! parameters readable as arrays and as the dict of its model file.

use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pardyn::analysis::sweep::{self, Parameter};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::errors;

/// A validated manipulator model, in SI units (m, kg, s, rad, N). It cannot be modified: the
/// `with_*` methods return new models.
///
/// Build one with `Model.load("preset:rcid" or a path)`, `Model.from_file(path)`,
/// `Model.from_toml(text)` or `Model.preset(name)`.
#[pyclass(frozen, from_py_object, module = "pardyn", name = "Model")]
#[derive(Clone)]
pub struct PyModel {
    /// The model, shared by every batch thread.
    pub inner: Arc<pardyn::Model>,
}

impl PyModel {
    fn wrap(m: pardyn::Model) -> Self {
        PyModel { inner: Arc::new(m) }
    }
}

fn lib(py: Python<'_>, r: pardyn::Result<pardyn::Model>) -> PyResult<PyModel> {
    r.map(PyModel::wrap).map_err(|e| errors::to_py(py, &e, None))
}

fn points<'py>(py: Python<'py>, f: impl Fn(usize) -> nalgebra::Vector3<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = (0..6).map(|i| f(i).iter().copied().collect()).collect();
    PyArray2::from_vec2(py, &rows).expect("six rows of three")
}

#[pymethods]
impl PyModel {
    /// The model named by `source`: `"preset:NAME"` for a built-in model, else a model file's path
    /// (as the command line's `--model`).
    #[staticmethod]
    fn load(py: Python<'_>, source: &str) -> PyResult<Self> {
        match source.strip_prefix("preset:") {
            Some(name) => Self::preset(py, name),
            None => Self::from_file(py, source),
        }
    }

    /// The model of a TOML model file.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: &str) -> PyResult<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            let class = match e.kind() {
                std::io::ErrorKind::NotFound => "ModelFileNotFoundError",
                std::io::ErrorKind::PermissionDenied => "ModelFilePermissionError",
                _ => "ModelFileError",
            };
            let err = errors::raise(py, class, format!("cannot read the model file {path}: {e}"), None, None);
            // OSError's own attributes, as open() sets them.
            let value = err.value(py);
            let _ = value.setattr("filename", path);
            let _ = value.setattr("errno", e.raw_os_error());
            err
        })?;
        let r = pardyn::Model::from_toml(&text);
        r.map(PyModel::wrap).map_err(|e| {
            let message = format!("model file {path}: {e}");
            errors::raise(py, "ModelError", message, None, None)
        })
    }

    /// The model of a TOML model text.
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        lib(py, pardyn::Model::from_toml(text))
    }

    /// A built-in model: `rcid`, `hexaglide`, `gough-stewart` or `servo-hexapod` (see `presets()`).
    #[staticmethod]
    fn preset(py: Python<'_>, name: &str) -> PyResult<Self> {
        lib(py, pardyn::Model::preset(name))
    }

    /// The complete model file (every key filled in); `Model.from_toml` reads it back.
    fn to_toml(&self) -> String {
        self.inner.spec().to_toml()
    }

    /// The model file's content as a dict (the keys of the TOML file).
    #[getter]
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json = serde_json::to_string(self.inner.spec()).expect("a model spec serializes");
        py.import("json")?.call_method1("loads", (json,))
    }

    /// The leg type: `"6-PUS"`, `"6-UPS"` or `"6-RUS"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind().name()
    }

    /// How the leg bodies spin about their own axes: `"exact"` (the spin each universal joint
    /// imposes, the default of `[[legs]]` files) or `"none"` (the paper's eq. 64).
    #[getter]
    fn leg_spin(&self) -> &'static str {
        self.inner.leg_spin().name()
    }

    /// The first axis of each leg's universal joint at home, unit, in {B}, shape (6, 3).
    #[getter]
    fn joint_axes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points(py, |i| self.inner.mechanism().joint_axes[i])
    }

    /// Unit of the actuator coordinates q: `"m"`, or `"rad"` for 6-RUS.
    #[getter]
    fn coordinate_unit(&self) -> &'static str {
        self.inner.kind().coordinate_unit()
    }

    /// Unit of the actuator forces τ: `"N"`, or `"N·m"` for 6-RUS.
    #[getter]
    fn force_unit(&self) -> &'static str {
        self.inner.kind().force_unit()
    }

    /// The home pose [x, y, z, ψ, θ, φ] (m, rad), shape (6,).
    #[getter]
    fn home_pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.home_pose().as_slice())
    }

    /// [q_min, q_max] of every actuator (m, or rad for 6-RUS), shape (6, 2).
    #[getter]
    fn strokes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rows: Vec<Vec<f64>> = (0..6).map(|i| self.inner.stroke(i).to_vec()).collect();
        PyArray2::from_vec2(py, &rows).expect("six rows of two")
    }

    /// The base joint points b_i in {B} (rail origins, U-joint centres or motor axes), m, (6, 3).
    #[getter]
    fn base_points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points(py, |i| self.inner.base_point(i))
    }

    /// The platform joint points p_i in {P}, m, shape (6, 3).
    #[getter]
    fn platform_points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points(py, |i| self.inner.platform_point(i))
    }

    /// Gravity g in {B}, m/s², shape (3,).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.gravity().as_slice())
    }

    /// The mass of every moving body (platform and legs), kg.
    #[getter]
    fn moving_mass(&self) -> f64 {
        self.inner.moving_mass()
    }

    /// ℓ, the characteristic length (mean distance of the platform joints from P), m: the
    /// conditioning index divides J_C's angular columns by it.
    #[getter]
    fn characteristic_length(&self) -> f64 {
        self.inner.mechanism().characteristic_length
    }

    /// The task workspace (radius m, angle rad), or None where the file gives none.
    #[getter]
    fn workspace(&self) -> Option<(f64, f64)> {
        self.inner.workspace().map(|[r, a]| (r, a))
    }

    /// Whether the model has actuator friction (a `[friction]` section).
    #[getter]
    fn has_friction(&self) -> bool {
        self.inner.friction().is_some()
    }

    /// The leg body groups of the type, as the breakdown of `inverse_dynamics` names them.
    #[getter]
    fn groups(&self) -> Vec<&'static str> {
        self.inner.mechanism().groups().to_vec()
    }

    /// The same model under gravity `g` (m/s², shape (3,)).
    fn with_gravity(&self, py: Python<'_>, g: [f64; 3]) -> PyResult<Self> {
        let m =
            self.inner.with_gravity(nalgebra::Vector3::from(g)).map_err(|e| errors::to_py(py, &e, None))?;
        Ok(PyModel::wrap(m))
    }

    /// The model of a design: this one with geometric parameters changed, as in `pardyn sweep`:
    /// `base_radius`, `platform_radius`, `link_length` (factors, 1 = as built),
    /// `base_half_angle`, `platform_half_angle`, `rail_inclination` (rad, 0 = as built).
    #[pyo3(signature = (**parameters))]
    fn with_design(&self, py: Python<'_>, parameters: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut values = Vec::new();
        for (k, v) in parameters.into_iter().flat_map(|d| d.iter()) {
            let name: String = k.extract()?;
            let p = Parameter::from_name(&name).ok_or_else(|| {
                let names: Vec<&str> = Parameter::ALL.iter().map(|p| p.name()).collect();
                errors::input(py, format!("no design parameter `{name}` (parameters: {})", names.join(", ")))
            })?;
            values.push((p, v.extract::<f64>()?));
        }
        let spec = sweep::apply(self.inner.spec(), &values).map_err(|e| errors::to_py(py, &e, None))?;
        lib(py, pardyn::Model::from_spec(&spec))
    }

    /// Pickled as its model file (for multiprocessing and Dask workers).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let from_toml = py.get_type::<PyModel>().getattr("from_toml")?;
        (from_toml, (self.to_toml(),)).into_pyobject(py)
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        let h = self.inner.home_pose();
        format!(
            "pardyn.Model({}, moving mass {:.4} kg, home z = {:.4} m)",
            self.inner.kind().name(),
            self.inner.moving_mass(),
            h[2]
        )
    }
}

/// The names of the built-in models.
#[pyfunction]
pub fn presets() -> Vec<&'static str> {
    pardyn::model::presets::PRESETS.iter().map(|(n, _)| *n).collect()
}
