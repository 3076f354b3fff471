//! Identification of a robot's dynamic parameters from its measured motion.
//!
//! The generalized-momentum dynamics is linear in the inertial parameters of every body and in
//! the friction coefficients, τ = Y(x, ẋ, ẍ) π, so identifying the parameters of a real robot is
//! a least-squares problem on stacked regressors:
//! - [`parameters`](mod@parameters): the standard parameter vector π of a model (names, units, the model back
//!   from a π);
//! - [`regressor`](mod@regressor): Y, exact, for every leg type;
//! - [`base`](mod@base): the base parameters, the combinations of π that the actuator forces determine
//!   (found numerically from stacked regressors);
//! - [`excite`](mod@excite): an exciting trajectory (a Fourier series) with a well-conditioned regressor;
//! - [`estimate`](mod@estimate): from a log (encoder positions and forces) to the base parameters with their
//!   standard deviations and a physically consistent identified model.

pub mod base;
pub mod estimate;
pub mod excite;
pub mod parameters;
mod physical;
pub mod regressor;

pub use base::{BaseParameters, base_parameters};
pub use estimate::{
    ForceTiming, Identification, IdentificationError, Log, Samples, Settings, identify, prepare,
};
pub use excite::{Excitation, ExciteError, ExciteSettings, check_search_size, excite};
pub use parameters::{model_with_parameters, names, standard_parameters};
pub use regressor::{Regression, regressor};
