//! The drives: what turns a motor into each actuator coordinate (`[drive]`, `family-model.md`
//! "Drives"), per actuator i.
//!
//! **Mechanics.** The motor turns by ω_m = r_i q̇_i (`ratio` r_i: rad/m for a ball screw,
//! 2π·gear/lead; the gear ratio of a 6-RUS servo). Its rotor, with the coupling and the screw
//! (`rotor_inertia` J_m about the motor axis), stores ½ J_m ω_m² = ½ (r_i² J_m) q̇_i²: a reflected
//! inertia J_r = r_i² J_m on the actuated joint (MuJoCo's and Pinocchio's `armature`), which adds
//! J_r q̈_i to τ_i in the inverse dynamics and J_r c_i c_iᵀ (c_i row i of J_C) to the twist-space
//! inertia of the forward dynamics.
//!
//! **Transmission.** τ_i is the generalized force on the actuated joint (what the inverse
//! dynamics gives). While the motor drives the load (τ_i q̇_i ≥ 0) its torque is
//! T_i = τ_i/(r_i η); while the load drives the motor, T_i = τ_i η_b / r_i (`efficiency` η,
//! `back_efficiency` η_b, both in (0, 1]). The switch is smoothed like the Coulomb friction
//! ([`crate::friction`]): T_i = (τ_i/r_i) f with, for s = tanh(q̇_i/v_s),
//!
//! f = 1 + c̄ sgn(τ_i) s + ĉ s tanh(s/δ),  c̄ = (c⁺ + c⁻)/2,  ĉ = (c⁺ − c⁻)/2,
//! c⁺ = 1/η − 1,  c⁻ = 1 − η_b,  δ = 0.05,
//!
//! which is 1/η while the motor drives and η_b while it is driven (|q̇_i| ≫ v_s), smooth in q̇_i,
//! continuous in τ_i, and keeps the transmission's loss τ_i q̇_i (f − 1) ≥ 0 at every speed (f ≥ 1
//! where τ_i q̇_i > 0, f ≤ 1 where it is < 0). f > 0 depends on τ_i through its sign only, so
//! the map inverts in closed form ([`Drive::joint_force`]) and a forward dynamics driven by motor
//! torques stays smooth.
//!
//! **Electrics** (SI, with the torque constant k_t = back-EMF constant): current I = T/k_t,
//! voltage U = R I + k_t ω_m, electrical power U I = R I² + T ω_m (copper loss plus the motor's
//! mechanical power), and the mechanical power at the joint τ_i q̇_i; the difference T ω_m − τ_i q̇_i
//! is the transmission's loss.

use nalgebra::Vector6;

use crate::scalar::Real;

/// δ of the transmission's smoothing (module docs): s tanh(s/δ) is |s| to within 10⁻¹⁷ where
/// |s| ≥ 20 δ = 1, i.e. at the speeds where tanh(q̇/v_s) has reached its end.
const TRANSMISSION_BLEND: f64 = 0.05;

/// The drives of the six actuators (per actuator; SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Drive {
    /// r_i, motor radians per unit of q_i (rad/m, or rad/rad for 6-RUS), > 0.
    pub ratio: [f64; 6],
    /// J_m, the rotor's moment of inertia about the motor axis (with coupling and screw), kg·m², ≥ 0.
    pub rotor_inertia: [f64; 6],
    /// η, the transmission's efficiency while the motor drives the load, in (0, 1].
    pub efficiency: [f64; 6],
    /// η_b, while the load drives the motor, in (0, 1].
    pub back_efficiency: [f64; 6],
    /// k_t, N·m/A (the back-EMF constant in V·s/rad).
    pub torque_constant: Option<[f64; 6]>,
    /// R, Ω (winding resistance, in the convention of k_t).
    pub resistance: Option<[f64; 6]>,
    /// The bus voltage, V.
    pub voltage: Option<[f64; 6]>,
    /// The peak current, A.
    pub current_peak: Option<[f64; 6]>,
    /// The continuous current, A (≤ the peak).
    pub current_continuous: Option<[f64; 6]>,
    /// The motor's rated speed, rad/s.
    pub speed: Option<[f64; 6]>,
    /// v_s, the joint speed over which the transmission's direction of power changes (m/s or
    /// rad/s; the model's friction velocity scale).
    pub velocity_scale: f64,
    /// r_i² J_m, the reflected inertia (kg, or kg·m² for 6-RUS).
    pub(crate) reflected: [f64; 6],
}

/// One actuator's motor at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotorPoint {
    /// T, N·m.
    pub torque: f64,
    /// ω_m = r q̇, rad/s.
    pub speed: f64,
    /// I = T/k_t, A.
    pub current: f64,
    /// U = R I + k_t ω_m, V.
    pub voltage: f64,
    /// T ω_m, the motor shaft's power, W.
    pub mechanical_power: f64,
    /// U I, W (negative while it regenerates).
    pub electrical_power: f64,
    /// R I², W.
    pub copper_loss: f64,
}

