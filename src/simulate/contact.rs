//! Environments that apply a wrench to the platform.

use nalgebra::{Vector3, Vector6};

/// The wrench [F; M] (in {B}, at P) the environment applies to the platform at (x, ẋ).
pub trait Environment: Send + Sync {
    /// The wrench.
    fn wrench(&self, x: &Vector6<f64>, x_dot: &Vector6<f64>) -> Vector6<f64>;
}

/// No contact.
#[derive(Debug, Clone, Copy, Default)]
pub struct FreeSpace;

impl Environment for FreeSpace {
    fn wrench(&self, _: &Vector6<f64>, _: &Vector6<f64>) -> Vector6<f64> {
        Vector6::zeros()
    }
}

/// A flat wall met by the platform's tool point P: a spring–damper along the wall normal that
/// only pushes (a compliant, frictionless contact). With penetration δ = (p₀ − p)·n > 0 the
/// force on the platform is F = max(0, k δ + c δ̇) n; a very stiff `stiffness` approximates a rigid wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    /// A point of the wall surface, in {B}, m.
    pub point: Vector3<f64>,
    /// Unit normal pointing out of the wall, into free space.
    pub normal: Vector3<f64>,
    /// k, N/m.
    pub stiffness: f64,
    /// c, N·s/m.
    pub damping: f64,
}

impl Wall {
    /// Penetration δ of P into the wall, m (negative: not touching).
    pub fn penetration(&self, x: &Vector6<f64>) -> f64 {
        (self.point - Vector3::new(x[0], x[1], x[2])).dot(&self.normal)
    }
}

impl Environment for Wall {
    fn wrench(&self, x: &Vector6<f64>, x_dot: &Vector6<f64>) -> Vector6<f64> {
        let delta = self.penetration(x);
        if delta <= 0.0 {
            return Vector6::zeros();
        }
        let delta_dot = -Vector3::new(x_dot[0], x_dot[1], x_dot[2]).dot(&self.normal);
        let f = (self.stiffness * delta + self.damping * delta_dot).max(0.0);
        let force = self.normal * f;
        Vector6::new(force.x, force.y, force.z, 0.0, 0.0, 0.0)
    }
}
