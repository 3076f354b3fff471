//! The paper's matrix form, for 6-PUS mechanisms (the RCID and its relatives: inclined rails,
//! per-leg link lengths, an offset platform centre of mass are all allowed).
//!
//! Each body group yields its "equivalent virtual platform": an inertia matrix I_E and a
//! Coriolis/centripetal matrix V_E in the Euler system, which add because they act on the same ẋ:
//!
//! | group | module | I_E | V_E |
//! |---|---|---|---|
//! | mobile platform | [`platform`] | eq. 32 | eq. 33 |
//! | six actuators | [`actuators`] | eq. 40 | eq. 41 |
//! | links, translation | [`links_translation`] | eq. 54 | eq. 55 |
//! | links, rotation | [`links_rotation`] | eq. 73 | eq. 74 |
//! | the drives' rotors | [`actuators::rotors`] | J_Eᵀ J_r J_E | J_Eᵀ J_r J̇_E |
//! | gravity | [`gravity`] | G_E, eqs. 76–78 | |
//!
//! With a rail d_i in place of the paper's z_B, every equation keeps its form: the slider moves
//! with q̇_i d_i, and d_i replaces z_B in J_Bi (eq. 47) and J_Di (eq. 66). This is the readable
//! statement of the paper and a reference for the fast path ([`super::fast`]), which every type
//! uses.

pub mod actuators;
pub mod gravity;
pub mod links_rotation;
pub mod links_translation;
pub mod platform;

use nalgebra::{Matrix6, Vector3, Vector6};

pub use gravity::Gravity;

use super::INERTIA_SINGULARITY_PIVOT_RATIO;
use crate::error::{Error, Result};
use crate::kinematics::{PoseKinematics, RateKinematics, check_inputs};
use crate::legs::{Legs, PusLeg};
use crate::linalg::cholesky_solve;
use crate::model::Model;
use crate::platform::Platform;
use crate::scalar::Real;

/// A 6-PUS model seen by the matrix form: its legs, platform and gravity.
#[derive(Debug, Clone, Copy)]
pub struct PaperModel<'a> {
    /// The six legs.
    pub legs: &'a [PusLeg; 6],
    /// The platform.
    pub platform: &'a Platform,
    /// g in {B}, m/s².
    pub gravity: Vector3<f64>,
    /// The drives' reflected rotor inertias J_r,i, kg (zero without a drive).
    pub rotors: [f64; 6],
}

impl<'a> PaperModel<'a> {
    /// The matrix form of `model`, which must be a 6-PUS.
    pub fn new(model: &'a Model) -> Result<Self> {
        match &model.mechanism().legs {
            Legs::Pus(legs) => Ok(PaperModel {
                legs,
                platform: model.platform(),
                gravity: model.gravity(),
                rotors: model.drive().map_or([0.0; 6], |d| d.reflected_inertias()),
            }),
            _ => Err(Error::Unsupported {
                what: "the paper's matrix form",
                supported: "6-PUS",
                kind: model.kind().name(),
            }),
        }
    }
    /// m_A, kg (one value for all sliders).
    pub fn slider_mass(&self) -> f64 {
        self.legs[0].slider_mass
    }
}

/// The equivalent virtual platform of one body group: its I_E and V_E in the Euler system.
#[derive(Debug, Clone, Copy)]
pub struct GroupMatrices<S: Real> {
    /// Inertia matrix I_E (6×6).
    pub i_e: Matrix6<S>,
    /// Coriolis and centripetal matrix V_E (6×6); V_E ẋ is the velocity-dependent force.
    pub v_e: Matrix6<S>,
}

impl<S: Real> GroupMatrices<S> {
    /// I_E ẍ + V_E ẋ: the inertial generalized force of the group.
    pub fn inertial_force(&self, x_dot: &Vector6<S>, x_ddot: &Vector6<S>) -> Vector6<S> {
        self.i_e * x_ddot + self.v_e * x_dot
    }
}