/// A key of `[drive]` that a computation needs and the model's drive lacks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MissingKey(pub &'static str);

impl Drive {
    /// Builds the drive from validated values (reflected inertias derived).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        ratio: [f64; 6],
        rotor_inertia: [f64; 6],
        efficiency: [f64; 6],
        back_efficiency: [f64; 6],
        electrics: [Option<[f64; 6]>; 6],
        velocity_scale: f64,
    ) -> Self {
        let [torque_constant, resistance, voltage, current_peak, current_continuous, speed] = electrics;
        let reflected = core::array::from_fn(|i| ratio[i] * ratio[i] * rotor_inertia[i]);
        Drive {
            ratio,
            rotor_inertia,
            efficiency,
            back_efficiency,
            torque_constant,
            resistance,
            voltage,
            current_peak,
            current_continuous,
            speed,
            velocity_scale,
            reflected,
        }
    }

    /// J_r,i = r_i² J_m,i of actuator index `i` (0-based): kg, or kg·m² for 6-RUS.
    #[inline(always)]
    pub fn reflected_inertia(&self, i: usize) -> f64 {
        self.reflected[i]
    }

    /// The six reflected inertias.
    pub fn reflected_inertias(&self) -> [f64; 6] {
        self.reflected
    }

    /// Whether any actuator has a rotor inertia (otherwise the mechanics is unchanged).
    pub fn has_inertia(&self) -> bool {
        self.reflected.iter().any(|&j| j != 0.0)
    }

    /// f of the smoothed transmission (module docs) for a joint force of sign `positive` at the
    /// rate `q_dot`: T = (τ/r) f.
    #[inline(always)]
    fn transmission<S: Real>(&self, i: usize, positive: bool, q_dot: S) -> S {
        let (c_plus, c_minus) = (1.0 / self.efficiency[i] - 1.0, 1.0 - self.back_efficiency[i]);
        let (mean, half) = (0.5 * (c_plus + c_minus), 0.5 * (c_plus - c_minus));
        let s = (q_dot * S::constant(1.0 / self.velocity_scale)).tanh();
        let signed = if positive { S::constant(mean) } else { S::constant(-mean) };
        S::one() + s * signed + s * (s * S::constant(1.0 / TRANSMISSION_BLEND)).tanh() * S::constant(half)
    }

    /// The motor torque T_i (N·m) that gives the joint force `tau` (N, or N·m) at the rate
    /// `q_dot`.
    #[inline(always)]
    pub fn motor_torque<S: Real>(&self, i: usize, tau: S, q_dot: S) -> S {
        tau * self.transmission(i, tau.value() >= 0.0, q_dot) * S::constant(1.0 / self.ratio[i])
    }

    /// The joint force τ_i that the motor torque `torque` gives at the rate `q_dot`: the inverse
    /// of [`Drive::motor_torque`] (f > 0, so sgn τ = sgn T).
    #[inline(always)]
    pub fn joint_force<S: Real>(&self, i: usize, torque: S, q_dot: S) -> S {
        torque * S::constant(self.ratio[i]) / self.transmission(i, torque.value() >= 0.0, q_dot)
    }

    /// The motor of actuator index `i` at joint force `tau` and rate `q_dot`; needs
    /// `torque_constant` and `resistance`.
    pub fn motor(&self, i: usize, tau: f64, q_dot: f64) -> Result<MotorPoint, MissingKey> {
        let k_t = self.torque_constant.ok_or(MissingKey("torque_constant"))?[i];
        let r = self.resistance.ok_or(MissingKey("resistance"))?[i];
        let torque = self.motor_torque(i, tau, q_dot);
        let speed = self.ratio[i] * q_dot;
        let current = torque / k_t;
        let voltage = r * current + k_t * speed;
        Ok(MotorPoint {
            torque,
            speed,
            current,
            voltage,
            mechanical_power: torque * speed,
            electrical_power: voltage * current,
            copper_loss: r * current * current,
        })
    }

    /// The six motors at joint forces `tau` and rates `q_dot`.
    pub fn motors(&self, tau: &Vector6<f64>, q_dot: &Vector6<f64>) -> Result<[MotorPoint; 6], MissingKey> {
        let mut out = [MotorPoint::default(); 6];
        for (i, m) in out.iter_mut().enumerate() {
            *m = self.motor(i, tau[i], q_dot[i])?;
        }
        Ok(out)
    }

    /// The largest joint force actuator `i` gives in the direction the motor drives, from its
    /// peak current: k_t I_peak r η (N, or N·m); needs `torque_constant` and `current_peak`.
    pub fn peak_force(&self, i: usize) -> Result<f64, MissingKey> {
        let k_t = self.torque_constant.ok_or(MissingKey("torque_constant"))?[i];
        let peak = self.current_peak.ok_or(MissingKey("current_peak"))?[i];
        Ok(k_t * peak * self.ratio[i] * self.efficiency[i])
    }
}
