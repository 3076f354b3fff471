//! The Lagrange baseline in the Koditschek form, as the paper compares against (section 4):
//! the Coriolis and centripetal matrix from the Christoffel symbols of ∂I/∂x,
//!
//! V_ij(x, ẋ) = ½ Σ_k (∂I_ij/∂x_k + ∂I_ik/∂x_j − ∂I_jk/∂x_i) ẋ_k,
//!
//! and G = ∂U/∂x from the potential energy. The partial derivatives of the inertia matrix and of U
//! are taken by forward-mode automatic differentiation ([`Jet`], six directions at once), so the
//! whole baseline runs on any [`Real`], including the operation counter. The inertia matrix of each
//! body group is the same I_E (it is the Hessian of the kinetic energy, verified against
//! [`super::dynamics`]); only the velocity terms and gravity are formed the Lagrange way.

use nalgebra::{Matrix6, Vector3, Vector6};

use crate::dynamics::paper::{PaperModel, actuators, links_rotation, links_translation, platform};
use crate::error::Result;
use crate::kinematics::PoseKinematics;
use crate::model::Model;
use crate::scalar::{Jet, Real};

/// A body group, or one link of a group, as the rows of the paper's Table 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Body {
    /// The mobile platform.
    Platform,
    /// The six actuators together.
    Actuators,
    /// The translation of link i (0-based).
    LinkTranslation(usize),
    /// The rotation of link i (0-based).
    LinkRotation(usize),
}

impl Body {
    /// Every body of the manipulator: platform, actuators, and each link's translation and rotation.
    pub fn all() -> impl Iterator<Item = Body> {
        [Body::Platform, Body::Actuators]
            .into_iter()
            .chain((0..6).map(Body::LinkTranslation))
            .chain((0..6).map(Body::LinkRotation))
    }
}

/// The inertia matrix (Euler system) of one body: eqs. 32, 40, 54 or 73.
pub fn body_inertia<S: Real>(pm: &PaperModel, pk: &PoseKinematics<S>, body: Body) -> Matrix6<S> {
    match body {
        Body::Platform => platform::inertia_matrix(pm, pk),
        Body::Actuators => actuators::inertia_matrix(pm, pk),
        Body::LinkTranslation(i) => links_translation::link_inertia_matrix(pm, pk, i),
        Body::LinkRotation(i) => links_rotation::link_inertia_matrix(pm, pk, i),
    }
}

/// Pose kinematics carrying the six partial derivatives ∂/∂x_k.
pub type JetKinematics<S> = PoseKinematics<Jet<S, 6>>;

/// Pose kinematics at x seeded for ∂/∂x_k, k = 0..5.
pub fn jet_kinematics<S: Real>(model: &Model, x: &Vector6<S>) -> Result<JetKinematics<S>> {
    PoseKinematics::new(model, &Vector6::from_fn(|k, _| Jet::variable(x[k], k)))
}

/// I(x) and ∂I/∂x_k of one body.
pub fn inertia_partials<S: Real>(
    pm: &PaperModel,
    pk: &JetKinematics<S>,
    body: Body,
) -> (Matrix6<S>, [Matrix6<S>; 6]) {
    let i = body_inertia(pm, pk, body);
    (i.map(|e| e.re), std::array::from_fn(|k| i.map(|e| e.eps[k])))
}

/// V from the Christoffel symbols: V_ij = ½ Σ_k (∂_k I_ij + ∂_j I_ik − ∂_i I_jk) ẋ_k.
pub fn christoffel_coriolis<S: Real>(partials: &[Matrix6<S>; 6], x_dot: &Vector6<S>) -> Matrix6<S> {
    let half = S::constant(0.5);
    Matrix6::from_fn(|i, j| {
        let mut s = S::zero();
        for k in 0..6 {
            s += (partials[k][(i, j)] + partials[j][(i, k)] - partials[i][(j, k)]) * x_dot[k];
        }
        s * half
    })
}

/// V of one body in the Koditschek form.
pub fn body_coriolis<S: Real>(
    pm: &PaperModel,
    pk: &JetKinematics<S>,
    body: Body,
    x_dot: &Vector6<S>,
) -> Matrix6<S> {
    christoffel_coriolis(&inertia_partials(pm, pk, body).1, x_dot)
}

/// U(x) = −Σ m g · p over all moving bodies (platform at its centre of mass, sliders at u_i,
/// links at their centres of mass, eq. 42), on any scalar.
pub fn potential_energy<S: Real>(pm: &PaperModel, pk: &PoseKinematics<S>) -> S {
    let g = pm.gravity.map(S::constant);
    let pos = Vector3::new(pk.x[0], pk.x[1], pk.x[2]);
    let com = pos + pk.b_r_p * pm.platform.com.map(S::constant);
    let mut u = -com.dot(&g) * S::constant(pm.platform.mass);
    for (i, leg) in pm.legs.iter().enumerate() {
        u -= pk.legs[i].u.dot(&g) * S::constant(pm.slider_mass());
        let p_l = pos + pk.b_p_i[i] - pk.legs[i].a * S::constant(leg.link.k);
        u -= p_l.dot(&g) * S::constant(leg.link.mass);
    }
    u
}

/// G = ∂U/∂x.
pub fn gravity<S: Real>(pm: &PaperModel, pk: &JetKinematics<S>) -> Vector6<S> {
    let u = potential_energy(pm, pk);
    Vector6::from_fn(|k, _| u.eps[k])
}

/// The whole Lagrange baseline: τ = J_E⁻ᵀ (I ẍ + V ẋ + G − Tᵀ w) with V and G as above.
pub fn inverse_dynamics<S: Real>(
    model: &Model,
    x: &Vector6<S>,
    x_dot: &Vector6<S>,
    x_ddot: &Vector6<S>,
    wrench: Option<&Vector6<S>>,
) -> Result<Vector6<S>> {
    let pm = PaperModel::new(model)?;
    let pk = PoseKinematics::new(model, x)?;
    let pkj = jet_kinematics(model, x)?;
    let mut inertia = Matrix6::zeros();
    let mut partials = [Matrix6::zeros(); 6];
    for body in Body::all() {
        let (i, d) = inertia_partials(&pm, &pkj, body);
        inertia += i;
        for k in 0..6 {
            partials[k] += d[k];
        }
    }
    let v = christoffel_coriolis(&partials, x_dot);
    let mut f = inertia * x_ddot + v * x_dot + gravity(&pm, &pkj);
    if let Some(w) = wrench {
        f -= pk.t().transpose() * w;
    }
    Ok(pk.actuator_forces(&f))
}
