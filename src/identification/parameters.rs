//! The standard parameter vector π of a model: what the actuator forces are linear in,
//! τ = Y(x, ẋ, ẍ) π ([`super::regressor()`]).
//!
//! In this order:
//! 1. the platform's ten inertial parameters about P in the axes of {P}: the mass m, the first
//!    moments m·c (c the centre of mass), and the inertia tensor about P,
//!    I_P = I_c + m (|c|² 𝟙 − c cᵀ), as [xx, yy, zz, xy, xz, yz] (entries of the tensor, so
//!    I_xy = −∫xy dm as in the model file);
//! 2. the leg bodies' parameters of the type ([`crate::legs::Leg::PARAMETERS`]), one set shared by
//!    the six legs as in the model file: a mass, a first moment m·e about the body's joint and a
//!    moment of inertia about that joint, normal to the body's axis (J = I⊥ + m e²), and the
//!    axial moment I_xx of the bodies that spin (it enters only where the legs spin,
//!    `leg_spin = "exact"`; its regressor column is zero otherwise); a body that turns about a
//!    fixed point has no mass parameter (it moves no mass centre but through m·e);
//! 3. the friction of each actuator ([`crate::friction`]): viscous 1..6, Coulomb 1..6, offset 1..6,
//!    at the model's velocity scale;
//! 4. the drives' reflected rotor inertia J_r,i = r_i² J_m,i of each actuator
//!    ([`crate::drive`]; zero without a `[drive]`): `drive.reflected_inertia1..6`. They come last:
//!    where a rotor's inertia cannot be told from a body's (a 6-PUS slider on a level rail, a
//!    6-RUS crank) the base parameters group the rotor with it.

use nalgebra::{DVector, Matrix3, Vector3};

use crate::error::Result;
use crate::friction::Friction;
use crate::legs::{Leg, LegKind};
use crate::model::{
    ActuatorSpec, CrankSpec, FrictionSpec, LegBodySpec, LinkSpec, Model, ModelSpec, PerActuator, PlatformSpec,
};
use crate::with_legs;

/// The platform's parameters, in the order of π.
pub const PLATFORM_PARAMETERS: [&str; 10] = [
    "platform.mass",
    "platform.first_moment_x",
    "platform.first_moment_y",
    "platform.first_moment_z",
    "platform.inertia_xx",
    "platform.inertia_yy",
    "platform.inertia_zz",
    "platform.inertia_xy",
    "platform.inertia_xz",
    "platform.inertia_yz",
];

/// Number of rotor parameters: the reflected rotor inertia of each of the six actuators.
pub const ROTOR_PARAMETERS: usize = 6;

/// The relative rounding of a moment of inertia recomputed from π (J − m e² of order 10 ulp of J).
const ROUNDING: f64 = 1e-14;

/// Number of friction parameters: viscous, Coulomb and offset of each of the six actuators.
pub const FRICTION_PARAMETERS: usize = 18;

/// The names of π for a model of type `kind`, in order (friction `friction.viscous1` …).
pub fn names(kind: LegKind) -> Vec<String> {
    let mut out: Vec<String> = PLATFORM_PARAMETERS.iter().map(|s| s.to_string()).collect();
    out.extend(leg_parameters(kind).iter().map(|s| s.to_string()));
    for term in ["viscous", "coulomb", "offset"] {
        out.extend((1..=6).map(|i| format!("friction.{term}{i}")));
    }
    out.extend((1..=6).map(|i| format!("drive.reflected_inertia{i}")));
    out
}

/// The leg part of π's names for a type.
pub fn leg_parameters(kind: LegKind) -> &'static [&'static str] {
    match kind {
        LegKind::Pus => crate::legs::PusLeg::PARAMETERS,
        LegKind::Ups => crate::legs::UpsLeg::PARAMETERS,
        LegKind::Rus => crate::legs::RusLeg::PARAMETERS,
    }
}

