//! The leg family: one abstraction, one file per leg type.
//!
//! Every leg joins a point fixed to the base side to the platform joint centre s_i = P + ᴮR_P p_i
//! (a spherical joint), and is driven by one actuator coordinate q_i. Each type supplies, through
//! the [`Leg`] trait:
//! - its inverse kinematics at s_i ([`Leg::pose`]): q_i, its Jacobian row direction w_i with
//!   q̇_i = w_i · ṡ_i (so that row i of J_C is [w_iᵀ, (ᴮR_P p_i × w_i)ᵀ]), and the checks of
//!   reach, leg singularity and branch;
//! - the rates ẇ_i (for J̇_C) and the leg's accelerations ([`Leg::rates`], [`Leg::motion`]);
//! - its bodies' momentum rates minus their weights, projected onto the leg's two ports: a force
//!   at the spherical joint (acting on the platform as the load [f; r_i × f]) and a scalar along
//!   row i of J_C, which adds to τ_i directly because J_C⁻ᵀ c_iᵀ = e_i ([`Leg::forces`]);
//! - the same bodies' kinetic energy as a quadratic form in (ṡ_i, q̇_i) ([`Leg::inertia`]).
//!
//! The platform, the solves and the fast path are written once over this trait
//! ([`crate::kinematics`], [`crate::dynamics`]); a model holds six legs of one type
//! ([`Legs`]) and each public algorithm matches on the type once, at its entry, then
//! runs code monomorphic in the leg type.
//!
//! | type | file | q_i | base-side point u_i | bodies |
//! |---|---|---|---|---|
//! | 6-PUS | [`pus`] | slider position along the rail, m | u_i = b_i + q_i d_i | slider, link |
//! | 6-UPS | [`ups`] | distance between the joint centres, m | b_i | cylinder, piston |
//! | 6-RUS | [`rus`] | crank angle, rad | crank end c_i(q_i) | crank, link |
//!
//! The fixed-length link of 6-PUS and 6-RUS is the same body on a different path of its lower
//! joint: [`link`] has its kinematics and momentum rates once.

pub mod link;
pub mod pus;
pub mod rus;
pub mod spin;
pub mod ups;

use core::fmt::Debug;

use nalgebra::{Matrix3, Vector3};

pub use link::Link;
pub use pus::PusLeg;
pub use rus::RusLeg;
pub use ups::UpsLeg;

use crate::error::Result;
use crate::scalar::Real;

/// Smallest leg-singularity measure accepted (dimensionless; each type defines it: the sine of the
/// angle between the link and the plane normal to the actuated joint's motion for 6-PUS and 6-RUS,
/// q_i over the stroke end for 6-UPS). Below it row i of J_C, which divides by that measure, grows
/// past 10³ times its size at a typical pose, and the leg is reported as singular rather than
/// producing huge forces.
pub const LEG_SINGULARITY_MEASURE: f64 = 1e-3;

/// The leg types pardyn models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LegKind {
    /// Slider on a fixed rail, universal joint, fixed-length link, spherical joint (the RCID).
    Pus,
    /// Universal joint at the base, prismatic leg (cylinder and piston), spherical joint.
    Ups,
    /// Crank turned by a motor on the base, link with ball joints at both ends.
    Rus,
}

impl LegKind {
    /// The name used in model files: `6-PUS`, `6-UPS`, `6-RUS`.
    pub fn name(self) -> &'static str {
        match self {
            LegKind::Pus => "6-PUS",
            LegKind::Ups => "6-UPS",
            LegKind::Rus => "6-RUS",
        }
    }
    /// Unit of the actuator coordinate q_i.
    pub fn coordinate_unit(self) -> &'static str {
        match self {
            LegKind::Rus => "rad",
            _ => "m",
        }
    }
    /// Unit of the actuator force τ_i.
    pub fn force_unit(self) -> &'static str {
        match self {
            LegKind::Rus => "N·m",
            _ => "N",
        }
    }
}

