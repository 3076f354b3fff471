//! Dynamics by the generalized momentum approach (section 3 of the paper).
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
//! | gravity | [`gravity`] | G_E, eqs. 76–78 | |
//!
//! The equation of motion in the Euler system, with an external wrench w = [F; M] applied to the
//! platform at P (force and moment in {B}), is
//!
//! I_E(x) ẍ + V_E(x, ẋ) ẋ + G_E(x) = J_Eᵀ τ + Tᵀ w,
//!
//! so the actuator forces are τ = J_E⁻ᵀ (I_E ẍ + V_E ẋ + G_E − Tᵀ w) (eq. 27) and the forward
//! dynamics is ẍ = I_E⁻¹ (J_Eᵀ τ + Tᵀ w − V_E ẋ − G_E). τ_i is the force actuator i applies along
//! +z_B on its moving part, N.

pub mod actuators;
pub mod batch;
pub mod fast;
pub mod gravity;
pub mod links_rotation;
pub mod links_translation;
pub mod platform;

use nalgebra::{Matrix6, Vector6};

pub use fast::{forward_dynamics_fast, inverse_dynamics_fast};
pub use gravity::Gravity;

use crate::error::{Error, Result};
use crate::kinematics::{self, PoseKinematics, RateKinematics, check_inputs};
use crate::linalg::cholesky_solve;
use crate::model::Model;
use crate::scalar::Real;

/// Smallest Cholesky pivot of I_E (relative to its diagonal entry) accepted by the forward
/// dynamics. I_E is symmetric positive definite wherever J_E is regular (it contains
/// m_A J_Eᵀ J_E), so this only trips on corrupted input; 10⁻¹² is far below any physical model's.
pub const INERTIA_SINGULARITY_PIVOT_RATIO: f64 = 1e-12;

/// The equivalent virtual platform of one body group: its I_E and V_E in the Euler system.
#[derive(Debug, Clone, Copy)]
pub struct GroupMatrices<S: Real> {
    /// Inertia matrix I_E (6×6).
    pub i_e: Matrix6<S>,
    /// Coriolis and centripetal matrix V_E (6×6); V_E ẋ is the velocity-dependent force.
    pub v_e: Matrix6<S>,
}

impl<S: Real> GroupMatrices<S> {
    fn zeros() -> Self {
        Self { i_e: Matrix6::zeros(), v_e: Matrix6::zeros() }
    }
    /// I_E ẍ + V_E ẋ: the inertial generalized force of the group.
    pub fn inertial_force(&self, x_dot: &Vector6<S>, x_ddot: &Vector6<S>) -> Vector6<S> {
        self.i_e * x_ddot + self.v_e * x_dot
    }
}

/// I_E, V_E and G_E of the whole manipulator, with each group's share.
#[derive(Debug, Clone, Copy)]
pub struct EquationOfMotion<S: Real> {
    /// Mobile platform (eqs. 32–33).
    pub platform: GroupMatrices<S>,
    /// Six actuators (eqs. 40–41).
    pub actuators: GroupMatrices<S>,
    /// Six links, translation (eqs. 54–55).
    pub links_translation: GroupMatrices<S>,
    /// Six links, rotation (eqs. 73–74).
    pub links_rotation: GroupMatrices<S>,
    /// G_E by body group (eqs. 76–78).
    pub gravity: Gravity<S>,
    /// I_E, the sum over the groups.
    pub i_e: Matrix6<S>,
    /// V_E, the sum over the groups.
    pub v_e: Matrix6<S>,
    /// G_E, the sum over the groups.
    pub g_e: Vector6<S>,
}

impl<S: Real> EquationOfMotion<S> {
    fn zeros() -> Self {
        let z = GroupMatrices::zeros();
        let v = Vector6::zeros();
        Self {
            platform: z,
            actuators: z,
            links_translation: z,
            links_rotation: z,
            gravity: Gravity { platform: v, actuators: v, links: v },
            i_e: Matrix6::zeros(),
            v_e: Matrix6::zeros(),
            g_e: v,
        }
    }
}

/// The actuator forces of one state and what each part of the model contributes; the six
/// contributions add up to `tau`.
#[derive(Debug, Clone, Copy)]
pub struct ActuatorForces<S: Real> {
    /// τ, N.
    pub tau: Vector6<S>,
    /// Inertial share of the mobile platform, N.
    pub platform: Vector6<S>,
    /// Inertial share of the actuators, N.
    pub actuators: Vector6<S>,
    /// Inertial share of the links' translation, N.
    pub links_translation: Vector6<S>,
    /// Inertial share of the links' rotation, N.
    pub links_rotation: Vector6<S>,
    /// Share of gravity (all bodies), N.
    pub gravity: Vector6<S>,
    /// Share of the external wrench, −J_E⁻ᵀ Tᵀ w, N.
    pub wrench: Vector6<S>,
    /// The generalized force f_E = I_E ẍ + V_E ẋ + G_E − Tᵀ w = J_Eᵀ τ.
    pub f_e: Vector6<S>,
}

/// Scratch and results of the algorithms, one per thread. It is plain data on the stack
/// (fixed-size matrices): building one and running the algorithms allocates nothing.
#[derive(Debug, Clone, Copy)]
pub struct Workspace<S: Real> {
    /// Stage 1: everything that depends on x.
    pub pose: PoseKinematics<S>,
    /// Stage 2: everything that depends on x and ẋ.
    pub rates: RateKinematics<S>,
    /// I_E, V_E, G_E and their split by body group.
    pub eom: EquationOfMotion<S>,
    /// Output of [`inverse_dynamics`].
    pub forces: ActuatorForces<S>,
    /// l̈ of the last [`inverse_dynamics`] call, m/s².
    pub l_ddot: Vector6<S>,
}

