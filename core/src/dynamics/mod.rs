//! Dynamics by the generalized momentum approach (section 3 of the paper), for every leg type.
//!
//! The equation of motion in the Euler system, with an external wrench w = [F; M] applied to the
//! platform at P (force and moment in {B}), is
//!
//! I_E(x) ẍ + V_E(x, ẋ) ẋ + G_E(x) = J_Eᵀ τ + Tᵀ w,
//!
//! so the actuator forces are τ = J_E⁻ᵀ (I_E ẍ + V_E ẋ + G_E − Tᵀ w) (eq. 27) and the forward
//! dynamics is ẍ = I_E⁻¹ (J_Eᵀ τ + Tᵀ w − V_E ẋ − G_E). τ_i is the generalized force of actuator
//! i (N along the rail or the leg, or N·m about the motor axis for 6-RUS), so that the
//! actuators' power is Σ τ_i q̇_i.
//!
//! - [`fast`]: every type, each body's momentum rate projected through its Jacobian, no 6×6
//!   matrices (the control-loop path);
//! - [`inverse_dynamics`]: the same with the share of each body group (the platform, the type's
//!   leg bodies, gravity, the wrench), filling a [`Workspace`];
//! - the std crate's `pardyn::dynamics::paper`: the paper's matrix form, I_E and V_E per body
//!   group with its equation numbers, for 6-PUS (the RCID and its relatives), and
//!   `pardyn::dynamics::batch`: many states on all cores.

pub mod fast;

use nalgebra::{Vector3, Vector6};

pub use fast::{forward_dynamics_fast, inverse_dynamics_at, inverse_dynamics_fast};

use crate::error::Result;
use crate::kinematics::{self, PoseKinematics, RateKinematics, check_inputs, finite_result, overflow_of};
use crate::legs::Leg;
use crate::model::Model;
use crate::scalar::Real;
use crate::with_legs;

/// Smallest Cholesky pivot of the inertia matrix (relative to its diagonal entry) accepted by the
/// forward dynamics. The inertia is symmetric positive definite wherever J_C is regular, so this
/// only trips on corrupted input; 10⁻¹² is far below any physical model's.
pub const INERTIA_SINGULARITY_PIVOT_RATIO: f64 = 1e-12;

/// The actuator forces of one state and what each part of the model contributes; the
/// contributions add up to `tau`.
#[derive(Debug, Clone, Copy)]
pub struct ActuatorForces<S: Real> {
    /// τ (N, or N·m for 6-RUS).
    pub tau: Vector6<S>,
    /// Inertial share of the mobile platform.
    pub platform: Vector6<S>,
    /// Inertial share of each body group of the legs, in the order of the type's group names
    /// ([`crate::legs::Mechanism::groups`]; unused entries are zero): 6-PUS actuators (sliders),
    /// links_translation, links_rotation; 6-UPS cylinders, pistons; 6-RUS cranks,
    /// links_translation, links_rotation.
    pub legs: [Vector6<S>; 3],
    /// Share of gravity (all bodies).
    pub gravity: Vector6<S>,
    /// Share of the external wrench, −J_E⁻ᵀ Tᵀ w.
    pub wrench: Vector6<S>,
    /// Share of the actuators' friction, τ_f ([`crate::friction`]; zero without friction).
    pub friction: Vector6<S>,
    /// Share of the drives' rotors, J_r q̈ ([`crate::drive`]; zero without rotor inertia).
    pub rotors: Vector6<S>,
    /// The generalized force the mechanism's bodies receive in the Euler system,
    /// f_E = J_Eᵀ (τ − τ_f − J_r q̈) = I_E ẍ + V_E ẋ + G_E − Tᵀ w (the rotors, which turn with
    /// the actuator coordinates alone, and the friction left out).
    pub f_e: Vector6<S>,
}