/// The SI unit of the parameter `name` in a model of type `kind`.
pub fn unit(name: &str, kind: LegKind) -> &'static str {
    let rotary = kind == LegKind::Rus;
    if name.starts_with("friction.viscous") {
        if rotary { "N·m·s/rad" } else { "N·s/m" }
    } else if name.starts_with("drive.reflected_inertia") {
        if rotary { "kg·m²" } else { "kg" }
    } else if name.starts_with("friction.") {
        kind.force_unit()
    } else if name.ends_with("mass") {
        "kg"
    } else if name.contains("first_moment") {
        "kg·m"
    } else {
        "kg·m²"
    }
}

/// π of a model (friction zero where the model has none).
pub fn standard_parameters(model: &Model) -> DVector<f64> {
    let p = model.platform();
    let first = p.com * p.mass;
    let about_p = inertia_about_p(&p.inertia, p.mass, &p.com);
    let mut out = vec![
        p.mass,
        first.x,
        first.y,
        first.z,
        about_p[(0, 0)],
        about_p[(1, 1)],
        about_p[(2, 2)],
        about_p[(0, 1)],
        about_p[(0, 2)],
        about_p[(1, 2)],
    ];
    with_legs!(&model.mechanism().legs, legs => {
        out.extend_from_slice(&legs[0].parameters()[..leg_parameters(model.kind()).len()]);
    });
    let f = model.friction().cloned().unwrap_or_else(|| Friction::none(1.0));
    for v in [f.viscous, f.coulomb, f.offset] {
        out.extend_from_slice(&v);
    }
    out.extend_from_slice(&model.drive().map_or([0.0; 6], |d| d.reflected_inertias()));
    DVector::from_vec(out)
}

/// I_P = I_c + m (|c|² 𝟙 − c cᵀ): the inertia tensor about P from the one about the centre of mass.
fn inertia_about_p(i_c: &Matrix3<f64>, m: f64, c: &Vector3<f64>) -> Matrix3<f64> {
    i_c + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m
}

/// The sizes that make a model's parameters typical in their units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Typical {
    /// The moving mass, kg.
    pub mass: f64,
    /// The characteristic length ℓ, m.
    pub length: f64,
    /// An actuator's force: the moving weight, N (for a 6-RUS with the lever ℓ, N·m).
    pub force: f64,
    /// An actuator's viscous coefficient: that force per ℓ per second (or per rad/s).
    pub viscous: f64,
}

impl Typical {
    pub(crate) fn of(model: &Model) -> Self {
        let mass = model.moving_mass();
        let length = model.mechanism().characteristic_length;
        let weight = mass * model.gravity().norm().max(1.0);
        let (force, speed) =
            if model.kind() == LegKind::Rus { (weight * length, 1.0) } else { (weight, length) };
        Typical { mass, length, force, viscous: force / speed }
    }
}

/// What π leaves at the nominal model's values.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Held {
    /// The crank's centre-of-mass offset e_c, m: its mass enters only through m_c e_c, so the
    /// nominal offset is kept (or, if it is zero, half the shortest crank) and the mass follows.
    pub crank_offset: f64,
    /// The cylinder's mass, kg: it never enters (the cylinder turns about b).
    pub cylinder_mass: f64,
    /// The shortest link, m: a link's centre of mass lies on it.
    pub link_reach: f64,
}

/// [`Held`] of a resolved model description.
pub(crate) fn held(spec: &ModelSpec) -> Held {
    let shortest = |f: fn(&crate::model::LegSpec) -> Option<f64>| {
        (0..6)
            .map(|i| spec.legs.as_ref().and_then(|l| f(&l[i])).unwrap_or(f64::INFINITY))
            .fold(f64::INFINITY, f64::min)
    };
    let crank = spec.crank.clone().unwrap_or_default();
    Held {
        crank_offset: crank
            .com_offset
            .filter(|&e| e > 0.0)
            .unwrap_or_else(|| 0.5 * shortest(|l| l.crank_length)),
        cylinder_mass: spec.cylinder.as_ref().and_then(|c| c.mass).unwrap_or(1.0),
        // The `[geometry]` shorthand (the RCID) gives one link length for all six.
        link_reach: spec
            .geometry
            .as_ref()
            .and_then(|g| g.link_length)
            .unwrap_or_else(|| shortest(|l| l.link_length)),
    }
}

