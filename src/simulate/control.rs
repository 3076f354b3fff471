//! Controllers run in the simulation loop at the control rate, with a zero-order hold. Each
//! holds its model and gains and calls its law in the no_std core ([`pardyn_core::control`]),
//! the one implementation that firmware and the C ABI call too.

use nalgebra::Vector6;
use pardyn_core::control::{self as law, Tick};

use super::integrators::State;
use crate::error::Result;
use crate::kinematics::PoseKinematics;
use crate::model::Model;
use crate::trajectory::Sample;

/// What a controller sees at a control tick.
#[derive(Debug, Clone, Copy)]
pub struct Measurement<'a> {
    /// Time, s.
    pub t: f64,
    /// Measured pose and rate.
    pub state: &'a State,
    /// The reference at this time.
    pub reference: &'a Sample,
    /// Wrench the environment applies to the platform ([F; M] in {B} at P), as the platform's
    /// force/torque sensor measures it.
    pub wrench: &'a Vector6<f64>,
    /// The kinematics at the measured pose, or at the reference's, where the caller has them
    /// (the control loop's forward kinematics leaves the measured pose's, its position mode forms
    /// the reference's), for the model-based laws, each using them only at the pose it
    /// evaluates ([`pardyn_core::control::Tick::kinematics`]); `None` otherwise.
    pub kinematics: Option<&'a PoseKinematics<f64>>,
}

impl Measurement<'_> {
    /// The core's view of this measurement.
    fn tick(&self) -> Tick<'_> {
        Tick {
            x: &self.state.x,
            x_dot: &self.state.x_dot,
            x_ref: &self.reference.x,
            x_dot_ref: &self.reference.x_dot,
            x_ddot_ref: &self.reference.x_ddot,
            wrench: self.wrench,
            kinematics: self.kinematics,
        }
    }
}

/// A control law: actuator forces from a measurement.
pub trait Controller: Send {
    /// Short name for reports.
    fn name(&self) -> &'static str;
    /// τ (N) at this tick.
    fn control(&mut self, m: &Measurement) -> Result<Vector6<f64>>;
}

/// Replays the inverse dynamics of the reference, open loop (no feedback).
#[derive(Debug, Clone)]
pub struct Feedforward {
    /// The controller's model.
    pub model: Model,
}

impl Controller for Feedforward {
    fn name(&self) -> &'static str {
        "feedforward"
    }
    fn control(&mut self, m: &Measurement) -> Result<Vector6<f64>> {
        law::feedforward(&self.model, &m.tick())
    }
}

/// Times within this of a table sample count as at it (s): a control tick at k/rate computed in
/// floating point lands within ~1e-12 s of the sample it is meant to meet.
pub const TABLE_TIME_TOLERANCE: f64 = 1e-9;

/// Replays a table of actuator forces open loop (a recorded or planned force history): τ(t) is
/// the sample at the latest t_k ≤ t, held until the next one; before the first sample the first,
/// after the last the last.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceTable {
    times: Vec<f64>,
    forces: Vec<Vector6<f64>>,
}

impl ForceTable {
    /// A table from its times (s, strictly increasing, finite) and forces (finite, N or N·m).
    /// The error names the first offending row (1-based).
    pub fn new(times: Vec<f64>, forces: Vec<Vector6<f64>>) -> std::result::Result<Self, String> {
        if times.is_empty() || times.len() != forces.len() {
            return Err(format!(
                "{} times for {} force rows: give at least one row",
                times.len(),
                forces.len()
            ));
        }
        for (k, (t, f)) in times.iter().zip(&forces).enumerate() {
            if !t.is_finite() || f.iter().any(|v| !v.is_finite()) {
                return Err(format!("row {}: times and forces must be finite", k + 1));
            }
            if k > 0 && !(*t > times[k - 1]) {
                return Err(format!(
                    "row {}: t = {t} s does not increase (previous {} s)",
                    k + 1,
                    times[k - 1]
                ));
            }
        }
        Ok(ForceTable { times, forces })
    }
    /// The time of the last sample, s.
    pub fn end(&self) -> f64 {
        *self.times.last().expect("a table has a row")
    }
    /// The time of the first sample, s.
    pub fn start(&self) -> f64 {
        self.times[0]
    }
    /// τ at time t (zero-order hold).
    pub fn at(&self, t: f64) -> Vector6<f64> {
        let k = self.times.partition_point(|&tk| tk <= t + TABLE_TIME_TOLERANCE);
        self.forces[k.saturating_sub(1)]
    }
}