impl<S: Real> ActuatorForces<S> {
    /// The shares of `model` that add up to `tau`, named as the breakdown columns name them
    /// (`tau_<name>1..6`): `platform`, the model's leg body groups
    /// ([`crate::legs::Mechanism::groups`]), `gravity`, `wrench`, and `friction` and `rotors`
    /// where the model has a `[friction]` section and rotor inertia in its `[drive]`.
    pub fn shares<'a>(&'a self, model: &Model) -> impl Iterator<Item = (&'static str, &'a Vector6<S>)> + 'a {
        let groups = model.mechanism().groups();
        let friction = model.friction().is_some();
        let rotors = model.drive().is_some_and(|d| d.has_inertia());
        [("platform", &self.platform)]
            .into_iter()
            .chain(groups.iter().copied().zip(&self.legs))
            .chain([("gravity", &self.gravity), ("wrench", &self.wrench)])
            .chain(friction.then_some(("friction", &self.friction)))
            .chain(rotors.then_some(("rotors", &self.rotors)))
    }
}

impl<S: Real> Default for ActuatorForces<S> {
    /// All zero.
    fn default() -> Self {
        let z = Vector6::zeros();
        ActuatorForces {
            tau: z,
            platform: z,
            legs: [z; 3],
            gravity: z,
            wrench: z,
            friction: z,
            rotors: z,
            f_e: z,
        }
    }
}

/// Scratch and results of the algorithms, one per thread. It is plain data on the stack
/// (fixed-size matrices): building one and running the algorithms allocates nothing.
#[derive(Debug, Clone, Copy)]
pub struct Workspace<S: Real> {
    /// Stage 1: everything that depends on x.
    pub pose: PoseKinematics<S>,
    /// Stage 2: everything that depends on x and ẋ.
    pub rates: RateKinematics<S>,
    /// Output of [`inverse_dynamics`].
    pub forces: ActuatorForces<S>,
    /// q̈ of the last [`inverse_dynamics`] call (m/s², or rad/s² for 6-RUS).
    pub l_ddot: Vector6<S>,
}

impl<S: Real> Workspace<S> {
    /// A workspace for `model`, initialized at the home pose at rest (zeros where a model made
    /// by hand has a home that is not usable: the calls report that pose's error, and every
    /// call overwrites the scratch).
    pub fn new(model: &Model) -> Self {
        let home = model.home_pose().map(S::constant);
        let pose = PoseKinematics::new(model, &home).unwrap_or_else(|_| PoseKinematics::zeroed());
        let rates =
            RateKinematics::new(model, &pose, &Vector6::zeros()).unwrap_or_else(|_| RateKinematics::zeroed());
        Workspace { pose, rates, forces: ActuatorForces::default(), l_ddot: Vector6::zeros() }
    }
}

/// Inverse dynamics (eq. 27) with the share of each body group: the actuator forces τ that
/// produce ẍ at (x, ẋ) under the external wrench `wrench` = [F; M] on the platform (in {B}, at P;
/// `None` for free motion). Also fills the kinematics and q̈ in the workspace. Does not allocate.
///
/// The inertial shares are each group's momentum rate projected as on the fast path
/// ([`fast`]), with gravity left out; the gravity share is the projection of every weight.
pub fn inverse_dynamics<'w, S: Real>(
    model: &Model,
    ws: &'w mut Workspace<S>,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    x_ddot: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
) -> Result<&'w ActuatorForces<S>> {
    with_legs!(&model.mechanism().legs, legs => breakdown(model, legs, ws, x, x_dot, x_ddot, wrench))
}