/// One leg at one pose (stage 1), in {B}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegPose<S: Real> {
    /// q_i, the actuator coordinate (m, or rad for 6-RUS).
    pub q: S,
    /// The base-side joint centre of the leg's upper body: u_i (6-PUS), c_i (6-RUS), b_i (6-UPS), m.
    pub u: Vector3<S>,
    /// a_i = s_i − u_i: the link vector (6-PUS, 6-RUS, |a_i| = L_i) or the leg vector (6-UPS,
    /// |a_i| = q_i), m.
    pub a: Vector3<S>,
    /// ∂u_i/∂q_i: the rail direction d_i (6-PUS), k_i × (c_i − b_i) (6-RUS), 0 (6-UPS).
    pub t: Vector3<S>,
    /// The Jacobian row direction: q̇_i = w_i · ṡ_i; a_i/(a_i·t_i) for 6-PUS and 6-RUS, a_i/q_i
    /// for 6-UPS.
    pub w: Vector3<S>,
    /// The universal joint's terms formed once with the pose, which checks the joint's lock
    /// ([`spin::Bend::checked`]), where the leg spins (`leg_spin = "exact"`): for a joint whose
    /// first axis turns with the actuator (a 6-RUS crank's end, `rus_lower_joint = "universal"`),
    /// that axis y_i in {B}; for one whose axis is the model's constant (the slider's of a 6-PUS,
    /// the base's of a 6-UPS), its bend (p, 1/D, 0) ([`spin::Bend::stored`]). Zero otherwise.
    pub y: Vector3<S>,
}

/// One leg's motion at (x, ẋ, ẍ): actuator rates and the rates of a_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegMotion<S: Real> {
    /// q̇_i.
    pub q_dot: S,
    /// q̈_i.
    pub q_ddot: S,
    /// ȧ_i, m/s.
    pub a_dot: Vector3<S>,
    /// ä_i, m/s².
    pub a_ddot: Vector3<S>,
}

/// What one body group of a leg loads the mechanism with: its momentum rate minus its weight,
/// projected onto the leg's ports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyForce<S: Real> {
    /// The force at the spherical joint: it acts on the platform's twist as [f; r_i × f], N.
    pub f: Vector3<S>,
    /// The part along row i of J_C, which adds to τ_i directly (N, or N·m for 6-RUS).
    pub tau: S,
}

impl<S: Real> BodyForce<S> {
    /// No load.
    pub fn zero() -> Self {
        BodyForce { f: Vector3::zeros(), tau: S::zero() }
    }
}

/// The kinetic energy of one leg's bodies as a quadratic form in y = (ṡ_i, q̇_i):
/// K_i = ½ ṡᵀ ss ṡ + q̇ sqᵀ ṡ + ½ qq q̇².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegInertia<S: Real> {
    /// The ṡṡ block, kg.
    pub ss: Matrix3<S>,
    /// The ṡq̇ block.
    pub sq: Vector3<S>,
    /// The q̇q̇ entry (kg, or kg·m² for 6-RUS).
    pub qq: S,
}

impl<S: Real> LegInertia<S> {
    /// Adds ½ I (v_s·ṡ + v_q q̇)²: a body whose spin rate is linear in the leg's rates
    /// ([`spin::jacobian`]).
    #[inline(always)]
    pub(crate) fn add_rank_one(&mut self, v_s: &Vector3<S>, v_q: S, inertia: f64) {
        let i = S::constant(inertia);
        let iv = v_s * i;
        self.ss += iv * v_s.transpose();
        self.sq += iv * v_q;
        self.qq += i * v_q * v_q;
    }
}