impl Controller for ForceTable {
    fn name(&self) -> &'static str {
        "force-table"
    }
    fn control(&mut self, m: &Measurement) -> Result<Vector6<f64>> {
        Ok(self.at(m.t))
    }
}

/// Computed-torque control in the task space:
/// ẍ_c = ẍ_r + K_d (ẋ_r − ẋ) + K_p (x_r − x), τ = ID(x, ẋ, ẍ_c, w_measured).
/// With a perfect model every pose coordinate's error obeys ë + k_d ė + k_p e = 0.
#[derive(Debug, Clone)]
pub struct ComputedTorque {
    /// The controller's model.
    pub model: Model,
    /// K_p per pose coordinate, 1/s².
    pub kp: Vector6<f64>,
    /// K_d per pose coordinate, 1/s.
    pub kd: Vector6<f64>,
}

impl ComputedTorque {
    /// The default K_p, 1/s²: every coordinate's error decays with ω_n = 20 rad/s, critically
    /// damped with [`Self::DEFAULT_KD`].
    pub const DEFAULT_KP: f64 = 400.0;
    /// The default K_d, 1/s (2 ω_n).
    pub const DEFAULT_KD: f64 = 40.0;
}

impl Controller for ComputedTorque {
    fn name(&self) -> &'static str {
        "computed-torque"
    }
    fn control(&mut self, m: &Measurement) -> Result<Vector6<f64>> {
        law::computed_torque(&self.model, &self.kp, &self.kd, &m.tick())
    }
}

/// PD control of each actuator about the reference's actuator positions, with gravity
/// compensation from the controller's model: τ = K_p (l_r − l) + K_d (l̇_r − l̇) + τ_g(x).
#[derive(Debug, Clone)]
pub struct ActuatorPd {
    /// The controller's model.
    pub model: Model,
    /// Stiffness, N/m.
    pub kp: f64,
    /// Damping, N·s/m.
    pub kd: f64,
}

impl ActuatorPd {
    /// The RCID's stiffness, N/m (tuned on it: about 14 Hz, damping ratio 0.9 on its actuators).
    pub const DEFAULT_KP: f64 = 3000.0;
    /// The RCID's damping, N·s/m.
    pub const DEFAULT_KD: f64 = 60.0;

    /// The default gains of `model`: the RCID's, scaled by the ratio of the model's
    /// actuator-space inertia at home to the RCID's (the geometric mean of the extreme eigenvalues
    /// of M_q = J_C⁻ᵀ M J_C⁻¹, rotors included), so that every model's loop has the RCID's
    /// bandwidth and damping: (K_p, K_d) in N/m and N·s/m, or N·m/rad and N·m·s/rad for 6-RUS.
    pub fn default_gains(model: &Model) -> (f64, f64) {
        let scale = actuator_inertia(model) / actuator_inertia(&Model::rcid());
        (Self::DEFAULT_KP * scale, Self::DEFAULT_KD * scale)
    }

    /// The PD of `model` with its default gains ([`ActuatorPd::default_gains`]).
    pub fn for_model(model: &Model) -> Self {
        let (kp, kd) = Self::default_gains(model);
        ActuatorPd { model: model.clone(), kp, kd }
    }
}