fn breakdown<'w, S: Real, L: Leg>(
    model: &Model,
    legs: &[L; 6],
    ws: &'w mut Workspace<S>,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    x_ddot: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
) -> Result<&'w ActuatorForces<S>> {
    check_inputs(&[("acceleration", x_ddot)], wrench)?;
    ws.pose.set_of_legs(model.mechanism(), legs, x, true)?;
    ws.rates = RateKinematics::of_legs(legs, &ws.pose, x_dot)?;
    let pk = &ws.pose;
    let (u, bias) = fast::twist_and_bias(pk, x_dot);
    let u_dot = fast::twist_rate(pk, &bias, x_ddot);
    let zero3 = Vector3::zeros();
    let p = model.platform();
    // A load on the platform's twist and a direct part, mapped to actuator forces.
    let to_tau = |f: &Vector6<S>, direct: &Vector6<S>| pk.actuator_forces_from_wrench(f) + direct;
    let platform = to_tau(
        &p.forces(&pk.b_r_p, &fast::tail(&u), &fast::head(&u_dot), &fast::tail(&u_dot), &zero3),
        &Vector6::zeros(),
    );
    let mut group_f = [Vector6::zeros(); 3];
    let mut group_direct = [Vector6::zeros(); 3];
    let mut friction = Vector6::zeros();
    let mut rotors = Vector6::zeros();
    let (model_friction, drive) = (model.friction(), model.drive());
    fast::leg_loads(legs, pk, &u, &u_dot, &zero3, |i, k, load, m| {
        group_f[k] += fast::stack(&load.f, &pk.b_p_i[i].cross(&load.f));
        group_direct[k][i] += load.tau;
        if k == 0 {
            if let Some(f) = model_friction {
                friction[i] = f.force(i, m.q_dot);
            }
            if let Some(d) = drive {
                rotors[i] = m.q_ddot * S::constant(d.reflected_inertia(i));
            }
        }
    });
    let gravity = gravity_of(model, legs, pk);
    let wrench_share = wrench.map_or_else(Vector6::zeros, |w| -pk.actuator_forces_from_wrench(w));
    let legs_share: [Vector6<S>; 3] = core::array::from_fn(|k| to_tau(&group_f[k], &group_direct[k]));
    let rigid = platform + legs_share[0] + legs_share[1] + legs_share[2] + gravity + wrench_share;
    let tau = rigid + friction + rotors;
    if !finite_result(&tau) {
        return Err(overflow_of("tau", &tau, &[("pose", x), ("velocity", x_dot), ("acceleration", x_ddot)]));
    }
    ws.forces = ActuatorForces {
        tau,
        platform,
        legs: legs_share,
        gravity,
        wrench: wrench_share,
        friction,
        rotors,
        f_e: pk.j_e().tr_mul(&rigid),
    };
    ws.l_ddot = kinematics::actuator_acceleration(pk, &ws.rates, x_ddot);
    Ok(&ws.forces)
}

/// The gravity share of the actuator forces at the pose of `pk` ([`ActuatorForces::gravity`]):
/// every body's weight at rest, projected onto the actuators. It does not depend on the motion,
/// and needs no stroke check (the pose kinematics is given).
pub fn gravity_forces<S: Real>(model: &Model, pk: &PoseKinematics<S>) -> Vector6<S> {
    with_legs!(&model.mechanism().legs, legs => gravity_of(model, legs, pk))
}

fn gravity_of<S: Real, L: Leg>(model: &Model, legs: &[L; 6], pk: &PoseKinematics<S>) -> Vector6<S> {
    // Every body at rest under g (the loads are linear in g and independent of motion).
    let (zero3, zero6) = (Vector3::zeros(), Vector6::zeros());
    let g = model.gravity().map(S::constant);
    let mut grav_f = model.platform().forces(&pk.b_r_p, &zero3, &zero3, &zero3, &g);
    let mut grav_direct = Vector6::zeros();
    fast::leg_loads(legs, pk, &zero6, &zero6, &g, |i, _, load, _| {
        grav_f += fast::stack(&load.f, &pk.b_p_i[i].cross(&load.f));
        grav_direct[i] += load.tau;
    });
    pk.actuator_forces_from_wrench(&grav_f) + grav_direct
}

/// Forward dynamics: ẍ = I_E⁻¹ (J_Eᵀ (τ − τ_f) + Tᵀ w − V_E ẋ − G_E) at (x, ẋ) under actuator
/// forces τ (less the friction τ_f(q̇) where the model has one; I_E and V_E include the drives'
/// rotors)
/// and the external wrench `wrench` (as in [`inverse_dynamics`]); fills the kinematics of the
/// workspace. Does not allocate.
pub fn forward_dynamics<S: Real>(
    model: &Model,
    ws: &mut Workspace<S>,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    tau: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
) -> Result<Vector6<S>> {
    let x_ddot = forward_dynamics_fast(model, x, x_dot, tau, wrench)?;
    ws.pose = PoseKinematics::new(model, x)?;
    ws.rates = RateKinematics::new(model, &ws.pose, x_dot)?;
    Ok(x_ddot)
}
