//! pardyn's errors as Python exceptions. The classes live in `pardyn/errors.py` (so that they can
//! subclass both `PardynError` and `ValueError`); each carries the leg (1..6) and, in a batch, the
//! row (0-based) as attributes.

use pardyn::Error;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The name of the Python class of an error, and the leg it names.
fn class_of(e: &Error) -> (&'static str, Option<usize>) {
    match e {
        Error::InvalidModel { .. } | Error::ModelFile(_) => ("ModelError", None),
        Error::NonFinite { .. } | Error::Overflow { .. } | Error::ResultOverflow { .. } => {
            ("NonFiniteError", None)
        }
        Error::Unreachable { leg, .. } => ("UnreachableError", Some(*leg)),
        Error::OutsideStroke { leg, .. } => ("OutsideStrokeError", Some(*leg)),
        Error::LegSingular { leg, .. } => ("LegSingularityError", Some(*leg)),
        Error::JointLock { leg, .. } => ("LegSingularityError", Some(*leg)),
        Error::BelowBase { .. } => ("UnreachableError", None),
        Error::IllConditioned { .. } => ("PlatformSingularityError", None),
        Error::InvalidInput { .. } => ("InputError", None),
        Error::EulerSingular { .. } => ("EulerSingularityError", None),
        Error::PlatformSingular { .. } | Error::SingularInertia { .. } => ("PlatformSingularityError", None),
        Error::NotConverged { .. } => ("NotConvergedError", None),
        _ => ("PardynError", None),
    }
}

/// A `pardyn.errors` exception of class `class` with message `message` and the attributes given.
pub fn raise(py: Python<'_>, class: &str, message: String, leg: Option<usize>, row: Option<usize>) -> PyErr {
    let made = (|| -> PyResult<PyErr> {
        let cls = py.import("pardyn.errors")?.getattr(class)?;
        let value = cls.call1((message.clone(),))?;
        value.setattr("leg", leg)?;
        value.setattr("row", row)?;
        Ok(PyErr::from_value(value))
    })();
    // Only a broken installation (pardyn.errors missing) lands here.
    made.unwrap_or_else(|e| PyValueError::new_err(format!("{message} (and pardyn.errors failed: {e})")))
}

/// The Python exception of a library error; `row` is the batch row it came from.
pub fn to_py(py: Python<'_>, e: &Error, row: Option<usize>) -> PyErr {
    let (class, leg) = class_of(e);
    let message = match row {
        Some(r) => format!("row {r}: {e}"),
        None => e.to_string(),
    };
    raise(py, class, message, leg, row)
}

/// A `ValueError` (`pardyn.errors.InputError`) about an argument.
pub fn input(py: Python<'_>, message: String) -> PyErr {
    raise(py, "InputError", message, None, None)
}