/// The actuators' inertia at home: the geometric mean of the extreme eigenvalues of the
/// actuator-space inertia M_q = J_C⁻ᵀ M J_C⁻¹ (kg, or kg·m² for 6-RUS).
pub fn actuator_inertia(model: &Model) -> f64 {
    let pk = PoseKinematics::new(model, &model.home_pose()).expect("a validated model's home is regular");
    let m = crate::dynamics::fast::twist_space_inertia(model, &pk);
    // J_C⁻ᵀ M J_C⁻¹ column by column: M_q e_k = J_C⁻ᵀ (M (J_C⁻¹ e_k)).
    let m_q = nalgebra::Matrix6::from_fn(|r, k| {
        let e = Vector6::from_fn(|i, _| if i == k { 1.0 } else { 0.0 });
        pk.actuator_forces_from_wrench(&(m * pk.twist_from_actuator_rates(&e)))[r]
    });
    let e = (0.5 * (m_q + m_q.transpose())).symmetric_eigenvalues();
    (e.min() * e.max()).sqrt()
}

impl Controller for ActuatorPd {
    fn name(&self) -> &'static str {
        "actuator-pd"
    }
    fn control(&mut self, m: &Measurement) -> Result<Vector6<f64>> {
        law::actuator_pd(&self.model, self.kp, self.kd, &m.tick())
    }
}

/// Impedance control of the platform: the closed loop behaves as
/// M_d ë + D_d ė + K_d e = Tᵀ w (e = x − x_r, w the measured wrench), by
/// ẍ_c = ẍ_r + M_d⁻¹ (Tᵀ w − D_d ė − K_d e) and τ = ID(x, ẋ, ẍ_c, w). At rest against an
/// environment, K_d e = Tᵀ w: the contact force is set by the stiffness and the commanded
/// penetration.
#[derive(Debug, Clone)]
pub struct Impedance {
    /// The controller's model.
    pub model: Model,
    /// Desired apparent inertia per pose coordinate (kg, or kg·m² for angles).
    pub mass: Vector6<f64>,
    /// Desired damping per coordinate (N·s/m, N·m·s/rad).
    pub damping: Vector6<f64>,
    /// Desired stiffness per coordinate (N/m, N·m/rad).
    pub stiffness: Vector6<f64>,
}

impl Impedance {
    /// The RCID's desired apparent inertia, damping and stiffness per position coordinate (kg,
    /// N·s/m, N/m; per angle times ℓ²): about 4.4 Hz, damping ratio 1.
    pub const RCID: [f64; 3] = [2.0, 110.0, 1500.0];

    /// The default impedance of `model`: the RCID's, scaled by the ratio of the model's moving
    /// mass to the RCID's (the same bandwidth and damping ratio), per angle times ℓ² (kg·m²,
    /// N·m·s/rad, N·m/rad).
    pub fn for_model(model: &Model) -> Self {
        let scale = model.moving_mass() / Model::rcid().moving_mass();
        let r2 = model.mechanism().characteristic_length.powi(2);
        let per_axis = |v: f64| Vector6::new(v, v, v, v * r2, v * r2, v * r2) * scale;
        Impedance {
            model: model.clone(),
            mass: per_axis(Self::RCID[0]),
            damping: per_axis(Self::RCID[1]),
            stiffness: per_axis(Self::RCID[2]),
        }
    }
}

impl Controller for Impedance {
    fn name(&self) -> &'static str {
        "impedance"
    }
    fn control(&mut self, m: &Measurement) -> Result<Vector6<f64>> {
        law::impedance(&self.model, &self.mass, &self.damping, &self.stiffness, &m.tick())
    }
}

/// The feedback controllers `pardyn simulate`, `pardyn control` and Python build by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllerKind {
    /// [`ComputedTorque`]: `kp` (1/s²) and `kd` (1/s) per pose coordinate.
    ComputedTorque,
    /// [`ActuatorPd`]: `kp` (N/m) and `kd` (N·s/m) per actuator.
    ActuatorPd,
    /// [`Impedance`]: `stiffness` (N/m), `damping` (N·s/m), `mass` (kg), per angle times ℓ².
    Impedance,
    /// [`Feedforward`]: no gains.
    Feedforward,
}

impl ControllerKind {
    /// Every kind, in the order of the documentation.
    pub const ALL: [ControllerKind; 4] =
        [Self::ComputedTorque, Self::ActuatorPd, Self::Impedance, Self::Feedforward];

