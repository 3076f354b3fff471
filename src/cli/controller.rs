//! The controller options that `pardyn simulate` and `pardyn control` share: the kind and its
//! gains, built by the library ([`pardyn::simulate::build_controller`]).

use anyhow::{Result, anyhow};
use clap::{Args, ValueEnum};

use pardyn::Model;
use pardyn::error::Error;
use pardyn::simulate::{Controller, ControllerKind, Gains, build_controller};

/// The controllers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ControllerChoice {
    /// Computed torque in the task space: --kp (1/s²) and --kd (1/s) per pose coordinate.
    ComputedTorque,
    /// PD per actuator with gravity compensation: --kp (N/m), --kd (N·s/m).
    ActuatorPd,
    /// Impedance of the platform: --stiffness (N/m), --damping (N·s/m), --mass (kg).
    Impedance,
    /// Open loop: the inverse dynamics of the reference, no feedback (short horizons only).
    Feedforward,
}

impl From<ControllerChoice> for ControllerKind {
    fn from(c: ControllerChoice) -> Self {
        match c {
            ControllerChoice::ComputedTorque => ControllerKind::ComputedTorque,
            ControllerChoice::ActuatorPd => ControllerKind::ActuatorPd,
            ControllerChoice::Impedance => ControllerKind::Impedance,
            ControllerChoice::Feedforward => ControllerKind::Feedforward,
        }
    }
}

/// The controller and its gains.
#[derive(Debug, Args)]
pub struct ControllerArgs {
    /// Controller.
    #[arg(long, value_enum, default_value = "computed-torque")]
    pub controller: ControllerChoice,
    /// Proportional gain (computed torque: 1/s² [default: 400]; actuator PD: N/m, or N·m/rad for
    /// 6-RUS [default: the RCID's 3000 scaled by the model's actuator-space inertia, so that every
    /// model's loop has the RCID's bandwidth, about 14 Hz]).
    #[arg(long)]
    pub kp: Option<f64>,
    /// Derivative gain (computed torque: 1/s [default: 40]; actuator PD: N·s/m [default: the RCID's
    /// 60, scaled as --kp]).
    #[arg(long)]
    pub kd: Option<f64>,
    /// Impedance stiffness along x, y, z, N/m (about the axes: times ℓ², N·m/rad) [default: the
    /// RCID's 1500 scaled by the model's moving mass over the RCID's].
    #[arg(long)]
    pub stiffness: Option<f64>,
    /// Impedance damping, N·s/m (about the axes: times ℓ²) [default: the RCID's 110, scaled as
    /// --stiffness].
    #[arg(long)]
    pub damping: Option<f64>,
    /// Impedance apparent mass, kg (about the axes: times ℓ²) [default: the RCID's 2, scaled as
    /// --stiffness].
    #[arg(long)]
    pub mass: Option<f64>,
}

impl ControllerArgs {
    /// The gains given.
    pub fn gains(&self) -> Gains {
        Gains { kp: self.kp, kd: self.kd, stiffness: self.stiffness, damping: self.damping, mass: self.mass }
    }

    /// The controller of `model`; a gain error names its option.
    pub fn build(&self, model: &Model) -> Result<Box<dyn Controller>> {
        build_controller(model, self.controller.into(), &self.gains()).map_err(|e| match e {
            Error::InvalidInput { name, reason } if reason.contains("no such gain") => {
                anyhow!("--{name} does not apply: {reason}")
            }
            Error::InvalidInput { name, reason } => anyhow!("--{name} {reason}"),
            other => anyhow!(other),
        })
    }
}