/// A leg type of the family. Implementations are plain data (the leg's geometry and its bodies'
/// inertial parameters, validated and normalized), and every method is generic over the scalar.
pub trait Leg: Clone + Debug + PartialEq + Send + Sync + 'static {
    /// The type.
    const KIND: LegKind;
    /// Names of the body groups, in the order of [`Leg::forces`] (the breakdown columns are
    /// `tau_<name>1..6`).
    const GROUPS: &'static [&'static str];

    /// p_i, the platform joint centre in {P}, m.
    fn platform_point(&self) -> &Vector3<f64>;
    /// b_i, the leg's base point in {B}, m.
    fn base_point(&self) -> &Vector3<f64>;
    /// [q_min, q_max] (m, or rad for 6-RUS).
    fn stroke(&self) -> [f64; 2];
    /// The mass the leg's bodies add to what the actuators carry, kg.
    fn moving_mass(&self) -> f64;

    /// The base-side joint centre u_i at actuator coordinate `q` (in {B}, m) and the distance
    /// |s_i − u_i| the leg holds there (L_i for 6-PUS and 6-RUS, q itself for 6-UPS): with every
    /// q fixed, the mechanism is a 6-6 platform of these points and distances
    /// (the std crate's `pardyn::kinematics::assembly`).
    fn base_side(&self, q: f64) -> (Vector3<f64>, f64);
    /// Inverse kinematics of leg `leg` (1..6, for messages) with its platform joint at `b_s_i`:
    /// q_i on the model's branch, and errors for an unreachable joint or a leg singularity.
    fn pose<S: Real>(&self, leg: usize, b_s_i: &Vector3<S>) -> Result<LegPose<S>>;
    /// (ȧ_i, ẇ_i) at the platform joint velocity ṡ_i, with q̇_i = w_i · ṡ_i given.
    fn rates<S: Real>(&self, lp: &LegPose<S>, s_dot: &Vector3<S>, q_dot: S) -> (Vector3<S>, Vector3<S>);
    /// q̇_i, q̈_i, ȧ_i, ä_i at the platform joint velocity and acceleration.
    fn motion<S: Real>(&self, lp: &LegPose<S>, s_dot: &Vector3<S>, s_ddot: &Vector3<S>) -> LegMotion<S>;
    /// Momentum rate minus weight of each body group (in the order of [`Leg::GROUPS`]; unused
    /// slots are zero), projected onto the leg's ports, under gravity `g`.
    fn forces<S: Real>(
        &self,
        lp: &LegPose<S>,
        m: &LegMotion<S>,
        s_ddot: &Vector3<S>,
        g: &Vector3<S>,
    ) -> [BodyForce<S>; 3];
    /// The bodies' kinetic energy as a quadratic form in (ṡ_i, q̇_i).
    fn inertia<S: Real>(&self, lp: &LegPose<S>) -> LegInertia<S>;

    /// Names of the leg bodies' inertial parameters, the leg part of the identification's
    /// parameter vector (the std crate's `pardyn::identification`): the combinations the dynamics is linear in
    /// (a mass, a first moment m·e, a moment of inertia about the body's joint).
    const PARAMETERS: &'static [&'static str];
    /// The values of [`Leg::PARAMETERS`] (unused slots zero).
    fn parameters(&self) -> [f64; MAX_LEG_PARAMETERS];
    /// The load of each parameter per unit of it, in the order of [`Leg::PARAMETERS`] (unused
    /// slots zero): the sum of these weighted by [`Leg::parameters`] loads the mechanism as the
    /// groups of [`Leg::forces`] do, up to loads along the link or leg that do no work (and so
    /// give no actuator force).
    fn regressor_loads<S: Real>(
        &self,
        lp: &LegPose<S>,
        m: &LegMotion<S>,
        s_ddot: &Vector3<S>,
        g: &Vector3<S>,
    ) -> [BodyForce<S>; MAX_LEG_PARAMETERS];
}

/// The most inertial parameters a leg type has ([`Leg::PARAMETERS`]).
pub const MAX_LEG_PARAMETERS: usize = 6;

/// P⊥ = 𝟙 − n nᵀ/|n|² (`inv_n2` = 1/|n|²): the projection onto the plane normal to n.
#[inline(always)]
pub(crate) fn normal_projection<S: Real>(n: &Vector3<S>, inv_n2: S) -> Matrix3<S> {
    Matrix3::identity() - n * n.transpose() * inv_n2
}

/// v − n (n·v)/|n|²: v projected onto the plane normal to n.
#[inline(always)]
pub(crate) fn reject<S: Real>(v: &Vector3<S>, n: &Vector3<S>, inv_n2: S) -> Vector3<S> {
    v - n * (n.dot(v) * inv_n2)
}