    /// The name users give (`computed-torque`, `actuator-pd`, `impedance`, `feedforward`).
    pub fn name(self) -> &'static str {
        match self {
            Self::ComputedTorque => "computed-torque",
            Self::ActuatorPd => "actuator-pd",
            Self::Impedance => "impedance",
            Self::Feedforward => "feedforward",
        }
    }

    /// The kind of a name, `None` for another.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The gains this kind takes, by the names of [`Gains`].
    pub fn gains(self) -> &'static [&'static str] {
        match self {
            Self::ComputedTorque | Self::ActuatorPd => &["kp", "kd"],
            Self::Impedance => &["stiffness", "damping", "mass"],
            Self::Feedforward => &[],
        }
    }
}

/// The gains of a controller; `None` takes the model's default ([`ComputedTorque::DEFAULT_KP`],
/// [`ActuatorPd::default_gains`], [`Impedance::for_model`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Gains {
    /// Proportional gain.
    pub kp: Option<f64>,
    /// Derivative gain.
    pub kd: Option<f64>,
    /// Impedance stiffness along x, y, z (about the axes: times ℓ²).
    pub stiffness: Option<f64>,
    /// Impedance damping (about the axes: times ℓ²).
    pub damping: Option<f64>,
    /// Impedance apparent mass (about the axes: times ℓ²).
    pub mass: Option<f64>,
}

impl Gains {
    /// The gains given, by name.
    fn given(&self) -> [(&'static str, Option<f64>); 5] {
        [
            ("kp", self.kp),
            ("kd", self.kd),
            ("stiffness", self.stiffness),
            ("damping", self.damping),
            ("mass", self.mass),
        ]
    }
}

/// The controller `kind` of `model` with `gains`, the model's defaults where a gain is not given.
/// Refuses a gain the kind does not take (it would be silently ignored), a negative or non-finite
/// gain, and an apparent mass that is not positive, naming the gain.
pub fn build_controller(model: &Model, kind: ControllerKind, gains: &Gains) -> Result<Box<dyn Controller>> {
    use crate::error::Error;
    for (name, v) in gains.given() {
        if v.is_some() && !kind.gains().contains(&name) {
            return Err(Error::InvalidInput {
                name,
                reason: format!("the {} controller has no such gain", kind.name()),
            });
        }
    }
    let check = |name: &'static str, v: f64, positive: bool| -> Result<f64> {
        if v.is_finite() && (v > 0.0 || !positive && v == 0.0) {
            Ok(v)
        } else {
            let what = if positive { "positive" } else { "non-negative" };
            Err(Error::InvalidInput { name, reason: format!("must be a finite {what} number, got {v}") })
        }
    };
    let r2 = model.mechanism().characteristic_length.powi(2);
    let per_axis = |v: f64| Vector6::new(v, v, v, v * r2, v * r2, v * r2);
    Ok(match kind {
        ControllerKind::ComputedTorque => Box::new(ComputedTorque {
            model: model.clone(),
            kp: Vector6::repeat(check("kp", gains.kp.unwrap_or(ComputedTorque::DEFAULT_KP), false)?),
            kd: Vector6::repeat(check("kd", gains.kd.unwrap_or(ComputedTorque::DEFAULT_KD), false)?),
        }),
        ControllerKind::ActuatorPd => {
            let (kp, kd) = ActuatorPd::default_gains(model);
            Box::new(ActuatorPd {
                model: model.clone(),
                kp: check("kp", gains.kp.unwrap_or(kp), false)?,
                kd: check("kd", gains.kd.unwrap_or(kd), false)?,
            })
        }
        ControllerKind::Impedance => {
            let d = Impedance::for_model(model);
            let axes = |name: &'static str, v: Option<f64>, default: &Vector6<f64>, positive: bool| match v {
                Some(v) => check(name, v, positive).map(per_axis),
                None => Ok(*default),
            };
            Box::new(Impedance {
                model: model.clone(),
                mass: axes("mass", gains.mass, &d.mass, true)?,
                damping: axes("damping", gains.damping, &d.damping, false)?,
                stiffness: axes("stiffness", gains.stiffness, &d.stiffness, false)?,
            })
        }
        ControllerKind::Feedforward => Box::new(Feedforward { model: model.clone() }),
    })
}