/// An axial moment I_xx of the physical fit against its bound 2 I⊥: the fit keeps it within, but
/// I⊥ = J − m e² recomputed from π carries the rounding of J (of magnitude `j`), so on the
/// boundary I_xx may exceed 2 I⊥ by that much; such an excess is rounding, and the moment is the
/// bound. A larger excess is left for the model's validation to refuse.
fn within_axial_bound(axial: f64, bound: f64, j: f64) -> f64 {
    if axial > bound && axial - bound <= 2.0 * ROUNDING * j { bound } else { axial }
}

/// The 6-UPS leg's axial moment `axial` (cylinder and piston together: they spin together) split
/// between the two bodies: in the nominal model's proportion where each stays within its
/// triangle inequality (I_xx ≤ 2 I⊥), else in proportion to their I⊥ (which keeps both within it
/// whenever the sum is within 2 (I⊥c + I⊥p)).
fn split_axial(spec: &ModelSpec, axial: f64, perp_c: f64, perp_p: f64) -> (f64, f64) {
    let nominal = |b: &Option<LegBodySpec>| b.as_ref().and_then(|b| b.inertia).map_or(0.0, |i| i[0]);
    let (c, p) = (nominal(&spec.cylinder), nominal(&spec.piston));
    if c + p > 0.0 {
        let share = c / (c + p);
        let (ac, ap) = (axial * share, axial * (1.0 - share));
        if ac <= 2.0 * perp_c && ap <= 2.0 * perp_p {
            return (ac, ap);
        }
    }
    let total = perp_c + perp_p;
    if !(total > 0.0) {
        // Both bodies thin as lines: no axial moment fits them.
        return (0.0, 0.0);
    }
    let share = perp_c / total;
    (axial * share, axial * (1.0 - share))
}

/// The `[drive]` section with the reflected rotor inertias `reflected`: the nominal drive with
/// J_m = J_r / r², or, where the nominal model has none and some J_r is not zero, a drive of
/// ratio 1 (the rotor inertia then is the reflected one).
fn rotor_drive(nominal: &Model, reflected: [f64; 6]) -> Option<crate::model::DriveSpec> {
    match (nominal.spec().drive.clone(), nominal.drive()) {
        (Some(mut spec), Some(d)) => {
            let j = std::array::from_fn(|i| reflected[i] / (d.ratio[i] * d.ratio[i]));
            spec.rotor_inertia = Some(PerActuator::compact(j));
            Some(spec)
        }
        _ if reflected.iter().all(|&j| j == 0.0) => None,
        _ => Some(crate::model::DriveSpec {
            ratio: Some(PerActuator::All(1.0)),
            rotor_inertia: Some(PerActuator::compact(reflected)),
            ..Default::default()
        }),
    }
}