/// A leg quantity as `f64` (for error reports).
pub(crate) fn norm_value<S: Real>(v: &Vector3<S>) -> f64 {
    let (x, y, z) = (v.x.value(), v.y.value(), v.z.value());
    (x * x + y * y + z * z).sqrt()
}

/// Six legs of one type: the set a model holds. Algorithms match on it once per call and run
/// code monomorphic in the leg type.
// The variants hold six legs inline (no heap) on purpose: the hot path reads them directly.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Legs {
    /// 6-PUS.
    Pus([PusLeg; 6]),
    /// 6-UPS.
    Ups([UpsLeg; 6]),
    /// 6-RUS.
    Rus([RusLeg; 6]),
}

/// Runs `$body` with `$legs` bound to the concrete `&[L; 6]` of a [`Legs`] value: the one place
/// where the leg type is dispatched.
#[macro_export]
#[doc(hidden)]
macro_rules! with_legs {
    ($set:expr, $legs:ident => $body:expr) => {
        match $set {
            $crate::legs::Legs::Pus($legs) => $body,
            $crate::legs::Legs::Ups($legs) => $body,
            $crate::legs::Legs::Rus($legs) => $body,
        }
    };
}

/// The kinematic description of a mechanism: its legs and the characteristic length that makes
/// the Jacobian dimensionless.
#[derive(Debug, Clone, PartialEq)]
pub struct Mechanism {
    /// The six legs.
    pub legs: Legs,
    /// ℓ, the characteristic length (the mean distance of the platform joints from P), m: the
    /// angular columns of J_C are divided by ℓ in the conditioning checks.
    pub characteristic_length: f64,
    /// The home pose: the workspace centre and the start of forward kinematics (m, rad).
    pub home: nalgebra::Vector6<f64>,
    /// The first axis of each leg's universal joint at home, in {B} (`[[legs]] u_axis`, or
    /// normalize(z_B × x0) with x0 the leg's direction at home): the axes of the MJCF export's
    /// universal joints, and the axes the legs spin about where `leg_spin = "exact"`.
    pub joint_axes: [Vector3<f64>; 6],
}

impl AsRef<Mechanism> for Mechanism {
    fn as_ref(&self) -> &Mechanism {
        self
    }
}

impl Mechanism {
    /// Refuses a pose whose platform centre P is on the other side of the base plane z_B = 0 from
    /// home: the mirror image of a pose through the base, which the legs would have to pass
    /// through the base to reach.
    #[inline(always)]
    pub fn check_side<S: crate::scalar::Real>(&self, x: &nalgebra::Vector6<S>) -> Result<()> {
        let (z, home) = (x[2].value(), self.home[2]);
        if home != 0.0 && !(z * home.signum() > 0.0) && z.is_finite() {
            return Err(crate::Error::BelowBase { z, home });
        }
        Ok(())
    }

    /// The leg type.
    pub fn kind(&self) -> LegKind {
        with_legs!(&self.legs, l => leg_kind(l))
    }
    /// [q_min, q_max] of leg index `i` (0-based).
    pub fn stroke(&self, i: usize) -> [f64; 2] {
        with_legs!(&self.legs, l => l[i].stroke())
    }
    /// b_i of leg index `i` (0-based), in {B}, m.
    pub fn base_point(&self, i: usize) -> Vector3<f64> {
        with_legs!(&self.legs, l => *l[i].base_point())
    }
    /// p_i of leg index `i` (0-based), in {P}, m.
    pub fn platform_point(&self, i: usize) -> Vector3<f64> {
        with_legs!(&self.legs, l => *l[i].platform_point())
    }
    /// Σ of the legs' moving masses, kg.
    pub fn legs_mass(&self) -> f64 {
        with_legs!(&self.legs, l => l.iter().map(Leg::moving_mass).sum())
    }
    /// The names of the leg body groups.
    pub fn groups(&self) -> &'static [&'static str] {
        with_legs!(&self.legs, l => groups_of(l))
    }
}

fn leg_kind<L: Leg>(_: &[L; 6]) -> LegKind {
    L::KIND
}

fn groups_of<L: Leg>(_: &[L; 6]) -> &'static [&'static str] {
    L::GROUPS
}