/// I_E, V_E and G_E of the whole manipulator, with each group's share.
#[derive(Debug, Clone, Copy)]
pub struct EquationOfMotion<S: Real> {
    /// The pose kinematics it was formed at.
    pub pose: PoseKinematics<S>,
    /// The rate kinematics it was formed at.
    pub rates: RateKinematics<S>,
    /// Mobile platform (eqs. 32–33).
    pub platform: GroupMatrices<S>,
    /// Six actuators (eqs. 40–41).
    pub actuators: GroupMatrices<S>,
    /// Six links, translation (eqs. 54–55).
    pub links_translation: GroupMatrices<S>,
    /// Six links, rotation (eqs. 73–74).
    pub links_rotation: GroupMatrices<S>,
    /// The drives' rotors (zero without a drive).
    pub rotors: GroupMatrices<S>,
    /// G_E by body group (eqs. 76–78).
    pub gravity: Gravity<S>,
    /// I_E, the sum over the groups.
    pub i_e: Matrix6<S>,
    /// V_E, the sum over the groups.
    pub v_e: Matrix6<S>,
    /// G_E, the sum over the groups.
    pub g_e: Vector6<S>,
}

/// The kinematics (stages 1 and 2) and I_E, V_E, G_E of every body group at (x, ẋ).
///
/// Errors: a model that is not a 6-PUS, a non-finite input, or a pose that is unreachable,
/// singular or outside the stroke.
pub fn equation_of_motion<S: Real>(
    model: &Model,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
) -> Result<EquationOfMotion<S>> {
    let pm = PaperModel::new(model)?;
    let pk = PoseKinematics::new(model, x)?;
    let rk = RateKinematics::new(model, &pk, x_dot)?;
    let platform = platform::equivalent_platform(&pm, &pk, &rk);
    let actuators = actuators::equivalent_platform(&pm, &pk, &rk);
    let links_translation = links_translation::equivalent_platform(&pm, &pk, &rk);
    let links_rotation = links_rotation::equivalent_platform(&pm, &pk, &rk);
    let rotors = actuators::rotors(&pm, &pk, &rk);
    let gravity = gravity::generalized_gravity(&pm, &pk);
    let i_e = platform.i_e + actuators.i_e + links_translation.i_e + links_rotation.i_e + rotors.i_e;
    let v_e = platform.v_e + actuators.v_e + links_translation.v_e + links_rotation.v_e + rotors.v_e;
    let g_e = gravity.total();
    Ok(EquationOfMotion {
        pose: pk,
        rates: rk,
        platform,
        actuators,
        links_translation,
        links_rotation,
        rotors,
        gravity,
        i_e,
        v_e,
        g_e,
    })
}

/// Tᵀ w: the generalized force (Euler system) of a wrench w = [F; M] applied at P, in {B}.
pub fn wrench_force<S: Real>(pk: &PoseKinematics<S>, wrench: &Vector6<S>) -> Vector6<S> {
    pk.t().transpose() * wrench
}

/// Inverse dynamics in the matrix form (eq. 27): τ = J_E⁻ᵀ (I_E ẍ + V_E ẋ + G_E − Tᵀ w).
pub fn inverse_dynamics<S: Real>(
    model: &Model,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    x_ddot: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
) -> Result<Vector6<S>> {
    check_inputs(&[("acceleration", x_ddot)], wrench)?;
    let eom = equation_of_motion(model, x, x_dot)?;
    let q_w = wrench.map_or_else(Vector6::zeros, |w| wrench_force(&eom.pose, w));
    Ok(eom.pose.actuator_forces(&(eom.i_e * x_ddot + eom.v_e * x_dot + eom.g_e - q_w)))
}

/// Forward dynamics in the matrix form: ẍ = I_E⁻¹ (J_Eᵀ τ + Tᵀ w − V_E ẋ − G_E).
pub fn forward_dynamics<S: Real>(
    model: &Model,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    tau: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
) -> Result<Vector6<S>> {
    check_inputs(&[("actuator forces", tau)], wrench)?;
    let eom = equation_of_motion(model, x, x_dot)?;
    let q_w = wrench.map_or_else(Vector6::zeros, |w| wrench_force(&eom.pose, w));
    let rhs = eom.pose.j_e().transpose() * tau + q_w - eom.v_e * x_dot - eom.g_e;
    cholesky_solve(&eom.i_e, &rhs, INERTIA_SINGULARITY_PIVOT_RATIO)
        .map_err(|pivot_ratio| Error::SingularInertia { pivot_ratio })
}