impl<S: Real> Workspace<S> {
    /// A workspace for `model`, initialized at the home pose at rest.
    pub fn new(model: &Model) -> Self {
        let home = model.home.map(S::constant);
        let pose = PoseKinematics::new(model, &home).expect("the home pose of a validated model is regular");
        let rates = RateKinematics::new(&pose, &Vector6::zeros()).expect("zero velocity is finite");
        let z = Vector6::zeros();
        Workspace {
            pose,
            rates,
            eom: EquationOfMotion::zeros(),
            forces: ActuatorForces {
                tau: z,
                platform: z,
                actuators: z,
                links_translation: z,
                links_rotation: z,
                gravity: z,
                wrench: z,
                f_e: z,
            },
            l_ddot: z,
        }
    }
}

/// Fills the kinematics (stages 1 and 2) and I_E, V_E, G_E of every body group at (x, ẋ).
///
/// Errors: a non-finite input, or a pose that is unreachable, singular or outside the stroke.
pub fn equation_of_motion<'w, S: Real>(
    model: &Model,
    ws: &'w mut Workspace<S>,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
) -> Result<&'w EquationOfMotion<S>> {
    ws.pose = PoseKinematics::new(model, x)?;
    ws.rates = RateKinematics::new(&ws.pose, x_dot)?;
    let (pk, rk) = (&ws.pose, &ws.rates);
    let eom = &mut ws.eom;
    eom.platform = platform::equivalent_platform(model, pk, rk);
    eom.actuators = actuators::equivalent_platform(model, pk, rk);
    eom.links_translation = links_translation::equivalent_platform(model, pk, rk);
    eom.links_rotation = links_rotation::equivalent_platform(model, pk, rk);
    eom.gravity = gravity::generalized_gravity(model, pk);
    eom.i_e = eom.platform.i_e + eom.actuators.i_e + eom.links_translation.i_e + eom.links_rotation.i_e;
    eom.v_e = eom.platform.v_e + eom.actuators.v_e + eom.links_translation.v_e + eom.links_rotation.v_e;
    eom.g_e = eom.gravity.total();
    Ok(&ws.eom)
}

/// Tᵀ w: the generalized force (Euler system) of a wrench w = [F; M] applied at P, in {B}.
fn wrench_force<S: Real>(pk: &PoseKinematics<S>, wrench: &Vector6<S>) -> Vector6<S> {
    pk.t().transpose() * wrench
}

/// Inverse dynamics (eq. 27): the actuator forces τ that produce ẍ at (x, ẋ) under the external
/// wrench `wrench` = [F; M] on the platform (in {B}, at P; `None` for free motion), with the share
/// of each body group. Also fills l̈ in the workspace. Does not allocate.
pub fn inverse_dynamics<'w, S: Real>(
    model: &Model,
    ws: &'w mut Workspace<S>,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    x_ddot: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
) -> Result<&'w ActuatorForces<S>> {
    check_inputs(&[("acceleration", x_ddot)], wrench)?;
    equation_of_motion(model, ws, x, x_dot)?;
    let (pk, eom) = (&ws.pose, &ws.eom);
    let share = |g: &GroupMatrices<S>| pk.actuator_forces(&g.inertial_force(x_dot, x_ddot));
    let q_w = wrench.map_or_else(Vector6::zeros, |w| wrench_force(pk, w));
    let f_e = eom.i_e * x_ddot + eom.v_e * x_dot + eom.g_e - q_w;
    ws.forces = ActuatorForces {
        tau: pk.actuator_forces(&f_e),
        platform: share(&eom.platform),
        actuators: share(&eom.actuators),
        links_translation: share(&eom.links_translation),
        links_rotation: share(&eom.links_rotation),
        gravity: pk.actuator_forces(&eom.g_e),
        wrench: -pk.actuator_forces(&q_w),
        f_e,
    };
    ws.l_ddot = kinematics::actuator_acceleration(pk, &ws.rates, x_ddot);
    Ok(&ws.forces)
}

/// Forward dynamics: ẍ = I_E⁻¹ (J_Eᵀ τ + Tᵀ w − V_E ẋ − G_E) at (x, ẋ) under actuator forces τ
/// and the external wrench `wrench` (as in [`inverse_dynamics`]). Does not allocate.
pub fn forward_dynamics<S: Real>(
    model: &Model,
    ws: &mut Workspace<S>,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    tau: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
) -> Result<Vector6<S>> {
    check_inputs(&[("actuator forces", tau)], wrench)?;
    equation_of_motion(model, ws, x, x_dot)?;
    let (pk, eom) = (&ws.pose, &ws.eom);
    let q_w = wrench.map_or_else(Vector6::zeros, |w| wrench_force(pk, w));
    let rhs = pk.j_e.transpose() * tau + q_w - eom.v_e * x_dot - eom.g_e;
    cholesky_solve(&eom.i_e, &rhs, INERTIA_SINGULARITY_PIVOT_RATIO)
        .map_err(|pivot_ratio| Error::SingularInertia { pivot_ratio })
}
