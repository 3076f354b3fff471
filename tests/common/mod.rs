//! Shared fixtures of the integration tests: the two models, seeded random states over the
//! workspace, and small helpers. Tolerances live in each test file, next to their reasons.
#![allow(dead_code)]

use nalgebra::{Matrix3, Rotation3, Unit, Vector3, Vector6};
use pardyn::Model;
use pardyn::kinematics::euler_angles;
use pardyn::model::{ActuatorSpec, EnvironmentSpec, GeometrySpec, LinkSpec, ModelSpec, PlatformSpec};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// The built-in RCID.
pub fn rcid() -> Model {
    Model::rcid()
}

/// A deliberately different manipulator of the family: φ_P ≠ 0, b_cm ≠ L/2, other lengths,
/// masses and inertias, and gravity tilted off z_B, so that no test depends on the defaults.
pub fn other_spec() -> ModelSpec {
    ModelSpec {
        geometry: GeometrySpec {
            base_radius: 0.085,
            platform_radius: 0.045,
            base_half_angle: 12f64.to_radians(),
            platform_half_angle: 8f64.to_radians(),
            link_length: 0.10,
            stroke: [0.005, 0.080],
            home_height: None,
        },
        platform: PlatformSpec { mass: 1.1, inertia: [6.0e-4, 9.0e-4, 1.2e-3] },
        actuator: ActuatorSpec { mass: 0.25 },
        link: LinkSpec { mass: 0.08, com_offset: 0.031, inertia: [2.0e-6, 6.0e-5, 6.0e-5] },
        environment: EnvironmentSpec { gravity: [1.5, -0.8, -9.6] },
    }
}

/// The second model, validated.
pub fn other() -> Model {
    Model::from_spec(&other_spec()).expect("the second test model is valid")
}

/// Both models, named for messages.
pub fn models() -> Vec<(&'static str, Model)> {
    vec![("rcid", rcid()), ("other", other())]
}

/// Proptest configuration: a fixed seed, so every run checks the same states.
pub fn seeded(cases: u32) -> Config {
    Config { cases, rng_seed: RngSeed::Fixed(0x5eed_2008), failure_persistence: None, ..Config::default() }
}

/// A pose of the paper's workspace around `home`: the platform centre in a ball of radius 10 mm,
/// rotated by up to 15° about any axis through it.
pub fn pose_in_workspace(home: Vector6<f64>) -> impl Strategy<Value = Vector6<f64>> {
    (
        prop::array::uniform3(-1.0f64..1.0),
        0.0f64..1.0,
        prop::array::uniform3(-1.0f64..1.0),
        0.0f64..=15f64.to_radians(),
    )
        .prop_filter("direction vectors must be non-degenerate", |(d, _, a, _)| {
            let (d, a) = (Vector3::from(*d), Vector3::from(*a));
            d.norm() > 1e-3 && d.norm() <= 1.0 && a.norm() > 1e-3
        })
        .prop_map(move |(d, u, axis, angle)| {
            let d = Vector3::from(d);
            let offset = d.normalize() * 0.010 * u.cbrt();
            let r: Matrix3<f64> =
                Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::from(axis)), angle).into_inner();
            let e = euler_angles(&r);
            Vector6::new(home[0] + offset.x, home[1] + offset.y, home[2] + offset.z, e.x, e.y, e.z)
        })
}

/// A platform velocity: up to 0.22 m/s per axis (the RCID's vertical maximum) and 4 rad/s per
/// Euler rate.
pub fn velocity() -> impl Strategy<Value = Vector6<f64>> {
    (prop::array::uniform3(-0.22f64..0.22), prop::array::uniform3(-4.0f64..4.0))
        .prop_map(|(v, w)| Vector6::new(v[0], v[1], v[2], w[0], w[1], w[2]))
}

/// A platform acceleration: up to 5 m/s² and 60 rad/s² per component.
pub fn acceleration() -> impl Strategy<Value = Vector6<f64>> {
    (prop::array::uniform3(-5.0f64..5.0), prop::array::uniform3(-60.0f64..60.0))
        .prop_map(|(v, w)| Vector6::new(v[0], v[1], v[2], w[0], w[1], w[2]))
}

/// A full state (x, ẋ, ẍ) in the workspace of `home`.
pub fn state(home: Vector6<f64>) -> impl Strategy<Value = (Vector6<f64>, Vector6<f64>, Vector6<f64>)> {
    (pose_in_workspace(home), velocity(), acceleration())
}

/// max |a − b| / max(|b|∞, floor): a relative difference that does not blow up on zero entries.
pub fn rel_diff(a: &[f64], b: &[f64], floor: f64) -> f64 {
    let scale = b.iter().fold(floor, |m, v| m.max(v.abs()));
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}
