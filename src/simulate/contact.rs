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

#[cfg(test)]
mod tests {
    use super::*;

    /// The wall pushes, never pulls: pressed in and moving in, k δ + c δ̇ along the normal;
    /// pressed in but leaving faster than the spring can follow (k δ + c δ̇ < 0), no force; not
    /// touching, none.
    #[test]
    fn the_wall_pushes_and_never_pulls() {
        let wall =
            Wall { point: Vector3::new(0.0, 0.0, 1.0), normal: Vector3::z(), stiffness: 1e4, damping: 100.0 };
        let at = |z: f64, vz: f64| {
            wall.wrench(
                &Vector6::new(0.3, -0.2, z, 0.1, 0.0, 0.0),
                &Vector6::new(0.5, 0.0, vz, 0.0, 0.0, 0.0),
            )
        };
        // 1 mm in, moving in at 0.1 m/s: 1e4 · 1e-3 + 100 · 0.1 = 20 N up.
        let w = at(0.999, -0.1);
        assert!((w - Vector6::new(0.0, 0.0, 20.0, 0.0, 0.0, 0.0)).amax() < 1e-9, "{w}");
        // 1 mm in, leaving at 0.2 m/s: 10 − 20 < 0, so nothing.
        assert_eq!(at(0.999, 0.2), Vector6::zeros());
        assert_eq!(at(1.001, -5.0), Vector6::zeros());
    }
}
