//! Analysis of a model over its poses: what limits a pose ([`Limit`]), its conditioning and
//! singularity measures ([`mod@conditioning`]), what force and speed the platform has there
//! ([`mod@capability`]), where the platform can go ([`workspace`]), and a trajectory against every
//! limit ([`check`]).
//!
//! Everything here works on any leg type through the kinematics of [`crate::kinematics`]: the
//! Jacobian J_C (q̇ = J_C [v; ω]) and each leg's inverse kinematics.

pub mod capability;
pub mod check;
pub mod conditioning;
pub mod sweep;
pub mod workspace;

use std::fmt;

use nalgebra::Vector6;

use crate::error::{Error, Result};
use crate::kinematics::PoseKinematics;
use crate::model::Model;

pub use capability::{ActuatorLimits, Capability, Extreme, capability};
pub use conditioning::{Conditioning, conditioning};

/// What makes a pose unusable: the first constraint it fails, in the order the kinematics checks
/// them (legs 1..6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Limit {
    /// Leg `0` (1..6) cannot reach its platform joint.
    Reach(usize),
    /// Leg `0` is at a leg (Type-I, serial) singularity.
    LegSingularity(usize),
    /// Leg `0`'s universal joint is locked (the leg along the joint's first axis): a limit of the
    /// models whose legs spin as their universal joints make them (`leg_spin = "exact"`).
    JointLock(usize),
    /// Leg `0`'s actuator coordinate is outside its stroke.
    Stroke(usize),
    /// The platform on the other side of the base plane from home.
    WrongSide,
    /// θ = ±90°, where the Euler angles are singular.
    EulerSingularity,
    /// A platform (Type-II, parallel) singularity: the legs' lines of action are (nearly)
    /// dependent.
    PlatformSingularity,
    /// The conditioning index is worse than the criterion asks, with the legs' lines themselves
    /// well conditioned: the actuators transmit poorly (legs near a Type-I singularity).
    Conditioning,
    /// The pose itself is usable, but no path of usable poses joins it to home (a region of
    /// another assembly, such as the mirror image of the platform through the base).
    Unconnected,
}

impl Limit {
    /// The limit of a kinematics error, `None` for errors that are not a property of the pose.
    pub fn of_error(e: &Error) -> Option<Limit> {
        match *e {
            Error::Unreachable { leg, .. } => Some(Limit::Reach(leg)),
            Error::LegSingular { leg, .. } => Some(Limit::LegSingularity(leg)),
            Error::JointLock { leg, .. } => Some(Limit::JointLock(leg)),
            Error::OutsideStroke { leg, .. } => Some(Limit::Stroke(leg)),
            Error::EulerSingular { .. } => Some(Limit::EulerSingularity),
            Error::PlatformSingular { .. } => Some(Limit::PlatformSingularity),
            Error::IllConditioned { .. } => Some(Limit::Conditioning),
            Error::BelowBase { .. } => Some(Limit::WrongSide),
            _ => None,
        }
    }

    /// The leg (1..6) the limit belongs to, if it is one leg's.
    pub fn leg(&self) -> Option<usize> {
        match *self {
            Limit::Reach(l) | Limit::LegSingularity(l) | Limit::JointLock(l) | Limit::Stroke(l) => Some(l),
            _ => None,
        }
    }

    /// The kind of limit without the leg: `reach`, `leg singularity`, `stroke`, …
    pub fn kind(&self) -> &'static str {
        match self {
            Limit::Reach(_) => "reach",
            Limit::LegSingularity(_) => "leg singularity",
            Limit::JointLock(_) => "joint lock",
            Limit::Stroke(_) => "stroke",
            Limit::WrongSide => "wrong side of the base",
            Limit::EulerSingularity => "Euler singularity",
            Limit::PlatformSingularity => "platform singularity",
            Limit::Conditioning => "conditioning",
            Limit::Unconnected => "not connected to home",
        }
    }
}

impl fmt::Display for Limit {
    /// `stroke leg 3`, `platform singularity`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.leg() {
            Some(l) => write!(f, "{} leg {l}", self.kind()),
            None => f.write_str(self.kind()),
        }
    }
}

/// Default of [`Criteria::max_condition`]: a pose whose conditioning index κ exceeds 1000 loses
/// three digits of force and motion resolution in the worst direction against a perfectly
/// conditioned one, and counts as next to a singularity.
pub const MAX_CONDITION: f64 = 1e3;

/// What a usable pose must satisfy beyond reach, strokes and the kinematics' own singularity
/// checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criteria {
    /// The largest conditioning index κ accepted ([`Conditioning::condition`]).
    pub max_condition: f64,
    /// Whether the strokes limit (false: the workspace of the legs' geometry alone).
    pub strokes: bool,
}

impl Default for Criteria {
    fn default() -> Self {
        Criteria { max_condition: MAX_CONDITION, strokes: true }
    }
}

impl Criteria {
    /// The criteria with `max_condition` checked ([`condition_bound`]): the one validation of the
    /// command line's `--max-condition` and Python's `max_condition`.
    pub fn new(max_condition: f64, strokes: bool) -> crate::Result<Self> {
        Ok(Criteria { max_condition: condition_bound(max_condition)?, strokes })
    }
}

/// A bound on the conditioning index, checked: a number ≥ 1 (κ is never below 1), or infinity
/// for none; anything else (NaN, below 1) is an [`crate::Error::InvalidInput`] naming
/// `max_condition`.
pub fn condition_bound(max_condition: f64) -> crate::Result<f64> {
    if max_condition >= 1.0 {
        Ok(max_condition)
    } else {
        Err(crate::Error::InvalidInput {
            name: "max_condition",
            reason: format!(
                "must be at least 1 (the best conditioning; inf for no bound), got {max_condition}"
            ),
        })
    }
}

/// A pose's verdict: usable, with its kinematics and conditioning, or what limits it.
#[derive(Debug, Clone)]
pub enum Assessment {
    /// Every criterion holds.
    Usable {
        /// The kinematics at the pose.
        pk: Box<PoseKinematics<f64>>,
        /// Its conditioning.
        conditioning: Conditioning,
    },
    /// The first criterion the pose fails.
    Limited(Limit),
}

impl Assessment {
    /// The limit, `None` when the pose is usable.
    pub fn limit(&self) -> Option<Limit> {
        match self {
            Assessment::Usable { .. } => None,
            Assessment::Limited(l) => Some(*l),
        }
    }
}

/// Assesses pose `x` (m, rad): its kinematics and conditioning, or what limits it. Errors only
/// for an input that is not a pose (not finite, or so large that f64 overflows).
pub fn assess(model: &Model, x: &Vector6<f64>, criteria: &Criteria) -> Result<Assessment> {
    let pk = if criteria.strokes {
        PoseKinematics::new(model, x)
    } else {
        PoseKinematics::new_ignoring_stroke(model, x)
    };
    let pk = match pk {
        Ok(pk) => pk,
        Err(e) => return Limit::of_error(&e).map(Assessment::Limited).ok_or(e),
    };
    let c = conditioning(model, &pk);
    if !(c.condition <= criteria.max_condition) {
        return Ok(Assessment::Limited(if c.line_condition > criteria.max_condition {
            Limit::PlatformSingularity
        } else {
            Limit::Conditioning
        }));
    }
    Ok(Assessment::Usable { pk: Box::new(pk), conditioning: c })
}
