//! The dynamic model as plain data: the mechanism (legs, characteristic length, home), the
//! platform's inertia, gravity, and the optional friction and drives. Everything the kinematics
//! and dynamics read, and nothing else: no file, no text, no allocation.
//!
//! The std crate's `pardyn::Model` validates a model file into one of these (and keeps the
//! file's description beside it); firmware builds one from its own constants with
//! [`Model::new`], whose parts are validated where they are made.

use nalgebra::{Vector3, Vector6};

use crate::drive::Drive;
use crate::friction::Friction;
use crate::legs::{LegKind, Mechanism};
use crate::platform::Platform;

/// What the kinematics and dynamics of a manipulator read (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    mechanism: Mechanism,
    platform: Platform,
    gravity: Vector3<f64>,
    friction: Option<Friction>,
    drive: Option<Drive>,
}

impl AsRef<Mechanism> for Model {
    fn as_ref(&self) -> &Mechanism {
        &self.mechanism
    }
}

impl Model {
    /// A model of its parts: the legs, the platform body, g in {B} (m/s²), and the actuators'
    /// friction and drives where the robot has them. `const`, so that firmware can keep its model
    /// in a `static` (in flash).
    pub const fn new(
        mechanism: Mechanism,
        platform: Platform,
        gravity: Vector3<f64>,
        friction: Option<Friction>,
        drive: Option<Drive>,
    ) -> Self {
        Model { mechanism, platform, gravity, friction, drive }
    }
    /// The legs, the characteristic length and the home pose.
    pub fn mechanism(&self) -> &Mechanism {
        &self.mechanism
    }
    /// The leg type.
    pub fn kind(&self) -> LegKind {
        self.mechanism.kind()
    }
    /// The platform's inertial parameters.
    pub fn platform(&self) -> &Platform {
        &self.platform
    }
    /// b_i of leg index `i` (0-based, leg i + 1) in {B}, m.
    pub fn base_point(&self, i: usize) -> Vector3<f64> {
        self.mechanism.base_point(i)
    }
    /// p_i of leg index `i` (0-based, leg i + 1) in {P}, m.
    pub fn platform_point(&self, i: usize) -> Vector3<f64> {
        self.mechanism.platform_point(i)
    }
    /// [q_min, q_max] of leg index `i` (0-based): m, or rad for 6-RUS.
    pub fn stroke(&self, i: usize) -> [f64; 2] {
        self.mechanism.stroke(i)
    }
    /// The home pose (m, rad).
    pub fn home_pose(&self) -> Vector6<f64> {
        self.mechanism.home
    }
    /// The actuators' friction, `None` where the robot has none modelled.
    pub fn friction(&self) -> Option<&Friction> {
        self.friction.as_ref()
    }
    /// The drives behind the actuators, `None` where the model has none.
    pub fn drive(&self) -> Option<&Drive> {
        self.drive.as_ref()
    }
    /// g in {B}, m/s².
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }
    /// The platform and all leg bodies: the mass the actuators carry, kg.
    pub fn moving_mass(&self) -> f64 {
        self.platform.mass + self.mechanism.legs_mass()
    }
    /// The same model under gravity `g` (the caller has checked it finite).
    pub fn with_gravity(&self, g: Vector3<f64>) -> Self {
        Model { gravity: g, ..self.clone() }
    }
}