/// The model with parameters π, everything else (geometry, the masses that never enter the
/// dynamics, the friction's velocity scale) taken from `nominal`.
/// The model's validation refuses a π that no rigid body has (a negative mass, a centre of mass
/// off its link, an inertia that breaks the triangle inequality), naming the model-file key.
pub fn model_with_parameters(nominal: &Model, pi: &[f64]) -> Result<Model> {
    let kind = nominal.kind();
    let n_leg = leg_parameters(kind).len();
    assert_eq!(pi.len(), 10 + n_leg + ROTOR_PARAMETERS + FRICTION_PARAMETERS, "π of a {} model", kind.name());
    let mut spec: ModelSpec = nominal.spec().clone();
    let held = held(&spec);
    // The platform: c = (m c)/m, I_c = I_P − m (|c|² 𝟙 − c cᵀ).
    let m = pi[0];
    let c = Vector3::new(pi[1], pi[2], pi[3]) / m;
    let i_p = Matrix3::new(pi[4], pi[7], pi[8], pi[7], pi[5], pi[9], pi[8], pi[9], pi[6]);
    let i_c = inertia_about_p(&i_p, -m, &c);
    spec.platform = Some(PlatformSpec {
        mass: Some(m),
        com: Some(c.into()),
        inertia: Some(vec![i_c[(0, 0)], i_c[(1, 1)], i_c[(2, 2)], i_c[(0, 1)], i_c[(0, 2)], i_c[(1, 2)]]),
    });
    let leg = &pi[10..10 + n_leg];
    // A body from (mass, first moment, inertia about its joint, axial moment): e = h/m,
    // I⊥ = J − m e²; the model's validation refuses an axial moment beyond 2 I⊥.
    // The physical fit's bodies lie inside the physical set, but on its boundary (I⊥ → 0) the
    // difference J − m e² keeps only the rounding of J: values within it are I⊥ = 0.
    let body = |mass: f64, h: f64, j: f64, axial: f64| {
        let e = h / mass;
        let perp = j - mass * e * e;
        let perp = if perp < 0.0 && -perp <= ROUNDING * j.abs() { 0.0 } else { perp };
        (e, perp, [within_axial_bound(axial, 2.0 * perp, j.abs()), perp, perp])
    };
    let link = |[mass, h, j, axial]: [f64; 4]| -> LinkSpec {
        let (e, _, inertia) = body(mass, h, j, axial);
        LinkSpec { mass: Some(mass), com_offset: Some(e), inertia: Some(inertia) }
    };
    match kind {
        LegKind::Pus => {
            spec.actuator = Some(ActuatorSpec { mass: Some(leg[0]) });
            spec.link = Some(link([leg[1], leg[2], leg[3], leg[4]]));
        }
        LegKind::Rus => {
            let e = held.crank_offset;
            spec.crank =
                Some(CrankSpec { inertia: Some(leg[0]), mass: Some(leg[1] / e), com_offset: Some(e) });
            spec.link = Some(link([leg[2], leg[3], leg[4], leg[5]]));
        }
        LegKind::Ups => {
            let mass = held.cylinder_mass;
            let (e_c, perp_c, _) = body(mass, leg[0], leg[1], 0.0);
            let (e_p, perp_p, _) = body(leg[2], leg[3], leg[4], 0.0);
            let axial = within_axial_bound(leg[5], 2.0 * (perp_c + perp_p), leg[1].abs() + leg[4].abs());
            let (axial_c, axial_p) = split_axial(&spec, axial, perp_c, perp_p);
            spec.cylinder = Some(LegBodySpec {
                mass: Some(mass),
                com_offset: Some(e_c),
                inertia: Some([axial_c, perp_c, perp_c]),
            });
            spec.piston = Some(LegBodySpec {
                mass: Some(leg[2]),
                com_offset: Some(e_p),
                inertia: Some([axial_p, perp_p, perp_p]),
            });
        }
    }
    let f = &pi[10 + n_leg..10 + n_leg + FRICTION_PARAMETERS];
    let rotors: [f64; 6] = std::array::from_fn(|i| pi[10 + n_leg + FRICTION_PARAMETERS + i]);
    spec.drive = rotor_drive(nominal, rotors);
    let six = |k: usize| -> [f64; 6] { std::array::from_fn(|i| f[6 * k + i]) };
    let velocity_scale = nominal.friction().map(|f| f.velocity_scale);
    spec.friction = Some(FrictionSpec {
        viscous: Some(PerActuator::compact(six(0))),
        coulomb: Some(PerActuator::compact(six(1))),
        offset: Some(PerActuator::compact(six(2))),
        velocity_scale,
    });
    Model::from_spec(&spec)
}
